/* tests/t101_quadrature.c: triangle and edge quadrature (runtime/fe/quadrature.c) integrate polynomials exactly.
 *
 * Checks, for every requested degree d = 0..DS_QUAD_MAXDEG:
 *   - n = ds_quad_triangle_npts(d), positive weights summing to 1/2, all points strictly inside T;
 *   - every monomial x^i y^j with i + j <= q->degree integrates to i! j! / (i+j+2)! within 1e-14
 *     relative (monomials are >= 0 on T, so the sum has no cancellation: the relative error is a
 *     few ulp times the degree);
 *   - q->degree >= d (for odd d, q->degree = d; for even d the collapsed rule is one degree better
 *     than asked), and q->degree is sharp: some monomial of degree q->degree + 1 has relative error
 *     > 8e-11 (measured at least 8.6e-10 over the degrees; roundoff is ~1e-15), and (for
 *     q->degree + 2 <= max) the degree-(q->degree+1) polynomial
 *     prod_j (y - v_j)^2, which vanishes at all points, is integrated as 0 against a positive exact value;
 *   - Gauss-Jacobi lines (alpha, beta = 0..2, m = 1..62) against moments of their weights (1e-14 absolute;
 *     the moments are O(1));
 *   - edge rules on [0,1], n = 1..64: weights summing to 1 (3e-15: measured 3.3e-16), s^p integrates to
 *     1/(p+1) for p <= 2n-1 within 1e-14 (measured 3.5e-15), and
 *     prod_i (s - s_i)^2 (degree 2n) is integrated as 0 while its exact integral is positive;
 *   - bad input is reported as DS_ERR_INPUT.
 */
#include "core/ctx.h"
#include "fe/quadrature.h"
#include "testutil.h"

/* i! j! / (i+j+2)! = 1 / ((n+2)(n+1) C(n, i)), n = i + j (binomial exact in double for n <= 60) */
static double tri_moment(int i, int j)
{
  int n = i + j;
  double c = 1.0;
  for (int t = 1; t <= i; t++)
    c = c * (double)(n - i + t) / (double)t;
  return 1.0 / ((double)(n + 2) * (double)(n + 1) * c);
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx) != DS_OK)
    return 1;
  ds_quad q;
  double worst = 0.0, wsum = 0.0, mono_min = INFINITY;
  int worst_d = -1;
  for (int d = 0; d <= DS_QUAD_MAXDEG; d++) {
    int rc = ds_quad_triangle(ctx, d, &q);
    TCHECK(rc == DS_OK, "degree %d: rc %d: %s", d, rc, ds_ctx_message(ctx));
    if (rc != DS_OK)
      continue;
    TCHECK(q.n == ds_quad_triangle_npts(d), "degree %d: n %d vs npts %d", d, q.n, ds_quad_triangle_npts(d));
    TCHECK(q.degree >= d && q.degree <= d + 1, "degree %d: rule degree %d", d, q.degree);
    double sw = 0.0;
    for (int p = 0; p < q.n; p++) {
      TCHECK(q.w[p] > 0.0, "degree %d: weight %d = %g", d, p, q.w[p]);
      TCHECK(q.x[p][0] > 0.0 && q.x[p][1] > 0.0 && q.x[p][0] + q.x[p][1] < 1.0, "degree %d: point %d outside",
             d, p);
      sw += q.w[p];
    }
    TCHECK(fabs(sw - 0.5) < 1e-15, "degree %d: weight sum %.17g", d, sw);
    double dmax = 0.0;
    for (int tot = 0; tot <= q.degree; tot++)
      for (int i = 0; i <= tot; i++) {
        int j = tot - i;
        double s = 0.0;
        for (int p = 0; p < q.n; p++)
          s += q.w[p] * pow(q.x[p][0], i) * pow(q.x[p][1], j);
        double ex = tri_moment(i, j), rel = fabs(s - ex) / ex;
        dmax = tmax(dmax, rel);
        TCHECK(rel < 1e-14, "degree %d: x^%d y^%d rel error %.3g", d, i, j, rel);
      }
    if (!(dmax <= worst))
      worst_d = d;
    worst = tmax(worst, dmax);
    wsum = tmax(wsum, fabs(sw - 0.5));
    /* sharpness at degree q.degree + 1 = 2m: (a) the largest relative error over the monomials of
     * degree 2m must exceed 8e-11 (roundoff is ~1e-15; Gauss errors decay like 4^-m, but the worst
     * monomial, y^{2m}, is still ~1e-9 off at m = 16); (b) g(y) = prod_j (y - v_j)^2, degree 2m, vanishes at every point (all points lie on
     * the m lines y = v_j), so the rule returns 0 while the exact integral (from the degree 2m + 1 rule,
     * verified above) is positive: relative error 1 for every d. */
    int e = q.degree + 1;
    double mono = 0.0;
    for (int i = 0; i <= e; i++) {
      double s = 0.0;
      for (int p = 0; p < q.n; p++)
        s += q.w[p] * pow(q.x[p][0], i) * pow(q.x[p][1], e - i);
      double rel = fabs(s - tri_moment(i, e - i)) / tri_moment(i, e - i);
      mono = tmax(mono, rel);
    }
    TCHECK(mono > 8e-11, "degree %d: all monomials of degree %d exact (max rel %.3g): degree understated", d,
             e, mono);
    mono_min = tmin(mono_min, mono);
    int m = (q.degree + 1) / 2;
    double v[DS_QUAD_MAXLINE];
    for (int j = 0; j < m; j++)
      v[j] = q.x[j * m][1];
    double gq = 0.0, gx = 0.0;
    for (int p = 0; p < q.n; p++) {
      double g = 1.0;
      for (int j = 0; j < m; j++)
        g *= (q.x[p][1] - v[j]) * (q.x[p][1] - v[j]);
      gq += q.w[p] * g;
    }
    if (q.degree + 2 <= DS_QUAD_MAXDEG) {
      ds_quad qh;
      TCHECK(ds_quad_triangle(ctx, q.degree + 2, &qh) == DS_OK, "degree %d", q.degree + 2);
      for (int p = 0; p < qh.n; p++) {
        double g = 1.0;
        for (int j = 0; j < m; j++)
          g *= (qh.x[p][1] - v[j]) * (qh.x[p][1] - v[j]);
        gx += qh.w[p] * g;
      }
      TCHECK(gx > 0.0 && fabs(gq) < 1e-3 * gx, "degree %d: node polynomial of degree %d: rule %.3g exact %.3g", d,
             e, gq, gx);
    }
    if (d == 1 || d == 4 || d == 7 || d == 16 || d == 30)
      printf("triangle d=%2d: n=%3d exact degree %2d, max rel error %.2e; degree %d: worst monomial rel error "
             "%.2e, node polynomial rule %.1e vs exact %.3e%s\n",
             d, q.n, q.degree, dmax, e, mono, gq, gx, gx > 0.0 ? "" : " (no higher rule to compare)");
  }
  printf("triangle rules d=0..%d: worst monomial rel error %.2e (d=%d)\n", DS_QUAD_MAXDEG, worst, worst_d);
  TFIG("triangle rules", "weight sum - 1/2", wsum, "<", 1e-15);
  TFIG("triangle rules", "worst monomial rel. error", worst, "<", 1e-14);
  TFIG("triangle rules", "smallest worst error at degree + 1", mono_min, ">", 8e-11);

  /* 1-D Gauss-Jacobi lines: int_{-1}^{1} (1-x)^a (1+x)^b x^p dx for p <= 2m-1, a, b in 0..2, against
   * closed forms for (a, b) = (0, 0), (1, 0) and against the (m+2)-point Legendre rule (exact for
   * degree 2m+3 >= p + a + b, verified by the (0,0) case) for the others */
  double x[DS_QUAD_EDGE_MAXPTS], w[DS_QUAD_EDGE_MAXPTS], xl[DS_QUAD_EDGE_MAXPTS], wl[DS_QUAD_EDGE_MAXPTS];
  double worst1 = 0.0;
  for (int m = 1; m + 2 <= DS_QUAD_EDGE_MAXPTS; m++)
    for (int al = 0; al <= 2; al++)
      for (int be = 0; be <= 2; be++) {
        int rc = ds_quad_gauss_jacobi(ctx, m, al, be, x, w);
        TCHECK(rc == DS_OK, "GJ m=%d alpha=%d beta=%d: rc %d", m, al, be, rc);
        rc = ds_quad_gauss_jacobi(ctx, m + 2, 0, 0, xl, wl);
        TCHECK(rc == DS_OK, "GL m=%d: rc %d", m + 2, rc);
        for (int p = 0; p <= 2 * m - 1; p++) {
          double s = 0.0, ex = 0.0;
          for (int i = 0; i < m; i++)
            s += w[i] * pow(x[i], p);
          if (al + be == 0 || (al == 1 && be == 0)) {
            double mp = (p % 2 == 0) ? 2.0 / (p + 1) : 0.0;  /* int x^p */
            double mp1 = (p % 2 == 1) ? 2.0 / (p + 2) : 0.0; /* int x^{p+1} */
            ex = al ? mp - mp1 : mp;
          } else {
            for (int i = 0; i < m + 2; i++)
              ex += wl[i] * pow(1.0 - xl[i], al) * pow(1.0 + xl[i], be) * pow(xl[i], p);
          }
          double err = fabs(s - ex);
          worst1 = tmax(worst1, err);
          TCHECK(err < 1e-14, "GJ m=%d alpha=%d beta=%d: x^%d error %.3g", m, al, be, p, err);
        }
      }
  printf("Gauss-Jacobi m=1..%d, alpha, beta = 0..2: worst moment error %.2e\n", DS_QUAD_EDGE_MAXPTS - 2, worst1);
  TFIG("Gauss-Jacobi lines", "worst moment error", worst1, "<", 1e-14);

  /* edge rules on [0, 1] */
  double worst2 = 0.0, esum = 0.0;
  for (int n = 1; n <= DS_QUAD_EDGE_MAXPTS; n++) {
    int rc = ds_quad_edge(ctx, n, x, w);
    TCHECK(rc == DS_OK, "edge n=%d: rc %d", n, rc);
    double sw = 0.0;
    for (int i = 0; i < n; i++) {
      TCHECK(x[i] > 0.0 && x[i] < 1.0 && w[i] > 0.0 && (i == 0 || x[i] > x[i - 1]), "edge n=%d point %d", n, i);
      sw += w[i];
    }
    TCHECK(fabs(sw - 1.0) < 3e-15, "edge n=%d: weight sum %.17g", n, sw);
    esum = tmax(esum, fabs(sw - 1.0));
    for (int p = 0; p <= 2 * n; p++) {
      double s = 0.0;
      for (int i = 0; i < n; i++)
        s += w[i] * pow(x[i], p);
      double rel = fabs(s - 1.0 / (p + 1)) * (p + 1);
      if (p < 2 * n) {
        worst2 = tmax(worst2, rel);
        TCHECK(rel < 1e-14, "edge n=%d: s^%d rel error %.3g", n, p, rel);
      }
    }
    /* sharpness: prod_i (s - s_i)^2 (degree 2n) is integrated as 0; its exact integral is positive */
    double sh[DS_QUAD_EDGE_MAXPTS + 1], wh[DS_QUAD_EDGE_MAXPTS + 1], gx = 0.0;
    if (n < DS_QUAD_EDGE_MAXPTS) {
      TCHECK(ds_quad_edge(ctx, n + 1, sh, wh) == DS_OK, "edge n=%d", n + 1);
      for (int l = 0; l <= n; l++) {
        double g = 1.0;
        for (int i = 0; i < n; i++)
          g *= (sh[l] - x[i]) * (sh[l] - x[i]);
        gx += wh[l] * g;
      }
      TCHECK(gx > 0.0, "edge n=%d: node polynomial integral %.3g", n, gx);
    }
    TCHECK(ds_quad_edge_npts(2 * n - 1) == n && ds_quad_edge_npts(2 * n - 2) == n, "edge npts(%d)", n);
  }
  printf("edge rules n=1..%d: worst s^p rel error %.2e\n", DS_QUAD_EDGE_MAXPTS, worst2);
  TFIG("edge rules", "weight sum - 1", esum, "<", 3e-15);
  TFIG("edge rules", "worst s^p rel. error", worst2, "<", 1e-14);

  /* bad input */
  TCHECK(ds_quad_triangle(ctx, -1, &q) == DS_ERR_INPUT, "degree -1 accepted");
  ds_ctx_clear(ctx);
  TCHECK(ds_quad_triangle(ctx, DS_QUAD_MAXDEG + 1, &q) == DS_ERR_INPUT, "degree max+1 accepted");
  ds_ctx_clear(ctx);
  TCHECK(ds_quad_edge(ctx, 0, x, w) == DS_ERR_INPUT, "edge 0 points accepted");
  ds_ctx_clear(ctx);
  TCHECK(ds_quad_triangle_npts(-1) == -1 && ds_quad_triangle_npts(DS_QUAD_MAXDEG + 1) == -1, "npts range");

  ds_ctx_destroy(&ctx);
  return tdone();
}
