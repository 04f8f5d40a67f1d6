/* tests/t522_euler_strip.c: Euler buckling and the post-buckled elastica of a clamped-free flat
 * strip under an axial end load (cases/euler_strip.ini: Koiter law, nu = 0, 16 x 1 cells, k = 3).
 * The perfect strip stays straight; the inertia change is located and classified as a bifurcation
 * at P_cr = pi^2 EI / (4 L^2) (the strip is extensible: the shell's value is lower by the axial strain,
 * ~2e-5; measured 2.0e-5, tolerance 2e-4); the path switches to the buckled branch (solver.branch = plus) and follows
 * it to 1.5 P_cr. On that branch the tip deflection w and the shortening d match Euler's elastica
 * (runtime/app/reference.c) within 1 % wherever w >= 0.1 L (closer to P_cr both are small and d holds
 * the membrane shortening P L / (E A), not in the elastica); both constraints (riks, crisfield).
 * TEST_TIMEOUT: 900
 */
#include "app/reference.h"
#include "testcase.h"
#include "testutil.h"

int main(void)
{
  ds_ctx *ctx;
  TCHECK(ds_ctx_create(&ctx) == 0, "ctx");
  const double L = 1.0, ratio_max = 1.5; /* the case's load at lambda = 1, in units of P_cr */
  const char *methods[2] = {"solver.method=riks", "solver.method=crisfield"};
  for (int im = 0; im < 2; im++) {
    tc_hist h;
    h.v = NULL;
    char msg[1024], out[256];
    snprintf(out, sizeof out, "/tmp/deshell_t522_%d_%d", (int)getpid(), im);
    int rc = tc_run("cases/euler_strip.ini", 1, &methods[im], out, &h, msg, sizeof msg);
    TCHECK(rc == 0, "%s: run failed (%d): %s", methods[im], rc, msg);
    if (rc) {
      free(h.v);
      continue;
    }
    int nbif = 0, nbranch = 0, ncmp = 0;
    double Pc = NAN, ew = 0, ed = 0, wmax = 0, wpre = 0;
    for (int i = 0; i < h.nrow; i++) {
      const int crit = tc_geti(&h, i, "critical");
      const double ratio = tc_get(&h, i, "lambda") * ratio_max;
      const double w = tc_get(&h, i, "uz_tip") / L, d = -tc_get(&h, i, "ux_tip") / L;
      if (crit == 2 && nbif++ == 0)
        Pc = ratio;
      nbranch += crit == 3;
      if (nbranch && fabs(w) >= 0.1) {
        double we, de;
        TCHECK(ds_reference_elastica(ctx, ratio, &we, &de, NULL) == 0, "elastica at %g", ratio);
        ew = tmax(ew, fabs(fabs(w) - we) / we);
        ed = tmax(ed, fabs(d - de) / de);
        wmax = tmax(wmax, fabs(w));
        ncmp++;
      }
      if (!nbranch)
        wpre = tmax(wpre, fabs(w));
    }
    printf("%-26s %d steps, bifurcation at P / P_cr = %.6f (%.2e), elastica over %d steps up to w = %.3f L: "
           "max rel. error w %.2e, shortening %.2e\n",
           methods[im], h.nrow, Pc, fabs(Pc - 1), ncmp, wmax, ew, ed);
    const char *row = methods[im] + strlen("solver.method=");
    TFIG(row, "max |w| / L before the branch switch", wpre, "<", 1e-15);
    TFIG(row, "bifurcations located", nbif, "==", 1);
    TFIG(row, "|P_bif / P_cr - 1|", fabs(Pc - 1), "<", 2e-4);
    TFIG(row, "branch switches", nbranch, "==", 1);
    TFIG(row, "post-buckled steps compared", ncmp, ">=", 5);
    TFIG(row, "max w / L", wmax, ">", 0.7);
    TFIG(row, "w rel. error vs elastica", ew, "<", 0.01);
    TFIG(row, "shortening rel. error vs elastica", ed, "<", 0.01);
    TCHECK(fabs(tc_last(&h, "lambda") - 1) < 1e-12, "%s: did not reach 1.5 P_cr", methods[im]);
    tc_free(&h);
    tc_rmdir(out);
  }
  ds_ctx_destroy(&ctx);
  return tdone();
}
