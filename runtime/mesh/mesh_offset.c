/* runtime/mesh/mesh_offset.c: the thickness offset of a midsurface mesh: unit normals at the nodes (exact
 * from the generator's surface, or averaged), and the check that the body X + xi n, |xi| <= t/2, does not
 * fold: the shifter mu(xi) = (X,1 + xi n,1) x (X,2 + xi n,2) . n / |X,1 x X,2|, a quadratic in xi (n
 * interpolated from the nodal normals), stays positive on [-t/2, t/2] at the nodes and 4 interior points
 * of every element. A sphere of radius R has mu = (1 + xi/R)^2 and a cylinder 1 + xi/R: both fail from
 * t = 2R on, where the inner face would pass through the centre or the axis.
 */
#include "mesh/mesh.h"

#include <math.h>
#include <string.h>

int ds_mesh_node_normals(ds_ctx *ctx, const ds_mesh *m, int exact, double (*n)[3])
{
  if (exact && m->manifold.name) {
    for (int a = 0; a < m->nnode; a++)
      ds_mesh_exact_normal(m, m->x[a], n[a]);
    return DS_OK;
  }
  double th[2 * DS_MESH_NLOC(DS_MESH_MAX_ORDER)];
  ds_mesh_ref_nodes(m->order, th);
  for (int a = 0; a < m->nnode; a++)
    n[a][0] = n[a][1] = n[a][2] = 0.0;
  for (int e = 0; e < m->nelem; e++) {
    const int *en = m->elem + (size_t)e * m->nloc;
    for (int a = 0; a < m->nloc; a++) {
      double X[3], d[6];
      ds_mesh_eval(m, e, th + 2 * a, X, d);
      const double v[3] = {d[1] * d[5] - d[2] * d[4], d[2] * d[3] - d[0] * d[5], d[0] * d[4] - d[1] * d[3]};
      const double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      for (int i = 0; i < 3; i++)
        n[en[a]][i] += v[i] / l;
    }
  }
  for (int a = 0; a < m->nnode; a++) {
    const double l = sqrt(n[a][0] * n[a][0] + n[a][1] * n[a][1] + n[a][2] * n[a][2]);
    DS_CHECK(ctx, l > 0, DS_ERR_INPUT, "%s: node %d has no normal (it is in no element, or its elements' normals "
             "cancel)", m->source, a);
    for (int i = 0; i < 3; i++)
      n[a][i] /= l;
  }
  return DS_OK;
}

/* The smallest shifter on [-h, h] of mu(xi) = 1 + b xi + c xi^2, and where it is. */
static double shifter_min(double b, double c, double h, double *at)
{
  double best = 1.0 - b * h + c * h * h, x = -h;
  const double up = 1.0 + b * h + c * h * h;
  if (up < best) {
    best = up;
    x = h;
  }
  if (c > 0) {
    const double xs = -b / (2.0 * c);
    if (xs > -h && xs < h && 1.0 - b * b / (4.0 * c) < best) {
      best = 1.0 - b * b / (4.0 * c);
      x = xs;
    }
  }
  *at = x;
  return best;
}

/* The zero of mu(xi) = 1 + b xi + c xi^2 nearest to xi = 0 (where the body folds), or the point of its
 * minimum when it has none. */
static double shifter_zero(double b, double c, double at_min)
{
  if (c == 0.0)
    return b != 0.0 ? -1.0 / b : at_min;
  const double disc = b * b - 4.0 * c;
  if (disc < 0)
    return at_min;
  const double q = -0.5 * (b + copysign(sqrt(disc), b)), r1 = q / c, r2 = q != 0.0 ? 1.0 / q : r1;
  return fabs(r1) < fabs(r2) ? r1 : r2;
}

int ds_mesh_check_offset(ds_ctx *ctx, const ds_mesh *m, double t, double *mu_min)
{
  DS_CHECK(ctx, m && isfinite(t) && t > 0, DS_ERR_INPUT, "thickness offset: t = %g must be > 0", t);
  double(*nrm)[3] = ds_malloc(ctx, (size_t)m->nnode, sizeof *nrm);
  DS_CHECK_ALLOC(ctx, nrm);
  int rc = ds_mesh_node_normals(ctx, m, 1, nrm);
  if (rc) {
    ds_free(ctx, nrm);
    return ds_ctx_trace(ctx, rc, __FILE__, __LINE__, __func__);
  }
  /* the normals as a mesh of their own (same elements): its map is the interpolated normal field */
  ds_mesh nm = *m;
  nm.x = nrm;
  double pts[DS_MESH_NLOC(DS_MESH_MAX_ORDER) + 4][2];
  int npt = ds_mesh_ref_nodes(m->order, &pts[0][0]);
  const double extra[4][2] = {{1.0 / 3, 1.0 / 3}, {1.0 / 6, 1.0 / 6}, {2.0 / 3, 1.0 / 6}, {1.0 / 6, 2.0 / 3}};
  for (int i = 0; i < 4; i++, npt++) {
    pts[npt][0] = extra[i][0];
    pts[npt][1] = extra[i][1];
  }
  const double h = 0.5 * t;
  double worst = INFINITY;
  for (int e = 0; e < m->nelem && rc == DS_OK; e++)
    for (int i = 0; i < npt && rc == DS_OK; i++) {
      double X[3], dX[6], nv[3], dn[6];
      ds_mesh_eval(m, e, pts[i], X, dX);
      ds_mesh_eval(&nm, e, pts[i], nv, dn);
      const double *a = dX, *c = dX + 3, *b = dn, *d = dn + 3;
      double J0[3] = {a[1] * c[2] - a[2] * c[1], a[2] * c[0] - a[0] * c[2], a[0] * c[1] - a[1] * c[0]};
      const double A = sqrt(J0[0] * J0[0] + J0[1] * J0[1] + J0[2] * J0[2]);
      if (!(A > 0))
        continue; /* a degenerate element: ds_mesh_check names it */
      for (int k = 0; k < 3; k++)
        J0[k] /= A;
      /* (a + xi b) x (c + xi d) = a x c + xi (a x d + b x c) + xi^2 (b x d), along the unit normal J0 */
      const double ad[3] = {a[1] * d[2] - a[2] * d[1], a[2] * d[0] - a[0] * d[2], a[0] * d[1] - a[1] * d[0]};
      const double bc[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]};
      const double bd[3] = {b[1] * d[2] - b[2] * d[1], b[2] * d[0] - b[0] * d[2], b[0] * d[1] - b[1] * d[0]};
      double B = 0, C = 0;
      for (int k = 0; k < 3; k++) {
        B += (ad[k] + bc[k]) * J0[k];
        C += bd[k] * J0[k];
      }
      double at;
      const double mu = shifter_min(B / A, C / A, h, &at);
      worst = fmin(worst, mu);
      if (!(mu > 1e-9))
        at = shifter_zero(B / A, C / A, at);
      if (!(mu > 1e-9))
        rc = m->manifold.radius > 0
                 ? DS_ERROR(ctx, DS_ERR_INPUT,
                            "%s: the thickness t = %g folds the body X + xi n, |xi| <= t/2, at element %d: its area "
                            "factor vanishes at xi = %.3g near X = (%g, %g, %g): t must be below 2 R = %.6g (the inner "
                            "face of the %s at radius R - t/2)",
                            m->source, t, e, at, X[0], X[1], X[2], 2.0 * m->manifold.radius, m->manifold.name)
                 : DS_ERROR(ctx, DS_ERR_INPUT,
                            "%s: the thickness t = %g folds the body X + xi n, |xi| <= t/2, at element %d: its area "
                            "factor vanishes at xi = %.3g near X = (%g, %g, %g), where the surface's radius of "
                            "curvature is about %.3g: t must be below twice it",
                            m->source, t, e, at, X[0], X[1], X[2], fabs(at));
    }
  ds_free(ctx, nrm);
  if (mu_min)
    *mu_min = worst;
  return rc;
}
