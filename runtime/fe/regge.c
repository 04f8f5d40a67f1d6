/* runtime/fe/regge.c: element-local Regge interpolation I_R (order k-1) on the reference triangle as
 * precomputed sample -> dof (L), sample -> coefficient (C = M^{-1} L) and sample -> target value (Pi)
 * matrices (see regge.h for the dofs, basis, sample layout and exactness).
 *
 * Setup workspace (freed before return): M [dim][dim], its LU and inverse [dim][dim], the sampled
 * basis values V [3 nsample][dim] (implicit), a permutation [dim]. The object itself is one struct and
 * one data block. Failure: an inaccurate dof matrix (zero pivot, cond_1 > 1e12, or |C V - I| > 1e-10)
 * is DS_ERR_INTERNAL, since M is exact by construction and only a bug can make it singular.
 *
 * The LU inversion runs on one OpenBLAS thread (when the BLAS is OpenBLAS; restored afterwards): GSL's
 * triangular inverse calls dtrmv, which OpenBLAS splits over its threads even for this 3..30 square
 * matrix, so the matrices depended on the core count, and the woken worker thread then spun for about
 * 0.1 s (OpenBLAS's idle timeout), as long as a whole small run, doubling its process CPU time.
 */
#include "fe/regge.h"
#include "fe/gauss.h"
#include "solve/sparse.h"
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_permutation.h>
#include <math.h>
#include <string.h>

#define REGGE_COND_MAX 1e12

int ds_regge_dim(int k)
{
  if (k < 1 || k > DS_FE_MAXK)
    return -1;
  return 3 * k * (k + 1) / 2;
}

/* P_q^{(a,0)}(t), q = 0..n, by the three-term recurrence: P[n+1]. */
static void jacobi_a0(int n, int a, double t, double *P)
{
  P[0] = 1.0;
  if (n >= 1)
    P[1] = 0.5 * ((double)a + (double)(a + 2) * t);
  for (int q = 2; q <= n; q++) {
    double s = (double)(2 * q + a);
    double a1 = 2.0 * q * (double)(q + a) * (s - 2.0);
    double a2 = (s - 1.0) * (double)(a * a);
    double a3 = (s - 2.0) * (s - 1.0) * s;
    double a4 = 2.0 * (double)(q + a - 1) * (double)(q - 1) * s;
    P[q] = ((a2 + a3 * t) * P[q - 1] - a4 * P[q - 2]) / a1;
  }
}

void ds_regge_dubiner(int deg, const double x[2], double *out)
{
  if (deg < 0)
    return;
  if (deg > DS_REGGE_MAXDEG)
    deg = DS_REGGE_MAXDEG;
  /* Q_p = (1-y)^p P_p((2x + y - 1)/(1 - y)) by the scaled Legendre recurrence (no division) */
  double Q[DS_REGGE_MAXDEG + 1], P[DS_REGGE_MAXDEG + 1];
  double z = 2.0 * x[0] + x[1] - 1.0, w = (1.0 - x[1]) * (1.0 - x[1]);
  Q[0] = 1.0;
  if (deg >= 1)
    Q[1] = z;
  for (int p = 1; p < deg; p++)
    Q[p + 1] = ((2.0 * p + 1.0) * z * Q[p] - (double)p * w * Q[p - 1]) / (p + 1.0);
  int m = 0;
  for (int tot = 0; tot <= deg; tot++)
    for (int p = tot; p >= 0; p--) {
      int q = tot - p;
      jacobi_a0(q, 2 * p + 1, 2.0 * x[1] - 1.0, P);
      out[m++] = sqrt((2.0 * p + 1.0) * (2.0 * tot + 2.0)) * Q[p] * P[q];
    }
}

/* The sample points and weights: n_edge Gauss points on each edge, then the interior rule's points. */
static int regge_samples(ds_ctx *ctx, ds_regge *R, const ds_quad *qi)
{
  double we[DS_QUAD_EDGE_MAXPTS];
  DS_CALL(ctx, ds_quad_edge(ctx, R->n_edge, R->s_edge, we));
  for (int e = 0; e < 3; e++)
    for (int q = 0; q < R->n_edge; q++) {
      int p = e * R->n_edge + q;
      ds_fe_ref_edge_point(e, R->s_edge[q], R->xs + 2 * p);
      R->ws[p] = we[q];
    }
  for (int q = 0; q < R->n_int; q++) {
    int p = 3 * R->n_edge + q;
    R->xs[2 * p] = qi->x[q][0];
    R->xs[2 * p + 1] = qi->x[q][1];
    R->ws[p] = qi->w[q];
  }
  return DS_OK;
}

/* L: the dofs from the samples (tangential-tangential edge moments against Legendre polynomials, interior
 * moments against the Dubiner basis of degree r - 1). */
static void regge_dof_rows(ds_regge *R)
{
  const int r = R->r, ns = R->nsample, ncol = 3 * ns, nmono_int = r * (r + 1) / 2;
  memset(R->L, 0, (size_t)R->dim * (size_t)ncol * sizeof(double));
  for (int e = 0; e < 3; e++) {
    double t[2], Pj[DS_QUAD_EDGE_MAXPTS];
    ds_fe_ref_edge_tangent(e, t);
    const double tau[3] = {t[0] * t[0], 2.0 * t[0] * t[1], t[1] * t[1]}; /* t^T eps t = tau . eps */
    for (int q = 0; q < R->n_edge; q++) {
      int p = e * R->n_edge + q;
      ds_legendre(r + 1, 2.0 * R->s_edge[q] - 1.0, Pj);
      for (int j = 0; j <= r; j++) {
        double *row = R->L + (size_t)(e * (r + 1) + j) * (size_t)ncol;
        for (int c = 0; c < 3; c++)
          row[3 * p + c] = R->ws[p] * Pj[j] * tau[c];
      }
    }
  }
  for (int q = 0; q < R->n_int; q++) {
    int p = 3 * R->n_edge + q;
    double mon[DS_FE_MAXNK];
    ds_regge_dubiner(r - 1, R->xs + 2 * p, mon);
    for (int m = 0; m < nmono_int; m++)
      for (int c = 0; c < 3; c++)
        R->L[(size_t)(3 * (r + 1) + 3 * m + c) * (size_t)ncol + (size_t)(3 * p + c)] = R->ws[p] * mon[m];
  }
}

/* Minv = (L V)^-1 with V[3p + c][3m + c'] = delta_cc' theta^m(x_p) (V: ns x nmono, given), its 1-norm
 * condition number in R->cond; LU and perm are workspace of dim^2 and dim. */
static int regge_invert(ds_ctx *ctx, ds_regge *R, const double *V, double *M, double *LU, double *Minv,
                        size_t *perm)
{
  const int dim = R->dim, nmono = R->nmono, ns = R->nsample, ncol = 3 * ns;
  const size_t d2 = (size_t)dim * (size_t)dim;
  for (int i = 0; i < dim; i++) {
    const double *row = R->L + (size_t)i * (size_t)ncol;
    for (int m = 0; m < nmono; m++)
      for (int c = 0; c < 3; c++) {
        double s = 0.0;
        for (int p = 0; p < ns; p++)
          s += row[3 * p + c] * V[(size_t)p * (size_t)nmono + (size_t)m];
        M[(size_t)i * (size_t)dim + (size_t)(3 * m + c)] = s;
      }
  }
  memcpy(LU, M, d2 * sizeof(double));
  gsl_matrix_view LUv = gsl_matrix_view_array(LU, (size_t)dim, (size_t)dim);
  gsl_matrix_view Miv = gsl_matrix_view_array(Minv, (size_t)dim, (size_t)dim);
  gsl_permutation P = {(size_t)dim, perm};
  int sgn;
  ds_blas_threads bt;
  ds_blas_threads_init(&bt);
  const int blas_old = ds_blas_threads_set(&bt, 1);
  int gsl_rc = gsl_linalg_LU_decomp(&LUv.matrix, &P, &sgn);
  ds_blas_threads_set(&bt, blas_old);
  DS_GSL(ctx, gsl_rc, "gsl_linalg_LU_decomp (Regge dof matrix)");
  double umax = 0.0, umin = INFINITY;
  for (int i = 0; i < dim; i++) {
    double u = fabs(LU[(size_t)i * (size_t)dim + (size_t)i]);
    umax = fmax(umax, u);
    umin = fmin(umin, u);
  }
  DS_CHECK(ctx, umin > 1e-14 * umax, DS_ERR_INTERNAL, "Regge interpolation (k = %d): dof matrix singular (pivot ratio %.3g)",
           R->k, umin / umax);
  ds_blas_threads_set(&bt, 1);
  gsl_rc = gsl_linalg_LU_invert(&LUv.matrix, &P, &Miv.matrix);
  ds_blas_threads_set(&bt, blas_old);
  DS_GSL(ctx, gsl_rc, "gsl_linalg_LU_invert (Regge dof matrix)");
  double n1 = 0.0, n1i = 0.0;
  for (int j = 0; j < dim; j++) {
    double s = 0.0, si = 0.0;
    for (int i = 0; i < dim; i++) {
      s += fabs(M[(size_t)i * (size_t)dim + (size_t)j]);
      si += fabs(Minv[(size_t)i * (size_t)dim + (size_t)j]);
    }
    n1 = fmax(n1, s);
    n1i = fmax(n1i, si);
  }
  R->cond = n1 * n1i;
  DS_CHECK(ctx, R->cond <= REGGE_COND_MAX, DS_ERR_INTERNAL,
           "Regge interpolation (k = %d): dof matrix ill-conditioned (cond_1 %.3g > %.0e)", R->k, R->cond, REGGE_COND_MAX);
  return DS_OK;
}

/* C = Minv L, and the self-check C V = I (I_R reproduces its own basis). */
static int regge_coefficients(ds_ctx *ctx, ds_regge *R, const double *Minv, const double *V)
{
  const int dim = R->dim, nmono = R->nmono, ns = R->nsample, ncol = 3 * ns;
  for (int i = 0; i < dim; i++) {
    double *crow = R->C + (size_t)i * (size_t)ncol;
    memset(crow, 0, (size_t)ncol * sizeof(double));
    for (int l = 0; l < dim; l++) {
      double a = Minv[(size_t)i * (size_t)dim + (size_t)l];
      const double *lrow = R->L + (size_t)l * (size_t)ncol;
      for (int j = 0; j < ncol; j++)
        crow[j] += a * lrow[j];
    }
  }
  double res = 0.0;
  for (int i = 0; i < dim; i++)
    for (int m = 0; m < nmono; m++)
      for (int c = 0; c < 3; c++) {
        double s = 0.0;
        const double *crow = R->C + (size_t)i * (size_t)ncol;
        for (int p = 0; p < ns; p++)
          s += crow[3 * p + c] * V[(size_t)p * (size_t)nmono + (size_t)m];
        res = fmax(res, fabs(s - (i == 3 * m + c ? 1.0 : 0.0)));
      }
  DS_CHECK(ctx, res < 1e-10, DS_ERR_INTERNAL, "Regge interpolation (k = %d): basis not reproduced (|C V - I| = %.3g)",
           R->k, res);
  return DS_OK;
}

int ds_regge_create(ds_ctx *ctx, int k, int eps_degree, const ds_quad *interior, ds_regge **Rout)
{
  DS_CHECK(ctx, Rout, DS_ERR_INPUT, "NULL Regge handle");
  *Rout = NULL;
  DS_CHECK(ctx, k >= 1 && k <= DS_FE_MAXK, DS_ERR_INPUT, "Regge interpolation: k = %d outside 1..%d", k,
           DS_FE_MAXK);
  int r = k - 1;
  if (eps_degree < 0)
    eps_degree = 2 * r;
  DS_CHECK(ctx, eps_degree >= r, DS_ERR_INPUT,
           "Regge interpolation (k = %d): eps_degree = %d, must be >= k - 1 = %d", k, eps_degree, r);
  int n_edge = ds_quad_edge_npts(eps_degree + r);
  DS_CHECK(ctx, n_edge <= DS_QUAD_EDGE_MAXPTS, DS_ERR_INPUT,
           "Regge interpolation (k = %d): eps_degree = %d needs %d edge points, max %d", k, eps_degree, n_edge,
           DS_QUAD_EDGE_MAXPTS);
  int exact = 2 * n_edge - 1 - r; /* edge exactness in eps degree */
  ds_quad qi;
  int n_int = 0;
  if (r >= 1) {
    if (interior) {
      DS_CHECK(ctx, interior->n >= 1 && interior->n <= DS_QUAD_MAXPTS, DS_ERR_INPUT,
               "Regge interpolation: interior rule with %d points", interior->n);
      DS_CHECK(ctx, interior->degree >= 2 * r - 1, DS_ERR_INPUT,
               "Regge interpolation (k = %d): interior rule of degree %d, need >= 2(k-1) - 1 = %d", k,
               interior->degree, 2 * r - 1);
      qi = *interior;
    } else {
      DS_CHECK(ctx, eps_degree + r - 1 <= DS_QUAD_MAXDEG, DS_ERR_INPUT,
               "Regge interpolation (k = %d): eps_degree = %d needs a triangle rule of degree %d, max %d", k,
               eps_degree, eps_degree + r - 1, DS_QUAD_MAXDEG);
      DS_CALL(ctx, ds_quad_triangle(ctx, eps_degree + r - 1, &qi));
    }
    n_int = qi.n;
    int ei = qi.degree - r + 1;
    if (ei < exact)
      exact = ei;
  }
  int nmono = (r + 1) * (r + 2) / 2, dim = 3 * nmono;
  int ns = 3 * n_edge + n_int, ncol = 3 * ns;

  /* object: struct + one block: xs (2 ns), ws (ns), s_edge (n_edge), L (dim ncol), C (dim ncol) */
  int rc = DS_OK;
  double *work = NULL;
  size_t *perm = NULL;
  ds_regge *R = ds_calloc(ctx, 1, sizeof *R);
  DS_CHECK_ALLOC(ctx, R);
  size_t nblock = 3 * (size_t)ns + (size_t)n_edge + 2 * (size_t)dim * (size_t)ncol;
  double *block = ds_malloc(ctx, nblock, sizeof(double));
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, block);
  R->ctx = ctx;
  R->k = k;
  R->r = r;
  R->dim = dim;
  R->nmono = nmono;
  R->eps_degree = exact;
  R->n_edge = n_edge;
  R->n_int = n_int;
  R->nsample = ns;
  R->xs = block;
  R->ws = R->xs + 2 * (size_t)ns;
  R->s_edge = R->ws + ns;
  R->L = R->s_edge + n_edge;
  R->C = R->L + (size_t)dim * (size_t)ncol;

  DS_CALL_GOTO(ctx, rc, fail, regge_samples(ctx, R, &qi));
  regge_dof_rows(R);

  /* workspace M, LU, Minv (dim^2 each), V (ns x nmono) */
  size_t d2 = (size_t)dim * (size_t)dim;
  work = ds_malloc(ctx, 3 * d2 + (size_t)ns * (size_t)nmono, sizeof(double));
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, work);
  perm = ds_malloc(ctx, (size_t)dim, sizeof(size_t));
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, perm);
  double *M = work, *LU = M + d2, *Minv = LU + d2, *V = Minv + d2;
  for (int p = 0; p < ns; p++)
    ds_regge_dubiner(r, R->xs + 2 * p, V + (size_t)p * (size_t)nmono);
  DS_CALL_GOTO(ctx, rc, fail, regge_invert(ctx, R, V, M, LU, Minv, perm));
  DS_CALL_GOTO(ctx, rc, fail, regge_coefficients(ctx, R, Minv, V));

  ds_free(ctx, perm);
  ds_free(ctx, work);
  *Rout = R;
  return DS_OK;

fail:
  ds_free(ctx, perm);
  ds_free(ctx, work);
  if (R) {
    ds_free(ctx, R->xs);
    ds_free(ctx, R);
  }
  return rc;
}

void ds_regge_destroy(ds_regge **R)
{
  if (!R || !*R)
    return;
  ds_regge *g = *R;
  ds_free(g->ctx, g->xs);
  ds_free(g->ctx, g);
  *R = NULL;
}

int ds_regge_operator(ds_ctx *ctx, const ds_regge *R, int ntarget, const double *xt, double *Pi)
{
  DS_CHECK(ctx, R && xt && Pi, DS_ERR_INPUT, "Regge operator: NULL argument");
  DS_CHECK(ctx, ntarget >= 1, DS_ERR_INPUT, "Regge operator: %d target points", ntarget);
  size_t ncol = 3 * (size_t)R->nsample;
  for (int t = 0; t < ntarget; t++) {
    double mon[DS_FE_MAXNK];
    ds_regge_dubiner(R->r, xt + 2 * t, mon);
    for (int c = 0; c < 3; c++) {
      double *row = Pi + (size_t)(3 * t + c) * ncol;
      memset(row, 0, ncol * sizeof(double));
      for (int m = 0; m < R->nmono; m++) {
        const double *crow = R->C + (size_t)(3 * m + c) * ncol;
        for (size_t j = 0; j < ncol; j++)
          row[j] += mon[m] * crow[j];
      }
    }
  }
  return DS_OK;
}

static void matvec(int nrow, size_t ncol, const double *A, const double *x, double *y)
{
  for (int i = 0; i < nrow; i++) {
    const double *a = A + (size_t)i * ncol;
    double s = 0.0;
    for (size_t j = 0; j < ncol; j++)
      s += a[j] * x[j];
    y[i] = s;
  }
}

void ds_regge_dofs(const ds_regge *R, const double *s, double *dofs)
{
  matvec(R->dim, 3 * (size_t)R->nsample, R->L, s, dofs);
}

void ds_regge_coeffs(const ds_regge *R, const double *s, double *coef)
{
  matvec(R->dim, 3 * (size_t)R->nsample, R->C, s, coef);
}

void ds_regge_eval(const ds_regge *R, const double *coef, const double x[2], double eps[3])
{
  double mon[DS_FE_MAXNK];
  ds_regge_dubiner(R->r, x, mon);
  eps[0] = eps[1] = eps[2] = 0.0;
  for (int m = 0; m < R->nmono; m++)
    for (int c = 0; c < 3; c++)
      eps[c] += coef[3 * m + c] * mon[m];
}
