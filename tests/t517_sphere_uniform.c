/* tests/t517_sphere_uniform.c: doubly curved geometry, orders k = 1..4. The quarter hemisphere of
 * cases/sphere_uniform.ini with three symmetry planes is a free sphere under voltage: a uniform
 * inflation x = s X, E_ab = (s^2 - 1)/2 a_ab, kappa_ab = (s - 1) b_ab, b = -a/R, whose shell solution
 * follows from the kernels alone (stationarity of w in s and the locals, Newton). For each k the
 * radial displacement at the pole and at the base must agree on the finest mesh (uniformity: measured
 * <= 9.3e-12, tolerance 1e-10; coarse meshes are not exactly uniform) and converge to R (s - 1) under
 * mesh refinement (n = 2, 4, 8
 * element edges per quarter circle). Measured rates between n = 4 and 8 are about k - 1 or better
 * (the reference curvature of the isoparametric geometry converges at k - 1): asserted for k >= 2
 * a rate > 2.5 and finest-mesh errors below 3e-4, 1e-4, 1e-5 for k = 2, 3, 4. k = 1 (flat facets)
 * carries the Gauss curvature only as vertex angle defects, which the edge-based HHJ curvature does
 * not see: its error stays at the 1e-3 level (asserted < 5e-3, no rate claimed).
 * TEST_TIMEOUT: 900
 */
#include "testcase.h"
#include "testutil.h"
#include "shell/thickness.h"

/* uniform inflation of a sphere of radius R: returns s (x = s X) */
static double uniform_sphere(ds_thick *th, double R, double V)
{
  const int n = ds_thick_nunk(th);
  const double a[3] = {1, 0, 1}, b[3] = {-1.0 / R, 0, -1.0 / R};
  double y[32], s = 1.0;
  ds_thick_initial(th, NULL, y);
  for (int step = 1; step <= 10; step++) {
    double Vs = V * step / 10;
    int conv = 0;
    for (int it = 0; it < 60 && !conv; it++) {
      y[0] = y[2] = 0.5 * (s * s - 1);
      y[1] = y[4] = 0;
      y[3] = y[5] = -(s - 1) / R;
      double w, g[32], H[32 * 32];
      if (ds_thick_eval(th, a, b, NULL, Vs, y, &w, g, H, NULL))
        return NAN;
      /* unknowns z = (s, y[6..]); dy/ds = (s, 0, s, -1/R, 0, -1/R) */
      const double dy[6] = {s, 0, s, -1.0 / R, 0, -1.0 / R};
      const int nz = 1 + (n - 6);
      double J[32 * 32], rhs[32], dz[32];
      double rs = 0;
      for (int i = 0; i < 6; i++)
        rs += g[i] * dy[i];
      rhs[0] = -rs;
      double Jss = g[0] + g[2]; /* second derivative of E in s */
      for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++)
          Jss += dy[i] * H[i * n + j] * dy[j];
      J[0] = Jss;
      for (int c = 1; c < nz; c++) {
        double v = 0;
        for (int i = 0; i < 6; i++)
          v += dy[i] * H[i * n + 5 + c];
        J[c] = J[c * nz] = v;
        rhs[c] = -g[5 + c];
        for (int d = 1; d < nz; d++)
          J[c * nz + d] = H[(5 + c) * n + 5 + d];
      }
      if (tsolve(nz, J, rhs, dz))
        return NAN;
      s += dz[0];
      for (int c = 1; c < nz; c++)
        y[5 + c] += dz[c];
      conv = fabs(dz[0]) < 1e-15;
    }
    if (!conv)
      return NAN;
  }
  return s;
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  double prm[2] = {1e5, 4e-11};
  ds_thick_opts o = {DS_MODEL_SHELL, "neohooke", 2, 1, DS_EFIELD_COUPLED, DS_KIN_EXACT, 0, 0, 0, 1e-3, prm, 2};
  ds_thick *th;
  if (ds_thick_create(ctx, &o, &th))
    return 1;
  const double R = 0.02, s = uniform_sphere(th, R, 15000);
  const double ur0 = R * (s - 1);
  printf("uniform sphere (K=2, KE=1, n_xi=5): s = %.12f, u_r = %.10e m\n", s, ur0);
  TCHECK(isfinite(s) && s > 1, "uniform state failed");
  const int ns[3] = {2, 4, 8};
  for (int k = 1; k <= 4; k++) {
    double err[3];
    printf("k=%d:", k);
    for (int i = 0; i < 3; i++) {
      char s1[32], s2[32], out[128], msg[512];
      snprintf(s1, sizeof s1, "model.order=%d", k);
      snprintf(s2, sizeof s2, "mesh.n=%d", ns[i]);
      const char *sets[2] = {s1, s2};
      snprintf(out, sizeof out, "/tmp/deshell_t517_%d", (int)getpid());
      tc_hist h;
      int rc = tc_run("cases/sphere_uniform.ini", 2, sets, out, &h, msg, sizeof msg);
      TCHECK(rc == 0, "k=%d n=%d: %s", k, ns[i], msg);
      if (rc) {
        err[i] = NAN;
        continue;
      }
      TCHECK(fabs(tc_last(&h, "lambda") - 1) < 1e-12, "k=%d n=%d: did not reach the voltage", k, ns[i]);
      double up = tc_last(&h, "ur_pole"), ub = tc_last(&h, "ur_base");
      err[i] = fabs(up - ur0) / ur0;
      printf("  n=%d u_r %.8e (err %.2e, pole-base %.1e)", ns[i], up, err[i], fabs(up - ub) / ur0);
      if (i < 2)
        tinfo(tfmt("k=%d", k), tfmt("error n=%d", ns[i]), err[i]);
      if (i == 2)
        TFIG(tfmt("k=%d", k), "|pole - base| / u_r, n=8", fabs(up - ub) / ur0, "<", 1e-10);
      tc_free(&h);
      tc_rmdir(out);
    }
    printf("\n");
    const double lim[5] = {0, 5e-3, 3e-4, 1e-4, 1e-5};
    TFIG(tfmt("k=%d", k), "error n=8", err[2], "<", lim[k]);
    if (k >= 2) {
      double rate = log(err[1] / err[2]) / log(2.0);
      printf("      rate (n = 4 -> 8) %.2f\n", rate);
      TFIG(tfmt("k=%d", k), "rate n = 4 -> 8", rate, ">", 2.5);
    }
  }
  ds_thick_destroy(&th);
  ds_ctx_destroy(&ctx);
  return tdone();
}
