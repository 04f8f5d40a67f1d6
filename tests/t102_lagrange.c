/* tests/t102_lagrange.c: Lagrange P^k bases on the reference triangle (runtime/fe/fe.c), k = 1..DS_FE_MAXK.
 *
 * Checks (round-off tolerances: about 10 times the largest error measured over k, Release and
 * Debug+ASan builds):
 *   - reference geometry: vertices, edge tangents t_e = v_{e+1} - v_e, edge points;
 *   - node coordinates equal Gmsh's local node coordinates (gmshModelMeshGetElementProperties) in
 *     the same order, element types 2, 9, 21, 23 for k = 1..4 (measured 1.1e-16, tolerance 1e-15);
 *   - Kronecker property phi_i(x_j) = delta_ij (2.7e-15, 3e-14);
 *   - partition of unity at random points (40 in T, 10 in [-0.2, 1.2]^2): sum phi = 1, sum d1 = 0,
 *     sum d2 = 0, and exact reproduction of every monomial x^i y^j, i + j <= k, with first and second
 *     derivatives: sum_n p(x_n) phi_n = p; errors relative to the point's largest basis value or
 *     derivative (the roundoff scale; second derivatives reach ~1e3 at k = 6 outside T): 1.1e-15, 1e-14;
 *   - central differences (h = 1e-5; truncation h^2 |phi'''| / 6 <~ 1e-8 for k <= 6 with |phi'''| <=
 *     O(k^3 4^k), roundoff 1e-16/h ~ 1e-11): value -> d1 and d1 -> d2 relative to the largest
 *     derivative: 1.1e-8 (the truncation estimate), tolerance 1e-7;
 *   - the basis integrals sum to the area 1/2 (5.6e-16, 5e-15);
 *   - the tabulation equals pointwise evaluation bit for bit, copies points and weights;
 *   - bad input -> DS_ERR_INPUT, and an allocation-failure sweep over ds_fe_tab_create leaves no leak.
 */
#include "core/ctx.h"
#include "fe/fe.h"
#include "fe/quadrature.h"
#include "testutil.h"
#include <gmshc.h>

static double ipow(double x, int n)
{
  double r = 1.0;
  for (int i = 0; i < n; i++)
    r *= x;
  return r;
}

/* monomial x^i y^j and its derivatives: v, (dx, dy), (dxx, dxy, dyy) */
static void mono(int i, int j, const double x[2], double *v, double d1[2], double d2[3])
{
  double X = x[0], Y = x[1];
  *v = ipow(X, i) * ipow(Y, j);
  d1[0] = i ? i * ipow(X, i - 1) * ipow(Y, j) : 0.0;
  d1[1] = j ? j * ipow(X, i) * ipow(Y, j - 1) : 0.0;
  d2[0] = i > 1 ? i * (i - 1) * ipow(X, i - 2) * ipow(Y, j) : 0.0;
  d2[1] = (i && j) ? i * j * ipow(X, i - 1) * ipow(Y, j - 1) : 0.0;
  d2[2] = j > 1 ? j * (j - 1) * ipow(X, i) * ipow(Y, j - 2) : 0.0;
}

static void check_gmsh_order(int k, const double *xn, int nk)
{
  int ierr = 0;
  int type = gmshModelMeshGetElementType("Triangle", k, 0, &ierr);
  TCHECK(ierr == 0, "k=%d: gmshModelMeshGetElementType ierr %d", k, ierr);
  const int expect[5] = {0, 2, 9, 21, 23};
  if (k <= 4)
    TCHECK(type == expect[k], "k=%d: Gmsh type %d, expected %d", k, type, expect[k]);
  char *name = NULL;
  int dim = 0, order = 0, nn = 0, nprim = 0;
  double *lc = NULL;
  size_t nlc = 0;
  gmshModelMeshGetElementProperties(type, &name, &dim, &order, &nn, &lc, &nlc, &nprim, &ierr);
  TCHECK(ierr == 0 && nn == nk && order == k && dim == 2, "k=%d: Gmsh properties ierr %d nodes %d order %d", k,
         ierr, nn, order);
  if (ierr == 0 && nn == nk && nlc >= (size_t)(2 * nn)) {
    size_t stride = nlc / (size_t)nn;
    double dmax = 0.0;
    for (int i = 0; i < nk; i++)
      for (int c = 0; c < 2; c++) {
        double d = fabs(lc[(size_t)i * stride + (size_t)c] - xn[2 * i + c]);
        dmax = tmax(dmax, d);
      }
    TFIG(tfmt("k=%d", k), "nodes vs Gmsh", dmax, "<", 1e-15);
    printf("k=%d: Gmsh type %2d (%s), %2d nodes, max |x - x_gmsh| = %.1e\n", k, type, name ? name : "?", nn,
           dmax);
  }
  gmshFree(name);
  gmshFree(lc);
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx) != DS_OK)
    return 1;
  int ierr = 0;
  gmshInitialize(0, NULL, 0, &ierr);
  TCHECK(ierr == 0, "gmshInitialize ierr %d", ierr);
  gmshOptionSetNumber("General.Verbosity", 0, &ierr);

  /* reference geometry */
  {
    const double V[3][2] = {{0, 0}, {1, 0}, {0, 1}}, T[3][2] = {{1, 0}, {-1, 1}, {0, -1}};
    for (int e = 0; e < 3; e++) {
      double v[2], t[2], p[2], q[2];
      ds_fe_ref_vertex(e, v);
      ds_fe_ref_edge_tangent(e, t);
      ds_fe_ref_edge_point(e, 0.0, p);
      ds_fe_ref_edge_point(e, 1.0, q);
      TCHECK(v[0] == V[e][0] && v[1] == V[e][1], "vertex %d", e);
      TCHECK(t[0] == T[e][0] && t[1] == T[e][1], "tangent %d", e);
      TCHECK(p[0] == V[e][0] && p[1] == V[e][1] && q[0] == V[(e + 1) % 3][0] && q[1] == V[(e + 1) % 3][1],
             "edge %d end points", e);
    }
  }

  trng rng = {0x1234abcd5678ef01ULL};
  for (int k = 1; k <= DS_FE_MAXK; k++) {
    int nk = ds_fe_nk(k);
    TCHECK(nk == (k + 1) * (k + 2) / 2, "k=%d: nk %d", k, nk);
    double xn[2 * DS_FE_MAXNK];
    TCHECK(ds_fe_nodes(ctx, k, xn) == DS_OK, "k=%d: nodes", k);
    check_gmsh_order(k, xn, nk);

    /* Kronecker */
    double val[DS_FE_MAXNK], d1[2 * DS_FE_MAXNK], d2[3 * DS_FE_MAXNK];
    double kron = 0.0;
    for (int j = 0; j < nk; j++) {
      TCHECK(ds_fe_eval(ctx, k, xn + 2 * j, val, NULL, NULL) == DS_OK, "eval");
      for (int i = 0; i < nk; i++) {
        double d = fabs(val[i] - (i == j ? 1.0 : 0.0));
        kron = tmax(kron, d);
      }
    }
    TFIG(tfmt("k=%d", k), "Kronecker", kron, "<", 3e-14);

    /* partition of unity and polynomial reproduction at random points (in and around T) */
    double pu = 0.0, rep = 0.0, fd1 = 0.0, fd2 = 0.0;
    const int NPT = 50;
    double pts[2 * 50];
    for (int p = 0; p < NPT; p++) {
      double x[2];
      if (p < 40) { /* inside T */
        do {
          x[0] = trng_uniform(&rng);
          x[1] = trng_uniform(&rng);
        } while (x[0] + x[1] > 1.0);
      } else {
        x[0] = trng_range(&rng, -0.2, 1.2);
        x[1] = trng_range(&rng, -0.2, 1.2);
      }
      pts[2 * p] = x[0];
      pts[2 * p + 1] = x[1];
      TCHECK(ds_fe_eval(ctx, k, x, val, d1, d2) == DS_OK, "eval");
      /* roundoff scale at this point: the largest basis value or derivative (grows outside T) */
      double scale = 1.0;
      for (int i = 0; i < nk; i++)
        scale = tmax(scale, fabs(val[i]));
      for (int i = 0; i < 2 * nk; i++)
        scale = tmax(scale, fabs(d1[i]));
      for (int i = 0; i < 3 * nk; i++)
        scale = tmax(scale, fabs(d2[i]));
      double s0 = 0.0, s1[2] = {0, 0}, s2[3] = {0, 0, 0};
      for (int i = 0; i < nk; i++) {
        s0 += val[i];
        for (int a = 0; a < 2; a++)
          s1[a] += d1[2 * i + a];
        for (int c = 0; c < 3; c++)
          s2[c] += d2[3 * i + c];
      }
      double e = fabs(s0 - 1.0);
      for (int a = 0; a < 2; a++)
        e = tmax(e, fabs(s1[a]));
      for (int c = 0; c < 3; c++)
        e = tmax(e, fabs(s2[c]));
      e /= scale;
      pu = tmax(pu, e);
      for (int tot = 0; tot <= k; tot++)
        for (int i = 0; i <= tot; i++) {
          int j = tot - i;
          double pv, pd1[2], pd2[3], qv = 0.0, qd1[2] = {0, 0}, qd2[3] = {0, 0, 0};
          mono(i, j, x, &pv, pd1, pd2);
          for (int n = 0; n < nk; n++) {
            double cn, dd1[2], dd2[3];
            mono(i, j, xn + 2 * n, &cn, dd1, dd2);
            qv += cn * val[n];
            for (int a = 0; a < 2; a++)
              qd1[a] += cn * d1[2 * n + a];
            for (int c = 0; c < 3; c++)
              qd2[c] += cn * d2[3 * n + c];
          }
          double err = fabs(qv - pv);
          for (int a = 0; a < 2; a++)
            err = tmax(err, fabs(qd1[a] - pd1[a]));
          for (int c = 0; c < 3; c++)
            err = tmax(err, fabs(qd2[c] - pd2[c]));
          err /= scale;
          rep = tmax(rep, err);
        }
      /* central differences */
      const double h = 1e-5;
      double vp[DS_FE_MAXNK], vm[DS_FE_MAXNK], gp[2 * DS_FE_MAXNK], gm[2 * DS_FE_MAXNK];
      double scale1 = 1.0, scale2 = 1.0;
      for (int i = 0; i < 2 * nk; i++)
        scale1 = tmax(scale1, fabs(d1[i]));
      for (int i = 0; i < 3 * nk; i++)
        scale2 = tmax(scale2, fabs(d2[i]));
      for (int a = 0; a < 2; a++) {
        double xp[2] = {x[0], x[1]}, xm[2] = {x[0], x[1]};
        xp[a] += h;
        xm[a] -= h;
        ds_fe_eval(ctx, k, xp, vp, gp, NULL);
        ds_fe_eval(ctx, k, xm, vm, gm, NULL);
        for (int i = 0; i < nk; i++) {
          double e1 = fabs((vp[i] - vm[i]) / (2 * h) - d1[2 * i + a]) / scale1;
          fd1 = tmax(fd1, e1);
          /* d/dtheta_a of (d phi/d theta_b): a = 0: (d11, d12); a = 1: (d12, d22) */
          for (int b = 0; b < 2; b++) {
            double fd = (gp[2 * i + b] - gm[2 * i + b]) / (2 * h);
            double ex = d2[3 * i + a + b];
            double e2 = fabs(fd - ex) / scale2;
            fd2 = tmax(fd2, e2);
          }
        }
      }
    }
    TFIG(tfmt("k=%d", k), "partition of unity", pu, "<", 1e-14);
    TFIG(tfmt("k=%d", k), "polynomial reproduction", rep, "<", 1e-14);
    TFIG(tfmt("k=%d", k), "d1 vs central difference", fd1, "<", 1e-7);
    TFIG(tfmt("k=%d", k), "d2 vs central difference", fd2, "<", 1e-7);
    printf("k=%d: nk=%2d Kronecker %.1e, partition of unity %.1e, reproduction (val,d1,d2) %.1e (relative), "
           "FD d1 %.1e, FD d2 %.1e\n",
           k, nk, kron, pu, rep, fd1, fd2);

    /* tabulation = pointwise evaluation */
    double wts[50];
    for (int p = 0; p < NPT; p++)
      wts[p] = p + 0.5;
    ds_fe_tab *tab = NULL;
    int rc = ds_fe_tab_create(ctx, k, NPT, pts, wts, &tab);
    TCHECK(rc == DS_OK && tab, "k=%d: tab create rc %d", k, rc);
    if (tab) {
      int same = tab->k == k && tab->nk == nk && tab->npts == NPT && tab->w;
      for (int p = 0; p < NPT && same; p++) {
        ds_fe_eval(ctx, k, pts + 2 * p, val, d1, d2);
        same = same && tab->x[2 * p] == pts[2 * p] && tab->x[2 * p + 1] == pts[2 * p + 1] && tab->w[p] == wts[p];
        for (int i = 0; i < nk; i++) {
          same = same && tab->val[p * nk + i] == val[i];
          same = same && tab->d1[(p * nk + i) * 2] == d1[2 * i] && tab->d1[(p * nk + i) * 2 + 1] == d1[2 * i + 1];
          for (int c = 0; c < 3; c++)
            same = same && tab->d2[(p * nk + i) * 3 + c] == d2[3 * i + c];
        }
      }
      TCHECK(same, "k=%d: tabulation differs from pointwise evaluation", k);
      ds_fe_tab_destroy(&tab);
      TCHECK(tab == NULL, "destroy leaves NULL");
    }
    ds_quad q;
    TCHECK(ds_quad_triangle(ctx, 2 * k, &q) == DS_OK, "quad");
    rc = ds_fe_tab_create_quad(ctx, k, &q, &tab);
    TCHECK(rc == DS_OK && tab && tab->npts == q.n && tab->w && tab->w[q.n - 1] == q.w[q.n - 1], "k=%d: tab quad", k);
    /* integral of phi_i over T sums to the area */
    if (tab) {
      double area = 0.0;
      for (int p = 0; p < tab->npts; p++)
        for (int i = 0; i < nk; i++)
          area += tab->w[p] * tab->val[p * nk + i];
      TFIG(tfmt("k=%d", k), "sum of basis integrals - 1/2", fabs(area - 0.5), "<", 5e-15);
    }
    ds_fe_tab_destroy(&tab);
  }

  /* bad input */
  double x0[2] = {0.2, 0.3}, v[DS_FE_MAXNK];
  TCHECK(ds_fe_eval(ctx, 0, x0, v, NULL, NULL) == DS_ERR_INPUT, "k=0 accepted");
  ds_ctx_clear(ctx);
  TCHECK(ds_fe_eval(ctx, DS_FE_MAXK + 1, x0, v, NULL, NULL) == DS_ERR_INPUT, "k=max+1 accepted");
  ds_ctx_clear(ctx);
  TCHECK(ds_fe_nk(0) == -1 && ds_fe_nk(DS_FE_MAXK + 1) == -1, "nk range");
  ds_fe_tab *tab = (ds_fe_tab *)&tab; /* must be reset to NULL on failure */
  TCHECK(ds_fe_tab_create(ctx, 2, 0, x0, NULL, &tab) == DS_ERR_INPUT && tab == NULL, "npts=0 accepted");
  ds_ctx_clear(ctx);
  tab = NULL;
  ds_fe_tab_destroy(NULL);
  ds_fe_tab_destroy(&tab);

  /* allocation-failure sweep */
  long live0 = ds_ctx_alloc_live(ctx);
  int ok_seen = 0;
  for (long n = 1; n <= 4 && !ok_seen; n++) {
    ds_ctx_fail_alloc(ctx, n);
    int rc = ds_fe_tab_create(ctx, 3, 1, x0, NULL, &tab);
    ds_ctx_fail_alloc(ctx, 0);
    TCHECK(rc == DS_OK || (rc == DS_ERR_MEMORY && tab == NULL), "fail_alloc %ld: rc %d", n, rc);
    if (rc == DS_OK)
      ok_seen = 1;
    ds_fe_tab_destroy(&tab);
    ds_ctx_clear(ctx);
    TCHECK(ds_ctx_alloc_live(ctx) == live0, "fail_alloc %ld: %ld allocations leaked", n,
           ds_ctx_alloc_live(ctx) - live0);
  }
  TCHECK(ok_seen, "allocation sweep never succeeded");

  gmshFinalize(&ierr);
  ds_ctx_destroy(&ctx);
  return tdone();
}
