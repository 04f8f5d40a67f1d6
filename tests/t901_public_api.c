/* tests/t901_public_api.c: the public interface (runtime/deshell.h) through libdeshell.so alone: a scene is
 * loaded, run and read back with nothing but the declarations of deshell.h.
 *
 * Checks (every comparison exact: the same doubles pass through memory, history.csv at %.17g and HDF5 f64):
 * - cases/arc.ini in 3 steps: DS_OK; the problem is "shell" at lambda = 1 with the scene's node count, and
 *   its point values at the apex are the last history row's uy_apex and lam_apex monitors;
 * - the results: 3 rows, the columns of the history header in order, lambda = 1/3, 2/3, 1 as the load
 *   control writes them, V = lambda load.V; saved steps 1, 2, 3; the mesh geometry and the last step's
 *   displacement equal the problem's nodes and displacement, the topology is [nelem][6] of node indices;
 * - errors: an unknown key gives DS_ERR_INPUT with a first line naming the key, the arc beyond pull-in
 *   without step cuts a positive status with its converged steps readable, a missing folder, a missing
 *   field or step, a buffer too small, a malformed history (file and line named) give DS_ERR_INPUT; a
 *   history whose last line lacks its newline (a killed run) loses that row only;
 * - destroy accepts NULL and pointers to NULL.
 */
#include "deshell.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int fails = 0;
#define CHECK(cond, ...)                                                                                \
  do {                                                                                                  \
    if (!(cond)) {                                                                                      \
      printf("FAIL %s:%d: ", __FILE__, __LINE__);                                                      \
      printf(__VA_ARGS__);                                                                              \
      printf("\n");                                                                                     \
      fails++;                                                                                          \
    }                                                                                                   \
  } while (0)

static void write_file(const char *path, const char *text)
{
  FILE *f = fopen(path, "w");
  if (!f || fputs(text, f) < 0 || fclose(f) != 0) {
    printf("FAIL cannot write %s\n", path);
    exit(1);
  }
}

static const char *first_line(const char *msg, char *buf, size_t n)
{
  size_t l = strcspn(msg, "\n");
  if (l >= n)
    l = n - 1;
  memcpy(buf, msg, l);
  buf[l] = '\0';
  return buf;
}

int main(void)
{
  char tmpl[] = "/tmp/t901.XXXXXX";
  const char *work = mkdtemp(tmpl);
  if (!work) {
    printf("FAIL mkdtemp\n");
    return 1;
  }
  char out[256], line[512];
  snprintf(out, sizeof out, "%s/arc", work);
  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx) != DS_OK) {
    printf("FAIL ds_ctx_create\n");
    return 1;
  }
  ds_ctx_set_verbosity(ctx, 0);
  CHECK(ds_ctx_verbosity(ctx) == 0, "verbosity %d", ds_ctx_verbosity(ctx));

  /* ---- a run ---- */
  const double V = 20000;
  const char *sets[] = {"solver.steps=3", "load.V=20000"};
  ds_case *c = NULL;
  int st = ds_case_load(ctx, "cases/arc.ini", 2, sets, &c);
  CHECK(st == DS_OK, "ds_case_load: %s", ds_ctx_message(ctx));
  if (st != DS_OK)
    return 1;
  const ds_problem *p = ds_case_problem(c);
  CHECK(strcmp(ds_problem_name(p), "shell") == 0, "problem %s", ds_problem_name(p));
  CHECK(ds_problem_lambda(p) == 0.0, "lambda before the run %g", ds_problem_lambda(p));
  const int nfree = ds_problem_nfree(p), nnode = ds_problem_nnode(p);
  CHECK(nfree > 0 && nnode == 153, "nfree %d, nnode %d (8 x 4 cells of order 2: 153 nodes)", nfree, nnode);
  st = ds_case_run(ctx, c, out, 0);
  CHECK(st == DS_OK, "ds_case_run: %s", ds_ctx_message(ctx));
  CHECK(ds_problem_lambda(p) == 1.0, "lambda after the run %.17g", ds_problem_lambda(p));
  const double apex[3] = {0, 0.02, 0.005};
  double uy = NAN, lam = NAN, bad = 0;
  CHECK(ds_problem_point_value(ctx, p, apex, DS_COMP_UY, &uy) == DS_OK, "point value uy");
  CHECK(ds_problem_point_value(ctx, p, apex, DS_COMP_LAM, &lam) == DS_OK, "point value lam");
  CHECK(isfinite(uy) && uy > 0 && isfinite(lam) && lam > 0 && lam < 1, "uy_apex %g, lam_apex %g", uy, lam);

  ds_results *r = NULL;
  st = ds_results_open(ctx, out, &r);
  CHECK(st == DS_OK, "ds_results_open: %s", ds_ctx_message(ctx));
  if (st != DS_OK)
    return 1;
  static const char *const head[] = {"step", "lambda", "V", "ux_edge", "uy_apex", "lam_apex",
                                     "newton_its", "wall_s", "neg_eig", "critical"};
  const int nh = (int)(sizeof head / sizeof head[0]);
  CHECK(ds_results_rows(r) == 3, "%d rows", ds_results_rows(r));
  CHECK(ds_results_columns(r) == nh, "%d columns", ds_results_columns(r));
  for (int j = 0; j < nh && j < ds_results_columns(r); j++) {
    CHECK(strcmp(ds_results_column_name(r, j), head[j]) == 0, "column %d is %s", j, ds_results_column_name(r, j));
    CHECK(ds_results_column_index(r, head[j]) == j, "index of %s", head[j]);
  }
  CHECK(ds_results_column_name(r, nh) == NULL && ds_results_column_name(r, -1) == NULL, "name outside");
  CHECK(ds_results_column(r, nh) == NULL && ds_results_column_index(r, "nope") == -1, "column outside");
  const double *step = ds_results_column(r, 0), *lcol = ds_results_column(r, 1), *Vcol = ds_results_column(r, 2);
  const double *uycol = ds_results_column(r, 4), *lamcol = ds_results_column(r, 5);
  for (int i = 0; i < 3; i++) {
    const double l = (i + 1) / 3.0;
    CHECK(step[i] == i + 1, "step[%d] = %g", i, step[i]);
    CHECK(fabs(lcol[i] - l) <= 4e-16, "lambda[%d] = %.17g", i, lcol[i]);
    CHECK(Vcol[i] == lcol[i] * V, "V[%d] = %.17g, lambda V = %.17g", i, Vcol[i], lcol[i] * V);
  }
  CHECK(uycol[2] == uy, "history uy_apex %.17g, problem %.17g", uycol[2], uy);
  CHECK(lamcol[2] == lam, "history lam_apex %.17g, problem %.17g", lamcol[2], lam);
  CHECK(ds_results_saved_steps(r) == 3, "%d saved steps", ds_results_saved_steps(r));
  for (int i = 0; i < 3; i++)
    CHECK(ds_results_saved_step(r, i) == i + 1, "saved step %d: %d", i, ds_results_saved_step(r, i));
  CHECK(ds_results_saved_step(r, 3) == -1, "saved step outside");

  size_t n = 0, nc = 0;
  st = ds_results_field_shape(ctx, r, 0, "geometry", &n, &nc);
  CHECK(st == DS_OK && n == (size_t)nnode && nc == 3, "geometry %zu x %zu: %s", n, nc, ds_ctx_message(ctx));
  double *buf = malloc(sizeof(double) * 3 * (size_t)nnode);
  if (!buf)
    return 1;
  CHECK(ds_results_field_read(ctx, r, 0, "geometry", buf, 3 * (size_t)nnode) == DS_OK, "read geometry");
  CHECK(memcmp(buf, ds_problem_nodes(p), sizeof(double) * 3 * (size_t)nnode) == 0, "geometry differs from the nodes");
  CHECK(ds_results_field_shape(ctx, r, 3, "displacement", &n, &nc) == DS_OK && n == (size_t)nnode && nc == 3,
        "displacement %zu x %zu", n, nc);
  CHECK(ds_results_field_read(ctx, r, 3, "displacement", buf, 3 * (size_t)nnode) == DS_OK, "read displacement");
  CHECK(memcmp(buf, ds_problem_displacement(p), sizeof(double) * 3 * (size_t)nnode) == 0,
        "the last step's displacement differs from the problem's");
  CHECK(ds_results_field_shape(ctx, r, 0, "topology", &n, &nc) == DS_OK && n == 64 && nc == 6, "topology %zu x %zu",
        n, nc);
  double *topo = malloc(sizeof(double) * n * nc);
  if (!topo)
    return 1;
  CHECK(ds_results_field_read(ctx, r, 0, "topology", topo, n * nc) == DS_OK, "read topology");
  for (size_t i = 0; i < n * nc; i++)
    if (topo[i] != floor(topo[i]) || topo[i] < 0 || topo[i] >= nnode)
      bad++;
  CHECK(bad == 0, "%g topology entries are not node indices", bad);
  free(topo);
  CHECK(ds_results_field_shape(ctx, r, 1, "thickness_stretch", &n, &nc) == DS_OK && n == 64 && nc == 1,
        "thickness_stretch %zu x %zu", n, nc);

  /* ---- errors of the results ---- */
  ds_ctx_clear(ctx);
  st = ds_results_field_read(ctx, r, 3, "displacement", buf, 3 * (size_t)nnode - 1);
  CHECK(st == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "buffer"), "small buffer: %d %s", st, ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  st = ds_results_field_shape(ctx, r, 3, "nosuchfield", &n, &nc);
  CHECK(st == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "nosuchfield"), "missing field: %d %s", st,
        ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  st = ds_results_field_shape(ctx, r, 4, "displacement", &n, &nc);
  CHECK(st == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "step 4"), "missing step: %d %s", st, ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  st = ds_results_field_shape(ctx, r, 1, "../mesh/geometry", &n, &nc);
  CHECK(st == DS_ERR_INPUT, "a field name with '/': %d", st);
  ds_ctx_clear(ctx);
  free(buf);
  ds_results_destroy(&r);
  CHECK(r == NULL, "destroy leaves NULL");
  ds_results_destroy(&r);
  ds_results_destroy(NULL);
  ds_case_destroy(&c);
  ds_case_destroy(&c);
  ds_case_destroy(NULL);

  char path[320];
  snprintf(path, sizeof path, "%s/none", work);
  st = ds_results_open(ctx, path, &r);
  CHECK(st == DS_ERR_INPUT && r == NULL && strstr(ds_ctx_message(ctx), "history.csv"), "missing folder: %d %s", st,
        ds_ctx_message(ctx));
  ds_ctx_clear(ctx);

  /* a malformed history, then one cut in its last line */
  snprintf(path, sizeof path, "%s/hist", work);
  mkdir(path, 0700);
  char file[400];
  snprintf(file, sizeof file, "%s/history.csv", path);
  write_file(file, "step,lambda,V\n1,0.5,10\n2,1,x\n");
  st = ds_results_open(ctx, path, &r);
  CHECK(st == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "history.csv:3: column V: 'x' is not a number"),
        "malformed history: %d %s", st, ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  write_file(file, "step,lambda,V\n1,0.5,10\n2,1\n");
  st = ds_results_open(ctx, path, &r);
  CHECK(st == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "history.csv:3: 2 fields, the header has 3"),
        "short row: %d %s", st, ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  /* a copy of the run's solution.h5 next to a history whose last row was cut by a kill */
  char src[400], cmd[1000];
  snprintf(src, sizeof src, "%s/solution.h5", out);
  snprintf(cmd, sizeof cmd, "cp '%s' '%s/solution.h5'", src, path);
  CHECK(system(cmd) == 0, "%s", cmd);
  write_file(file, "step,lambda,V\n1,0.5,10\n2,1,nan\n3,1.5,2");
  st = ds_results_open(ctx, path, &r);
  CHECK(st == DS_OK && r && ds_results_rows(r) == 2 && isnan(ds_results_column(r, 2)[1]),
        "cut last line: %d %s (rows %d)", st, ds_ctx_message(ctx), r ? ds_results_rows(r) : -1);
  ds_results_destroy(&r);
  ds_ctx_clear(ctx);

  /* ---- errors of a scene ---- */
  const char *badkey[] = {"solver.stepz=3"};
  st = ds_case_load(ctx, "cases/arc.ini", 1, badkey, &c);
  CHECK(st == DS_ERR_INPUT && c == NULL, "unknown key: %d", st);
  CHECK(ds_ctx_status(ctx) == DS_ERR_INPUT, "status %s", ds_status_name(ds_ctx_status(ctx)));
  first_line(ds_ctx_message(ctx), line, sizeof line);
  CHECK(strstr(line, "solver.stepz") != NULL, "message '%s' does not name the key", line);
  printf("unknown key: %s\n", line);
  ds_ctx_clear(ctx);
  CHECK(ds_ctx_message(ctx)[0] == '\0' && ds_ctx_status(ctx) == DS_OK, "clear");

  const char *pullin[] = {"load.V=60000", "solver.steps=3", "solver.max_cuts=0", "mesh.nx=4", "mesh.ny=2"};
  snprintf(out, sizeof out, "%s/fail", work);
  st = ds_case_load(ctx, "cases/arc.ini", 5, pullin, &c);
  CHECK(st == DS_OK, "load: %s", ds_ctx_message(ctx));
  if (st == DS_OK) {
    st = ds_case_run(ctx, c, out, 0);
    first_line(ds_ctx_message(ctx), line, sizeof line);
    printf("beyond pull-in: status %d (%s): %s\n", st, ds_status_name(st), line);
    CHECK(st > 0, "the run beyond pull-in returned %d", st);
    ds_ctx_clear(ctx);
    st = ds_results_open(ctx, out, &r);
    CHECK(st == DS_OK && ds_results_rows(r) >= 1, "the failed run's results: %s", ds_ctx_message(ctx));
    ds_results_destroy(&r);
    ds_case_destroy(&c);
  }
  ds_ctx_destroy(&ctx);
  CHECK(ctx == NULL, "ctx destroy leaves NULL");
  ds_ctx_destroy(&ctx);
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", work);
  if (system(cmd) != 0)
    printf("note: could not remove %s\n", work);
  printf("%s (%d failures)\n", fails ? "FAILED" : "passed", fails);
  return fails ? 1 : 0;
}
