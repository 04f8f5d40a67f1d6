/* runtime/solve.c: Newton's method on the condensed system and load stepping with step cutting. */
#include "solve.h"
#include <math.h>
#include <string.h>
#include <time.h>

static double now(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

void ds_solver_opts_default(ds_solver_opts *o)
{
  memset(o, 0, sizeof *o);
  o->nsteps = 10;
  o->lambda_end = 1.0;
  o->rtol = 1e-9;
  o->atol = 1e-13;
  o->xtol = 1e-9;
  o->xscale = 0.0;
  o->maxit = 25;
  o->max_cuts = 10;
}

static double norm2(int n, const double *v)
{
  double s = 0;
  for (int i = 0; i < n; i++)
    s += v[i] * v[i];
  return sqrt(s);
}

/* Newton at fixed lambda from the current state. Returns DS_OK, or > 0 on failure (state dirty).
 * Convergence: ||r|| <= rtol rref (rref = max(||r_1||, lambda_end ||dr/dlambda||): the residual at
 * the first iteration or the scale of the full load, whichever is larger, so that tiny sub-steps
 * are not asked to go below round-off) or ||r|| <= atol, and the last increment
 * ||dx||_inf <= xtol (max |x| + xscale). */
static int newton(ds_ctx *ctx, ds_model *m, const ds_solver_opts *o, double *r, double *rl, double *dx, int *its,
                  double *res, ds_solve_stats *st, int *fkind, double *scale)
{
  const int n = ds_model_nfree(m);
  ds_sparse *A = ds_model_matrix(m);
  double rref = 0, prev_dmax = INFINITY;
  const double *x = ds_model_x(m);
  for (int it = 1; it <= o->maxit + 1; it++) {
    double t0 = now();
    int rc = ds_model_assemble(m, r, it == 1 ? rl : NULL, 1);
    st->wall_assemble += now() - t0;
    if (rc)
      return rc;
    double rn = norm2(n, r);
    if (!isfinite(rn))
      return ds_error(ctx, DS_NOT_CONVERGED, __FILE__, __LINE__, __func__, "residual is not finite");
    if (it == 1)
      rref = fmax(rn, o->lambda_end * norm2(n, rl));
    double xmax = 0;
    for (int d = 0; d < ds_model_ndof(m); d++)
      xmax = fmax(xmax, fabs(x[d]));
    /* strict: residual reduced by rtol and the last increment small; or the increment is below
     * xtol (max|x| + xscale) and the residual within sqrt(rtol) of the reference: the residual's
     * round-off floor is eps |K| |x|, which for stiff membranes can exceed rtol rref */
    const int small_dx = prev_dmax <= o->xtol * (xmax + o->xscale);
    const int conv_r = rn <= o->rtol * rref || rn <= o->atol;
    const int floor_r = rn <= sqrt(o->rtol) * rref && small_dx;
    if ((conv_r && (small_dx || rn <= o->atol)) || floor_r) {
      *its = it - 1;
      *res = rn;
      return DS_OK;
    }
    if (it > o->maxit)
      break;
    /* symmetric diagonal scaling D A D (D = diag(A)^-1/2): displacements and edge rotations
     * differ in stiffness by (R/t)^2 and more for thin shells; the factorisation of the equilibrated
     * matrix is far more accurate, and a congruence keeps the inertia */
    {
      const int *Ap, *Ai;
      double *Ax;
      ds_sparse_csc(A, &Ap, &Ai, &Ax);
      for (int j = 0; j < n; j++) {
        double dj = Ax[Ap[j + 1] - 1]; /* the diagonal is the last entry of its column */
        scale[j] = dj > 0 ? 1.0 / sqrt(dj) : (dj < 0 ? 1.0 / sqrt(-dj) : 1.0);
      }
      for (int j = 0; j < n; j++)
        for (int p = Ap[j]; p < Ap[j + 1]; p++)
          Ax[p] *= scale[Ai[p]] * scale[j];
      for (int i = 0; i < n; i++)
        r[i] *= scale[i];
    }
    t0 = now();
    rc = ds_sparse_factor(A);
    st->factorizations++;
    if (rc == DS_NOT_POSDEF) {
      ds_ctx_clear(ctx);
      rc = ds_sparse_factor_lu(A);
      st->lu_fallbacks++;
    }
    st->wall_factor += now() - t0;
    if (rc)
      return rc;
    *fkind = ds_sparse_factor_kind(A);
    t0 = now();
    rc = ds_sparse_solve(A, r, dx);
    st->wall_solve += now() - t0;
    if (rc)
      return rc;
    double dmax = 0;
    for (int i = 0; i < n; i++) {
      dx[i] = -dx[i] * scale[i];
      dmax = fmax(dmax, fabs(dx[i]));
    }
    if (!isfinite(dmax))
      return ds_error(ctx, DS_NOT_CONVERGED, __FILE__, __LINE__, __func__, "Newton increment is not finite");
    if (o->verbose)
      ds_log(ctx, DS_LOG_INFO, "    newton %2d  |r| = %.3e (ref %.3e)  |dx| = %.3e", it, rn, rref, dmax);
    ds_model_update(m, dx, 0.0);
    prev_dmax = dmax;
  }
  return ds_error(ctx, DS_NOT_CONVERGED, __FILE__, __LINE__, __func__, "Newton did not converge in %d iterations",
                  o->maxit);
}

int ds_solve_load_path(ds_ctx *ctx, ds_model *m, const ds_solver_opts *o, ds_step_fn cb, void *user,
                       ds_solve_stats *st)
{
  memset(st, 0, sizeof *st);
  const int n = ds_model_nfree(m);
  double *r = ds_malloc(ctx, (size_t)n, sizeof(double)), *dx = ds_malloc(ctx, (size_t)n, sizeof(double));
  double *rl = ds_malloc(ctx, (size_t)n, sizeof(double)), *scale = ds_malloc(ctx, (size_t)n, sizeof(double));
  if (!r || !dx || !rl || !scale) {
    ds_free(ctx, r);
    ds_free(ctx, dx);
    ds_free(ctx, rl);
    ds_free(ctx, scale);
    return DS_ERR_MEMORY;
  }
  const double t_start = now();
  const double dnom = o->lambda_end / o->nsteps;
  double lam = ds_model_lambda(m), dl = dnom;
  int target = 1, cuts = 0, step = 0, rc = DS_OK;
  while (target <= o->nsteps) {
    const double lt = target * dnom;
    if (lam + dl > lt - 1e-12 * fabs(dnom))
      dl = lt - lam;
    double t0 = now();
    ds_model_set_lambda(m, lam + dl);
    int its = 0, fk = 0;
    double res = 0;
    int nrc = newton(ctx, m, o, r, rl, dx, &its, &res, st, &fk, scale);
    if (nrc < 0 && nrc != DS_ERR_INPUT) {
      rc = nrc;
      break;
    }
    if (nrc != 0) {
      /* cut and retry from the last converged state */
      ds_log(ctx, DS_LOG_INFO, "  step to lambda = %.6g failed (%s); cutting the increment to %.3g", lam + dl,
             ds_ctx_message(ctx), 0.5 * dl);
      ds_ctx_clear(ctx);
      ds_model_restore(m);
      st->cuts++;
      if (++cuts > o->max_cuts) {
        rc = ds_error(ctx, DS_STEP_TOO_SMALL, __FILE__, __LINE__, __func__,
                      "load step cut %d times in a row at lambda = %.6g: giving up", o->max_cuts, lam);
        break;
      }
      dl *= 0.5;
      continue;
    }
    int crc = ds_model_commit(m);
    if (crc) {
      rc = crc;
      break;
    }
    cuts = 0;
    lam += dl;
    step++;
    st->steps++;
    st->newton_total += its;
    int at_target = fabs(lam - lt) <= 1e-12 * fabs(dnom);
    if (at_target) {
      lam = lt;
      target++;
    }
    ds_step_info info = {step, lam, its, res, now() - t0, at_target, fk};
    ds_log(ctx, DS_LOG_INFO, "step %4d  lambda = %-12.6g newton %2d  |r| = %.2e  %.3f s", step, lam, its, res,
           info.wall);
    if (cb) {
      int cr = cb(user, m, &info);
      if (cr) {
        rc = cr;
        break;
      }
    }
    /* grow the increment after an easy step, up to the nominal one */
    if (its <= 4 && dl < dnom)
      dl = fmin(dnom, 2.0 * dl);
  }
  st->lambda_reached = ds_model_lambda(m);
  st->wall_total = now() - t_start;
  ds_free(ctx, r);
  ds_free(ctx, dx);
  ds_free(ctx, rl);
  ds_free(ctx, scale);
  return rc;
}
