/* tests/t523_sphere_pullin.c: the free thick dielectric sphere (cases/sphere_pullin.ini: quarter
 * hemisphere with symmetry planes, R = 20 mm, t = 1 mm, neo-Hooke, coupled field K = 2, K_E = 1,
 * k = 2) inflated by voltage with arc-length through its pull-in maximum and down the falling
 * branch to a midsurface stretch of 1.275 (1.2 % past the maximum), against the exact 3D thick sphere
 * (ds_reference_sphere_voltage: V for the deformed radius of the material midsurface): at every
 * step the voltage matches within 1e-3 relative at the pole and at the base (the K = 2 model error
 * is O((t/R)^2 / 10) ~ 3e-4, the geometry of the n = 6 quarter mesh adds ~4e-4 (n = 3: 5e-3)); the path passes
 * the maximum and a critical point is located there (measured 1.1e-6 off the exact pull-in voltage,
 * tolerance 1e-5; the path's voltage error is 3.7e-4).
 * TEST_TIMEOUT: 600
 */
#include "app/reference.h"
#include "testcase.h"
#include "testutil.h"

int main(void)
{
  ds_ctx *ctx;
  TCHECK(ds_ctx_create(&ctx) == 0, "ctx");
  ds_ref_material mat;
  const double mu = 1e5, R = 0.02, t = 0.001;
  TCHECK(ds_reference_material_init(ctx, &mat, "neohooke", &mu, 4e-11) == 0, "material");
  /* exact maximum by a fine scan of V(r_mid) refined by golden sections */
  double lo = 1.0, hi = 2.0;
  for (int it = 0; it < 200; it++) {
    double m1 = lo + 0.382 * (hi - lo), m2 = lo + 0.618 * (hi - lo), V1, V2;
    TCHECK(ds_reference_sphere_voltage(ctx, &mat, R, t, R * m1, &V1) == 0, "ref");
    TCHECK(ds_reference_sphere_voltage(ctx, &mat, R, t, R * m2, &V2) == 0, "ref");
    if (V1 < V2)
      lo = m1;
    else
      hi = m2;
  }
  double s_peak = 0.5 * (lo + hi), V_peak;
  TCHECK(ds_reference_sphere_voltage(ctx, &mat, R, t, R * s_peak, &V_peak) == 0, "ref");
  printf("exact thick sphere: pull-in at midsurface stretch %.9f, V = %.6f V\n", s_peak, V_peak);
  tc_hist h;
  h.v = NULL;
  char msg[1024], out[256];
  snprintf(out, sizeof out, "/tmp/deshell_t523_%d", (int)getpid());
  int rc = tc_run("cases/sphere_pullin.ini", 0, NULL, out, &h, msg, sizeof msg);
  TCHECK(rc == 0, "run failed (%d): %s", rc, msg);
  if (!rc) {
    double worst = 0, s_last = 0, V_crit = NAN;
    int ncrit = 0, after = 0;
    for (int i = 0; i < h.nrow; i++) {
      const double V = tc_get(&h, i, "V");
      const char *mons[2] = {"stretch_pole", "stretch_base"};
      for (int k = 0; k < 2; k++) {
        const double s = tc_get(&h, i, mons[k]);
        double Vex;
        TCHECK(ds_reference_sphere_voltage(ctx, &mat, R, t, R * s, &Vex) == 0, "reference at %g", s);
        worst = tmax(worst, fabs(V - Vex) / Vex);
      }
      s_last = tc_get(&h, i, "stretch_pole");
      after += s_last > s_peak * 1.01;
      if (tc_geti(&h, i, "critical") > 0 && ncrit++ == 0)
        V_crit = V;
    }
    printf("%d steps to stretch %.4f (%d past the maximum), max rel. voltage error %.3e; first critical point at "
           "V = %.3f (rel. %.2e), %d critical points\n",
           h.nrow, s_last, after, worst, V_crit, fabs(V_crit - V_peak) / V_peak, ncrit);
    TFIG("sphere_pullin", "V rel. error over the path", worst, "<", 1e-3);
    TFIG("sphere_pullin", "last stretch", s_last, ">=", 1.275);
    TFIG("sphere_pullin", "steps past the maximum", after, ">=", 2);
    TFIG("sphere_pullin", "critical points", ncrit, ">=", 1);
    TFIG("sphere_pullin", "critical point V rel. error", fabs(V_crit - V_peak) / V_peak, "<", 1e-5);
    tc_rmdir(out);
  }
  tc_free(&h);
  ds_ctx_destroy(&ctx);
  return tdone();
}
