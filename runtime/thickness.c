/* runtime/thickness.c: through-thickness integration of a generated pointwise shell kernel.
 *
 * FORMULATION §2-5. For each of the n_xi Gauss points xi_q = (t/2) eta_q the body metric
 * G(xi) = a - 2 xi b + xi^2 b a^-1 b (exact; truncated: a - 2 xi b), the volume factor
 * mu(xi) = 1 - 2 H xi + K_G xi^2 and the Legendre values are formed, the kernel is called once
 * on the batch of n_xi points, and the linear maps are chained back to the unknowns y.
 * Hessian chaining H = sum_q L_q^T f_xx,q L_q through the sparse rows of L_q: the leading rows
 * (E, kappa) are the identity at every point, so that block is the plain sum of f_xx; the thickness
 * rows (K or K_E entries each) go through T = f_xx L_R; only the upper triangle is accumulated.
 * Workspace (sized in ds_thick_create): geo[ngeo*nxi], in[nin*nxi], out[nout*nxi]; the chaining
 * uses fixed-size stack arrays (nin <= 16, nunk <= 6 + 3 DS_THICK_MAX_K), no allocation.
 */
#include "thickness.h"
#include "gauss.h"
#include "kernels.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define DS_THICK_MAX_UNK (6 + 3 * DS_THICK_MAX_K) /* E, kappa, lam_i, p_i, e_j */

struct ds_thick {
  ds_ctx *ctx;
  ds_thick_opts o;
  const dsk_kernel *k;
  int nunk;                          /* unknowns y */
  int nxi;
  double prm[DS_THICK_MAX_PRM];
  double eta[DS_THICK_MAX_NXI], weta[DS_THICK_MAX_NXI];
  double P[DS_THICK_MAX_NXI][DS_THICK_MAX_K + 1];   /* P_i(eta_q) */
  double I[DS_THICK_MAX_NXI][DS_THICK_MAX_K + 1];   /* int_0^eta P_i */
  double *geo, *in, *out;
  /* x0 and dx/dV per point; the linear maps L_q in sparse rows: row r of L_q has lnz[q][r]
   * entries (lcol, lval) */
  double *x0, *xV;
  int lnz[DS_THICK_MAX_NXI][16];
  int lcol[DS_THICK_MAX_NXI][16][DS_THICK_MAX_K];
  double lval[DS_THICK_MAX_NXI][16][DS_THICK_MAX_K];
  int hidx[16][16];                  /* packed upper Hessian index of (r, s), r <= s */
  int nid;                           /* rows r < nid of every L_q are e_r (E, kappa), the other rows
                                        map only to unknowns >= nid */
};

static const char *field_part(int efield) { return efield == DS_EFIELD_NONE ? "nofield" : "field"; }

int ds_thick_create(ds_ctx *ctx, const ds_thick_opts *o, ds_thick **out)
{
  *out = NULL;
  DS_CHECK(ctx, o->t > 0 && isfinite(o->t), DS_ERR_INPUT, "thickness t = %g: must be > 0", o->t);
  DS_CHECK(ctx, o->model >= DS_MODEL_SHELL && o->model <= DS_MODEL_KOITER, DS_ERR_INPUT,
           "unknown shell model %d", o->model);
  char name[128];
  int nxi = o->nxi;
  if (o->model == DS_MODEL_SHELL) {
    DS_CHECK(ctx, o->K >= 1 && o->K <= DS_THICK_MAX_K, DS_ERR_INPUT, "model.K = %d: must be in 1..%d",
             o->K, DS_THICK_MAX_K);
    if (o->efield == DS_EFIELD_COUPLED)
      DS_CHECK(ctx, o->KE >= 1 && o->KE <= DS_THICK_MAX_K, DS_ERR_INPUT,
               "model.KE = %d: must be in 1..%d", o->KE, DS_THICK_MAX_K);
    snprintf(name, sizeof name, "shell_%s_%s_%s%s%s", o->law, field_part(o->efield),
             o->kinematics == DS_KIN_TRUNCATED ? "truncated" : "exact", o->flat ? "_flat" : "",
             o->prestretch ? "_prestretch" : "");
    if (nxi == 0)
      nxi = o->K + 3;
  } else if (o->model == DS_MODEL_KL) {
    DS_CHECK(ctx, o->efield != DS_EFIELD_COUPLED, DS_ERR_INPUT,
             "the Kirchhoff-Love shell has no coupled field (use constant or uncoupled)");
    snprintf(name, sizeof name, "kl_%s_%s%s%s", o->law, field_part(o->efield), o->flat ? "_flat" : "",
             o->prestretch ? "_prestretch" : "");
    if (nxi == 0)
      nxi = 4;
  } else {
    DS_CHECK(ctx, o->efield == DS_EFIELD_NONE, DS_ERR_INPUT, "the Koiter law has no electric field");
    DS_CHECK(ctx, !o->prestretch, DS_ERR_INPUT, "the Koiter law has no pre-stretch");
    snprintf(name, sizeof name, "koiter_stvk");
    nxi = 1;
  }
  DS_CHECK(ctx, nxi >= 1 && nxi <= DS_THICK_MAX_NXI, DS_ERR_INPUT, "model.nxi = %d: must be in 1..%d",
           nxi, DS_THICK_MAX_NXI);
  const dsk_kernel *k = ds_kernel_find(name);
  DS_CHECK(ctx, k != NULL, DS_ERR_INPUT, "kernel variant '%s' was not generated (see derive/variants.py)",
           name);
  DS_CHECK(ctx, o->nprm == k->nprm && o->nprm <= DS_THICK_MAX_PRM, DS_ERR_INPUT,
           "kernel %s takes %d constants, %d given", name, k->nprm, o->nprm);

  ds_thick *th = ds_calloc(ctx, 1, sizeof *th);
  if (!th)
    return DS_ERR_MEMORY;
  th->ctx = ctx;
  th->o = *o;
  th->o.nxi = nxi;
  th->k = k;
  th->nxi = nxi;
  memcpy(th->prm, o->prm, sizeof(double) * (size_t)o->nprm);
  th->nunk = 6;
  if (o->model == DS_MODEL_SHELL)
    th->nunk += 2 * o->K + (o->efield == DS_EFIELD_COUPLED ? o->KE : 0);
  if (o->model == DS_MODEL_KOITER) {
    th->eta[0] = 0.0;
    th->weta[0] = 1.0;
  } else if (ds_gauss_legendre(nxi, th->eta, th->weta) != 0) {
    ds_thick_destroy(&th);
    return ds_error(ctx, DS_ERR_LIBRARY, __FILE__, __LINE__, __func__, "Gauss-Legendre rule n = %d", nxi);
  }
  int m = DS_THICK_MAX_K + 1;
  for (int q = 0; q < nxi; q++) {
    ds_legendre(m, th->eta[q], th->P[q]);
    ds_legendre_integrated(m, th->eta[q], th->I[q]);
  }
  th->geo = ds_calloc(ctx, (size_t)(k->ngeo > 0 ? k->ngeo : 1) * (size_t)nxi, sizeof(double));
  th->in = ds_calloc(ctx, (size_t)k->nin * (size_t)nxi, sizeof(double));
  th->out = ds_calloc(ctx, (size_t)k->nout * (size_t)nxi, sizeof(double));
  th->x0 = ds_calloc(ctx, (size_t)k->nin * (size_t)nxi, sizeof(double));
  th->xV = ds_calloc(ctx, (size_t)k->nin * (size_t)nxi, sizeof(double));
  if (!th->geo || !th->in || !th->out || !th->x0 || !th->xV) {
    ds_thick_destroy(&th);
    return DS_ERR_MEMORY;
  }
  /* the maps L_q, in sparse rows: row r of L_q has lnz[q][r] entries (lcol, lval), at most K */
  const int nin = k->nin;
  if (nin > 16) {
    ds_thick_destroy(&th);
    return ds_error(ctx, DS_ERR_INTERNAL, __FILE__, __LINE__, __func__, "kernel %s has %d inputs (> 16)", name, nin);
  }
  for (int r = 0; r < nin; r++)
    for (int s2 = r; s2 < nin; s2++)
      th->hidx[r][s2] = dsk_sym_index(nin, r, s2);
  for (int q = 0; q < nxi; q++) {
#define LADD(r, col, val)                                                                                          \
  do {                                                                                                             \
    th->lcol[q][r][th->lnz[q][r]] = (col);                                                                         \
    th->lval[q][r][th->lnz[q][r]++] = (val);                                                                       \
  } while (0)
    for (int r = 0; r < nin; r++)
      th->lnz[q][r] = 0;
    for (int c = 0; c < 6; c++)
      LADD(c, c, 1.0);
    if (o->model == DS_MODEL_SHELL) {
      const int K = o->K;
      for (int i = 0; i < K; i++) {
        LADD(6, 6 + i, 0.5 * o->t * th->I[q][i]); /* zeta = sum lam_i (t/2) I_i(eta) */
        LADD(7, 6 + i, th->P[q][i]);              /* lam */
        LADD(8, 6 + K + i, th->P[q][i]);          /* p */
      }
      if (o->efield == DS_EFIELD_COUPLED)
        for (int j = 1; j <= o->KE; j++)
          LADD(9, 6 + 2 * K + (j - 1), th->P[q][j]); /* E3 = V/t + sum e_j P_j */
    }
#undef LADD
  }
  /* leading identity rows (the same for every thickness point): their part of L^T f_xx L is the
   * plain sum of f_xx over the points */
  int nid = 0;
  for (int r = 0; r < nin && r < th->nunk; r++) {
    int ident = 1;
    for (int q = 0; q < nxi; q++)
      ident &= th->lnz[q][r] == 1 && th->lcol[q][r][0] == r && th->lval[q][r][0] == 1.0;
    if (!ident)
      break;
    nid = r + 1;
  }
  for (int q = 0; q < nxi; q++)
    for (int r = nid; r < nin; r++)
      for (int a = 0; a < th->lnz[q][r]; a++)
        if (th->lcol[q][r][a] < nid)
          nid = 0;
  th->nid = nid;
  *out = th;
  return DS_OK;
}

void ds_thick_destroy(ds_thick **th)
{
  if (!th || !*th)
    return;
  ds_ctx *ctx = (*th)->ctx;
  ds_free(ctx, (*th)->geo);
  ds_free(ctx, (*th)->in);
  ds_free(ctx, (*th)->out);
  ds_free(ctx, (*th)->x0);
  ds_free(ctx, (*th)->xV);
  ds_free(ctx, *th);
  *th = NULL;
}

int ds_thick_nunk(const ds_thick *th) { return th->nunk; }
const dsk_kernel *ds_thick_kernel(const ds_thick *th) { return th->k; }
int ds_thick_nxi(const ds_thick *th) { return th->nxi; }

void ds_thick_initial(const ds_thick *th, const double pre[4], double *y)
{
  for (int i = 0; i < th->nunk; i++)
    y[i] = 0.0;
  if (th->o.model == DS_MODEL_SHELL)
    y[6] = (pre && th->o.prestretch) ? 1.0 / pre[3] : 1.0;
}

/* inverse of the symmetric 2x2 (c11, c12, c22); returns the determinant */
static double inv2(const double c[3], double ci[3])
{
  double d = c[0] * c[2] - c[1] * c[1];
  ci[0] = c[2] / d;
  ci[1] = -c[1] / d;
  ci[2] = c[0] / d;
  return d;
}

int ds_thick_eval(ds_thick *th, const double a[3], const double b[3], const double pre[4], double V,
                  const double *y, double *w, double *g, double *H, double *gV)
{
  const dsk_kernel *k = th->k;
  const ds_thick_opts *o = &th->o;
  const int nxi = th->nxi, nin = k->nin, n = th->nunk, ngeo = k->ngeo;
  const double t = o->t;
  const double zb[3] = {0.0, 0.0, 0.0};
  const double *bb = o->flat ? zb : b;
  double ai[3];
  const double deta = inv2(a, ai);
  /* mean and Gauss curvature: H = a^ab b_ab / 2, K_G = det b / det a */
  const double Hm = 0.5 * (ai[0] * bb[0] + 2.0 * ai[1] * bb[1] + ai[2] * bb[2]);
  const double KG = (bb[0] * bb[2] - bb[1] * bb[1]) / deta;
  /* b a^-1 b (covariant) */
  double bab[3];
  {
    double m11 = ai[0] * bb[0] + ai[1] * bb[1], m12 = ai[0] * bb[1] + ai[1] * bb[2];
    double m21 = ai[1] * bb[0] + ai[2] * bb[1], m22 = ai[1] * bb[1] + ai[2] * bb[2];
    bab[0] = bb[0] * m11 + bb[1] * m21;
    bab[1] = bb[0] * m12 + bb[1] * m22;
    bab[2] = bb[1] * m12 + bb[2] * m22;
  }
  double invmu = 0.0; /* int_{-t/2}^{t/2} mu^-1 dxi, for the uncoupled field */
  if (o->efield == DS_EFIELD_UNCOUPLED) {
    /* mu is a quadratic, positive on the shell: 24 Gauss points are exact to round-off for
     * t |H| <= 1/2 (the singularity of 1/mu is then at least 4 half-thicknesses away) */
    double xg[24], wg[24];
    if (ds_gauss_legendre(24, xg, wg) != 0)
      return ds_error(th->ctx, DS_ERR_LIBRARY, __FILE__, __LINE__, __func__, "Gauss rule");
    for (int i = 0; i < 24; i++) {
      double xi = 0.5 * t * xg[i];
      invmu += 0.5 * t * wg[i] / (1.0 - 2.0 * Hm * xi + KG * xi * xi);
    }
  }
  double W[DS_THICK_MAX_NXI];
  for (int q = 0; q < nxi; q++) {
    const double xi = 0.5 * t * th->eta[q];
    double G[3], Gi[3];
    int c = 0;
    for (int i = 0; i < 3; i++) {
      G[i] = a[i] - 2.0 * xi * bb[i];
      if (o->kinematics == DS_KIN_EXACT && o->model == DS_MODEL_SHELL)
        G[i] += xi * xi * bab[i];
    }
    inv2(G, Gi);
    const double mu = 1.0 - 2.0 * Hm * xi + KG * xi * xi;
    W[q] = (o->model == DS_MODEL_KOITER) ? 1.0 : 0.5 * t * th->weta[q] * mu;
    double *gq = th->geo;
#define GEO(val) (gq[(c++) * nxi + q] = (val))
    GEO(a[0]);
    GEO(a[1]);
    GEO(a[2]);
    if (o->model != DS_MODEL_KOITER) {
      if (!o->flat) {
        GEO(b[0]);
        GEO(b[1]);
        GEO(b[2]);
      }
      GEO(Gi[0]);
      GEO(Gi[1]);
      GEO(Gi[2]);
      if (o->model == DS_MODEL_KL)
        GEO(xi);
      if (o->prestretch) {
        GEO(pre[0]);
        GEO(pre[1]);
        GEO(pre[2]);
        GEO(pre[3]);
      }
    }
#undef GEO
    if (c != ngeo)
      return ds_error(th->ctx, DS_ERR_INTERNAL, __FILE__, __LINE__, __func__,
                      "kernel %s expects %d geometric data, %d packed", k->name, ngeo, c);
    /* x_q = L_q y + x0_q */
    double *x0 = th->x0 + (size_t)q * nin, *xV = th->xV + (size_t)q * nin;
    for (int r = 0; r < nin; r++)
      x0[r] = xV[r] = 0.0;
    if (k->field) {
      double e3V; /* dE3/dV */
      switch (o->efield) {
      case DS_EFIELD_UNCOUPLED: e3V = 1.0 / (mu * invmu); break;
      case DS_EFIELD_UNCOUPLED_LINEAR: e3V = (1.0 + 2.0 * Hm * xi) / t; break;
      default: e3V = 1.0 / t; break;
      }
      xV[nin - 1] = e3V;
      x0[nin - 1] = V * e3V;
    }
    for (int r = 0; r < nin; r++) {
      double s = x0[r];
      for (int a = 0; a < th->lnz[q][r]; a++)
        s += th->lval[q][r][a] * y[th->lcol[q][r][a]];
      th->in[r * nxi + q] = s;
    }
  }
  int st = k->fn(th->prm, nxi, th->geo, th->in, th->out);
  if (st != 0)
    return DS_DOMAIN;
  double wsum = 0.0;
  for (int q = 0; q < nxi; q++)
    wsum += W[q] * th->out[q];
  *w = wsum;
  if (!g)
    return DS_OK;
  for (int j = 0; j < n; j++)
    g[j] = 0.0;
  if (H)
    for (int j = 0; j < n * n; j++)
      H[j] = 0.0;
  if (gV)
    for (int j = 0; j < n; j++)
      gV[j] = 0.0;
  double fxx[16 * 16], T[16 * DS_THICK_MAX_UNK];
  for (int q = 0; q < nxi; q++) {
    const double *xV = th->xV + (size_t)q * nin;
    for (int r = 0; r < nin; r++) {
      const double f = W[q] * th->out[(1 + r) * nxi + q];
      for (int a = 0; a < th->lnz[q][r]; a++)
        g[th->lcol[q][r][a]] += th->lval[q][r][a] * f;
    }
    if (!H && !gV)
      continue;
    const double *hq = th->out + (size_t)(1 + nin) * nxi + q;
    for (int r = 0; r < nin; r++)
      for (int s = r; s < nin; s++)
        fxx[r * nin + s] = fxx[s * nin + r] = W[q] * hq[(size_t)th->hidx[r][s] * nxi];
    if (H) {
      /* H += L^T (fxx L), upper triangle only (mirrored after the last point). With the identity
       * rows I = 0..nid-1 and the others R (mapping to unknowns >= nid):
       *   H_II += fxx_II,  T = fxx_{:,R} L_R [nin][n - nid],  H_{I,>=nid} += T_I,  H_{>=nid} += L_R^T T_R */
      const int nid = th->nid, nB = n - nid;
      for (int i = 0; i < nid; i++)
        for (int j = i; j < nid; j++)
          H[i * n + j] += fxx[i * nin + j];
      memset(T, 0, sizeof(double) * (size_t)nin * nB);
      for (int s = nid; s < nin; s++)
        for (int a = 0; a < th->lnz[q][s]; a++) {
          const int col = th->lcol[q][s][a] - nid;
          const double v = th->lval[q][s][a];
          for (int r = 0; r < nin; r++)
            T[r * nB + col] += fxx[r * nin + s] * v;
        }
      for (int i = 0; i < nid; i++)
        for (int j = 0; j < nB; j++)
          H[i * n + nid + j] += T[i * nB + j];
      for (int r = nid; r < nin; r++)
        for (int a = 0; a < th->lnz[q][r]; a++) {
          const double v = th->lval[q][r][a];
          const int i = th->lcol[q][r][a];
          double *Hrow = H + (size_t)i * n;
          const double *Tr = T + r * nB;
          for (int j = i; j < n; j++)
            Hrow[j] += v * Tr[j - nid];
        }
    }
    if (gV) {
      double hv[16] = {0};
      for (int m = 0; m < nin; m++)
        if (xV[m] != 0.0)
          for (int r = 0; r < nin; r++)
            hv[r] += fxx[r * nin + m] * xV[m];
      for (int r = 0; r < nin; r++)
        for (int a = 0; a < th->lnz[q][r]; a++)
          gV[th->lcol[q][r][a]] += th->lval[q][r][a] * hv[r];
    }
  }
  if (H)
    for (int i = 0; i < n; i++)
      for (int j = i + 1; j < n; j++)
        H[j * n + i] = H[i * n + j];
  return DS_OK;
}
