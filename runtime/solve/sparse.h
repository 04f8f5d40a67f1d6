/* runtime/solve/sparse.h: the global system object: element scatter assembly, factorisations through a linear-solver backend (embedded CHOLMOD / UMFPACK, or PETSc + MUMPS), inertia, solves, critical modes.
 *
 * The global matrix A (n x n, symmetric) is the sum of dense element blocks K_e over lists of global
 * dof indices (dofs with index < 0 are constrained: their rows and columns are dropped). The pattern
 * is built once by ds_sparse_create; afterwards assembly is pure indexing through precomputed
 * scatter maps and never allocates.
 *
 * Storage: the upper triangle of A (diagonal included) in compressed sparse column form,
 *   Ap[n+1], Ai[nnz] (row indices, strictly ascending within a column), Ax[nnz],
 * with every diagonal entry present (it is the last entry of its column), so ds_sparse_add_diag works
 * for any dof, also one no element touches. The arrays are shared with CHOLMOD (a cholmod_sparse
 * header with stype = +1 points at them), so the embedded backend factorises without a copy.
 *
 * Memory (int = 4 bytes, double = 8, size_t = 8), all allocated through the ds_ctx:
 *   pattern + values   4 (n+1) + 12 nnz
 *   element dof copy   8 (nelem+1) + 4 sum_e nd_e + nelem     (for colouring and duplicate handling)
 *   scatter maps       8 (nelem+1) + 4 sum_e nd_e (nd_e+1)/2   (packed upper triangle of each block)
 *   temporary in create: 4 (2n + 2 + sum_e nd_e) + 4 nnz       (dof->element lists, row-wise pattern)
 *   LU (first ds_sparse_factor_lu): 4 (n+1) + 8 n + 16 nnz_full, nnz_full = 2 nnz - n
 *   colouring (first ds_sparse_color_elements): 4 (nelem + ncolor + 1)
 * plus CHOLMOD's factors (nnz(L) doubles; see ds_sparse_stats) and UMFPACK's objects. For 24-dof
 * blocks the maps take 1.2 kB per element; for 100-dof blocks 20 kB.
 *
 * Factorisations (each keeps its symbolic analysis for the life of the object, so a numeric
 * refactorisation with new values costs no ordering or symbolic work):
 *   ds_sparse_factorize   the selected backend's factorisation for solves, whatever A's definiteness
 *                         (the path solver's call): embedded, CHOLMOD LLᵀ and UMFPACK LU where LLᵀ
 *                         fails; petsc, MUMPS's pivoted LDLᵀ.
 *   ds_sparse_inertia     the selected backend's factorisation with the counts of negative and zero
 *                         eigenvalues.
 *   ds_sparse_factor      CHOLMOD supernodal LLᵀ, METIS ordering requested explicitly (AMD if
 *                         CHOLMOD was built without METIS). DS_NOT_POSDEF if A is not SPD.
 *   ds_sparse_factor_ldl  CHOLMOD simplicial LDLᵀ, same ordering; used by the embedded inertia.
 *   ds_sparse_factor_lu   UMFPACK LU of the full matrix expanded from the upper triangle.
 * The last three are always the embedded backend's, whichever backend is selected.
 * ds_sparse_solve uses the current factor: the one from the most recent successful factorisation
 * call. Every factorisation call first invalidates the current factor, so after a failure there
 * is none until one succeeds. Changing the values does not invalidate it: refactor after assembly.
 *
 * Backends (ds_sparse_set_backend; runtime/solve/backend.h): "embedded" (the default; CHOLMOD and
 * UMFPACK, always built) and "petsc" (PETSc's MUMPS interface: a symmetric matrix in PETSc's
 * distributed format, KSPPREONLY + PCCHOLESKY with MATSOLVERMUMPS, a pivoted LDLᵀ whose pivots give
 * the inertia). The PETSc backend is a shared module next to the executable, loaded (and PETSc and
 * MPI initialised) the first time it is selected, so runs with the embedded backend never load it.
 *
 * Thread safety: one object must not be used from several threads at once, with one exception:
 * ds_sparse_add_element may run concurrently for elements that touch disjoint entries, i.e.
 * elements with no global dof in common (an entry (i, j) is written by an element only if both i
 * and j are among its dofs, so sharing no dof is the same as writing no common entry).
 * ds_sparse_color_elements groups the elements into such sets, and ds_sparse_assemble runs an
 * element callback and scatter colour by colour with OpenMP; see there.
 */
#pragma once
#include "core/ctx.h"
#include <stddef.h>

typedef struct ds_sparse ds_sparse;

/* Which factor ds_sparse_solve uses. */
enum ds_sparse_factor_kind {
  DS_SPARSE_NONE = 0,          /* no current factor */
  DS_SPARSE_LLT = 1,           /* CHOLMOD supernodal LLᵀ (ds_sparse_factor) */
  DS_SPARSE_LDLT = 2,          /* CHOLMOD simplicial unpivoted LDLᵀ (ds_sparse_factor_ldl, ds_sparse_inertia) */
  DS_SPARSE_LU = 3,            /* UMFPACK LU (ds_sparse_factor_lu) */
  DS_SPARSE_LDLT_PIVOTED = 4,  /* MUMPS symmetric indefinite LDLᵀ with pivoting (petsc backend) */
  DS_SPARSE_NKIND = 5
};

/* Hints to ds_sparse_factorize. */
enum ds_sparse_factor_hint {
  DS_SPARSE_HINT_NONE = 0,
  DS_SPARSE_HINT_INDEFINITE = 1 /* A is expected indefinite: skip a positive definite attempt (embedded:
                                 * straight to LU; a failed LLᵀ costs up to a factorisation) */
};

/* Sizes, analysis results and call counters (a snapshot; all fields are outputs). */
typedef struct ds_sparse_stats {
  int n;                 /* order of A */
  int nelem;             /* number of elements */
  int max_ndof;          /* largest element dof count */
  long nnz;              /* stored entries of the upper triangle, diagonal included */
  long nnz_full;         /* entries of the full matrix, 2 nnz - n */
  size_t bytes;          /* bytes held by the object itself (pattern, values, maps, LU copy,
                          * colouring), excluding CHOLMOD/UMFPACK factors */
  double lnz_llt;        /* nnz(L) of the LLᵀ analysis (CHOLMOD Common->lnz; 0 before analysis) */
  double lsize_llt;      /* entries stored in the supernodal L, amalgamation zeros included */
  double flops_llt;      /* flop count of one LLᵀ factorisation (CHOLMOD Common->fl) */
  double lnz_ldl;        /* nnz(L) of the LDLᵀ analysis */
  int ordering;          /* CHOLMOD ordering actually used by the LLᵀ analysis (CHOLMOD_METIS = 3,
                          * CHOLMOD_AMD = 2; -1 before analysis) */
  const char *ordering_name; /* "metis", "amd", ... or "none"; static string */
  int n_analyze_llt;     /* symbolic analyses done for LLᵀ (1 after the first factorisation) */
  int n_factor_llt;      /* numeric LLᵀ factorisations attempted */
  int n_analyze_ldl;     /* symbolic analyses for LDLᵀ */
  int n_factor_ldl;      /* numeric LDLᵀ factorisations attempted */
  int n_symbolic_lu;     /* UMFPACK symbolic analyses */
  int n_numeric_lu;      /* UMFPACK numeric factorisations attempted */
  int n_solve;           /* right-hand sides solved */
  int current;           /* enum ds_sparse_factor_kind */
  long minor;            /* pivot position (in factor order, CHOLMOD L->minor) of the last
                          * failed LLᵀ/LDLᵀ factorisation, -1 if none failed */
  int minor_dof;         /* the global dof of that pivot (L->Perm[minor]), -1 if none */
  int ncolor;            /* number of element colours (0 before ds_sparse_color_elements) */
  /* backends: */
  const char *backend;   /* the selected backend's name ("embedded", "petsc"); static string */
  int n_factorize;        /* calls of ds_sparse_factorize */
  int n_inertia;          /* calls of ds_sparse_inertia */
  double wall_solve;      /* wall time in ds_sparse_solve / _solve_multiple [s] */
  int n_factor[DS_SPARSE_NKIND];       /* numeric factorisations attempted, by kind (failed ones too) */
  double wall_factor[DS_SPARSE_NKIND]; /* their wall time [s], by kind; symbolic analyses included */
  int ext_neg, ext_zero;  /* external backend: inertia of its last factorisation (-1: none) */
  double ext_flops;       /* flops of its last numeric factorisation (MUMPS RINFOG(3)) */
  double ext_nnz_factor;  /* entries of its factors (MUMPS INFOG(29)) */
  double ext_mem_mb;      /* memory of its factorisation over all processes [MB] (MUMPS INFOG(22)) */
  int ext_delayed;        /* pivots delayed by numerical pivoting in the last factorisation (INFOG(13)) */
  int ext_retries;        /* factorisations repeated with more workspace (MUMPS ICNTL(14) raised) */
  char ext_info[160];     /* its library versions and settings, e.g. "PETSc 3.18.5, MUMPS 5.5.1, ..." */
} ds_sparse_stats;

/* Build the pattern and the element scatter maps.
 * [in]  n             number of global dofs (>= 1)
 *       nelem         number of elements (>= 0)
 *       elem_ndof[e]  dof count nd_e of element e (>= 0)
 *       elem_dofs[e]  its nd_e global dof indices in element-matrix order; an index < 0 is
 *                     constrained and dropped, an index >= n is an error. A dof may appear
 *                     twice in one element (its contributions add up).
 * [out] *S            new object, owned by the caller (ds_sparse_destroy). The dof lists are
 *                     copied (borrowed only for the call). Values start at zero.
 * The object keeps ctx (borrowed) for errors and allocation for its whole life.
 * Returns DS_OK, DS_ERR_INPUT (sizes, dof index out of range: names element and position),
 * DS_ERR_MEMORY (allocation, or nnz beyond INT_MAX: CHOLMOD's int interface), DS_ERR_LIBRARY. */
int ds_sparse_create(ds_ctx *ctx, int n, int nelem, const int *elem_ndof, const int *const *elem_dofs,
                     ds_sparse **S);

/* Destroy the object and its factors; accepts NULL or a pointer to NULL, leaves *S = NULL. */
void ds_sparse_destroy(ds_sparse **S);

/* Set all values to zero (the pattern, analyses and the current-factor mark are kept). */
void ds_sparse_zero(ds_sparse *S);

/* Add element e's block: A[d_a][d_b] += Ke[a nd + b] for the stored (upper) entries.
 * [in] e        element index, 0 <= e < nelem
 *      Ke       row-major nd_e x nd_e symmetric block; only the upper triangle (b >= a) is read
 *               (plus Ke[b nd + a], equal by symmetry, where d_a == d_b for a < b).
 * Thread-safe for concurrent calls on elements with no dof in common (see the head comment), as
 * long as the arguments are valid (an error is recorded in the shared ds_ctx, which is not).
 * Returns DS_OK or DS_ERR_INPUT (e out of range, Ke NULL). */
int ds_sparse_add_element(ds_sparse *S, int e, const double *Ke);

/* A[i][i] += v. Returns DS_OK or DS_ERR_INPUT (i out of range). Not thread-safe. */
int ds_sparse_add_diag(ds_sparse *S, int i, double v);

/* Group the elements into colours: sets of elements with pairwise disjoint dof sets (constrained
 * dofs ignored), so the elements of one colour may be scattered concurrently without races.
 * Greedy, in element order, smallest admissible colour; computed once and cached.
 * [out] *ncolor             number of colours
 *       *color_ptr[ncolor+1] colour c holds color_elem[color_ptr[c] .. color_ptr[c+1]-1]
 *       *color_elem[nelem]   element indices, ascending within each colour
 * The arrays are borrowed (owned by S, valid until ds_sparse_destroy); any output may be NULL.
 * Determinism: assembling colour by colour, in this order, gives the same bits whatever the
 * number of threads, because within one colour each entry receives at most one contribution.
 * It equals a sequential assembly in the order color_elem[0..nelem-1]; compared with a
 * sequential assembly in element order 0..nelem-1, entries with three or more contributions may
 * differ in the last bits (floating-point addition is not associative).
 * Returns DS_OK or DS_ERR_MEMORY. */
int ds_sparse_color_elements(ds_sparse *S, int *ncolor, const int **color_ptr, const int **color_elem);

/* Element callback for ds_sparse_assemble: write element e's row-major nd_e x nd_e block into Ke
 * (room for max_ndof^2 doubles; private to the calling thread). Returns 0, or a status that stops
 * the assembly after the current colour. With more than one thread it runs concurrently for
 * different elements: it must only write Ke and thread-private data, and must not record errors
 * in a ds_ctx shared with other threads (return the status instead; ds_sparse_assemble records
 * "element e: status"). */
typedef int (*ds_sparse_element_fn)(void *user, int e, double *Ke);

/* Compute and add every element block, colour by colour (ds_sparse_color_elements), with an
 * OpenMP parallel loop over the elements of each colour. Values are added to what is stored (call
 * ds_sparse_zero first for a fresh assembly). The result is bit-identical for every nthreads.
 * [in] fn, user   the element callback and its data
 *      nthreads   threads to use (0: OpenMP default; ignored without OpenMP)
 * Returns DS_OK; the first (lowest-numbered) failing element's status within the first colour
 * where fn failed (values are then partially assembled); DS_ERR_MEMORY. */
int ds_sparse_assemble(ds_sparse *S, ds_sparse_element_fn fn, void *user, int nthreads);

/* y = A x using the symmetric upper-triangle storage. [in] x[n], [out] y[n] (distinct from x). In a
 * distributed run (ds_sparse_set_comm) collective: the sum of the ranks' parts (NaN if MPI fails). */
void ds_sparse_matvec(const ds_sparse *S, const double *x, double *y);

/* d[n] = the diagonal of A (in a distributed run, of the sum of the ranks' parts: collective). */
int ds_sparse_diagonal(const ds_sparse *S, double *d);

/* A distributed run (solve/comm.h; a no-op on one process): this rank assembles the elements e with
 * own[e] = 1 only, so its values are its part of A; products with A (ds_sparse_matvec, collective) sum
 * the parts, a diagonal shift goes into one rank's part, and the backend (petsc: the only one that
 * accepts it) sums them into its distributed matrix. Once, before ds_sparse_set_backend; comm is
 * borrowed for the object's life. Returns DS_OK, DS_ERR_MEMORY, DS_ERR_LIBRARY (MPI). */
struct ds_comm;
int ds_sparse_set_comm(ds_sparse *S, const struct ds_comm *comm, const unsigned char *own);

/* Order and stored upper-triangle entries (diagonal included). */
int ds_sparse_n(const ds_sparse *S);
long ds_sparse_nnz(const ds_sparse *S);

/* Borrowed pattern and values of the upper triangle (CSC, see the head comment); valid until
 * ds_sparse_destroy. Any output may be NULL. Writing into *Ax is allowed (same as assembling). */
void ds_sparse_csc(ds_sparse *S, const int **Ap, const int **Ai, double **Ax);

/* Select the linear-solver backend of the object: "embedded" (the default) or "petsc".
 * [in] name     backend name
 *      options  backend options (may be NULL or ""; copied): for petsc a PETSc options string
 *               ("-mat_mumps_icntl_14 40 -mat_type aij"), inserted into PETSc's options database;
 *               the embedded backend takes none.
 * The first selection of petsc in a process loads the module and initialises PETSc (and MPI, if the
 * process has not). A factor of the previous backend that is current stays current if it is an
 * embedded one (solves keep working), otherwise none is.
 * Returns DS_OK, DS_ERR_INPUT (unknown name; petsc in a deshell built without PETSc: the message says
 * how to get it; options for the embedded backend), DS_ERR_LIBRARY (the module or PETSc failed to
 * load or initialise: the message gives the reason), DS_ERR_MEMORY. */
int ds_sparse_set_backend(ds_sparse *S, const char *name, const char *options);

/* The selected backend's name ("embedded", "petsc"; static string). */
const char *ds_sparse_backend_name(const ds_sparse *S);

/* Numeric factorisation of the current values for solves, by the selected backend, whatever A's
 * definiteness. Embedded: CHOLMOD supernodal LLᵀ, and UMFPACK LU where it fails (or straight away
 * with DS_SPARSE_HINT_INDEFINITE); the current kind tells which. petsc: MUMPS LDLᵀ with pivoting
 * (symbolic analysis on the first call; the hint is not needed). [in] hint (enum ds_sparse_factor_hint).
 * Returns DS_OK (a factor is current), DS_NOT_POSDEF (A is singular to working precision: no factor
 * is current), DS_ERR_MEMORY, DS_ERR_LIBRARY. */
int ds_sparse_factorize(ds_sparse *S, int hint);

/* Symbolic analysis for the LLᵀ factorisation (fill-reducing ordering, supernodes), if not done
 * yet. ds_sparse_factor does it on its first call, so this is optional: to time the analysis, or
 * to read nnz(L) and the flop count from ds_sparse_stats before factorising. Values are not used.
 * Returns DS_OK, DS_ERR_MEMORY, DS_ERR_LIBRARY. */
int ds_sparse_analyze(ds_sparse *S);

/* Numeric LLᵀ factorisation of the current values (CHOLMOD, supernodal). The first call does the
 * symbolic analysis: ordering METIS (CHOLMOD may itself switch to AMD for a very dense matrix;
 * see ds_sparse_stats.ordering), or AMD when METIS is not installed; later calls only refactor.
 * Returns DS_OK (the LLᵀ factor is current), DS_NOT_POSDEF (> 0: A is not positive definite;
 * the message gives the failing pivot L->minor and its dof; no factor is current; the caller may
 * ds_ctx_clear and call ds_sparse_factor_lu or ds_sparse_inertia), DS_ERR_MEMORY, DS_ERR_LIBRARY. */
int ds_sparse_factor(ds_sparse *S);

/* Numeric simplicial LDLᵀ factorisation (CHOLMOD, final_ll = 0, unpivoted: the pivots are taken
 * in the fill-reducing order whatever their size). Symbolic analysis on the first call only, with
 * the LLᵀ analysis's permutation when that exists, else its own METIS (AMD) ordering.
 * Returns DS_OK (the LDLᵀ factor is current), DS_NOT_POSDEF (a pivot D_jj is exactly zero, so
 * the unpivoted factorisation does not exist; the message names pivot and dof; CHOLMOD sets all
 * later pivots to zero; no factor is current), DS_ERR_INPUT (a pivot is not finite: A holds NaN
 * or Inf), DS_ERR_MEMORY, DS_ERR_LIBRARY. */
int ds_sparse_factor_ldl(ds_sparse *S);

/* Numeric LU factorisation with UMFPACK of the full symmetric matrix (expanded from the upper
 * triangle into a copy whose pattern is built on the first call; symbolic analysis on the first
 * call only). Works for indefinite matrices (partial pivoting within UMFPACK's symmetric strategy).
 * Returns DS_OK (the LU factor is current), DS_NOT_POSDEF (> 0: UMFPACK found A singular; no factor
 * is current), DS_ERR_MEMORY, DS_ERR_LIBRARY. */
int ds_sparse_factor_lu(ds_sparse *S);

/* Which factor is current (enum ds_sparse_factor_kind). */
int ds_sparse_factor_kind(const ds_sparse *S);

/* Inertia of A: the number of negative and of zero eigenvalues, from a factorisation by the selected
 * backend, which is current afterwards.
 * Embedded: first the supernodal LLᵀ is tried (ds_sparse_factor): if it succeeds A is positive
 * definite, the result is 0, 0 and the LLᵀ factor is current. Otherwise the counts come from the
 * pivots of the simplicial LDLᵀ (ds_sparse_factor_ldl; the LDLᵀ factor becomes current). The
 * simplicial factorisation has no BLAS-3 kernels: about 7x the supernodal LLᵀ time for 2e5 dofs
 * (bench/sparse_bench.c). Sylvester's law of inertia: A = P L D Lᵀ Pᵀ is a congruence, so when the
 * factorisation exists (no zero pivot) the signs of D_jj are exactly those of A's eigenvalues: *neg
 * is exact and *zero = 0. The factorisation is unpivoted, so it can fail (zero pivot) even for a
 * nonsingular matrix, and pivot growth on an ill-conditioned indefinite matrix can cost accuracy (for
 * the inertia this only matters when an eigenvalue of A is within rounding of zero). It is reliable
 * for shifted stiffness matrices K - s I or K - s M away from an eigenvalue, the use here.
 * petsc: MUMPS's LDLᵀ with threshold pivoting (1x1 and 2x2 pivots; the same Sylvester argument on its
 * block diagonal D): INFOG(12) negative pivots and, with null pivot detection (ICNTL(24) = 1), INFOG(28)
 * null pivots; reliable for saddle-point and near-singular matrices too.
 * [out] neg, zero   (either may be NULL) on DS_OK the counts above; on DS_NOT_POSDEF *neg is the
 *                   number of negative pivots (embedded: before the zero pivot, a lower bound for A's
 *                   negative eigenvalues, by interlacing) and *zero >= 1.
 * Returns DS_OK, DS_NOT_POSDEF (zero pivot: A singular, or the unpivoted LDLᵀ does not exist; no
 * factor is current), DS_ERR_MEMORY, DS_ERR_LIBRARY, DS_ERR_INPUT (non-finite values). */
int ds_sparse_inertia(ds_sparse *S, int *neg, int *zero);

/* Solve A x = b with the current factor. [in] b[n], [out] x[n] (may alias b).
 * Returns DS_OK, DS_ERR_INPUT (no current factor), DS_ERR_MEMORY, DS_ERR_LIBRARY. */
int ds_sparse_solve(ds_sparse *S, const double *b, double *x);

/* Solve A X = B for nrhs right-hand sides, column-major n x nrhs with leading dimension n.
 * Embedded backend: column by column, so each column has the bits of ds_sparse_solve; petsc: one
 * MUMPS solve for all (one pass over the factors: two columns cost about one).
 * [in] B, [out] X (may alias B). Returns as ds_sparse_solve. */
int ds_sparse_solve_multiple(ds_sparse *S, int nrhs, const double *B, double *X);

/* Eigenvalue of A nearest `shift` and its eigenvector, by inverse iteration with (A - shift I)^-1
 * and Rayleigh quotients (for critical buckling modes: with shift 0 and a positive definite A the
 * lowest mode; with shift just below a critical value, the mode crossing it), then, if that has not
 * converged in maxit iterations, by shift-invert Lanczos with the same factor (at most maxit more
 * solves, from the last iterate): inverse iteration stalls when two eigenvalues are nearly as close
 * to the shift, as at a critical point where one is +-eps of the other.
 * If shift == 0 and a factor is current it is used; otherwise the routine subtracts shift from
 * the diagonal, factors (ds_sparse_factorize: with the embedded backend LLᵀ, or LU when A - shift I
 * is not positive definite), iterates and restores the diagonal bit for bit; then no factor is
 * current unless shift == 0. Works with every backend (only solves and products with A).
 * [in]     shift    [same units as A]
 *          maxit    maximum iterations (>= 1)
 *          tol      converged when ||A x - eig x||_2 <= tol (|eig - shift| + |shift|), ||x|| = 1; the
 *                   Lanczos stage also accepts ||A x - eig x|| <= tol gap, gap the distance from eig to
 *                   the next eigenvalue (the mode is then accurate to about tol)
 * [in,out] x[n]     start vector (all zero: a fixed pseudo-random one); on return the unit
 *                   eigenvector estimate. The start must not be orthogonal to the wanted mode:
 *                   an eigenvector of another mode (e.g. the result of a previous call) is a
 *                   fixed point and is returned as converged; restart from zero then.
 * [out]    eig      eigenvalue estimate (Rayleigh quotient)
 *          iters    solves used (may be NULL): inverse iterations, plus Lanczos solves
 * Returns DS_OK, DS_NOT_CONVERGED (> 0: x and eig hold the last iterate; the message says why, e.g.
 * a (nearly) multiple eigenvalue), DS_NOT_POSDEF (shift is an eigenvalue to working precision),
 * DS_ERR_INPUT, DS_ERR_MEMORY, DS_ERR_LIBRARY. */
int ds_sparse_lowest_mode(ds_sparse *S, double shift, double *x, int maxit, double tol, double *eig,
                          int *iters);

/* Fill *st with sizes, analysis results and counters. */
void ds_sparse_stats_get(const ds_sparse *S, ds_sparse_stats *st);

/* Describe the BLAS in use by this process (the library that provides dgemm_, found with dlsym
 * and dladdr, symlinks resolved): "<kind> <path>" with kind openblas, reference, mkl, blis, atlas
 * or unknown, followed for OpenBLAS by its configuration string and thread count.
 * [out] buf[size]  NUL-terminated text (cut to fit). Returns buf. */
const char *ds_sparse_blas_info(char *buf, size_t size);

/* OpenBLAS's thread control, looked up in the process (dlsym); both NULL for another BLAS. */
typedef struct ds_blas_threads {
  int (*get)(void);
  void (*set)(int);
} ds_blas_threads;
void ds_blas_threads_init(ds_blas_threads *b);
/* Set OpenBLAS to n threads (only if n > 0 and n differs from the current count; nothing for
 * another BLAS) and return the previous count (0: not OpenBLAS), which restores it. */
int ds_blas_threads_set(const ds_blas_threads *b, int n);
