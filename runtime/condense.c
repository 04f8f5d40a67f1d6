/* runtime/condense.c: static condensation of element-local unknowns with LAPACK's pivoted LDL^T. */
#include "condense.h"
#include <math.h>
#include <string.h>

/* LAPACK / BLAS (Fortran interface) */
extern void dsytrf_(const char *uplo, const int *n, double *a, const int *lda, int *ipiv, double *work,
                    const int *lwork, int *info);
extern void dsytrs2_(const char *uplo, const int *n, const int *nrhs, double *a, const int *lda, const int *ipiv,
                     double *b, const int *ldb, double *work, int *info);
extern void dgemm_(const char *ta, const char *tb, const int *m, const int *n, const int *k, const double *alpha,
                   const double *a, const int *lda, const double *b, const int *ldb, const double *beta, double *c,
                   const int *ldc);

struct ds_condense {
  ds_ctx *ctx;
  int nU, nY, lwork;
  int *ipiv;
  double *work, *B, *rhs, *d, *KUYs;
};

int ds_condense_create(ds_ctx *ctx, int nU, int nY, ds_condense **out)
{
  *out = NULL;
  DS_CHECK(ctx, nU >= 0 && nY >= 0, DS_ERR_INTERNAL, "bad condensation sizes %d, %d", nU, nY);
  ds_condense *c = ds_calloc(ctx, 1, sizeof *c);
  if (!c)
    return DS_ERR_MEMORY;
  c->ctx = ctx;
  c->nU = nU;
  c->nY = nY;
  c->lwork = 64 * (nY > 0 ? nY : 1);
  c->ipiv = ds_malloc(ctx, (size_t)(nY > 0 ? nY : 1), sizeof(int));
  c->work = ds_malloc(ctx, (size_t)c->lwork, sizeof(double));
  c->B = ds_malloc(ctx, (size_t)(nY > 0 ? nY : 1) * (size_t)(nU + 2), sizeof(double)); /* [KYU z zV] */
  c->rhs = ds_malloc(ctx, (size_t)2 * (nY > 0 ? nY : 1), sizeof(double));
  c->d = ds_malloc(ctx, (size_t)(nY > 0 ? nY : 1), sizeof(double));
  c->KUYs = ds_malloc(ctx, (size_t)(nY > 0 ? nY : 1) * (size_t)(nU > 0 ? nU : 1), sizeof(double));
  if (!c->ipiv || !c->work || !c->B || !c->rhs || !c->d || !c->KUYs) {
    ds_condense_destroy(&c);
    return DS_ERR_MEMORY;
  }
  *out = c;
  return DS_OK;
}

void ds_condense_destroy(ds_condense **cp)
{
  if (!cp || !*cp)
    return;
  ds_condense *c = *cp;
  ds_free(c->ctx, c->ipiv);
  ds_free(c->ctx, c->work);
  ds_free(c->ctx, c->B);
  ds_free(c->ctx, c->rhs);
  ds_free(c->ctx, c->d);
  ds_free(c->ctx, c->KUYs);
  ds_free(c->ctx, c);
  *cp = NULL;
}

int ds_condense_element(ds_condense *c, const double *KUU, const double *KUY, double *KYY, const double *rU,
                        const double *rY, const double *rVU, const double *rVY, double *S, double *rc, double *rcV,
                        double *Z, double *z, double *zV, int *neg)
{
  const int nU = c->nU, nY = c->nY;
  if (nY == 0) {
    memcpy(S, KUU, sizeof(double) * nU * nU);
    memcpy(rc, rU, sizeof(double) * nU);
    if (rVU && rcV)
      memcpy(rcV, rVU, sizeof(double) * nU);
    if (neg)
      *neg = 0;
    return DS_OK;
  }
  /* symmetric equilibration D KYY D, D = diag(1/sqrt(max_j |KYY_ij|)): the local unknowns span
   * many orders of magnitude (moments, curvatures, stretches, pressures, field coefficients), and
   * the pivoted LDL^T is far more accurate on the equilibrated block.
   *   KYY^-1 = D (D KYY D)^-1 D,  Z = D Z',  Z' = (D KYY D)^-1 (D KYU),  S = KUU - (KUY D) Z' */
  double *d = c->d;
  /* row maxima by columns (KYY is column-major; a compare, not fmax: the same for these non-NaN
   * maxima starting at 0, without a libm call per entry) */
  for (int i = 0; i < nY; i++)
    d[i] = 0.0;
  for (int j = 0; j < nY; j++) {
    const double *col = KYY + (size_t)j * nY;
    for (int i = 0; i < nY; i++) {
      const double v = fabs(col[i]);
      d[i] = v > d[i] ? v : d[i];
    }
  }
  for (int i = 0; i < nY; i++)
    d[i] = d[i] > 0 ? 1.0 / sqrt(d[i]) : 1.0;
  for (int j = 0; j < nY; j++)
    for (int i = 0; i < nY; i++)
      KYY[i + (size_t)j * nY] *= d[i] * d[j];
  int info = 0;
  dsytrf_("L", &nY, KYY, &nY, c->ipiv, c->work, &c->lwork, &info);
  if (info < 0)
    return ds_error(c->ctx, DS_ERR_INTERNAL, __FILE__, __LINE__, __func__, "dsytrf argument %d", -info);
  if (info > 0)
    return ds_error(c->ctx, DS_NOT_POSDEF, __FILE__, __LINE__, __func__,
                    "singular local block: zero pivot %d of %d in the element's local unknowns", info, nY);
  if (neg) {
    /* inertia from the block diagonal: 1x1 pivots (ipiv > 0) and 2x2 blocks (ipiv < 0); a congruence
     * (the scaling D) does not change it */
    int nn = 0;
    for (int i = 0; i < nY; i++) {
      if (c->ipiv[i] > 0) {
        if (KYY[i + (size_t)i * nY] < 0)
          nn++;
      } else {
        double a = KYY[i + (size_t)i * nY], b = KYY[i + 1 + (size_t)i * nY], dd = KYY[i + 1 + (size_t)(i + 1) * nY];
        double det = a * dd - b * b;
        if (det < 0)
          nn += 1;
        else if (a + dd < 0)
          nn += 2;
        i++;
      }
    }
    *neg = nn;
  }
  /* KUYs = KUY D (row-major nU x nY = column-major nY x nU = D KYU) */
  for (int i = 0; i < nU; i++)
    for (int j = 0; j < nY; j++)
      c->KUYs[(size_t)i * nY + j] = KUY[(size_t)i * nY + j] * d[j];
  /* all right-hand sides in one level-3 solve: B = [D KYU, D rY, D rVY] (column-major nY x (nU + 2)) */
  double *B = c->B, *zz = B + (size_t)nU * nY, *zzV = zz + nY;
  memcpy(B, c->KUYs, sizeof(double) * nU * nY);
  const int wantV = rVY && rcV;
  for (int j = 0; j < nY; j++) {
    zz[j] = d[j] * rY[j];
    zzV[j] = wantV ? d[j] * rVY[j] : 0.0;
  }
  int nrhs = nU + 1 + wantV;
  dsytrs2_("L", &nY, &nrhs, KYY, &nY, c->ipiv, B, &nY, c->work, &info);
  if (info != 0)
    return ds_error(c->ctx, DS_ERR_INTERNAL, __FILE__, __LINE__, __func__, "dsytrs2 info %d", info);
  /* S = KUU - (KUY D) Z' (column-major product, S symmetric) */
  memcpy(S, KUU, sizeof(double) * nU * nU);
  const double m1 = -1.0, p1 = 1.0;
  if (nU > 0)
    dgemm_("T", "N", &nU, &nU, &nY, &m1, c->KUYs, &nY, B, &nY, &p1, S, &nU);
  for (int i = 0; i < nU; i++)
    for (int j = i + 1; j < nU; j++) {
      double v = 0.5 * (S[i * nU + j] + S[j * nU + i]);
      S[i * nU + j] = S[j * nU + i] = v;
    }
  const int wantcV = rVU && rcV;
  for (int i = 0; i < nU; i++) {
    double s = rU[i];
    const double *Ki = c->KUYs + (size_t)i * nY;
    for (int j = 0; j < nY; j++)
      s -= Ki[j] * zz[j];
    rc[i] = s;
    if (wantcV) {
      double sv = rVU[i];
      for (int j = 0; j < nY; j++)
        sv -= Ki[j] * zzV[j];
      rcV[i] = sv;
    }
  }
  /* back to the unscaled recovery data: Z = D Z', z = D z', zV = D zV' */
  if (Z)
    for (int i = 0; i < nU; i++)
      for (int j = 0; j < nY; j++)
        Z[j + (size_t)i * nY] = B[j + (size_t)i * nY] * d[j];
  for (int j = 0; j < nY; j++) {
    if (z)
      z[j] = zz[j] * d[j];
    if (zV && wantV)
      zV[j] = zzV[j] * d[j];
  }
  return DS_OK;
}

void ds_condense_recover(int nU, int nY, const double *Z, const double *z, const double *zV, const double *dU,
                         double dlam, double *dY)
{
  for (int j = 0; j < nY; j++) {
    double s = z[j] + (zV ? dlam * zV[j] : 0.0);
    for (int i = 0; i < nU; i++)
      s += Z[j + (size_t)i * nY] * dU[i];
    dY[j] = -s;
  }
}

int ds_dense_spd_solve(int n, double *M, int nrhs, double *B)
{
  for (int j = 0; j < n; j++) {
    double d = M[j * n + j];
    for (int l = 0; l < j; l++)
      d -= M[j * n + l] * M[j * n + l];
    if (!(d > 0))
      return 1;
    d = sqrt(d);
    M[j * n + j] = d;
    for (int i = j + 1; i < n; i++) {
      double v = M[i * n + j];
      for (int l = 0; l < j; l++)
        v -= M[i * n + l] * M[j * n + l];
      M[i * n + j] = v / d;
    }
  }
  for (int r = 0; r < nrhs; r++) {
    double *b = B + (size_t)r * n;
    for (int i = 0; i < n; i++) {
      double v = b[i];
      for (int l = 0; l < i; l++)
        v -= M[i * n + l] * b[l];
      b[i] = v / M[i * n + i];
    }
    for (int i = n - 1; i >= 0; i--) {
      double v = b[i];
      for (int l = i + 1; l < n; l++)
        v -= M[l * n + i] * b[l];
      b[i] = v / M[i * n + i];
    }
  }
  return 0;
}
