/* tests/t531_creep_uniform.c: creep of a free plate under a voltage step (cases/creep_uniform.ini, uniform
 * equibiaxial state) with one and two viscous branches, every history row against the exact solution of its
 * ODE system, and the observed order of the time schemes.
 *
 * Exact solution. The state is C = diag(s^2, s^2, s^-4) with every branch c_b = C_v,b^-1 = diag(v_b, v_b, v_b^-2);
 * the free edges make the energy per unit volume
 *     W = Psi_eq(I1, I2) + sum_b Psi_b(I1e_b, I2e_b) - eps/2 (V/t)^2 s^4,  I1 = 2 s^2 + s^-4, I2 = s^4 + 2 s^-2,
 *     I1e = 2 s^2 v + s^-4 v^-2,  I2e = s^4 v^2 + 2 s^-2 v^-1
 * stationary in s (the electric term is -eps/2 J E3^2/lam^2 with J = 1, lam = s^-2, E3 = V/t), and each branch
 * follows the evolution law of derive/visco.py written out for this state,
 *     dv/dt = -(2/eta)[Psi_1 v^2 s^2 + Psi_2 (I1e v^2 s^2 - v^3 s^4) - (Psi_1 I1e + 2 Psi_2 I2e) v / 3],
 * eta = tau (mu1 + mu2), v(0) = 1 (a differential-algebraic system of index 1). GSL integrates it (rk8pd, 1e-12
 * relative and absolute), with s solved from dW/ds = 0 by Newton to round-off at every evaluation; s(0) is the
 * instantaneous response to the step, which the scene's static path reaches with the internal variables frozen.
 * The shell (K = 2, coupled field) represents the uniform state exactly, so what is left is the time
 * discretisation and the Newton tolerances (~1e-9).
 *
 * Checks (fixed steps dt = 1/10, 1/20, 1/40, 1/80 s; neo-Hooke branch mu_b = 50 kPa, tau = 1 s; a second,
 * Mooney-Rivlin branch 20 + 10 kPa, tau = 0.25 s; t_end = 2 s):
 *   - at the finest step of the trapezoidal rule every row (the static path's last and the time steps') within
 *     1e-6 in s of the exact solution at its time (measured 1.5e-8 and 1.4e-7);
 *   - the error at t_end: observed orders (last two ratios) within 0.1 of 1 for implicit Euler and of 2 for the
 *     trapezoidal rule (measured 0.993-0.999 and 1.991-1.999);
 *   - the thickness stretch of every row is s^-2 to 1e-9 (incompressibility of the uniform state).
 * TEST_TIMEOUT: 900
 */
#include "testcase.h"
#include "testutil.h"
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

typedef struct {
  double mu;                /* equilibrium neo-Hooke */
  int nb;
  double m1[2], m2[2], tau[2];
  double E;                 /* V / t [V/m] */
  double eps;
  double s;                 /* the last s solved (Newton's start) */
} dae;

/* dW/ds and d2W/ds2 at (s, v) */
static void dW(const dae *d, double s, const double *v, double *g, double *h)
{
  const double e2 = d->eps * d->E * d->E;
  *g = d->mu * (2 * s - 2 * pow(s, -5)) - 2 * e2 * s * s * s;
  *h = d->mu * (2 + 10 * pow(s, -6)) - 6 * e2 * s * s;
  for (int b = 0; b < d->nb; b++) {
    const double V = v[b], P1 = 0.5 * d->m1[b], P2 = 0.5 * d->m2[b];
    const double dI1 = 4 * s * V - 4 * pow(s, -5) / (V * V), ddI1 = 4 * V + 20 * pow(s, -6) / (V * V);
    const double dI2 = 4 * s * s * s * V * V - 4 * pow(s, -3) / V, ddI2 = 12 * s * s * V * V + 12 * pow(s, -4) / V;
    *g += P1 * dI1 + P2 * dI2;
    *h += P1 * ddI1 + P2 * ddI2;
  }
}

static int solve_s(dae *d, const double *v, double *s)
{
  double x = d->s;
  for (int it = 0; it < 60; it++) {
    double g, h;
    dW(d, x, v, &g, &h);
    const double dx = -g / h;
    x += dx;
    if (fabs(dx) < 1e-15 * x)
      break;
  }
  if (!isfinite(x))
    return -1;
  *s = d->s = x;
  return 0;
}

static int rhs(double t, const double v[], double f[], void *p)
{
  (void)t;
  dae *d = p;
  double s;
  if (solve_s(d, v, &s))
    return GSL_EBADFUNC;
  const double s2 = s * s;
  for (int b = 0; b < d->nb; b++) {
    const double V = v[b];
    const double I1 = 2 * s2 * V + 1.0 / (s2 * s2 * V * V), I2 = s2 * s2 * V * V + 2.0 / (s2 * V);
    const double P1 = 0.5 * d->m1[b], P2 = 0.5 * d->m2[b], eta = d->tau[b] * (d->m1[b] + d->m2[b]);
    f[b] = -(2 / eta) * (P1 * V * V * s2 + P2 * (I1 * V * V * s2 - V * V * V * s2 * s2) - (P1 * I1 + 2 * P2 * I2) * V / 3);
  }
  return GSL_SUCCESS;
}

/* the exact s at the increasing times t[n] */
static int exact(dae *d, int n, const double *t, double *s)
{
  gsl_odeiv2_system sys = {rhs, NULL, (size_t)d->nb, d};
  gsl_odeiv2_driver *dr = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-4, 1e-12, 1e-12);
  double v[2] = {1, 1}, tc = 0;
  d->s = 1.0;
  int rc = solve_s(d, v, &s[0]);
  for (int i = 0; i < n && !rc; i++) {
    if (t[i] > tc)
      rc = gsl_odeiv2_driver_apply(dr, &tc, t[i], v);
    if (!rc)
      rc = solve_s(d, v, &s[i]);
  }
  gsl_odeiv2_driver_free(dr);
  return rc;
}

/* run the scene: scheme euler|trapezoidal, nb branches, fixed step dt; max |s_h - s| over the rows, the error at
 * t_end and the worst |lam - s^-2| */
static int run(dae *d, const char *scheme, double dt, double *emax, double *eend, double *elam, int *rows)
{
  char b1[64], b2[64], out[256], msg[2048];
  snprintf(b1, sizeof b1, "time.internal=%s", scheme);
  snprintf(b2, sizeof b2, "time.dt=%.17g", dt);
  const char *sets[12] = {b1, b2, "time.adapt=off", "time.end=2", "output.every=0", "output.checkpoint=off"};
  int ns = 6;
  if (d->nb == 2) {
    sets[ns++] = "viscous.b2.law=mooneyrivlin";
    sets[ns++] = "viscous.b2.mu1=2e4";
    sets[ns++] = "viscous.b2.mu2=1e4";
    sets[ns++] = "viscous.b2.tau=0.25";
  }
  snprintf(out, sizeof out, "/tmp/deshell_t531_%d", (int)getpid());
  tc_hist h = {0};
  int rc = tc_run("cases/creep_uniform.ini", ns, sets, out, &h, msg, sizeof msg);
  TCHECK(rc == 0, "%s dt = %g, %d branches: run failed (%d): %s", scheme, dt, d->nb, rc, msg);
  *emax = *eend = *elam = NAN;
  if (rc == 0) {
    TCHECK(tc_col(&h, "time") >= 0 && tc_col(&h, "stretch") >= 0 && tc_col(&h, "lam") >= 0, "history columns");
    double *t = calloc((size_t)h.nrow, sizeof(double)), *s = calloc((size_t)h.nrow, sizeof(double));
    int nt = 0, r0 = -1;
    for (int i = 0; i < h.nrow; i++)
      if (tc_get(&h, i, "lambda") == 1.0) { /* the static path's last row and the time steps */
        if (r0 < 0)
          r0 = i;
        t[nt++] = tc_get(&h, i, "time");
      }
    TCHECK(nt > 1 && exact(d, nt, t, s) == 0, "reference");
    *emax = *elam = 0;
    for (int i = 0; i < nt; i++) {
      const double sh = tc_get(&h, r0 + i, "stretch"), lam = tc_get(&h, r0 + i, "lam");
      const double e = fabs(sh - s[i]);
      *emax = isfinite(e) ? fmax(*emax, e) : INFINITY;
      *elam = fmax(*elam, isfinite(lam) ? fabs(lam - 1 / (sh * sh)) : INFINITY);
    }
    *eend = fabs(tc_get(&h, r0 + nt - 1, "stretch") - s[nt - 1]);
    TCHECK(fabs(t[nt - 1] - 2.0) < 1e-12, "last row at t = %.17g", t[nt - 1]);
    *rows = nt;
    free(t);
    free(s);
  }
  free(h.v);
  tc_rmdir(out);
  return rc;
}

int main(void)
{
  dae d = {1e5, 1, {5e4, 2e4}, {0, 1e4}, {1.0, 0.25}, 25000 / 1e-3, 4e-11, 1};
  for (int nb = 1; nb <= 2; nb++) {
    d.nb = nb;
    const char *schemes[2] = {"euler", "trapezoidal"};
    for (int sc = 0; sc < 2; sc++) {
      double e[4], emax = NAN, elam = NAN;
      int rows = 0;
      for (int k = 0; k < 4; k++) {
        run(&d, schemes[sc], 0.1 / (1 << k), &emax, &e[k], &elam, &rows);
        e[k] = fmax(e[k], 1e-300);
        TCHECK(elam <= 1e-9, "%d branches: thickness stretch off s^-2 by %.3e", nb, elam);
      }
      printf("%d branch%s, %-11s dt = 1/80 s: %d rows, max |s - s_exact| over the rows %.3e\n", nb, nb > 1 ? "es" : "",
             schemes[sc], rows, emax);
      if (sc == 1)
        TCHECK(emax <= 1e-6, "%d branches: a history row is %.3e off the exact solution", nb, emax);
      const double p1 = log2(e[0] / e[1]), p2 = log2(e[1] / e[2]), p3 = log2(e[2] / e[3]);
      const double order = sc ? 2.0 : 1.0;
      printf("%d branch%s, %-11s error at t_end, dt = 1/10 .. 1/80 s: %.3e %.3e %.3e %.3e, orders %.3f %.3f %.3f\n", nb,
             nb > 1 ? "es" : "", schemes[sc], e[0], e[1], e[2], e[3], p1, p2, p3);
      TCHECK(fabs(p2 - order) < 0.1 && fabs(p3 - order) < 0.1, "%d branches, %s: orders %.3f %.3f (expected %g)", nb,
             schemes[sc], p2, p3, order);
    }
  }
  return tdone();
}
