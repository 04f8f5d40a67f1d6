/* tests/testutil.h: small helpers shared by the tests (deterministic RNG, checks, dense solve). */
#pragma once
#include <gsl/gsl_linalg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* xorshift64*: deterministic pseudo-random numbers for reproducible test states */
typedef struct { unsigned long long s; } trng;
static inline double trng_uniform(trng *r)
{
  r->s ^= r->s >> 12;
  r->s ^= r->s << 25;
  r->s ^= r->s >> 27;
  return (double)((r->s * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}
/* uniform in [lo, hi] */
static inline double trng_range(trng *r, double lo, double hi) { return lo + (hi - lo) * trng_uniform(r); }

static int t_failures = 0;
#define TCHECK(cond, ...)                                                                 \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      t_failures++;                                                                       \
      fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);                                \
      fprintf(stderr, __VA_ARGS__);                                                       \
      fprintf(stderr, "\n");                                                              \
    }                                                                                     \
  } while (0)

/* Solve the dense n x n system A x = b (row-major A, overwritten) with partial pivoting.
 * Returns 0, or nonzero if singular. */
static inline int tsolve(int n, double *A, double *b, double *x)
{
  gsl_matrix_view Am = gsl_matrix_view_array(A, (size_t)n, (size_t)n);
  gsl_vector_view bv = gsl_vector_view_array(b, (size_t)n);
  gsl_vector_view xv = gsl_vector_view_array(x, (size_t)n);
  gsl_permutation *p = gsl_permutation_alloc((size_t)n);
  int sgn, rc = p ? gsl_linalg_LU_decomp(&Am.matrix, p, &sgn) : -1;
  if (rc == 0) {
    for (int i = 0; i < n; i++)
      if (A[i * n + i] == 0.0)
        rc = -1;
  }
  if (rc == 0)
    rc = gsl_linalg_LU_solve(&Am.matrix, p, &bv.vector, &xv.vector);
  if (p)
    gsl_permutation_free(p);
  return rc;
}
