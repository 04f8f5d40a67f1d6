/* tests/t532_creep_solid.c: the creep of cases/creep_uniform.ini on the 3D counterpart (model.solid = 3d: the
 * plate as a body of Taylor-Hood tetrahedra, viscous branches at every quadrature point, kernels
 * visco_<law>_solid) agrees with the shell row by row.
 *
 * On the uniform state the shell (K = 2, coupled field) is exact, as is the body (a homogeneous deformation
 * is in the P2/P1 spaces), and both integrate the same evolution law with the same scheme; so the shell's model
 * error there is zero and the histories agree to the Newton tolerances (1e-9), in fact to round-off, as Newton
 * converges quadratically: every row's stretch and thickness stretch within 5e-11 and 8e-10 (measured at most
 * 4.5e-12 and 8.1e-11, implicit Euler with one branch: margin 10), with one neo-Hooke branch and with a second,
 * Mooney-Rivlin branch, for the trapezoidal rule and implicit Euler (dt = 0.05 s, t_end = 1 s).
 * TEST_TIMEOUT: 600
 */
#include "testcase.h"
#include "testutil.h"

int main(void)
{
  const char *two[4] = {"viscous.b2.law=mooneyrivlin", "viscous.b2.mu1=2e4", "viscous.b2.mu2=1e4",
                        "viscous.b2.tau=0.25"};
  const char *schemes[2] = {"time.internal=trapezoidal", "time.internal=euler"};
  double worst = 0;
  for (int nb = 1; nb <= 2; nb++)
    for (int sc = 0; sc < 2; sc++) {
      tc_hist h[2] = {{0}, {0}};
      for (int m = 0; m < 2; m++) {
        const char *sets[16] = {schemes[sc], "time.adapt=off", "time.dt=0.05", "time.end=1", "output.every=0",
                                "output.checkpoint=off"};
        int ns = 6;
        if (m == 1) {
          sets[ns++] = "model.solid=3d";
          sets[ns++] = "solver.inertia=off";
        }
        for (int i = 0; nb == 2 && i < 4; i++)
          sets[ns++] = two[i];
        char out[256], msg[2048];
        snprintf(out, sizeof out, "/tmp/deshell_t532_%d_%d", (int)getpid(), m);
        const int rc = tc_run("cases/creep_uniform.ini", ns, sets, out, &h[m], msg, sizeof msg);
        TCHECK(rc == 0, "%s, %d branches: run failed (%d): %s", m ? "3D" : "shell", nb, rc, msg);
        tc_rmdir(out);
      }
      TCHECK(h[0].nrow == h[1].nrow && h[0].nrow > 20, "rows %d vs %d", h[0].nrow, h[1].nrow);
      double es = 0, el = 0;
      for (int i = 0; i < h[0].nrow && i < h[1].nrow; i++) {
        const double d1 = fabs(tc_get(&h[0], i, "stretch") - tc_get(&h[1], i, "stretch"));
        const double d2 = fabs(tc_get(&h[0], i, "lam") - tc_get(&h[1], i, "lam"));
        const double d3 = fabs(tc_get(&h[0], i, "time") - tc_get(&h[1], i, "time"));
        es = isfinite(d1) && d3 == 0 ? fmax(es, d1) : INFINITY;
        el = isfinite(d2) ? fmax(el, d2) : INFINITY;
      }
      printf("%d branch%s, %-25s %d rows: max |s_shell - s_3D| %.2e, max |lam_shell - lam_3D| %.2e (final s %.9f)\n",
             nb, nb > 1 ? "es" : "", schemes[sc], h[0].nrow, es, el, tc_get(&h[0], h[0].nrow - 1, "stretch"));
      TCHECK(es <= 5e-11 && el <= 8e-10, "%d branches, %s: shell and 3D differ by %.3e (s), %.3e (lam)", nb, schemes[sc],
             es, el);
      worst = fmax(worst, fmax(es, el));
      free(h[0].v);
      free(h[1].v);
    }
  printf("worst difference %.3e\n%d failures\n", worst, t_failures);
  return tdone();
}
