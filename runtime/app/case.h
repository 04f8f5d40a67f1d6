/* runtime/app/case.h: scene files (INI + --set) -> mesh, model, solver options, monitors, output; and
 * the driver of `deshell run` (load path, history.csv, solution.h5/.xdmf).
 *
 * Sections (every key is declared once in the table in case.c; `deshell help run` prints it):
 *   [mesh] [geometry] [material] [model] [bc.NAME] [load] [force.NAME] [voltage.NAME] [solver]
 *   [monitor.NAME] [output]
 */
#pragma once
#include "core/ctx.h"
#include "core/params.h"

typedef struct ds_case ds_case;

/* Read a scene: path (may be NULL for --set only), nset assignments "section.key=value".
 * Validates every key and value (errors name file, line, key) and builds mesh and model.
 * Returns DS_OK, DS_ERR_INPUT, DS_ERR_MEMORY, ... */
int ds_case_load(ds_ctx *ctx, const char *path, int nset, const char *const *sets, ds_case **c);
/* ds_case_load with more case files: files[0] is the case file (mesh files are relative to it), the keys
 * of a later file win over an earlier one's, --set wins over all (nfile may be 0: --set only). */
int ds_case_load_files(ds_ctx *ctx, int nfile, const char *const *files, int nset, const char *const *sets,
                       ds_case **c);
void ds_case_destroy(ds_case **c);

/* Run the load path, writing history.csv, solution.h5 and solution.xdmf into outdir, and (unless
 * output.checkpoint = off) the checkpoint restart.bin after every converged step.
 * restart = 1: continue the run in outdir from its checkpoint (the same case and settings; budgets and
 * reporting keys may change, see ds_restart_params_check): later history rows and step groups of a
 * killed run are dropped and the path goes on exactly as the uninterrupted run would have; a completed
 * run is left as it is; without a checkpoint the run starts from the beginning.
 * Returns DS_OK if the requested path completed, DS_STEP_TOO_SMALL / DS_NOT_CONVERGED (> 0) if
 * the solver gave up (converged steps are kept in the output), or a negative error. */
int ds_case_run(ds_ctx *ctx, ds_case *c, const char *outdir, int restart);

/* The problem ds_case_run solves: the shell model or the 3D counterpart (borrowed). */
const struct ds_problem *ds_case_problem(const ds_case *c);
/* The shell model of a loaded scene (borrowed). */
struct ds_model *ds_case_model(ds_case *c);
/* The solver options of a loaded scene ([solver] keys, dof scale from the mesh; borrowed), for
 * programs that drive ds_solve_path themselves (bench/). */
const struct ds_solver_opts *ds_case_solver_opts(const ds_case *c);
/* The mesh of a loaded scene (borrowed). */
const struct ds_mesh *ds_case_mesh(const ds_case *c);

/* deshell's version ("0.1.0") and the build's identity, several lines of text into buf[n] (app/version.c). */
const char *ds_version(void);
void ds_build_info(char *buf, size_t n);

/* The central key table (for help output). */
const ds_keyspec *ds_case_keys(int *n);

/* A group of scene keys for the help text and the scene reference: the central keys (key and value NULL),
 * or the keys of one registry row, selected by key = value ("mesh.generator" = "arc"). */
typedef struct ds_keygroup {
  const char *key;         /* the selecting key, NULL for the central keys */
  const char *value;       /* the row's name */
  const char *help;        /* the row's help (central: a title) */
  const ds_keyspec *keys;
  int nkeys;
} ds_keygroup;
/* The groups in help order: the central keys, then every mesh generator, boundary-condition, load and
 * monitor kind (those without keys too); at most max into g. Returns their number. */
int ds_case_key_groups(ds_keygroup *g, int max);
