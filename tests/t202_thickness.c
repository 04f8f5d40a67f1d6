/* tests/t202_thickness.c: the through-thickness shell density w (runtime/shell/thickness.c) against
 * finite differences, for every model/field/kinematics family and K = 1..4, K_E = 1..3, at
 * random and extreme states (stretch 3 and 1/3, lam 0.2, t/R 1e-1..1e-4, field near pull-in,
 * equal in-plane stretches); d(grad)/dV against differences in V; and convergence of w in the
 * number of thickness points. Every law of the registry is checked with the representative
 * constants of its metadata (a new law is covered without editing this test); errors propagate NaN.
 *
 * Error measures as in t201: scaled variables, fourth-order central differences with step 6e-4 s of
 * w (gradient), of the gradient (Hessian, the gradient's round-off floor subtracted) and of the
 * gradient in V (gV); every output of every evaluation must be finite. Tolerances TOL_G, TOL_H, TOL_V:
 * about 10 times the worst errors measured over all families and states (Release and Debug+ASan
 * builds: 4.1e-10, 7.1e-12, 1.1e-9).
 * n_xi convergence: the density is smooth in xi (rational in xi with poles at |xi| ~ R), so the
 * Gauss error decays geometrically: at t/R = 1/20, n = 12 is at round-off of w (|w(12) - w(16)|
 * measured 2.1e-16 |w(16)|; tolerance 2e-15, a few roundings of the 12-term sum), the error
 * decreases monotonically from n = 4 to n = 8, and n = 4 is not exact for K = 3 (measured 2.8e-8;
 * asserted > 3e-9).
 */
#include "testutil.h"
#include "kernels/laws.h"
#include "shell/thickness.h"
#include <string.h>

#define TOL_G 4e-9
#define TOL_H 8e-11
#define TOL_V 1e-8

/* the law's representative constants, then eps with a field */
static int law_prm(const dsk_law *law, int field, double *prm)
{
  int n = 0;
  for (; n < law->nprm; n++)
    prm[n] = law->prm[n].sample;
  if (field)
    prm[n++] = 4e-11;
  return n;
}

typedef struct {
  ds_thick *th;
  double a[3], b[3], pre[4], V;
  int usepre;
} setup;

/* one evaluation; every output asked for must be finite when the status is 0 */
static int ev(setup *s, const double *y, double V, double *w, double *g, double *H, double *gV)
{
  const int rc = ds_thick_eval(s->th, s->a, s->b, s->usepre ? s->pre : NULL, V, y, w, g, H, gV);
  if (rc == 0) {
    const int n = ds_thick_nunk(s->th);
    const char *name = ds_thick_kernel(s->th)->name;
    TCHECK_FINITE(w, 1, "%s: w", name);
    if (g)
      TCHECK_FINITE(g, n, "%s: gradient", name);
    if (H)
      TCHECK_FINITE(H, (long)n * n, "%s: Hessian", name);
    if (gV)
      TCHECK_FINITE(gV, n, "%s: d(gradient)/dV", name);
  }
  return rc;
}

/* worst scaled errors of gradient, Hessian, gV at state y with scales sc */
static int fdcheck(setup *s, int n, const double *y, const double *sc, double *eg, double *eh, double *ev_)
{
  double w, g[64], H[64 * 64], gV[64], yp[64];
  double gp[64], gm[64], gp2[64], gm2[64];
  if (ev(s, y, s->V, &w, g, H, gV) != 0)
    return -1;
  int fin = isfinite(w);
  for (int i = 0; i < n; i++) {
    fin &= isfinite(g[i]) && isfinite(gV[i]);
    for (int j = 0; j < n; j++)
      fin &= isfinite(H[i * n + j]);
  }
  if (!fin) {
    *eg = *eh = *ev_ = NAN;
    return 0;
  }
  double h[64], gref = 0, href = 0;
  for (int i = 0; i < n; i++) {
    h[i] = 6e-6 * sc[i];
    gref = tmax(gref, fabs(g[i] * h[i]));
  }
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++)
      href = tmax(href, fabs(H[i * n + j] * h[i] * h[j]));
  *eg = *eh = *ev_ = 0;
  for (int j = 0; j < n; j++) {
    memcpy(yp, y, sizeof(double) * (size_t)n);
    /* fourth-order differences of w (gradient entry j) and of g (Hessian column j), step 100 h */
    double hh = 100 * h[j];
    double ys[4] = {y[j] + hh, y[j] - hh, y[j] + 2 * hh, y[j] - 2 * hh}, ws[4];
    double *gs[4] = {gp, gm, gp2, gm2};
    for (int m = 0; m < 4; m++) {
      yp[j] = ys[m];
      if (ev(s, yp, s->V, &ws[m], gs[m], NULL, NULL)) return -1;
    }
    *eg = tmax(*eg, fabs(g[j] * h[j] - (8 * (ws[0] - ws[1]) - (ws[2] - ws[3])) / 12.0 * (h[j] / hh)) / gref);
    for (int i = 0; i < n; i++) {
      double fd = (8 * (gp[i] - gm[i]) - (gp2[i] - gm2[i])) / 12.0 * h[i] * (h[j] / hh);
      double fl = 1e2 * 2.2e-16 * fabs(g[i] * h[i]) * (h[j] / hh);
      *eh = tmax(*eh, tmax(fabs(H[i * n + j] * h[i] * h[j] - fd) - fl, 0.0) / href);
    }
  }
  /* gV: fourth-order difference of g in V */
  if (s->V != 0.0) {
    double hv = 6e-4 * fabs(s->V), wd;
    double Vs[4] = {s->V + hv, s->V - hv, s->V + 2 * hv, s->V - 2 * hv};
    double *gs[4] = {gp, gm, gp2, gm2};
    for (int m = 0; m < 4; m++)
      if (ev(s, y, Vs[m], &wd, gs[m], NULL, NULL)) return -1;
    double vref = 0;
    for (int i = 0; i < n; i++)
      vref = tmax(vref, fabs(gV[i] * h[i] * hv));
    for (int i = 0; i < n; i++) {
      double fd = (8 * (gp[i] - gm[i]) - (gp2[i] - gm2[i])) / 12.0 * h[i];
      double fl = 1e2 * 2.2e-16 * fabs(g[i] * h[i]);
      if (!(vref <= 0)) /* a NaN scale gives a NaN error */
        *ev_ = tmax(*ev_, tmax(fabs(gV[i] * h[i] * hv - fd) - fl, 0.0) / vref);
    }
  }
  return 0;
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  trng r = {12345};
  int nlaw;
  const dsk_law *laws = ds_laws_all(&nlaw);
  struct { int model, K, KE, efield, kin, flat, pre; } fam[] = {
      {DS_MODEL_SHELL, 1, 1, DS_EFIELD_CONSTANT, DS_KIN_EXACT, 0, 0},
      {DS_MODEL_SHELL, 2, 1, DS_EFIELD_COUPLED, DS_KIN_EXACT, 0, 0},
      {DS_MODEL_SHELL, 3, 2, DS_EFIELD_COUPLED, DS_KIN_EXACT, 0, 0},
      {DS_MODEL_SHELL, 4, 3, DS_EFIELD_COUPLED, DS_KIN_EXACT, 0, 0},
      {DS_MODEL_SHELL, 2, 1, DS_EFIELD_UNCOUPLED, DS_KIN_EXACT, 0, 0},
      {DS_MODEL_SHELL, 2, 1, DS_EFIELD_UNCOUPLED_LINEAR, DS_KIN_TRUNCATED, 0, 0},
      {DS_MODEL_SHELL, 2, 1, DS_EFIELD_NONE, DS_KIN_EXACT, 0, 0},
      {DS_MODEL_SHELL, 2, 2, DS_EFIELD_COUPLED, DS_KIN_TRUNCATED, 1, 0},
      {DS_MODEL_SHELL, 2, 1, DS_EFIELD_COUPLED, DS_KIN_EXACT, 1, 1},
      {DS_MODEL_KL, 0, 0, DS_EFIELD_UNCOUPLED, DS_KIN_TRUNCATED, 0, 0},
      {DS_MODEL_KL, 0, 0, DS_EFIELD_CONSTANT, DS_KIN_TRUNCATED, 1, 1},
      {DS_MODEL_KL, 0, 0, DS_EFIELD_NONE, DS_KIN_TRUNCATED, 0, 0},
  };
  /* iso: equal in-plane stretches s1 at every thickness point (b = 0, kappa = 0 and abar = s1^2 Q^-1) */
  struct { double s1, s2, R, lamf, f; int rnd, iso; const char *label; } st[] = {
      {1.1, 0.95, 0.02, 1.0, 0.3, 1, 0, "random"},
      {1.3, 1.2, 0.05, 1.0, 0.5, 1, 0, "random"},
      {3.0, 3.0, 0.02, 1.0, 0.3, 0, 0, "stretch 3"},
      {1.0 / 3.0, 1.0 / 3.0, 0.2, 1.0, 0.3, 0, 0, "stretch 1/3"}, /* lam = 9: R = 200 t keeps det g > 0 */
      {1.2, 1.2, 0.02, 0.2 * 1.44, 0.3, 0, 0, "lam 0.2"},
      {1.1, 1.0, 1e-2, 1.0, 0.3, 0, 0, "t/R 1e-1"},
      {1.1, 1.0, 10.0, 1.0, 0.3, 0, 0, "t/R 1e-4"},
      {1.26, 1.26, 0.02, 1.0, 0.68, 0, 0, "near pull-in"},
      {1.2, 1.2, INFINITY, 1.0, 0.3, 0, 1, "equal stretches"},
  };
  const double t = 1e-3, mu = 1e5, eps = 4e-11;
  double worst = 0;
  printf("%-48s %4s %10s %10s %10s\n", "kernel (K, KE, field)", "n", "err_grad", "err_hess", "err_gV");
  for (size_t lf = 0; lf < (size_t)nlaw * (sizeof fam / sizeof fam[0]); lf++) {
    const dsk_law *L = &laws[lf % (size_t)nlaw];
    const char *law = L->name;
    size_t fi = lf / (size_t)nlaw;
    double prm[DS_LAW_MAX_PRM + 1];
    ds_thick_opts o = {fam[fi].model, law, fam[fi].K, fam[fi].KE, fam[fi].efield, fam[fi].kin, 0,
                       fam[fi].flat, fam[fi].pre, t, prm, 0};
    o.nprm = law_prm(L, fam[fi].efield != DS_EFIELD_NONE, prm);
    setup s = {0};
    if (ds_thick_create(ctx, &o, &s.th) != 0) {
      TCHECK(0, "create %s: %s", law, ds_ctx_message(ctx));
      ds_ctx_clear(ctx);
      continue;
    }
    const int n = ds_thick_nunk(s.th);
    double wg = 0, wh = 0, wv = 0;
    int nok = 0;
    for (size_t c = 0; c < sizeof st / sizeof st[0]; c++) {
      if (L->domain && !strncmp(st[c].label, "stretch ", 8)) /* a lock-up (Gent: I1 - 3 > Jm = 50) */
        continue;
      for (int rep = 0; rep < (st[c].rnd ? 3 : 1); rep++) {
        double a11 = st[c].rnd ? trng_range(&r, 0.7, 1.4) : 1.0, a22 = st[c].rnd ? trng_range(&r, 0.7, 1.4) : 1.0;
        double a12 = st[c].rnd ? trng_range(&r, -0.2, 0.2) : 0.0;
        s.a[0] = a11; s.a[1] = a12; s.a[2] = a22;
        s.b[0] = -a11 / st[c].R; s.b[1] = -a12 / st[c].R; s.b[2] = st[c].rnd ? trng_range(&r, -1, 1) / st[c].R : 0.0;
        s.usepre = fam[fi].pre;
        double dfp = 1.8;
        s.pre[0] = 9.0 / a11; s.pre[1] = 0.0; s.pre[2] = 0.36 / a22; s.pre[3] = dfp;
        if (fam[fi].pre) s.a[1] = 0.0;
        s.V = st[c].f * t * sqrt(mu / eps);
        double y[64], sc[64];
        ds_thick_initial(s.th, s.usepre ? s.pre : NULL, y);
        double s1 = st[c].s1, s2 = st[c].s2;
        y[0] = 0.5 * (s1 * s1 - 1) * s.a[0];
        y[1] = 0.5 * (s1 * s2 - 1) * s.a[1];
        y[2] = 0.5 * (s2 * s2 - 1) * s.a[2];
        double kap = 0.2 / tmax(st[c].R, 10 * t);
        y[3] = kap; y[4] = 0.3 * kap; y[5] = -0.5 * kap;
        if (st[c].iso) {
          /* abar = s1^2 Q^-1 with Q = diag(pre[0], pre[2]) (pre-stretch, a12 = 0) or a^-1 */
          y[0] = 0.5 * (s1 * s1 * (s.usepre ? 1.0 / s.pre[0] : s.a[0]) - s.a[0]);
          y[1] = 0.5 * (s1 * s1 - 1) * s.a[1];
          y[2] = 0.5 * (s1 * s1 * (s.usepre ? 1.0 / s.pre[2] : s.a[2]) - s.a[2]);
          y[3] = y[4] = y[5] = 0.0;
          kap = 0.2 / (10 * t);
        }
        double es = 0.1 * tmin(1.0, tmin(s1 * s1, s2 * s2));
        for (int i = 0; i < 3; i++) sc[i] = es;
        for (int i = 3; i < 6; i++) sc[i] = kap;
        if (o.model == DS_MODEL_SHELL) {
          int K = o.K;
          double lam0 = (s.usepre ? 1.0 / dfp : 1.0) / (s1 * s2) * st[c].lamf;
          y[6] = lam0;
          for (int i = 1; i < K; i++) y[6 + i] = 0.05 * lam0 * (st[c].rnd ? trng_range(&r, -1, 1) : 1.0) / i;
          for (int i = 0; i < K; i++) y[6 + K + i] = mu * (i == 0 ? 0.7 : 0.1) * (st[c].rnd ? trng_range(&r, -1, 1) : 1.0);
          for (int i = 0; i < 2 * K; i++) sc[6 + i] = i < K ? lam0 : mu;
          for (int j = 6 + 2 * K; j < n; j++) { y[j] = 0.05 * s.V / t; sc[j] = s.V / t > 0 ? s.V / t : 1.0; }
        }
        double eg, eh, evv;
        if (fdcheck(&s, n, y, sc, &eg, &eh, &evv) != 0) {
          TCHECK(0, "%s %s state %s: outside the domain", ds_thick_kernel(s.th)->name, law, st[c].label);
          continue;
        }
        nok++;
        wg = tmax(wg, eg); wh = tmax(wh, eh); wv = tmax(wv, evv);
      }
    }
    char lab[96];
    snprintf(lab, sizeof lab, "%s (K=%d KE=%d f=%d)", ds_thick_kernel(s.th)->name, o.K, o.KE, o.efield);
    printf("%-48s %4d %10.3e %10.3e %10.3e\n", lab, n, wg, wh, wv);
    TFIG(lab, "states", nok, ">=", 5);
    TFIG(lab, "err_grad", wg, "<", TOL_G);
    TFIG(lab, "err_hess", wh, "<", TOL_H);
    TFIG(lab, "err_gV", wv, "<", TOL_V);
    worst = tmax(worst, tmax(wg, tmax(wh, wv)));
    ds_thick_destroy(&s.th);
  }

  /* convergence in n_xi: coupled K = 3, K_E = 2 on a curved shell (t/R = 1/20) */
  {
    double prm[2] = {mu, eps};
    double wref = 0, prev = INFINITY;
    int mono = 1;
    double errs[17] = {0};
    for (int nx = 16; nx >= 4; nx--) {
      ds_thick_opts o = {DS_MODEL_SHELL, "neohooke", 3, 2, DS_EFIELD_COUPLED, DS_KIN_EXACT, nx, 0, 0, t, prm, 2};
      ds_thick *th;
      if (ds_thick_create(ctx, &o, &th)) { TCHECK(0, "create"); break; }
      double y[32], w, a[3] = {1, 0, 1}, b[3] = {-50.0, 0, 0};
      ds_thick_initial(th, NULL, y);
      y[0] = 0.2; y[3] = 8.0; y[6] = 0.8; y[7] = 0.03; y[8] = -0.01; y[9] = 3e4; y[10] = 1e4; y[12] = 2e6; y[13] = 1e6;
      w = NAN;
      TCHECK(ds_thick_eval(th, a, b, NULL, 20000.0, y, &w, NULL, NULL, NULL) == 0 && isfinite(w),
             "n_xi = %d: evaluation failed (w = %g)", nx, w);
      if (nx == 16) wref = w;
      errs[nx] = fabs(w - wref) / fabs(wref);
      ds_thick_destroy(&th);
    }
    printf("n_xi convergence of w (K=3, KE=2, t/R=1/20):");
    for (int nx = 4; nx <= 12; nx++) {
      printf(" %d:%.1e", nx, errs[nx]);
      if (nx <= 8 && !(errs[nx] <= prev || errs[nx] <= 1e-15)) mono = 0; /* NaN is not monotone */
      prev = errs[nx];
    }
    printf("\n");
    TFIG("n_xi convergence (K=3, KE=2, t/R=1/20)", "rel. error of w at n_xi = 12", errs[12], "<=", 2e-15);
    TFIG("n_xi convergence (K=3, KE=2, t/R=1/20)", "rel. error of w at n_xi = 4", errs[4], ">", 3e-9);
    TCHECK(mono, "error does not decrease monotonically in n_xi");
  }
  printf("worst scaled error %.3e\n", worst);
  ds_ctx_destroy(&ctx);
  return tdone();
}
