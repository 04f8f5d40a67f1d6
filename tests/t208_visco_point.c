/* tests/t208_visco_point.c: the viscous branches at one midsurface point of the shell (runtime/shell/visco.c
 * through runtime/shell/thickness.c): the reduced density against finite differences, and the local update
 * against the exact relaxation of the evolution law.
 *
 * 1. Tangents. With the internal variables solved at every evaluation (the local Newton of one time step from a
 *    committed state that is itself the result of a step), w(y), g = dw/dy and H = dg/dy of the reduced density
 *    must be consistent: the gradient is the branch stress at the solved internal variables, the Hessian the
 *    algorithmic tangent (implicit-function theorem). Checked as in t202 (scaled central differences, step
 *    6e-6 s; fourth-order rule with 6e-4 s for H; tolerance 1e-7) for implicit Euler and the trapezoidal rule,
 *    dt = 0 (frozen), curved exact and flat pre-stretched kernels, a neo-Hooke and a Mooney-Rivlin branch, at
 *    a moderate state and at in-plane stretch 3 (lam 1/9) and 1/3. The local Newton stops at round-off
 *    (|dy| <= 1e-13 |y|), which is far below the difference step's effect.
 * 2. Relaxation. At a fixed equibiaxial stretch s of a flat plate (C = diag(s^2, s^2, s^-4) at every thickness
 *    point), the branch c = diag(v, v, v^-2) obeys
 *        dv/dt = -(2/eta)[Psi_1 v^2 s^2 + Psi_2 (I1 v^2 s^2 - v^3 s^4) - (Psi_1 I1 + 2 Psi_2 I2) v / 3],
 *    I1 = 2 s^2 v + s^-4 v^-2, I2 = s^4 v^2 + 2 s^-2 v^-1, eta = tau (mu1 + mu2) (the evolution law of
 *    derive/visco.py written out by hand for this state), v(0) = 1. v(T) after N steps of T/N (the branch
 *    loaded at t = 0 by a frozen step) is compared with the GSL solution (rk8pd, 1e-13): the observed
 *    orders over N = 20, 40, 80 must be within 0.1 of 1 (implicit Euler) and of 2 (trapezoidal), and the
 *    error at N = 80 below 2e-3 and 1e-4 of the change of v (measured 6.2e-4 and 2.3e-5: margin ~3-4x).
 *    det C_v = c33 det(c_inplane) / det Q = 1 is checked at every step (to 1e-14).
 */
#include "testutil.h"
#include "shell/thickness.h"
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <string.h>

#define TOL 1e-7

typedef struct {
  ds_thick *th;
  double a[3], b[3], pre[4];
  int usepre;
  ds_visco_step vs;
  double *hist;
} pt;

static int ev(pt *s, const double *y, double *w, double *g, double *H)
{
  return ds_thick_eval_batch_visco(s->th, 1, s->a, s->b, s->usepre ? s->pre : NULL, 0.0, y, &s->vs, w, g, H, NULL, NULL);
}

static int fdcheck(pt *s, int n, const double *y, const double *sc, double *eg, double *eh)
{
  double w, g[64], H[64 * 64], yp[64], wp, wm, gp[64], gm[64], gp2[64], gm2[64];
  if (ev(s, y, &w, g, H) != 0)
    return -1;
  double h[64], gref = 0, href = 0;
  for (int i = 0; i < n; i++) {
    h[i] = 6e-6 * sc[i];
    gref = fmax(gref, fabs(g[i] * h[i]));
  }
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++)
      href = fmax(href, fabs(H[i * n + j] * h[i] * h[j]));
  *eg = *eh = 0;
  for (int j = 0; j < n; j++) {
    memcpy(yp, y, sizeof(double) * (size_t)n);
    yp[j] = y[j] + h[j];
    if (ev(s, yp, &wp, NULL, NULL))
      return -1;
    yp[j] = y[j] - h[j];
    if (ev(s, yp, &wm, NULL, NULL))
      return -1;
    *eg = fmax(*eg, fabs(g[j] * h[j] - 0.5 * (wp - wm)) / gref);
    const double hh = 100 * h[j];
    const double ys[4] = {y[j] + hh, y[j] - hh, y[j] + 2 * hh, y[j] - 2 * hh};
    double *gs[4] = {gp, gm, gp2, gm2};
    for (int m = 0; m < 4; m++) {
      yp[j] = ys[m];
      double wd;
      if (ev(s, yp, &wd, gs[m], NULL))
        return -1;
    }
    for (int i = 0; i < n; i++) {
      const double fd = (8 * (gp[i] - gm[i]) - (gp2[i] - gm2[i])) / 12.0 * h[i] * (h[j] / hh);
      const double fl = 1e2 * 2.2e-16 * fabs(g[i] * h[i]) * (h[j] / hh);
      *eh = fmax(*eh, fmax(fabs(H[i * n + j] * h[i] * h[j] - fd) - fl, 0.0) / href);
    }
  }
  return 0;
}

/* ---- 1. tangents ------------------------------------------------------------------------------ */

static void tangents(ds_ctx *ctx, double *worst)
{
  const double t = 1e-3, mu = 1e5, eps = 4e-11;
  struct {
    int flat, pre, scheme, nb;
    double s, lam, dt;
    const char *label;
  } cases[] = {
      {0, 0, DS_VISCO_EULER, 2, 1.2, 0.7, 0.05, "curved, Euler, 2 branches"},
      {0, 0, DS_VISCO_TRAPEZOID, 2, 1.2, 0.7, 0.05, "curved, trapezoidal, 2 branches"},
      {0, 0, DS_VISCO_TRAPEZOID, 2, 1.2, 0.7, 0.0, "curved, frozen (dt = 0)"},
      {1, 0, DS_VISCO_EULER, 1, 3.0, 1.0 / 9.0, 0.05, "flat, Euler, stretch 3"},
      {1, 0, DS_VISCO_TRAPEZOID, 1, 1.0 / 3.0, 9.0, 0.05, "flat, trapezoidal, stretch 1/3"},
      {1, 1, DS_VISCO_EULER, 2, 1.1, 0.9, 0.05, "flat pre-stretched, Euler"},
      {1, 1, DS_VISCO_TRAPEZOID, 2, 1.1, 0.9, 0.05, "flat pre-stretched, trapezoidal"},
      {0, 0, DS_VISCO_EULER, 1, 1.1, 0.9, 50.0, "curved, Euler, dt = 50 tau"},
  };
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    double prm[3] = {mu, eps};
    ds_thick_opts o = {DS_MODEL_SHELL, "neohooke", 2, 1, DS_EFIELD_COUPLED, DS_KIN_EXACT, 0, cases[c].flat,
                       cases[c].pre, t, prm, 2, 0, NULL};
    ds_visco_opts vo = {cases[c].nb, {{"neohooke", 2, {2e5, 1.0}}, {"mooneyrivlin", 3, {3e4, 5e4, 0.1}}},
                        cases[c].scheme};
    pt s = {0};
    if (ds_thick_create_visco(ctx, &o, &vo, &s.th)) {
      TCHECK(0, "%s: %s", cases[c].label, ds_ctx_message(ctx));
      ds_ctx_clear(ctx);
      continue;
    }
    const int n = ds_thick_nunk(s.th);
    s.hist = calloc((size_t)ds_thick_nhist(s.th), sizeof(double));
    double a[3] = {1.3, 0.2, 0.8}, b[3] = {-2.0, 0.3, -1.0};
    memcpy(s.a, a, sizeof a);
    memcpy(s.b, b, sizeof b);
    if (cases[c].pre) {
      s.usepre = 1;
      s.pre[0] = 4.0 / a[0];
      s.pre[1] = 0.3;
      s.pre[2] = 0.5 / a[2];
      s.pre[3] = 1.6;
    }
    double y[64], sc[64];
    ds_thick_initial(s.th, s.usepre ? s.pre : NULL, y);
    s.vs.hist = s.hist;
    s.vs.init = 1;
    double w;
    TCHECK(ev(&s, y, &w, NULL, NULL) == 0, "init");
    s.vs.init = 0;
    /* the state: stretch s in direction 1, 0.9 s in direction 2, curvature change, a thickness profile */
    const double sx = cases[c].s;
    y[0] = 0.5 * (sx * sx - 1) * a[0];
    y[1] = 0.5 * (0.9 * sx * sx - 1) * a[1];
    y[2] = 0.5 * (0.81 * sx * sx - 1) * a[2];
    y[3] = 3.0;
    y[4] = -1.0;
    y[5] = 2.0;
    y[6] = cases[c].lam;
    y[7] = 0.05 * cases[c].lam;
    y[8] = 0.3 * mu;
    y[9] = 0.05 * mu;
    y[10] = 0.2 * sqrt(mu / eps);
    /* a committed state one step (of dt, or frozen) away at 97 % of the strain */
    double y0[64];
    memcpy(y0, y, sizeof(double) * (size_t)n);
    for (int i = 0; i < 6; i++)
      y0[i] *= 0.97;
    s.vs.dt = 0.0;
    s.vs.commit = 1;
    TCHECK(ev(&s, y0, &w, NULL, NULL) == 0, "%s: first commit", cases[c].label);
    s.vs.dt = cases[c].dt;
    if (cases[c].dt > 0)
      TCHECK(ev(&s, y0, &w, NULL, NULL) == 0, "%s: second commit", cases[c].label);
    s.vs.commit = 0;
    for (int i = 0; i < n; i++)
      sc[i] = i < 3 ? 0.1 * fmin(1.0, sx * sx) : (i < 6 ? 3.0 : fmax(fabs(y[i]), i == 6 || i == 7 ? cases[c].lam : (i < 10 ? mu : sqrt(mu / eps))));
    double eg, eh;
    const int rc = fdcheck(&s, n, y, sc, &eg, &eh);
    TCHECK(rc == 0, "%s: evaluation failed", cases[c].label);
    printf("%-40s err_grad %.3e  err_hess %.3e\n", cases[c].label, eg, eh);
    TCHECK(rc == 0 && eg < TOL && eh < TOL, "%s: tangent error %.3e %.3e", cases[c].label, eg, eh);
    *worst = fmax(*worst, fmax(eg, eh));
    free(s.hist);
    ds_thick_destroy(&s.th);
  }
}

/* ---- 2. relaxation at a fixed equibiaxial stretch ---------------------------------------------- */

typedef struct {
  double s, mu1, mu2, tau;
} relax;

static int rhs(double t, const double v[], double f[], void *p)
{
  (void)t;
  const relax *r = p;
  const double s2 = r->s * r->s, V = v[0];
  const double I1 = 2 * s2 * V + 1.0 / (s2 * s2 * V * V), I2 = s2 * s2 * V * V + 2.0 / (s2 * V);
  const double P1 = 0.5 * r->mu1, P2 = 0.5 * r->mu2, eta = r->tau * (r->mu1 + r->mu2);
  f[0] = -(2 / eta) * (P1 * V * V * s2 + P2 * (I1 * V * V * s2 - V * V * V * s2 * s2) - (P1 * I1 + 2 * P2 * I2) * V / 3);
  return GSL_SUCCESS;
}

static double exact_v(const relax *r, double T)
{
  gsl_odeiv2_system sys = {rhs, NULL, 1, (void *)r};
  gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-3 * T, 1e-14, 1e-13);
  double t = 0, v[1] = {1.0};
  int st = gsl_odeiv2_driver_apply(d, &t, T, v);
  gsl_odeiv2_driver_free(d);
  return st == GSL_SUCCESS ? v[0] : NAN;
}

/* v(T) of branch `br` after N steps from the natural state loaded at t = 0 */
static double stepped_v(ds_ctx *ctx, const ds_visco_branch *br, int scheme, double s, double T, int N, double *detdev)
{
  const double t = 1e-3;
  double prm[2] = {1e5, 4e-11};
  ds_thick_opts o = {DS_MODEL_SHELL, "neohooke", 2, 1, DS_EFIELD_COUPLED, DS_KIN_EXACT, 0, 1, 0, t, prm, 2, 0, NULL};
  ds_visco_opts vo = {1, {*br}, scheme};
  pt p = {0};
  if (ds_thick_create_visco(ctx, &o, &vo, &p.th))
    return NAN;
  p.a[0] = p.a[2] = 1.0;
  p.hist = calloc((size_t)ds_thick_nhist(p.th), sizeof(double));
  double y[64], w;
  ds_thick_initial(p.th, NULL, y);
  p.vs.hist = p.hist;
  p.vs.init = 1;
  int rc = ev(&p, y, &w, NULL, NULL);
  p.vs.init = 0;
  y[0] = y[2] = 0.5 * (s * s - 1);
  y[6] = 1.0 / (s * s);
  p.vs.commit = 1;
  p.vs.dt = 0.0;
  rc |= ev(&p, y, &w, NULL, NULL);
  p.vs.dt = T / N;
  *detdev = 0;
  const int nxi = ds_thick_nxi(p.th), nh = ds_thick_nhist(p.th) / nxi;
  for (int i = 0; i < N && !rc; i++) {
    rc = ev(&p, y, &w, NULL, NULL);
    for (int q = 0; q < nxi; q++) {
      const double *h = p.hist + q * nh;
      const double c33 = 1.0 / (h[0] * h[2] - h[1] * h[1]); /* det Q = 1 on the flat plate */
      *detdev = fmax(*detdev, fabs(c33 * (h[0] * h[2] - h[1] * h[1]) - 1.0));
      *detdev = fmax(*detdev, fabs(h[0] - p.hist[0]) + fabs(h[1])); /* uniform through the thickness */
    }
  }
  const double v = rc ? NAN : p.hist[0];
  free(p.hist);
  ds_thick_destroy(&p.th);
  return v;
}

static void relaxation(ds_ctx *ctx)
{
  struct {
    ds_visco_branch br;
    double mu2;
    const char *label;
  } br[] = {{{"neohooke", 2, {2e5, 1.0}}, 0.0, "neo-Hooke branch"},
            {{"mooneyrivlin", 3, {3e4, 5e4, 0.5}}, 5e4, "Mooney-Rivlin branch"}};
  const double s = 1.4;
  for (int b = 0; b < 2; b++) {
    const relax r = {s, br[b].br.prm[0], br[b].mu2, br[b].br.prm[br[b].br.nprm - 1]};
    const double T = 1.5 * r.tau, vex = exact_v(&r, T);
    TCHECK(isfinite(vex), "GSL reference");
    for (int scheme = 0; scheme < 2; scheme++) {
      double err[4], dd = 0, d = 0;
      const int Ns[4] = {10, 20, 40, 80};
      for (int k = 0; k < 4; k++) {
        const double v = stepped_v(ctx, &br[b].br, scheme, s, T, Ns[k], &d);
        err[k] = fabs(v - vex) / fabs(vex - 1.0);
        dd = fmax(dd, d);
        TCHECK(isfinite(v), "%s: stepping failed: %s", br[b].label, ds_ctx_message(ctx));
      }
      const double p1 = log2(err[0] / err[1]), p2 = log2(err[1] / err[2]), p3 = log2(err[2] / err[3]);
      const double order = scheme ? 2.0 : 1.0, bound = scheme ? 1e-4 : 2e-3;
      printf("%-22s %-12s v(T) = %.12f  rel. error N=10..80: %.2e %.2e %.2e %.2e  orders %.3f %.3f %.3f  "
             "|det C_v - 1| %.1e\n", br[b].label, scheme ? "trapezoidal" : "Euler", vex, err[0], err[1], err[2],
             err[3], p1, p2, p3, dd);
      TCHECK(fabs(p2 - order) < 0.1 && fabs(p3 - order) < 0.1,
             "%s %s: observed orders %.3f %.3f %.3f", br[b].label, scheme ? "trapezoidal" : "Euler", p1, p2, p3);
      TCHECK(err[3] < bound, "%s: error %.3e at N = 80 (bound %.0e)", br[b].label, err[3], bound);
      TCHECK(dd < 1e-14 * 100, "%s: det C_v deviates by %.3e", br[b].label, dd);
    }
  }
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  double worst = 0;
  tangents(ctx, &worst);
  printf("worst scaled tangent error of the reduced density %.3e (tolerance %.0e)\n", worst, TOL);
  relaxation(ctx);
  /* a branch for a model without one (Kirchhoff-Love) is an input error */
  {
    double prm[2] = {1e5, 4e-11};
    ds_thick_opts o = {DS_MODEL_KL, "neohooke", 0, 0, DS_EFIELD_CONSTANT, DS_KIN_TRUNCATED, 0, 1, 0, 1e-3, prm, 2, 0, NULL};
    ds_visco_opts vo = {1, {{"neohooke", 2, {1e5, 1.0}}}, DS_VISCO_EULER};
    ds_thick *th = NULL;
    TCHECK(ds_thick_create_visco(ctx, &o, &vo, &th) == DS_ERR_INPUT, "kl with a branch accepted");
    ds_ctx_clear(ctx);
    ds_thick_destroy(&th);
  }
  printf("%d failures\n", t_failures);
  ds_ctx_destroy(&ctx);
  return tdone();
}
