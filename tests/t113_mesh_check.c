/* tests/t113_mesh_check.c: mesh checks and reader failures: each bad mesh gives DS_ERR_INPUT with a message naming the file and the entity.
 *
 * Bad meshes made by editing generated meshes in memory (then ds_mesh_build + ds_mesh_check):
 *  - an element with reversed node order (inconsistent orientation, names both elements);
 *  - a P2 element folded by moving its mid-edge node to 1/5 of the edge (Jacobian < 0 at a corner: "inverted");
 *    at exactly the quarter point the Jacobian vanishes there ("degenerate");
 *  - an element with collinear corners ("degenerate", names the element and its corners);
 *  - a duplicated element, a non-manifold edge (a third element on an interior edge);
 *  - non-conforming meshes (shared edge with different mid-edge nodes; corner node used as an edge node) and
 *    out-of-range node indices, rejected by ds_mesh_build;
 *  - unlabelled boundary edges: error, warning or ignored per flag, with the count.
 * Bad files (MSH 2.2 written to /tmp, read with ds_mesh_read_gmsh): missing file, garbage, no triangles,
 * triangles of the wrong order, an unlabelled boundary edge (and unlabelled=warn accepting it), a duplicated
 * element, a non-manifold edge, a physical curve that is not a mesh edge, a Möbius strip (not orientable);
 * and one that is fine after orientation repair (one triangle listed clockwise).
 * Every message must contain the file name (or the mesh source) and the entity ("element N", "edge N", ...).
 */
#include "mesh/mesh.h"
#include "testutil.h"

#include <string.h>
#include <unistd.h>

static int contains(const char *msg, const char *a, const char *b)
{
  return strstr(msg, a) != NULL && (!b || strstr(msg, b) != NULL);
}

/* Expect rc == DS_ERR_INPUT and a message containing a, b and c (b, c may be NULL); print its first line;
 * clear the context. */
static void expect_input3(ds_ctx *ctx, int rc, const char *a, const char *b, const char *c, const char *what)
{
  const char *msg = ds_ctx_message(ctx);
  TCHECK(rc == DS_ERR_INPUT, "%s: rc %d (expected DS_ERR_INPUT): %s", what, rc, msg);
  TCHECK(contains(msg, a, b) && (!c || strstr(msg, c)), "%s: message lacks '%s' / '%s' / '%s': %s", what, a,
         b ? b : "", c ? c : "", msg);
  const char *nl = strchr(msg, '\n');
  printf("%-28s -> %.*s\n", what, nl ? (int)(nl - msg) : (int)strlen(msg), msg);
  ds_ctx_clear(ctx);
}

static void expect_input(ds_ctx *ctx, int rc, const char *a, const char *b, const char *what)
{
  expect_input3(ctx, rc, a, b, NULL, what);
}

static void test_memory_edits(ds_ctx *ctx)
{
  ds_mesh *m = NULL;
  char buf[64];

  /* reversed element: swap θ1 and θ2 of element 3 of a P2 rectangle */
  TCHECK(ds_mesh_rectangle(ctx, 2, 0, 2, 0, 1, 2, 2, &m) == DS_OK, "rectangle: %s", ds_ctx_message(ctx));
  TCHECK(ds_mesh_check(ctx, m) == DS_OK, "good mesh rejected: %s", ds_ctx_message(ctx));
  {
    const int perm[6] = {0, 2, 1, 5, 4, 3};
    int tmp[6], *en = m->elem + 3 * 6;
    for (int a = 0; a < 6; a++)
      tmp[a] = en[perm[a]];
    memcpy(en, tmp, sizeof tmp);
  }
  TCHECK(ds_mesh_build(ctx, m) == DS_OK, "rebuild: %s", ds_ctx_message(ctx));
  int rc = ds_mesh_check(ctx, m);
  const char *msg = ds_ctx_message(ctx);
  TCHECK(strstr(msg, "and 3 are") || strstr(msg, "elements 3 and"), "reversed element 3 not named: %s", msg);
  expect_input(ctx, rc, "inconsistently oriented", "rectangle", "reversed element");
  ds_mesh_destroy(&m);

  /* folded P2 element: element 0's bottom mid-edge node (local node 3) moved to 1/5 of the edge */
  TCHECK(ds_mesh_rectangle(ctx, 2, 0, 2, 0, 1, 2, 2, &m) == DS_OK, "rectangle");
  int mid = m->elem[3];
  m->x[mid][0] = 0.2 * 1.0;
  rc = ds_mesh_check(ctx, m);
  expect_input(ctx, rc, "element 0 is inverted", "X = (", "folded P2 element");
  m->x[mid][0] = 0.25 * 1.0; /* quarter point: J = 0 at the corner */
  rc = ds_mesh_check(ctx, m);
  expect_input(ctx, rc, "element 0 is degenerate", "theta = (0, 0)", "quarter-point element");
  ds_mesh_destroy(&m);

  /* collinear corners (P1, built from scratch) */
  TCHECK(ds_mesh_create(ctx, 1, 4, 2, "two triangles", &m) == DS_OK, "create");
  {
    const double x[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 2, 0}};
    const int el[6] = {0, 1, 2, 1, 3, 2};
    memcpy(m->x, x, sizeof x);
    memcpy(m->elem, el, sizeof el);
  }
  TCHECK(ds_mesh_build(ctx, m) == DS_OK, "build: %s", ds_ctx_message(ctx));
  rc = ds_mesh_check(ctx, m);
  expect_input(ctx, rc, "two triangles: element 1 is degenerate", "(-1, 2, 0)", "collinear corners");
  /* no labels at all: error / warning / ignore per flag */
  m->x[3][0] = 1.0;
  m->x[3][1] = 1.0;
  int nun = -1;
  rc = ds_mesh_check_ex(ctx, m, DS_MESH_CHECK_LABELS_ERROR, &nun);
  expect_input(ctx, rc, "boundary edge", "in no edge label", "unlabelled (error flag)");
  ds_ctx_set_log(ctx, NULL); /* the warning is expected */
  TCHECK(ds_mesh_check_ex(ctx, m, DS_MESH_CHECK_LABELS_WARN, &nun) == DS_OK && nun == 4, "warn: %d unlabelled", nun);
  ds_ctx_set_log(ctx, stderr);
  TCHECK(ds_mesh_check_ex(ctx, m, DS_MESH_CHECK_LABELS_IGNORE, &nun) == DS_OK && nun == 4, "ignore: %d", nun);
  TCHECK(ds_mesh_check_ex(ctx, m, 99, NULL) == DS_ERR_INPUT, "bad flags accepted");
  ds_ctx_clear(ctx);
  /* out-of-range node, repeated corner, corner used as an edge node */
  m->elem[4] = 7;
  expect_input(ctx, ds_mesh_build(ctx, m), "element 1", "outside 0..3", "node index out of range");
  m->elem[4] = 1;
  expect_input(ctx, ds_mesh_build(ctx, m), "element 1 is degenerate", "not distinct", "repeated corner");
  m->elem[4] = 3;
  ds_mesh_destroy(&m);

  /* duplicated element */
  TCHECK(ds_mesh_rectangle(ctx, 1, 0, 1, 0, 1, 2, 2, &m) == DS_OK, "rectangle");
  {
    int *el = ds_realloc(ctx, m->elem, (size_t)(m->nelem + 1) * 3, sizeof *el);
    TCHECK(el, "realloc");
    m->elem = el;
    memcpy(el + 3 * m->nelem, el + 3 * 2, 3 * sizeof *el);
    m->nelem++;
  }
  TCHECK(ds_mesh_build(ctx, m) == DS_OK, "build with a duplicate: %s", ds_ctx_message(ctx));
  rc = ds_mesh_check(ctx, m);
  snprintf(buf, sizeof buf, "elements 2 and %d are duplicates", m->nelem - 1);
  expect_input(ctx, rc, buf, "rectangle", "duplicated element");
  ds_mesh_destroy(&m);

  /* non-manifold edge: a third element on interior edge E */
  TCHECK(ds_mesh_rectangle(ctx, 1, 0, 1, 0, 1, 2, 2, &m) == DS_OK, "rectangle");
  int E = -1;
  for (int j = 0; j < m->nedge && E < 0; j++)
    if (m->edge_nelem[j] == 2)
      E = j;
  {
    int a = m->vert_node[m->edge_vert[E][0]], b = m->vert_node[m->edge_vert[E][1]];
    double(*x)[3] = ds_realloc(ctx, m->x, (size_t)m->nnode + 1, sizeof *x);
    int *el = ds_realloc(ctx, m->elem, (size_t)(m->nelem + 1) * 3, sizeof *el);
    TCHECK(x && el, "realloc");
    m->x = x;
    m->elem = el;
    x[m->nnode][0] = 0.5 * (x[a][0] + x[b][0]);
    x[m->nnode][1] = 0.5 * (x[a][1] + x[b][1]);
    x[m->nnode][2] = 1.0;
    el[3 * m->nelem] = a;
    el[3 * m->nelem + 1] = b;
    el[3 * m->nelem + 2] = m->nnode;
    m->nnode++;
    m->nelem++;
  }
  TCHECK(ds_mesh_build(ctx, m) == DS_OK, "build non-manifold: %s", ds_ctx_message(ctx));
  rc = ds_mesh_check(ctx, m);
  snprintf(buf, sizeof buf, "edge %d ((", E);
  expect_input(ctx, rc, buf, "non-manifold: shared by 3 elements", "non-manifold edge");
  ds_mesh_destroy(&m);

  /* non-conforming: the two triangles of a P2 cell with different diagonal mid nodes */
  TCHECK(ds_mesh_rectangle(ctx, 2, 0, 1, 0, 1, 1, 1, &m) == DS_OK, "rectangle");
  {
    double(*x)[3] = ds_realloc(ctx, m->x, (size_t)m->nnode + 1, sizeof *x);
    TCHECK(x, "realloc");
    m->x = x;
    x[m->nnode][0] = x[m->nnode][1] = 0.5;
    x[m->nnode][2] = 0;
    m->elem[6 + 3] = m->nnode; /* element 1 = (SW, NE, NW): local edge 0 is the diagonal */
    m->nnode++;
  }
  expect_input(ctx, ds_mesh_build(ctx, m), "elements 0 and 1 share edge", "not conforming", "non-conforming edge");
  ds_mesh_destroy(&m);
  TCHECK(ds_mesh_rectangle(ctx, 2, 0, 1, 0, 1, 1, 1, &m) == DS_OK, "rectangle");
  m->elem[6 + 3] = m->elem[1]; /* a corner node as element 1's mid-edge node */
  expect_input(ctx, ds_mesh_build(ctx, m), "is a corner of one element", "element 1, local node 3",
               "corner used as edge node");
  ds_mesh_destroy(&m);
}

/* ---- bad files -------------------------------------------------------------------------- */

static void write_file(const char *path, const char *text)
{
  FILE *f = fopen(path, "w");
  TCHECK(f, "cannot write %s", path);
  if (f) {
    fputs(text, f);
    fclose(f);
  }
}

#define MSH_HEAD "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"
#define MSH_NAMES                                                                                  \
  "$PhysicalNames\n5\n1 1 \"bottom\"\n1 2 \"right\"\n1 3 \"top\"\n1 4 \"left\"\n2 5 \"plate\"\n" \
  "$EndPhysicalNames\n"
#define MSH_NODES4 "$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n$EndNodes\n"
#define MSH_SIDES "1 1 2 1 1 1 2\n2 1 2 2 2 2 3\n3 1 2 3 3 3 4\n4 1 2 4 4 4 1\n"

static void test_files(ds_ctx *ctx)
{
  char p[256];
  const int pid = (int)getpid();
  ds_mesh *m = NULL;
  int rc;

  /* a good file first */
  snprintf(p, sizeof p, "/tmp/t113_%d_good.msh", pid);
  write_file(p, MSH_HEAD MSH_NAMES MSH_NODES4 "$Elements\n6\n" MSH_SIDES "5 2 2 5 1 1 2 3\n6 2 2 5 1 1 3 4\n"
                                                 "$EndElements\n");
  rc = ds_mesh_read_gmsh(ctx, p, 1, NULL, &m);
  TCHECK(rc == DS_OK && m && m->nelem == 2 && m->nnode == 4 && m->nlabel == 5, "good file: %s", ds_ctx_message(ctx));
  ds_mesh_destroy(&m);
  ds_ctx_clear(ctx);
  unlink(p);

  /* one triangle clockwise: repaired by orientation (the first element's side is kept on a tie) */
  snprintf(p, sizeof p, "/tmp/t113_%d_cw.msh", pid);
  write_file(p, MSH_HEAD MSH_NAMES MSH_NODES4 "$Elements\n6\n" MSH_SIDES "5 2 2 5 1 1 2 3\n6 2 2 5 1 1 4 3\n"
                                                 "$EndElements\n");
  rc = ds_mesh_read_gmsh(ctx, p, 1, NULL, &m);
  TCHECK(rc == DS_OK && m, "clockwise triangle: %s", ds_ctx_message(ctx));
  if (m) {
    int up = 0;
    for (int e = 0; e < m->nelem; e++) {
      const int *en = m->elem + 3 * e;
      double ux = m->x[en[1]][0] - m->x[en[0]][0], uy = m->x[en[1]][1] - m->x[en[0]][1];
      double vx = m->x[en[2]][0] - m->x[en[0]][0], vy = m->x[en[2]][1] - m->x[en[0]][1];
      up += ux * vy - uy * vx > 0;
    }
    TCHECK(up == 2, "clockwise triangle not repaired (%d of 2 up)", up);
  }
  ds_mesh_destroy(&m);
  ds_ctx_clear(ctx);
  unlink(p);

  /* missing file */
  snprintf(p, sizeof p, "/tmp/t113_%d_no_such_file.msh", pid);
  rc = ds_mesh_read_gmsh(ctx, p, 1, NULL, &m);
  TCHECK(!m, "missing file gave a mesh");
  expect_input(ctx, rc, p, "cannot open", "missing file");
  snprintf(p, sizeof p, "/tmp/t113_%d_no_such_file.geo", pid);
  expect_input(ctx, ds_mesh_read_gmsh(ctx, p, 2, NULL, &m), p, "cannot open", "missing .geo");

  /* garbage */
  snprintf(p, sizeof p, "/tmp/t113_%d_garbage.msh", pid);
  write_file(p, "$MeshFormat\nthis is not a mesh\n");
  expect_input(ctx, ds_mesh_read_gmsh(ctx, p, 1, NULL, &m), p, "Gmsh cannot read", "unreadable file");
  unlink(p);

  /* no triangles */
  snprintf(p, sizeof p, "/tmp/t113_%d_lines.msh", pid);
  write_file(p, MSH_HEAD MSH_NODES4 "$Elements\n1\n1 1 2 1 1 1 2\n$EndElements\n");
  expect_input(ctx, ds_mesh_read_gmsh(ctx, p, 1, NULL, &m), p, "no triangles", "no triangles");
  unlink(p);

  /* wrong order: a 6-node triangle read as k = 1 */
  snprintf(p, sizeof p, "/tmp/t113_%d_p2.msh", pid);
  write_file(p, MSH_HEAD "$Nodes\n6\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0.5 0 0\n5 0.5 0.5 0\n6 0 0.5 0\n$EndNodes\n"
                         "$Elements\n1\n7 9 2 1 1 1 2 3 4 5 6\n$EndElements\n");
  expect_input(ctx, ds_mesh_read_gmsh(ctx, p, 1, NULL, &m), p, "element 7 is a Triangle 6", "wrong order");
  TCHECK(ds_mesh_read_gmsh(ctx, p, 2, "unlabelled=ignore", &m) == DS_OK && m && m->order == 2, "P2 as k = 2: %s",
         ds_ctx_message(ctx));
  ds_mesh_destroy(&m);
  unlink(p);

  /* unlabelled boundary edge (only "left" defined) */
  snprintf(p, sizeof p, "/tmp/t113_%d_unlabelled.msh", pid);
  write_file(p, MSH_HEAD "$PhysicalNames\n2\n1 1 \"left\"\n2 2 \"plate\"\n$EndPhysicalNames\n" MSH_NODES4
                         "$Elements\n3\n1 1 2 1 4 4 1\n2 2 2 2 1 1 2 3\n3 2 2 2 1 1 3 4\n$EndElements\n");
  expect_input3(ctx, ds_mesh_read_gmsh(ctx, p, 1, NULL, &m), p, "boundary edge", "in no edge label",
               "unlabelled boundary edge");
  ds_ctx_set_log(ctx, NULL);
  rc = ds_mesh_read_gmsh(ctx, p, 1, "unlabelled=warn", &m);
  ds_ctx_set_log(ctx, stderr);
  int nun = -1;
  TCHECK(rc == DS_OK && m && ds_mesh_check_ex(ctx, m, DS_MESH_CHECK_LABELS_IGNORE, &nun) == DS_OK && nun == 3,
         "unlabelled=warn: rc %d, %d unlabelled: %s", rc, nun, ds_ctx_message(ctx));
  TCHECK(m && ds_mesh_label_find(m, "left") && ds_mesh_label_find(m, "left")->n == 1, "label left");
  ds_mesh_destroy(&m);
  ds_ctx_clear(ctx);
  unlink(p);

  /* duplicated element */
  snprintf(p, sizeof p, "/tmp/t113_%d_duplicate.msh", pid);
  write_file(p, MSH_HEAD MSH_NAMES MSH_NODES4 "$Elements\n7\n" MSH_SIDES
                                      "5 2 2 5 1 1 2 3\n6 2 2 5 1 1 3 4\n7 2 2 5 1 1 2 3\n$EndElements\n");
  expect_input(ctx, ds_mesh_read_gmsh(ctx, p, 1, NULL, &m), p, "elements 0 and 2 are duplicates", "duplicated element");
  unlink(p);

  /* non-manifold edge 1-3 (a fin out of the plane) */
  snprintf(p, sizeof p, "/tmp/t113_%d_fin.msh", pid);
  write_file(p, MSH_HEAD MSH_NAMES "$Nodes\n5\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0.5 0.5 1\n$EndNodes\n"
                                   "$Elements\n7\n" MSH_SIDES
                                   "5 2 2 5 1 1 2 3\n6 2 2 5 1 1 3 4\n7 2 2 5 1 1 3 5\n$EndElements\n");
  rc = ds_mesh_read_gmsh(ctx, p, 1, NULL, &m);
  TCHECK(strstr(ds_ctx_message(ctx), "(0, 0, 0)-(1, 1, 0)"), "non-manifold edge coordinates: %s", ds_ctx_message(ctx));
  expect_input(ctx, rc, p, "is non-manifold: shared by 3 elements (0 1 2)", "non-manifold edge");
  unlink(p);

  /* a physical curve that is not a mesh edge (the other diagonal) */
  snprintf(p, sizeof p, "/tmp/t113_%d_diagonal.msh", pid);
  write_file(p, MSH_HEAD MSH_NAMES MSH_NODES4 "$Elements\n7\n" MSH_SIDES
                                      "5 1 2 1 9 2 4\n6 2 2 5 1 1 2 3\n7 2 2 5 1 1 3 4\n$EndElements\n");
  expect_input3(ctx, ds_mesh_read_gmsh(ctx, p, 1, NULL, &m), p, "physical curve 'bottom'",
               "line element 5 (node tags 2-4) is not an edge", "curve not on mesh edges");
  unlink(p);

  /* Möbius strip: 3 squares, the last glued with a half twist */
  snprintf(p, sizeof p, "/tmp/t113_%d_moebius.msh", pid);
  {
    char text[4096];
    size_t w = 0;
    w += (size_t)snprintf(text + w, sizeof text - w, MSH_HEAD "$Nodes\n6\n");
    for (int i = 0; i < 6; i++) { /* nodes 1..3: v = +1 (t_i), 4..6: v = -1 (b_i), u = 2 pi i / 3 */
      double u = 2 * M_PI * (i % 3) / 3.0, v = i < 3 ? 1.0 : -1.0, r = 1 + 0.5 * v * cos(u / 2);
      w += (size_t)snprintf(text + w, sizeof text - w, "%d %.17g %.17g %.17g\n", i + 1, r * cos(u), r * sin(u),
                            0.5 * v * sin(u / 2));
    }
    /* squares (b_i, b_i+1, t_i+1, t_i), i = 0, 1, and (b_2, t_0, b_0, t_2) */
    w += (size_t)snprintf(text + w, sizeof text - w,
                          "$EndNodes\n$Elements\n6\n"
                          "1 2 2 1 1 4 5 2\n2 2 2 1 1 4 2 1\n3 2 2 1 1 5 6 3\n4 2 2 1 1 5 3 2\n"
                          "5 2 2 1 1 6 1 4\n6 2 2 1 1 6 4 3\n$EndElements\n");
    write_file(p, text);
  }
  expect_input(ctx, ds_mesh_read_gmsh(ctx, p, 1, "unlabelled=ignore", &m), p, "not orientable", "Moebius strip");
  unlink(p);
  TCHECK(m == NULL, "a failed read left a mesh");
}

int main(void)
{
  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx) != DS_OK)
    return 1;
  test_memory_edits(ctx);
  test_files(ctx);
  TCHECK(ds_ctx_alloc_live(ctx) == 0, "%ld allocations leaked", ds_ctx_alloc_live(ctx));
  ds_ctx_destroy(&ctx);
  return tdone();
}
