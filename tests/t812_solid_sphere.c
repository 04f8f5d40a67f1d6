/* tests/t812_solid_sphere.c: the 3D counterpart of cases/sphere_uniform.ini (quarter hemisphere with three
 * symmetry planes = a free thick sphere, coupled field, 15 kV) against the exact thick sphere under
 * voltage (ds_reference_sphere_voltage: the voltage of a given inflation; inverted here by bisection
 * below the pull-in maximum).
 *
 * Measured: ur_pole, ur_base (radial displacement of the material midsurface at the pole and on the
 * base circle) and lam_pole (stretch of the material normal line, (b - a)/t exactly) on the
 * sphere meshes (n, layers) = (3, 1) and (6, 2) (element edges 7.9 and 5.2 mm for t = 1 mm: coarse).
 * The check from the discretisation is the observed rate >= 2 between the two meshes (P2: 3
 * asymptotically; observed 2.1-2.5 here, the long study t813 continues the sequence): a wrong model
 * plateaus. The errors on the finer mesh (observed 2.3e-3, 2.1e-3, 5.7e-4) are bounded by the
 * sanity limits 5e-3 (displacements) and 1e-3 (lam).
 * TEST_TIMEOUT: 600
 */
#include "app/reference.h"
#include "testcase.h"
#include "testutil.h"

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  ds_ref_material mat;
  const double prm[1] = {1e5}, R = 0.02, t = 1e-3, V = 15000;
  TCHECK(ds_reference_material_init(ctx, &mat, "neohooke", prm, 4e-11) == 0, "material");
  /* bisection for r_mid with V(r_mid) = V on the rising branch: bracket by a scan */
  double lo = R, hi = R;
  for (int i = 1; i <= 400; i++) {
    double Vi;
    hi = R * (1 + 0.005 * i);
    if (ds_reference_sphere_voltage(ctx, &mat, R, t, hi, &Vi) == 0 && Vi >= V)
      break;
    lo = hi;
  }
  for (int it = 0; it < 200; it++) {
    double mid = 0.5 * (lo + hi), Vm;
    TCHECK(ds_reference_sphere_voltage(ctx, &mat, R, t, mid, &Vm) == 0, "sphere voltage");
    if (Vm < V)
      lo = mid;
    else
      hi = mid;
  }
  const double rm = 0.5 * (lo + hi), ur = rm - R;
  const double A = R - t / 2, B = R + t / 2;
  const double a = cbrt(rm * rm * rm - R * R * R + A * A * A), b = cbrt(B * B * B + a * a * a - A * A * A);
  const double lam = (b - a) / t;
  printf("exact: r_mid = %.12g m, ur = %.9e m, thickness stretch (b - a)/t = %.9f\n", rm, ur, lam);
  const int nn[2] = {3, 6}, nl[2] = {1, 2};
  const char *mon[3] = {"ur_pole", "ur_base", "lam_pole"};
  double err[2][3];
  for (int l = 0; l < 2; l++) {
    char s1[64], s2[64], out[256], msg[2048];
    snprintf(s1, sizeof s1, "mesh.n=%d", nn[l]);
    snprintf(s2, sizeof s2, "model.layers=%d", nl[l]);
    const char *sets[4] = {"model.solid=3d", s1, s2, "solver.threads=1"};
    snprintf(out, sizeof out, "/tmp/deshell_t812_%d_%d", (int)getpid(), l);
    tc_hist h;
    int rc = tc_run("cases/sphere_uniform.ini", 4, sets, out, &h, msg, sizeof msg);
    TCHECK(rc == 0, "(%d, %d): run failed (%d): %s", nn[l], nl[l], rc, msg);
    if (rc) {
      for (int m = 0; m < 3; m++)
        err[l][m] = NAN;
      continue;
    }
    TCHECK(fabs(tc_last(&h, "V") - V) < 1e-9 * V, "did not reach V");
    for (int m = 0; m < 3; m++) {
      const double v = tc_last(&h, mon[m]), ex = m < 2 ? ur : lam;
      err[l][m] = fabs(v / ex - 1);
      printf("(n, layers) = (%d, %d): %-8s %.9e (exact %.9e, rel. error %.3e)\n", nn[l], nl[l], mon[m], v, ex,
             err[l][m]);
      if (l == 0)
        tinfo(mon[m], "rel. error (3, 1)", err[l][m]);
    }
    tc_free(&h);
    tc_rmdir(out);
  }
  for (int m = 0; m < 3; m++) {
    const double rate = log2(err[0][m] / err[1][m]);
    printf("%-8s observed rate %.2f\n", mon[m], rate);
    TFIG(mon[m], "rate (3, 1) -> (6, 2)", rate, ">=", 2.0);
    TFIG(mon[m], "rel. error (6, 2)", err[1][m], "<", m < 2 ? 5e-3 : 1e-3);
  }
  ds_ctx_destroy(&ctx);
  return tdone();
}
