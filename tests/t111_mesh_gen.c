/* tests/t111_mesh_gen.c: built-in mesh generators (rectangle, arc, hemisphere parts) for k = 1..4: counts, topology, exact nodes, area convergence, orientation.
 *
 * Checks, for every generator, order and splitting pattern:
 *  - counts of elements, vertices, edges, boundary edges per label, and nodes = V + (k-1) E + F (k-1)(k-2)/2,
 *    Euler characteristic V - E + F = 1 (all generated surfaces are disks);
 *  - topology invariants: edge_vert / elem_edge / elem_sign / edge_node agree, interior edges have opposite
 *    signs o_{T,e} in their two elements, labelled edges are boundary edges on the right line;
 *  - every node on the exact surface: |r - R| <= 2e-15 R (rounding of one sin/cos/sqrt and a normalisation:
 *    measured 1.8e-16 R, one ulp),
 *    label nodes exactly on their plane / line (the generators set those coordinates exactly);
 *  - outward normals (n·outward > 0 at every element centroid, from the test's own basis);
 *  - area of the curved mesh with a 12 x 12 collapsed Gauss rule (quadrature error far below the
 *    geometric error) converging to the exact area at the expected rate p = k + 1 for odd k, k + 2 for even
 *    k (interpolation error O(h^{k+1}); for even k its leading term integrates to zero over each element,
 *    as in Newton-Cotes rules), checked as observed rate >= p - 0.3 over the last refinement (measured:
 *    2.00, 4.00, 4.00, 5.98 on the arc; 1.99, 3.98, 3.99, 5.98 on the quarter hemisphere);
 *    the flat rectangle's area is exact to round-off (measured 1.5e-14, tolerance 1e-13); the full
 *    hemisphere's area error is below 5e-5 (measured 3.0e-5);
 *  - the element map of ds_mesh_eval equals the test's own Lagrange basis (Vandermonde inverse at the Gmsh
 *    node positions hard-coded below, so the node order is checked independently) to round-off (measured
 *    6.8e-14 of the coordinates' scale, tolerance 7e-13);
 *  - orientation repair (ds_mesh_orient), rebuild keeping labels, nearest node, label nodes, bad arguments,
 *    and allocation-failure sweeps of the generators (every failing allocation returns DS_ERR_MEMORY and
 *    leaks nothing) and of a rebuild (a failed ds_mesh_build leaves the mesh unchanged).
 */
#include "fe/gauss.h"
#include "mesh/mesh.h"
#include "testutil.h"

#include <string.h>

#define MAXN 15

/* Gmsh reference node positions (times k), from gmsh::model::mesh::getElementProperties (types 2, 9, 21, 23). */
static const int gmsh_nodes[5][MAXN][2] = {
    {{0}},
    {{0, 0}, {1, 0}, {0, 1}},
    {{0, 0}, {2, 0}, {0, 2}, {1, 0}, {1, 1}, {0, 1}},
    {{0, 0}, {3, 0}, {0, 3}, {1, 0}, {2, 0}, {2, 1}, {1, 2}, {0, 2}, {0, 1}, {1, 1}},
    {{0, 0}, {4, 0}, {0, 4}, {1, 0}, {2, 0}, {3, 0}, {3, 1}, {2, 2}, {1, 3}, {0, 3}, {0, 2}, {0, 1}, {1, 1}, {2, 1},
     {1, 2}}};

/* Test-side Lagrange basis: monomial coefficients C[j][a] of N_a = Σ_j m_j C[j][a] (inverse Vandermonde). */
typedef struct {
  int k, n;
  int mono[MAXN][2];
  double C[MAXN][MAXN];
} tbasis;

static int tbasis_init(tbasis *b, int k)
{
  b->k = k;
  b->n = (k + 1) * (k + 2) / 2;
  int j = 0;
  for (int d = 0; d <= k; d++)
    for (int q = 0; q <= d; q++) {
      b->mono[j][0] = d - q;
      b->mono[j][1] = q;
      j++;
    }
  for (int a = 0; a < b->n; a++) {
    double V[MAXN * MAXN], rhs[MAXN], sol[MAXN];
    for (int i = 0; i < b->n; i++) {
      double x = (double)gmsh_nodes[k][i][0] / k, y = (double)gmsh_nodes[k][i][1] / k;
      for (int m = 0; m < b->n; m++)
        V[i * b->n + m] = pow(x, b->mono[m][0]) * pow(y, b->mono[m][1]);
      rhs[i] = i == a ? 1.0 : 0.0;
    }
    if (tsolve(b->n, V, rhs, sol))
      return -1;
    for (int m = 0; m < b->n; m++)
      b->C[m][a] = sol[m];
  }
  return 0;
}

static double ipow(double x, int p) { return p <= 0 ? 1.0 : pow(x, p); }

/* X(θ), X_{,1}, X_{,2} of element e with the test basis. */
static void tmap(const tbasis *b, const ds_mesh *m, int e, const double th[2], double X[3], double A1[3], double A2[3])
{
  double N[MAXN], N1[MAXN], N2[MAXN];
  for (int a = 0; a < b->n; a++) {
    N[a] = N1[a] = N2[a] = 0;
    for (int j = 0; j < b->n; j++) {
      int p = b->mono[j][0], q = b->mono[j][1];
      N[a] += b->C[j][a] * ipow(th[0], p) * ipow(th[1], q);
      if (p > 0)
        N1[a] += b->C[j][a] * p * ipow(th[0], p - 1) * ipow(th[1], q);
      if (q > 0)
        N2[a] += b->C[j][a] * q * ipow(th[0], p) * ipow(th[1], q - 1);
    }
  }
  for (int c = 0; c < 3; c++) {
    X[c] = A1[c] = A2[c] = 0;
    for (int a = 0; a < b->n; a++) {
      double x = m->x[m->elem[(size_t)e * m->nloc + a]][c];
      X[c] += N[a] * x;
      A1[c] += N1[a] * x;
      A2[c] += N2[a] * x;
    }
  }
}

static void cross(const double a[3], const double b[3], double c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

/* Collapsed Gauss rule on the reference triangle: 12 x 12 points. */
typedef struct {
  int n;
  double x[144][2], w[144];
} trule;

static void trule_init(trule *r)
{
  double g[12], gw[12];
  ds_gauss_legendre(12, g, gw);
  r->n = 0;
  for (int i = 0; i < 12; i++)
    for (int j = 0; j < 12; j++) {
      double u = 0.5 * (1 + g[i]), v = 0.5 * (1 + g[j]);
      r->x[r->n][0] = u * (1 - v);
      r->x[r->n][1] = v;
      r->w[r->n] = 0.25 * gw[i] * gw[j] * (1 - v);
      r->n++;
    }
}

static double mesh_area(const ds_mesh *m, const tbasis *b, const trule *r)
{
  double A = 0;
  for (int e = 0; e < m->nelem; e++)
    for (int q = 0; q < r->n; q++) {
      double X[3], A1[3], A2[3], J[3];
      tmap(b, m, e, r->x[q], X, A1, A2);
      cross(A1, A2, J);
      A += r->w[q] * sqrt(J[0] * J[0] + J[1] * J[1] + J[2] * J[2]);
    }
  return A;
}

/* Topology invariants common to all meshes (failures counted by TCHECK). */
static void check_topology(const ds_mesh *m, const char *what)
{
  const int k = m->order;
  TCHECK(m->nvert - m->nedge + m->nelem == 1, "%s: Euler characteristic %d", what, m->nvert - m->nedge + m->nelem);
  TCHECK(m->nnode == m->nvert + (k - 1) * m->nedge + m->nelem * (k - 1) * (k - 2) / 2, "%s: %d nodes", what, m->nnode);
  int bad = 0, nb = 0;
  for (int e = 0; e < m->nelem; e++)
    for (int l = 0; l < 3; l++) {
      int E = m->elem_edge[e][l], a = m->elem_vert[e][l], b = m->elem_vert[e][(l + 1) % 3];
      int s = m->elem_sign[e][l];
      if (!(s == 1 ? (m->edge_vert[E][0] == a && m->edge_vert[E][1] == b)
                   : (s == -1 && m->edge_vert[E][0] == b && m->edge_vert[E][1] == a)))
        bad++;
      if (m->vert_node[a] != m->elem[(size_t)e * m->nloc + l])
        bad++;
    }
  for (int E = 0; E < m->nedge; E++) {
    if (m->edge_vert[E][0] >= m->edge_vert[E][1])
      bad++;
    if (E > 0 && !(m->edge_vert[E - 1][0] < m->edge_vert[E][0] ||
                   (m->edge_vert[E - 1][0] == m->edge_vert[E][0] && m->edge_vert[E - 1][1] < m->edge_vert[E][1])))
      bad++;
    if (m->edge_node[E * (k + 1)] != m->vert_node[m->edge_vert[E][0]] ||
        m->edge_node[E * (k + 1) + k] != m->vert_node[m->edge_vert[E][1]])
      bad++;
    if (m->edge_nelem[E] == 2) {
      int e0 = m->edge_elem[E][0], e1 = m->edge_elem[E][1];
      if (m->elem_sign[e0][m->edge_ledge[E][0]] + m->elem_sign[e1][m->edge_ledge[E][1]] != 0)
        bad++;
      if (m->elem_edge[e0][m->edge_ledge[E][0]] != E || m->elem_edge[e1][m->edge_ledge[E][1]] != E)
        bad++;
    } else if (m->edge_nelem[E] == 1) {
      nb++;
      if (m->edge_elem[E][1] != -1)
        bad++;
    } else {
      bad++;
    }
  }
  TCHECK(bad == 0, "%s: %d topology inconsistencies", what, bad);
  TCHECK(nb == m->nbedge, "%s: %d boundary edges counted, nbedge %d", what, nb, m->nbedge);
  int nlab = 0;
  for (int l = 0; l < m->nlabel; l++)
    if (m->label[l].dim == DS_MESH_EDGES) {
      nlab += m->label[l].n;
      for (int i = 0; i < m->label[l].n; i++)
        TCHECK(m->edge_nelem[m->label[l].items[i]] == 1, "%s: label %s has an interior edge", what, m->label[l].name);
    }
  TCHECK(nlab == m->nbedge, "%s: %d labelled edges, %d boundary edges", what, nlab, m->nbedge);
}

static int label_n(const ds_mesh *m, const char *name)
{
  const ds_mesh_label *L = ds_mesh_label_find(m, name);
  return L ? L->n : -1;
}

/* All nodes of label `name` have coordinate c equal to v (within tol). */
static void check_label_plane(ds_ctx *ctx, const ds_mesh *m, const char *name, int c, double v, double tol,
                              const char *what)
{
  const ds_mesh_label *L = ds_mesh_label_find(m, name);
  TCHECK(L, "%s: label %s missing", what, name);
  if (!L)
    return;
  int n, *nodes;
  TCHECK(ds_mesh_label_nodes(ctx, m, L, &n, &nodes) == DS_OK, "%s: label_nodes", what);
  TCHECK(n == L->n * m->order + (L->n > 0 ? 1 : 0) || strcmp(name, "base") == 0, "%s: %s has %d nodes for %d edges",
         what, name, n, L->n);
  double worst = 0;
  for (int i = 0; i < n; i++)
    worst = tmax(worst, fabs(m->x[nodes[i]][c] - v));
  TCHECK(worst <= tol, "%s: label %s nodes off the plane x%d = %g by %.3g", what, name, c, v, worst);
  ds_free(ctx, nodes);
}

/* n·d > 0 at every element centroid, d = outward(X) */
static void check_outward(const ds_mesh *m, const tbasis *b, int kind, const char *what)
{
  int bad = 0;
  const double c[2] = {1.0 / 3, 1.0 / 3};
  for (int e = 0; e < m->nelem; e++) {
    double X[3], A1[3], A2[3], n[3], d[3];
    tmap(b, m, e, c, X, A1, A2);
    cross(A1, A2, n);
    if (kind == 0)
      d[0] = 0, d[1] = 0, d[2] = 1;
    else if (kind == 1)
      d[0] = X[0], d[1] = X[1], d[2] = 0;
    else
      d[0] = X[0], d[1] = X[1], d[2] = X[2];
    double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), dd = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!((n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) > 0.5 * nn * dd))
      bad++;
  }
  TCHECK(bad == 0, "%s: %d elements not outward", what, bad);
}

/* ds_mesh_eval against the test basis at a few points of a few elements */
static void check_eval(const ds_mesh *m, const tbasis *b, trng *rng, const char *what)
{
  double worst = 0, scale = 0;
  for (int i = 0; i < m->nnode; i++)
    for (int c = 0; c < 3; c++)
      scale = tmax(scale, fabs(m->x[i][c]));
  for (int t = 0; t < 20; t++) {
    int e = (int)(trng_uniform(rng) * m->nelem) % m->nelem;
    double th[2] = {trng_uniform(rng), 0};
    th[1] = trng_uniform(rng) * (1 - th[0]);
    double X[3], A1[3], A2[3], Y[3], dY[6];
    tmap(b, m, e, th, X, A1, A2);
    TCHECK(ds_mesh_eval(m, e, th, Y, dY) == 0, "%s: ds_mesh_eval failed", what);
    for (int c = 0; c < 3; c++) {
      worst = tmax(worst, fabs(X[c] - Y[c]));
      worst = tmax(worst, fabs(A1[c] - dY[c]));
      worst = tmax(worst, fabs(A2[c] - dY[3 + c]));
    }
  }
  TFIG(what, "ds_mesh_eval vs the test's basis (rel.)", worst / scale, "<=", 7e-13);
}

/* Expected convergence rate of the area: k + 1 for odd k, k + 2 for even k. */
static int expected_rate(int k) { return k % 2 ? k + 1 : k + 2; }

static void test_rectangle(ds_ctx *ctx, const tbasis *tb, const trule *r, trng *rng)
{
  const double x0 = -1.5, x1 = 2.0, y0 = 0.25, y1 = 1.0;
  const int nx = 3, ny = 2;
  for (int k = 1; k <= 4; k++)
    for (int pat = 0; pat < 4; pat++) {
      ds_mesh *m = NULL;
      char what[64];
      snprintf(what, sizeof what, "rectangle k=%d pattern %d", k, pat);
      int rc = ds_mesh_rectangle_ex(ctx, k, x0, x1, y0, y1, nx, ny, pat, &m);
      TCHECK(rc == DS_OK && m, "%s: rc %d: %s", what, rc, ds_ctx_message(ctx));
      if (!m) {
        ds_ctx_clear(ctx);
        continue;
      }
      int per = pat == DS_MESH_DIAG_CROSSED ? 4 : 2;
      int nv = (nx + 1) * (ny + 1) + (per == 4 ? nx * ny : 0);
      int ned = nx * (ny + 1) + ny * (nx + 1) + (per == 4 ? 4 : 1) * nx * ny;
      TCHECK(m->order == k && m->nloc == (k + 1) * (k + 2) / 2, "%s: order", what);
      TCHECK(m->nelem == per * nx * ny && m->nvert == nv && m->nedge == ned, "%s: %d elements %d vertices %d edges",
             what, m->nelem, m->nvert, m->nedge);
      TCHECK(m->nbedge == 2 * (nx + ny), "%s: %d boundary edges", what, m->nbedge);
      TCHECK(label_n(m, "left") == ny && label_n(m, "right") == ny && label_n(m, "bottom") == nx &&
                 label_n(m, "top") == nx,
             "%s: label counts %d %d %d %d", what, label_n(m, "left"), label_n(m, "right"), label_n(m, "bottom"),
             label_n(m, "top"));
      check_topology(m, what);
      check_label_plane(ctx, m, "left", 0, x0, 0, what);
      check_label_plane(ctx, m, "right", 0, x1, 0, what);
      check_label_plane(ctx, m, "bottom", 1, y0, 0, what);
      check_label_plane(ctx, m, "top", 1, y1, 0, what);
      double zmax = 0;
      for (int i = 0; i < m->nnode; i++)
        zmax = tmax(zmax, fabs(m->x[i][2]));
      TCHECK(zmax == 0, "%s: nodes off z = 0", what);
      check_outward(m, &tb[k], 0, what);
      double A = mesh_area(m, &tb[k], r), Aex = (x1 - x0) * (y1 - y0);
      TFIG(what, "area rel. error", fabs(A - Aex) / Aex, "<=", 1e-13);
      check_eval(m, &tb[k], rng, what);
      TCHECK(ds_mesh_check_ex(ctx, m, DS_MESH_CHECK_LABELS_ERROR, NULL) == DS_OK, "%s: check: %s", what,
             ds_ctx_message(ctx));
      ds_mesh_destroy(&m);
      TCHECK(m == NULL, "destroy leaves NULL");
    }
}

static void test_arc(ds_ctx *ctx, const tbasis *tb, const trule *r, trng *rng)
{
  const double R = 1.25, a = 0.9, h = 0.7, th0 = asin(a / R);
  printf("arc R = %g, a = %g, h = %g: relative area error |A_h - A|/A (rate)\n", R, a, h);
  for (int k = 1; k <= 4; k++) {
    double err[5];
    printf("  k = %d:", k);
    for (int lev = 0; lev < 4; lev++) {
      int nt = 2 << lev, nz = 1 << lev;
      ds_mesh *m = NULL;
      char what[64];
      snprintf(what, sizeof what, "arc k=%d %dx%d", k, nt, nz);
      int rc = ds_mesh_arc(ctx, k, R, a, h, nt, nz, &m);
      TCHECK(rc == DS_OK && m, "%s: rc %d: %s", what, rc, ds_ctx_message(ctx));
      if (!m) {
        ds_ctx_clear(ctx);
        return;
      }
      if (lev == 1) {
        TCHECK(m->nelem == 2 * nt * nz && m->nvert == (nt + 1) * (nz + 1), "%s: counts", what);
        TCHECK(label_n(m, "left") == nz && label_n(m, "right") == nz && label_n(m, "bottom") == nt &&
                   label_n(m, "top") == nt,
               "%s: label counts", what);
        check_topology(m, what);
        check_label_plane(ctx, m, "left", 0, -a, 0, what);
        check_label_plane(ctx, m, "right", 0, a, 0, what);
        check_label_plane(ctx, m, "bottom", 2, 0, 0, what);
        check_label_plane(ctx, m, "top", 2, h, 0, what);
        check_eval(m, &tb[k], rng, what);
        check_outward(m, &tb[k], 1, what);
      }
      double worst = 0;
      for (int i = 0; i < m->nnode; i++) {
        double rr = hypot(m->x[i][0], m->x[i][1]);
        worst = tmax(worst, fabs(rr - R));
        if (m->x[i][2] < 0 || m->x[i][2] > h || fabs(m->x[i][0]) > a)
          worst = INFINITY;
      }
      TFIG(what, "nodes off the surface / R", worst / R, "<=", 2e-15);
      double A = mesh_area(m, &tb[k], r), Aex = 2 * th0 * R * h;
      err[lev] = fabs(A - Aex) / Aex;
      if (lev == 0)
        printf(" %.3e", err[lev]);
      else
        printf(" %.3e (%.2f)", err[lev], log2(err[lev - 1] / err[lev]));
      ds_mesh_destroy(&m);
    }
    printf("\n");
    double rate = log2(err[2] / err[3]);
    TCHECK(rate >= expected_rate(k) - 0.3, "arc k=%d: area convergence rate %.2f < %d", k, rate, expected_rate(k));
  }
  /* the other patterns and a half cylinder a = R */
  for (int pat = 1; pat < 4; pat++) {
    ds_mesh *m = NULL;
    int rc = ds_mesh_arc_ex(ctx, 2, R, R, h, 3, 2, pat, &m);
    TCHECK(rc == DS_OK, "arc pattern %d a = R: %s", pat, ds_ctx_message(ctx));
    if (m) {
      check_topology(m, "arc pattern");
      check_outward(m, &tb[2], 1, "arc pattern");
      check_label_plane(ctx, m, "left", 0, -R, 0, "arc a = R");
    }
    ds_mesh_destroy(&m);
  }
}

static void test_sphere(ds_ctx *ctx, const tbasis *tb, const trule *r, trng *rng)
{
  const double R = 20.0;
  const int parts[3] = {DS_MESH_SPHERE_QUARTER, DS_MESH_SPHERE_HALF, DS_MESH_SPHERE_FULL};
  /* counts, labels, nodes, orientation for each part and order */
  for (int pi = 0; pi < 3; pi++)
    for (int k = 1; k <= 4; k++) {
      const int part = parts[pi], n = 3;
      ds_mesh *m = NULL;
      char what[64];
      snprintf(what, sizeof what, "sphere part %d k=%d n=%d", part, k, n);
      int rc = ds_mesh_sphere(ctx, k, R, part, n, &m);
      TCHECK(rc == DS_OK && m, "%s: rc %d: %s", what, rc, ds_ctx_message(ctx));
      if (!m) {
        ds_ctx_clear(ctx);
        continue;
      }
      TCHECK(m->nelem == part * n * n, "%s: %d elements", what, m->nelem);
      TCHECK(m->nbedge == part * n + (part == 1 ? 2 * n : part == 2 ? 2 * n : 0), "%s: %d boundary edges", what,
             m->nbedge);
      TCHECK(label_n(m, "base") == part * n, "%s: base has %d edges", what, label_n(m, "base"));
      TCHECK(label_n(m, "symx") == (part == 1 ? n : -1), "%s: symx", what);
      TCHECK(label_n(m, "symy") == (part == 1 ? n : part == 2 ? 2 * n : -1), "%s: symy", what);
      check_topology(m, what);
      check_label_plane(ctx, m, "base", 2, 0, 0, what);
      if (part == 1)
        check_label_plane(ctx, m, "symx", 0, 0, 0, what);
      if (part <= 2)
        check_label_plane(ctx, m, "symy", 1, 0, 0, what);
      double worst = 0, zmin = 0;
      for (int i = 0; i < m->nnode; i++) {
        worst = tmax(worst, fabs(sqrt(m->x[i][0] * m->x[i][0] + m->x[i][1] * m->x[i][1] + m->x[i][2] * m->x[i][2]) - R));
        zmin = tmin(zmin, m->x[i][2]);
        if ((part <= 2 && m->x[i][1] < 0) || (part == 1 && m->x[i][0] < 0))
          zmin = -1;
      }
      TFIG(what, "nodes off the surface / R", worst / R, "<=", 2e-15);
      TCHECK(zmin == 0, "%s: zmin %g", what, zmin);
      check_outward(m, &tb[k], 2, what);
      check_eval(m, &tb[k], rng, what);
      /* pole: a node at (0, 0, R), and the elements around it are not degenerate (ds_mesh_check passed) */
      const double pole[3] = {0, 0, R};
      int p = ds_mesh_nearest_node(m, pole);
      TCHECK(p >= 0 && m->x[p][0] == 0 && m->x[p][1] == 0 && m->x[p][2] == R, "%s: no pole node", what);
      ds_mesh_destroy(&m);
    }
  /* area convergence of the quarter hemisphere */
  printf("quarter hemisphere R = %g: relative area error (rate)\n", R);
  for (int k = 1; k <= 4; k++) {
    double err[5];
    printf("  k = %d:", k);
    for (int lev = 0; lev < 4; lev++) {
      int n = 2 << lev;
      ds_mesh *m = NULL;
      int rc = ds_mesh_sphere(ctx, k, R, DS_MESH_SPHERE_QUARTER, n, &m);
      TCHECK(rc == DS_OK, "sphere k=%d n=%d: %s", k, n, ds_ctx_message(ctx));
      if (!m) {
        ds_ctx_clear(ctx);
        return;
      }
      double A = mesh_area(m, &tb[k], r), Aex = 0.5 * M_PI * R * R;
      err[lev] = fabs(A - Aex) / Aex;
      if (lev == 0)
        printf(" %.3e", err[lev]);
      else
        printf(" %.3e (%.2f)", err[lev], log2(err[lev - 1] / err[lev]));
      ds_mesh_destroy(&m);
    }
    printf("\n");
    double rate = log2(err[2] / err[3]);
    TCHECK(rate >= expected_rate(k) - 0.3, "sphere k=%d: area convergence rate %.2f < %d", k, rate,
           expected_rate(k));
  }
  /* full hemisphere area at k = 3 */
  ds_mesh *m = NULL;
  if (ds_mesh_sphere(ctx, 3, R, DS_MESH_SPHERE_FULL, 6, &m) == DS_OK) {
    double A = mesh_area(m, &tb[3], r), Aex = 2 * M_PI * R * R;
    printf("full hemisphere k = 3, n = 6: relative area error %.3e\n", fabs(A - Aex) / Aex);
    TFIG("full hemisphere", "area rel. error", fabs(A - Aex) / Aex, "<", 5e-5);
  }
  ds_mesh_destroy(&m);
}

/* Orientation repair, rebuild with labels, queries, bad arguments. */
static void test_misc(ds_ctx *ctx, const tbasis *tb)
{
  ds_mesh *m = NULL;
  TCHECK(ds_mesh_sphere(ctx, 3, 2.0, DS_MESH_SPHERE_HALF, 4, &m) == DS_OK, "sphere: %s", ds_ctx_message(ctx));
  if (!m)
    return;
  /* flip a few elements by hand (θ1 <-> θ2 node permutation), then repair */
  int perm[10], pq[10][2];
  for (int a = 0; a < 10; a++)
    pq[a][0] = gmsh_nodes[3][a][0], pq[a][1] = gmsh_nodes[3][a][1];
  for (int a = 0; a < 10; a++)
    for (int b = 0; b < 10; b++)
      if (pq[b][0] == pq[a][1] && pq[b][1] == pq[a][0])
        perm[a] = b;
  int *orig = malloc(sizeof(int) * (size_t)m->nelem * 10);
  memcpy(orig, m->elem, sizeof(int) * (size_t)m->nelem * 10);
  const int flipped[3] = {0, 7, 19};
  for (int i = 0; i < 3; i++) {
    int tmp[10], *en = m->elem + flipped[i] * 10;
    for (int a = 0; a < 10; a++)
      tmp[a] = en[perm[a]];
    memcpy(en, tmp, sizeof tmp);
  }
  const ds_mesh_label *L = ds_mesh_label_find(m, "symy");
  int nsym = L ? L->n : -1, first = L && L->n ? L->items[0] : -1;
  TCHECK(ds_mesh_build(ctx, m) == DS_OK, "rebuild: %s", ds_ctx_message(ctx));
  TCHECK(ds_mesh_check(ctx, m) == DS_ERR_INPUT, "flipped elements not detected");
  ds_ctx_clear(ctx);
  int nflip = -1;
  TCHECK(ds_mesh_orient(ctx, m, DS_MESH_ORIENT_KEEP, NULL, &nflip) == DS_OK && nflip == 3, "orient: %d flips: %s",
         nflip, ds_ctx_message(ctx));
  TCHECK(memcmp(orig, m->elem, sizeof(int) * (size_t)m->nelem * 10) == 0, "orient did not restore the elements");
  L = ds_mesh_label_find(m, "symy");
  TCHECK(L && L->n == nsym && L->items[0] == first, "labels changed by the rebuild");
  TCHECK(ds_mesh_check_ex(ctx, m, DS_MESH_CHECK_LABELS_ERROR, NULL) == DS_OK, "after orient: %s", ds_ctx_message(ctx));
  /* all inward: KEEP keeps them, AWAY from the origin turns them outward */
  for (int e = 0; e < m->nelem; e++) {
    int tmp[10], *en = m->elem + e * 10;
    for (int a = 0; a < 10; a++)
      tmp[a] = en[perm[a]];
    memcpy(en, tmp, sizeof tmp);
  }
  TCHECK(ds_mesh_build(ctx, m) == DS_OK, "rebuild");
  TCHECK(ds_mesh_orient(ctx, m, DS_MESH_ORIENT_KEEP, NULL, &nflip) == DS_OK && nflip == 0, "keep: %d flips", nflip);
  const double origin[3] = {0, 0, 0};
  TCHECK(ds_mesh_orient(ctx, m, DS_MESH_ORIENT_AWAY, origin, &nflip) == DS_OK && nflip == m->nelem, "away: %d flips",
         nflip);
  TCHECK(memcmp(orig, m->elem, sizeof(int) * (size_t)m->nelem * 10) == 0, "orient away did not restore");
  check_outward(m, &tb[3], 2, "after orient away");
  free(orig);

  /* closed surface: a hemisphere and its mirror image z -> -z with the same node order (so inward); orienting
   * makes the closed sphere outward whatever the mode */
  {
    ds_mesh *h = NULL, *s2 = NULL;
    TCHECK(ds_mesh_sphere(ctx, 2, 3.0, DS_MESH_SPHERE_FULL, 3, &h) == DS_OK, "hemisphere: %s", ds_ctx_message(ctx));
    int nn = h->nnode, *map = malloc(sizeof(int) * (size_t)h->nnode); /* node -> its mirror image */
    for (int i = 0; i < h->nnode; i++)
      map[i] = h->x[i][2] == 0 ? i : nn++;
    TCHECK(ds_mesh_create(ctx, 2, nn, 2 * h->nelem, "closed sphere", &s2) == DS_OK, "create");
    for (int i = 0; i < h->nnode; i++)
      for (int c = 0; c < 3; c++) {
        s2->x[i][c] = h->x[i][c];
        s2->x[map[i]][c] = c == 2 ? -h->x[i][c] : h->x[i][c];
      }
    for (int e = 0; e < h->nelem; e++)
      for (int a = 0; a < 6; a++) {
        s2->elem[e * 6 + a] = h->elem[e * 6 + a];
        s2->elem[(h->nelem + e) * 6 + a] = map[h->elem[e * 6 + a]];
      }
    TCHECK(ds_mesh_build(ctx, s2) == DS_OK && s2->nbedge == 0, "closed sphere build: %s", ds_ctx_message(ctx));
    TCHECK(s2->nvert - s2->nedge + s2->nelem == 2, "closed sphere Euler characteristic %d",
           s2->nvert - s2->nedge + s2->nelem);
    const double down[3] = {0, 0, -1};
    TCHECK(ds_mesh_orient(ctx, s2, DS_MESH_ORIENT_ALONG, down, &nflip) == DS_OK && nflip == h->nelem,
           "closed sphere: %d flips: %s", nflip, ds_ctx_message(ctx));
    check_outward(s2, &tb[2], 2, "closed sphere");
    TCHECK(ds_mesh_check_ex(ctx, s2, DS_MESH_CHECK_LABELS_ERROR, NULL) == DS_OK, "closed sphere: %s",
           ds_ctx_message(ctx));
    free(map);
    ds_mesh_destroy(&s2);
    ds_mesh_destroy(&h);
  }

  /* queries */
  const double p[3] = {m->x[17][0] + 1e-9, m->x[17][1], m->x[17][2] - 1e-9};
  TCHECK(ds_mesh_nearest_node(m, p) == 17, "nearest node");
  TCHECK(ds_mesh_label_find(m, "nope") == NULL, "unknown label found");
  TCHECK(ds_mesh_label_add(ctx, m, "symy", DS_MESH_EDGES, 0, NULL) == DS_ERR_INPUT, "duplicate label accepted");
  ds_ctx_clear(ctx);
  int all[3] = {2, 0, 2};
  TCHECK(ds_mesh_label_add(ctx, m, "patch", DS_MESH_ELEMENTS, 3, all) == DS_OK, "region label");
  L = ds_mesh_label_find(m, "patch");
  TCHECK(L && L->n == 2 && L->items[0] == 0 && L->items[1] == 2, "region label items sorted/unique");
  int nn, *nodes;
  TCHECK(ds_mesh_label_nodes(ctx, m, L, &nn, &nodes) == DS_OK, "region nodes");
  TCHECK(nn >= 10 && nn < 20, "region nodes %d", nn);
  ds_free(ctx, nodes);
  int v0 = m->edge_vert[5][0], v1 = m->edge_vert[5][1];
  TCHECK(ds_mesh_edge_find(m, v1, v0) == 5 && ds_mesh_edge_find(m, v0, v0) == -1, "edge find");
  int idx[5];
  TCHECK(ds_mesh_edge_local_nodes(4, 1, idx) == 0 && idx[0] == 1 && idx[1] == 6 && idx[3] == 8 && idx[4] == 2,
         "edge local nodes");
  double th[30];
  TCHECK(ds_mesh_ref_nodes(4, th) == 15 && th[2 * 13] == 0.5 && th[2 * 13 + 1] == 0.25, "ref nodes");
  TCHECK(ds_mesh_ref_nodes(5, NULL) == -1, "ref nodes k = 5");
  ds_ctx_set_verbosity(ctx, DS_LOG_QUIET);
  ds_mesh_log_summary(ctx, m);
  ds_ctx_set_verbosity(ctx, DS_LOG_WARN);
  ds_mesh_destroy(&m);
  ds_mesh_destroy(&m);
  ds_mesh_destroy(NULL);

  /* bad arguments */
  TCHECK(ds_mesh_rectangle(ctx, 5, 0, 1, 0, 1, 1, 1, &m) == DS_ERR_INPUT && !m, "k = 5 accepted");
  ds_ctx_clear(ctx);
  TCHECK(ds_mesh_rectangle(ctx, 1, 1, 0, 0, 1, 1, 1, &m) == DS_ERR_INPUT, "x1 < x0 accepted");
  ds_ctx_clear(ctx);
  TCHECK(ds_mesh_arc(ctx, 2, 1.0, 1.5, 1, 2, 2, &m) == DS_ERR_INPUT, "a > R accepted");
  TCHECK(strstr(ds_ctx_message(ctx), "a = 1.5") != NULL, "arc message: %s", ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  TCHECK(ds_mesh_sphere(ctx, 2, 1.0, 3, 2, &m) == DS_ERR_INPUT, "sphere part 3 accepted");
  ds_ctx_clear(ctx);
  TCHECK(ds_mesh_sphere(ctx, 2, 1.0, 1, 0, &m) == DS_ERR_INPUT, "sphere n = 0 accepted");
  ds_ctx_clear(ctx);
}

/* Every failing allocation gives DS_ERR_MEMORY, no mesh and no leak. */
static void test_alloc_sweep(ds_ctx *ctx)
{
  for (int gen = 0; gen < 3; gen++) {
    int n, ok = 0, bad = 0;
    for (n = 1; n < 2000 && !ok; n++) {
      long live = ds_ctx_alloc_live(ctx);
      ds_mesh *m = NULL;
      ds_ctx_fail_alloc(ctx, n);
      int rc = gen == 0   ? ds_mesh_rectangle_ex(ctx, 2, 0, 1, 0, 1, 2, 2, DS_MESH_DIAG_CROSSED, &m)
               : gen == 1 ? ds_mesh_arc(ctx, 3, 1, 0.5, 1, 2, 2, &m)
                          : ds_mesh_sphere(ctx, 2, 1, DS_MESH_SPHERE_FULL, 2, &m);
      ds_ctx_fail_alloc(ctx, 0);
      if (rc == DS_OK) {
        ok = 1;
        ds_mesh_destroy(&m);
      } else if (rc != DS_ERR_MEMORY || m != NULL) {
        bad++;
      }
      if (ds_ctx_alloc_live(ctx) != live)
        bad++;
      ds_ctx_clear(ctx);
    }
    TCHECK(ok && bad == 0, "alloc sweep generator %d: %d failures over %d allocations", gen, bad, n - 1);
    printf("allocation sweep, generator %d: %d allocation points, all unwound\n", gen, n - 2);
  }
  /* a failed rebuild leaves the mesh (topology and labels) as it was */
  ds_mesh *m = NULL;
  if (ds_mesh_sphere(ctx, 2, 1, DS_MESH_SPHERE_QUARTER, 3, &m) != DS_OK)
    return;
  int n, ok = 0, bad = 0, nedge = m->nedge, first = m->label[0].items[0];
  for (n = 1; n < 200 && !ok; n++) {
    long live = ds_ctx_alloc_live(ctx);
    ds_ctx_fail_alloc(ctx, n);
    int rc = ds_mesh_build(ctx, m);
    ds_ctx_fail_alloc(ctx, 0);
    ok = rc == DS_OK;
    if ((!ok && (rc != DS_ERR_MEMORY || ds_ctx_alloc_live(ctx) != live)) || m->nedge != nedge ||
        m->label[0].items[0] != first || ds_mesh_check_ex(ctx, m, DS_MESH_CHECK_LABELS_ERROR, NULL) != DS_OK)
      bad++;
    ds_ctx_clear(ctx);
  }
  TCHECK(ok && bad == 0, "rebuild allocation sweep: %d failures", bad);
  printf("allocation sweep, rebuild: %d allocation points, mesh unchanged after each failure\n", n - 2);
  ds_mesh_destroy(&m);
}

int main(void)
{
  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx) != DS_OK)
    return 1;
  tbasis tb[5];
  for (int k = 1; k <= 4; k++)
    TCHECK(tbasis_init(&tb[k], k) == 0, "test basis k = %d", k);
  trule r;
  trule_init(&r);
  trng rng = {0x1234567ULL};
  test_rectangle(ctx, tb, &r, &rng);
  test_arc(ctx, tb, &r, &rng);
  test_sphere(ctx, tb, &r, &rng);
  test_misc(ctx, tb);
  test_alloc_sweep(ctx);
  TCHECK(ds_ctx_alloc_live(ctx) == 0, "%ld allocations leaked", ds_ctx_alloc_live(ctx));
  ds_ctx_destroy(&ctx);
  return tdone();
}
