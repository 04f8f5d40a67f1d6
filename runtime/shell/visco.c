/* runtime/shell/visco.c: the viscous branches at a batch of points: Newton on the generated incremental potential
 * for the internal variables, condensation into the host density (see visco.h).
 *
 * Per branch, the branch kernel's geo rows are the host kernel's (the same names, checked at creation) followed
 * by (ws, cv, y_n, y_s, h_n), its inputs the host's first nx inputs followed by y. All points of a batch iterate
 * together, but a point is frozen once its Newton increment is at round-off (|dy| <= 1e-13 |y_n|, or no longer
 * shrinking below 1e-9 |y_n|): its outputs are taken from that evaluation, so a point's result does not depend on
 * the other points of its batch.
 */
#include "shell/visco.h"
#include "kernels/kernels.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define MAXNY 5
#define MAXIT 30

typedef struct vbranch {
  const dsk_kernel *k;
  double prm[DS_VISCO_MAXPRM];
  int nh0;          /* host geo rows at the start of the branch kernel's geo */
  int iq, iq_solid; /* row of Q11 (or Gi11) in the host geo for the natural state; -1: solid (identity) */
} vbranch;

struct ds_visco {
  ds_ctx *ctx;
  const dsk_kernel *host;
  int nb, ny, nx, scheme, cap, nhist;
  vbranch b[DS_VISCO_MAXBRANCH];
  double *geo, *in, *out;   /* branch kernel batch (largest branch) */
  double *y, *dyp;          /* [ny][cap] current iterate, [cap] last increment norm */
  int *done;                /* [cap] */
};

int ds_visco_nhist(const ds_visco *v) { return v->nhist; }
int ds_visco_nbranch(const ds_visco *v) { return v->nb; }

void ds_visco_destroy(ds_visco **vp)
{
  if (!vp || !*vp)
    return;
  ds_visco *v = *vp;
  ds_free(v->ctx, v->geo);
  ds_free(v->ctx, v->in);
  ds_free(v->ctx, v->out);
  ds_free(v->ctx, v->y);
  ds_free(v->ctx, v->dyp);
  ds_free(v->ctx, v->done);
  ds_free(v->ctx, v);
  *vp = NULL;
}

int ds_visco_create(ds_ctx *ctx, const dsk_kernel *host, int nbranch, const ds_visco_branch *br, int scheme, int cap,
                    ds_visco **out)
{
  *out = NULL;
  DS_CHECK(ctx, nbranch >= 1 && nbranch <= DS_VISCO_MAXBRANCH, DS_ERR_INPUT, "viscous branches: %d (must be 1..%d)",
           nbranch, DS_VISCO_MAXBRANCH);
  DS_CHECK(ctx, scheme == DS_VISCO_EULER || scheme == DS_VISCO_TRAPEZOID, DS_ERR_INPUT, "viscous scheme %d", scheme);
  DS_CHECK(ctx, cap >= 1, DS_ERR_INPUT, "viscous branches: batch capacity %d", cap);
  /* the variant of the host: shell_<law>_<field>_<rest> -> shell_<rest>; solid_* -> solid */
  char variant[96];
  int nx;
  if (host->kind == DSK_KIND_SOLID) {
    snprintf(variant, sizeof variant, "solid");
    nx = 9;
  } else if (host->kind == DSK_KIND_SHELL) {
    const char *r = strchr(host->name + 6, '_'); /* after "shell_<law>" */
    r = r ? strchr(r + 1, '_') : NULL;           /* after "_<field>" */
    DS_CHECK(ctx, r != NULL, DS_ERR_INTERNAL, "kernel name %s", host->name);
    snprintf(variant, sizeof variant, "shell%s", r);
    nx = 8;
  } else
    return DS_ERROR(ctx, DS_ERR_INPUT, "viscous branches are available for the 3D-stretch shell (model.shell = hhj "
                    "with a hyperelastic law) and the 3D solid, not with kernel %s", host->name);
  ds_visco *v = ds_calloc(ctx, 1, sizeof *v);
  DS_CHECK_ALLOC(ctx, v);
  v->ctx = ctx;
  v->host = host;
  v->nb = nbranch;
  v->nx = nx;
  v->ny = host->kind == DSK_KIND_SOLID ? 5 : 3;
  v->scheme = scheme;
  v->cap = cap;
  v->nhist = nbranch * 2 * v->ny;
  int rc = DS_OK, mgeo = 0, min = 0, mout = 0;
  for (int b = 0; b < nbranch; b++) {
    char name[128];
    snprintf(name, sizeof name, "visco_%s_%s", br[b].law ? br[b].law : "?", variant);
    const dsk_kernel *k = ds_kernel_find(name);
    DS_CHECK_GOTO(ctx, rc, fail, k != NULL, DS_ERR_INPUT,
                  "viscous branch %d: no kernel %s (branch laws: neohooke, mooneyrivlin; see derive/visco.py)", b + 1,
                  name);
    DS_CHECK_GOTO(ctx, rc, fail, br[b].nprm == k->nprm && k->nprm <= DS_VISCO_MAXPRM, DS_ERR_INPUT,
                  "viscous branch %d (%s): %d constants given, the kernel takes %d (the law's, then tau)", b + 1,
                  br[b].law, br[b].nprm, k->nprm);
    for (int i = 0; i < k->nprm; i++)
      DS_CHECK_GOTO(ctx, rc, fail, isfinite(br[b].prm[i]) && (i < k->nprm - 1 || br[b].prm[i] > 0), DS_ERR_INPUT,
                    "viscous branch %d (%s): constant %s = %g (tau must be > 0)", b + 1, br[b].law, k->prm_names[i],
                    br[b].prm[i]);
    vbranch *vb = &v->b[b];
    vb->k = k;
    memcpy(vb->prm, br[b].prm, sizeof(double) * (size_t)k->nprm);
    vb->nh0 = k->ngeo - 2 - 3 * v->ny;
    /* shell: the host's geo rows first; solid: none (its host geo, a prescribed field, is not the branch's) */
    DS_CHECK_GOTO(ctx, rc, fail, vb->nh0 == (host->kind == DSK_KIND_SOLID ? 0 : host->ngeo) && k->nin == nx + v->ny,
                  DS_ERR_INTERNAL,
                  "branch kernel %s does not match the host kernel %s (%d/%d geo, %d inputs)", name, host->name,
                  vb->nh0, host->ngeo, k->nin);
    vb->iq = -1;
    for (int i = 0; i < vb->nh0; i++) {
      DS_CHECK_GOTO(ctx, rc, fail, !strcmp(k->geo_names[i], host->geo_names[i]), DS_ERR_INTERNAL,
                    "branch kernel %s: geo %d is %s, the host's %s", name, i, k->geo_names[i], host->geo_names[i]);
      if (!strcmp(k->geo_names[i], "Q11") || (vb->iq < 0 && !strcmp(k->geo_names[i], "Gi11")))
        vb->iq = i;
    }
    for (int i = 0; i < nx; i++)
      DS_CHECK_GOTO(ctx, rc, fail, !strcmp(k->in_names[i], host->in_names[i]), DS_ERR_INTERNAL,
                    "branch kernel %s: input %d is %s, the host's %s", name, i, k->in_names[i], host->in_names[i]);
    DS_CHECK_GOTO(ctx, rc, fail, host->kind == DSK_KIND_SOLID || vb->iq >= 0, DS_ERR_INTERNAL,
                  "branch kernel %s: no Q or G^-1 in the geo", name);
    mgeo = k->ngeo > mgeo ? k->ngeo : mgeo;
    min = k->nin > min ? k->nin : min;
    mout = k->nout > mout ? k->nout : mout;
  }
  v->geo = ds_malloc(ctx, (size_t)mgeo * cap, sizeof(double));
  v->in = ds_malloc(ctx, (size_t)min * cap, sizeof(double));
  v->out = ds_malloc(ctx, (size_t)mout * cap, sizeof(double));
  v->y = ds_malloc(ctx, (size_t)v->ny * cap, sizeof(double));
  v->dyp = ds_malloc(ctx, (size_t)cap, sizeof(double));
  v->done = ds_malloc(ctx, (size_t)cap, sizeof(int));
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, v->geo && v->in && v->out && v->y && v->dyp && v->done);
  *out = v;
  return DS_OK;
fail:
  ds_visco_destroy(&v);
  return rc;
}

/* Solve the n x n system A z = r in place (Gaussian elimination, partial pivoting; A destroyed). Returns 0, or
 * 1 if singular. */
static int small_solve(int n, double *A, double *r)
{
  for (int c = 0; c < n; c++) {
    int p = c;
    for (int i = c + 1; i < n; i++)
      if (fabs(A[i * n + c]) > fabs(A[p * n + c]))
        p = i;
    if (!(fabs(A[p * n + c]) > 0))
      return 1;
    if (p != c) {
      for (int j = 0; j < n; j++) {
        double t = A[c * n + j];
        A[c * n + j] = A[p * n + j];
        A[p * n + j] = t;
      }
      double t = r[c];
      r[c] = r[p];
      r[p] = t;
    }
    for (int i = c + 1; i < n; i++) {
      const double f = A[i * n + c] / A[c * n + c];
      for (int j = c; j < n; j++)
        A[i * n + j] -= f * A[c * n + j];
      r[i] -= f * r[c];
    }
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = r[i];
    for (int j = i + 1; j < n; j++)
      s -= A[i * n + j] * r[j];
    r[i] = s / A[i * n + i];
  }
  return 0;
}

/* Branch kernel geo rows of the history part for the batch: (ws, cv, y_n, y_s, h_n); ys NULL: y_s = y_n; hn:
 * use h_n of the history, else 0. */
static void fill_history(ds_visco *v, const vbranch *vb, int b, int np, const ds_visco_step *st, const int *hidx,
                         double ws, double cv, const double *ys, int hn)
{
  const int ny = v->ny, g0 = vb->nh0;
  double *G = v->geo;
  for (int p = 0; p < np; p++) {
    const double *h = st->hist + (size_t)(hidx ? hidx[p] : p) * v->nhist + (size_t)b * 2 * ny;
    G[(size_t)g0 * np + p] = ws;
    G[(size_t)(g0 + 1) * np + p] = cv;
    for (int i = 0; i < ny; i++) {
      G[(size_t)(g0 + 2 + i) * np + p] = h[i];
      G[(size_t)(g0 + 2 + ny + i) * np + p] = ys ? ys[(size_t)i * np + p] : h[i];
      G[(size_t)(g0 + 2 + 2 * ny + i) * np + p] = hn ? h[ny + i] : 0.0;
    }
  }
}

/* the y-gradient R[ny] and y-Hessian J[ny][ny] of point p from the branch kernel outputs */
static void rj(const ds_visco *v, const dsk_kernel *k, int np, int p, double *R, double *J)
{
  const int nx = v->nx, ny = v->ny, n = k->nin;
  for (int i = 0; i < ny; i++) {
    R[i] = v->out[(size_t)(1 + nx + i) * np + p];
    for (int j = 0; j < ny; j++)
      J[i * ny + j] = v->out[(size_t)(1 + n + dsk_sym_index(n, nx + i, nx + j)) * np + p];
  }
}

/* add point p's condensed outputs (value, Pi_x, Pi_xx - Pi_xy J^-1 Pi_yx) into the host outputs */
static int add_condensed(const ds_visco *v, const dsk_kernel *k, int np, int p, int want, int condense, double *hout)
{
  const dsk_kernel *h = v->host;
  const int nx = v->nx, ny = v->ny, n = k->nin, nh = h->nin;
  const double *o = v->out;
  hout[p] += o[p];
  if (want < 1)
    return 0;
  for (int i = 0; i < nx; i++)
    hout[(size_t)(1 + i) * np + p] += o[(size_t)(1 + i) * np + p];
  if (want < 2)
    return 0;
  double Z[MAXNY * 16]; /* J^-1 Pi_yx [ny][nx] */
  if (condense) {
    double J[MAXNY * MAXNY], R[MAXNY];
    for (int c = 0; c < nx; c++) {
      rj(v, k, np, p, R, J);
      double col[MAXNY];
      for (int i = 0; i < ny; i++)
        col[i] = o[(size_t)(1 + n + dsk_sym_index(n, nx + i, c)) * np + p];
      if (small_solve(ny, J, col))
        return 1;
      for (int i = 0; i < ny; i++)
        Z[i * nx + c] = col[i];
    }
  }
  for (int i = 0; i < nx; i++)
    for (int j = i; j < nx; j++) {
      double s = o[(size_t)(1 + n + dsk_sym_index(n, i, j)) * np + p];
      if (condense)
        for (int a = 0; a < ny; a++)
          s -= o[(size_t)(1 + n + dsk_sym_index(n, i, nx + a)) * np + p] * Z[a * nx + j];
      hout[(size_t)(1 + nh + dsk_sym_index(nh, i, j)) * np + p] += s;
    }
  return 0;
}

int ds_visco_eval(ds_visco *v, int np, const double *geo, const double *in, const ds_visco_step *st,
                  const int *hidx, int want, double *out)
{
  if (np > v->cap)
    return DS_ERROR(v->ctx, DS_ERR_INTERNAL, "viscous branches: batch of %d points, capacity %d", np, v->cap);
  const int ny = v->ny, nx = v->nx;
  for (int b = 0; b < v->nb; b++) {
    const vbranch *vb = &v->b[b];
    const dsk_kernel *k = vb->k;
    if (st->init) {
      for (int p = 0; p < np; p++) {
        double *h = st->hist + (size_t)(hidx ? hidx[p] : p) * v->nhist + (size_t)b * 2 * ny;
        for (int i = 0; i < 2 * ny; i++)
          h[i] = 0.0;
        if (vb->iq < 0) { /* solid: c = identity in (c11, c12, c13, c22, c23) */
          h[0] = h[3] = 1.0;
        } else
          for (int i = 0; i < 3; i++)
            h[i] = geo[(size_t)(vb->iq + i) * np + p];
      }
      continue;
    }
    /* the host part of the batch: geo rows and the first nx inputs */
    memcpy(v->geo, geo, sizeof(double) * (size_t)vb->nh0 * np);
    memcpy(v->in, in, sizeof(double) * (size_t)nx * np);
    double *Y = v->in + (size_t)nx * np;
    const int frozen = !(st->dt > 0);
    const int trap = v->scheme == DS_VISCO_TRAPEZOID;
    for (int p = 0; p < np; p++) {
      const double *h = st->hist + (size_t)(hidx ? hidx[p] : p) * v->nhist + (size_t)b * 2 * ny;
      for (int i = 0; i < ny; i++)
        Y[(size_t)i * np + p] = h[i];
      v->done[p] = 0;
      v->dyp[p] = INFINITY;
    }
    if (frozen) {
      /* y = y_n: Pi = Psi_b, no condensation */
      fill_history(v, vb, b, np, st, hidx, 1.0, 0.0, NULL, 0);
      if (k->fn(vb->prm, np, v->geo, v->in, v->out))
        return DS_DOMAIN;
      for (int p = 0; p < np; p++)
        if (add_condensed(v, k, np, p, want, 0, out))
          return DS_DOMAIN;
    } else {
      double *ys = NULL;
      if (trap) {
        /* the metric's frozen point: y_s = y_n - dt/2 M(y_n)^-1 h_n, the stationary point of the quadratic
         * Pi with ws = 0, cv = 2/dt (one Newton step from y_n, where its gradient is h_n) */
        fill_history(v, vb, b, np, st, hidx, 0.0, 2.0 / st->dt, NULL, 1);
        if (k->fn(vb->prm, np, v->geo, v->in, v->out))
          return DS_DOMAIN;
        ys = v->y;
        for (int p = 0; p < np; p++) {
          double R[MAXNY], J[MAXNY * MAXNY];
          rj(v, k, np, p, R, J);
          if (small_solve(ny, J, R))
            return DS_DOMAIN;
          for (int i = 0; i < ny; i++)
            ys[(size_t)i * np + p] = Y[(size_t)i * np + p] - R[i];
        }
      }
      fill_history(v, vb, b, np, st, hidx, 1.0, (trap ? 2.0 : 1.0) / st->dt, ys, trap);
      int left = np;
      for (int it = 0; it < MAXIT && left > 0; it++) {
        if (k->fn(vb->prm, np, v->geo, v->in, v->out))
          return DS_DOMAIN;
        for (int p = 0; p < np; p++) {
          if (v->done[p])
            continue;
          double R[MAXNY], J[MAXNY * MAXNY], sc = 0.0, dn = 0.0;
          rj(v, k, np, p, R, J);
          if (small_solve(ny, J, R))
            return DS_DOMAIN;
          for (int i = 0; i < ny; i++) {
            sc = fmax(sc, fabs(v->geo[(size_t)(vb->nh0 + 2 + i) * np + p]));
            dn = fmax(dn, fabs(R[i]));
          }
          if (!isfinite(dn))
            return DS_DOMAIN;
          if (dn <= 1e-13 * sc || (dn <= 1e-9 * sc && dn > 0.25 * v->dyp[p])) {
            v->done[p] = 1;
            left--;
            if (add_condensed(v, k, np, p, want, 1, out))
              return DS_DOMAIN;
            continue;
          }
          v->dyp[p] = dn;
          for (int i = 0; i < ny; i++)
            Y[(size_t)i * np + p] -= R[i];
        }
      }
      if (left > 0)
        return DS_DOMAIN;
    }
    if (st->commit) {
      /* the new committed state: y and the branch force dPsi_b/dy there (Pi with cv = 0, no h_n) */
      fill_history(v, vb, b, np, st, hidx, 1.0, 0.0, NULL, 0);
      if (k->fn(vb->prm, np, v->geo, v->in, v->out))
        return DS_DOMAIN;
      for (int p = 0; p < np; p++) {
        double *h = st->hist + (size_t)(hidx ? hidx[p] : p) * v->nhist + (size_t)b * 2 * ny;
        for (int i = 0; i < ny; i++) {
          h[i] = Y[(size_t)i * np + p];
          h[ny + i] = v->out[(size_t)(1 + nx + i) * np + p];
        }
      }
    }
  }
  return DS_OK;
}
