/* tests/t112_mesh_gmsh.c: the Gmsh reader: .geo meshed at run time (k = 1..3), .msh written by the API (4.1, 2.2) and the CLI read back identically, labels, exact sphere nodes, options.
 *
 * Checks:
 *  - ds_mesh_ref_nodes equals Gmsh's own reference node coordinates (getElementProperties, types 2/9/21/23);
 *  - cases/square.geo, k = 1..3: labels left/right/bottom/top (edges on their side) and regions
 *    active/passive (disjoint, covering, area 1/2 each), nodes in the plane z = 0, normal +z, area 1 (to
 *    round-off: measured 3.3e-16, tolerance 3e-15), every boundary edge labelled (the reader rejects
 *    unlabelled ones by default);
 *  - cases/hemisphere.geo (quarter hemisphere R = 20), k = 1..3: labels base/symx/symy/shell, every node on
 *    the sphere to 2e-15 R (Gmsh puts mid-edge and interior nodes on the CAD sphere; measured 1.8e-16 R),
 *    base nodes at z = 0, symx at x = 0, symy at y = 0 (1e-12 R), outward normals, area error below
 *    k-dependent bounds 1e-2, 5e-5, 2e-5 (a Frontal-Delaunay mesh of h = R/4: measured 4.8e-3, 6.2e-6, 2.2e-6);
 *  - a mesh written to .msh by the Gmsh API (MSH 4.1 and 2.2) and by the gmsh CLI (if installed) reads back
 *    identically to the one meshed at run time: same counts, connectivity, labels, coordinates to 1e-15
 *    relative (MSH text keeps 16 digits);
 *  - k = 0 takes the file's order; a .msh of order 2 read with k = 1 fails naming the file, an element and
 *    model.order; the flat square .msh of order 2 read with k = 3 is raised and has the elements and nodes of
 *    square.geo meshed at k = 3 (to 1e-12, Gmsh's own placement error; it numbers the new nodes differently); the curved hemisphere .msh of order 3 read with k = 4 fails naming
 *    `-order 4` and raise=linear, and with raise=linear gives order 4 with nodes off the sphere (chords);
 *  - options: size=, set.NAME=, gmsh.NAME=, orient=, unlabelled=, raise=; unknown keys and options fail;
 *  - an allocation-failure sweep over deshell's side of the reader (each failing allocation: DS_ERR_MEMORY,
 *    no leak, the Gmsh helper stopped so the next read works); no leaks through the context's allocation
 *    counter.
 */
#include "mesh/mesh.h"
#include "testutil.h"

#include <gmshc.h>
#include <string.h>
#include <unistd.h>

static double norm3(const double *x) { return sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]); }

/* Area with ds_mesh_eval and a 7 x 7 collapsed Gauss rule; also counts elements whose normal has n·d <= 0 with
 * d = +z (kind 0) or d = X (kind 1), and collects the area of each region label. */
static double area(const ds_mesh *m, int kind, int *bad, const ds_mesh_label *reg, double *reg_area)
{
  static const double g[7] = {-0.9491079123427585, -0.7415311855993945, -0.4058451513773972, 0.0,
                              0.4058451513773972,  0.7415311855993945,  0.9491079123427585};
  static const double w[7] = {0.1294849661688697, 0.2797053914892766, 0.3818300505051189, 0.4179591836734694,
                              0.3818300505051189, 0.2797053914892766, 0.1294849661688697};
  double A = 0;
  *bad = 0;
  if (reg_area)
    *reg_area = 0;
  for (int e = 0; e < m->nelem; e++) {
    double Ae = 0;
    for (int i = 0; i < 7; i++)
      for (int j = 0; j < 7; j++) {
        double u = 0.5 * (1 + g[i]), v = 0.5 * (1 + g[j]);
        double th[2] = {u * (1 - v), v}, X[3], d[6];
        ds_mesh_eval(m, e, th, X, d);
        double n[3] = {d[1] * d[5] - d[2] * d[4], d[2] * d[3] - d[0] * d[5], d[0] * d[4] - d[1] * d[3]};
        Ae += 0.25 * w[i] * w[j] * (1 - v) * norm3(n);
        double s = kind == 0 ? n[2] : n[0] * X[0] + n[1] * X[1] + n[2] * X[2];
        if (i == 3 && j == 3 && !(s > 0))
          (*bad)++;
      }
    A += Ae;
    if (reg && reg_area) {
      for (int l = 0; l < reg->n; l++)
        if (reg->items[l] == e)
          *reg_area += Ae;
    }
  }
  return A;
}

/* Nodes of an edge label all have coordinate c within tol of v. */
static void label_on(ds_ctx *ctx, const ds_mesh *m, const char *name, int c, double v, double tol, const char *what)
{
  const ds_mesh_label *L = ds_mesh_label_find(m, name);
  TCHECK(L && L->dim == DS_MESH_EDGES && L->n > 0, "%s: edge label %s missing", what, name);
  if (!L)
    return;
  int n, *nodes;
  if (ds_mesh_label_nodes(ctx, m, L, &n, &nodes) != DS_OK)
    return;
  double worst = 0;
  for (int i = 0; i < n; i++)
    worst = tmax(worst, fabs(m->x[nodes[i]][c] - v));
  TCHECK(worst <= tol, "%s: label %s off x%d = %g by %.3g", what, name, c, v, worst);
  ds_free(ctx, nodes);
}

/* Two meshes are the same: counts, connectivity, labels, coordinates to rel * scale. */
static void same_mesh(const ds_mesh *a, const ds_mesh *b, double rel, const char *what)
{
  TCHECK(a && b, "%s: missing mesh", what);
  if (!a || !b)
    return;
  TCHECK(a->order == b->order && a->nnode == b->nnode && a->nelem == b->nelem && a->nedge == b->nedge &&
             a->nlabel == b->nlabel,
         "%s: counts differ (%d/%d nodes, %d/%d elements, %d/%d labels)", what, a->nnode, b->nnode, a->nelem, b->nelem,
         a->nlabel, b->nlabel);
  if (a->nnode != b->nnode || a->nelem != b->nelem || a->nlabel != b->nlabel)
    return;
  TCHECK(memcmp(a->elem, b->elem, sizeof(int) * (size_t)a->nelem * a->nloc) == 0, "%s: connectivity differs", what);
  double scale = 0, worst = 0;
  for (int i = 0; i < a->nnode; i++)
    for (int c = 0; c < 3; c++) {
      scale = tmax(scale, fabs(a->x[i][c]));
      worst = tmax(worst, fabs(a->x[i][c] - b->x[i][c]));
    }
  TCHECK(worst <= rel * scale, "%s: coordinates differ by %.3g", what, worst);
  for (int l = 0; l < a->nlabel; l++) {
    const ds_mesh_label *lb = ds_mesh_label_find(b, a->label[l].name);
    TCHECK(lb && lb->dim == a->label[l].dim && lb->n == a->label[l].n &&
               memcmp(lb->items, a->label[l].items, sizeof(int) * (size_t)lb->n) == 0,
           "%s: label %s differs", what, a->label[l].name);
  }
}

/* The same elements with the same nodes, whatever the node numbering: element e's local nodes at the same
 * coordinates (rel), labels of the same names and sizes. */
static void same_elements(const ds_mesh *a, const ds_mesh *b, double rel, const char *what)
{
  TCHECK(a && b, "%s: missing mesh", what);
  if (!a || !b)
    return;
  TCHECK(a->order == b->order && a->nnode == b->nnode && a->nelem == b->nelem && a->nlabel == b->nlabel,
         "%s: counts differ (%d/%d nodes, %d/%d elements, %d/%d labels)", what, a->nnode, b->nnode, a->nelem, b->nelem,
         a->nlabel, b->nlabel);
  if (a->order != b->order || a->nelem != b->nelem)
    return;
  double worst = 0;
  for (int e = 0; e < a->nelem; e++)
    for (int j = 0; j < a->nloc; j++)
      for (int c = 0; c < 3; c++)
        worst = fmax(worst, fabs(a->x[a->elem[e * a->nloc + j]][c] - b->x[b->elem[e * b->nloc + j]][c]));
  TCHECK(worst <= rel, "%s: element nodes differ by %.3g", what, worst);
  for (int l = 0; l < a->nlabel; l++) {
    const ds_mesh_label *lb = ds_mesh_label_find(b, a->label[l].name);
    TCHECK(lb && lb->dim == a->label[l].dim && lb->n == a->label[l].n, "%s: label %s differs", what, a->label[l].name);
  }
}

static void test_ref_nodes(void)
{
  int ierr;
  gmshInitialize(0, NULL, 0, &ierr);
  gmshOptionSetNumber("General.Terminal", 0, &ierr);
  const int types[4] = {2, 9, 21, 23};
  for (int k = 1; k <= 4; k++) {
    char *name;
    int dim, order, nn, np;
    double *lc, th[30];
    size_t nlc;
    gmshModelMeshGetElementProperties(types[k - 1], &name, &dim, &order, &nn, &lc, &nlc, &np, &ierr);
    TCHECK(ierr == 0 && order == k && nn == ds_mesh_ref_nodes(k, th), "gmsh type %d", types[k - 1]);
    double worst = 0;
    for (int i = 0; ierr == 0 && i < 2 * nn; i++)
      worst = tmax(worst, fabs(lc[i] - th[i]));
    TFIG(tfmt("k = %d", k), "reference nodes vs Gmsh's", worst, "<", 1e-15);
    if (ierr == 0) {
      gmshFree(name);
      gmshFree(lc);
    }
  }
  gmshFinalize(&ierr);
}

static void test_square(ds_ctx *ctx)
{
  for (int k = 1; k <= 3; k++) {
    char what[64];
    snprintf(what, sizeof what, "square.geo k=%d", k);
    ds_mesh *m = NULL;
    int rc = ds_mesh_read_gmsh(ctx, "cases/square.geo", k, NULL, &m);
    TCHECK(rc == DS_OK && m, "%s: rc %d: %s", what, rc, ds_ctx_message(ctx));
    if (!m) {
      ds_ctx_clear(ctx);
      continue;
    }
    TCHECK(m->order == k && strcmp(m->source, "cases/square.geo") == 0, "%s: order/source", what);
    TCHECK(m->nvert - m->nedge + m->nelem == 1, "%s: Euler characteristic", what);
    label_on(ctx, m, "left", 0, 0.0, 1e-15, what);
    label_on(ctx, m, "right", 0, 1.0, 1e-15, what);
    label_on(ctx, m, "bottom", 1, 0.0, 1e-15, what);
    label_on(ctx, m, "top", 1, 1.0, 1e-15, what);
    int nlab = 0;
    for (int l = 0; l < m->nlabel; l++)
      if (m->label[l].dim == DS_MESH_EDGES)
        nlab += m->label[l].n;
    TCHECK(nlab == m->nbedge, "%s: %d labelled edges, %d boundary edges", what, nlab, m->nbedge);
    const ds_mesh_label *act = ds_mesh_label_find(m, "active"), *pas = ds_mesh_label_find(m, "passive");
    TCHECK(act && pas && act->dim == DS_MESH_ELEMENTS && pas->dim == DS_MESH_ELEMENTS &&
               act->n + pas->n == m->nelem,
           "%s: regions", what);
    double zmax = 0;
    for (int i = 0; i < m->nnode; i++)
      zmax = tmax(zmax, fabs(m->x[i][2]));
    TCHECK(zmax == 0, "%s: nodes off z = 0", what);
    int bad;
    double Aact, A = area(m, 0, &bad, act, &Aact);
    TFIG(what, "area - 1", fabs(A - 1), "<", 3e-15);
    TFIG(what, "active area - 1/2", fabs(Aact - 0.5), "<", 3e-15);
    TCHECK(bad == 0, "%s: area %.15g, active %.15g, %d not +z",
           what, A, Aact, bad);
    ds_mesh_destroy(&m);
  }
}

static void test_hemisphere(ds_ctx *ctx)
{
  const double R = 20, bound[4] = {0, 1e-2, 5e-5, 2e-5};
  for (int k = 1; k <= 3; k++) {
    char what[64];
    snprintf(what, sizeof what, "hemisphere.geo k=%d", k);
    ds_mesh *m = NULL;
    int rc = ds_mesh_read_gmsh(ctx, "cases/hemisphere.geo", k, NULL, &m);
    TCHECK(rc == DS_OK && m, "%s: rc %d: %s", what, rc, ds_ctx_message(ctx));
    if (!m) {
      ds_ctx_clear(ctx);
      continue;
    }
    double worst = 0;
    for (int i = 0; i < m->nnode; i++)
      worst = tmax(worst, fabs(norm3(m->x[i]) - R));
    TFIG(what, "nodes off the sphere / R", worst / R, "<=", 2e-15);
    label_on(ctx, m, "base", 2, 0.0, 1e-12 * R, what);
    label_on(ctx, m, "symx", 0, 0.0, 1e-12 * R, what);
    label_on(ctx, m, "symy", 1, 0.0, 1e-12 * R, what);
    const ds_mesh_label *sh = ds_mesh_label_find(m, "shell");
    TCHECK(sh && sh->dim == DS_MESH_ELEMENTS && sh->n == m->nelem, "%s: region shell", what);
    int bad;
    double A = area(m, 1, &bad, NULL, NULL), Aex = 0.5 * M_PI * R * R;
    printf("%s: %d nodes, %d elements, |r - R| <= %.2e R, relative area error %.2e\n", what, m->nnode, m->nelem,
           worst / R, fabs(A - Aex) / Aex);
    TCHECK(bad == 0, "%s: %d elements not outward", what, bad);
    TCHECK(fabs(A - Aex) / Aex < bound[k], "%s: area error %.3g", what, fabs(A - Aex) / Aex);
    ds_mesh_destroy(&m);
  }
}

/* Mesh a .geo with the Gmsh API at order k and write it to path in MSH version ver (4.1 or 2.2). */
static int api_write(const char *geo, int k, double ver, const char *path)
{
  int ierr, bad = 0;
  gmshInitialize(0, NULL, 0, &ierr);
  bad |= ierr;
  gmshOptionSetNumber("General.Terminal", 0, &ierr);
  gmshOpen(geo, &ierr);
  bad |= ierr;
  gmshOptionSetNumber("Mesh.ElementOrder", k, &ierr);
  gmshModelMeshGenerate(2, &ierr);
  bad |= ierr;
  gmshOptionSetNumber("Mesh.MshFileVersion", ver, &ierr);
  bad |= ierr;
  gmshWrite(path, &ierr);
  bad |= ierr;
  gmshFinalize(&ierr);
  return bad;
}

static void test_msh_roundtrip(ds_ctx *ctx)
{
  char p41[128], p22[128], pcli[128], cmd[512];
  snprintf(p41, sizeof p41, "/tmp/t112_square_%d_v41.msh", (int)getpid());
  snprintf(p22, sizeof p22, "/tmp/t112_hemi_%d_v22.msh", (int)getpid());
  snprintf(pcli, sizeof pcli, "/tmp/t112_hemi_%d_cli.msh", (int)getpid());
  ds_mesh *geo = NULL, *msh = NULL;

  /* square, order 2, MSH 4.1 */
  TCHECK(api_write("cases/square.geo", 2, 4.1, p41) == 0, "gmsh API could not write %s", p41);
  TCHECK(ds_mesh_read_gmsh(ctx, "cases/square.geo", 2, NULL, &geo) == DS_OK, "square geo: %s", ds_ctx_message(ctx));
  TCHECK(ds_mesh_read_gmsh(ctx, p41, 2, NULL, &msh) == DS_OK, "square msh 4.1: %s", ds_ctx_message(ctx));
  same_mesh(geo, msh, 1e-15, "square.geo vs MSH 4.1");
  ds_mesh_destroy(&msh);
  /* k = 0: the file's order */
  TCHECK(ds_mesh_read_gmsh(ctx, p41, 0, NULL, &msh) == DS_OK && msh && msh->order == 2, "k = 0: %s",
         ds_ctx_message(ctx));
  ds_mesh_destroy(&msh);
  /* a higher order than the file's, flat mesh: raised by Gmsh, the new nodes on the straight edges, which is
   * what meshing the geometry at that order gives (the same elements with the same nodes, labels of the same
   * sizes; Gmsh numbers the new nodes differently). Tolerance 1e-12: Gmsh's own k = 3 mesh of the square
   * places its edge nodes up to 6.6e-13 off their chords (parametric placement on the plane surface), the
   * raised mesh 6.7e-14 (measured) */
  {
    ds_mesh *geo3 = NULL;
    TCHECK(ds_mesh_read_gmsh(ctx, p41, 3, NULL, &msh) == DS_OK && msh && msh->order == 3, "order 2 raised to 3: %s",
           ds_ctx_message(ctx));
    TCHECK(ds_mesh_read_gmsh(ctx, "cases/square.geo", 3, NULL, &geo3) == DS_OK, "square geo k=3: %s",
           ds_ctx_message(ctx));
    same_elements(geo3, msh, 1e-12, "square MSH 4.1 of order 2 raised to 3 vs square.geo at order 3");
    label_on(ctx, msh, "left", 0, 0.0, 1e-15, "raised square");
    label_on(ctx, msh, "top", 1, 1.0, 1e-15, "raised square");
    ds_mesh_destroy(&geo3);
    ds_mesh_destroy(&msh);
    ds_ctx_clear(ctx);
  }
  /* a lower order than the file's */
  TCHECK(ds_mesh_read_gmsh(ctx, p41, 1, NULL, &msh) == DS_ERR_INPUT && !msh, "order 2 read as 1 accepted");
  TCHECK(strstr(ds_ctx_message(ctx), p41) && strstr(ds_ctx_message(ctx), "element") &&
             strstr(ds_ctx_message(ctx), "Triangle 6") && strstr(ds_ctx_message(ctx), "model.order = 2"),
         "wrong order message: %s", ds_ctx_message(ctx));
  printf("expected error: %.300s\n", ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  /* allocation-failure sweep of the reader: every failing allocation gives DS_ERR_MEMORY and leaks nothing */
  {
    int n, ok = 0, bad = 0;
    for (n = 1; n < 5000 && !ok; n++) {
      long live = ds_ctx_alloc_live(ctx);
      ds_ctx_fail_alloc(ctx, n);
      int rc = ds_mesh_read_gmsh(ctx, p41, 2, NULL, &msh);
      ds_ctx_fail_alloc(ctx, 0);
      if (rc == DS_OK)
        ok = 1;
      else if (rc != DS_ERR_MEMORY || msh)
        bad++;
      ds_mesh_destroy(&msh);
      if (ds_ctx_alloc_live(ctx) != live)
        bad++;
      ds_ctx_clear(ctx);
    }
    TCHECK(ok && bad == 0, "reader allocation sweep: %d failures over %d allocation points", bad, n - 2);
    printf("reader allocation sweep: %d allocation points, all unwound\n", n - 2);
  }
  /* size= on a .msh is refused */
  TCHECK(ds_mesh_read_gmsh(ctx, p41, 2, "size=0.1", &msh) == DS_ERR_INPUT, "size= on .msh accepted");
  ds_ctx_clear(ctx);
  ds_mesh_destroy(&geo);

  /* quarter hemisphere, order 3, MSH 2.2 */
  TCHECK(api_write("cases/hemisphere.geo", 3, 2.2, p22) == 0, "gmsh API could not write %s", p22);
  TCHECK(ds_mesh_read_gmsh(ctx, "cases/hemisphere.geo", 3, NULL, &geo) == DS_OK, "hemisphere geo: %s",
         ds_ctx_message(ctx));
  TCHECK(ds_mesh_read_gmsh(ctx, p22, 3, NULL, &msh) == DS_OK, "hemisphere msh 2.2: %s", ds_ctx_message(ctx));
  same_mesh(geo, msh, 1e-15, "hemisphere.geo vs MSH 2.2");
  ds_mesh_destroy(&msh);
  ds_mesh_destroy(&geo);
  /* a curved .msh of lower order than requested: no geometry to place the new nodes on, refused with the
   * ways out; raise=linear accepts straight-sided elements (new nodes on the chords, off the sphere) */
  TCHECK(ds_mesh_read_gmsh(ctx, p22, 4, NULL, &msh) == DS_ERR_INPUT && !msh, "curved order 3 read as 4 accepted");
  TCHECK(strstr(ds_ctx_message(ctx), p22) && strstr(ds_ctx_message(ctx), "-order 4") &&
             strstr(ds_ctx_message(ctx), "raise=linear") && strstr(ds_ctx_message(ctx), "model.order = 3"),
         "curved raise message: %s", ds_ctx_message(ctx));
  printf("expected error: %.400s\n", ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  TCHECK(ds_mesh_read_gmsh(ctx, p22, 4, "raise=linear", &msh) == DS_OK && msh && msh->order == 4,
         "raise=linear: %s", ds_ctx_message(ctx));
  if (msh) {
    double worst = 0;
    for (int i = 0; i < msh->nnode; i++)
      worst = fmax(worst, fabs(norm3(msh->x[i]) - 20));
    TCHECK(worst > 1e-4 * 20, "raise=linear: all nodes on the sphere (%.3g off): not straight-sided", worst);
  }
  ds_mesh_destroy(&msh);
  ds_ctx_clear(ctx);

  /* the gmsh command line, order 2 */
  if (access("/usr/bin/gmsh", X_OK) == 0) {
    snprintf(cmd, sizeof cmd, "gmsh cases/hemisphere.geo -2 -order 2 -o %s > /dev/null 2>&1", pcli);
    int rc = system(cmd);
    TCHECK(rc == 0, "'%s' failed (%d)", cmd, rc);
    TCHECK(ds_mesh_read_gmsh(ctx, "cases/hemisphere.geo", 2, NULL, &geo) == DS_OK, "hemisphere geo k=2: %s",
           ds_ctx_message(ctx));
    TCHECK(ds_mesh_read_gmsh(ctx, pcli, 2, NULL, &msh) == DS_OK, "hemisphere CLI msh: %s", ds_ctx_message(ctx));
    same_mesh(geo, msh, 1e-15, "hemisphere.geo vs gmsh CLI");
    ds_mesh_destroy(&msh);
    ds_mesh_destroy(&geo);
  } else {
    printf("gmsh CLI not installed: CLI round trip skipped\n");
  }
  unlink(p41);
  unlink(p22);
  unlink(pcli);
}

static void test_options(ds_ctx *ctx)
{
  ds_mesh *a = NULL, *b = NULL;
  TCHECK(ds_mesh_read_gmsh(ctx, "cases/square.geo", 1, NULL, &a) == DS_OK, "square: %s", ds_ctx_message(ctx));
  TCHECK(ds_mesh_read_gmsh(ctx, "cases/square.geo", 1, "size=0.1", &b) == DS_OK, "size: %s", ds_ctx_message(ctx));
  TCHECK(a && b && b->nelem > 3 * a->nelem, "size=0.1: %d elements vs %d", b ? b->nelem : -1, a ? a->nelem : -1);
  ds_mesh_destroy(&b);
  TCHECK(ds_mesh_read_gmsh(ctx, "cases/square.geo", 1, "set.h=0.1; gmsh.Mesh.MeshSizeFactor=1", &b) == DS_OK,
         "set.h: %s", ds_ctx_message(ctx));
  TCHECK(a && b && b->nelem > 3 * a->nelem, "set.h=0.1: %d elements vs %d", b ? b->nelem : -1, a ? a->nelem : -1);
  ds_mesh_destroy(&b);
  /* the set.* value must not leak into the next read (no Gmsh state kept) */
  TCHECK(ds_mesh_read_gmsh(ctx, "cases/square.geo", 1, NULL, &b) == DS_OK && a && b && b->nelem == a->nelem,
         "state leaked into the next read: %d vs %d elements", b ? b->nelem : -1, a ? a->nelem : -1);
  ds_mesh_destroy(&b);
  /* orient=-z flips every element of the open square */
  TCHECK(ds_mesh_read_gmsh(ctx, "cases/square.geo", 1, "orient=-z", &b) == DS_OK, "orient: %s", ds_ctx_message(ctx));
  int bad;
  if (b) {
    area(b, 0, &bad, NULL, NULL);
    TCHECK(bad == b->nelem, "orient=-z: %d of %d elements point down", bad, b->nelem);
  }
  ds_mesh_destroy(&b);
  ds_mesh_destroy(&a);
  /* radius through set.R */
  TCHECK(ds_mesh_read_gmsh(ctx, "cases/hemisphere.geo", 2, "set.R=5", &b) == DS_OK, "set.R: %s", ds_ctx_message(ctx));
  if (b) {
    double worst = 0;
    for (int i = 0; i < b->nnode; i++)
      worst = tmax(worst, fabs(norm3(b->x[i]) - 5));
    TFIG("set.R=5", "radius error / R", worst / 5, "<", 4e-15);
  }
  ds_mesh_destroy(&b);
  /* bad options */
  const char *badopts[] = {"colour=red", "size=-1", "orient=up", "unlabelled=maybe", "set.1x=2", "set.R=abc",
                           "gmsh.Mesh.NoSuchOption=3", "size", "raise=cubic", "set.R=0x10"};
  for (int i = 0; i < 10; i++) {
    int rc = ds_mesh_read_gmsh(ctx, "cases/square.geo", 1, badopts[i], &b);
    TCHECK(rc == DS_ERR_INPUT && !b, "option '%s' accepted (rc %d)", badopts[i], rc);
    TCHECK(strstr(ds_ctx_message(ctx), "cases/square.geo") != NULL, "option '%s': message %s", badopts[i],
           ds_ctx_message(ctx));
    if (i == 6)
      TCHECK(strstr(ds_ctx_message(ctx), "NoSuchOption") != NULL, "message %s", ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    ds_mesh_destroy(&b);
  }
}

int main(void)
{
  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx) != DS_OK)
    return 1;
  test_ref_nodes();
  test_square(ctx);
  test_hemisphere(ctx);
  test_msh_roundtrip(ctx);
  test_options(ctx);
  TCHECK(ds_ctx_alloc_live(ctx) == 0, "%ld allocations leaked", ds_ctx_alloc_live(ctx));
  ds_ctx_destroy(&ctx);
  return tdone();
}
