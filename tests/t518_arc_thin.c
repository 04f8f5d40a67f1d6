/* tests/t518_arc_thin.c: the plane-strain arc (cases/arc_planestrain.ini, k = 3, 62 cells) in the thin
 * limit t/R = 1e-4 at the normalised field 0.5 (t = 2 um, V = 50 V) against the exact 3D sector
 * (the thin limit of the paper's arc).
 *
 * The hinge/roller arc has a soft uniform bending mode (stiffness ~ mu t^3 / R^2): at t/R = 1e-4 a
 * residual of 4e-14 N along it leaves an error of ~1e-3 in uy_apex, so the path is only right if the
 * Newton test looks at the increment and the energy, not at the residual alone.
 * Expected error: model error of (K, K_E) = (2, 1) ~ 1.2 (t/R)^2 = 1.2e-8 in uy_apex at most (the
 * uniform-state solve of the kernels, as t204), discretisation error of this mesh < 1e-7, the
 * reference good to 3e-12 (a 50-digit mpmath solve of the same sector equations). Measured (Release
 * and Debug+ASan): ux_edge 2.2e-12, uy_apex 1.9e-11; tolerances 2e-11 and 2e-10, about 10 times.
 * Newton iterations per step: at most 2 more than the same arc at t/R = 1e-2.
 * TEST_TIMEOUT: 600
 */
#include "app/reference.h"
#include "testcase.h"
#include "testutil.h"

/* run the arc at t/R; errors against 3D and the largest number of Newton iterations of a step */
static int arc(double tR, double *eux, double *euy, int *maxits)
{
  const double t = tR * 0.02, V = 0.5 * t * sqrt(1e5 / 4e-11);
  double rux = NAN, ruy = NAN;
  TCHECK(tc_arc_sector(DS_REF_COUPLED, t, V, &rux, &ruy) == 0, "reference at t/R = %g", tR);
  char st[64], sv[64], out[256], msg[1024];
  snprintf(st, sizeof st, "geometry.t=%.17g", t);
  snprintf(sv, sizeof sv, "load.V=%.17g", V);
  const char *sets[] = {st, sv, "model.order=3", "mesh.nx=62"};
  snprintf(out, sizeof out, "/tmp/deshell_t518_%d_%g", (int)getpid(), tR);
  tc_hist h;
  int rc = tc_run("cases/arc_planestrain.ini", 4, sets, out, &h, msg, sizeof msg);
  TCHECK(rc == 0, "t/R = %g: run failed (%d): %s", tR, rc, msg);
  if (rc)
    return rc;
  TCHECK(fabs(tc_last(&h, "lambda") - 1) < 1e-12, "t/R = %g: did not reach V_max", tR);
  *eux = fabs(tc_last(&h, "ux_edge") - rux) / fabs(rux);
  *euy = fabs(tc_last(&h, "uy_apex") - ruy) / fabs(ruy);
  *maxits = 0;
  for (int i = 0; i < h.nrow; i++)
    *maxits = (int)tmax(*maxits, tc_geti(&h, i, "newton_its"));
  printf("t/R = %-6g ux_edge error %.3e  uy_apex error %.3e  Newton iterations per step <= %d (%d steps)\n", tR,
         *eux, *euy, *maxits, h.nrow);
  tc_free(&h);
  tc_rmdir(out);
  return 0;
}

int main(void)
{
  double eux, euy, eux2, euy2;
  int its, its2;
  if (arc(1e-4, &eux, &euy, &its) == 0) {
    TFIG("t/R = 1e-4", "ux_edge rel. error", eux, "<", 2e-11);
    TFIG("t/R = 1e-4", "uy_apex rel. error", euy, "<", 2e-10);
    if (arc(1e-2, &eux2, &euy2, &its2) == 0) {
      tinfo("t/R = 1e-2", "ux_edge rel. error", eux2);
      tinfo("t/R = 1e-2", "uy_apex rel. error", euy2);
      tinfo("t/R = 1e-2", "max Newton iterations per step", its2);
      TFIG("t/R = 1e-4", "max Newton iterations per step", its, "<=", its2 + 2);
    }
  }
  return tdone();
}
