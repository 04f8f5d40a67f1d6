/* tests/t516_edge_measure.c: consistency of the edge-angle measure at large membrane strain
 * (FORMULATION §6). The plane-strain arc of cases/arc_planestrain.ini at 25 kV stretches the hoop
 * direction by 7.5 % in a uniform state whose exact shell solution the kernels give without a mesh
 * (tests/testuniform.h: K = 2, K_E = 1, n_xi = 8). k = 1 (flat facets: all bending in the edge
 * angles) and k = 2 on meshes of 16, 32, 64 cells: the weighted measure converges to the uniform
 * state (k = 1 at second order: asserted error < 1e-4 at 64 cells and a rate > 1.5; k = 2 at fourth
 * order: < 1e-8 at 64 cells, rate > 3); the plain measure keeps an O(strain) bias (k = 1 > 1 % at 64 cells; k = 2
 * converges to a value off by > 1e-4). The converged values and rates are printed. Orders k = 3, 4
 * (weighted, 16 cells) are asserted below 1e-8 and 3e-12 (measured 3.4e-9 and 3.5e-13; the other
 * limits are 2 to 10 times the measured errors, the rates 1.4 times below the measured 2.1 and 4.1).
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
  *uy = NAN;
  if (rc) {
    TCHECK(0, "%s k=%d nx=%d: %s", measure, k, nx, msg);
    return NAN;
  }
  TCHECK(fabs(tc_last(&h, "lambda") - 1) < 1e-12, "%s k=%d nx=%d: did not reach V_max", measure, k, nx);
  double ux = tc_last(&h, "ux_edge");
  *uy = tc_last(&h, "uy_apex");
  tc_free(&h);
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
        tinfo(tfmt("%s k=%d", meas[m], k), tfmt("%d cells", nxs[i]), err[m][k][i]);
        printf("  %d cells ux %.9e (err %.2e)", nxs[i], ux, err[m][k][i]);
      }
      double rate = log(err[m][k][1] / err[m][k][2]) / log(2.0);
      printf("  rate %.2f\n", rate);
    }
  const double rate1 = log(err[0][1][1] / err[0][1][2]) / log(2.0), rate2 = log(err[0][2][1] / err[0][2][2]) / log(2.0);
  TFIG("weighted k=1", "error at 64 cells", err[0][1][2], "<", 1e-4);
  TFIG("weighted k=1", "rate 32 -> 64", rate1, ">", 1.5);
  TFIG("weighted k=2", "error at 64 cells", err[0][2][2], "<", 1e-8);
  TFIG("weighted k=2", "rate 32 -> 64", rate2, ">", 3);
  TFIG("plain k=1", "error at 64 cells (bias)", err[1][1][2], ">", 1e-2);
  TFIG("plain k=2", "error at 64 cells (bias)", err[1][2][2], ">", 1e-4);
  /* higher orders on the cylinder (weighted): 8 and 16 cells */
  for (int k = 3; k <= 4; k++) {
    double e8, e16, uy;
    e8 = fabs(fe_ux("weighted", k, 8, &uy) - ux0) / ux0;
    e16 = fabs(fe_ux("weighted", k, 16, &uy) - ux0) / ux0;
    printf("weighted k=%d:  8 cells err %.2e  16 cells err %.2e\n", k, e8, e16);
    tinfo(tfmt("weighted k=%d", k), "8 cells", e8);
    TFIG(tfmt("weighted k=%d", k), "16 cells", e16, "<", k == 3 ? 1e-8 : 3e-12);
  }
  ds_thick_destroy(&th);
  ds_ctx_destroy(&ctx);
  return tdone();
}
