/* tests/t511_cantilever_moment.c: cases/cantilever_moment.ini (16x1 cells, k = 3, Koiter law) rolls
 * into a full circle: tip (mean of the tip edge) against the exact arc R = E I / M at all 20 load
 * levels, within 1e-3 L (the accuracy asked of the scene; the discretisation error of this mesh is
 * 4.6e-4 L at the full circle, measured), for both edge measures; Newton needs at most 20 iterations
 * per level (measured 9).
 * TEST_TIMEOUT: 600
 */
#include "testcase.h"
#include "testutil.h"

int main(void)
{
  const char *measures[] = {"model.edge_measure=weighted", "model.edge_measure=plain"};
  for (int v = 0; v < 2; v++) {
    tc_hist h;
    char msg[1024], out[256];
    snprintf(out, sizeof out, "/tmp/deshell_t511_%d_%d", (int)getpid(), v);
    int rc = tc_run("cases/cantilever_moment.ini", 1, &measures[v], out, &h, msg, sizeof msg);
    TCHECK(rc == 0, "run failed (%d): %s", rc, msg);
    if (rc)
      continue;
    const double L = 12, EI = 1.2e6 * 1e-3 / 12, Mmax = 2 * M_PI * EI / L;
    double worst = 0;
    int maxit = 0, nlev = 0;
    for (int r = 0; r < h.nrow; r++) {
      double lam = tc_get(&h, r, "lambda"), Rr = EI / (lam * Mmax);
      double ux = Rr * sin(L / Rr) - L, uz = Rr * (1 - cos(L / Rr));
      double e = hypot(tc_get(&h, r, "ux_tip") - ux, tc_get(&h, r, "uz_tip") - uz) / L;
      worst = tmax(worst, e);
      maxit = (int)tmax(maxit, tc_geti(&h, r, "newton_its"));
      if (fabs(lam * 20 - round(lam * 20)) < 1e-9)
        nlev++;
    }
    printf("%s: %d levels, worst tip error %.3e L, max Newton iterations %d\n", measures[v], nlev, worst, maxit);
    TFIG(measures[v], "load levels", nlev, "==", 20);
    TFIG(measures[v], "worst tip error / L", worst, "<", 1e-3);
    TFIG(measures[v], "max Newton iterations per level", maxit, "<=", 20);
    tc_free(&h);
    tc_rmdir(out);
  }
  return tdone();
}
