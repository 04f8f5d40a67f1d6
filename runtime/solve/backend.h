/* runtime/solve/backend.h: the linear-solver backend interface behind ds_sparse (one table of operations per factorisation library; not for callers of sparse.h).
 *
 * The global system object (sparse.h) owns the pattern and the values; a backend sees them through
 * ds_sparse_view (the upper triangle in CSC, global dof numbers) and owns only its factorisation:
 *
 *   create    set-up from the pattern (nothing numeric; no library work that needs values)
 *   analyze   the symbolic analysis (ordering, elimination tree); done once, kept for the object's life
 *   factor    numeric factorisation of the current values, for solves (the analysis on first use)
 *   inertia   numeric factorisation of the current values and the count of negative / zero
 *             eigenvalues (Sylvester); the factor is current for solves afterwards
 *   solve     X = A^-1 B for nrhs right-hand sides with the current factor (column-major n x nrhs)
 *   stats     sizes, flops and counters of the analysis and the last factorisation
 *
 * The embedded backend (backend_embedded.c: CHOLMOD, UMFPACK) is linked into every deshell; the PETSc
 * backend (backend_petsc.c: MUMPS through PETSc) is a separate shared module loaded on first use
 * (backend_module.c), so that a run which does not select it neither loads nor initialises PETSc or
 * MPI. The module is built from the same headers; ds_sparse_backend.abi and .stats_size must match
 * the loader's, or it is refused.
 *
 * Distributed matrices (view.distributed, a run on several processes: comm.h): every rank holds the
 * whole pattern, and values only from its own elements (zero elsewhere); mask[i] = 1 for the dofs of
 * its elements, and its part of A is the entries (i, j) with mask[i] and mask[j]. A backend that
 * distributes A (PETSc) sums the parts of all ranks into rows owned by ranks (MatSetValues with
 * ADD_VALUES, off-process entries through PETSc's stash). The right-hand sides and solutions of
 * `solve` are whole vectors, the same on every rank (the backend solves with its rows and gathers the
 * solution on every rank), and the counts of `inertia` are global. Only the PETSc backend accepts a
 * distributed view.
 */
#pragma once
#include "core/ctx.h"
#include "solve/sparse.h"

#define DS_SPARSE_BACKEND_ABI 2

/* The values of A as the object stores them: upper triangle, CSC, diagonal last in each column (the
 * layout of sparse.h). Borrowed from the object for its whole life; Ax changes between calls (the
 * backend reads it at every factorisation), the pattern never does. */
typedef struct ds_sparse_view {
  int n;            /* order of A (global) */
  long nnz;         /* stored entries of this process's part */
  const int *Ap;    /* [n+1] */
  const int *Ai;    /* [nnz] */
  const double *Ax; /* [nnz] */
  int distributed;  /* 1: one part of a matrix summed over the ranks of a distributed run (above) */
  const unsigned char *mask; /* [n] with distributed: the dofs of this rank's elements */
} ds_sparse_view;

typedef struct ds_sparse_backend {
  int abi;           /* DS_SPARSE_BACKEND_ABI */
  size_t stats_size; /* sizeof(ds_sparse_stats) the backend was built with */
  const char *name;  /* "embedded", "petsc" */
  /* [in] ctx (borrowed for the state's life), A (borrowed), options (backend options, may be NULL or
   * ""; copied). [out] *state. Returns DS_OK, DS_ERR_INPUT (options), DS_ERR_MEMORY, DS_ERR_LIBRARY. */
  int (*create)(ds_ctx *ctx, const ds_sparse_view *A, const char *options, void **state);
  void (*destroy)(void *state); /* accepts NULL */
  int (*analyze)(void *state);
  /* [in] hint (enum ds_sparse_factor_hint). [out] *kind the factor made (enum ds_sparse_factor_kind).
   * Returns DS_OK, DS_NOT_POSDEF (A is singular: no factor), DS_ERR_*. */
  int (*factor)(void *state, int hint, int *kind);
  /* [out] *neg, *zero, *kind. Returns DS_OK (counts exact), DS_NOT_POSDEF (a zero pivot: *zero >= 1,
   * *neg counts the negative pivots found; as ds_sparse_inertia), DS_ERR_*. */
  int (*inertia)(void *state, int *neg, int *zero, int *kind);
  /* [in] kind (the factor to use, one this backend made), nrhs, B. [out] X (may alias B). */
  int (*solve)(void *state, int kind, int nrhs, const double *B, double *X);
  /* Fill the backend's fields of *st (the others are left alone). */
  void (*stats)(const void *state, ds_sparse_stats *st);
} ds_sparse_backend;

/* The embedded backend (CHOLMOD supernodal LLᵀ, simplicial LDLᵀ, UMFPACK LU). Besides the table, the
 * object calls its single factorisations directly (ds_sparse_factor, _factor_ldl, _factor_lu). */
const ds_sparse_backend *ds_sparse_backend_embedded(void);
int ds_emb_analyze_llt(void *state);
int ds_emb_factor_llt(void *state, int quiet);
int ds_emb_factor_ldl(void *state);
int ds_emb_factor_lu(void *state);

/* Load the backend called name (not "embedded"): the PETSc module. Returns DS_OK and *be, or
 * DS_ERR_INPUT (unknown name, or a deshell built without it: the message says how to get it),
 * DS_ERR_LIBRARY (the module cannot be loaded: dlerror's text). */
int ds_sparse_backend_load(ds_ctx *ctx, const char *name, const ds_sparse_backend **be);

/* Symbol the PETSc module exports (the only one). */
#define DS_SPARSE_PETSC_ENTRY "ds_sparse_backend_petsc"
/* The PETSc module's start of a distributed run: int ds_comm_petsc(ds_ctx *, ds_comm *) starts PETSc
 * and MPI and fills the communicator of MPI_COMM_WORLD (comm.h). */
#define DS_COMM_PETSC_ENTRY "ds_comm_petsc"
