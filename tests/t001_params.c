/* tests/t001_params.c: run context (errors, trace, allocation, GSL codes) and case keys (INI, --set, getters).
 *
 * Checks, with temporary files under /tmp:
 *  - INI parsing: sections with dots, full-line and inline ';' / '#' comments ('a#b' stays a value),
 *    blank lines, CRLF, a UTF-8 BOM, a 4096-byte line, empty values, origins "path:line";
 *  - --set: section = everything before the last dot, overrides any file value, later files
 *    override earlier ones, last --set wins;
 *  - every error case gives DS_ERR_INPUT (DS_ERR_INTERNAL for a programming error) with the exact
 *    origin text: missing file, directory, line without '=', line > 4096 bytes, NUL / control /
 *    invalid UTF-8 bytes, key outside a section, duplicate key, bad section header, bad names,
 *    malformed --set, not a number, trailing characters, NaN/inf, range (open and closed bounds),
 *    integers, booleans, choices (with the closest choice), lists, required keys;
 *  - ds_params_check_known: unknown keys name the origin and the closest valid key, families
 *    "bc.*.type" and "monitor.*.*" match;
 *  - context: first error kept, DS_CALL trace lines, clear, overflow-checked calloc, GSL codes,
 *    log levels; and a sweep that fails the n-th allocation of a read/set/get sequence for every n,
 *    checking the status is DS_ERR_MEMORY and no allocation is leaked (live count back to 0).
 * All checks are exact (string and value equality); there is no numerical tolerance here.
 */
#include "core/ctx.h"
#include "core/params.h"
#include "testutil.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* The scratch directory of this run, /tmp/deshell_t001_<pid> (computed, so no global state). */
#define TMPDIR_FMT "/tmp/deshell_t001_%ld"
#define TMPDIR_ARG ((long)getpid())

static const char *tmp_path(char *buf, size_t n, const char *name)
{
  int w = name ? snprintf(buf, n, TMPDIR_FMT "/%s", TMPDIR_ARG, name) : snprintf(buf, n, TMPDIR_FMT, TMPDIR_ARG);
  if (w < 0 || (size_t)w >= n) {
    fprintf(stderr, "path too long\n");
    exit(2);
  }
  return buf;
}

/* Write n bytes to the scratch file `name`; path receives the full name. */
static void write_file(const char *name, const void *data, size_t n, char *path, size_t path_n)
{
  tmp_path(path, path_n, name);
  FILE *f = fopen(path, "wb");
  if (!f) {
    fprintf(stderr, "cannot create %s\n", path);
    exit(2);
  }
  if (n && fwrite(data, 1, n, f) != n) {
    fprintf(stderr, "cannot write %s\n", path);
    exit(2);
  }
  fclose(f);
}

static void write_text(const char *name, const char *text, char *path, size_t path_n)
{
  write_file(name, text, strlen(text), path, path_n);
}

/* Expect status `code` and a message containing `want`; clears the context. */
static void expect_error(ds_ctx *ctx, int rc, int code, const char *want, const char *what)
{
  const char *msg = ds_ctx_message(ctx);
  TCHECK(rc == code, "%s: status %d (%s), expected %d; message: %s", what, rc, ds_status_name(rc), code, msg);
  TCHECK(strstr(msg, want) != NULL, "%s: message lacks \"%s\": %s", what, want, msg);
  if (rc == code && strstr(msg, want))
    printf("  ok  %-34s %.*s\n", what, (int)strcspn(msg, "\n"), msg);
  ds_ctx_clear(ctx);
}

/* Read one INI text into a fresh store and expect an error containing "path:<line>: <want>". */
static void ini_error(ds_ctx *ctx, const char *name, const void *data, size_t n, int line, const char *want)
{
  char path[512], full[1024];
  write_file(name, data, n, path, sizeof path);
  ds_params *p = NULL;
  TCHECK(ds_params_create(ctx, &p) == DS_OK, "create");
  int rc = ds_params_read_ini(ctx, p, path);
  if (line > 0)
    snprintf(full, sizeof full, "%s:%d: %s", path, line, want);
  else
    snprintf(full, sizeof full, "%s: %s", path, want);
  expect_error(ctx, rc, DS_ERR_INPUT, full, name);
  TCHECK(ds_params_count(p) == 0, "%s: entries kept after an error (%d)", name, ds_params_count(p));
  ds_params_destroy(&p);
  TCHECK(p == NULL, "destroy leaves NULL");
  unlink(path);
}

/* ---- context ------------------------------------------------------------------------------ */

static int inner(ds_ctx *ctx, int x)
{
  DS_CHECK(ctx, x > 0, DS_ERR_INPUT, "x = %d must be > 0", x);
  return DS_OK;
}

static int outer(ds_ctx *ctx, int x)
{
  DS_CALL(ctx, inner(ctx, x));
  return DS_OK;
}

static void test_ctx(void)
{
  printf("context:\n");
  ds_ctx *ctx = NULL;
  TCHECK(ds_ctx_create(&ctx) == DS_OK && ctx, "ds_ctx_create");
  TCHECK(strcmp(ds_ctx_message(ctx), "") == 0 && ds_ctx_status(ctx) == DS_OK, "fresh context has no error");
  int rc = outer(ctx, -3);
  const char *msg = ds_ctx_message(ctx);
  TCHECK(rc == DS_ERR_INPUT && ds_ctx_status(ctx) == DS_ERR_INPUT, "DS_CHECK status %d", rc);
  TCHECK(strncmp(msg, "x = -3 must be > 0\n", 19) == 0, "first line: %s", msg);
  TCHECK(strstr(msg, "tests/t001_params.c:") && strstr(msg, " inner") && strstr(msg, " outer"),
         "trace lines name file:line function: %s", msg);
  const char *l1 = strstr(msg, " inner"), *l2 = strstr(msg, " outer");
  TCHECK(l1 && l2 && l1 < l2, "trace order inner before outer");
  printf("  trace: %s\n", msg);
  /* a second error does not replace the first */
  ds_error(ctx, DS_ERR_IO, __FILE__, __LINE__, __func__, "second");
  TCHECK(!strstr(ds_ctx_message(ctx), "second") && ds_ctx_status(ctx) == DS_ERR_INPUT, "first error kept");
  ds_ctx_clear(ctx);
  TCHECK(strcmp(ds_ctx_message(ctx), "") == 0 && ds_ctx_status(ctx) == DS_OK, "clear");
  /* a numerical status passing through DS_CALL without a message */
  rc = ds_ctx_trace(ctx, DS_NOT_CONVERGED, __FILE__, __LINE__, __func__);
  TCHECK(rc == DS_NOT_CONVERGED && strstr(ds_ctx_message(ctx), "DS_NOT_CONVERGED"), "trace without message: %s",
         ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  /* allocation */
  void *p = ds_calloc(ctx, (size_t)-1 / 2, 4);
  TCHECK(p == NULL, "overflowing calloc returned non-NULL");
  expect_error(ctx, ds_ctx_status(ctx), DS_ERR_MEMORY, "overflows size_t", "calloc overflow");
  double *d = ds_calloc(ctx, 10, sizeof *d);
  TCHECK(d && d[9] == 0.0 && ds_ctx_alloc_live(ctx) == 1, "calloc");
  double *d2 = ds_realloc(ctx, d, 20, sizeof *d);
  TCHECK(d2 && ds_ctx_alloc_live(ctx) == 1, "realloc");
  ds_free(ctx, d2);
  ds_free(ctx, NULL);
  TCHECK(ds_ctx_alloc_live(ctx) == 0, "live count after free: %ld", ds_ctx_alloc_live(ctx));
  ds_ctx_fail_alloc(ctx, 2);
  void *a1 = ds_malloc(ctx, 1, 8), *a2 = ds_malloc(ctx, 1, 8), *a3 = ds_malloc(ctx, 1, 8);
  TCHECK(a1 && !a2 && a3, "fail_alloc(2) fails exactly the second allocation");
  expect_error(ctx, ds_ctx_status(ctx), DS_ERR_MEMORY, "out of memory", "injected allocation failure");
  ds_free(ctx, a1);
  ds_free(ctx, a3);
  /* GSL translation */
  ds_gsl_status(ctx, GSL_SUCCESS, __FILE__, __LINE__, __func__, "nothing");
  TCHECK(ds_ctx_status(ctx) == DS_OK, "GSL_SUCCESS records nothing");
  rc = ds_gsl_status(ctx, GSL_EMAXITER, __FILE__, __LINE__, __func__, "gsl_root_fsolver_iterate");
  expect_error(ctx, rc, DS_NOT_CONVERGED, gsl_strerror(GSL_EMAXITER), "GSL_EMAXITER");
  rc = ds_gsl_status(ctx, GSL_EDOM, __FILE__, __LINE__, __func__, "callback");
  expect_error(ctx, rc, DS_DOMAIN, "callback: GSL: ", "GSL_EDOM");
  rc = ds_gsl_status(ctx, GSL_ENOMEM, __FILE__, __LINE__, __func__, "alloc");
  expect_error(ctx, rc, DS_ERR_MEMORY, gsl_strerror(GSL_ENOMEM), "GSL_ENOMEM");
  rc = ds_gsl_status(ctx, GSL_EFAILED, __FILE__, __LINE__, __func__, "x");
  expect_error(ctx, rc, DS_ERR_LIBRARY, gsl_strerror(GSL_EFAILED), "GSL_EFAILED");
  /* logging */
  FILE *lf = tmpfile();
  TCHECK(lf != NULL, "tmpfile");
  if (lf) {
    ds_ctx_set_log(ctx, lf);
    ds_log(ctx, DS_LOG_WARN, "warn %d", 1);
    ds_log(ctx, DS_LOG_INFO, "info %d", 2);
    ds_ctx_set_verbosity(ctx, DS_LOG_DEBUG);
    ds_log(ctx, DS_LOG_DEBUG, "debug %d", 3);
    ds_ctx_set_verbosity(ctx, DS_LOG_QUIET);
    ds_log(ctx, DS_LOG_WARN, "quiet %d", 4);
    char buf[256] = "";
    rewind(lf);
    size_t n = fread(buf, 1, sizeof buf - 1, lf);
    buf[n] = '\0';
    TCHECK(strstr(buf, "warn 1") && !strstr(buf, "info 2") && strstr(buf, "debug 3") && !strstr(buf, "quiet 4"),
           "log levels: %s", buf);
    ds_ctx_set_log(ctx, stderr);
    fclose(lf);
  }
  ds_ctx_destroy(&ctx);
  TCHECK(ctx == NULL, "destroy leaves NULL");
  ds_ctx_destroy(&ctx);
  ds_ctx_destroy(NULL);
}

/* ---- parsing and getters -------------------------------------------------------------------- */

static const char *const laws[] = {"neohooke", "mooneyrivlin", "arrudaboyce", "gent", NULL};

static void test_parse(void)
{
  printf("parsing:\n");
  ds_ctx *ctx = NULL;
  ds_params *p = NULL;
  TCHECK(ds_ctx_create(&ctx) == DS_OK, "ctx");
  TCHECK(ds_params_create(ctx, &p) == DS_OK, "params");
  char path[512], path2[512];
  write_text("good.ini",
             "\xef\xbb\xbf; case file of t001\n"       /* 1 */
             "# comment\n"                             /* 2 */
             "\n"                                      /* 3 */
             "[material]\n"                            /* 4 */
             "law = gent   ; inline comment\n"         /* 5 */
             "mu = 1.5e5 # inline hash comment\n"      /* 6 */
             "Jm=50\n"                                 /* 7 */
             "name = a#b ; only after a blank\n"       /* 8 */
             "empty =\n"                               /* 9 */
             "   [ bc.left ]   ; spaces\n"             /* 10 */
             "type = clamped\r\n"                      /* 11 */
             "[monitor.tip]\n"                         /* 12 */
             "point = 0.1, 0.2 ,0.3\n"                 /* 13 */
             "flag = Yes\n"                            /* 14 */
             "\t   \n"                                 /* 15 */
             "[material]\n"                            /* 16 */
             "eps = 4.5e-11\n",                        /* 17: no final newline issue */
             path, sizeof path);
  int rc = ds_params_read_ini(ctx, p, path);
  TCHECK(rc == DS_OK, "read good.ini: %s", ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  TCHECK(ds_params_count(p) == 9, "entries %d", ds_params_count(p));
  int idx = -1, Jm = 0, flag = 0, n = 0;
  double mu = 0, Jmd = 0, eps = 0, pt[4] = {0};
  const char *s = NULL, *empty = NULL, *bc = NULL;
  TCHECK(ds_params_get_choice(ctx, p, "material.law", "neohooke", 1, laws, &idx) == DS_OK && idx == 3, "law %d", idx);
  TCHECK(ds_params_get_double(ctx, p, "material.mu", 0, 0, INFINITY, DS_PARAM_LO_OPEN, &mu) == DS_OK && mu == 1.5e5,
         "mu %g", mu);
  TCHECK(ds_params_get_int(ctx, p, "material.Jm", 0, 1, 1000, 0, &Jm) == DS_OK && Jm == 50, "Jm %d", Jm);
  TCHECK(ds_params_get_double(ctx, p, "material.Jm", 0, 0, INFINITY, 0, &Jmd) == DS_OK && Jmd == 50.0, "Jm %g", Jmd);
  TCHECK(ds_params_get_string(ctx, p, "material.name", NULL, 0, &s) == DS_OK && s && strcmp(s, "a#b") == 0,
         "name '%s'", s ? s : "(null)");
  TCHECK(ds_params_get_string(ctx, p, "material.empty", NULL, 0, &empty) == DS_OK && empty && !empty[0], "empty");
  TCHECK(ds_params_get_string(ctx, p, "bc.left.type", NULL, 0, &bc) == DS_OK && bc && strcmp(bc, "clamped") == 0,
         "bc.left.type '%s' (CRLF)", bc ? bc : "(null)");
  TCHECK(ds_params_get_double_list(ctx, p, "monitor.tip.point", -1, 1, 0, 4, pt, &n) == DS_OK && n == 3 &&
             pt[0] == 0.1 && pt[1] == 0.2 && pt[2] == 0.3,
         "list n=%d %g %g %g", n, pt[0], pt[1], pt[2]);
  TCHECK(ds_params_get_bool(ctx, p, "monitor.tip.flag", 0, 0, &flag) == DS_OK && flag == 1, "bool");
  TCHECK(ds_params_get_double(ctx, p, "material.eps", 0, 0, 1, 0, &eps) == DS_OK && eps == 4.5e-11, "eps");
  TCHECK(ds_params_has(p, "material.mu") && !ds_params_has(p, "material.mu1") && !ds_params_has(p, "material"),
         "has");
  double dflt = 0;
  TCHECK(ds_params_get_double(ctx, p, "material.mu1", 7.0, 0, 1, DS_PARAM_DEFAULT, &dflt) == DS_OK && dflt == 7.0,
         "default used (and not range-checked)");
  /* origins */
  const char *sec, *key, *val, *org;
  int eff;
  TCHECK(ds_params_entry(p, 1, &sec, &key, &val, &org, &eff) == DS_OK && strcmp(sec, "material") == 0 &&
             strcmp(key, "mu") == 0 && strcmp(val, "1.5e5") == 0 && eff,
         "entry 1");
  char want[600];
  snprintf(want, sizeof want, "%s:6", path);
  TCHECK(strcmp(org, want) == 0, "origin '%s', expected '%s'", org, want);
  TCHECK(ds_params_entry(p, 99, NULL, NULL, NULL, NULL, NULL) == DS_ERR_INPUT, "bad entry index");

  /* --set overrides, section before the last dot */
  TCHECK(ds_params_set(ctx, p, "material.mu=2e5") == DS_OK, "set mu");
  TCHECK(ds_params_set(ctx, p, "bc.left.type=free") == DS_OK, "set bc");
  TCHECK(ds_params_set(ctx, p, "  solver.tol =  1e-9 ") == DS_OK, "set with spaces");
  TCHECK(ds_params_set(ctx, p, "a.b.c.d=x=y") == DS_OK, "value with '='");
  ds_params_get_double(ctx, p, "material.mu", 0, 0, INFINITY, 0, &mu);
  TCHECK(mu == 2e5, "--set overrides file: %g", mu);
  ds_params_get_string(ctx, p, "bc.left.type", NULL, 0, &bc);
  TCHECK(strcmp(bc, "free") == 0, "bc.left.type after --set: %s", bc);
  double tol = 0;
  ds_params_get_double(ctx, p, "solver.tol", 0, 0, 1, 0, &tol);
  TCHECK(tol == 1e-9, "solver.tol %g", tol);
  const char *abcd = NULL;
  TCHECK(ds_params_get_string(ctx, p, "a.b.c.d", NULL, 0, &abcd) == DS_OK && strcmp(abcd, "x=y") == 0,
         "section a.b.c key d");
  ds_params_entry(p, ds_params_count(p) - 1, &sec, &key, NULL, &org, NULL);
  TCHECK(strcmp(sec, "a.b.c") == 0 && strcmp(key, "d") == 0 && strcmp(org, "--set") == 0, "split at last dot");
  /* a later file overrides an earlier one, but not --set */
  write_text("second.ini", "[material]\nmu = 3e5\nJm = 60\n", path2, sizeof path2);
  TCHECK(ds_params_read_ini(ctx, p, path2) == DS_OK, "second file: %s", ds_ctx_message(ctx));
  ds_params_get_double(ctx, p, "material.mu", 0, 0, INFINITY, 0, &mu);
  ds_params_get_int(ctx, p, "material.Jm", 0, 0, 100, 0, &Jm);
  TCHECK(mu == 2e5 && Jm == 60, "precedence: mu %g (want --set 2e5), Jm %d (want later file 60)", mu, Jm);
  TCHECK(ds_params_set(ctx, p, "material.mu=4e5") == DS_OK, "second --set");
  ds_params_get_double(ctx, p, "material.mu", 0, 0, INFINITY, 0, &mu);
  TCHECK(mu == 4e5, "last --set wins: %g", mu);
  printf("  ok  values, origins and precedence\n");

  /* getter errors with their origin text */
  printf("getter errors:\n");
  write_text("bad_values.ini",
             "[material]\n"        /* 1 */
             "mu = -1\n"           /* 2 */
             "nu = 1.5x\n"         /* 3 */
             "a = nan\n"           /* 4 */
             "b = inf\n"           /* 5 */
             "c = 2\n"             /* 6 */
             "d = 1.5\n"           /* 7 */
             "e = 99999999999\n"   /* 8 */
             "law = neohook\n"     /* 9 */
             "f = 1,,2\n"          /* 10 */
             "g = maybe\n"         /* 11 */
             "h = \n"              /* 12 */
             "k = 1e999\n"         /* 13 */
             "m = 1, 2, 3\n",      /* 14 */
             path, sizeof path);
  ds_params *q = NULL;
  ds_params_create(ctx, &q);
  TCHECK(ds_params_read_ini(ctx, q, path) == DS_OK, "bad_values.ini reads: %s", ds_ctx_message(ctx));
  double v;
  int iv;
  char w[700];
  snprintf(w, sizeof w, "%s:2: [material] mu = -1: must be > 0", path);
  expect_error(ctx, ds_params_get_double(ctx, q, "material.mu", 0, 0, INFINITY, DS_PARAM_LO_OPEN, &v), DS_ERR_INPUT, w,
               "mu = -1 (open bound)");
  snprintf(w, sizeof w, "%s:2: [material] mu = -1: must be >= 0", path);
  expect_error(ctx, ds_params_get_double(ctx, q, "material.mu", 0, 0, INFINITY, 0, &v), DS_ERR_INPUT, w,
               "mu = -1 (closed bound)");
  snprintf(w, sizeof w, "%s:3: [material] nu = 1.5x: not a number (trailing characters)", path);
  expect_error(ctx, ds_params_get_double(ctx, q, "material.nu", 0, -1, 1, 0, &v), DS_ERR_INPUT, w, "trailing garbage");
  snprintf(w, sizeof w, "%s:4: [material] a = nan: must be a finite number", path);
  expect_error(ctx, ds_params_get_double(ctx, q, "material.a", 0, -INFINITY, INFINITY, 0, &v), DS_ERR_INPUT, w, "nan");
  snprintf(w, sizeof w, "%s:5: [material] b = inf: must be a finite number", path);
  expect_error(ctx, ds_params_get_double(ctx, q, "material.b", 0, -INFINITY, INFINITY, 0, &v), DS_ERR_INPUT, w, "inf");
  snprintf(w, sizeof w, "%s:13: [material] k = 1e999: must be a finite number", path);
  expect_error(ctx, ds_params_get_double(ctx, q, "material.k", 0, -INFINITY, INFINITY, 0, &v), DS_ERR_INPUT, w,
               "overflow 1e999");
  snprintf(w, sizeof w, "%s:6: [material] c = 2: must be in [0, 1]", path);
  expect_error(ctx, ds_params_get_double(ctx, q, "material.c", 0, 0, 1, 0, &v), DS_ERR_INPUT, w, "range [0, 1]");
  snprintf(w, sizeof w, "%s:6: [material] c = 2: must be in [0, 2)", path);
  expect_error(ctx, ds_params_get_double(ctx, q, "material.c", 0, 0, 2, DS_PARAM_HI_OPEN, &v), DS_ERR_INPUT, w,
               "range [0, 2)");
  snprintf(w, sizeof w, "%s:7: [material] d = 1.5: not an integer", path);
  expect_error(ctx, ds_params_get_int(ctx, q, "material.d", 0, 0, 10, 0, &iv), DS_ERR_INPUT, w, "int 1.5");
  snprintf(w, sizeof w, "%s:8: [material] e = 99999999999: integer out of range", path);
  expect_error(ctx, ds_params_get_int(ctx, q, "material.e", 0, -2147483647, 2147483647, 0, &iv), DS_ERR_INPUT, w,
               "int overflow");
  snprintf(w, sizeof w, "%s:6: [material] c = 2: must be in [3, 10]", path);
  expect_error(ctx, ds_params_get_int(ctx, q, "material.c", 0, 3, 10, 0, &iv), DS_ERR_INPUT, w, "int range");
  snprintf(w, sizeof w,
           "%s:9: [material] law = neohook: must be one of neohooke, mooneyrivlin, arrudaboyce, gent (did you mean "
           "'neohooke'?)",
           path);
  expect_error(ctx, ds_params_get_choice(ctx, q, "material.law", "gent", 1, laws, &idx), DS_ERR_INPUT, w, "choice");
  double lv[4];
  snprintf(w, sizeof w, "%s:10: [material] f = 1,,2: item 2 of the list: empty value, expected a number", path);
  expect_error(ctx, ds_params_get_double_list(ctx, q, "material.f", -10, 10, 0, 4, lv, &n), DS_ERR_INPUT, w,
               "list with an empty item");
  snprintf(w, sizeof w, "%s:14: [material] m = 1, 2, 3: more than 2 values", path);
  expect_error(ctx, ds_params_get_double_list(ctx, q, "material.m", -10, 10, 0, 2, lv, &n), DS_ERR_INPUT, w,
               "list too long");
  snprintf(w, sizeof w, "%s:14: [material] m = 1, 2, 3: item 3 of the list (3): must be <= 2.5", path);
  expect_error(ctx, ds_params_get_double_list(ctx, q, "material.m", -INFINITY, 2.5, 0, 4, lv, &n), DS_ERR_INPUT, w,
               "list item out of range");
  snprintf(w, sizeof w, "%s:11: [material] g = maybe: not a boolean", path);
  expect_error(ctx, ds_params_get_bool(ctx, q, "material.g", 0, 0, &iv), DS_ERR_INPUT, w, "bool");
  snprintf(w, sizeof w, "%s:12: [material] h = : empty value, expected a number", path);
  expect_error(ctx, ds_params_get_double(ctx, q, "material.h", 0, 0, 1, 0, &v), DS_ERR_INPUT, w, "empty number");
  expect_error(ctx, ds_params_get_double(ctx, q, "material.mu1", 0, 0, 1, 0, &v), DS_ERR_INPUT,
               "[material] mu1: required key not set", "required key");
  expect_error(ctx, ds_params_get_double(ctx, q, "nodot", 0, 0, 1, 0, &v), DS_ERR_INTERNAL,
               "bad key name 'nodot'", "key name without a section");
  TCHECK(ds_params_set(ctx, q, "material.mu=abc") == DS_OK, "set abc");
  expect_error(ctx, ds_params_get_double(ctx, q, "material.mu", 0, 0, INFINITY, 0, &v), DS_ERR_INPUT,
               "--set material.mu=abc: not a number", "--set not a number");
  ds_params_set(ctx, q, "material.mu = -1");
  expect_error(ctx, ds_params_get_double(ctx, q, "material.mu", 0, 0, INFINITY, DS_PARAM_LO_OPEN, &v), DS_ERR_INPUT,
               "--set material.mu = -1: must be > 0", "--set out of range");
  expect_error(ctx, DS_PARAMS_ERROR(ctx, q, "material.c", DS_ERR_INPUT, "must be < geometry.R = %g", 0.5), DS_ERR_INPUT,
               ":6: [material] c = 2: must be < geometry.R = 0.5", "cross-key error (file)");
  expect_error(ctx, DS_PARAMS_ERROR(ctx, q, "geometry.R", DS_ERR_INPUT, "too small"), DS_ERR_INPUT,
               "[geometry] R (default): too small", "cross-key error (default)");
  ds_params_destroy(&q);
  ds_params_destroy(&p);
  TCHECK(ds_ctx_alloc_live(ctx) == 0, "allocations leaked: %ld", ds_ctx_alloc_live(ctx));
  unlink(path);
  unlink(path2);
  tmp_path(path, sizeof path, "good.ini");
  unlink(path);
  ds_ctx_destroy(&ctx);
}

/* ---- INI syntax errors ---------------------------------------------------------------------- */

static void test_ini_errors(void)
{
  printf("INI errors:\n");
  ds_ctx *ctx = NULL;
  ds_ctx_create(&ctx);
  char path[512], msg[600];
  /* missing file */
  char dir[256];
  tmp_path(dir, sizeof dir, NULL);
  tmp_path(path, sizeof path, "does_not_exist.ini");
  ds_params *p = NULL;
  ds_params_create(ctx, &p);
  snprintf(msg, sizeof msg, "%s: cannot open case file: No such file or directory", path);
  expect_error(ctx, ds_params_read_ini(ctx, p, path), DS_ERR_INPUT, msg, "missing file");
  snprintf(msg, sizeof msg, "%s: is a directory", dir);
  expect_error(ctx, ds_params_read_ini(ctx, p, dir), DS_ERR_INPUT, msg, "directory");
  ds_params_destroy(&p);

  const char *t = "[material]\nmu = 1\nthis line has no equals sign\n";
  ini_error(ctx, "noeq.ini", t, strlen(t), 3,
            "expected 'key = value' or '[section]', found: this line has no equals sign");
  /* a line of exactly 4096 bytes is accepted, 4097 is not */
  char big[8192];
  strcpy(big, "[s]\nk = ");
  size_t off = strlen(big), row = strlen("k = ");
  memset(big + off, 'x', 4096 - row);
  strcpy(big + off + 4096 - row, "\n");
  {
    char path4k[512];
    write_text("line4096.ini", big, path4k, sizeof path4k);
    ds_params_create(ctx, &p);
    int rc = ds_params_read_ini(ctx, p, path4k);
    const char *val = NULL;
    ds_params_get_string(ctx, p, "s.k", NULL, 0, &val);
    TCHECK(rc == DS_OK && val && strlen(val) == 4096 - row, "4096-byte line: rc %d %s", rc, ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    ds_params_destroy(&p);
    unlink(path4k);
  }
  memset(big + off, 'x', 4097 - row);
  strcpy(big + off + 4097 - row, "\n");
  ini_error(ctx, "line4097.ini", big, strlen(big), 2, "line longer than 4096 bytes");
  static const char nul[] = "[s]\nk = a\0b\n";
  ini_error(ctx, "nul.ini", nul, sizeof nul - 1, 2, "byte 0x00 at column 6 is not text");
  static const char ctl[] = "[s]\nk = \x01\n";
  ini_error(ctx, "control.ini", ctl, sizeof ctl - 1, 2, "byte 0x01 at column 5 is not text");
  static const char bin[] = "[s]\nk = \xff\xfe\n";
  ini_error(ctx, "utf8.ini", bin, sizeof bin - 1, 2, "byte 0xff at column 5 is not text (binary file, or not UTF-8)");
  static const char cr[] = "[s]\nk = a\rb\n";
  ini_error(ctx, "cr.ini", cr, sizeof cr - 1, 2, "byte 0x0d at column 6");
  t = "mu = 1\n[material]\n";
  ini_error(ctx, "nosection.ini", t, strlen(t), 1, "key 'mu' outside a section");
  t = "[material]\nmu = 1\n[other]\n[material]\nmu = 2\n";
  ini_error(ctx, "dup.ini", t, strlen(t), 5, "duplicate key 'mu' in section [material] (first set at line 2)");
  t = "[material\nmu = 1\n";
  ini_error(ctx, "open.ini", t, strlen(t), 1, "section header without closing ']'");
  t = "[bc..left]\n";
  ini_error(ctx, "dots.ini", t, strlen(t), 1, "bad section name [bc..left]: empty component");
  t = "[]\n";
  ini_error(ctx, "emptysec.ini", t, strlen(t), 1, "bad section name []: empty name");
  t = "[a] b\n";
  ini_error(ctx, "after.ini", t, strlen(t), 1, "unexpected text after section header");
  t = "[s]\n = 3\n";
  ini_error(ctx, "nokey.ini", t, strlen(t), 2, "bad key name '': empty name");
  t = "[s]\nk.x = 3\n";
  ini_error(ctx, "dotkey.ini", t, strlen(t), 2, "bad key name 'k.x'");

  /* --set syntax */
  ds_params_create(ctx, &p);
  expect_error(ctx, ds_params_set(ctx, p, "material.mu"), DS_ERR_INPUT, "--set material.mu: expected section.key=value",
               "--set without '='");
  expect_error(ctx, ds_params_set(ctx, p, "mu=1"), DS_ERR_INPUT, "--set mu=1: expected section.key=value",
               "--set without section");
  expect_error(ctx, ds_params_set(ctx, p, "bc..x=1"), DS_ERR_INPUT, "--set bc..x=1: bad section name 'bc.'",
               "--set bad section");
  expect_error(ctx, ds_params_set(ctx, p, "material.=1"), DS_ERR_INPUT, "--set material.=1: bad key name ''",
               "--set empty key");
  TCHECK(ds_params_count(p) == 0, "failed --set added entries");
  ds_params_destroy(&p);
  TCHECK(ds_ctx_alloc_live(ctx) == 0, "allocations leaked: %ld", ds_ctx_alloc_live(ctx));
  ds_ctx_destroy(&ctx);
}

/* ---- unknown keys --------------------------------------------------------------------------- */

static void test_known(void)
{
  printf("unknown keys:\n");
  static const ds_keyspec table[] = {
      {"material.mu", DS_KEY_DOUBLE, .help = "shear modulus"},
      {"material.law", DS_KEY_CHOICE, .help = "law"},
      {"geometry.R", DS_KEY_DOUBLE, .help = "radius"},
      {"bc.*.type", DS_KEY_CHOICE, .help = "boundary condition type"},
      {"bc.*.value", DS_KEY_DOUBLE, .help = "prescribed value"},
      {"monitor.*.*", DS_KEY_STRING, .help = "monitor points"},
  };
  const int n = (int)(sizeof table / sizeof table[0]);
  ds_ctx *ctx = NULL;
  ds_params *p = NULL;
  ds_ctx_create(&ctx);
  ds_params_create(ctx, &p);
  char path[512], w[700];
  write_text("known.ini", "[material]\nmu = 1\nlaw = gent\n[bc.left]\ntype = clamped\n[bc.top.edge]\nvalue = 2\n"
                          "[monitor.tip]\nanything = 1\n",
             path, sizeof path);
  TCHECK(ds_params_read_ini(ctx, p, path) == DS_OK, "read");
  TCHECK(ds_params_check_known(ctx, p, table, n) == DS_OK, "known keys rejected: %s", ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  ds_params_set(ctx, p, "geometry.R=1");
  TCHECK(ds_params_check_known(ctx, p, table, n) == DS_OK, "known --set rejected: %s", ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  ds_params_destroy(&p);

  write_text("unknown.ini", "[material]\nmu = 1\nmuu = 2\n", path, sizeof path);
  ds_params_create(ctx, &p);
  ds_params_read_ini(ctx, p, path);
  snprintf(w, sizeof w, "%s:3: [material] muu = 2: unknown key material.muu (closest valid key: material.mu)", path);
  expect_error(ctx, ds_params_check_known(ctx, p, table, n), DS_ERR_INPUT, w, "unknown file key");
  ds_params_destroy(&p);

  write_text("unknown_bc.ini", "[bc.left]\ntpye = clamped\n", path, sizeof path);
  ds_params_create(ctx, &p);
  ds_params_read_ini(ctx, p, path);
  snprintf(w, sizeof w, "%s:2: [bc.left] tpye = clamped: unknown key bc.left.tpye (closest valid key: bc.left.type)",
           path);
  expect_error(ctx, ds_params_check_known(ctx, p, table, n), DS_ERR_INPUT, w, "unknown key in a family");
  ds_params_destroy(&p);

  ds_params_create(ctx, &p);
  ds_params_set(ctx, p, "geometry.r=0.02");
  expect_error(ctx, ds_params_check_known(ctx, p, table, n), DS_ERR_INPUT,
               "--set geometry.r=0.02: unknown key geometry.r (closest valid key: geometry.R)", "unknown --set key");
  ds_params_destroy(&p);
  ds_params_create(ctx, &p);
  expect_error(ctx, ds_params_set(ctx, p, "bc=1.x"), DS_ERR_INPUT, "expected section.key=value", "dot only in value");
  ds_params_set(ctx, p, "bc.type=clamped");
  expect_error(ctx, ds_params_check_known(ctx, p, table, n), DS_ERR_INPUT,
               "--set bc.type=clamped: unknown key bc.type (closest valid key:", "family needs a subsection");
  ds_params_destroy(&p);
  unlink(path);
  tmp_path(path, sizeof path, "known.ini");
  unlink(path);
  tmp_path(path, sizeof path, "unknown.ini");
  unlink(path);
  TCHECK(ds_ctx_alloc_live(ctx) == 0, "allocations leaked: %ld", ds_ctx_alloc_live(ctx));
  ds_ctx_destroy(&ctx);
}

/* ---- failing allocations ---------------------------------------------------------------------- */

/* The sequence under test; returns the first nonzero status. */
static int sequence(ds_ctx *ctx, const char *path)
{
  ds_params *p = NULL;
  int rc = ds_params_create(ctx, &p);
  if (rc == DS_OK)
    rc = ds_params_read_ini(ctx, p, path);
  for (int i = 0; i < 40 && rc == DS_OK; i++) {
    char a[64];
    snprintf(a, sizeof a, "sec%d.key%d=%d", i % 3, i, i);
    rc = ds_params_set(ctx, p, a);
  }
  double v = 0;
  if (rc == DS_OK)
    rc = ds_params_get_double(ctx, p, "sec1.key7", 0, 0, 100, 0, &v);
  if (rc == DS_OK && v != 7.0)
    rc = DS_ERR_INTERNAL;
  ds_params_destroy(&p);
  return rc;
}

static void test_alloc_sweep(void)
{
  printf("allocation-failure sweep:\n");
  char path[512];
  write_text("sweep.ini", "[material]\nmu = 1\nlaw = gent\n[bc.left]\ntype = clamped\n", path, sizeof path);
  int n_fail = 0, n;
  for (n = 1; n < 1000; n++) {
    ds_ctx *ctx = NULL;
    ds_ctx_create(&ctx);
    ds_ctx_fail_alloc(ctx, n);
    int rc = sequence(ctx, path);
    long live = ds_ctx_alloc_live(ctx);
    TCHECK(live == 0, "fail at allocation %d: %ld allocations leaked", n, live);
    if (rc == DS_OK) {
      ds_ctx_destroy(&ctx);
      break;
    }
    TCHECK(rc == DS_ERR_MEMORY && strstr(ds_ctx_message(ctx), "out of memory"),
           "fail at allocation %d: status %d, message %s", n, rc, ds_ctx_message(ctx));
    n_fail++;
    ds_ctx_destroy(&ctx);
  }
  printf("  ok  %d injected failures unwound cleanly; the sequence needs %d allocations\n", n_fail, n - 1);
  TCHECK(n_fail > 5 && n < 1000, "sweep did not reach success (n = %d)", n);
  unlink(path);
}

int main(void)
{
  char dir[256];
  tmp_path(dir, sizeof dir, NULL);
  if (mkdir(dir, 0700) != 0) {
    fprintf(stderr, "cannot create %s\n", dir);
    return 2;
  }
  test_ctx();
  test_parse();
  test_ini_errors();
  test_known();
  test_alloc_sweep();
  char path[512];
  const char *left[] = {"noeq.ini", "unknown_bc.ini", "bad_values.ini", "line4097.ini", NULL};
  for (int i = 0; left[i]; i++) {
    tmp_path(path, sizeof path, left[i]);
    unlink(path);
  }
  if (rmdir(dir) != 0)
    fprintf(stderr, "note: %s not empty, left in place\n", dir);
  return tdone();
}
