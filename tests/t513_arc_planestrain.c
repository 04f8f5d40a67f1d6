/* tests/t513_arc_planestrain.c: cases/arc_planestrain.ini (62 triangles, k = 2) at V_max against
 * the semi-analytic 3D plane-strain sector (runtime/app/reference.c; displacements of the material
 * midsurface R = R_mid, which is what the shell's midsurface is) for each field variant:
 * coupled (K, K_E) = (2, 1), uncoupled K = 2, constant K = 1: ux_edge and uy_apex within 1e-3
 * relative to the 3D values. The errors are the model's own (t/R = 0.05: for K = 2 ~2.5e-3 in the change
 * of opening angle, t204) and the mesh's (the constant field with K = 1 is exact in the model, so its
 * errors are the discretisation's; uy_apex is a small difference of displacements, its relative error
 * the larger). Measured (Release and Debug+ASan) ux_edge / uy_apex: coupled 3.5e-5 / 3.0e-4, uncoupled
 * 4.1e-5 / 9.2e-4, constant 5.8e-9 / 4.6e-5; tolerances about 10 times these, at most 1e-3 (the
 * uncoupled uy_apex is held to 1e-3, a margin of 1.1). The Kirchhoff-Love shell (uncoupled field, its
 * best case) deviates from the coupled 3D solution by 0.15 (ux_edge) and 1.4 (uy_apex): asserted
 * > 0.05 and > 0.5.
 * TEST_TIMEOUT: 600
 */
#include "app/reference.h"
#include "testcase.h"
#include "testutil.h"

int main(void)
{
  struct { const char *sets[3]; int nset, ref; double tolx, toly; int expect_off; const char *label; } cases[] = {
      {{"model.efield=coupled", "model.K=2", "model.KE=1"}, 3, DS_REF_COUPLED, 3e-4, 1e-3, 0, "coupled K=2 KE=1"},
      {{"model.efield=uncoupled", "model.K=2", NULL}, 2, DS_REF_UNCOUPLED, 4e-4, 1e-3, 0, "uncoupled K=2"},
      {{"model.efield=constant", "model.K=1", NULL}, 2, DS_REF_CONSTANT, 5e-8, 4e-4, 0, "constant K=1"},
      {{"model.shell=kl", "model.efield=uncoupled", NULL}, 2, DS_REF_COUPLED, 0.05, 0.5, 1,
       "KL (uncoupled) vs coupled 3D"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    double rux = NAN, ruy = NAN;
    TCHECK(tc_arc_sector(cases[i].ref, 1e-3, 25000, &rux, &ruy) == 0, "reference");
    tc_hist h;
    char msg[1024], out[256];
    snprintf(out, sizeof out, "/tmp/deshell_t513_%d_%zu", (int)getpid(), i);
    int rc = tc_run("cases/arc_planestrain.ini", cases[i].nset, cases[i].sets, out, &h, msg, sizeof msg);
    TCHECK(rc == 0, "%s: run failed (%d): %s", cases[i].label, rc, msg);
    if (rc)
      continue;
    double lam = tc_last(&h, "lambda"), ux = tc_last(&h, "ux_edge"), uy = tc_last(&h, "uy_apex");
    double eux = fabs(ux - rux) / fabs(rux), euy = fabs(uy - ruy) / fabs(ruy);
    printf("%-30s ux_edge %.6e (3D %.6e, %.2e)  uy_apex %.6e (3D %.6e, %.2e)\n", cases[i].label, ux, rux, eux, uy,
           ruy, euy);
    TCHECK(fabs(lam - 1) < 1e-12, "%s: did not reach V_max", cases[i].label);
    TFIG(cases[i].label, "ux_edge rel. error", eux, cases[i].expect_off ? ">" : "<", cases[i].tolx);
    TFIG(cases[i].label, "uy_apex rel. error", euy, cases[i].expect_off ? ">" : "<", cases[i].toly);
    tc_free(&h);
    tc_rmdir(out);
  }
  return tdone();
}
