/* tests/t402_condense_monolithic.c: a Newton step of the statically condensed system (CHOLMOD, with
 * local recovery) equals the step of the monolithic uncondensed system (all element-local unknowns
 * global, symmetric indefinite, UMFPACK) on the plane-strain arc (62 elements, k = 2, coupled field
 * K = 2, K_E = 1: 33 local unknowns per element) at half the voltage and a perturbed state, and on
 * the elastic cantilever of cases/cantilever_moment.ini (4 cells, k = 2: locals are moments and
 * curvatures only, which differ in scale by 1e4 within the local block). Both solves get two steps of iterative
 * refinement with their own assembled matrices, so the remaining difference is round-off of order
 * eps cond(K). Tolerances: about 10 times the differences measured in the Release and Debug+ASan
 * builds (given at each case below), for the global and the local update and for the residual of the
 * monolithic LU solve.
 */
#include "shell/model.h"
#include "solve/sparse.h"
#include "testcase.h"
#include "testutil.h"

static int check_case(const char *path, int nset, const char *const *sets, double lam, double tol, double tol_loc,
                      double tol_res)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  ds_case *c = NULL;
  if (ds_case_load(ctx, path, nset, sets, &c)) {
    TCHECK(0, "%s: %s", path, ds_ctx_message(ctx));
    ds_ctx_destroy(&ctx);
    return 1;
  }
  ds_model *m = ds_case_model(c);
  const int nf = ds_model_nfree(m), ne = ds_model_nelem(m), nU = ds_model_nU(m), nY = ds_model_nY(m);
  /* a deformed, non-equilibrium state: one Newton step at lambda = 0.5 from the reference */
  ds_model_set_lambda(m, lam);
  double *r = calloc(nf, sizeof(double)), *dx = calloc(nf, sizeof(double));
  TCHECK(ds_model_assemble(m, r, NULL, 1) == 0, "assemble");
  ds_sparse *A = ds_model_matrix(m);
  int frc0 = ds_sparse_factor(A);
  if (frc0 == DS_NOT_POSDEF) {
    ds_ctx_clear(ctx);
    frc0 = ds_sparse_factor_lu(A);
  }
  TCHECK(frc0 == 0, "factor: %s", ds_ctx_message(ctx));
  TCHECK(ds_sparse_solve(A, r, dx) == 0, "solve: %s", ds_ctx_message(ctx));
  for (int i = 0; i < nf; i++)
    dx[i] = -0.7 * dx[i]; /* 70 % of the step: not at equilibrium */
  ds_model_update(m, dx, 0.0);
  /* condensed step at this state */
  TCHECK(ds_model_assemble(m, r, NULL, 1) == 0, "assemble 2");
  frc0 = ds_sparse_factor(A);
  if (frc0 == DS_NOT_POSDEF) {
    ds_ctx_clear(ctx);
    frc0 = ds_sparse_factor_lu(A);
  }
  TCHECK(frc0 == 0, "factor 2: %s", ds_ctx_message(ctx));
  double *dc = calloc(nf, sizeof(double)), *t1 = calloc(nf, sizeof(double)), *t2 = calloc(nf, sizeof(double));
  TCHECK(ds_sparse_solve(A, r, dc) == 0, "solve: %s", ds_ctx_message(ctx));
  for (int ref = 0; ref < 2; ref++) { /* iterative refinement: dc += A^-1 (r - A dc) */
    ds_sparse_matvec(A, dc, t1);
    for (int i = 0; i < nf; i++)
      t1[i] = r[i] - t1[i];
    TCHECK(ds_sparse_solve(A, t1, t2) == 0, "solve: %s", ds_ctx_message(ctx));
    for (int i = 0; i < nf; i++)
      dc[i] += t2[i];
  }
  for (int i = 0; i < nf; i++)
    dc[i] = -dc[i];
  /* monolithic system: unknowns [free U | Y of each element] */
  const int N = nf + ne * nY;
  int *nd = malloc(sizeof(int) * ne), **dofs = malloc(sizeof(int *) * ne);
  for (int e = 0; e < ne; e++) {
    nd[e] = nU + nY;
    dofs[e] = malloc(sizeof(int) * (nU + nY));
  }
  double *R = calloc(N, sizeof(double)), *Ke = malloc(sizeof(double) * (nU + nY) * (nU + nY));
  for (int e = 0; e < ne; e++) {
    const double *KUU, *KUY, *KYY, *rU, *rY;
    const int *ef;
    TCHECK(ds_model_element_system(m, e, &KUU, &KUY, &KYY, &rU, &rY, &ef) == 0, "element %d", e);
    for (int i = 0; i < nU; i++)
      dofs[e][i] = ef[i];
    for (int j = 0; j < nY; j++)
      dofs[e][nU + j] = nf + e * nY + j;
  }
  ds_sparse *B;
  TCHECK(ds_sparse_create(ctx, N, ne, nd, (const int *const *)dofs, &B) == 0, "pattern");
  ds_sparse_zero(B);
  const int n = nU + nY;
  for (int e = 0; e < ne; e++) {
    const double *KUU, *KUY, *KYY, *rU, *rY;
    const int *ef;
    ds_model_element_system(m, e, &KUU, &KUY, &KYY, &rU, &rY, &ef);
    for (int i = 0; i < nU; i++) {
      for (int j = 0; j < nU; j++)
        Ke[i * n + j] = KUU[i * nU + j];
      for (int j = 0; j < nY; j++)
        Ke[i * n + nU + j] = Ke[(nU + j) * n + i] = KUY[i * nY + j];
      if (ef[i] >= 0)
        R[ef[i]] += rU[i];
    }
    for (int i = 0; i < nY; i++) {
      for (int j = 0; j < nY; j++)
        Ke[(nU + i) * n + nU + j] = KYY[i * nY + j];
      R[nf + e * nY + i] = rY[i];
    }
    ds_sparse_add_element(B, e, Ke);
  }
  double *fe = calloc(nf, sizeof(double));
  ds_model_external(m, fe);
  for (int i = 0; i < nf; i++)
    R[i] -= fe[i];
  free(fe);
  int frc = ds_sparse_factor_lu(B);
  TCHECK(frc == 0, "monolithic LU: %s", ds_ctx_message(ctx));
  double *X = calloc(N, sizeof(double)), *chk = calloc(N, sizeof(double));
  TCHECK(ds_sparse_solve(B, R, X) == 0, "solve: %s", ds_ctx_message(ctx));
  double *T1 = calloc(N, sizeof(double)), *T2 = calloc(N, sizeof(double));
  for (int ref = 0; ref < 2; ref++) {
    ds_sparse_matvec(B, X, T1);
    for (int i = 0; i < N; i++)
      T1[i] = R[i] - T1[i];
    TCHECK(ds_sparse_solve(B, T1, T2) == 0, "solve: %s", ds_ctx_message(ctx));
    for (int i = 0; i < N; i++)
      X[i] += T2[i];
  }
  free(T1);
  free(T2);
  ds_sparse_matvec(B, X, chk);
  double rr = 0, rn = 0;
  for (int i = 0; i < N; i++) {
    rr = tmax(rr, fabs(chk[i] - R[i]));
    rn = tmax(rn, fabs(R[i]));
  }
  /* compare global parts */
  double du = 0, un = 0;
  for (int i = 0; i < nf; i++) {
    du = tmax(du, fabs(-X[i] - dc[i]));
    un = tmax(un, fabs(dc[i]));
  }
  /* local parts: recovered dY = Y_after - Y_before */
  double *Y0 = malloc(sizeof(double) * ne * nY);
  memcpy(Y0, ds_model_Y(m), sizeof(double) * ne * nY);
  ds_model_update(m, dc, 0.0);
  const double *Y1 = ds_model_Y(m);
  /* local fields differ in scale by orders of magnitude (moments, curvatures, stretches, pressures,
   * field coefficients); they are compared against the largest local update */
  double dyv = 0, yn = 0;
  for (int i = 0; i < ne * nY; i++) {
    double rec = Y1[i] - Y0[i], mono = -X[nf + i];
    dyv = tmax(dyv, fabs(rec - mono));
    yn = tmax(yn, fabs(mono));
  }
  printf("%s: monolithic system %d unknowns (%d global + %d local); residual of the LU solve %.2e relative\n", path, N, nf,
         ne * nY, rr / rn);
  printf("condensed vs monolithic: global dU %.3e, local dY %.3e (relative to the max entry)\n", du / un, dyv / yn);
  TFIG(path, "LU residual (relative)", rr / rn, "<", tol_res);
  TFIG(path, "global dU difference", du / un, "<", tol);
  TFIG(path, "local dY difference", dyv / yn, "<", tol_loc);
  for (int e = 0; e < ne; e++)
    free(dofs[e]);
  free(dofs);
  free(nd);
  free(R);
  free(Ke);
  free(X);
  free(chk);
  free(Y0);
  free(r);
  free(dx);
  free(dc);
  free(t1);
  free(t2);
  ds_sparse_destroy(&B);
  ds_case_destroy(&c);
  ds_ctx_destroy(&ctx);
  return 0;
}

int main(void)
{
  /* elastic Koiter cantilever (locals: moments and curvatures), 4 x 1 cells, k = 2: measured global
   * 6.0e-13, local 1.6e-11, LU residual 1.9e-15 */
  const char *cant[3] = {"mesh.nx=4", "model.order=2", "force.tip.value=20"};
  check_case("cases/cantilever_moment.ini", 3, cant, 1.0, 6e-12, 1.5e-10, 2e-14);
  /* electromechanical arc: the local unknowns span moments (~1e-3), curvatures (~10 1/m),
   * pressures (~1e5 Pa) and field coefficients (~1e7 V/m); LAPACK's pivoted LDL^T of such blocks
   * has a relative round-off of eps times that spread to the power 1/2 (~1e-10): measured global
   * 1.4e-10, local 4.0e-11, LU residual 5.8e-14 */
  check_case("cases/arc_planestrain.ini", 0, NULL, 0.5, 1e-9, 4e-10, 6e-13);
  return tdone();
}
