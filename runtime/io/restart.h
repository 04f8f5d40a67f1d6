/* runtime/io/restart.h: the checkpoint of a run (path state, committed model state, driver state and the
 * parameters it was made with) as bytes, and the validation of a checkpoint against the case that is to
 * continue it.
 *
 * Layout (native byte order and doubles; a checkpoint is read on the machine that wrote it):
 *   "deshell-restart\n"   16-byte magic
 *   u32 version (1 or 2), u32 0x01020304 (byte order), u32 sizeof(double)
 *   i32 method, nfree, step, target, neg_prev, switched, ncritical, cuts, done, level, ndof, nelem, nY,
 *       params_len, stage, step_off
 *   f64 dl, ds, ds1, psi, tl, lambda, stop_start, stage_end[4]
 *   params_len bytes of parameter text ("section.key=value\n" per effective entry, sorted)
 *   f64 tx[nfree], x[ndof], Y[nelem nY]
 *   version 2 only: i32 phase, u64 nint, u64 ntime, f64 zint[nint], ztime[ntime]
 *   u64 FNV-1a hash of all bytes before it
 * The writer uses version 1 when there is nothing for version 2 to add (phase 0, no internal variables): a
 * run without viscous branches or time integration writes a version 1 file.
 * Phase 1 (a time integration, solver.method = transient): the path fields hold the time step count (step),
 * the cuts and the free dofs; target, level, switched, ncritical and done are 0 and the time integrator's own
 * state (solve/transient.h, ds_time_state_pack) is ztime.
 *
 * The hash detects accidental damage only: anyone can write a file with a matching hash. So the reader
 * trusts nothing in the file: every count, length and offset is checked against the file size and the
 * case (ds_restart_expect) before anything is allocated or copied, all size arithmetic is
 * overflow-checked, every integer of the header is range-checked (the bounds are in ds_restart_unpack),
 * and every double must be finite. A checkpoint that passes describes a state this case's path could
 * have reached: counts that fit the model and the stage, step numbers whose sum and successor fit an
 * int, a path method and load level the stage has. (That the state is the one the run computed is what
 * the history cross-check of the driver adds: ds_output_check_history.)
 */
#pragma once
#include "core/ctx.h"
#include "core/params.h"
#include "solve/solve.h"
#include <stddef.h>
#include <stdint.h>

#define DS_RESTART_MAXSTAGE 4
/* how much longer the stored parameter text may be than the case's (the budget keys that may differ,
 * ds_restart_params_check, with their values) */
#define DS_RESTART_PARAMS_SLACK 4096

typedef struct ds_restart {
  ds_path_state ps;     /* ps.tx [nfree]: borrowed in ds_restart_pack, owned after ds_restart_unpack;
                           the path of the current load stage */
  int level;            /* run driver: load levels reached (in the current stage) */
  double stop_start;    /* run driver: stop monitor at the first step */
  int stage;            /* run driver: current load stage (0 without stages) */
  int step_off;         /* run driver: converged steps of the earlier stages */
  double stage_end[DS_RESTART_MAXSTAGE]; /* run driver: load factor at the end of each earlier stage */
  int ndof, nelem, nY;
  double lambda;        /* committed load factor */
  const double *x;      /* [ndof] committed global dofs (owned after unpack) */
  const double *Y;      /* [nelem][nY] committed element locals (owned after unpack) */
  const char *params;   /* parameter text (ds_restart_params_text; owned after unpack) */
  int phase;            /* run driver: 0 the load path (ps), 1 the time integration (ztime) */
  size_t nint;          /* committed internal variables of the problem (viscous history), 0 if none */
  const double *zint;   /* [nint] (borrowed in pack, owned after unpack) */
  size_t ntime;         /* packed state of the time integrator (phase 1), 0 in phase 0 */
  const double *ztime;  /* [ntime] (borrowed in pack, owned after unpack) */
} ds_restart;

/* What a checkpoint must fit: the case that is to continue it. */
typedef struct ds_restart_expect {
  int ndof, nfree, nelem, nY;          /* the model */
  int nstage;                          /* load stages, 1..DS_RESTART_MAXSTAGE (1 without stages) */
  int method[DS_RESTART_MAXSTAGE];     /* enum ds_path_method of each stage's path */
  int nsteps[DS_RESTART_MAXSTAGE];     /* load levels of each stage's path, >= 1 */
  const char *params;                  /* the case's parameter text (ds_restart_params_text) */
  size_t nint;                         /* the problem's internal variables (0: none) */
  size_t ntime;                        /* the time integrator's packed state in phase 1 (0: not a transient
                                          case, no phase 1 checkpoint fits) */
} ds_restart_expect;

/* Serialise r into a new buffer *buf of *n bytes (ds_free). Returns DS_OK or DS_ERR_MEMORY. */
int ds_restart_pack(ds_ctx *ctx, const ds_restart *r, void **buf, size_t *n);

/* The largest checkpoint e can accept (to refuse a larger file before reading it); SIZE_MAX if that
 * does not fit a size_t. */
size_t ds_restart_size_max(const ds_restart_expect *e);

/* Parse n bytes of a checkpoint read from the file `where` into r (arrays allocated; ds_restart_free),
 * checking it against e in this order: magic, byte order, version, size, hash; then the parameter text
 * (ds_restart_params_check against e->params, so a changed key is reported as such), the model's counts,
 * the stage, method and every other header field, the exact size; then the arrays (finite). The
 * time integrator's state (phase 1) is checked by ds_time_state_unpack.
 * Returns DS_OK, or DS_ERR_INPUT naming the file and what is wrong with it (r is then zeroed, nothing
 * allocated); DS_ERR_MEMORY. */
int ds_restart_unpack(ds_ctx *ctx, const char *where, const void *buf, size_t n, const ds_restart_expect *e,
                      ds_restart *r);

/* Free the arrays of an unpacked checkpoint and zero it. */
void ds_restart_free(ds_ctx *ctx, ds_restart *r);

/* The hash the layout ends with, of the n bytes at p (tools and the fuzz target recompute it). */
uint64_t ds_restart_hash(const void *p, size_t n);

/* The effective parameters of p as sorted "section.key=value\n" lines (new string, ds_free). */
int ds_restart_params_text(ds_ctx *ctx, const ds_params *p, char **text);

/* Check that the parameters now (text of ds_restart_params_text) ask for the run that stored was made
 * with. Keys that only set budgets or reporting (solver.threads, solver.max_steps, solver.max_cuts,
 * solver.max_total_cuts, output.every, output.verbose, time.max_steps) may differ. Returns DS_OK or DS_ERR_INPUT
 * naming the first key that differs, its value now and in the checkpoint `where`. */
int ds_restart_params_check(ds_ctx *ctx, const char *where, const char *stored, const char *now);
