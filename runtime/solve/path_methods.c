/* runtime/solve/path_methods.c: the registry of path methods (solver.method = NAME): the name a scene
 * selects, the method of ds_solve_path it runs (solve.h) and whether it follows the path by arc length. */
#include "solve/solve.h"

static const ds_path_method_info METHODS[] = {
    {{"load", "load control with step cutting"}, DS_PATH_LOAD, 0},
    {{"crisfield", "arc-length, spherical constraint (Crisfield)"}, DS_PATH_CRISFIELD, 1},
    {{"riks", "arc-length, linearised constraint (Riks)"}, DS_PATH_RIKS, 1},
};

const ds_registry ds_path_methods = DS_REGISTRY_ROWS("path method", METHODS);
