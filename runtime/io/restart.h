/* runtime/io/restart.h: the checkpoint of a run (path state, committed model state, driver state and the
 * parameters it was made with) as bytes, and the check that a restart asks for the same run.
 *
 * Layout (native byte order and doubles; a checkpoint is read on the machine that wrote it):
 *   "deshell-restart\n"   16-byte magic
 *   u32 version (2), u32 0x01020304 (byte order), u32 sizeof(double)
 *   i32 method, nfree, step, target, neg_prev, switched, ncritical, cuts, done, level, ndof, nelem, nY,
 *       params_len, stage, step_off
 *   f64 dl, ds, ds1, psi, tl, lambda, stop_start, stage_end[4]
 *   params_len bytes of parameter text ("section.key=value\n" per effective entry, sorted)
 *   f64 tx[nfree], x[ndof], Y[nelem nY]
 *   (version 2) i32 phase, u64 nint, f64 zint[nint], u64 ntime, f64 ztime[ntime]
 *   u64 FNV-1a hash of all bytes before it
 * Version 1 files (no internal variables, no time integration) are read as well.
 * A truncated, corrupted or foreign file is refused with a message naming it (the writer replaces the
 * file atomically, so that only happens if something else wrote it).
 */
#pragma once
#include "core/ctx.h"
#include "core/params.h"
#include "solve/solve.h"
#include <stddef.h>

#define DS_RESTART_MAXSTAGE 4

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
  const double *zint;   /* [nint] (owned after unpack) */
  size_t ntime;         /* packed state of the time integrator (solve/transient.h), 0 if none */
  const double *ztime;  /* [ntime] (owned after unpack) */
} ds_restart;

/* Serialise r into a new buffer *buf of *n bytes (ds_free). Returns DS_OK or DS_ERR_MEMORY. */
int ds_restart_pack(ds_ctx *ctx, const ds_restart *r, void **buf, size_t *n);

/* Parse n bytes of a checkpoint read from the file `where` into r (arrays allocated; ds_restart_free).
 * Returns DS_OK or DS_ERR_INPUT naming the file and what is wrong with it. */
int ds_restart_unpack(ds_ctx *ctx, const char *where, const void *buf, size_t n, ds_restart *r);

/* Free the arrays of an unpacked checkpoint and zero it. */
void ds_restart_free(ds_ctx *ctx, ds_restart *r);

/* The effective parameters of p as sorted "section.key=value\n" lines (new string, ds_free). */
int ds_restart_params_text(ds_ctx *ctx, const ds_params *p, char **text);

/* Check that the parameters now (text of ds_restart_params_text) ask for the run that stored was made
 * with. Keys that only set budgets or reporting (solver.threads, solver.max_steps, solver.max_cuts,
 * solver.max_total_cuts, output.every, output.verbose) may differ. Returns DS_OK or DS_ERR_INPUT
 * naming the first key that differs, its value now and in the checkpoint `where`. */
int ds_restart_params_check(ds_ctx *ctx, const char *where, const char *stored, const char *now);
