/* tests/t550_plate_branch.c: an arc-length path stays on the branch it is on when no branch switch is
 * asked for. The free plate through pull-in (cases/plate_pullin.ini) made thin, t = 0.2 mm with
 * mu = 75 kPa, eps = 4.3e-11 F/m: past its maximum the uniform state bifurcates many times in a few
 * hundred volts (neg_eig climbs to 7), and the inverse iteration of the critical mode mixes the limit
 * mode with bifurcation modes there. With the spherical (Crisfield) and the linearised (Riks) constraint
 * every converged state must be the uniform one: the voltage of the exact homogeneous curve
 * (V/t) sqrt(eps/mu) = sqrt(s^-2 - s^-8) at the monitored stretch (runtime/app/reference.c, FORMULATION
 * §8; the elements represent the homogeneous state exactly, so only the Newton tolerance is left).
 * Measured worst relative voltage error 3.9e-11 (Crisfield) and 4.8e-12 (Riks); tolerance 4e-10,
 * about 10 times (a path that leaves the uniform state for a bifurcated one is off by 1e-4 and more).
 * Also: the path passes the maximum and reaches stretch 2 with the first located critical point the
 * limit point at the exact pull-in voltage within the location tolerance, 1e-6 of the load factor
 * (measured 3.9e-9 and 1.2e-8).
 */
#include "app/reference.h"
#include "testcase.h"
#include "testutil.h"

int main(void)
{
  ds_ctx *ctx;
  TCHECK(ds_ctx_create(&ctx) == 0, "ctx");
  ds_plate_in pin;
  const double mu = 7.5e4, eps = 4.3e-11;
  TCHECK(ds_reference_material_init(ctx, &pin.mat, "neohooke", &mu, eps) == 0, "material");
  pin.t = 2e-4;
  double s_peak = 0, V_peak = 0;
  TCHECK(ds_reference_plate_peak(ctx, &pin, &s_peak, &V_peak) == 0, "peak");
  printf("exact pull-in: s = %.12f, V = %.9f V\n", s_peak, V_peak);
  const char *methods[2] = {"solver.method=crisfield", "solver.method=riks"};
  for (int im = 0; im < 2; im++) {
    tc_hist h;
    h.v = NULL;
    char msg[1024], out[256];
    snprintf(out, sizeof out, "/tmp/deshell_t550_%d_%d", (int)getpid(), im);
    const char *sets[] = {methods[im], "geometry.t=0.0002", "material.mu=7.5e4", "material.eps=4.3e-11"};
    int rc = tc_run("cases/plate_pullin.ini", 4, sets, out, &h, msg, sizeof msg);
    TCHECK(rc == 0, "%s: run failed (%d): %s", methods[im], rc, msg);
    if (rc) {
      free(h.v);
      continue;
    }
    double worst = 0, s_last = 0, V_crit = NAN;
    int ncrit = 0, first_kind = -1, passed = 0, worst_row = -1;
    for (int i = 0; i < h.nrow; i++) {
      const double s = tc_get(&h, i, "stretch"), V = tc_get(&h, i, "V");
      double Vex = NAN;
      TCHECK(ds_reference_plate_voltage(ctx, &pin, s, &Vex) == 0, "reference at s = %g", s);
      const double e = fabs(V - Vex) / Vex;
      if (!(e <= worst)) {
        worst = e; /* NaN sticks */
        worst_row = i + 1;
      }
      s_last = s;
      const int crit = tc_geti(&h, i, "critical");
      if (crit && ncrit++ == 0) {
        first_kind = crit;
        V_crit = V;
      }
      if (s > s_peak * 1.01)
        passed = 1;
    }
    printf("%-26s %d steps, last stretch %.6f, max rel. voltage error %.3e (row %d), first critical: kind %d at "
           "V = %.6f (rel. %.2e), %d critical points\n",
           methods[im], h.nrow, s_last, worst, worst_row, first_kind, V_crit, fabs(V_crit - V_peak) / V_peak, ncrit);
    const char *row = methods[im] + strlen("solver.method=");
    TFIG(row, "V rel. error over the path (uniform branch)", worst, "<", 4e-10);
    TFIG(row, "last stretch", s_last, ">=", 2.0);
    TCHECK(passed, "%s: did not reach the descending branch", methods[im]);
    TFIG(row, "kind of the first critical point", first_kind, "==", 1);
    TFIG(row, "limit point V rel. error", fabs(V_crit - V_peak) / V_peak, "<=", 1e-6);
    tinfo(row, "steps", h.nrow);
    tc_free(&h);
    tc_rmdir(out);
  }
  ds_ctx_destroy(&ctx);
  return tdone();
}
