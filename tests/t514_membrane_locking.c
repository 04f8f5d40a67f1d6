/* tests/t514_membrane_locking.c: membrane locking and its cure by Regge interpolation (FORMULATION §6,
 * Neunteufel & Schoeberl 2021). Cantilever of cases/cantilever_moment.ini bent into a half circle
 * (lambda = 0.5, exact tip (-12, 7.6394)), edge measure plain, meshes of 4, 8, 16 cells and k = 1, 2, 3:
 * the error of the tip position in units of L is printed for membrane = plain and regge.
 * Asserted: k = 1 (flat facets, constant strain) is the same for both (to round-off: measured 1.3e-15 L,
 * tolerance 1.5e-14 L); k = 2 plain locks (error 0.59 L on 4 cells, asserted > 0.1 L; on 16 cells 240
 * times the Regge error, asserted > 24); Regge converges (16 cells: k = 2 2.0e-4 L, below 1e-3 L; k = 3
 * 1.6e-4 L, below 2e-4 L, which is the k = 3 error on all three meshes: the scene's own inextensible-arc
 * reference is off by that much, not the mesh).
 * TEST_TIMEOUT: 600
 */
#include "testcase.h"
#include "testutil.h"

static double tip_error(const char *mem, int k, int nx)
{
  char s[5][64];
  snprintf(s[0], 64, "model.membrane=%s", mem);
  snprintf(s[1], 64, "model.order=%d", k);
  snprintf(s[2], 64, "mesh.nx=%d", nx);
  snprintf(s[3], 64, "solver.lambda=0.5");
  snprintf(s[4], 64, "model.edge_measure=plain");
  const char *sets[6] = {s[0], s[1], s[2], s[3], s[4], "solver.steps=10"};
  tc_hist h;
  char msg[512], out[128];
  snprintf(out, sizeof out, "/tmp/deshell_t514_%d", (int)getpid());
  int rc = tc_run("cases/cantilever_moment.ini", 6, sets, out, &h, msg, sizeof msg);
  if (rc) {
    TCHECK(0, "%s k=%d nx=%d: %s", mem, k, nx, msg);
    return NAN;
  }
  TCHECK(fabs(tc_last(&h, "lambda") - 0.5) < 1e-12, "%s k=%d nx=%d: did not reach lambda = 0.5", mem, k, nx);
  double e = hypot(tc_last(&h, "ux_tip") + 12.0, tc_last(&h, "uz_tip") - 24.0 / M_PI) / 12.0;
  tc_free(&h);
  tc_rmdir(out);
  return e;
}

int main(void)
{
  const int nxs[3] = {4, 8, 16};
  double err[2][4][3];
  const char *mem[2] = {"plain", "regge"};
  printf("tip error / L at the half circle     4 cells    8 cells   16 cells\n");
  for (int m = 0; m < 2; m++)
    for (int k = 1; k <= 3; k++) {
      printf("membrane %-6s k = %d            ", mem[m], k);
      for (int i = 0; i < 3; i++) {
        err[m][k][i] = tip_error(mem[m], k, nxs[i]);
        printf(" %10.3e", err[m][k][i]);
      }
      printf("\n");
    }
  for (int m = 0; m < 2; m++)
    for (int k = 1; k <= 3; k++)
      for (int i = 0; i < 3; i++)
        tinfo(tfmt("membrane %s k = %d", mem[m], k), tfmt("%d cells", nxs[i]), err[m][k][i]);
  for (int i = 0; i < 3; i++)
    TFIG(tfmt("k = 1, %d cells", nxs[i]), "|plain - regge| / L", fabs(err[0][1][i] - err[1][1][i]), "<", 1.5e-14);
  TFIG("plain k = 2, 4 cells", "tip error / L (locking)", err[0][2][0], ">", 0.1);
  TFIG("16 cells, k = 2", "plain error / regge error", err[0][2][2] / err[1][2][2], ">", 24);
  TFIG("regge k = 2, 16 cells", "tip error / L", err[1][2][2], "<", 1e-3);
  TFIG("regge k = 3, 16 cells", "tip error / L", err[1][3][2], "<", 2e-4);
  return tdone();
}
