/* tests/t301_element_fd.c: the whole HHJ element (interior + edges + local fields) against finite
 * differences of its Lagrangian: residual vs central differences of L, tangent vs differences of
 * the residual, d(residual)/dV vs differences in V.
 *
 * One curved element (a patch of a sphere of radius R, or flat), orders k = 1..4, membrane regge
 * and plain, edge measure weighted and plain, models: 3D-stretch shell with coupled field (K = 2,
 * K_E = 1), Kirchhoff-Love with uncoupled field, Koiter. Random displacement (rotations of tens of
 * degrees) and local fields; averaged edge normals tilted from the element's.
 * Also: the evaluation with the element's cached reference data (ds_elem_reference_data) gives the
 * same bits as without it.
 * Error measure as in t201: scaled variables (unit h_i = 6e-6 s_i), fourth-order central differences
 * with step 100 h_i of L (residual), of the residual (tangent, round-off floor subtracted) and of the
 * residual in V (rV); every output of every evaluation must be finite. Tolerances TOL_R, TOL_K, TOL_V:
 * about 10 times the worst errors measured over all orders and variants (Release and Debug+ASan:
 * 1.7e-10, 6.1e-10, 9.7e-12, all at k = 4 KL or k = 3 shell; the element sums O(100) kernel
 * evaluations, whose round-off adds up). The tangent is assembled symmetric: asymmetry exactly 0.
 */
#include "shell/element.h"
#include "fe/fe.h"
#include "testutil.h"
#include <string.h>

#define TOL_R 2e-9
#define TOL_K 6e-9
#define TOL_V 1e-10

typedef struct {
  const ds_elem_space *S;
  ds_thick *th;
  ds_elem_work *w;
  ds_elem_in in;
  int nU, nY;
} ctxe;

static int evalL(ctxe *c, const double *U, const double *Y, double V, double *L, double *rU, double *rY,
                 double *KUU, double *KUY, double *KYY, double *rVU, double *rVY)
{
  ds_elem_in in = c->in;
  in.U = U;
  in.Y = Y;
  in.V = V;
  ds_elem_out o = {0, rU, rY, KUU, KUY, KYY, rVU, rVY, NULL};
  int rc = ds_elem_eval(c->S, c->th, c->w, &in, &o);
  *L = o.L;
  if (rc == 0) { /* every output asked for is finite */
    TCHECK_FINITE(L, 1, "element L");
    if (rU) TCHECK_FINITE(rU, c->nU, "element rU");
    if (rY) TCHECK_FINITE(rY, c->nY, "element rY");
    if (KUU) TCHECK_FINITE(KUU, (long)c->nU * c->nU, "element KUU");
    if (KUY) TCHECK_FINITE(KUY, (long)c->nU * c->nY, "element KUY");
    if (KYY) TCHECK_FINITE(KYY, (long)c->nY * c->nY, "element KYY");
    if (rVU) TCHECK_FINITE(rVU, c->nU, "element rVU");
    if (rVY) TCHECK_FINITE(rVY, c->nY, "element rVY");
  }
  return rc;
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  trng r = {777};
  double worst = 0;
  const double mu = 1e5, eps = 4e-11, t = 1e-3;
  for (int k = 1; k <= 4; k++)
    for (int variant = 0; variant < 5; variant++) {
      int membrane = variant == 1 ? DS_MEMBRANE_PLAIN : DS_MEMBRANE_REGGE;
      int edge = variant == 2 ? DS_EDGE_PLAIN : DS_EDGE_WEIGHTED;
      int model = variant == 3 ? DS_MODEL_KL : variant == 4 ? DS_MODEL_KOITER : DS_MODEL_SHELL;
      double prm[4];
      ds_thick_opts o = {model, "neohooke", 2, 1, DS_EFIELD_COUPLED, DS_KIN_EXACT, 0, 0, 0, t, prm, 2, 0, NULL};
      prm[0] = mu;
      prm[1] = eps;
      if (model == DS_MODEL_KL)
        o.efield = DS_EFIELD_UNCOUPLED;
      if (model == DS_MODEL_KOITER) {
        o.efield = DS_EFIELD_NONE;
        o.nprm = 3;
        prm[0] = t;
        prm[1] = 1.2e6;
        prm[2] = 0.3;
      }
      ds_thick *th;
      if (ds_thick_create(ctx, &o, &th)) {
        TCHECK(0, "thick: %s", ds_ctx_message(ctx));
        return 1;
      }
      ds_elem_space *S;
      if (ds_elem_space_create(ctx, k, membrane, edge, 0, ds_thick_nunk(th) - 6, &S)) {
        TCHECK(0, "space k=%d: %s", k, ds_ctx_message(ctx));
        return 1;
      }
      ds_elem_work *w;
      if (ds_elem_work_create(ctx, S, &w))
        return 1;
      const int nk = ds_elem_nk(S), nU = ds_elem_nU(S), nY = ds_elem_nY(S), ng = ds_elem_ng(S), nd = ds_elem_nd(S);
      /* element: spherical patch of radius R around the pole */
      const double R = 0.02, h = 0.006;
      double X[64 * 3], th2[64 * 2];
      ds_fe_nodes(ctx, k, th2);
      for (int a = 0; a < nk; a++) {
        double px = h * (th2[2 * a] - 0.3 + 0.2 * th2[2 * a + 1]), py = h * (th2[2 * a + 1] - 0.3);
        double z = sqrt(R * R - px * px - py * py);
        X[3 * a] = px;
        X[3 * a + 1] = py;
        X[3 * a + 2] = z - R;
      }
      /* frozen normals: reference normals tilted, reference angles from the untilted ones */
      double nbar[3 * 16 * 3], nref[3 * 16 * 3], theta0[3 * 16];
      TCHECK(ds_elem_edge_normals(S, X, NULL, nref) == 0, "normals");
      for (int i = 0; i < 3 * ng; i++) {
        double v[3];
        for (int c = 0; c < 3; c++)
          v[c] = nref[3 * i + c] + 0.15 * trng_range(&r, -1, 1);
        double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        for (int c = 0; c < 3; c++)
          nbar[3 * i + c] = v[c] / l;
      }
      TCHECK(ds_elem_reference_angles(S, w, X, nref, theta0) == 0, "reference angles");
      double U[256], Y[512], sU[256], sY[512];
      /* displacement: a rotation about x by 0.3 rad plus random wiggles, 10 % stretch */
      for (int a = 0; a < nk; a++) {
        double x = X[3 * a], y = X[3 * a + 1], z = X[3 * a + 2] + R;
        double ca = cos(0.3), sa = sin(0.3);
        double yn = 1.1 * (ca * y - sa * z), zn = sa * y + ca * z;
        U[3 * a] = 0.05 * x + 1e-4 * trng_range(&r, -1, 1);
        U[3 * a + 1] = yn - y + 1e-4 * trng_range(&r, -1, 1);
        U[3 * a + 2] = zn - z + 1e-4 * trng_range(&r, -1, 1);
      }
      for (int i = 0; i < 3 * nk; i++)
        sU[i] = 1e-3;
      for (int i = 3 * nk; i < nU; i++) {
        U[i] = 0.05 * trng_range(&r, -1, 1);
        sU[i] = 0.05;
      }
      ds_elem_initial_Y(S, th, NULL, Y);
      for (int f = 0; f < nY / nd; f++)
        for (int j = 0; j < nd; j++) {
          int i = f * nd + j;
          /* covariant kappa in parametric coordinates: physical curvature change 10/m times a ~ h^2 */
          double sc = f < 3 ? 1e-3 : f < 6 ? 10.0 * h * h : (f < 8 ? 0.1 : f < 10 ? mu : 1e7);
          if (model != DS_MODEL_SHELL && f >= 6)
            sc = 1;
          Y[i] += sc * trng_range(&r, -0.3, 0.3) * (j == 0 ? 1.0 : 0.3);
          sY[i] = sc;
        }
      double blift[3 * 16];
      for (int i = 0; i < 3 * nd; i++)
        blift[i] = 2e-4 * trng_range(&r, -1, 1); /* lifted reference kinks ~ h^2 / R */
      ctxe c = {S, th, w, {X, U, Y, nbar, theta0, {1, -1, 1}, blift, 1.5e4, NULL, NULL, NULL}, nU, nY};
      const int n = nU + nY;
      double *K = calloc((size_t)n * n, sizeof(double)), *KUU = calloc((size_t)nU * nU, sizeof(double));
      double *KUY = calloc((size_t)nU * nY, sizeof(double)), *KYY = calloc((size_t)nY * nY, sizeof(double));
      double rU[256], rY[512], rVU[256], rVY[512], L;
      int rc = evalL(&c, U, Y, c.in.V, &L, rU, rY, KUU, KUY, KYY, rVU, rVY);
      TCHECK(rc == 0, "k=%d variant %d: eval failed %d", k, variant, rc);
      if (rc)
        continue;
      {
        /* the cached reference data (ds_elem_reference_data, as the model passes it) gives the
         * same bits as the evaluation that computes it */
        double *ref = malloc(sizeof(double) * (size_t)ds_elem_reference_size(S));
        double *K2 = malloc(sizeof(double) * (size_t)(nU * nU + nU * nY + nY * nY)), rU2[256], rY2[512], rVU2[256],
               rVY2[512], L2;
        TCHECK(ds_elem_reference_data(S, &c.in, ref) == 0, "k=%d variant %d: reference data", k, variant);
        ctxe c2 = c;
        c2.in.ref = ref;
        TCHECK(evalL(&c2, U, Y, c.in.V, &L2, rU2, rY2, K2, K2 + nU * nU, K2 + nU * nU + nU * nY, rVU2, rVY2) == 0,
               "k=%d variant %d: eval with reference data", k, variant);
        TCHECK(L2 == L && !memcmp(rU2, rU, sizeof(double) * nU) && !memcmp(rY2, rY, sizeof(double) * nY) &&
                   !memcmp(K2, KUU, sizeof(double) * nU * nU) && !memcmp(K2 + nU * nU, KUY, sizeof(double) * nU * nY) &&
                   !memcmp(K2 + nU * nU + nU * nY, KYY, sizeof(double) * nY * nY) &&
                   !memcmp(rVU2, rVU, sizeof(double) * nU) && !memcmp(rVY2, rVY, sizeof(double) * nY),
               "k=%d variant %d: the evaluation with cached reference data differs", k, variant);
        free(ref);
        free(K2);
      }
      /* assemble full K and r */
      double rr[768], hs[768];
      for (int i = 0; i < nU; i++) { rr[i] = rU[i]; hs[i] = 6e-6 * sU[i]; }
      for (int i = 0; i < nY; i++) { rr[nU + i] = rY[i]; hs[nU + i] = 6e-6 * sY[i]; }
      for (int i = 0; i < nU; i++)
        for (int j = 0; j < nU; j++) K[i * n + j] = KUU[i * nU + j];
      for (int i = 0; i < nU; i++)
        for (int j = 0; j < nY; j++) K[i * n + nU + j] = K[(nU + j) * n + i] = KUY[i * nY + j];
      for (int i = 0; i < nY; i++)
        for (int j = 0; j < nY; j++) K[(nU + i) * n + nU + j] = KYY[i * nY + j];
      /* symmetry */
      double asym = 0, kref = 0;
      for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
          kref = tmax(kref, fabs(K[i * n + j] * hs[i] * hs[j]));
          asym = tmax(asym, fabs((K[i * n + j] - K[j * n + i]) * hs[i] * hs[j]));
        }
      double rref = 0;
      for (int i = 0; i < n; i++) rref = tmax(rref, fabs(rr[i] * hs[i]));
      double er = 0, ek = 0, ev = 0;
      double Up[256], Yp[512], r2[4][768];
      for (int j = 0; j < n; j++) {
        memcpy(Up, U, sizeof(double) * nU);
        memcpy(Yp, Y, sizeof(double) * nY);
        double *xj = j < nU ? &Up[j] : &Yp[j - nU], x0 = *xj;
        int bad = 0;
        /* fourth-order differences of L (residual entry j) and of the residual (tangent column j) */
        double H = 100 * hs[j], xs[4] = {x0 + H, x0 - H, x0 + 2 * H, x0 - 2 * H}, Ls[4];
        for (int m = 0; m < 4; m++) {
          *xj = xs[m];
          bad |= evalL(&c, Up, Yp, c.in.V, &Ls[m], r2[m], r2[m] + nU, NULL, NULL, NULL, NULL, NULL);
        }
        *xj = x0;
        er = tmax(er, fabs(rr[j] * hs[j] - (8 * (Ls[0] - Ls[1]) - (Ls[2] - Ls[3])) / 12.0 * (hs[j] / H)) / rref);
        TCHECK(!bad, "k=%d variant %d: perturbed evaluation %d failed", k, variant, j);
        for (int i = 0; i < n; i++) {
          double fd = (8 * (r2[0][i] - r2[1][i]) - (r2[2][i] - r2[3][i])) / 12.0 * hs[i] * (hs[j] / H);
          double fl = 1e3 * 2.2e-16 * fabs(rr[i] * hs[i]) * (hs[j] / H);
          ek = tmax(ek, tmax(fabs(K[i * n + j] * hs[i] * hs[j] - fd) - fl, 0.0) / kref);
        }
      }
      if (model == DS_MODEL_SHELL) {
        double hv = 6e-4 * c.in.V, Vs[4] = {c.in.V + hv, c.in.V - hv, c.in.V + 2 * hv, c.in.V - 2 * hv};
        int bad = 0;
        for (int m = 0; m < 4; m++) {
          double Ld;
          bad |= evalL(&c, U, Y, Vs[m], &Ld, r2[m], r2[m] + nU, NULL, NULL, NULL, NULL, NULL);
        }
        TCHECK(!bad, "k=%d variant %d: evaluation at a perturbed voltage failed", k, variant);
        double vref = 0;
        for (int i = 0; i < n; i++)
          vref = tmax(vref, fabs((i < nU ? rVU[i] : rVY[i - nU]) * hs[i] * hv));
        for (int i = 0; i < n; i++) {
          double fd = (8 * (r2[0][i] - r2[1][i]) - (r2[2][i] - r2[3][i])) / 12.0 * hs[i];
          double an = (i < nU ? rVU[i] : rVY[i - nU]) * hs[i] * hv;
          ev = tmax(ev, fabs(an - fd) / vref);
        }
      }
      const char *names[] = {"shell regge weighted", "shell plain-membrane", "shell plain-edge", "KL", "Koiter"};
      printf("k=%d %-22s nU=%3d nY=%3d  err_r %.2e  err_K %.2e  err_rV %.2e  asym %.1e\n", k, names[variant], nU, nY,
             er, ek, ev, asym / kref);
      const char *row = tfmt("k=%d %s", k, names[variant]);
      TFIG(row, "err_r", er, "<", TOL_R);
      TFIG(row, "err_K", ek, "<", TOL_K);
      if (model == DS_MODEL_SHELL)
        TFIG(row, "err_rV", ev, "<", TOL_V);
      TFIG(row, "asymmetry", asym / kref, "==", 0);
      worst = tmax(worst, tmax(er, tmax(ek, ev)));
      free(K);
      free(KUU);
      free(KUY);
      free(KYY);
      ds_elem_work_destroy(&w);
      ds_elem_space_destroy(&S);
      ds_thick_destroy(&th);
    }
  printf("worst scaled error %.3e\n", worst);
  ds_ctx_destroy(&ctx);
  return tdone();
}
