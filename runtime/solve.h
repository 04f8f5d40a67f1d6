/* runtime/solve.h: nonlinear solution of the condensed shell system: Newton's method with
 * CHOLMOD (UMFPACK fallback), load stepping with automatic step reduction (FORMULATION §7).
 *
 * Load control: the load factor runs from 0 to lambda_end through nsteps target levels
 * lambda_i = i lambda_end / nsteps; each level is reached by one or more sub-steps: a failed
 * sub-step (Newton not converged, a point outside the model's domain, a singular block, NaN) is
 * undone and retried with half the increment, at most max_cuts times in a row; after a sub-step
 * that converged in few iterations the increment grows again (never past the next target).
 * Newton convergence: ||r||_2 <= rtol rref (rref = max(||r_1||, lambda_end ||dr/dlambda||)) or
 * ||r||_2 <= atol, together with ||dx||_inf <= xtol (max |x| + xscale); or, when the residual sits
 * on its round-off floor eps |K| |x| above rtol rref, an increment below xtol (max|x| + xscale)
 * with ||r|| <= sqrt(rtol) rref.

 */
#pragma once
#include "ctx.h"
#include "model.h"

typedef struct ds_solver_opts {
  int nsteps;          /* target load levels (default 10) */
  double lambda_end;   /* final load factor (default 1) */
  double rtol;         /* relative residual tolerance (default 1e-9) */
  double atol;         /* absolute residual tolerance (default 1e-13) [N] */
  double xtol;         /* increment tolerance relative to the dof scale (default 1e-9) */
  double xscale;       /* dof scale for xtol (default: set from the mesh size) */
  int maxit;           /* Newton iterations per sub-step (default 25) */
  int max_cuts;        /* successive step halvings before giving up (default 10) */
  int verbose;         /* log every Newton iteration */
} ds_solver_opts;

void ds_solver_opts_default(ds_solver_opts *o);

/* Result of one converged sub-step, passed to the callback. */
typedef struct ds_step_info {
  int step;            /* converged sub-step number, 1, 2, ... */
  double lambda;       /* load factor */
  int newton_its;      /* Newton iterations */
  double residual;     /* final ||r||_2 */
  double wall;         /* wall seconds of this sub-step */
  int at_target;       /* 1 if lambda is one of the target levels */
  int factor_kind;     /* enum ds_sparse_factor_kind of the last factorisation */
} ds_step_info;

/* Called after every converged sub-step (after ds_model_commit). Return nonzero to stop. */
typedef int (*ds_step_fn)(void *user, ds_model *m, const ds_step_info *info);

typedef struct ds_solve_stats {
  int steps, cuts, newton_total, factorizations, lu_fallbacks;
  double wall_assemble, wall_factor, wall_solve, wall_total;
  double lambda_reached;
} ds_solve_stats;

/* Follow the load path. Returns DS_OK when lambda_end was reached; DS_STEP_TOO_SMALL (> 0) if
 * max_cuts successive cuts failed (the model is left at the last converged state); a negative
 * error for fatal problems; or the callback's nonzero value. */
int ds_solve_load_path(ds_ctx *ctx, ds_model *m, const ds_solver_opts *o, ds_step_fn cb, void *user,
                       ds_solve_stats *st);
