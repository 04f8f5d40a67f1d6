/* runtime/solve/path_methods.c: the registry of path methods (solver.method = NAME): the name a scene
 * selects, the method of ds_solve_path it runs (solve.h), whether it follows the path by arc length and whether
 * it integrates in time (solve/transient.h). */
#include "solve/solve.h"

static const ds_path_method_info METHODS[] = {
    {{"load", "load control with step cutting"}, DS_PATH_LOAD, 0, 0},
    {{"crisfield", "arc-length, spherical constraint (Crisfield)"}, DS_PATH_CRISFIELD, 1, 0},
    {{"riks", "arc-length, linearised constraint (Riks)"}, DS_PATH_RIKS, 1, 0},
    {{"transient", "time integration ([time]; docs/time.md); its static parts by load control"}, DS_PATH_LOAD, 0, 1},
};

const ds_registry ds_path_methods = DS_REGISTRY_ROWS("path method", METHODS);
