/* tests/t514_membrane_locking.c: membrane locking and its cure by Regge interpolation (FORMULATION §6,
 * Neunteufel & Schoeberl 2021). Cantilever of cases/cantilever_moment.ini bent into a half circle
 * (lambda = 0.5, exact tip (-12, 7.6394)), edge measure plain, meshes of 4, 8, 16 cells and k = 1, 2, 3:
 * the error of the tip position in units of L is printed for membrane = plain and regge.
 * Asserted: k = 1 (flat facets, constant strain) is identical for both; k = 2 plain locks (error
 * > 0.1 L on 4 cells, still > 5 times the Regge error on 16 cells); Regge converges (16 cells: k = 2
 * below 1e-3 L, k = 3 below 2e-4 L).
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
  int r = h.nrow - 1;
  double e = hypot(tc_get(&h, r, "ux_tip") + 12.0, tc_get(&h, r, "uz_tip") - 24.0 / M_PI) / 12.0;
  free(h.v);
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
  for (int i = 0; i < 3; i++)
    TCHECK(fabs(err[0][1][i] - err[1][1][i]) < 1e-12, "k = 1 differs between plain and regge");
  TCHECK(err[0][2][0] > 0.1, "k = 2 plain does not lock on 4 cells (%.3e)", err[0][2][0]);
  TCHECK(err[0][2][2] > 5 * err[1][2][2], "k = 2 plain not clearly worse than regge on 16 cells");
  TCHECK(err[1][2][2] < 1e-3, "regge k = 2, 16 cells: %.3e", err[1][2][2]);
  TCHECK(err[1][3][2] < 2e-4, "regge k = 3, 16 cells: %.3e", err[1][3][2]);
  printf("%d failures\n", t_failures);
  return t_failures ? 1 : 0;
}
