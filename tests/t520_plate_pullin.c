/* tests/t520_plate_pullin.c: arc-length through the pull-in maximum of a free dielectric plate
 * (cases/plate_pullin.ini, neo-Hooke, equibiaxial): with the spherical (Crisfield) and the
 * linearised (Riks) constraint the path passes the maximum and follows the descending branch to
 * stretch >= 2; at every converged step the voltage matches the exact homogeneous curve
 * (V/t) sqrt(eps/mu) = sqrt(s^-2 - s^-8) (runtime/app/reference.c, FORMULATION §8): the state is
 * homogeneous, which the elements represent exactly, so only the Newton tolerance is left (measured
 * 5.5e-11, tolerance 5e-10; the path never rises above the maximum by more). Stability: neg_eig is 0
 * before the maximum and >= 1 after it; the first located critical point is a limit point at the exact
 * pull-in voltage (location tolerance 1e-6 in the load factor; measured 6.2e-10, tolerance 6e-9).
 * TEST_TIMEOUT: 600
 */
#include "app/reference.h"
#include "testcase.h"
#include "testutil.h"

int main(void)
{
  ds_ctx *ctx;
  TCHECK(ds_ctx_create(&ctx) == 0, "ctx");
  ds_plate_in pin;
  const double mu = 1e5;
  TCHECK(ds_reference_material_init(ctx, &pin.mat, "neohooke", &mu, 4e-11) == 0, "material");
  pin.t = 1e-3;
  double s_peak = 0, V_peak = 0;
  TCHECK(ds_reference_plate_peak(ctx, &pin, &s_peak, &V_peak) == 0, "peak");
  printf("exact pull-in: s = %.12f, V = %.9f V (normalised %.12f)\n", s_peak, V_peak,
         V_peak / pin.t * sqrt(4e-11 / mu));
  const char *methods[2] = {"solver.method=crisfield", "solver.method=riks"};
  for (int im = 0; im < 2; im++) {
    tc_hist h;
    h.v = NULL;
    char msg[1024], out[256];
    snprintf(out, sizeof out, "/tmp/deshell_t520_%d_%d", (int)getpid(), im);
    int rc = tc_run("cases/plate_pullin.ini", 1, &methods[im], out, &h, msg, sizeof msg);
    TCHECK(rc == 0, "%s: run failed (%d): %s", methods[im], rc, msg);
    if (rc) {
      free(h.v);
      continue;
    }
    double worst = 0, Vmax = 0, s_last = 0;
    int ncrit = 0, first_kind = -1, bad_neg = 0, passed = 0;
    double V_crit = NAN;
    for (int i = 0; i < h.nrow; i++) {
      const double s = tc_get(&h, i, "stretch"), V = tc_get(&h, i, "V");
      double Vex = NAN;
      TCHECK(ds_reference_plate_voltage(ctx, &pin, s, &Vex) == 0, "reference at s = %g", s);
      worst = tmax(worst, fabs(V - Vex) / Vex);
      Vmax = tmax(Vmax, V);
      s_last = s;
      const int neg = tc_geti(&h, i, "neg_eig"), crit = tc_geti(&h, i, "critical");
      if (crit && ncrit++ == 0) {
        first_kind = crit;
        V_crit = V;
      }
      /* stable before the first critical point, unstable after it */
      if ((ncrit == 0 && neg != 0) || (ncrit > 0 && neg < 1))
        bad_neg++;
      if (s > s_peak * 1.01)
        passed = 1;
    }
    printf("%-26s %d steps, last stretch %.6f, max rel. voltage error %.3e, max V %.6f, first critical: kind %d "
           "at V = %.6f (rel. %.2e), %d critical points\n",
           methods[im], h.nrow, s_last, worst, Vmax, first_kind, V_crit, fabs(V_crit - V_peak) / V_peak, ncrit);
    const char *row = methods[im] + strlen("solver.method=");
    TFIG(row, "V rel. error over the path", worst, "<", 5e-10);
    TFIG(row, "last stretch", s_last, ">=", 2.0);
    TCHECK(passed, "%s: did not reach the descending branch", methods[im]);
    TFIG(row, "max V / V_peak - 1", Vmax / V_peak - 1, "<=", 5e-10);
    TFIG(row, "kind of the first critical point", first_kind, "==", 1);
    TFIG(row, "limit point V rel. error", fabs(V_crit - V_peak) / V_peak, "<=", 6e-9);
    TFIG(row, "steps with the wrong stability", bad_neg, "==", 0);
    tinfo(row, "steps", h.nrow);
    tc_free(&h);
    tc_rmdir(out);
  }
  ds_ctx_destroy(&ctx);
  return tdone();
}
