/* tests/t011_output.c: run-output writer (runtime/io/output.c): history.csv, solution.h5, solution.xdmf contents; I/O and input errors; SIGKILL between steps; restart append; the lock; links; the checkpoint reader and the history check; failing allocator.
 *
 * Checks:
 *   - a 2-element Triangle_6 mesh (9 nodes) with 3 steps of a vector node field "u" (unit m) and a scalar cell
 *     field "J" (no unit; step 2 also with a deformed "geometry", and a NaN monitor) in
 *     /tmp/deshell_t011_<pid>/run1 (a nested directory that ds_output_create must make):
 *       history.csv: the exact header, 3 rows, every number read back with strtod equal (==, NaN to NaN) to
 *       the value written: %.17g round-trips doubles exactly, so the tolerance is 0;
 *       solution.h5 through the HDF5 API: /mesh/geometry [9][3] f64 (unit m) and /mesh/topology [2][6] int equal
 *       to the input, /stepN/u [9][3], /stepN/J [2] equal (==, stored as f64), their "center" and "unit"
 *       attributes, the group attributes step, lambda, V and every other history column of the row, the root
 *       attributes columns and column_units; no other step groups;
 *       solution.xdmf: well-formed tags (a small tag-stack parser), a Temporal collection of 3 Uniform grids
 *       whose Time values are the steps, Triangle_6 topology, every HDF DataItem "solution.h5:/path" names a
 *       dataset of the h5 file whose shape equals the DataItem Dimensions, every history column a Center="Grid"
 *       attribute with its unit and the row's value (inline, the NaN as /nonfinite/nan); step 2's geometry is
 *       /step2/geometry;
 *   - unwritable or impossible directories (/proc/deshell_test, /proc/deshell_test/sub, /proc, a regular
 *     file) give DS_ERR_IO naming the directory or file; bad meshes, column names, units, fields and step
 *     order give DS_ERR_INPUT and leave the files unchanged and the writer usable;
 *   - a forked child writes steps 1 and 2 to run2 and is killed with SIGKILL before closing: history.csv has
 *     exactly 2 rows, solution.h5 opens and has /step1 and /step2 only, solution.xdmf lists exactly those 2
 *     steps and no solution.xdmf.tmp is left; after a partial row is appended by hand (a kill in the middle of
 *     a row), ds_output_open_append(last_step = 2) drops it, rebuilds an XDMF byte-identical to the killed
 *     run's, and step 3 continues: all three files then equal run1's byte for byte (history, XDMF) or in content
 *     (h5);
 *   - open_append(last_step = 1) on run1 cuts rows and groups 2, 3; a header or mesh mismatch is DS_ERR_INPUT,
 *     a damaged solution.h5 or a missing directory DS_ERR_IO, and a refused open_append changes nothing;
 *   - a second writer (create or open_append) on a directory held by a live writer is DS_ERR_IO and changes
 *     nothing (the .deshell.lock flock);
 *   - links: create over a directory whose history.csv, solution.h5, solution.xdmf, restart.bin and their
 *     temporaries are symbolic links replaces them by its own files and leaves every target unchanged;
 *     open_append refuses a linked history.csv or solution.h5 and a hard-linked history.csv; a linked lock
 *     file is refused before anything changes;
 *   - ds_output_read_checkpoint reads a checkpoint up to its size bound and refuses a larger one, a link and a
 *     FIFO (without blocking); ds_output_check_history accepts the row of the step with the same lambda and
 *     refuses another lambda, a missing step, a partial last row and a missing history.csv;
 *   - allocation-failure sweep over create, step, close, open_append, step, close: every injected failure
 *     returns DS_ERR_MEMORY, leaks nothing, and leaves no partial files (or temporaries) from a failed create.
 */
#include "core/ctx.h"
#include "io/output.h"
#include "testutil.h"

#include <errno.h>
#include <hdf5.h>
#include <signal.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <stdint.h>
#include <sys/wait.h>
#include <unistd.h>

#define NNODE 9
#define NELEM 2
#define NMON 2
#define NEXTRA 1

/* Two Triangle_6 elements on the unit square, slightly curved (z = x y / 3). Element 0: (0,0) (1,0) (1,1);
 * element 1: (0,0) (1,1) (0,1); mid-edge nodes 01, 12, 20. */
static const double X[NNODE * 3] = {
  0, 0, 0,          1, 0, 0,            1, 1, 1.0 / 3,   0, 1, 0,          0.5, 0, 0,
  1, 0.5, 1.0 / 6,  0.5, 0.5, 1.0 / 12, 0.5, 1, 1.0 / 6, 0, 0.5, 0};
static const int CONN[NELEM * 6] = {0, 1, 2, 4, 5, 6, 0, 2, 3, 6, 7, 8};
static const char *const MON[NMON] = {"w_apex", "stretch_max"};
static const char *const EXTRA[NEXTRA] = {"neg_eig"};
static const char HEADER[] = "step,lambda,V,w_apex,stretch_max,newton_its,wall_s,neg_eig";

static const char *const MON_UNITS[NMON] = {"m", "0.01 m"};
static const char *const EXTRA_UNITS[NEXTRA] = {"1"};
static const ds_output_columns COLS = {NMON, MON, MON_UNITS, NEXTRA, EXTRA, EXTRA_UNITS};
/* the per-step values after step, their units and whether they are integers (the history order) */
#define NVAL (4 + NMON + NEXTRA)
static const char *const VAL_NAMES[NVAL] = {"lambda", "V", "w_apex", "stretch_max", "newton_its", "wall_s", "neg_eig"};
static const char *const VAL_UNITS[NVAL] = {"1", "V", "m", "0.01 m", "1", "s", "1"};

static const ds_output_mesh MESH = {.nnode = NNODE, .x = X, .nelem = NELEM, .npe = 6, .conn = CONN, .unit = "m"};

/* The values of one step (variant 1: a second run of the same step after a restart). */
typedef struct stepdata {
  int step;
  double lambda, V, mon[NMON];
  int its;
  double wall, extra[NEXTRA];
  double u[NNODE][3], J[NELEM], geo[NNODE][3];
  int with_geo;
} stepdata;

static void make_step(int step, int variant, stepdata *s)
{
  double t = step + 0.37 * variant;
  s->step = step;
  s->lambda = t / 3.0;
  s->V = 1000.0 * t / 7.0 + 1e-9;
  s->mon[0] = -M_PI * t / 11.0;
  s->mon[1] = step == 2 ? NAN : 1.0 + exp(-t) * 1e-13; /* a non-finite per-step value in step 2 */
  s->its = 3 + step;
  s->wall = 0.1 * t + 1e-7 / 3.0;
  s->extra[0] = step - 1;
  for (int i = 0; i < NNODE; i++)
    for (int c = 0; c < 3; c++) {
      s->u[i][c] = sin(t + 0.1 * i + c) / 7.0;
      s->geo[i][c] = X[3 * i + c] + s->u[i][c];
    }
  for (int e = 0; e < NELEM; e++)
    s->J[e] = 1.0 + t * (e + 1) / 9.0;
  s->with_geo = step == 2;
}

static int write_step(ds_output *o, const stepdata *s)
{
  ds_output_field f[3] = {
    {.name = "u", .center = DS_OUTPUT_NODE, .ncomp = 3, .data = &s->u[0][0], .unit = "m"},
    {.name = "J", .center = DS_OUTPUT_CELL, .ncomp = 1, .data = s->J},
    {.name = "geometry", .center = DS_OUTPUT_NODE, .ncomp = 3, .data = &s->geo[0][0], .unit = "m"},
  };
  return ds_output_step(o, s->step, s->lambda, s->V, s->mon, s->its, s->wall, s->extra, s->with_geo ? 3 : 2, f);
}

/* ---- file helpers ---------------------------------------------------------------------------- */

static char *read_text(const char *path)
{
  FILE *f = fopen(path, "rb");
  if (!f)
    return NULL;
  size_t cap = 4096, n = 0;
  char *b = malloc(cap);
  size_t r;
  while (b && (r = fread(b + n, 1, cap - n - 1, f)) > 0) {
    n += r;
    if (cap - n - 1 == 0) {
      char *nb = realloc(b, 2 * cap);
      if (!nb) {
        free(b);
        b = NULL;
        break;
      }
      b = nb;
      cap *= 2;
    }
  }
  fclose(f);
  if (b)
    b[n] = '\0';
  return b;
}

static void join(char *buf, size_t n, const char *dir, const char *name)
{
  if ((size_t)snprintf(buf, n, "%s/%s", dir, name) >= n) {
    fprintf(stderr, "path too long\n");
    exit(2);
  }
}

static int exists(const char *dir, const char *name)
{
  char p[512];
  join(p, sizeof p, dir, name);
  struct stat st;
  return stat(p, &st) == 0;
}

static void remove_run(const char *dir) { ds_output_remove(dir); }

/* equal, NaN equal to NaN (a monitor may be NaN) */
static int same(double a, double b) { return a == b || (isnan(a) && isnan(b)); }

/* the per-step values of s in the order of VAL_NAMES */
static void step_values(const stepdata *s, double v[NVAL])
{
  const double w[NVAL] = {s->lambda, s->V, s->mon[0], s->mon[1], s->its, s->wall, s->extra[0]};
  memcpy(v, w, sizeof w);
}

/* ---- history.csv ----------------------------------------------------------------------------- */

/* Check history.csv in dir: the header and exactly n rows equal to s[0..n-1]. */
static void check_history(const char *dir, int n, const stepdata *s, const char *what)
{
  char p[512];
  join(p, sizeof p, dir, "history.csv");
  char *t = read_text(p);
  TCHECK(t, "%s: cannot read %s", what, p);
  if (!t)
    return;
  char *line = t, *nl = strchr(line, '\n');
  TCHECK(nl && (size_t)(nl - line) == strlen(HEADER) && strncmp(line, HEADER, strlen(HEADER)) == 0,
         "%s: header '%.*s', expected '%s'", what, nl ? (int)(nl - line) : 40, line, HEADER);
  int rows = 0;
  while (nl && nl[1]) {
    line = nl + 1;
    nl = strchr(line, '\n');
    TCHECK(nl, "%s: row %d not terminated", what, rows + 1);
    if (!nl)
      break;
    *nl = '\0';
    if (rows < n) {
      const stepdata *e = &s[rows];
      double want[3 + NMON + 2 + NEXTRA] = {e->step, e->lambda, e->V, e->mon[0], e->mon[1], e->its, e->wall,
                                            e->extra[0]};
      int ncol = 0;
      char *q = line;
      for (;;) {
        char *end;
        double v = strtod(q, &end);
        TCHECK(end != q && (*end == ',' || *end == '\0'), "%s: row %d column %d unparsable: '%s'", what, rows + 1,
               ncol, q);
        if (ncol < (int)(sizeof want / sizeof want[0]))
          TCHECK(same(v, want[ncol]), "%s: row %d column %d = %.17g, wrote %.17g (not an exact round trip)", what,
                 rows + 1, ncol, v, want[ncol]);
        ncol++;
        if (*end != ',')
          break;
        q = end + 1;
      }
      TCHECK(ncol == (int)(sizeof want / sizeof want[0]), "%s: row %d has %d columns", what, rows + 1, ncol);
    }
    rows++;
  }
  TCHECK(rows == n, "%s: %d history rows, expected %d", what, rows, n);
  free(t);
}

/* ---- solution.h5 ----------------------------------------------------------------------------- */

static int read_dset(hid_t f, const char *path, hid_t mtype, void *buf, int *rank, hsize_t dims[2])
{
  hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
  if (d < 0)
    return -1;
  hid_t sp = H5Dget_space(d);
  int ok = sp >= 0;
  *rank = ok ? H5Sget_simple_extent_ndims(sp) : -1;
  ok = ok && *rank >= 1 && *rank <= 2 && H5Sget_simple_extent_dims(sp, dims, NULL) >= 0;
  if (ok && *rank == 1)
    dims[1] = 1;
  ok = ok && (!buf || H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
  if (sp >= 0)
    H5Sclose(sp);
  H5Dclose(d);
  return ok ? 0 : -1;
}

static int read_attr(hid_t loc, const char *name, hid_t mtype, void *buf)
{
  hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  if (a < 0)
    return -1;
  int ok = H5Aread(a, mtype, buf) >= 0;
  H5Aclose(a);
  return ok ? 0 : -1;
}

static int read_string_attr(hid_t f, const char *path, const char *name, char *buf, size_t n)
{
  hid_t d = H5Oopen(f, path, H5P_DEFAULT);
  if (d < 0)
    return -1;
  hid_t ty = H5Tcopy(H5T_C_S1);
  int ok = ty >= 0 && H5Tset_size(ty, n) >= 0 && H5Aexists(d, name) > 0 && read_attr(d, name, ty, buf) == 0;
  buf[n - 1] = '\0';
  if (ty >= 0)
    H5Tclose(ty);
  H5Oclose(d);
  return ok ? 0 : -1;
}

static int read_center(hid_t f, const char *path, char *buf, size_t n)
{
  return read_string_attr(f, path, "center", buf, n);
}

/* the root attribute name: n variable-length strings equal to want[] */
static int check_strings(hid_t f, const char *name, int n, const char *const *want)
{
  hid_t a = H5Aopen(f, name, H5P_DEFAULT);
  if (a < 0)
    return -1;
  hid_t ty = H5Tcopy(H5T_C_S1), sp = H5Aget_space(a);
  char *v[16] = {0};
  int ok = n <= 16 && ty >= 0 && sp >= 0 && H5Tset_size(ty, H5T_VARIABLE) >= 0 &&
           H5Sget_simple_extent_npoints(sp) == n && H5Aread(a, ty, v) >= 0;
  for (int i = 0; ok && i < n; i++)
    ok = v[i] && strcmp(v[i], want[i]) == 0;
  if (sp >= 0 && ty >= 0)
    H5Dvlen_reclaim(ty, sp, H5P_DEFAULT, v);
  if (sp >= 0)
    H5Sclose(sp);
  if (ty >= 0)
    H5Tclose(ty);
  H5Aclose(a);
  return ok ? 0 : -1;
}

/* Check solution.h5 in dir: the mesh and exactly the n steps s[0..n-1], maxstep the largest step tried. */
static void check_h5(const char *dir, int n, const stepdata *s, int maxstep, const char *what)
{
  char p[512];
  join(p, sizeof p, dir, "solution.h5");
  hid_t f = H5Fopen(p, H5F_ACC_RDONLY, H5P_DEFAULT);
  TCHECK(f >= 0, "%s: H5Fopen %s failed", what, p);
  if (f < 0)
    return;
  double x[NNODE * 3], u[NNODE][3], J[NELEM], geo[NNODE][3];
  int conn[NELEM * 6], rank;
  hsize_t dims[2];
  TCHECK(read_dset(f, "/mesh/geometry", H5T_NATIVE_DOUBLE, x, &rank, dims) == 0 && rank == 2 && dims[0] == NNODE &&
             dims[1] == 3,
         "%s: /mesh/geometry missing or of wrong shape", what);
  TCHECK(memcmp(x, X, sizeof x) == 0, "%s: /mesh/geometry values differ", what);
  TCHECK(read_dset(f, "/mesh/topology", H5T_NATIVE_INT, conn, &rank, dims) == 0 && rank == 2 && dims[0] == NELEM &&
             dims[1] == 6,
         "%s: /mesh/topology missing or of wrong shape", what);
  TCHECK(memcmp(conn, CONN, sizeof conn) == 0, "%s: /mesh/topology values differ", what);
  {
    char u[16];
    TCHECK(read_string_attr(f, "/mesh/geometry", "unit", u, sizeof u) == 0 && strcmp(u, "m") == 0,
           "%s: /mesh/geometry unit", what);
    const char *names[NVAL + 1] = {"step"}, *units[NVAL + 1] = {"1"};
    for (int i = 0; i < NVAL; i++) {
      names[i + 1] = VAL_NAMES[i];
      units[i + 1] = VAL_UNITS[i];
    }
    TCHECK(check_strings(f, "columns", NVAL + 1, names) == 0, "%s: root attribute columns", what);
    TCHECK(check_strings(f, "column_units", NVAL + 1, units) == 0, "%s: root attribute column_units", what);
  }
  for (int k = 0; k < n; k++) {
    const stepdata *e = &s[k];
    char g[64], d[96], c[16];
    snprintf(g, sizeof g, "/step%d", e->step);
    hid_t gid = H5Gopen2(f, g, H5P_DEFAULT);
    TCHECK(gid >= 0, "%s: group %s missing", what, g);
    if (gid < 0)
      continue;
    int st = -1;
    double lam = NAN, V = NAN;
    TCHECK(read_attr(gid, "step", H5T_NATIVE_INT, &st) == 0 && st == e->step, "%s: %s attribute step = %d", what,
           g, st);
    TCHECK(read_attr(gid, "lambda", H5T_NATIVE_DOUBLE, &lam) == 0 && lam == e->lambda,
           "%s: %s attribute lambda = %.17g, expected %.17g", what, g, lam, e->lambda);
    TCHECK(read_attr(gid, "V", H5T_NATIVE_DOUBLE, &V) == 0 && V == e->V, "%s: %s attribute V = %.17g", what, g, V);
    double want[NVAL];
    step_values(e, want);
    for (int i = 0; i < NVAL; i++) {
      double v = -1;
      int iv = -1, isint = i == 4;
      int ok = isint ? read_attr(gid, VAL_NAMES[i], H5T_NATIVE_INT, &iv) == 0 && iv == e->its
                     : read_attr(gid, VAL_NAMES[i], H5T_NATIVE_DOUBLE, &v) == 0 && same(v, want[i]);
      TCHECK(ok, "%s: %s attribute %s = %.17g / %d, wrote %.17g", what, g, VAL_NAMES[i], v, iv, want[i]);
    }
    H5Gclose(gid);
    snprintf(d, sizeof d, "%s/u", g);
    TCHECK(read_dset(f, d, H5T_NATIVE_DOUBLE, u, &rank, dims) == 0 && rank == 2 && dims[0] == NNODE && dims[1] == 3,
           "%s: %s missing or of wrong shape", what, d);
    TCHECK(memcmp(u, e->u, sizeof u) == 0, "%s: %s values differ", what, d);
    TCHECK(read_center(f, d, c, sizeof c) == 0 && strcmp(c, "Node") == 0, "%s: %s center '%s'", what, d, c);
    TCHECK(read_string_attr(f, d, "unit", c, sizeof c) == 0 && strcmp(c, "m") == 0, "%s: %s unit '%s'", what, d, c);
    snprintf(d, sizeof d, "%s/J", g);
    TCHECK(read_dset(f, d, H5T_NATIVE_DOUBLE, J, &rank, dims) == 0 && rank == 1 && dims[0] == NELEM,
           "%s: %s missing or of wrong shape", what, d);
    TCHECK(memcmp(J, e->J, sizeof J) == 0, "%s: %s values differ", what, d);
    TCHECK(read_center(f, d, c, sizeof c) == 0 && strcmp(c, "Cell") == 0, "%s: %s center '%s'", what, d, c);
    TCHECK(read_string_attr(f, d, "unit", c, sizeof c) != 0, "%s: %s has a unit, none was given", what, d);
    snprintf(d, sizeof d, "%s/geometry", g);
    htri_t has = H5Lexists(f, d, H5P_DEFAULT);
    TCHECK(has == (e->with_geo ? 1 : 0), "%s: %s exists = %d", what, d, (int)has);
    if (e->with_geo) {
      TCHECK(read_dset(f, d, H5T_NATIVE_DOUBLE, geo, &rank, dims) == 0 && memcmp(geo, e->geo, sizeof geo) == 0,
             "%s: %s values differ", what, d);
    }
  }
  for (int st = 0; st <= maxstep + 1; st++) {
    int listed = 0;
    for (int k = 0; k < n; k++)
      listed |= s[k].step == st;
    char g[32];
    snprintf(g, sizeof g, "step%d", st);
    htri_t has = H5Lexists(f, g, H5P_DEFAULT);
    TCHECK(has == listed, "%s: /%s exists = %d, expected %d", what, g, (int)has, listed);
  }
  H5Fclose(f);
}

/* ---- solution.xdmf --------------------------------------------------------------------------- */

/* Minimal well-formedness: tags nest and close (declarations, comments and self-closing tags allowed). */
static int xml_balanced(const char *t)
{
  const char *stack[32];
  size_t len[32];
  int depth = 0;
  for (const char *p = strchr(t, '<'); p; p = strchr(p + 1, '<')) {
    if (p[1] == '?' || p[1] == '!')
      continue;
    const char *end = strchr(p, '>');
    if (!end)
      return 0;
    if (p[1] == '/') {
      size_t n = strcspn(p + 2, " >");
      if (depth == 0 || len[depth - 1] != n || strncmp(stack[depth - 1], p + 2, n) != 0)
        return 0;
      depth--;
    } else if (end[-1] != '/') {
      if (depth == 32)
        return 0;
      stack[depth] = p + 1;
      len[depth] = strcspn(p + 1, " />");
      depth++;
    }
  }
  return depth == 0;
}

static int count(const char *t, const char *s)
{
  int n = 0;
  for (const char *p = strstr(t, s); p; p = strstr(p + 1, s))
    n++;
  return n;
}

/* The value of the Center="Grid" attribute name in the grid text g (up to its </Grid>): inline XML, or a
 * reference to /nonfinite/<value>; *ok = 0 if it is missing or malformed. */
static double grid_value(const char *g, const char *name, const char *unit, int isint, int *ok)
{
  char key[128];
  snprintf(key, sizeof key, "<Attribute Name=\"%s\" AttributeType=\"Scalar\" Center=\"Grid\">\n", name);
  const char *a = strstr(g, key), *end = strstr(g, "</Grid>");
  *ok = 0;
  if (!a || (end && a > end))
    return NAN;
  a += strlen(key);
  char info[96];
  snprintf(info, sizeof info, "     <Information Name=\"unit\" Value=\"%s\"/>\n", unit);
  if (strncmp(a, info, strlen(info)) != 0)
    return NAN;
  a += strlen(info);
  const char *xml = isint ? "     <DataItem Dimensions=\"1\" NumberType=\"Int\" Precision=\"4\" Format=\"XML\">"
                          : "     <DataItem Dimensions=\"1\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">";
  const char *hdf = "     <DataItem Dimensions=\"1\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
                    "solution.h5:/nonfinite/";
  char *e;
  double v = NAN;
  if (strncmp(a, xml, strlen(xml)) == 0) {
    v = strtod(a + strlen(xml), &e);
    *ok = *e == '<' && (!isint || v == (int)v) && isfinite(v);
  } else if (!isint && strncmp(a, hdf, strlen(hdf)) == 0) {
    a += strlen(hdf);
    *ok = 1;
    if (strncmp(a, "nan<", 4) == 0)
      v = NAN;
    else if (strncmp(a, "inf<", 4) == 0)
      v = INFINITY;
    else if (strncmp(a, "-inf<", 5) == 0)
      v = -INFINITY;
    else
      *ok = 0;
  }
  return v;
}

/* Check solution.xdmf in dir: exactly the n steps s[0..n-1] with valid references into solution.h5, Time =
 * step, the per-step values as Center="Grid" attributes, units.
 * Returns the text (malloc'ed) for further comparisons, or NULL. */
static char *check_xdmf(const char *dir, int n, const stepdata *s, const char *what)
{
  char p[512];
  join(p, sizeof p, dir, "solution.xdmf");
  char *t = read_text(p);
  TCHECK(t, "%s: cannot read %s", what, p);
  if (!t)
    return NULL;
  TCHECK(xml_balanced(t), "%s: solution.xdmf is not well-formed", what);
  TCHECK(strstr(t, "<Xdmf Version=\"3.0\"") && count(t, "GridType=\"Collection\" CollectionType=\"Temporal\"") == 1,
         "%s: no temporal collection", what);
  TCHECK(count(t, "GridType=\"Uniform\"") == n, "%s: %d Uniform grids, expected %d", what,
         count(t, "GridType=\"Uniform\""), n);
  TCHECK(count(t, "TopologyType=\"Triangle_6\" NumberOfElements=\"2\"") == n, "%s: topology", what);
  int k = 0;
  for (const char *q = strstr(t, "<Time Value=\""); q; q = strstr(q + 1, "<Time Value=\""), k++) {
    char *e;
    double v = strtod(q + 13, &e);
    TCHECK(k < n && v == s[k].step && *e == '"', "%s: grid %d Time %.17g, expected the step %d", what, k, v,
           k < n ? s[k].step : -1);
    /* the grid's per-step values */
    int ok;
    double st = grid_value(q, "step", "1", 1, &ok);
    TCHECK(k < n && ok && st == s[k].step, "%s: grid %d value step", what, k);
    double want[NVAL];
    if (k < n)
      step_values(&s[k], want);
    for (int i = 0; i < NVAL && k < n; i++) {
      double v = grid_value(q, VAL_NAMES[i], VAL_UNITS[i], i == 4, &ok);
      TCHECK(ok && same(v, want[i]), "%s: grid %d value %s = %.17g (ok %d), wrote %.17g", what, k, VAL_NAMES[i], v,
             ok, want[i]);
    }
  }
  TCHECK(k == n, "%s: %d Time values", what, k);
  TCHECK(count(t, "Center=\"Grid\"") == n * (NVAL + 1), "%s: %d per-step values, expected %d", what,
         count(t, "Center=\"Grid\""), n * (NVAL + 1));
  int ngeo = 0, nref = 0, nxml = 0;
  for (int i = 0; i < n; i++) {
    char g[80];
    snprintf(g, sizeof g, "solution.h5:/step%d/geometry<", s[i].step);
    TCHECK(count(t, g) == s[i].with_geo, "%s: step %d geometry reference", what, s[i].step);
    ngeo += s[i].with_geo;
    snprintf(g, sizeof g, "<Grid Name=\"step%d\"", s[i].step);
    TCHECK(count(t, g) == 1, "%s: grid of step %d missing", what, s[i].step);
  }
  TCHECK(count(t, "solution.h5:/mesh/geometry<") == n - ngeo, "%s: reference geometry references", what);
  TCHECK(count(t, "<Geometry GeometryType=\"XYZ\">\n     <Information Name=\"unit\" Value=\"m\"/>\n") == n,
         "%s: geometry units", what);
  TCHECK(count(t, "Center=\"Node\">\n     <Information Name=\"unit\" Value=\"m\"/>\n") == n &&
             count(t, "Center=\"Cell\">\n     <DataItem") == n,
         "%s: field units (u in m, J without)", what);
  join(p, sizeof p, dir, "solution.h5");
  hid_t f = H5Fopen(p, H5F_ACC_RDONLY, H5P_DEFAULT);
  TCHECK(f >= 0, "%s: cannot open %s", what, p);
  for (const char *q = strstr(t, "<DataItem "); q && f >= 0; q = strstr(q + 1, "<DataItem "), nref++) {
    const char *gt = strchr(q, '>'), *dim = strstr(q, "Dimensions=\"");
    const char *lt = gt ? strchr(gt, '<') : NULL;
    const char *fmt = strstr(q, "Format=\"");
    TCHECK(gt && lt && dim && dim < gt && fmt && fmt < gt, "%s: DataItem %d malformed", what, nref);
    if (!(gt && lt && dim && dim < gt && fmt && fmt < gt))
      break;
    if (strncmp(fmt, "Format=\"XML\"", 12) == 0) { /* a per-step value (checked above) */
      nxml++;
      continue;
    }
    TCHECK(strncmp(fmt, "Format=\"HDF\"", 12) == 0, "%s: DataItem %d neither XML nor HDF", what, nref);
    char ref[256];
    snprintf(ref, sizeof ref, "%.*s", (int)(lt - gt - 1), gt + 1);
    char *colon = strchr(ref, ':');
    TCHECK(colon && strncmp(ref, "solution.h5:/", 13) == 0, "%s: DataItem reference '%s' not solution.h5:/...",
           what, ref);
    if (!colon)
      continue;
    const char *path = colon + 1;
    /* every component must exist (H5Lexists needs the parents to exist) */
    char part[256];
    int ok = 1;
    for (const char *c = strchr(path + 1, '/');; c = strchr(c + 1, '/')) {
      size_t m = c ? (size_t)(c - path) : strlen(path);
      snprintf(part, sizeof part, "%.*s", (int)m, path);
      ok = ok && H5Lexists(f, part, H5P_DEFAULT) > 0;
      if (!c)
        break;
    }
    TCHECK(ok, "%s: DataItem path %s does not exist in solution.h5", what, path);
    if (!ok)
      continue;
    int rank;
    hsize_t dims[2];
    long d0 = -1, d1 = 1;
    char *e;
    d0 = strtol(dim + 12, &e, 10);
    int xrank = 1;
    if (*e == ' ') {
      d1 = strtol(e + 1, &e, 10);
      xrank = 2;
    }
    double nf = 0;
    TCHECK(read_dset(f, path, H5T_NATIVE_DOUBLE, strncmp(path, "/nonfinite/", 11) == 0 ? &nf : NULL, &rank, dims) ==
                   0 && rank == xrank && dims[0] == (hsize_t)d0 && dims[1] == (hsize_t)d1,
           "%s: %s: Dimensions %ld %ld do not match the dataset", what, path, d0, d1);
    if (strncmp(path, "/nonfinite/", 11) == 0)
      TCHECK(strcmp(path + 11, isnan(nf) ? "nan" : nf > 0 ? "inf" : "-inf") == 0, "%s: %s holds %g", what, path, nf);
  }
  if (f >= 0)
    H5Fclose(f);
  /* per grid: topology, geometry, u, J, and the values */
  TCHECK(nref == n * (4 + NVAL + 1), "%s: %d DataItems, expected %d", what, nref, n * (4 + NVAL + 1));
  int nnonfinite = 0;
  for (int i = 0; i < n; i++)
    nnonfinite += !isfinite(s[i].mon[0]) + !isfinite(s[i].mon[1]);
  TCHECK(nxml == n * (NVAL + 1) - nnonfinite, "%s: %d inline values, expected %d", what, nxml,
         n * (NVAL + 1) - nnonfinite);
  TCHECK(count(t, "AttributeType=\"Vector\" Center=\"Node\"") == n &&
             count(t, "AttributeType=\"Scalar\" Center=\"Cell\"") == n,
         "%s: attribute types/centers", what);
  return t;
}

/* ---- tests ----------------------------------------------------------------------------------- */

static void test_run(ds_ctx *ctx, const char *run1, stepdata s[3])
{
  ds_output *o = NULL;
  int rc = ds_output_create(ctx, run1, &MESH, &COLS, &o);
  TCHECK(rc == DS_OK && o, "create %s: %d %s", run1, rc, ds_ctx_message(ctx));
  if (rc != DS_OK)
    return;
  check_history(run1, 0, s, "after create");
  free(check_xdmf(run1, 0, s, "after create"));
  check_h5(run1, 0, s, 0, "after create");
  for (int i = 0; i < 3; i++) {
    rc = write_step(o, &s[i]);
    TCHECK(rc == DS_OK, "step %d: %d %s", s[i].step, rc, ds_ctx_message(ctx));
  }
  rc = ds_output_close(&o);
  TCHECK(rc == DS_OK && !o, "close: %d %s", rc, ds_ctx_message(ctx));
  TCHECK(ds_output_close(&o) == DS_OK && ds_output_close(NULL) == DS_OK, "close is NULL-safe");
  check_history(run1, 3, s, "run1");
  check_h5(run1, 3, s, 3, "run1");
  free(check_xdmf(run1, 3, s, "run1"));
  printf("  ok  run1: 3 steps, history / h5 / xdmf checked\n");
}

static void test_errors(ds_ctx *ctx, const char *base, const stepdata s[3])
{
  ds_output *o = NULL;
  static const char *const bad_dirs[] = {"/proc/deshell_test", "/proc/deshell_test/sub", "/proc"};
  for (size_t i = 0; i < sizeof bad_dirs / sizeof bad_dirs[0]; i++) {
    int rc = ds_output_create(ctx, bad_dirs[i], &MESH, &COLS, &o);
    TCHECK(rc == DS_ERR_IO && !o && strstr(ds_ctx_message(ctx), bad_dirs[i]),
           "create in %s: status %d (expected DS_ERR_IO), message: %s", bad_dirs[i], rc, ds_ctx_message(ctx));
    printf("  ok  %s -> %s: %.*s\n", bad_dirs[i], ds_status_name(rc), (int)strcspn(ds_ctx_message(ctx), "\n"),
           ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
  }
  char file[512];
  join(file, sizeof file, base, "a_file");
  FILE *fp = fopen(file, "w");
  if (fp)
    fclose(fp);
  int rc = ds_output_create(ctx, file, &MESH, &COLS, &o);
  TCHECK(rc == DS_ERR_IO && strstr(ds_ctx_message(ctx), file), "create in a regular file: %d %s", rc,
         ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  unlink(file);

  /* bad meshes and names: DS_ERR_INPUT before anything is written */
  char dir[512];
  join(dir, sizeof dir, base, "bad");
  ds_output_mesh m = MESH;
  m.npe = 4;
  TCHECK(ds_output_create(ctx, dir, &m, &COLS, &o) == DS_ERR_INPUT, "npe = 4 accepted");
  ds_ctx_clear(ctx);
  int conn[NELEM * 6];
  memcpy(conn, CONN, sizeof conn);
  conn[7] = NNODE;
  m = MESH;
  m.conn = conn;
  TCHECK(ds_output_create(ctx, dir, &m, &COLS, &o) == DS_ERR_INPUT, "node index 9 accepted");
  ds_ctx_clear(ctx);
  const char *const bad1[] = {"a,b"}, *const bad2[] = {"x", "x"}, *const bad3[] = {"lambda"}, *const bad4[] = {""};
  const char *const *bads[] = {bad1, bad2, bad3, bad4};
  int nbad[] = {1, 2, 1, 1};
  for (int i = 0; i < 4; i++) {
    const ds_output_columns bc = {nbad[i], bads[i], NULL, 0, NULL, NULL};
    TCHECK(ds_output_create(ctx, dir, &MESH, &bc, &o) == DS_ERR_INPUT && !o, "bad column names %d accepted", i);
    ds_ctx_clear(ctx);
  }
  const char *const bad_units[NMON] = {"m", "a<b"};
  const ds_output_columns bu = {NMON, MON, bad_units, NEXTRA, EXTRA, EXTRA_UNITS};
  TCHECK(ds_output_create(ctx, dir, &MESH, &bu, &o) == DS_ERR_INPUT && !o && strstr(ds_ctx_message(ctx), "a<b"),
         "a unit with '<' accepted: %s", ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  m = MESH;
  m.unit = "";
  TCHECK(ds_output_create(ctx, dir, &m, &COLS, &o) == DS_ERR_INPUT && !o, "an empty mesh unit accepted");
  ds_ctx_clear(ctx);
  TCHECK(!exists(base, "bad"), "a failed create made the directory");

  /* bad fields and step order on a live writer: nothing changes, the writer stays usable */
  rc = ds_output_create(ctx, dir, &MESH, &COLS, &o);
  TCHECK(rc == DS_OK, "create %s: %s", dir, ds_ctx_message(ctx));
  if (rc != DS_OK)
    return;
  TCHECK(write_step(o, &s[1]) == DS_OK, "step 2");
  const stepdata *e = &s[2];
  ds_output_field good = {.name = "u", .center = DS_OUTPUT_NODE, .ncomp = 3, .data = &e->u[0][0]};
  ds_output_field bad[] = {
    {.name = "u", .center = DS_OUTPUT_NODE, .ncomp = 2, .data = &e->u[0][0]},
    {.name = "u", .center = 7, .ncomp = 3, .data = &e->u[0][0]},
    {.name = "a/b", .center = DS_OUTPUT_NODE, .ncomp = 3, .data = &e->u[0][0]},
    {.name = "a\"b", .center = DS_OUTPUT_NODE, .ncomp = 3, .data = &e->u[0][0]},
    {.name = "geometry", .center = DS_OUTPUT_NODE, .ncomp = 1, .data = &e->u[0][0]},
    {.name = "u", .center = DS_OUTPUT_NODE, .ncomp = 3, .data = NULL},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    rc = ds_output_step(o, 3, e->lambda, e->V, e->mon, e->its, e->wall, e->extra, 1, &bad[i]);
    TCHECK(rc == DS_ERR_INPUT, "bad field %zu: status %d", i, rc);
    ds_ctx_clear(ctx);
  }
  ds_output_field twice[2] = {good, good};
  TCHECK(ds_output_step(o, 3, e->lambda, e->V, e->mon, e->its, e->wall, e->extra, 2, twice) == DS_ERR_INPUT,
         "a field given twice accepted");
  ds_ctx_clear(ctx);
  TCHECK(ds_output_step(o, 2, e->lambda, e->V, e->mon, e->its, e->wall, e->extra, 1, &good) == DS_ERR_INPUT,
         "repeated step accepted");
  ds_ctx_clear(ctx);
  TCHECK(ds_output_step(o, 3, NAN, e->V, e->mon, e->its, e->wall, e->extra, 1, &good) == DS_ERR_INPUT,
         "lambda NaN accepted");
  ds_ctx_clear(ctx);
  TCHECK(ds_output_step(o, 3, e->lambda, e->V, NULL, e->its, e->wall, e->extra, 1, &good) == DS_ERR_INPUT,
         "NULL monitors accepted");
  ds_ctx_clear(ctx);
  check_history(dir, 1, &s[1], "after bad steps");
  free(check_xdmf(dir, 1, &s[1], "after bad steps"));
  /* a second writer on the same directory is refused and changes nothing */
  ds_output *o2 = NULL;
  rc = ds_output_create(ctx, dir, &MESH, &COLS, &o2);
  TCHECK(rc == DS_ERR_IO && !o2 && strstr(ds_ctx_message(ctx), "another writer"), "second writer (create): %d %s",
         rc, ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  rc = ds_output_open_append(ctx, dir, &MESH, &COLS, 2, &o2);
  TCHECK(rc == DS_ERR_IO && !o2 && strstr(ds_ctx_message(ctx), "another writer"),
         "second writer (open_append): %d %s", rc, ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  check_history(dir, 1, &s[1], "after a refused second writer");
  free(check_xdmf(dir, 1, &s[1], "after a refused second writer"));
  /* a step without fields: only a history row */
  TCHECK(ds_output_step(o, 3, e->lambda, e->V, e->mon, e->its, e->wall, e->extra, 0, NULL) == DS_OK,
         "step without fields: %s", ds_ctx_message(ctx));
  TCHECK(ds_output_close(&o) == DS_OK, "close: %s", ds_ctx_message(ctx));
  stepdata two[2] = {s[1], s[2]};
  check_history(dir, 2, two, "after a step without fields");
  free(check_xdmf(dir, 1, &s[1], "after a step without fields"));
  check_h5(dir, 1, &s[1], 3, "after a step without fields");
  remove_run(dir);
  printf("  ok  input errors are DS_ERR_INPUT and change nothing\n");
}

static void test_kill_restart(ds_ctx *ctx, const char *run1, const char *run2, stepdata s[3])
{
  int pfd[2];
  if (pipe(pfd) != 0) {
    TCHECK(0, "pipe: %s", strerror(errno));
    return;
  }
  fflush(NULL);
  pid_t pid = fork();
  if (pid < 0) {
    TCHECK(0, "fork: %s", strerror(errno));
    return;
  }
  if (pid == 0) {
    close(pfd[0]);
    ds_ctx *c = NULL;
    ds_output *o = NULL;
    char ok = 'F';
    if (ds_ctx_create(&c) == DS_OK && ds_output_create(c, run2, &MESH, &COLS, &o) == DS_OK &&
        write_step(o, &s[0]) == DS_OK && write_step(o, &s[1]) == DS_OK)
      ok = 'K';
    else if (c)
      fprintf(stderr, "child: %s\n", ds_ctx_message(c));
    if (write(pfd[1], &ok, 1) != 1)
      _exit(3);
    for (;;)
      pause();   /* killed here, with the writer still open */
  }
  close(pfd[1]);
  char b = 0;
  ssize_t r = read(pfd[0], &b, 1);
  close(pfd[0]);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  TCHECK(r == 1 && b == 'K', "child did not write its 2 steps");
  TCHECK(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL, "child not killed by SIGKILL (status %d)", status);

  check_history(run2, 2, s, "after SIGKILL");
  check_h5(run2, 2, s, 3, "after SIGKILL");
  char *x_killed = check_xdmf(run2, 2, s, "after SIGKILL");
  TCHECK(!exists(run2, "solution.xdmf.tmp"), "solution.xdmf.tmp left behind");
  printf("  ok  SIGKILL after 2 steps: history 2 rows, h5 /step1 /step2, xdmf 2 grids\n");

  /* a kill in the middle of a row: a partial last line */
  char p[512];
  join(p, sizeof p, run2, "history.csv");
  FILE *fp = fopen(p, "a");
  if (fp) {
    fputs("3,1.0000000000000", fp);
    fclose(fp);
  }
  ds_output *o = NULL;
  int rc = ds_output_open_append(ctx, run2, &MESH, &COLS, 2, &o);
  TCHECK(rc == DS_OK, "open_append: %d %s", rc, ds_ctx_message(ctx));
  if (rc != DS_OK) {
    free(x_killed);
    return;
  }
  check_history(run2, 2, s, "after open_append");
  join(p, sizeof p, run2, "solution.xdmf");
  char *x_re = read_text(p);
  TCHECK(x_killed && x_re && strcmp(x_killed, x_re) == 0, "rebuilt XDMF differs from the killed run's");
  free(x_re);
  free(x_killed);
  TCHECK(ds_output_step(o, 2, 1, 1, s[1].mon, 1, 1, s[1].extra, 0, NULL) == DS_ERR_INPUT,
         "step 2 accepted after open_append(last_step = 2)");
  ds_ctx_clear(ctx);
  rc = write_step(o, &s[2]);
  TCHECK(rc == DS_OK, "step 3 after restart: %s", ds_ctx_message(ctx));
  TCHECK(ds_output_close(&o) == DS_OK, "close: %s", ds_ctx_message(ctx));
  check_history(run2, 3, s, "restarted run");
  check_h5(run2, 3, s, 3, "restarted run");
  free(check_xdmf(run2, 3, s, "restarted run"));
  static const char *const same[] = {"history.csv", "solution.xdmf"};
  for (int i = 0; i < 2; i++) {
    char p1[512], p2[512];
    join(p1, sizeof p1, run1, same[i]);
    join(p2, sizeof p2, run2, same[i]);
    char *a = read_text(p1), *c = read_text(p2);
    TCHECK(a && c && strcmp(a, c) == 0, "%s of the restarted run differs from the uninterrupted run's", same[i]);
    free(a);
    free(c);
  }
  printf("  ok  restart after step 2 (partial row dropped) continues with step 3; files equal run1's\n");
}

static void test_truncate(ds_ctx *ctx, const char *run1, const stepdata s[3])
{
  char p[512];
  join(p, sizeof p, run1, "history.csv");
  char *before = read_text(p);
  ds_output *o = NULL;
  /* header mismatch: DS_ERR_INPUT, nothing changed */
  const char *const other[NMON] = {"w_apex", "stretch_min"};
  const ds_output_columns oc = {NMON, other, MON_UNITS, NEXTRA, EXTRA, EXTRA_UNITS};
  int rc = ds_output_open_append(ctx, run1, &MESH, &oc, 1, &o);
  TCHECK(rc == DS_ERR_INPUT && !o && strstr(ds_ctx_message(ctx), "history.csv:1"), "header mismatch: %d %s", rc,
         ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  const ds_output_columns nc = {NMON, MON, MON_UNITS, 0, NULL, NULL};
  rc = ds_output_open_append(ctx, run1, &MESH, &nc, 1, &o);
  TCHECK(rc == DS_ERR_INPUT && !o, "missing extra column accepted: %d", rc);
  ds_ctx_clear(ctx);
  /* mesh mismatch */
  double x[NNODE * 3];
  memcpy(x, X, sizeof x);
  x[13] += 1e-15;
  ds_output_mesh m = MESH;
  m.x = x;
  rc = ds_output_open_append(ctx, run1, &m, &COLS, 1, &o);
  TCHECK(rc == DS_ERR_INPUT && !o && strstr(ds_ctx_message(ctx), "node 4"), "mesh mismatch: %d %s", rc,
         ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  char *after = read_text(p);
  TCHECK(before && after && strcmp(before, after) == 0, "a refused open_append changed history.csv");
  free(before);
  free(after);
  check_h5(run1, 3, s, 3, "after refused open_append");

  /* cut after step 1 (mesh taken from the file), then redo step 2 with other values */
  rc = ds_output_open_append(ctx, run1, NULL, &COLS, 1, &o);
  TCHECK(rc == DS_OK, "open_append(1): %d %s", rc, ds_ctx_message(ctx));
  if (rc != DS_OK)
    return;
  check_history(run1, 1, s, "cut after step 1");
  check_h5(run1, 1, s, 3, "cut after step 1");
  free(check_xdmf(run1, 1, s, "cut after step 1"));
  stepdata redo[2] = {s[0]};
  make_step(2, 1, &redo[1]);
  rc = write_step(o, &redo[1]);
  TCHECK(rc == DS_OK, "redo step 2: %s", ds_ctx_message(ctx));
  TCHECK(ds_output_close(&o) == DS_OK, "close: %s", ds_ctx_message(ctx));
  check_history(run1, 2, redo, "redone step 2");
  check_h5(run1, 2, redo, 3, "redone step 2");
  free(check_xdmf(run1, 2, redo, "redone step 2"));
  /* last_step = -1 keeps nothing */
  rc = ds_output_open_append(ctx, run1, &MESH, &COLS, -1, &o);
  TCHECK(rc == DS_OK, "open_append(-1): %s", ds_ctx_message(ctx));
  TCHECK(ds_output_close(&o) == DS_OK, "close");
  check_history(run1, 0, s, "cut to nothing");
  check_h5(run1, 0, s, 3, "cut to nothing");
  free(check_xdmf(run1, 0, s, "cut to nothing"));
  /* a damaged solution.h5: DS_ERR_IO naming it, history.csv unchanged */
  join(p, sizeof p, run1, "history.csv");
  before = read_text(p);
  char h5[512];
  join(h5, sizeof h5, run1, "solution.h5");
  FILE *fp = fopen(h5, "w");
  if (fp) {
    fputs("not an HDF5 file\n", fp);
    fclose(fp);
  }
  rc = ds_output_open_append(ctx, run1, &MESH, &COLS, -1, &o);
  TCHECK(rc == DS_ERR_IO && !o && strstr(ds_ctx_message(ctx), h5), "append to a damaged h5: %d %s", rc,
         ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  after = read_text(p);
  TCHECK(before && after && strcmp(before, after) == 0, "a refused open_append changed history.csv");
  free(before);
  free(after);
  /* missing directory */
  char gone[512];
  join(gone, sizeof gone, run1, "missing");
  rc = ds_output_open_append(ctx, gone, &MESH, &COLS, 0, &o);
  TCHECK(rc == DS_ERR_IO && strstr(ds_ctx_message(ctx), gone), "append to a missing directory: %d %s", rc,
         ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  printf("  ok  open_append cuts rows and groups, refuses mismatched headers and meshes\n");
}

/* ---- links, the lock, the checkpoint reader, the history check ------------------------------- */

static void write_file(const char *path, const char *text)
{
  FILE *fp = fopen(path, "w");
  if (fp) {
    fputs(text, fp);
    fclose(fp);
  }
}

static int is_regular_nolink(const char *dir, const char *name)
{
  char p[512];
  join(p, sizeof p, dir, name);
  struct stat st;
  return lstat(p, &st) == 0 && S_ISREG(st.st_mode);
}

/* A writer never follows a link in its directory: create replaces links (history.csv, solution.h5,
 * solution.xdmf, restart.bin and the temporaries) by its own files and leaves their targets alone;
 * open_append refuses a linked history.csv or solution.h5 and a hard-linked history.csv; a linked lock
 * file is refused before anything changes. */
static void test_links(ds_ctx *ctx, const char *base, const stepdata s[3])
{
  char dir[512], victim[512], p[600], t[600];
  join(dir, sizeof dir, base, "links");
  join(victim, sizeof victim, base, "victim");
  static const char *const names[] = {"history.csv",     "solution.h5",     "solution.xdmf",  "restart.bin",
                                      "history.csv.tmp", "solution.h5.tmp", "solution.xdmf.tmp", "restart.bin.tmp"};
  const int nn = (int)(sizeof names / sizeof names[0]);
  mkdir(dir, 0777);
  for (int i = 0; i < nn; i++) {
    snprintf(t, sizeof t, "%s.%d", victim, i);
    write_file(t, "victim\n");
    join(p, sizeof p, dir, names[i]);
    TCHECK(symlink(t, p) == 0, "symlink %s: %s", p, strerror(errno));
  }
  ds_output *o = NULL;
  int rc = ds_output_create(ctx, dir, &MESH, &COLS, &o);
  TCHECK(rc == DS_OK, "create over links: %d %s", rc, ds_ctx_message(ctx));
  if (rc == DS_OK) {
    TCHECK(write_step(o, &s[0]) == DS_OK, "step over links: %s", ds_ctx_message(ctx));
    TCHECK(ds_output_checkpoint(o, "ck", 2) == DS_OK, "checkpoint over a link: %s", ds_ctx_message(ctx));
    TCHECK(ds_output_close(&o) == DS_OK, "close: %s", ds_ctx_message(ctx));
  }
  ds_ctx_clear(ctx);
  for (int i = 0; i < nn; i++) {
    snprintf(t, sizeof t, "%s.%d", victim, i);
    char *v = read_text(t);
    TCHECK(v && strcmp(v, "victim\n") == 0, "the target of a linked %s was changed", names[i]);
    free(v);
    if (i < 4)
      TCHECK(is_regular_nolink(dir, names[i]), "%s is not a regular file of the writer's", names[i]);
    else
      TCHECK(!exists(dir, names[i]), "%s is still there", names[i]);
  }
  check_history(dir, 1, s, "created over links");
  check_h5(dir, 1, s, 1, "created over links");
  free(check_xdmf(dir, 1, s, "created over links"));

  /* open_append: a linked history.csv or solution.h5 is refused, nothing changes */
  for (int i = 0; i < 2; i++) {
    char real[700];
    join(p, sizeof p, dir, names[i]);
    snprintf(real, sizeof real, "%s.real", p);
    snprintf(t, sizeof t, "%s.%d", victim, i);
    TCHECK(rename(p, real) == 0 && symlink(real, p) == 0, "link %s", p);
    rc = ds_output_open_append(ctx, dir, &MESH, &COLS, 0, &o);
    TCHECK(rc == DS_ERR_IO && !o && strstr(ds_ctx_message(ctx), "symbolic link") && strstr(ds_ctx_message(ctx), p),
           "append with a linked %s: %d %s", names[i], rc, ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    TCHECK(unlink(p) == 0 && rename(real, p) == 0, "unlink %s", p);
  }
  check_history(dir, 1, s, "after refused appends");
  /* a hard-linked history.csv is not changed in place */
  join(p, sizeof p, dir, "history.csv");
  snprintf(t, sizeof t, "%s.hard", victim);
  TCHECK(link(p, t) == 0, "link %s: %s", t, strerror(errno));
  rc = ds_output_open_append(ctx, dir, &MESH, &COLS, 0, &o);
  TCHECK(rc == DS_ERR_IO && !o && strstr(ds_ctx_message(ctx), "hard links"), "append with a hard-linked history: %d %s",
         rc, ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  unlink(t);
  /* a linked lock file: refused, nothing changed */
  join(p, sizeof p, dir, ".deshell.lock");
  snprintf(t, sizeof t, "%s.lock", victim);
  write_file(t, "victim\n");
  TCHECK(unlink(p) == 0 && symlink(t, p) == 0, "link the lock file");
  rc = ds_output_create(ctx, dir, &MESH, &COLS, &o);
  TCHECK(rc == DS_ERR_IO && !o && strstr(ds_ctx_message(ctx), "lock file"), "create with a linked lock file: %d %s",
         rc, ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  check_history(dir, 1, s, "after a refused create (linked lock file)");
  unlink(p);
  unlink(t);
  for (int i = 0; i < nn; i++) {
    snprintf(t, sizeof t, "%s.%d", victim, i);
    unlink(t);
  }
  remove_run(dir);
  printf("  ok  links: create replaces linked files, not their targets; append refuses links and hard links\n");
}

/* ds_output_read_checkpoint: regular files only, never a link, a FIFO (which would block) or a file larger
 * than the bound; ds_output_check_history: the step's row with the same lambda, nothing else. */
static void test_checkpoint_reader(ds_ctx *ctx, const char *base, const stepdata s[3])
{
  char dir[512], p[600], t[700];
  join(dir, sizeof dir, base, "ck");
  ds_output *o = NULL;
  int rc = ds_output_create(ctx, dir, &MESH, &COLS, &o);
  TCHECK(rc == DS_OK, "create: %s", ds_ctx_message(ctx));
  if (rc != DS_OK)
    return;
  for (int i = 0; i < 3; i++)
    TCHECK(write_step(o, &s[i]) == DS_OK, "step %d: %s", i + 1, ds_ctx_message(ctx));
  TCHECK(ds_output_checkpoint(o, "0123456789", 10) == DS_OK, "checkpoint: %s", ds_ctx_message(ctx));
  TCHECK(ds_output_close(&o) == DS_OK, "close");
  void *data = NULL;
  size_t n = 0;
  rc = ds_output_read_checkpoint(ctx, dir, 10, &data, &n);
  TCHECK(rc == DS_OK && data && n == 10 && memcmp(data, "0123456789", 10) == 0, "read the checkpoint: %d %s", rc,
         ds_ctx_message(ctx));
  ds_free(ctx, data);
  rc = ds_output_read_checkpoint(ctx, dir, 9, &data, &n);
  TCHECK(rc == DS_ERR_INPUT && !data && strstr(ds_ctx_message(ctx), "at most 9"), "a checkpoint above the bound: %d %s",
         rc, ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  join(p, sizeof p, dir, "restart.bin");
  snprintf(t, sizeof t, "%s.real", p);
  TCHECK(rename(p, t) == 0 && symlink(t, p) == 0, "link restart.bin");
  rc = ds_output_read_checkpoint(ctx, dir, SIZE_MAX, &data, &n);
  TCHECK(rc == DS_ERR_INPUT && !data && strstr(ds_ctx_message(ctx), "symbolic link"), "a linked checkpoint: %d %s", rc,
         ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  unlink(p);
  unlink(t);
  TCHECK(mkfifo(p, 0666) == 0, "mkfifo: %s", strerror(errno));
  rc = ds_output_read_checkpoint(ctx, dir, SIZE_MAX, &data, &n);
  TCHECK(rc == DS_ERR_INPUT && !data && strstr(ds_ctx_message(ctx), "not a regular file"), "a FIFO checkpoint: %d %s",
         rc, ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  unlink(p);
  rc = ds_output_read_checkpoint(ctx, dir, SIZE_MAX, &data, &n);
  TCHECK(rc == DS_OK && !data, "no checkpoint: %d %s", rc, ds_ctx_message(ctx));

  /* the history check */
  TCHECK(ds_output_check_history(ctx, dir, "ck", 2, s[1].lambda) == DS_OK, "history row of step 2: %s",
         ds_ctx_message(ctx));
  rc = ds_output_check_history(ctx, dir, "ck", 2, s[2].lambda);
  TCHECK(rc == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "does not belong"), "another lambda: %d %s", rc,
         ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  rc = ds_output_check_history(ctx, dir, "ck", 4, s[2].lambda);
  TCHECK(rc == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "no row for that step"), "a missing step: %d %s", rc,
         ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  join(p, sizeof p, dir, "history.csv");
  FILE *fp = fopen(p, "a");
  if (fp) {
    fputs("4,1.5", fp); /* a partial last row is no row */
    fclose(fp);
  }
  rc = ds_output_check_history(ctx, dir, "ck", 4, 1.5);
  TCHECK(rc == DS_ERR_INPUT, "a partial row counted: %d", rc);
  ds_ctx_clear(ctx);
  unlink(p);
  rc = ds_output_check_history(ctx, dir, "ck", 2, s[1].lambda);
  TCHECK(rc == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "history.csv"), "no history: %d %s", rc,
         ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  remove_run(dir);
  printf("  ok  checkpoint reader (bound, link, FIFO) and history check (row, lambda, partial row, missing file)\n");
}

/* create, step, close, open_append, step, close */
static int sequence(ds_ctx *ctx, const char *dir, const stepdata s[3])
{
  ds_output *o = NULL;
  remove_run(dir);
  int rc = ds_output_create(ctx, dir, &MESH, &COLS, &o);
  if (rc != DS_OK) {
    TCHECK(!exists(dir, "history.csv") && !exists(dir, "solution.h5") && !exists(dir, "solution.xdmf") &&
               !exists(dir, "history.csv.tmp") && !exists(dir, "solution.h5.tmp") &&
               !exists(dir, "solution.xdmf.tmp"),
           "failed create left files behind");
    return rc;
  }
  rc = write_step(o, &s[0]);
  if (rc == DS_OK)
    rc = write_step(o, &s[1]);
  int rc2 = ds_output_close(&o);
  if (rc == DS_OK)
    rc = rc2;
  if (rc == DS_OK)
    rc = ds_output_open_append(ctx, dir, &MESH, &COLS, 1, &o);
  if (rc == DS_OK)
    rc = write_step(o, &s[1]);
  rc2 = ds_output_close(&o);
  if (rc == DS_OK)
    rc = rc2;
  return rc;
}

static void test_alloc_sweep(const char *base, const stepdata s[3])
{
  char dir[512];
  join(dir, sizeof dir, base, "sweep");
  int n_fail = 0, n;
  for (n = 1; n < 2000; n++) {
    ds_ctx *ctx = NULL;
    if (ds_ctx_create(&ctx) != DS_OK)
      break;
    ds_ctx_fail_alloc(ctx, n);
    int rc = sequence(ctx, dir, s);
    long live = ds_ctx_alloc_live(ctx);
    TCHECK(live == 0, "fail at allocation %d: %ld allocations leaked", n, live);
    if (rc == DS_OK) {
      ds_ctx_destroy(&ctx);
      break;
    }
    TCHECK(rc == DS_ERR_MEMORY, "fail at allocation %d: status %d, message %s", n, rc, ds_ctx_message(ctx));
    n_fail++;
    ds_ctx_destroy(&ctx);
  }
  TCHECK(n_fail > 5 && n < 2000, "sweep did not reach success (n = %d)", n);
  check_history(dir, 2, s, "sweep");
  check_h5(dir, 2, s, 3, "sweep");
  remove_run(dir);
  printf("  ok  %d injected allocation failures unwound cleanly (the sequence needs %d allocations)\n", n_fail,
         n - 1);
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx) != DS_OK)
    return 1;
  char base[256], run1[300], run2[300];
  snprintf(base, sizeof base, "/tmp/deshell_t011_%ld", (long)getpid());
  snprintf(run1, sizeof run1, "%s/nested/run1", base);
  snprintf(run2, sizeof run2, "%s/run2", base);
  stepdata s[3];
  for (int i = 0; i < 3; i++)
    make_step(i + 1, 0, &s[i]);

  test_run(ctx, run1, s);
  test_errors(ctx, base, s);
  test_kill_restart(ctx, run1, run2, s);
  test_truncate(ctx, run1, s);
  test_links(ctx, base, s);
  test_checkpoint_reader(ctx, base, s);
  test_alloc_sweep(base, s);

  TCHECK(ds_ctx_alloc_live(ctx) == 0, "%ld allocations leaked", ds_ctx_alloc_live(ctx));
  if (t_failures == 0) {
    remove_run(run1);
    remove_run(run2);
    char nested[320];
    snprintf(nested, sizeof nested, "%s/nested", base);
    rmdir(nested);
    rmdir(base);
  } else {
    fprintf(stderr, "files kept in %s\n", base);
  }
  ds_ctx_destroy(&ctx);
  return tdone();
}
