/* runtime/mesh/mesh_gen.c: built-in mesh generators with exact geometry: flat rectangle, cylindrical arc, parts of a hemisphere.
 *
 * Each generated mesh keeps its exact surface (ds_manifold: plane, cylinder about z, sphere) with the
 * exact normal function, for the 3D counterpart and the thickness checks.
 *
 * All generators share one builder. A generator describes straight triangles on an integer parametric
 * lattice (lattice units chosen so that every Lagrange point of order k of every triangle is a lattice
 * point), a map from lattice points to the exact surface, an outward direction and a classifier that names
 * the label of a boundary edge from its end lattice points. The builder numbers the used lattice points
 * row-major (first index fastest), places each node at the exact surface point of its lattice point (so the
 * isoparametric map interpolates the exact surface at the Lagrange nodes), orders each triangle's corners so
 * that its normal agrees with the outward direction, builds the topology, labels every boundary edge and
 * runs ds_mesh_check (unlabelled edges are an error: every generator labels its whole boundary).
 */
#include "mesh/mesh.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct gen_spec gen_spec;
struct gen_spec {
  int k;                     /* element order */
  int imin, imax, jmin, jmax; /* lattice bounds, inclusive */
  int ntri;                  /* number of triangles */
  int (*tri)[3][2];          /* [ntri][3 corners][I, J] lattice corners; corners are multiples of k */
  /* exact surface point of lattice point (I, J) */
  void (*point)(const gen_spec *g, int I, int J, double X[3]);
  /* outward direction at a surface point X */
  void (*outward)(const gen_spec *g, const double X[3], double d[3]);
  /* label index (into lab) of the boundary edge between lattice points a and b, -1 if none */
  int (*classify)(const gen_spec *g, const int a[2], const int b[2]);
  int nlab;                  /* number of labels */
  const char *lab[4];        /* label names */
  double p[6];               /* geometry parameters of the generator */
  int part;                  /* sphere: number of octants */
};

/* ---- exact surfaces (ds_manifold) ----------------------------------------------------------- */

static void plane_normal(const ds_manifold *mf, const double X[3], double n[3])
{
  (void)X;
  for (int i = 0; i < 3; i++)
    n[i] = mf->c[i];
}

/* cylinder about the z axis through c: radial */
static void cylinder_normal(const ds_manifold *mf, const double X[3], double n[3])
{
  const double x = X[0] - mf->c[0], y = X[1] - mf->c[1], l = hypot(x, y);
  n[0] = mf->outward * x / l;
  n[1] = mf->outward * y / l;
  n[2] = 0.0;
}

/* sphere about c: radial */
static void sphere_normal(const ds_manifold *mf, const double X[3], double n[3])
{
  const double x = X[0] - mf->c[0], y = X[1] - mf->c[1], z = X[2] - mf->c[2], l = sqrt(x * x + y * y + z * z);
  n[0] = mf->outward * x / l;
  n[1] = mf->outward * y / l;
  n[2] = mf->outward * z / l;
}

int ds_mesh_exact_normal(const ds_mesh *m, const double X[3], double n[3])
{
  if (!m || !m->manifold.name || !m->manifold.normal)
    return 0;
  m->manifold.normal(&m->manifold, X, n);
  return 1;
}

/* ---- builder ----------------------------------------------------------------------------- */

static int gen_build(ds_ctx *ctx, const gen_spec *g, const char *source, ds_mesh **out)
{
  const int k = g->k, nloc = DS_MESH_NLOC(k);
  const size_t ni = (size_t)(g->imax - g->imin + 1), nj = (size_t)(g->jmax - g->jmin + 1);
  DS_CHECK(ctx, ni * nj < (size_t)INT_MAX / 2, DS_ERR_INPUT, "%s: too many nodes (%zu x %zu lattice)", source, ni, nj);
  double theta[2 * DS_MESH_NLOC(DS_MESH_MAX_ORDER)];
  ds_mesh_ref_nodes(k, theta);
  int pq[DS_MESH_NLOC(DS_MESH_MAX_ORDER)][2];
  for (int a = 0; a < nloc; a++) {
    pq[a][0] = (int)lround(theta[2 * a] * k);
    pq[a][1] = (int)lround(theta[2 * a + 1] * k);
  }
  int rc = DS_OK;
  ds_mesh *m = NULL;
  int *map = ds_malloc(ctx, ni * nj, sizeof *map);
  int (*lat)[2] = NULL;
  int *lab_items = NULL;
  DS_CHECK_ALLOC_GOTO(ctx, rc, done, map);
  for (size_t i = 0; i < ni * nj; i++)
    map[i] = -1;

  /* corner order: normal of the corner triangle along the outward direction */
  for (int t = 0; t < g->ntri; t++) {
    double X[3][3], u[3], v[3], n[3], c[3], d[3];
    for (int a = 0; a < 3; a++)
      g->point(g, g->tri[t][a][0], g->tri[t][a][1], X[a]);
    for (int i = 0; i < 3; i++) {
      u[i] = X[1][i] - X[0][i];
      v[i] = X[2][i] - X[0][i];
      c[i] = (X[0][i] + X[1][i] + X[2][i]) / 3.0;
    }
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    g->outward(g, c, d);
    if (n[0] * d[0] + n[1] * d[1] + n[2] * d[2] < 0) {
      int tmp[2] = {g->tri[t][1][0], g->tri[t][1][1]};
      g->tri[t][1][0] = g->tri[t][2][0];
      g->tri[t][1][1] = g->tri[t][2][1];
      g->tri[t][2][0] = tmp[0];
      g->tri[t][2][1] = tmp[1];
    }
  }
  /* mark the used lattice points, number them row-major */
  for (int pass = 0; pass < 2; pass++) {
    for (int t = 0; t < g->ntri; t++) {
      const int (*c)[2] = (const int(*)[2])g->tri[t];
      for (int a = 0; a < nloc; a++) {
        int I = (k * c[0][0] + pq[a][0] * (c[1][0] - c[0][0]) + pq[a][1] * (c[2][0] - c[0][0])) / k;
        int J = (k * c[0][1] + pq[a][0] * (c[1][1] - c[0][1]) + pq[a][1] * (c[2][1] - c[0][1])) / k;
        size_t idx = (size_t)(J - g->jmin) * ni + (size_t)(I - g->imin);
        if (pass == 0)
          map[idx] = 0;
        else
          m->elem[(size_t)t * nloc + a] = map[idx];
      }
    }
    if (pass == 0) {
      int nnode = 0;
      for (size_t i = 0; i < ni * nj; i++)
        if (map[i] == 0)
          map[i] = nnode++;
      DS_CALL_GOTO(ctx, rc, done, ds_mesh_create(ctx, k, nnode, g->ntri, source, &m));
      lat = ds_malloc(ctx, (size_t)nnode, sizeof *lat);
      DS_CHECK_ALLOC_GOTO(ctx, rc, done, lat);
      for (size_t J = 0; J < nj; J++)
        for (size_t I = 0; I < ni; I++) {
          int id = map[J * ni + I];
          if (id < 0)
            continue;
          lat[id][0] = (int)I + g->imin;
          lat[id][1] = (int)J + g->jmin;
          g->point(g, lat[id][0], lat[id][1], m->x[id]);
        }
    }
  }
  DS_CALL_GOTO(ctx, rc, done, ds_mesh_build(ctx, m));

  /* labels of the boundary edges */
  lab_items = ds_malloc(ctx, (size_t)m->nbedge, sizeof *lab_items);
  DS_CHECK_ALLOC_GOTO(ctx, rc, done, lab_items);
  for (int l = 0; l < g->nlab; l++) {
    int n = 0;
    for (int E = 0; E < m->nedge; E++) {
      if (m->edge_nelem[E] != 1)
        continue;
      const int *a = lat[m->vert_node[m->edge_vert[E][0]]], *b = lat[m->vert_node[m->edge_vert[E][1]]];
      int c = g->classify(g, a, b);
      DS_CHECK_GOTO(ctx, rc, done, c >= 0 && c < g->nlab, DS_ERR_INTERNAL,
                    "%s: boundary edge %d (lattice (%d,%d)-(%d,%d)) matches no label", source, E, a[0], a[1], b[0],
                    b[1]);
      if (c == l)
        lab_items[n++] = E;
    }
    DS_CALL_GOTO(ctx, rc, done, ds_mesh_label_add(ctx, m, g->lab[l], DS_MESH_EDGES, n, lab_items));
  }
  DS_CALL_GOTO(ctx, rc, done, ds_mesh_check_ex(ctx, m, DS_MESH_CHECK_LABELS_ERROR, NULL));
  *out = m;
  m = NULL;
done:
  ds_free(ctx, lab_items);
  ds_free(ctx, lat);
  ds_free(ctx, map);
  ds_mesh_destroy(&m);
  return rc;
}

/* Triangles of a structured nx × ny grid of cells (cell size d lattice units) split by pattern. */
static int grid_triangles(ds_ctx *ctx, int k, int nx, int ny, int pattern, gen_spec *g)
{
  const int d = pattern == DS_MESH_DIAG_CROSSED ? 2 * k : k;
  const int per = pattern == DS_MESH_DIAG_CROSSED ? 4 : 2;
  DS_CHECK(ctx, (double)nx * ny * per < INT_MAX / 4 && (double)nx * d < INT_MAX / 4 && (double)ny * d < INT_MAX / 4,
           DS_ERR_INPUT, "mesh generator: %d x %d cells: too many", nx, ny);
  g->imin = g->jmin = 0;
  g->imax = nx * d;
  g->jmax = ny * d;
  g->ntri = nx * ny * per;
  g->tri = ds_malloc(ctx, (size_t)g->ntri, sizeof *g->tri);
  DS_CHECK_ALLOC(ctx, g->tri);
  int t = 0;
  for (int j = 0; j < ny; j++)
    for (int i = 0; i < nx; i++) {
      const int SW[2] = {i * d, j * d}, SE[2] = {(i + 1) * d, j * d}, NE[2] = {(i + 1) * d, (j + 1) * d},
                NW[2] = {i * d, (j + 1) * d}, C[2] = {i * d + d / 2, j * d + d / 2};
      const int *tris[4][3];
      int nt = 0;
      int right = pattern == DS_MESH_DIAG_RIGHT || (pattern == DS_MESH_DIAG_ALTERNATE && (i + j) % 2 == 0);
      if (pattern == DS_MESH_DIAG_CROSSED) {
        const int *q[4][3] = {{SW, SE, C}, {SE, NE, C}, {NE, NW, C}, {NW, SW, C}};
        memcpy(tris, q, sizeof q);
        nt = 4;
      } else if (right) {
        const int *q[2][3] = {{SW, SE, NE}, {SW, NE, NW}};
        memcpy(tris, q, sizeof q);
        nt = 2;
      } else {
        const int *q[2][3] = {{SW, SE, NW}, {SE, NE, NW}};
        memcpy(tris, q, sizeof q);
        nt = 2;
      }
      for (int s = 0; s < nt; s++, t++)
        for (int a = 0; a < 3; a++) {
          g->tri[t][a][0] = tris[s][a][0];
          g->tri[t][a][1] = tris[s][a][1];
        }
    }
  return DS_OK;
}

/* Label of a boundary edge of a grid: 0 left (I = imin), 1 right, 2 bottom (J = jmin), 3 top. */
static int grid_classify(const gen_spec *g, const int a[2], const int b[2])
{
  if (a[0] == g->imin && b[0] == g->imin)
    return 0;
  if (a[0] == g->imax && b[0] == g->imax)
    return 1;
  if (a[1] == g->jmin && b[1] == g->jmin)
    return 2;
  if (a[1] == g->jmax && b[1] == g->jmax)
    return 3;
  return -1;
}

/* Fraction I/n with exact end points: returns ((n - I) lo + I hi) / n. */
static double lerp_exact(double lo, double hi, int I, int n)
{
  if (I == 0)
    return lo;
  if (I == n)
    return hi;
  return ((double)(n - I) * lo + (double)I * hi) / n;
}

/* ---- rectangle --------------------------------------------------------------------------- */

/* p = {x0, x1, y0, y1}: (x, y, 0) */
static void rect_point(const gen_spec *g, int I, int J, double X[3])
{
  X[0] = lerp_exact(g->p[0], g->p[1], I - g->imin, g->imax - g->imin);
  X[1] = lerp_exact(g->p[2], g->p[3], J - g->jmin, g->jmax - g->jmin);
  X[2] = 0.0;
}

static void rect_outward(const gen_spec *g, const double X[3], double d[3])
{
  (void)g;
  (void)X;
  d[0] = d[1] = 0.0;
  d[2] = 1.0;
}

static int valid_pattern(int pattern)
{
  return pattern == DS_MESH_DIAG_RIGHT || pattern == DS_MESH_DIAG_LEFT || pattern == DS_MESH_DIAG_ALTERNATE ||
         pattern == DS_MESH_DIAG_CROSSED;
}

static const char *pattern_name(int pattern)
{
  switch (pattern) {
  case DS_MESH_DIAG_RIGHT: return "right";
  case DS_MESH_DIAG_LEFT: return "left";
  case DS_MESH_DIAG_ALTERNATE: return "alternate";
  default: return "crossed";
  }
}

int ds_mesh_rectangle_ex(ds_ctx *ctx, int k, double x0, double x1, double y0, double y1, int nx, int ny,
                         int pattern, ds_mesh **m)
{
  DS_CHECK(ctx, m, DS_ERR_INPUT, "ds_mesh_rectangle: NULL output pointer");
  *m = NULL;
  DS_CHECK(ctx, k >= 1 && k <= DS_MESH_MAX_ORDER, DS_ERR_INPUT, "rectangle mesh: order k = %d: must be 1..%d", k,
           DS_MESH_MAX_ORDER);
  DS_CHECK(ctx, x1 > x0 && y1 > y0 && isfinite(x0) && isfinite(x1) && isfinite(y0) && isfinite(y1), DS_ERR_INPUT,
           "rectangle mesh [%g, %g] x [%g, %g]: need x0 < x1 and y0 < y1 (finite)", x0, x1, y0, y1);
  DS_CHECK(ctx, nx >= 1 && ny >= 1, DS_ERR_INPUT, "rectangle mesh: %d x %d cells: need at least 1 x 1", nx, ny);
  DS_CHECK(ctx, valid_pattern(pattern), DS_ERR_INPUT, "rectangle mesh: pattern %d unknown (0..3)", pattern);
  gen_spec g = {0};
  g.k = k;
  g.p[0] = x0, g.p[1] = x1, g.p[2] = y0, g.p[3] = y1;
  g.point = rect_point;
  g.outward = rect_outward;
  g.classify = grid_classify;
  g.nlab = 4;
  g.lab[0] = "left", g.lab[1] = "right", g.lab[2] = "bottom", g.lab[3] = "top";
  DS_CALL(ctx, grid_triangles(ctx, k, nx, ny, pattern, &g));
  char src[160];
  snprintf(src, sizeof src, "rectangle [%g, %g] x [%g, %g], %d x %d cells (%s), k = %d", x0, x1, y0, y1, nx, ny,
           pattern_name(pattern), k);
  int rc = gen_build(ctx, &g, src, m);
  ds_free(ctx, g.tri);
  if (rc != DS_OK)
    return ds_ctx_trace(ctx, rc, __FILE__, __LINE__, __func__);
  (*m)->manifold = (ds_manifold){"plane", plane_normal, {0.0, 0.0, 1.0}, 0.0, 1};
  return DS_OK;
}

int ds_mesh_rectangle(ds_ctx *ctx, int k, double x0, double x1, double y0, double y1, int nx, int ny, ds_mesh **m)
{
  DS_CALL(ctx, ds_mesh_rectangle_ex(ctx, k, x0, x1, y0, y1, nx, ny, DS_MESH_DIAG_RIGHT, m));
  return DS_OK;
}

/* ---- cylindrical arc --------------------------------------------------------------------- */

/* p = {R, a, h, Θ0}: (R sin Θ, R cos Θ, z), Θ uniform in [-Θ0, Θ0], z in [0, h]; x = ±a exactly at the ends */
static void arc_point(const gen_spec *g, int I, int J, double X[3])
{
  const double R = g->p[0], a = g->p[1], h = g->p[2], th0 = g->p[3];
  const int n = g->imax - g->imin, i = I - g->imin;
  if (i == 0 || i == n) {
    X[0] = i == 0 ? -a : a;
    X[1] = R * cos(th0);
  } else if (2 * i == n) {
    X[0] = 0.0;
    X[1] = R;
  } else {
    double th = th0 * (double)(2 * i - n) / n;
    X[0] = R * sin(th);
    X[1] = R * cos(th);
  }
  X[2] = lerp_exact(0.0, h, J - g->jmin, g->jmax - g->jmin);
}

static void arc_outward(const gen_spec *g, const double X[3], double d[3])
{
  (void)g;
  d[0] = X[0];
  d[1] = X[1];
  d[2] = 0.0;
}

int ds_mesh_arc_ex(ds_ctx *ctx, int k, double R, double a, double h, int ntheta, int nz, int pattern, ds_mesh **m)
{
  DS_CHECK(ctx, m, DS_ERR_INPUT, "ds_mesh_arc: NULL output pointer");
  *m = NULL;
  DS_CHECK(ctx, k >= 1 && k <= DS_MESH_MAX_ORDER, DS_ERR_INPUT, "arc mesh: order k = %d: must be 1..%d", k,
           DS_MESH_MAX_ORDER);
  DS_CHECK(ctx, R > 0 && isfinite(R) && a > 0 && a <= R && h > 0 && isfinite(h), DS_ERR_INPUT,
           "arc mesh: R = %g, a = %g, h = %g: need R > 0, 0 < a <= R, h > 0", R, a, h);
  DS_CHECK(ctx, ntheta >= 1 && nz >= 1, DS_ERR_INPUT, "arc mesh: %d x %d cells: need at least 1 x 1", ntheta, nz);
  DS_CHECK(ctx, valid_pattern(pattern), DS_ERR_INPUT, "arc mesh: pattern %d unknown (0..3)", pattern);
  gen_spec g = {0};
  g.k = k;
  g.p[0] = R, g.p[1] = a, g.p[2] = h, g.p[3] = asin(a / R);
  g.point = arc_point;
  g.outward = arc_outward;
  g.classify = grid_classify;
  g.nlab = 4;
  g.lab[0] = "left", g.lab[1] = "right", g.lab[2] = "bottom", g.lab[3] = "top";
  DS_CALL(ctx, grid_triangles(ctx, k, ntheta, nz, pattern, &g));
  char src[160];
  snprintf(src, sizeof src, "arc R = %g, a = %g, h = %g, %d x %d cells (%s), k = %d", R, a, h, ntheta, nz,
           pattern_name(pattern), k);
  int rc = gen_build(ctx, &g, src, m);
  ds_free(ctx, g.tri);
  if (rc != DS_OK)
    return ds_ctx_trace(ctx, rc, __FILE__, __LINE__, __func__);
  (*m)->manifold = (ds_manifold){"cylinder", cylinder_normal, {0.0, 0.0, 0.0}, R, 1};
  return DS_OK;
}

int ds_mesh_arc(ds_ctx *ctx, int k, double R, double a, double h, int ntheta, int nz, ds_mesh **m)
{
  DS_CALL(ctx, ds_mesh_arc_ex(ctx, k, R, a, h, ntheta, nz, DS_MESH_DIAG_RIGHT, m));
  return DS_OK;
}

/* ---- sphere ------------------------------------------------------------------------------ */

/* Lattice: I, J in [-N, N] with |I| + |J| <= N (N = n k), the upper octahedron seen from +z; octant (sx, sy)
 * has barycentric b = (|I|, |J|, N - |I| - |J|)/N on the face with vertices sx e_x, sy e_y, e_z.
 * p = {R, N}: X = R P/|P|, P = (sx sin(π b0/2), sy sin(π b1/2), sin(π b2/2)). */
static void sphere_point(const gen_spec *g, int I, int J, double X[3])
{
  const double R = g->p[0];
  const int N = (int)g->p[1], aI = I < 0 ? -I : I, aJ = J < 0 ? -J : J;
  double P[3];
  P[0] = (I < 0 ? -1.0 : 1.0) * sin(0.5 * M_PI * aI / N);
  P[1] = (J < 0 ? -1.0 : 1.0) * sin(0.5 * M_PI * aJ / N);
  P[2] = sin(0.5 * M_PI * (N - aI - aJ) / N);
  if (aI == 0)
    P[0] = 0.0;
  if (aJ == 0)
    P[1] = 0.0;
  if (aI + aJ == N)
    P[2] = 0.0;
  double r = sqrt(P[0] * P[0] + P[1] * P[1] + P[2] * P[2]);
  for (int c = 0; c < 3; c++)
    X[c] = R * (P[c] / r);
}

static void sphere_outward(const gen_spec *g, const double X[3], double d[3])
{
  (void)g;
  d[0] = X[0];
  d[1] = X[1];
  d[2] = X[2];
}

/* Label of a boundary edge: "base" (|I| + |J| = N at both ends), "symx" (I = 0), "symy" (J = 0). */
static int sphere_classify(const gen_spec *g, const int a[2], const int b[2])
{
  const int N = (int)g->p[1];
  const char *name = NULL;
  if (abs(a[0]) + abs(a[1]) == N && abs(b[0]) + abs(b[1]) == N)
    name = "base";
  else if (a[0] == 0 && b[0] == 0)
    name = "symx";
  else if (a[1] == 0 && b[1] == 0)
    name = "symy";
  for (int l = 0; name && l < g->nlab; l++)
    if (strcmp(g->lab[l], name) == 0)
      return l;
  return -1;
}

int ds_mesh_sphere(ds_ctx *ctx, int k, double R, int part, int n, ds_mesh **m)
{
  DS_CHECK(ctx, m, DS_ERR_INPUT, "ds_mesh_sphere: NULL output pointer");
  *m = NULL;
  DS_CHECK(ctx, k >= 1 && k <= DS_MESH_MAX_ORDER, DS_ERR_INPUT, "sphere mesh: order k = %d: must be 1..%d", k,
           DS_MESH_MAX_ORDER);
  DS_CHECK(ctx, R > 0 && isfinite(R), DS_ERR_INPUT, "sphere mesh: radius R = %g: must be > 0", R);
  DS_CHECK(ctx, n >= 1 && (double)n * k < INT_MAX / 8 && (double)n * n * 4 < INT_MAX / 4, DS_ERR_INPUT,
           "sphere mesh: n = %d divisions: must be >= 1 (and not huge)", n);
  DS_CHECK(ctx, part == DS_MESH_SPHERE_QUARTER || part == DS_MESH_SPHERE_HALF || part == DS_MESH_SPHERE_FULL,
           DS_ERR_INPUT, "sphere mesh: part %d unknown (1 quarter, 2 half, 4 full hemisphere)", part);
  const int N = n * k;
  gen_spec g = {0};
  g.k = k;
  g.part = part;
  g.p[0] = R;
  g.p[1] = N;
  g.point = sphere_point;
  g.outward = sphere_outward;
  g.classify = sphere_classify;
  g.jmin = part == DS_MESH_SPHERE_FULL ? -N : 0;
  g.imin = part == DS_MESH_SPHERE_QUARTER ? 0 : -N;
  g.imax = g.jmax = N;
  if (part == DS_MESH_SPHERE_QUARTER) {
    g.nlab = 3;
    g.lab[0] = "symx", g.lab[1] = "symy", g.lab[2] = "base";
  } else if (part == DS_MESH_SPHERE_HALF) {
    g.nlab = 2;
    g.lab[0] = "symy", g.lab[1] = "base";
  } else {
    g.nlab = 1;
    g.lab[0] = "base";
  }
  g.ntri = part * n * n;
  g.tri = ds_malloc(ctx, (size_t)g.ntri, sizeof *g.tri);
  DS_CHECK_ALLOC(ctx, g.tri);
  const int oct[4][2] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
  int t = 0;
  for (int o = 0; o < part; o++) {
    const int sx = oct[o][0], sy = oct[o][1];
    for (int j = 0; j < n; j++)
      for (int i = 0; i + j < n; i++) {
        const int up[3][2] = {{i, j}, {i + 1, j}, {i, j + 1}};
        const int dn[3][2] = {{i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
        for (int a = 0; a < 3; a++) {
          g.tri[t][a][0] = sx * k * up[a][0];
          g.tri[t][a][1] = sy * k * up[a][1];
        }
        t++;
        if (i + j < n - 1) {
          for (int a = 0; a < 3; a++) {
            g.tri[t][a][0] = sx * k * dn[a][0];
            g.tri[t][a][1] = sy * k * dn[a][1];
          }
          t++;
        }
      }
  }
  char src[160];
  snprintf(src, sizeof src, "%s hemisphere R = %g, n = %d, k = %d",
           part == DS_MESH_SPHERE_QUARTER ? "quarter" : part == DS_MESH_SPHERE_HALF ? "half" : "full", R, n, k);
  int rc = t == g.ntri ? gen_build(ctx, &g, src, m)
                       : DS_ERROR(ctx, DS_ERR_INTERNAL, "%s: %d triangles made, %d expected", src, t, g.ntri);
  ds_free(ctx, g.tri);
  if (rc != DS_OK)
    return ds_ctx_trace(ctx, rc, __FILE__, __LINE__, __func__);
  (*m)->manifold = (ds_manifold){"sphere", sphere_normal, {0.0, 0.0, 0.0}, R, 1};
  return DS_OK;
}
