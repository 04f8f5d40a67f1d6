/* runtime/deshell.h: the public C interface of the deshell library (libdeshell): load a scene, run its
 * load path, read the results back.
 *
 * This is the one installed header and the only one a program outside deshell includes; everything else in
 * runtime/ is internal and may change. Build against the installed library with
 *   cc prog.c $(pkg-config --cflags --libs deshell)
 *
 * A complete program (error handling shortened; examples/run_case.c is the full version):
 *
 *   ds_ctx *ctx;  ds_case *c;  ds_results *r;
 *   ds_ctx_create(&ctx);
 *   const char *set[] = {"load.V=20000"};
 *   if (ds_case_load(ctx, "cases/arc.ini", 1, set, &c) || ds_case_run(ctx, c, "out/arc", 0))
 *     fprintf(stderr, "%s\n", ds_ctx_message(ctx));
 *   ds_results_open(ctx, "out/arc", &r);
 *   const double *V = ds_results_column(r, ds_results_column_index(r, "V"));
 *   ...
 *   ds_results_destroy(&r);  ds_case_destroy(&c);  ds_ctx_destroy(&ctx);
 *
 * Conventions (all functions):
 * - Every function that can fail takes the context first and returns a status (ds_status): 0 success,
 *   negative an error (the run cannot go on), positive a numerical outcome (the solver gave up). The
 *   message is then in ds_ctx_message(ctx): its first line is what `deshell` prints after "deshell: error:",
 *   later lines are the call trace.
 * - Objects are made by X_create / X_load / X_open into an *out pointer owned by the caller, and freed by
 *   X_destroy(&p), which accepts NULL or a pointer to NULL and leaves NULL.
 * - Pointers returned by getters are borrowed: valid until the object is destroyed.
 * - Units are SI (m, Pa, V, F/m, kg/m^3), as in the scene files.
 * - A context and the objects made with it belong to one thread. Run scenes side by side in separate
 *   processes, not threads: HDF5 and Gmsh, which the library calls, are not thread-safe. The library
 *   keeps no process state of its own; ds_ctx_create switches GSL's error handler off.
 */
#pragma once
#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Version of this interface: incremented when a declaration below changes incompatibly. */
#define DESHELL_API_VERSION 1

/* ---- status codes -------------------------------------------------------------------------- */

/* Status codes returned by every fallible deshell routine (the sign matters, see above). */
typedef enum ds_status {
  DS_OK = 0,
  DS_ERR_INPUT = -1,      /* bad input: case file, key value, argument (deshell exits with 2) */
  DS_ERR_MEMORY = -2,     /* allocation failed or size overflow */
  DS_ERR_IO = -3,         /* read/write failure */
  DS_ERR_LIBRARY = -4,    /* an external library reported an error */
  DS_ERR_INTERNAL = -5,   /* a bug: violated invariant */
  DS_NOT_CONVERGED = 1,   /* iteration did not converge (deshell exits with 3 for any positive status) */
  DS_NOT_POSDEF = 2,      /* matrix not positive definite */
  DS_DOMAIN = 3,          /* a point left the model's domain (J <= 0, Gent lock-up, ...) */
  DS_STEP_TOO_SMALL = 4,  /* load step cut below its minimum */
  DS_UNSTABLE = 5         /* the path reached an unstable state where it was told to stop */
} ds_status;

/* Name of a status code ("DS_ERR_INPUT", ...), a static string. */
const char *ds_status_name(int code);

/* ---- the context ---------------------------------------------------------------------------- */

/* The run context: the recorded error (first message and call trace), the log stream and verbosity. */
typedef struct ds_ctx ds_ctx;

/* Create a context (log stream stderr, verbosity 1 = warnings, no error recorded).
 * [out] *ctx  new context, owned by the caller (ds_ctx_destroy).
 * Returns DS_OK or DS_ERR_MEMORY (then *ctx = NULL). */
int ds_ctx_create(ds_ctx **ctx);
/* Destroy a context; accepts NULL or a pointer to NULL, leaves *ctx = NULL. */
void ds_ctx_destroy(ds_ctx **ctx);
/* The recorded error message with its trace lines ("" if none); borrowed, valid until the context changes. */
const char *ds_ctx_message(const ds_ctx *ctx);
/* The status of the recorded error (DS_OK if none). */
int ds_ctx_status(const ds_ctx *ctx);
/* Forget the recorded error. */
void ds_ctx_clear(ds_ctx *ctx);
/* Log stream (borrowed, never closed; NULL: no log) and verbosity: 0 nothing, 1 warnings (default),
 * 2 what a run does and finds (the step lines and the summary `deshell run` prints), 3 details. */
void ds_ctx_set_log(ds_ctx *ctx, FILE *stream);
void ds_ctx_set_verbosity(ds_ctx *ctx, int verbosity);
int ds_ctx_verbosity(const ds_ctx *ctx);

/* ---- scenes ----------------------------------------------------------------------------------- */

/* A loaded scene: mesh, model, boundary conditions, loads, solver options, monitors, output settings. */
typedef struct ds_case ds_case;

/* Read a scene file and build its problem.
 * [in] path   the case file (INI, as for `deshell run`; mesh files are relative to it); NULL: only sets
 * [in] nset, sets[nset]  assignments "section.key=value", as `--set` (applied after the file; borrowed)
 * [out] *c    the scene, owned by the caller (ds_case_destroy)
 * Every key and value is checked; an error names the file, line and key.
 * Returns DS_OK, DS_ERR_INPUT, DS_ERR_MEMORY, DS_ERR_IO, DS_ERR_LIBRARY. */
int ds_case_load(ds_ctx *ctx, const char *path, int nset, const char *const *sets, ds_case **c);
void ds_case_destroy(ds_case **c);

/* Follow the scene's load path and write its output folder (docs/output.md): history.csv, solution.h5,
 * solution.xdmf and, unless output.checkpoint = off, the checkpoint restart.bin.
 * [in] outdir   the output folder (created if missing; an older run's files in it are replaced)
 * [in] restart  1: continue the run in outdir from its checkpoint (as `deshell run --restart`); 0: start
 * A scene is run once: load it again for another run.
 * Returns DS_OK when the path completed; a positive status when the solver gave up (the converged steps
 * are in outdir); a negative error. */
int ds_case_run(ds_ctx *ctx, ds_case *c, const char *outdir, int restart);

/* ---- the problem a scene solves --------------------------------------------------------------- */

/* The discrete problem of a loaded scene: the shell model, or its 3D counterpart (model.solid = 3d). */
typedef struct ds_problem ds_problem;

/* The scene's problem (borrowed, valid while the scene lives); its state is the current one: the reference
 * state after ds_case_load, the last converged step after ds_case_run. */
const ds_problem *ds_case_problem(const ds_case *c);
/* "shell" or "solid" (static string). */
const char *ds_problem_name(const ds_problem *p);
/* Number of free global unknowns (after condensation of the element-local ones). */
int ds_problem_nfree(const ds_problem *p);
/* The load factor of the current state. */
double ds_problem_lambda(const ds_problem *p);
/* The midsurface nodes: their number, reference coordinates [nnode][3] and displacements [nnode][3] in the
 * current state (m; borrowed, the displacements change with the state). */
int ds_problem_nnode(const ds_problem *p);
const double *ds_problem_nodes(const ds_problem *p);
const double *ds_problem_displacement(const ds_problem *p);

/* Quantities of ds_problem_point_value (the monitor components of the scene files). */
enum ds_component {
  DS_COMP_UX = 0,         /* displacement components [m] */
  DS_COMP_UY = 1,
  DS_COMP_UZ = 2,
  DS_COMP_UR = 3,         /* displacement along X/|X|, radial from the origin [m] (scene files: ur) */
  DS_COMP_URHO = 4,       /* displacement radial from the z axis [m] (scene files: urho) */
  DS_COMP_LAM = 5         /* thickness stretch [1] */
};
/* The component comp (enum ds_component) at the midsurface node nearest to the point pt[3] [m]:
 * *v. Returns DS_OK or DS_ERR_INPUT. */
int ds_problem_point_value(ds_ctx *ctx, const ds_problem *p, const double pt[3], int comp, double *v);

/* ---- results of a run ------------------------------------------------------------------------- */

/* A run's output folder read back: the history (every column of history.csv, in memory) and the fields
 * of solution.h5 (read on request). Works on any finished, failed or killed run's folder. */
typedef struct ds_results ds_results;

/* Read outdir/history.csv (and check that outdir/solution.h5 exists).
 * [out] *r  owned by the caller (ds_results_destroy).
 * Returns DS_OK, DS_ERR_INPUT (no such run, a malformed history: the message names file and line),
 * DS_ERR_MEMORY. */
int ds_results_open(ds_ctx *ctx, const char *outdir, ds_results **r);
void ds_results_destroy(ds_results **r);
/* Number of history rows (converged steps) and columns. */
int ds_results_rows(const ds_results *r);
int ds_results_columns(const ds_results *r);
/* Name of column j (0 <= j < columns; NULL outside), and the index of a named column (-1 if none). */
const char *ds_results_column_name(const ds_results *r, int j);
int ds_results_column_index(const ds_results *r, const char *name);
/* The values of column j, [rows] (borrowed; NULL for j outside). Non-finite entries are NaN / +-inf. */
const double *ds_results_column(const ds_results *r, int j);
/* The steps whose fields are saved in solution.h5, ascending: their number, and the i-th (0 <= i < n;
 * -1 outside). A step number is the history's column "step". */
int ds_results_saved_steps(const ds_results *r);
int ds_results_saved_step(const ds_results *r, int i);
/* Shape of a field of a saved step: n rows (nodes or cells) of ncomp components (1 for a scalar field).
 * step 0 names the mesh: "geometry" (reference coordinates [nnode][3]) and "topology" (0-based
 * connectivity [nelem][nodes per element]). Returns DS_OK or DS_ERR_INPUT (no such step or field). */
int ds_results_field_shape(ds_ctx *ctx, const ds_results *r, int step, const char *name, size_t *n,
                           size_t *ncomp);
/* Read that field into buf[n * ncomp] (row-major, as doubles; the topology's indices too), nbuf the size
 * of buf in doubles. Returns DS_OK, DS_ERR_INPUT (no such field, nbuf too small), DS_ERR_IO. */
int ds_results_field_read(ds_ctx *ctx, const ds_results *r, int step, const char *name, double *buf,
                          size_t nbuf);

#ifdef __cplusplus
}
#endif
