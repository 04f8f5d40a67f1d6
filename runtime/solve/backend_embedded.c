/* runtime/solve/backend_embedded.c: the embedded linear-solver backend: CHOLMOD supernodal LLᵀ and simplicial LDLᵀ, UMFPACK LU, inertia from the pivots.
 *
 * CHOLMOD (int interface) works on a cholmod_sparse header pointing at the object's Ap/Ai/Ax
 * (stype +1), so factorisation copies nothing; each state has its own cholmod_common (print = 0:
 * statuses are translated here, no error handler). The supernodal LLᵀ and simplicial LDLᵀ factors
 * are separate objects, each analysed once. UMFPACK needs the full matrix: its pattern and a source
 * map into Ax are built on the first LU factorisation, and each later one only gathers values.
 * Failures leave the state valid: the pattern and analyses survive.
 *
 * The table's factor() is the path solver's choice: LLᵀ (it proves A positive definite and is the
 * cheapest), UMFPACK LU where LLᵀ fails or the caller expects A indefinite; inertia() is LLᵀ, and the
 * simplicial LDLᵀ's pivots where LLᵀ fails (see ds_sparse_inertia in sparse.h).
 */
#include "solve/backend.h"

#include <cholmod.h>
#include <umfpack.h>

#include <limits.h>
#include <math.h>
#include <string.h>
#include <time.h>

typedef struct emb {
  ds_ctx *ctx;             /* borrowed */
  const ds_sparse_view *A; /* borrowed: the object's pattern and values */
  int n;

  cholmod_common cc;       /* CHOLMOD parameters, workspace, statistics */
  int cc_started;          /* cholmod_start succeeded */
  cholmod_sparse Ach;      /* header over Ap/Ai/Ax (not allocated by CHOLMOD) */
  cholmod_factor *Lllt;    /* supernodal LLᵀ (NULL before the first analysis) */
  cholmod_factor *Lldl;    /* simplicial LDLᵀ (NULL before the first LDLᵀ) */
  cholmod_dense *X, *Y, *E; /* cholmod_solve2 solution and workspace, reused */

  int *Fp, *Fi;            /* full-matrix CSC pattern for UMFPACK (NULL before first LU) */
  int *Fsrc;               /* [nnz_full] position in Ax of each full entry */
  double *Fx;              /* [nnz_full] full values gathered at each LU factorisation */
  double *Fwork;           /* [n] UMFPACK solve output buffer (UMFPACK's x and b must differ) */
  long nnz_full;
  void *Usym, *Unum;       /* UMFPACK symbolic and numeric objects */
  double uctrl[UMFPACK_CONTROL];
  double uinfo[UMFPACK_INFO];

  double lnz_llt, fl_llt, lnz_ldl; /* analysis statistics */
  int ordering;            /* L->ordering of the LLᵀ analysis, -1 before */
  int n_analyze_llt, n_factor_llt, n_analyze_ldl, n_factor_ldl, n_symbolic_lu, n_numeric_lu;
  long minor;              /* last failed pivot, -1 none */
  int minor_dof;
  double wall[DS_SPARSE_NKIND]; /* numeric factorisation wall time by kind (analyses included) */
} emb;


/* ---- library status translation ------------------------------------------------------------ */

static const char *cholmod_status_name(int s)
{
  switch (s) {
  case CHOLMOD_OK: return "CHOLMOD_OK";
  case CHOLMOD_NOT_INSTALLED: return "CHOLMOD_NOT_INSTALLED";
  case CHOLMOD_OUT_OF_MEMORY: return "CHOLMOD_OUT_OF_MEMORY";
  case CHOLMOD_TOO_LARGE: return "CHOLMOD_TOO_LARGE";
  case CHOLMOD_INVALID: return "CHOLMOD_INVALID";
  case CHOLMOD_GPU_PROBLEM: return "CHOLMOD_GPU_PROBLEM";
  case CHOLMOD_NOT_POSDEF: return "CHOLMOD_NOT_POSDEF";
  case CHOLMOD_DSMALL: return "CHOLMOD_DSMALL";
  default: return "unknown CHOLMOD status";
  }
}

/* Check a CHOLMOD call: ok is its return value (TRUE / non-NULL), cc.status its status. Warnings
 * (status > 0) are left to the caller. Returns DS_OK or records and returns a deshell error. */
static int cholmod_check(emb *S, int ok, const char *what, int line, const char *func)
{
  int st = S->cc.status;
  if (ok && st >= CHOLMOD_OK)
    return DS_OK;
  int code = DS_ERR_LIBRARY;
  if (st == CHOLMOD_OUT_OF_MEMORY || st == CHOLMOD_TOO_LARGE)
    code = DS_ERR_MEMORY;
  else if (st == CHOLMOD_INVALID)
    code = DS_ERR_INTERNAL; /* we built the arguments: invalid input is our bug */
  return ds_error(S->ctx, code, __FILE__, line, func, "%s: %s (CHOLMOD status %d)%s", what,
                  cholmod_status_name(st), st, ok ? "" : ", call failed");
}
#define CM_CHECK(S, ok, what) cholmod_check((S), (ok), (what), __LINE__, __func__)

static const char *umfpack_status_name(int s)
{
  switch (s) {
  case UMFPACK_OK: return "UMFPACK_OK";
  case UMFPACK_WARNING_singular_matrix: return "UMFPACK_WARNING_singular_matrix";
  case UMFPACK_WARNING_determinant_underflow: return "UMFPACK_WARNING_determinant_underflow";
  case UMFPACK_WARNING_determinant_overflow: return "UMFPACK_WARNING_determinant_overflow";
  case UMFPACK_ERROR_out_of_memory: return "UMFPACK_ERROR_out_of_memory";
  case UMFPACK_ERROR_invalid_Numeric_object: return "UMFPACK_ERROR_invalid_Numeric_object";
  case UMFPACK_ERROR_invalid_Symbolic_object: return "UMFPACK_ERROR_invalid_Symbolic_object";
  case UMFPACK_ERROR_argument_missing: return "UMFPACK_ERROR_argument_missing";
  case UMFPACK_ERROR_n_nonpositive: return "UMFPACK_ERROR_n_nonpositive";
  case UMFPACK_ERROR_invalid_matrix: return "UMFPACK_ERROR_invalid_matrix";
  case UMFPACK_ERROR_different_pattern: return "UMFPACK_ERROR_different_pattern";
  case UMFPACK_ERROR_invalid_system: return "UMFPACK_ERROR_invalid_system";
  case UMFPACK_ERROR_invalid_permutation: return "UMFPACK_ERROR_invalid_permutation";
  case UMFPACK_ERROR_internal_error: return "UMFPACK_ERROR_internal_error";
  case UMFPACK_ERROR_file_IO: return "UMFPACK_ERROR_file_IO";
  case UMFPACK_ERROR_ordering_failed: return "UMFPACK_ERROR_ordering_failed";
  default: return "unknown UMFPACK status";
  }
}

/* Check an UMFPACK status: negative is an error (recorded), >= 0 returns DS_OK (warnings are
 * left to the caller). */
static int umfpack_check(emb *S, int st, const char *what, int line, const char *func)
{
  if (st >= UMFPACK_OK)
    return DS_OK;
  int code = st == UMFPACK_ERROR_out_of_memory ? DS_ERR_MEMORY : DS_ERR_LIBRARY;
  return ds_error(S->ctx, code, __FILE__, line, func, "%s: %s (UMFPACK status %d)", what,
                  umfpack_status_name(st), st);
}
#define UM_CHECK(S, st, what) umfpack_check((S), (st), (what), __LINE__, __func__)

static const char *ordering_name(int o)
{
  switch (o) {
  case CHOLMOD_NATURAL: return "natural";
  case CHOLMOD_GIVEN: return "given";
  case CHOLMOD_AMD: return "amd";
  case CHOLMOD_METIS: return "metis";
  case CHOLMOD_NESDIS: return "nesdis";
  case CHOLMOD_COLAMD: return "colamd";
  case CHOLMOD_POSTORDERED: return "postordered";
  default: return "none";
  }
}

/* ---- create / destroy --------------------------------------------------------------------- */

static void emb_destroy(void *state)
{
  emb *S = state;
  if (!S)
    return;
  ds_ctx *ctx = S->ctx;
  if (S->Unum)
    umfpack_di_free_numeric(&S->Unum);
  if (S->Usym)
    umfpack_di_free_symbolic(&S->Usym);
  if (S->cc_started) {
    cholmod_free_dense(&S->E, &S->cc);
    cholmod_free_dense(&S->Y, &S->cc);
    cholmod_free_dense(&S->X, &S->cc);
    cholmod_free_factor(&S->Lldl, &S->cc);
    cholmod_free_factor(&S->Lllt, &S->cc);
    cholmod_finish(&S->cc);
  }
  ds_free(ctx, S->Fwork);
  ds_free(ctx, S->Fx);
  ds_free(ctx, S->Fsrc);
  ds_free(ctx, S->Fi);
  ds_free(ctx, S->Fp);
  ds_free(ctx, S);
}

static int emb_create(ds_ctx *ctx, const ds_sparse_view *A, const char *options, void **state)
{
  *state = NULL;
  DS_CHECK(ctx, !options || !options[0], DS_ERR_INPUT, "the embedded solver takes no options (got '%s')", options);
  emb *S = ds_calloc(ctx, 1, sizeof *S);
  DS_CHECK_ALLOC(ctx, S);
  S->ctx = ctx;
  S->A = A;
  S->n = A->n;
  S->ordering = -1;
  S->minor = -1;
  S->minor_dof = -1;
  S->cc_started = cholmod_start(&S->cc);
  int rc = CM_CHECK(S, S->cc_started, "cholmod_start");
  if (rc) {
    emb_destroy(S);
    return ds_ctx_trace(ctx, rc, __FILE__, __LINE__, __func__);
  }
  S->cc.print = 0; /* statuses are translated here; CHOLMOD prints nothing */
  S->Ach.nrow = S->Ach.ncol = (size_t)A->n;
  S->Ach.nzmax = (size_t)A->nnz;
  S->Ach.p = (void *)A->Ap; /* CHOLMOD reads, never writes, the matrix it factorises */
  S->Ach.i = (void *)A->Ai;
  S->Ach.x = (void *)A->Ax;
  S->Ach.nz = S->Ach.z = NULL;
  S->Ach.stype = 1; /* upper triangle stored */
  S->Ach.itype = CHOLMOD_INT;
  S->Ach.xtype = CHOLMOD_REAL;
  S->Ach.dtype = CHOLMOD_DOUBLE;
  S->Ach.sorted = 1;
  S->Ach.packed = 1;
  umfpack_di_defaults(S->uctrl);
  *state = S;
  return DS_OK;
}

/* ---- CHOLMOD factorisations ------------------------------------------------------------------ */

/* Symbolic analysis for a supernodal (LLᵀ) or simplicial (LDLᵀ) factor: the permutation perm if
 * given (the LLᵀ one, to skip a second METIS run), else METIS requested, AMD if METIS is not
 * installed. */
static int analyze(emb *S, int supernodal, int *perm, cholmod_factor **L)
{
  cholmod_common *c = &S->cc;
  c->supernodal = supernodal;
  c->nmethods = 1;
  c->method[0].ordering = perm ? CHOLMOD_GIVEN : CHOLMOD_METIS;
  c->postorder = 1;
  c->status = CHOLMOD_OK;
  *L = cholmod_analyze_p(&S->Ach, perm, NULL, 0, c);
  if (!*L && c->status != CHOLMOD_OUT_OF_MEMORY && c->status != CHOLMOD_TOO_LARGE) {
    ds_log(S->ctx, DS_LOG_INFO, "sparse: %s ordering failed (%s); using AMD", perm ? "given" : "METIS",
           cholmod_status_name(c->status));
    c->method[0].ordering = CHOLMOD_AMD;
    c->status = CHOLMOD_OK;
    *L = cholmod_analyze_p(&S->Ach, NULL, NULL, 0, c);
  }
  DS_CALL(S->ctx, CM_CHECK(S, *L != NULL, supernodal == CHOLMOD_SUPERNODAL ? "cholmod_analyze (supernodal LLᵀ)"
                                                                           : "cholmod_analyze (simplicial LDLᵀ)"));
  return DS_OK;
}

int ds_emb_analyze_llt(void *state)
{
  emb *S = state;
  if (S->Lllt)
    return DS_OK;
  DS_CALL(S->ctx, analyze(S, CHOLMOD_SUPERNODAL, NULL, &S->Lllt));
  S->n_analyze_llt++;
  S->lnz_llt = S->cc.lnz;
  S->fl_llt = S->cc.fl;
  S->ordering = S->Lllt->ordering;
  return DS_OK;
}

/* Record the failed pivot of L (L->minor) and its dof. */
static void record_minor(emb *S, const cholmod_factor *L)
{
  S->minor = (long)L->minor;
  S->minor_dof = (L->minor < L->n && L->Perm) ? ((const int *)L->Perm)[L->minor] : -1;
}

/* Numeric LLᵀ; quiet: on DS_NOT_POSDEF return without recording a message. */
static int factor_llt(void *state, int quiet)
{
  emb *S = state;
  ds_ctx *ctx = S->ctx;
  cholmod_common *c = &S->cc;
  DS_CALL(ctx, ds_emb_analyze_llt(S));
  c->final_ll = 1;
  c->status = CHOLMOD_OK;
  S->n_factor_llt++;
  int ok = cholmod_factorize(&S->Ach, S->Lllt, c);
  if (c->status == CHOLMOD_NOT_POSDEF) {
    record_minor(S, S->Lllt);
    if (quiet)
      return DS_NOT_POSDEF;
    return DS_ERROR(ctx, DS_NOT_POSDEF,
                    "sparse LLᵀ: matrix not positive definite: pivot %ld of %d failed (CHOLMOD L->minor, in factor "
                    "order; dof %d)",
                    S->minor, S->n, S->minor_dof);
  }
  DS_CALL(ctx, CM_CHECK(S, ok, "cholmod_factorize (supernodal LLᵀ)"));
  DS_CHECK(ctx, S->Lllt->is_ll && S->Lllt->is_super, DS_ERR_INTERNAL,
           "sparse LLᵀ: CHOLMOD returned is_ll = %d, is_super = %d", S->Lllt->is_ll, S->Lllt->is_super);
  return DS_OK;
}

static int factor_ldl(void *state)
{
  emb *S = state;
  ds_ctx *ctx = S->ctx;
  cholmod_common *c = &S->cc;
  if (!S->Lldl) {
    DS_CALL(ctx, analyze(S, CHOLMOD_SIMPLICIAL, S->Lllt ? (int *)S->Lllt->Perm : NULL, &S->Lldl));
    S->n_analyze_ldl++;
    S->lnz_ldl = c->lnz;
  }
  c->final_ll = 0; /* keep LDLᵀ */
  c->status = CHOLMOD_OK;
  S->n_factor_ldl++;
  int ok = cholmod_factorize(&S->Ach, S->Lldl, c);
  if (c->status == CHOLMOD_NOT_POSDEF) {
    record_minor(S, S->Lldl);
    return DS_ERROR(ctx, DS_NOT_POSDEF,
                    "sparse LDLᵀ: zero pivot %ld of %d (CHOLMOD L->minor, in factor order; dof %d): the unpivoted "
                    "factorisation does not exist",
                    S->minor, S->n, S->minor_dof);
  }
  DS_CALL(ctx, CM_CHECK(S, ok, "cholmod_factorize (simplicial LDLᵀ)"));
  const cholmod_factor *L = S->Lldl;
  DS_CHECK(ctx, !L->is_ll && !L->is_super, DS_ERR_INTERNAL, "sparse LDLᵀ: CHOLMOD returned is_ll = %d, is_super = %d",
           L->is_ll, L->is_super);
  const int *Lp = L->p;
  const double *Lx = L->x;
  for (int j = 0; j < S->n; j++)
    DS_CHECK(ctx, isfinite(Lx[Lp[j]]), DS_ERR_INPUT,
             "sparse LDLᵀ: pivot %d (dof %d) is %g: the matrix holds non-finite values", j,
             ((const int *)L->Perm)[j], Lx[Lp[j]]);
  return DS_OK;
}

/* the single factorisations, timed */
int ds_emb_factor_llt(void *state, int quiet)
{
  emb *S = state;
  const double t0 = ds_wall_seconds();
  const int rc = factor_llt(S, quiet);
  S->wall[DS_SPARSE_LLT] += ds_wall_seconds() - t0;
  return rc;
}

int ds_emb_factor_ldl(void *state)
{
  emb *S = state;
  const double t0 = ds_wall_seconds();
  const int rc = factor_ldl(S);
  S->wall[DS_SPARSE_LDLT] += ds_wall_seconds() - t0;
  return rc;
}

static int emb_inertia(void *state, int *neg, int *zero, int *kind)
{
  emb *S = state;
  *kind = DS_SPARSE_NONE;
  /* fast path: a successful supernodal LLᵀ proves A positive definite (no negative, no zero) */
  int rc = ds_emb_factor_llt(S, 1);
  if (rc == DS_OK) {
    *neg = *zero = 0;
    *kind = DS_SPARSE_LLT;
    return DS_OK;
  }
  if (rc != DS_NOT_POSDEF)
    return ds_ctx_trace(S->ctx, rc, __FILE__, __LINE__, __func__);
  rc = ds_emb_factor_ldl(S);
  if (rc != DS_OK && rc != DS_NOT_POSDEF)
    return ds_ctx_trace(S->ctx, rc, __FILE__, __LINE__, __func__);
  const cholmod_factor *L = S->Lldl;
  const int *Lp = L->p;
  const double *Lx = L->x;
  const int stop = rc == DS_NOT_POSDEF ? (int)L->minor : S->n;
  int nneg = 0, nzero = 0;
  for (int j = 0; j < stop; j++) {
    double d = Lx[Lp[j]];
    nneg += d < 0.0;
    nzero += d == 0.0;
  }
  if (rc == DS_NOT_POSDEF)
    nzero = 1;
  *neg = nneg;
  *zero = nzero;
  if (rc != DS_OK)
    return ds_ctx_trace(S->ctx, rc, __FILE__, __LINE__, __func__);
  *kind = DS_SPARSE_LDLT;
  return DS_OK;
}

/* ---- UMFPACK LU ------------------------------------------------------------------------------- */

/* Full-matrix pattern (column j: rows i <= j from column j of the upper triangle, then rows i > j
 * from the transposed entries; both ascending) and each entry's source position in Ax. */
static int build_full(emb *S)
{
  ds_ctx *ctx = S->ctx;
  const int n = S->n;
  const int *Ap = S->A->Ap, *Ai = S->A->Ai;
  const long nf = 2 * S->A->nnz - n;
  DS_CHECK(ctx, nf <= INT_MAX, DS_ERR_MEMORY,
           "sparse LU: %ld entries in the full matrix exceed UMFPACK's int interface: problem too large", nf);
  int *next = NULL;
  int rc = DS_OK;
  S->Fp = ds_calloc(ctx, (size_t)n + 1, sizeof *S->Fp);
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, S->Fp);
  S->Fi = ds_malloc(ctx, (size_t)nf, sizeof *S->Fi);
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, S->Fi);
  S->Fsrc = ds_malloc(ctx, (size_t)nf, sizeof *S->Fsrc);
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, S->Fsrc);
  S->Fx = ds_malloc(ctx, (size_t)nf, sizeof *S->Fx);
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, S->Fx);
  S->Fwork = ds_malloc(ctx, (size_t)n, sizeof *S->Fwork);
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, S->Fwork);
  next = ds_malloc(ctx, (size_t)n, sizeof *next);
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, next);
  for (int j = 0; j < n; j++)
    for (int p = Ap[j]; p < Ap[j + 1]; p++) {
      int i = Ai[p];
      S->Fp[j + 1]++;
      if (i != j)
        S->Fp[i + 1]++;
    }
  for (int j = 0; j < n; j++)
    S->Fp[j + 1] += S->Fp[j];
  for (int j = 0; j < n; j++)
    next[j] = S->Fp[j];
  for (int j = 0; j < n; j++)
    for (int p = Ap[j]; p < Ap[j + 1]; p++) {
      int i = Ai[p];
      S->Fi[next[j]] = i;
      S->Fsrc[next[j]++] = p;
      if (i != j) {
        S->Fi[next[i]] = j;
        S->Fsrc[next[i]++] = p;
      }
    }
  S->nnz_full = nf;
  ds_free(ctx, next);
  return DS_OK;
fail:
  ds_free(ctx, next);
  ds_free(ctx, S->Fwork);
  ds_free(ctx, S->Fx);
  ds_free(ctx, S->Fsrc);
  ds_free(ctx, S->Fi);
  ds_free(ctx, S->Fp);
  S->Fwork = S->Fx = NULL;
  S->Fsrc = S->Fi = S->Fp = NULL;
  return rc;
}

static int factor_lu(void *state)
{
  emb *S = state;
  ds_ctx *ctx = S->ctx;
  if (!S->Fp)
    DS_CALL(ctx, build_full(S));
  const double *Ax = S->A->Ax;
  for (long k = 0; k < S->nnz_full; k++)
    S->Fx[k] = Ax[S->Fsrc[k]];
  if (!S->Usym) {
    int st = umfpack_di_symbolic(S->n, S->n, S->Fp, S->Fi, S->Fx, &S->Usym, S->uctrl, S->uinfo);
    S->n_symbolic_lu++;
    DS_CALL(ctx, UM_CHECK(S, st, "umfpack_di_symbolic"));
    DS_CHECK(ctx, S->Usym != NULL, DS_ERR_LIBRARY, "umfpack_di_symbolic: returned no Symbolic object");
  }
  if (S->Unum)
    umfpack_di_free_numeric(&S->Unum);
  S->n_numeric_lu++;
  int st = umfpack_di_numeric(S->Fp, S->Fi, S->Fx, S->Usym, &S->Unum, S->uctrl, S->uinfo);
  DS_CALL(ctx, UM_CHECK(S, st, "umfpack_di_numeric"));
  if (st == UMFPACK_WARNING_singular_matrix) {
    umfpack_di_free_numeric(&S->Unum);
    return DS_ERROR(ctx, DS_NOT_POSDEF, "sparse LU: matrix is singular (UMFPACK: %s)", umfpack_status_name(st));
  }
  DS_CHECK(ctx, S->Unum != NULL, DS_ERR_LIBRARY, "umfpack_di_numeric: returned no Numeric object");
  return DS_OK;
}

int ds_emb_factor_lu(void *state)
{
  emb *S = state;
  const double t0 = ds_wall_seconds();
  const int rc = factor_lu(S);
  S->wall[DS_SPARSE_LU] += ds_wall_seconds() - t0;
  return rc;
}

/* The path solver's factorisation: LLᵀ unless A is expected indefinite, UMFPACK LU where LLᵀ fails. */
static int emb_factor(void *state, int hint, int *kind)
{
  emb *S = state;
  *kind = DS_SPARSE_NONE;
  int rc = hint == DS_SPARSE_HINT_INDEFINITE ? DS_NOT_POSDEF : ds_emb_factor_llt(S, 1);
  if (rc == DS_OK) {
    *kind = DS_SPARSE_LLT;
    return DS_OK;
  }
  if (rc != DS_NOT_POSDEF)
    return ds_ctx_trace(S->ctx, rc, __FILE__, __LINE__, __func__);
  DS_CALL(S->ctx, ds_emb_factor_lu(S));
  *kind = DS_SPARSE_LU;
  return DS_OK;
}

static int emb_analyze(void *state)
{
  DS_CALL(((emb *)state)->ctx, ds_emb_analyze_llt(state));
  return DS_OK;
}

/* ---- solves ---------------------------------------------------------------------------------- */

static int emb_solve(void *state, int kind, int nrhs, const double *B, double *X)
{
  emb *S = state;
  ds_ctx *ctx = S->ctx;
  const size_t n = (size_t)S->n;
  if (kind == DS_SPARSE_LU) {
    for (int r = 0; r < nrhs; r++) {
      int st = umfpack_di_solve(UMFPACK_A, S->Fp, S->Fi, S->Fx, S->Fwork, B + n * (size_t)r, S->Unum, S->uctrl,
                                S->uinfo);
      DS_CALL(ctx, UM_CHECK(S, st, "umfpack_di_solve"));
      DS_CHECK(ctx, st == UMFPACK_OK, DS_ERR_LIBRARY, "umfpack_di_solve: %s (UMFPACK status %d)",
               umfpack_status_name(st), st);
      memcpy(X + n * (size_t)r, S->Fwork, sizeof(double) * n);
    }
    return DS_OK;
  }
  DS_CHECK(ctx, kind == DS_SPARSE_LLT || kind == DS_SPARSE_LDLT, DS_ERR_INTERNAL,
           "embedded solve: factor kind %d is not an embedded factor", kind);
  /* one column at a time: each solution has the bits of a single solve (CHOLMOD's blocked multi-column
   * kernels round differently), at the cost of one pass over L per column, which is what the blocked
   * solve costs here too */
  cholmod_factor *L = kind == DS_SPARSE_LLT ? S->Lllt : S->Lldl;
  for (int r = 0; r < nrhs; r++) {
    cholmod_dense Bd;
    memset(&Bd, 0, sizeof Bd);
    Bd.nrow = n;
    Bd.ncol = 1;
    Bd.nzmax = n;
    Bd.d = n;
    Bd.x = (void *)(B + n * (size_t)r); /* read only */
    Bd.z = NULL;
    Bd.xtype = CHOLMOD_REAL;
    Bd.dtype = CHOLMOD_DOUBLE;
    S->cc.status = CHOLMOD_OK;
    int ok = cholmod_solve2(CHOLMOD_A, L, &Bd, NULL, &S->X, NULL, &S->Y, &S->E, &S->cc);
    DS_CALL(ctx, CM_CHECK(S, ok, "cholmod_solve2"));
    DS_CHECK(ctx, S->X && S->X->nrow == n && S->X->ncol == 1, DS_ERR_INTERNAL,
             "cholmod_solve2: solution has the wrong shape");
    memcpy(X + n * (size_t)r, S->X->x, sizeof(double) * n);
  }
  return DS_OK;
}

/* ---- statistics ------------------------------------------------------------------------------ */

static void emb_stats(const void *state, ds_sparse_stats *st)
{
  const emb *S = state;
  if (S->Fp)
    st->bytes += sizeof(int) * ((size_t)S->n + 1 + 2 * (size_t)S->nnz_full) +
                 sizeof(double) * ((size_t)S->nnz_full + (size_t)S->n);
  st->lnz_llt = S->lnz_llt;
  st->lsize_llt = S->Lllt && S->Lllt->is_super ? (double)S->Lllt->xsize : 0.0;
  st->flops_llt = S->fl_llt;
  st->lnz_ldl = S->lnz_ldl;
  st->ordering = S->ordering;
  st->ordering_name = ordering_name(S->ordering);
  st->n_analyze_llt = S->n_analyze_llt;
  st->n_factor_llt = S->n_factor_llt;
  st->n_analyze_ldl = S->n_analyze_ldl;
  st->n_factor_ldl = S->n_factor_ldl;
  st->n_symbolic_lu = S->n_symbolic_lu;
  st->n_numeric_lu = S->n_numeric_lu;
  st->minor = S->minor;
  st->minor_dof = S->minor_dof;
  st->n_factor[DS_SPARSE_LLT] = S->n_factor_llt;
  st->n_factor[DS_SPARSE_LDLT] = S->n_factor_ldl;
  st->n_factor[DS_SPARSE_LU] = S->n_numeric_lu;
  for (int k = DS_SPARSE_LLT; k <= DS_SPARSE_LU; k++)
    st->wall_factor[k] = S->wall[k];
}

static const ds_sparse_backend EMBEDDED = {
    DS_SPARSE_BACKEND_ABI, sizeof(ds_sparse_stats), "embedded", emb_create, emb_destroy, emb_analyze,
    emb_factor, emb_inertia, emb_solve, emb_stats};

const ds_sparse_backend *ds_sparse_backend_embedded(void)
{
  return &EMBEDDED;
}
