/* tests/t541_free_vibration.c: free vibrations with the consistent midsurface mass against analytic frequencies,
 * the generalised-alpha integrator against its amplification matrix, and the energy of an undamped nonlinear
 * vibration over 1,000 Newmark steps.
 *
 * 1. Breathing of a sphere (cases/sphere_breathing.ini with R = 20 mm, t = 1 mm, n = 8, k = 2; released from a
 *    static voltage of 1250 V, amplitude 1e-4 R): small-amplitude radial motion u_r = A/r^2 of the incompressible
 *    body, whose strain energy is 8 pi mu A^2 (a^-3 - b^-3) (a, b = R -+ t/2), with the shell's kinetic energy
 *    rho t 4 pi R^2 (dA/dt)^2 / (2 R^4): omega^2 = 4 mu R^2 (a^-3 - b^-3) / (rho t) (-> 12 mu / (rho R^2), the thin
 *    membrane, as t/R -> 0; 1e-3 above it here). Measured from the zero crossings of u_r at the pole (linear
 *    interpolation, exact to O(dt^3) at a crossing), the Newmark frequency omega~ mapped back exactly by
 *    omega = (2/dt) tan(omega~ dt / 2) (the average-acceleration rule on a linear oscillator). Tolerance 4e-4
 *    (measured 4.5e-5, margin 9).
 * 2. First bending mode of a clamped plate (cases/plate_vibration.ini: a strip clamped on x = 0 and x = L = 40 mm,
 *    cylindrical bending, t = 1 mm, 16 elements k = 2, released from a uniform pressure): the centre deflection is
 *    fitted by the first three symmetric modes sum_j A_j cos(omega~_j t) (GSL nonlinear least squares), omega~_1
 *    mapped back as above, against omega_1 = (beta_1 L)^2 sqrt(D / (rho t)) / L^2, beta_1 L = 4.730040745,
 *    D = mu t^3 / 3. Tolerance 1.5e-4 (measured 1.7e-5, margin 9).
 * 3. Generalised-alpha (rho_inf = 0.5, 16 steps per period: Omega = omega dt = 0.39) on the small breathing
 *    vibration: the pole displacement from step 20 on (the spurious roots, |lambda| <= rho_inf, have died out) is
 *    fitted by A r^n cos(theta n + phi); r and theta must be the modulus and argument of the principal eigenvalue
 *    of the method's amplification matrix for Omega (computed here from alpha_m = (2 rho_inf - 1)/(rho_inf + 1),
 *    alpha_f = rho_inf/(rho_inf + 1), beta = (1 - alpha_m + alpha_f)^2/4, gamma = 1/2 - alpha_m + alpha_f, with
 *    omega of part 1): |r - |lambda|| <= 1e-4 and |theta - arg lambda| <= 1e-3 arg lambda (measured 3.1e-5 and
 *    6e-4 of it: the model frequency is known to 5e-5, but the pole signal carries other, nearly symmetric modes
 *    of the mesh at the 1e-3 level; Newmark, |lambda| = 1, or rho_inf = 0.8, |lambda| = 0.99995, would fail).
 * 4. Energy: the clamped strip released from 2 Pa (centre deflection 0.37 t: membrane stretching raises the
 *    frequency by 3.6 %), 1,000 Newmark steps of T_1/100 (11 periods): the energy (kinetic + stored, history column
 *    energy) averaged over the last full period differs from its average over the first by at most 1e-6 of it
 *    (measured 2.5e-7; within a period it oscillates by 1e-4, the trapezoidal rule's error, which does not
 *    accumulate).
 * TEST_TIMEOUT: 900
 */
#include "testcase.h"
#include "testutil.h"
#include <gsl/gsl_complex_math.h>
#include <gsl/gsl_eigen.h>
#include <gsl/gsl_multifit_nlinear.h>

static double period_from_crossings(const tc_hist *h, const char *col, int r0, int *ncross)
{
  double prev = NAN, tp = NAN, first = NAN, last = NAN;
  int n = 0;
  for (int i = r0; i < h->nrow; i++) {
    const double w = tc_get(h, i, col), t = tc_get(h, i, "time");
    if (i > r0 && w * prev < 0) {
      const double tc = tp - prev * (t - tp) / (w - prev);
      if (n == 0)
        first = tc;
      last = tc;
      n++;
    }
    prev = w;
    tp = t;
  }
  *ncross = n;
  return n > 1 ? 2 * (last - first) / (n - 1) : NAN;
}

/* least-squares fit of w_i by a model f(p, t_i) (GSL trust region) */
typedef struct {
  int n, kind; /* kind 0: sum of cosines p = (A_j, w_j); 1: A r^n cos(theta n + phi), p = (A, log r, theta, phi) */
  const double *t, *w;
} fitdata;

static int fit_f(const gsl_vector *p, void *d, gsl_vector *f)
{
  const fitdata *D = d;
  const int np = (int)p->size;
  for (int i = 0; i < D->n; i++) {
    double m = 0;
    if (D->kind == 0)
      for (int j = 0; j < np / 2; j++)
        m += gsl_vector_get(p, 2 * j) * cos(gsl_vector_get(p, 2 * j + 1) * D->t[i]);
    else
      m = gsl_vector_get(p, 0) * exp(gsl_vector_get(p, 1) * D->t[i]) *
          cos(gsl_vector_get(p, 2) * D->t[i] + gsl_vector_get(p, 3));
    gsl_vector_set(f, (size_t)i, m - D->w[i]);
  }
  return GSL_SUCCESS;
}

static int fit(fitdata *D, int np, double *p)
{
  const gsl_multifit_nlinear_type *T = gsl_multifit_nlinear_trust;
  gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
  gsl_multifit_nlinear_workspace *w = gsl_multifit_nlinear_alloc(T, &par, (size_t)D->n, (size_t)np);
  gsl_multifit_nlinear_fdf fdf = {fit_f, NULL, NULL, (size_t)D->n, (size_t)np, D, 0, 0, 0};
  gsl_vector_view x = gsl_vector_view_array(p, (size_t)np);
  int info, rc = gsl_multifit_nlinear_init(&x.vector, &fdf, w);
  if (!rc)
    rc = gsl_multifit_nlinear_driver(400, 1e-14, 1e-14, 1e-14, NULL, NULL, &info, w);
  for (int i = 0; i < np; i++)
    p[i] = gsl_vector_get(w->x, (size_t)i);
  gsl_multifit_nlinear_free(w);
  return rc;
}

static int run(const char *scene, int ns, const char *const *sets, tc_hist *h, const char *tag)
{
  char out[256], msg[2048];
  snprintf(out, sizeof out, "/tmp/deshell_t541_%s_%d", tag, (int)getpid());
  const int rc = tc_run(scene, ns, sets, out, h, msg, sizeof msg);
  TCHECK(rc == 0, "%s: run failed (%d): %s", tag, rc, msg);
  tc_rmdir(out);
  return rc;
}

/* the first row of the free vibration (lambda 0 after the static preload) */
static int first_free_row(const tc_hist *h)
{
  for (int i = 0; i < h->nrow; i++)
    if (tc_get(h, i, "time") > 0)
      return i - 1;
  return 0;
}

int main(void)
{
  const double mu = 1e5, rho = 1000;
  /* ---- 1. breathing sphere ---- */
  const double R = 0.02, t = 0.001, a = R - t / 2, b = R + t / 2, dt = 5.668e-5;
  const double om_ref = sqrt(4 * mu * R * R * (pow(a, -3) - pow(b, -3)) / (rho * t)), om_thin = sqrt(12 * mu / (rho * R * R));
  double om_model = om_ref;
  {
    const char *sets[] = {"geometry.t=0.001", "load.V=1250", "time.end=0.0109"};
    tc_hist h = {0};
    if (run("cases/sphere_breathing.ini", 3, sets, &h, "breathing") == 0) {
      int nc;
      const double T = period_from_crossings(&h, "ur_pole", first_free_row(&h), &nc);
      const double omt = 2 * M_PI / T;
      om_model = 2 / dt * tan(omt * dt / 2);
      const double e = om_model / om_ref - 1;
      printf("breathing sphere t/R = 1/20: omega %.6f rad/s (%d zero crossings; Newmark %.6f), reference %.6f "
             "(thin membrane %.6f): relative error %.2e\n", om_model, nc, omt, om_ref, om_thin, e);
      TCHECK(nc >= 5 && fabs(e) <= 4e-4, "breathing frequency off by %.3e", e);
    }
    free(h.v);
  }
  /* ---- 2. clamped plate strip ---- */
  {
    tc_hist h = {0};
    if (run("cases/plate_vibration.ini", 0, NULL, &h, "plate") == 0) {
      const double L = 0.04, D = mu * 1e-9 / 3, dtp = 7.7824e-4, bl[3] = {4.730040745, 10.99560784, 17.27875966};
      const int r0 = first_free_row(&h), n = h.nrow - r0;
      double *tt = malloc(sizeof(double) * (size_t)n), *ww = malloc(sizeof(double) * (size_t)n), p[6];
      for (int i = 0; i < n; i++) {
        tt[i] = tc_get(&h, r0 + i, "time");
        ww[i] = tc_get(&h, r0 + i, "w_mid");
      }
      for (int j = 0; j < 3; j++) {
        const double om = bl[j] * bl[j] / (L * L) * sqrt(D / (rho * t));
        p[2 * j] = ww[0] * (j == 0 ? 1.0 : 0.01);
        p[2 * j + 1] = 2 / dtp * atan(om * dtp / 2);
      }
      fitdata fd = {n, 0, tt, ww};
      TCHECK(fit(&fd, 6, p) == 0, "plate: fit");
      const double om1 = bl[0] * bl[0] / (L * L) * sqrt(D / (rho * t)), omf = 2 / dtp * tan(p[1] * dtp / 2);
      const double e = omf / om1 - 1;
      printf("clamped plate strip: first bending mode omega %.6f rad/s (Newmark %.6f; modes 3, 5 amplitudes %.1e, "
             "%.1e of mode 1), exact %.6f: relative error %.2e\n", omf, p[1], p[2] / p[0], p[4] / p[0], om1, e);
      TCHECK(fabs(e) <= 1.5e-4, "plate bending frequency off by %.3e", e);
      free(tt);
      free(ww);
    }
    free(h.v);
  }
  /* ---- 3. generalised-alpha against its amplification matrix ---- */
  {
    const double rinf = 0.5, dtg = 2 * M_PI / om_model / 16;
    char s1[64], s2[64];
    snprintf(s1, sizeof s1, "time.dt=%.17g", dtg);
    snprintf(s2, sizeof s2, "time.end=%.17g", 120 * dtg);
    const char *sets[] = {"geometry.t=0.001", "load.V=1250", "time.integrator=galpha", "time.rho_inf=0.5", s1, s2};
    tc_hist h = {0};
    if (run("cases/sphere_breathing.ini", 6, sets, &h, "galpha") == 0) {
      const double am = (2 * rinf - 1) / (rinf + 1), af = rinf / (rinf + 1), be = 0.25 * (1 - am + af) * (1 - am + af),
                   ga = 0.5 - am + af, W2 = om_model * om_model;
      /* L (x1, v1, a1) = Rm (x0, v0, a0) */
      double Lm[9] = {(1 - af) * W2, 0, 1 - am, 1, 0, -be * dtg * dtg, 0, 1, -ga * dtg};
      double Rm[9] = {-af * W2, 0, -am, 1, dtg, (0.5 - be) * dtg * dtg, 0, 1, (1 - ga) * dtg};
      gsl_matrix_view Lv = gsl_matrix_view_array(Lm, 3, 3);
      gsl_permutation *pm = gsl_permutation_alloc(3);
      int sg;
      gsl_linalg_LU_decomp(&Lv.matrix, pm, &sg);
      double A[9];
      for (int c = 0; c < 3; c++) {
        double col[3] = {Rm[c], Rm[3 + c], Rm[6 + c]}, x[3];
        gsl_vector_view cv = gsl_vector_view_array(col, 3), xv = gsl_vector_view_array(x, 3);
        gsl_linalg_LU_solve(&Lv.matrix, pm, &cv.vector, &xv.vector);
        for (int r = 0; r < 3; r++)
          A[3 * r + c] = x[r];
      }
      gsl_permutation_free(pm);
      gsl_matrix_view Av = gsl_matrix_view_array(A, 3, 3);
      gsl_vector_complex *ev = gsl_vector_complex_alloc(3);
      gsl_eigen_nonsymm_workspace *ew = gsl_eigen_nonsymm_alloc(3);
      gsl_eigen_nonsymm(&Av.matrix, ev, ew);
      double lr = 0, la = 0;
      for (int i = 0; i < 3; i++) {
        const gsl_complex z = gsl_vector_complex_get(ev, (size_t)i);
        if (gsl_complex_abs(z) > lr && fabs(GSL_IMAG(z)) > 0) {
          lr = gsl_complex_abs(z);
          la = fabs(gsl_complex_arg(z));
        }
      }
      gsl_eigen_nonsymm_free(ew);
      gsl_vector_complex_free(ev);
      /* the simulated decay and phase per step */
      const int r0 = first_free_row(&h) + 20, n = h.nrow - r0;
      double *tt = malloc(sizeof(double) * (size_t)n), *ww = malloc(sizeof(double) * (size_t)n);
      for (int i = 0; i < n; i++) {
        tt[i] = i;
        ww[i] = tc_get(&h, r0 + i, "ur_pole");
      }
      double p[4] = {ww[0], log(lr), la, 0};
      fitdata fd = {n, 1, tt, ww};
      TCHECK(fit(&fd, 4, p) == 0, "galpha: fit");
      const double rs = exp(p[1]), th = fabs(p[2]);
      printf("generalised-alpha rho_inf = 0.5, Omega = %.4f: per step |lambda| %.6f (simulated %.6f), arg %.6f "
             "(simulated %.6f)\n", om_model * dtg, lr, rs, la, th);
      TCHECK(fabs(rs - lr) <= 1e-4 && fabs(th - la) <= 1e-3 * la, "generalised-alpha: decay %.6f vs %.6f, phase %.6f "
             "vs %.6f", rs, lr, th, la);
      free(tt);
      free(ww);
    }
    free(h.v);
  }
  /* ---- 4. energy of an undamped nonlinear vibration over 1,000 Newmark steps ---- */
  {
    const char *sets[] = {"force.q.value=0,0,2", "time.end=0.77824"};
    tc_hist h = {0};
    if (run("cases/plate_vibration.ini", 2, sets, &h, "energy") == 0) {
      const int r0 = first_free_row(&h);
      int cr[4096], nc = 0, steps = h.nrow - r0 - 1;
      for (int i = r0 + 1; i < h.nrow - 1; i++)
        if (tc_get(&h, i, "w_mid") * tc_get(&h, i + 1, "w_mid") < 0 && nc < 4096)
          cr[nc++] = i;
      double e_first = 0, e_last = 0, E0 = tc_get(&h, r0 + 1, "energy"), dev = 0;
      int n1 = 0, n2 = 0;
      for (int i = r0 + 1; i < h.nrow; i++) {
        const double E = tc_get(&h, i, "energy");
        dev = isfinite(E) ? fmax(dev, fabs(E - E0)) : INFINITY;
      }
      TCHECK(nc >= 6, "energy run: %d zero crossings", nc);
      if (nc >= 6) {
        /* the first and the last full period (every second crossing) */
        const int a0 = cr[0], a1 = cr[2], b0 = cr[(nc - 1) / 2 * 2 - 2], b1 = cr[(nc - 1) / 2 * 2];
        for (int i = a0; i < a1; i++, n1++)
          e_first += tc_get(&h, i, "energy");
        for (int i = b0; i < b1; i++, n2++)
          e_last += tc_get(&h, i, "energy");
        e_first /= n1;
        e_last /= n2;
      }
      const double drift = fabs(e_last - e_first) / fabs(e_first);
      printf("nonlinear clamped strip (w0/t = %.2f), %d Newmark steps: energy drift (period averages, first to last) "
             "%.2e, largest deviation within the run %.2e\n", tc_get(&h, r0, "w_mid") / 1e-3, steps, drift, dev / fabs(E0));
      TCHECK(steps == 1000, "%d steps", steps);
      TCHECK(drift <= 1e-6, "energy drift %.3e", drift);
    }
    free(h.v);
  }
  return tdone();
}
