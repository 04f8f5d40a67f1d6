/* tests/t527_balloon.c: the balloon actuator (cases/balloon.ini: quarter hemisphere with symmetry planes,
 * R = 20 mm, t = 1 mm, neo-Hooke, coupled field K = 2, K_E = 1, k = 2, n = 12): stage 1 inflates it by a
 * follower pressure to 4 kPa, stage 2 holds the pressure and raises the voltage through the pull-in maximum,
 * against the exact thick sphere with an internal pressure (ds_reference_sphere_pressure: the follower
 * pressure on the midsurface equals the inner-face pressure of the incompressible sphere).
 * Checked at every step, at the pole and at the base:
 *  - the pressure the exact sphere needs at the run's (r_mid, V) against the run's: lambda p0 in stage 1, the
 *    held p0 in stage 2 (the stage-hold test), relative to p0; tolerance 2e-3: the error is the mesh's,
 *    O(h^4) (measured 1.1e-2 with n = 6, 7.4e-4 with n = 12 at the first step, 2.3e-4 at most afterwards);
 *  - the pull-in located as a critical point at the exact maximum of V(r_mid) at p0: relative 1e-4
 *    (measured 9.2e-6);
 *  - the volume monitor against pi r^3 / 6 of the uniform sphere of the pole's radius, relative 5e-4: the
 *    enclosed volume of the reference mesh is 1.3e-5 off, the deformed one 8.1e-5 (the discrete radius
 *    varies over the nodes by the same O(h^4) error, and the volume by 3 times it);
 *  - the charge monitor against the thick sphere's Q = 4 pi eps V a b / (b - a) / 8 (a quarter of the
 *    hemisphere), relative 1e-3 (measured 1.2e-4: model and mesh error);
 *  - the capacitance against Q / V (the secant capacitance), relative 1e-12.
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
  const double mu = 1e5, R = 0.02, t = 0.001, eps = 4e-11, p0 = 4000;
  TCHECK(ds_reference_material_init(ctx, &mat, "neohooke", &mu, eps) == 0, "material");
  /* the exact pull-in maximum of V(r_mid) at the held pressure: golden sections */
  double lo = 1.05, hi = 2.0;
  for (int it = 0; it < 200; it++) {
    double m1 = lo + 0.382 * (hi - lo), m2 = lo + 0.618 * (hi - lo), V1, V2;
    TCHECK(ds_reference_sphere_voltage_p(ctx, &mat, R, t, R * m1, p0, &V1) == 0, "ref");
    TCHECK(ds_reference_sphere_voltage_p(ctx, &mat, R, t, R * m2, p0, &V2) == 0, "ref");
    if (V1 < V2)
      lo = m1;
    else
      hi = m2;
  }
  double s_peak = 0.5 * (lo + hi), V_peak;
  TCHECK(ds_reference_sphere_voltage_p(ctx, &mat, R, t, R * s_peak, p0, &V_peak) == 0, "ref");
  printf("exact thick sphere under %g Pa: pull-in at midsurface stretch %.9f, V = %.6f V\n", p0, s_peak, V_peak);

  char msg[1024], out[256];
  /* the mesh's own error of the enclosed volume: the reference quarter sphere (no load, one step) */
  double vol_err0 = NAN;
  {
    tc_hist h0;
    h0.v = NULL;
    snprintf(out, sizeof out, "/tmp/deshell_t527_%d_ref", (int)getpid());
    const char *sets[] = {"load.stages=pressure", "load.pressure=1e-9", "load.V=0", "load.stage_steps=1",
                          "solver.method=load", "solver.stop_monitor=", "monitor.charge.type=volume",
                          "monitor.capacitance.type=volume"};
    int rc = tc_run("cases/balloon.ini", 8, sets, out, &h0, msg, sizeof msg);
    TCHECK(rc == 0 && h0.nrow == 1, "reference-state run failed (%d): %s", rc, msg);
    if (rc == 0 && h0.nrow == 1)
      vol_err0 = fabs(tc_get(&h0, 0, "volume") / (M_PI * R * R * R / 6) - 1);
    printf("enclosed volume of the reference mesh: relative error %.3e\n", vol_err0);
    TCHECK(isfinite(vol_err0) && vol_err0 < 1e-4, "reference volume error %.3e", vol_err0);
    tc_rmdir(out);
    free(h0.v);
  }

  tc_hist h;
  h.v = NULL;
  snprintf(out, sizeof out, "/tmp/deshell_t527_%d", (int)getpid());
  int rc = tc_run("cases/balloon.ini", 0, NULL, out, &h, msg, sizeof msg);
  TCHECK(rc == 0, "run failed (%d): %s", rc, msg);
  if (!rc) {
    double e_p = 0, e_vol = 0, e_q = 0, e_c = 0, s_last = 0, V_crit = NAN;
    int n1 = 0, n2 = 0, ncrit = 0, after = 0;
    for (int i = 0; i < h.nrow; i++) {
      const int stage = (int)tc_get(&h, i, "stage");
      const double lam = tc_get(&h, i, "lambda"), V = tc_get(&h, i, "V");
      const char *mons[2] = {"stretch_pole", "stretch_base"};
      for (int k = 0; k < 2; k++) {
        const double s = tc_get(&h, i, mons[k]);
        double ex;
        TCHECK(ds_reference_sphere_pressure(ctx, &mat, R, t, R * s, stage == 1 ? 0.0 : V, &ex) == 0,
               "reference at %g", s);
        e_p = fmax(e_p, fabs((stage == 1 ? lam * p0 : p0) - ex) / p0);
        n1 += k == 0 && stage == 1;
        n2 += k == 0 && stage == 2;
      }
      const double s = tc_get(&h, i, "stretch_pole"), r = R * s;
      e_vol = fmax(e_vol, fabs(tc_get(&h, i, "volume") / (M_PI * r * r * r / 6) - 1));
      if (stage == 2) {
        /* the deformed faces a, b of the incompressible sphere, and its charge 4 pi eps V a b / (b - a) */
        const double A = R - t / 2, B = R + t / 2, d3 = r * r * r - R * R * R;
        const double a = cbrt(A * A * A + d3), b = cbrt(B * B * B + d3);
        const double Qex = M_PI * eps * V * a * b / (b - a) / 2, Q = tc_get(&h, i, "charge");
        e_q = fmax(e_q, fabs(Q - Qex) / Qex);
        e_c = fmax(e_c, fabs(tc_get(&h, i, "capacitance") * V - Q) / Q);
      }
      s_last = s;
      after += stage == 2 && s > s_peak * 1.01;
      if (tc_get(&h, i, "critical") > 0 && ncrit++ == 0)
        V_crit = V;
    }
    printf("stage 1: %d steps, stage 2: %d steps to stretch %.4f (%d past the maximum); pressure error %.3e of p0; "
           "first critical point at V = %.3f (rel. %.2e); volume error %.3e, charge error %.3e, capacitance error "
           "%.3e\n",
           n1, n2, s_last, after, e_p, V_crit, fabs(V_crit - V_peak) / V_peak, e_vol, e_q, e_c);
    TCHECK(n1 >= 3 && n2 >= 3, "too few steps in a stage (%d, %d)", n1, n2);
    TCHECK(e_p < 2e-3, "pressure off the exact sphere by %.3e of p0", e_p);
    TCHECK(after >= 2, "the path did not go past the pull-in maximum");
    TCHECK(ncrit >= 1 && fabs(V_crit - V_peak) < 1e-4 * V_peak, "no critical point at the maximum");
    TCHECK(e_vol < 5e-4, "volume off pi r^3 / 6 by %.3e", e_vol);
    TCHECK(e_q < 1e-3, "charge off the thick sphere's by %.3e", e_q);
    TCHECK(e_c < 1e-12, "capacitance is not Q / V (%.3e)", e_c);
    tc_rmdir(out);
  }
  free(h.v);
  ds_ctx_destroy(&ctx);
  return tdone();
}
