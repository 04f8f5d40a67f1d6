/* tests/t516_edge_measure.c: consistency of the edge-angle measure at large membrane strain
 * (FORMULATION §6). The plane-strain arc of cases/arc_planestrain.ini at 25 kV stretches the hoop
 * direction by 7.5 % in a uniform state whose exact shell solution the kernels give without a mesh
 * (tests/testuniform.h: K = 2, K_E = 1, n_xi = 8). k = 1 (flat facets: all bending in the edge
 * angles) and k = 2 on meshes of 16, 32, 64 cells: the weighted measure converges to the uniform
 * state (k = 1 at second order: asserted error < 1e-4 at 64 cells and a rate > 1.5; k = 2 at fourth
 * order: < 1e-8 at 64 cells, rate > 3); the plain measure keeps an O(strain) bias (k = 1 > 1 % at 64 cells; k = 2
 * converges to a value off by > 1e-4). The converged values and rates are printed. Orders k = 3, 4
 * (weighted, 16 cells) are asserted below 1e-8 and 1e-10.
 * TEST_TIMEOUT: 600
 */
#include "testcase.h"
#include "testuniform.h"

static double fe_ux(const char *measure, int k, int nx, double *uy)
{
  char s[3][64];
  snprintf(s[0], 64, "model.edge_measure=%s", measure);
  snprintf(s[1], 64, "model.order=%d", k);
  snprintf(s[2], 64, "mesh.nx=%d", nx);
  const char *sets[4] = {s[0], s[1], s[2], "model.nxi=8"};
  tc_hist h;
  char msg[512], out[128];
  snprintf(out, sizeof out, "/tmp/deshell_t516_%d", (int)getpid());
  int rc = tc_run("cases/arc_planestrain.ini", 4, sets, out, &h, msg, sizeof msg);
  if (rc) {
    TCHECK(0, "%s k=%d nx=%d: %s", measure, k, nx, msg);
    return NAN;
  }
  double ux = tc_get(&h, h.nrow - 1, "ux_edge");
  *uy = tc_get(&h, h.nrow - 1, "uy_apex");
  free(h.v);
  tc_rmdir(out);
  return ux;
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  double prm[2] = {1e5, 4e-11};
  ds_thick_opts o = {DS_MODEL_SHELL, "neohooke", 2, 1, DS_EFIELD_COUPLED, DS_KIN_EXACT, 8, 0, 0, 1e-3, prm, 2};
  ds_thick *th;
  if (ds_thick_create(ctx, &o, &th))
    return 1;
  double om, l0, rm, ux0, uy0;
  int its;
  TCHECK(solve_uniform(ctx, th, 0.02, 25000, &om, &l0, &its, &rm) == 0, "uniform state");
  uniform_arc_displacements(0.02, 0.01, rm, om, &ux0, &uy0);
  printf("uniform shell state: omega %.10f, r_m %.10e, ux_edge %.10e, uy_apex %.10e\n", om, rm, ux0, uy0);
  const char *meas[2] = {"weighted", "plain"};
  const int nxs[3] = {16, 32, 64};
  double err[2][3][3];
  for (int m = 0; m < 2; m++)
    for (int k = 1; k <= 2; k++) {
      printf("%-8s k=%d:", meas[m], k);
      for (int i = 0; i < 3; i++) {
        double uy, ux = fe_ux(meas[m], k, nxs[i], &uy);
        err[m][k][i] = fabs(ux - ux0) / ux0;
        printf("  %d cells ux %.9e (err %.2e)", nxs[i], ux, err[m][k][i]);
      }
      double rate = log(err[m][k][1] / err[m][k][2]) / log(2.0);
      printf("  rate %.2f\n", rate);
    }
  double rate1 = log(err[0][1][1] / err[0][1][2]) / log(2.0);
  TCHECK(err[0][1][2] < 1e-4 && rate1 > 1.5, "weighted k=1 does not converge to the uniform state (%.3e, rate %.2f)",
         err[0][1][2], rate1);
  double rate2 = log(err[0][2][1] / err[0][2][2]) / log(2.0);
  TCHECK(err[0][2][2] < 1e-8 && rate2 > 3, "weighted k=2: %.3e at 64 cells, rate %.2f", err[0][2][2], rate2);
  TCHECK(err[1][1][2] > 1e-2, "plain k=1 shows no bias (%.3e)", err[1][1][2]);
  TCHECK(err[1][2][2] > 1e-4, "plain k=2 shows no bias (%.3e)", err[1][2][2]);
  /* higher orders on the cylinder (weighted): 8 and 16 cells */
  for (int k = 3; k <= 4; k++) {
    double e8, e16, uy;
    e8 = fabs(fe_ux("weighted", k, 8, &uy) - ux0) / ux0;
    e16 = fabs(fe_ux("weighted", k, 16, &uy) - ux0) / ux0;
    printf("weighted k=%d:  8 cells err %.2e  16 cells err %.2e\n", k, e8, e16);
    TCHECK(e16 < (k == 3 ? 1e-8 : 1e-10), "weighted k=%d, 16 cells: %.3e", k, e16);
  }
  ds_thick_destroy(&th);
  ds_ctx_destroy(&ctx);
  printf("%d failures\n", t_failures);
  return t_failures ? 1 : 0;
}
