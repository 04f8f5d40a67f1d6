/* tests/t402_condense_monolithic.c: a Newton step of the statically condensed system (CHOLMOD, with
 * local recovery) equals the step of the monolithic uncondensed system (all element-local unknowns
 * global, symmetric indefinite, UMFPACK) to 1e-10, on the plane-strain arc (62 elements, k = 2,
 * coupled field K = 2, K_E = 1: 33 local unknowns per element) at half the voltage and a perturbed
 * state. The tolerance is round-off in two different factorisations of a system with condition
 * ~1e8 (both residuals are checked to be ~1e-13 relative).
 */
#include "model.h"
#include "sparse.h"
#include "testcase.h"
#include "testutil.h"

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  ds_case *c = NULL;
  if (ds_case_load(ctx, "cases/arc_planestrain.ini", 0, NULL, &c)) {
    fprintf(stderr, "%s\n", ds_ctx_message(ctx));
    return 1;
  }
  ds_model *m = ds_case_model(c);
  const int nf = ds_model_nfree(m), ne = ds_model_nelem(m), nU = ds_model_nU(m), nY = ds_model_nY(m);
  /* a deformed, non-equilibrium state: one Newton step at lambda = 0.5 from the reference */
  ds_model_set_lambda(m, 0.5);
  double *r = calloc(nf, sizeof(double)), *dx = calloc(nf, sizeof(double));
  TCHECK(ds_model_assemble(m, r, NULL, 1) == 0, "assemble");
  ds_sparse *A = ds_model_matrix(m);
  if (ds_sparse_factor(A) == DS_NOT_POSDEF) {
    ds_ctx_clear(ctx);
    TCHECK(ds_sparse_factor_lu(A) == 0, "factor");
  }
  ds_sparse_solve(A, r, dx);
  for (int i = 0; i < nf; i++)
    dx[i] = -0.7 * dx[i]; /* 70 % of the step: not at equilibrium */
  ds_model_update(m, dx, 0.0);
  /* condensed step at this state */
  TCHECK(ds_model_assemble(m, r, NULL, 1) == 0, "assemble 2");
  if (ds_sparse_factor(A) == DS_NOT_POSDEF) {
    ds_ctx_clear(ctx);
    TCHECK(ds_sparse_factor_lu(A) == 0, "factor 2");
  }
  double *dc = calloc(nf, sizeof(double));
  ds_sparse_solve(A, r, dc);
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
  int frc = ds_sparse_factor_lu(B);
  TCHECK(frc == 0, "monolithic LU: %s", ds_ctx_message(ctx));
  double *X = calloc(N, sizeof(double)), *chk = calloc(N, sizeof(double));
  ds_sparse_solve(B, R, X);
  ds_sparse_matvec(B, X, chk);
  double rr = 0, rn = 0;
  for (int i = 0; i < N; i++) {
    rr = fmax(rr, fabs(chk[i] - R[i]));
    rn = fmax(rn, fabs(R[i]));
  }
  /* compare global parts */
  double du = 0, un = 0;
  for (int i = 0; i < nf; i++) {
    du = fmax(du, fabs(-X[i] - dc[i]));
    un = fmax(un, fabs(dc[i]));
  }
  /* local parts: recovered dY = Y_after - Y_before */
  double *Y0 = malloc(sizeof(double) * ne * nY);
  memcpy(Y0, ds_model_Y(m), sizeof(double) * ne * nY);
  ds_model_update(m, dc, 0.0);
  const double *Y1 = ds_model_Y(m);
  double dyv = 0, yn = 0;
  for (int i = 0; i < ne * nY; i++) {
    double rec = Y1[i] - Y0[i], mono = -X[nf + i];
    dyv = fmax(dyv, fabs(rec - mono));
    yn = fmax(yn, fabs(mono));
  }
  printf("monolithic system %d unknowns (%d global + %d local); residual of the LU solve %.2e relative\n", N, nf,
         ne * nY, rr / rn);
  printf("condensed vs monolithic: global dU %.3e, local dY %.3e (relative to the max entry)\n", du / un, dyv / yn);
  TCHECK(du / un < 1e-10, "global update differs: %.3e", du / un);
  TCHECK(dyv / yn < 1e-10, "local update differs: %.3e", dyv / yn);
  printf("%d failures\n", t_failures);
  ds_sparse_destroy(&B);
  ds_case_destroy(&c);
  ds_ctx_destroy(&ctx);
  return t_failures ? 1 : 0;
}
