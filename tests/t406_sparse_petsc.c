/* tests/t406_sparse_petsc.c: the petsc linear-solver backend of the global system object (runtime/solve/backend_petsc.c through sparse.h): MUMPS LDLᵀ solves, inertia, singular and saddle-point matrices, several right-hand sides, critical modes, options, switching backends.
 *
 * TEST_REQUIRES: petsc
 *
 * Model problem: an m x m lattice of 3x3-node patches (2 dofs per node, randomly numbered, the nodes
 * on x = 0 constrained; neighbouring patches overlap), each patch a random SPD "Laplacian-like" block
 * (1 + r)(I - 11ᵀ/nd) + 0.1 R Rᵀ / nd, plus one dof that no element touches (its row is zero: the
 * matrix is singular until its diagonal is set). Dense eigenvalues from GSL give the exact inertia.
 *
 * Checks and tolerances:
 *  - solve of the SPD matrix: ||A x - b|| / ||b|| < 1e-12 (eps cond(A), cond ~ 1e2), and within 1e-12
 *    of the embedded backend's solution (relative, inf-norm); three right-hand sides at once, in place,
 *    equal to three single solves to 1e-13;
 *  - inertia of A - s I, s in the middle of gaps of the spectrum: the number of eigenvalues below s
 *    exactly, no zero pivot (the same shifts as t401; s at gap midpoints is far from every eigenvalue);
 *  - the untouched dof (zero row): factorisation and inertia report DS_NOT_POSDEF with one null pivot;
 *  - [[0, 1], [1, 0]]: the unpivoted embedded LDLᵀ meets a zero pivot; MUMPS's 2x2 pivot factorises it,
 *    inertia 1 negative, 0 zero, and solves it exactly (integers, no rounding: 1e-15);
 *  - the eigenvalue nearest a shift (inverse iteration, Lanczos) as with the embedded backend: within
 *    1e-10 of the dense one; the diagonal restored bit for bit;
 *  - -mat_type aij (full rows): the same solution to 1e-12; an unsupported -mat_type is DS_ERR_INPUT;
 *    an option nobody reads is reported as a warning on the log stream, those read (-mat_type,
 *    -mat_mumps_icntl_14) are not; the options of one system do not reach another (the first
 *    system, created without options, still factorises as SBAIJ after the second's -mat_type aij);
 *  - switching back to the embedded backend: LLᵀ again; unknown backend names are DS_ERR_INPUT;
 *  - a factorisation that runs out of MUMPS workspace is analysed and factorised again with more: the
 *    hemisphere's tangent (cases/hemisphere.ini, 9,909 dofs, at lambda = 0.3, not equilibrated) with
 *    MUMPS's scaling off (-mat_mumps_icntl_8 0) delays ~7,000 pivots, more than the analysis planned
 *    for (INFOG(1) = -9); the retries succeed and the solve's relative residual is below 1e-11 (measured
 *    1.1e-12: the unscaled shell tangent is far worse conditioned than the model problem; 10x margin).
 */
#define _GNU_SOURCE /* open_memstream */
#include "app/case.h"
#include "shell/model.h"
#include "solve/sparse.h"
#include "testutil.h"

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_sort.h>
#include <string.h>

typedef struct {
  int n, nelem;
  int *ndof;
  int **dofs;
  double **K;
} model;

static void random_block(trng *r, int nd, double *K)
{
  double R[18 * 18];
  double s = 1.0 + trng_uniform(r);
  for (int i = 0; i < nd * nd; i++)
    R[i] = trng_range(r, -1, 1);
  for (int i = 0; i < nd; i++)
    for (int j = 0; j <= i; j++) {
      double v = s * ((i == j) - 1.0 / nd);
      for (int k = 0; k < nd; k++)
        v += 0.1 * R[i * nd + k] * R[j * nd + k] / nd;
      K[i * nd + j] = K[j * nd + i] = v;
    }
}

/* m x m patches; the last dof (index n - 1) is in no element */
static void model_build(model *M, int m, unsigned long long seed)
{
  trng r = {seed};
  const int nn = 2 * m + 1, nnode = nn * nn;
  int *perm = malloc(sizeof(int) * 2 * nnode), n = 0;
  for (int y = 0; y < nn; y++)
    for (int x = 0; x < nn; x++)
      for (int c = 0; c < 2; c++)
        perm[2 * (y * nn + x) + c] = x == 0 ? -1 : n++;
  for (int i = n - 1; i > 0; i--) { /* shuffle the numbering of the free dofs */
    int j = (int)(trng_uniform(&r) * (i + 1));
    j = j > i ? i : j;
    for (int k = 0; k < 2 * nnode; k++)
      perm[k] = perm[k] == i ? -2 : perm[k] == j ? i : perm[k];
    for (int k = 0; k < 2 * nnode; k++)
      perm[k] = perm[k] == -2 ? j : perm[k];
  }
  M->n = n + 1;
  M->nelem = m * m;
  M->ndof = malloc(sizeof(int) * M->nelem);
  M->dofs = malloc(sizeof(int *) * M->nelem);
  M->K = malloc(sizeof(double *) * M->nelem);
  int e = 0;
  for (int by = 0; by < m; by++)
    for (int bx = 0; bx < m; bx++, e++) {
      M->ndof[e] = 18;
      M->dofs[e] = malloc(sizeof(int) * 18);
      M->K[e] = malloc(sizeof(double) * 18 * 18);
      int k = 0;
      for (int y = 2 * by; y <= 2 * by + 2; y++)
        for (int x = 2 * bx; x <= 2 * bx + 2; x++)
          for (int c = 0; c < 2; c++)
            M->dofs[e][k++] = perm[2 * (y * nn + x) + c];
      random_block(&r, 18, M->K[e]);
    }
  free(perm);
}

static void model_free(model *M)
{
  for (int e = 0; e < M->nelem; e++) {
    free(M->dofs[e]);
    free(M->K[e]);
  }
  free(M->ndof);
  free(M->dofs);
  free(M->K);
}

/* A = sum of the blocks, diagonal of the untouched dof = dlast, minus s I */
static void assemble(ds_sparse *S, const model *M, double dlast, double s)
{
  ds_sparse_zero(S);
  for (int e = 0; e < M->nelem; e++)
    ds_sparse_add_element(S, e, M->K[e]);
  ds_sparse_add_diag(S, M->n - 1, dlast);
  for (int i = 0; i < M->n; i++)
    ds_sparse_add_diag(S, i, -s);
}

static double norm_inf(int n, const double *v)
{
  double m = 0;
  for (int i = 0; i < n; i++)
    m = fmax(m, fabs(v[i]));
  return m;
}

static double relres(ds_sparse *S, const double *x, const double *b)
{
  int n = ds_sparse_n(S);
  double *y = malloc(sizeof(double) * n), r = 0, nb = 0;
  ds_sparse_matvec(S, x, y);
  for (int i = 0; i < n; i++) {
    r += (y[i] - b[i]) * (y[i] - b[i]);
    nb += b[i] * b[i];
  }
  free(y);
  return sqrt(r / nb);
}

/* ascending eigenvalues of the assembled matrix (dense GSL) */
static void eigenvalues(ds_sparse *S, double *lam)
{
  const int *Ap, *Ai;
  double *Ax;
  int n = ds_sparse_n(S);
  ds_sparse_csc(S, &Ap, &Ai, &Ax);
  gsl_matrix *D = gsl_matrix_calloc(n, n);
  for (int j = 0; j < n; j++)
    for (int p = Ap[j]; p < Ap[j + 1]; p++) {
      gsl_matrix_set(D, Ai[p], j, Ax[p]);
      gsl_matrix_set(D, j, Ai[p], Ax[p]);
    }
  gsl_vector *ev = gsl_vector_alloc(n);
  gsl_eigen_symm_workspace *w = gsl_eigen_symm_alloc(n);
  gsl_eigen_symm(D, ev, w);
  for (int i = 0; i < n; i++)
    lam[i] = gsl_vector_get(ev, i);
  gsl_sort(lam, 1, n);
  gsl_eigen_symm_free(w);
  gsl_vector_free(ev);
  gsl_matrix_free(D);
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  char *logbuf = NULL;
  size_t loglen = 0;
  FILE *log = open_memstream(&logbuf, &loglen);
  ds_ctx_set_log(ctx, log);
  model M;
  model_build(&M, 10, 406);
  const int n = M.n;
  ds_sparse *S = NULL;
  TCHECK(ds_sparse_create(ctx, n, M.nelem, M.ndof, (const int *const *)M.dofs, &S) == DS_OK, "create: %s",
         ds_ctx_message(ctx));
  double *b = malloc(sizeof(double) * 3 * n), *x = malloc(sizeof(double) * 3 * n), *xe = malloc(sizeof(double) * n);
  double *x3 = malloc(sizeof(double) * 3 * n), *lam = malloc(sizeof(double) * n);
  trng r = {7};
  for (int i = 0; i < 3 * n; i++)
    b[i] = trng_range(&r, -1, 1);

  /* ---- SPD solve, against the embedded backend ---- */
  assemble(S, &M, 1.0, 0.0);
  TCHECK(ds_sparse_factorize(S, DS_SPARSE_HINT_NONE) == DS_OK && ds_sparse_factor_kind(S) == DS_SPARSE_LLT,
         "embedded factorize: kind %d", ds_sparse_factor_kind(S));
  ds_sparse_solve(S, b, xe);
  int rc = ds_sparse_set_backend(S, "petsc", NULL);
  TCHECK(rc == DS_OK && !strcmp(ds_sparse_backend_name(S), "petsc"), "set_backend petsc: %d %s", rc,
         ds_ctx_message(ctx));
  if (rc) {
    fprintf(stderr, "t406: the petsc backend does not load; nothing else to check\n");
    return 1;
  }
  /* the embedded LLᵀ factor stays current through the switch */
  TCHECK(ds_sparse_factor_kind(S) == DS_SPARSE_LLT, "factor after the switch: kind %d", ds_sparse_factor_kind(S));
  TCHECK(ds_sparse_factorize(S, DS_SPARSE_HINT_NONE) == DS_OK && ds_sparse_factor_kind(S) == DS_SPARSE_LDLT_PIVOTED,
         "petsc factorize: %s (kind %d)", ds_ctx_message(ctx), ds_sparse_factor_kind(S));
  TCHECK(ds_sparse_solve(S, b, x) == DS_OK, "solve: %s", ds_ctx_message(ctx));
  double res = relres(S, x, b), dif = 0;
  for (int i = 0; i < n; i++)
    dif = fmax(dif, fabs(x[i] - xe[i]));
  dif /= norm_inf(n, xe);
  TCHECK(res < 1e-12 && dif < 1e-12, "MUMPS solve: residual %.3e, against CHOLMOD %.3e", res, dif);
  ds_sparse_stats st;
  ds_sparse_stats_get(S, &st);
  TCHECK(!strcmp(st.backend, "petsc") && st.n_factor[DS_SPARSE_LDLT_PIVOTED] == 1 && st.ext_nnz_factor >= st.nnz &&
             st.ext_flops > 0 && st.ext_neg == 0 && st.ext_zero == 0 && strstr(st.ext_info, "MUMPS"),
         "stats: backend %s, %d factorisations, nnz(F) %.0f, flops %.3g, inertia %d/%d, '%s'", st.backend,
         st.n_factor[DS_SPARSE_LDLT_PIVOTED], st.ext_nnz_factor, st.ext_flops, st.ext_neg, st.ext_zero, st.ext_info);
  printf("MUMPS LDLᵀ: n = %d, residual %.2e, against CHOLMOD %.2e; %s, nnz(F) %.0f, %.3g flops, %.0f MB\n", n, res,
         dif, st.ext_info, st.ext_nnz_factor, st.ext_flops, st.ext_mem_mb);
  /* three right-hand sides in place */
  memcpy(x3, b, sizeof(double) * 3 * n);
  TCHECK(ds_sparse_solve_multiple(S, 3, x3, x3) == DS_OK, "solve_multiple: %s", ds_ctx_message(ctx));
  double worst = 0;
  for (int k = 0; k < 3; k++) {
    ds_sparse_solve(S, b + (size_t)k * n, x);
    for (int i = 0; i < n; i++)
      worst = fmax(worst, fabs(x[i] - x3[(size_t)k * n + i]) / norm_inf(n, x));
  }
  TCHECK(worst < 1e-13, "three right-hand sides against single solves: %.3e", worst);

  /* ---- inertia of shifted matrices ---- */
  eigenvalues(S, lam);
  const int ks[] = {-1, 0, 5, n / 3, n / 2, n - 3};
  int inertia_ok = 0;
  for (size_t q = 0; q < sizeof ks / sizeof ks[0]; q++) {
    const int k = ks[q];
    const double s = k < 0 ? 0.5 * lam[0] : 0.5 * (lam[k] + lam[k + 1]);
    assemble(S, &M, 1.0, s);
    int neg = -1, zero = -1;
    rc = ds_sparse_inertia(S, &neg, &zero);
    TCHECK(rc == DS_OK && neg == k + 1 && zero == 0 && ds_sparse_factor_kind(S) == DS_SPARSE_LDLT_PIVOTED,
           "inertia at s = %.6g: rc %d, neg %d (expected %d), zero %d", s, rc, neg, k + 1, zero);
    inertia_ok += rc == DS_OK && neg == k + 1;
    ds_ctx_clear(ctx);
    if (q == 3) { /* the current factor is that of A - s I */
      ds_sparse_solve(S, b, x);
      res = relres(S, x, b);
      TCHECK(res < 1e-11, "indefinite solve: residual %.3e", res);
    }
  }
  printf("inertia: %d of %d shifts match the dense count\n", inertia_ok, (int)(sizeof ks / sizeof ks[0]));

  /* ---- a zero row: singular ---- */
  assemble(S, &M, 0.0, 0.0);
  rc = ds_sparse_factorize(S, DS_SPARSE_HINT_NONE);
  TCHECK(rc == DS_NOT_POSDEF && strstr(ds_ctx_message(ctx), "null pivot") &&
             ds_sparse_factor_kind(S) == DS_SPARSE_NONE,
         "singular factorize: rc %d, kind %d (%s)", rc, ds_sparse_factor_kind(S), ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  int neg = -1, zero = -1;
  rc = ds_sparse_inertia(S, &neg, &zero);
  TCHECK(rc == DS_NOT_POSDEF && zero == 1 && neg == 0, "singular inertia: rc %d, neg %d, zero %d", rc, neg, zero);
  ds_ctx_clear(ctx);
  printf("zero row: DS_NOT_POSDEF, %d null pivot\n", zero);

  /* ---- the eigenvalue nearest a shift ---- */
  {
    assemble(S, &M, 1.0, 0.0);
    const int *Ap;
    double *Ax;
    ds_sparse_csc(S, &Ap, NULL, &Ax);
    double *save = malloc(sizeof(double) * ds_sparse_nnz(S));
    memcpy(save, Ax, sizeof(double) * ds_sparse_nnz(S));
    const int k = 40;
    const double s = lam[k] + 0.2 * (lam[k + 1] - lam[k]);
    double eig = 0;
    int it = 0;
    memset(x, 0, sizeof(double) * n);
    rc = ds_sparse_lowest_mode(S, s, x, 200, 1e-11, &eig, &it);
    TCHECK(rc == DS_OK && fabs(eig - lam[k]) <= 1e-10 * fabs(lam[k]), "mode nearest %.6g: %.15g vs %.15g (rc %d: %s)",
           s, eig, lam[k], rc, ds_ctx_message(ctx));
    TCHECK(memcmp(save, Ax, sizeof(double) * ds_sparse_nnz(S)) == 0, "values not restored after shift-invert");
    TCHECK(ds_sparse_factor_kind(S) == DS_SPARSE_NONE, "factor of the shifted matrix left current");
    printf("mode nearest %.6g: %.12g (dense %.12g), %d solves\n", s, eig, lam[k], it);
    free(save);
  }

  /* ---- a saddle point: the unpivoted LDLᵀ has no factorisation, MUMPS's 2x2 pivot has ---- */
  {
    int nd = 2, d01[2] = {0, 1};
    const int *dl[1] = {d01};
    ds_sparse *T = NULL;
    TCHECK(ds_sparse_create(ctx, 2, 1, &nd, dl, &T) == DS_OK, "create 2x2");
    const double K[4] = {0, 1, 1, 0};
    ds_sparse_add_element(T, 0, K);
    TCHECK(ds_sparse_factor_ldl(T) == DS_NOT_POSDEF, "unpivoted LDLᵀ of [[0,1],[1,0]] did not fail");
    ds_ctx_clear(ctx);
    TCHECK(ds_sparse_set_backend(T, "petsc", NULL) == DS_OK, "petsc on 2x2: %s", ds_ctx_message(ctx));
    neg = zero = -1;
    rc = ds_sparse_inertia(T, &neg, &zero);
    TCHECK(rc == DS_OK && neg == 1 && zero == 0, "saddle inertia: rc %d, neg %d, zero %d (%s)", rc, neg, zero,
           ds_ctx_message(ctx));
    double bb[2] = {1, 2}, xx[2] = {0, 0};
    TCHECK(ds_sparse_solve(T, bb, xx) == DS_OK && fabs(xx[0] - 2) < 1e-15 && fabs(xx[1] - 1) < 1e-15,
           "saddle solve: %g %g", xx[0], xx[1]);
    ds_sparse_destroy(&T);
    printf("[[0,1],[1,0]]: inertia %d negative, %d zero; solve exact\n", neg, zero);
  }

  /* ---- options: full rows, an unsupported type, an unused option ---- */
  {
    ds_sparse *T = NULL;
    ds_sparse_create(ctx, n, M.nelem, M.ndof, (const int *const *)M.dofs, &T);
    assemble(T, &M, 1.0, 0.0);
    rc = ds_sparse_set_backend(T, "petsc", "-mat_type aij -mat_mumps_icntl_14 45 -deshell_t406_nobody_reads_this 3");
    TCHECK(rc == DS_OK, "-mat_type aij: %s", ds_ctx_message(ctx));
    rc = ds_sparse_factorize(T, DS_SPARSE_HINT_NONE);
    ds_sparse_stats_get(T, &st);
    TCHECK(rc == DS_OK && strstr(st.ext_info, "aij") && !strstr(st.ext_info, "sbaij"), "aij factorize: %s (%s)", ds_ctx_message(ctx), st.ext_info);
    ds_sparse_solve(T, b, x);
    dif = 0;
    for (int i = 0; i < n; i++)
      dif = fmax(dif, fabs(x[i] - xe[i]));
    dif /= norm_inf(n, xe);
    TCHECK(dif < 1e-12, "aij solution against CHOLMOD: %.3e", dif);
    fflush(log);
    TCHECK(logbuf && strstr(logbuf, "did not use the option -deshell_t406_nobody_reads_this") &&
               !strstr(logbuf, "icntl_14") && !strstr(logbuf, "mat_type"),
           "unused options: the typo not reported, or a used one reported (log: %s)", logbuf ? logbuf : "");
    rc = ds_sparse_set_backend(T, "petsc", "-mat_type dense");
    TCHECK(rc == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "-mat_type"), "-mat_type dense: rc %d (%s)", rc,
           ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    /* the failed switch left the aij backend in place */
    TCHECK(!strcmp(ds_sparse_backend_name(T), "petsc") && ds_sparse_factorize(T, DS_SPARSE_HINT_NONE) == DS_OK,
           "after a failed switch: %s", ds_ctx_message(ctx));
    ds_sparse_destroy(&T);
    printf("-mat_type aij: solution within %.2e of CHOLMOD's; -mat_type dense refused; unused option reported\n", dif);
  }

  /* the other system's -mat_type aij did not reach S: it refactorises as SBAIJ */
  TCHECK(ds_sparse_set_backend(S, "petsc", NULL) == DS_OK, "petsc again: %s", ds_ctx_message(ctx));
  TCHECK(ds_sparse_factorize(S, DS_SPARSE_HINT_NONE) == DS_OK, "factorize: %s", ds_ctx_message(ctx));
  ds_sparse_stats_get(S, &st);
  TCHECK(strstr(st.ext_info, "sbaij") != NULL, "another system's options leaked: %s", st.ext_info);

  /* ---- back to the embedded backend; bad names ---- */
  TCHECK(ds_sparse_set_backend(S, "embedded", NULL) == DS_OK && !strcmp(ds_sparse_backend_name(S), "embedded"),
         "back to embedded: %s", ds_ctx_message(ctx));
  assemble(S, &M, 1.0, 0.0);
  TCHECK(ds_sparse_factorize(S, DS_SPARSE_HINT_NONE) == DS_OK && ds_sparse_factor_kind(S) == DS_SPARSE_LLT,
         "embedded again: kind %d", ds_sparse_factor_kind(S));
  TCHECK(ds_sparse_set_backend(S, "embedded", "-x") == DS_ERR_INPUT, "options to the embedded backend accepted");
  ds_ctx_clear(ctx);
  TCHECK(ds_sparse_set_backend(S, "mumps", NULL) == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "unknown"),
         "unknown backend: %s", ds_ctx_message(ctx));
  ds_ctx_clear(ctx);

  /* ---- MUMPS workspace exhausted by delayed pivots: analysis and factorisation again ---- */
  {
    const char *sets[] = {"solver.backend=petsc", "solver.petsc_options=-mat_mumps_icntl_8 0"};
    ds_case *c = NULL;
    rc = ds_case_load(ctx, "cases/hemisphere.ini", 2, sets, &c);
    TCHECK(rc == DS_OK, "hemisphere: %s", ds_ctx_message(ctx));
    if (!rc) {
      ds_model *m = ds_case_model(c);
      const int nh = ds_model_nfree(m);
      double *r = malloc(sizeof(double) * nh), *bh = malloc(sizeof(double) * nh), *xh = malloc(sizeof(double) * nh);
      ds_model_set_lambda(m, 0.3);
      TCHECK(ds_model_assemble(m, r, NULL, 1) == DS_OK, "hemisphere assembly: %s", ds_ctx_message(ctx));
      ds_sparse *H = ds_model_matrix(m);
      rc = ds_sparse_factorize(H, DS_SPARSE_HINT_NONE);
      ds_sparse_stats_get(H, &st);
      for (int i = 0; i < nh; i++)
        bh[i] = 1.0 + i % 7;
      double rh = rc ? NAN : (ds_sparse_solve(H, bh, xh), relres(H, xh, bh));
      TCHECK(rc == DS_OK && st.ext_retries >= 1 && rh < 1e-11, "workspace retries: rc %d, %d retries, residual %.3e (%s)",
             rc, st.ext_retries, rh, ds_ctx_message(ctx));
      printf("hemisphere tangent without MUMPS's scaling: %d delayed pivots, %d workspace retries, residual %.2e\n",
             st.ext_delayed, st.ext_retries, rh);
      free(r);
      free(bh);
      free(xh);
    }
    ds_ctx_clear(ctx);
    ds_case_destroy(&c);
  }

  ds_sparse_destroy(&S);
  model_free(&M);
  free(b);
  free(x);
  free(xe);
  free(x3);
  free(lam);
  ds_ctx_set_log(ctx, stderr);
  fclose(log);
  free(logbuf);
  ds_ctx_destroy(&ctx);
  return tdone();
}
