/* tests/testutil.h: small helpers shared by the tests: deterministic RNG, checks that NaN cannot pass,
 * the measured-figures record (results file) and a dense solve.
 *
 * NaN and the checks. fmax/fmin drop a NaN argument, so a worst-error accumulator built on them hides a
 * NaN error; the tests use tmax/tmin, which return NaN as soon as one argument is NaN, and compare with
 * TFIG or TCHECK(x < tol), which fail on NaN (every comparison with NaN is false).
 *
 * Results file. When DESHELL_RESULTS names a file (CMake sets build/results/<test>.tsv for every test),
 * each TFIG / tinfo appends a line
 *     fig <TAB> row <TAB> column <TAB> value <TAB> cmp <TAB> limit <TAB> ok
 * (cmp is one of < <= > >= == or empty for a figure that is reported, not checked); the file is
 * truncated when the test starts and closed by tdone(), which appends "#end <TAB> failures <TAB> N".
 * A results file without the #end line is a test that did not finish. docs/render_verification.py
 * renders docs/verification.md's tables from these files. */
#pragma once
#include <gsl/gsl_linalg.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

/* NaN-propagating maximum and minimum (fmax(x, NaN) = x would hide the NaN) */
static inline double tmax(double a, double b) { return (isnan(a) || isnan(b)) ? NAN : (a > b ? a : b); }
static inline double tmin(double a, double b) { return (isnan(a) || isnan(b)) ? NAN : (a < b ? a : b); }

/* number of entries of v[n] that are NaN or infinite */
static inline int tnonfinite(const double *v, long n)
{
  int bad = 0;
  for (long i = 0; i < n; i++)
    bad += !isfinite(v[i]);
  return bad;
}
/* every one of v[n] finite, or a failure naming the first bad entry */
#define TCHECK_FINITE(v, n, ...)                                                          \
  do {                                                                                    \
    const double *tcf_v_ = (v);                                                           \
    const long tcf_n_ = (long)(n);                                                        \
    for (long tcf_i_ = 0; tcf_i_ < tcf_n_; tcf_i_++)                                      \
      if (!isfinite(tcf_v_[tcf_i_])) {                                                    \
        t_failures++;                                                                     \
        fprintf(stderr, "FAIL %s:%d: entry %ld of %ld is %g: ", __FILE__, __LINE__,        \
                tcf_i_, tcf_n_, tcf_v_[tcf_i_]);                                          \
        fprintf(stderr, __VA_ARGS__);                                                     \
        fprintf(stderr, "\n");                                                            \
        break;                                                                            \
      }                                                                                   \
  } while (0)

/* ---- the results file ---- */
static FILE *t_results = NULL;
static int t_results_failed = 0; /* DESHELL_RESULTS set but not writable: a failure at tdone */

__attribute__((constructor)) static void t_results_open(void)
{
  const char *p = getenv("DESHELL_RESULTS");
  if (!p || !*p)
    return;
  t_results = fopen(p, "w");
  if (!t_results) {
    t_results_failed = 1;
    return;
  }
  const char *b = getenv("DESHELL_BUILD"), *slash = strrchr(p, '/');
  char name[256];
  snprintf(name, sizeof name, "%s", slash ? slash + 1 : p);
  char *dot = strrchr(name, '.');
  if (dot)
    *dot = 0;
  fprintf(t_results, "#test\t%s\n#build\t%s\n", name, b && *b ? b : "unknown");
}

/* a printf-formatted string in one of 16 rotating buffers (for TFIG rows built in a loop) */
static inline const char *tfmt(const char *fmt, ...)
{
  static char buf[16][192];
  static int next = 0;
  char *s = buf[next++ & 15];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(s, sizeof buf[0], fmt, ap);
  va_end(ap);
  return s;
}

static inline int t_compare(double v, const char *cmp, double lim)
{
  if (!strcmp(cmp, "<"))
    return v < lim;
  if (!strcmp(cmp, "<="))
    return v <= lim;
  if (!strcmp(cmp, ">"))
    return v > lim;
  if (!strcmp(cmp, ">="))
    return v >= lim;
  if (!strcmp(cmp, "=="))
    return v == lim;
  return 0; /* an unknown comparison is a failure */
}

static inline void t_record(const char *row, const char *col, double v, const char *cmp, double lim, int ok)
{
  if (!t_results)
    return;
  fprintf(t_results, "fig\t%s\t%s\t%.9e\t%s\t%.9e\t%d\n", row, col, v, cmp, lim, ok);
  fflush(t_results);
}

/* A measured figure with its check: value cmp limit must hold (NaN never does). Recorded in the
 * results file under (row, col); a failure prints both. Returns 1 if the check holds. */
static inline int tfig_(const char *file, int line, const char *row, const char *col, double v, const char *cmp,
                        double lim)
{
  const int ok = t_compare(v, cmp, lim);
  t_record(row, col, v, cmp, lim, ok);
  if (!ok) {
    t_failures++;
    fprintf(stderr, "FAIL %s:%d: %s: %s = %.6e, required %s %.6e\n", file, line, row, col, v, cmp, lim);
  }
  return ok;
}
#define TFIG(row, col, value, cmp, limit) tfig_(__FILE__, __LINE__, (row), (col), (value), (cmp), (limit))

/* A figure that is reported but not checked on its own (a reference value, an iteration count that
 * another check bounds): recorded with an empty comparison. A NaN here is still a failure. */
static inline void tinfo_(const char *file, int line, const char *row, const char *col, double v)
{
  t_record(row, col, v, "", 0.0, !isnan(v));
  if (isnan(v)) {
    t_failures++;
    fprintf(stderr, "FAIL %s:%d: %s: %s is NaN\n", file, line, row, col);
  }
}
#define tinfo(row, col, value) tinfo_(__FILE__, __LINE__, (row), (col), (value))

/* end of a test: prints and records the failure count; returns the exit status */
static inline int tdone(void)
{
  if (t_results_failed) {
    t_failures++;
    fprintf(stderr, "FAIL: cannot write the results file %s\n", getenv("DESHELL_RESULTS"));
  }
  if (t_results) {
    fprintf(t_results, "#end\tfailures\t%d\n", t_failures);
    if (fclose(t_results) != 0) {
      t_failures++;
      fprintf(stderr, "FAIL: error writing the results file %s\n", getenv("DESHELL_RESULTS"));
    }
    t_results = NULL;
  }
  printf("%d failures\n", t_failures);
  return t_failures ? 1 : 0;
}

/* Solve the dense n x n system A x = b (row-major A, overwritten) with partial pivoting.
 * Returns 0, or nonzero if singular or if the solution is not finite. */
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
  if (rc == 0 && tnonfinite(x, n))
    rc = -2;
  if (p)
    gsl_permutation_free(p);
  return rc;
}
