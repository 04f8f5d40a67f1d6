/* tests/t521_sphere_pressure.c: a thin neo-Hooke sphere under follower internal pressure
 * (cases/sphere_pressure.ini: R = 20 mm, t = 0.2 mm, mu = 100 kPa, no field, K = 2; quarter
 * hemisphere, n = 12, k = 2, symmetry planes x, y, z = 0) with arc-length through the pressure
 * maximum, against the membrane solution derived in the case file:
 *   equibiaxial stretch l, thickness t / l^2, radius l R, Cauchy hoop stress
 *   sigma = 2 (l^2 - l^-4) Psi_1 = mu (l^2 - l^-4); Laplace p = 2 sigma (t / l^2) / (l R):
 *   p(l) = (2 t mu / R) (l^-1 - l^-7), maximum (2 t mu / R)(7^-1/6 - 7^-7/6) at l = 7^(1/6).
 * Tolerance 2e-3 at every step: the geometry of the quarter mesh gives 1.2e-3 at small strain
 * with n = 12 (1.2e-2 at n = 6, 0.12 at n = 3: rate h^3.3), the membrane model's own error is
 * O((t/R)^2) = 1e-4 (measured 1.2e-3 over the path). The pressure maximum must be located as a limit
 * point (measured 7.0e-6 off the membrane maximum, tolerance 7e-5), and the path must go past it
 * (stretch 1.39) with neg_eig >= 1 there.
 * TEST_TIMEOUT: 900
 */
#include "testcase.h"
#include "testutil.h"

static double membrane(double l) { return 2.0 * 0.0002 * 1e5 / 0.02 * (1.0 / l - pow(l, -7.0)); }

int main(void)
{
  const double pmax = membrane(pow(7.0, 1.0 / 6.0)), P1 = 1500.0; /* load.pressure of the case */
  printf("membrane maximum: p = %.6f Pa at stretch %.9f\n", pmax, pow(7.0, 1.0 / 6.0));
  tc_hist h;
  h.v = NULL;
  char msg[1024], out[256];
  snprintf(out, sizeof out, "/tmp/deshell_t521_%d", (int)getpid());
  int rc = tc_run("cases/sphere_pressure.ini", 0, NULL, out, &h, msg, sizeof msg);
  TCHECK(rc == 0, "run failed (%d): %s", rc, msg);
  if (!rc) {
    double worst = 0, p_crit = NAN, s_last = 0;
    int kind = 0, past_unstable = 0;
    for (int i = 0; i < h.nrow; i++) {
      const double p = tc_get(&h, i, "lambda") * P1;
      const char *mons[2] = {"stretch_pole", "stretch_base"};
      for (int k = 0; k < 2; k++)
        worst = tmax(worst, fabs(p / membrane(tc_get(&h, i, mons[k])) - 1.0));
      const int crit = tc_geti(&h, i, "critical");
      if (crit && !kind) {
        kind = crit;
        p_crit = p;
      }
      s_last = tc_get(&h, i, "stretch_pole");
      if (s_last > pow(7.0, 1.0 / 6.0) && tc_geti(&h, i, "neg_eig") >= 1)
        past_unstable++;
    }
    printf("%d steps to stretch %.4f, max rel. error against the membrane p(l) %.3e; first critical point: kind %d "
           "at p = %.4f Pa (rel. %.2e)\n",
           h.nrow, s_last, worst, kind, p_crit, fabs(p_crit / pmax - 1));
    TFIG("sphere_pressure", "p rel. error over the path", worst, "<", 2e-3);
    TFIG("sphere_pressure", "kind of the first critical point", kind, "==", 1);
    TFIG("sphere_pressure", "limit point p rel. error", fabs(p_crit / pmax - 1), "<", 7e-5);
    TFIG("sphere_pressure", "last stretch", s_last, ">=", 1.39);
    TFIG("sphere_pressure", "unstable steps past the maximum", past_unstable, ">=", 1);
    tc_rmdir(out);
  }
  tc_free(&h);
  return tdone();
}
