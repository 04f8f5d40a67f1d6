/* runtime/mesh/mesh_gmsh.c: read triangle meshes of order k from Gmsh files (.msh as they are, .geo/CAD meshed at run time) through the deshell-gmsh helper process: options, file checks, the .geo trust scan, the helper's start and limits, its result validated into a ds_mesh.
 *
 * deshell does not link Gmsh (libgmsh brings OpenCASCADE, FLTK, MED: ~90 shared libraries whose loading
 * cost every run 0.1 s, also runs on built-in meshes). The helper program deshell-gmsh links it and runs
 * one session (gmsh_session.c) per read; this file starts it with fork + exec, so Gmsh gets a fresh process
 * (no state shared with deshell's threads) that can be limited and sandboxed as a whole:
 *   - it dies with deshell (PR_SET_PDEATHSIG = SIGKILL; its own session, so a terminal's ^C reaches
 *     deshell, which dies and takes it along), and is killed after mesh.time_limit seconds of wall-clock
 *     time (also RLIMIT_CPU), and its address space is limited to mesh.memory_limit MB (RLIMIT_AS; not in
 *     sanitizer builds, whose shadow memory needs terabytes of address space); no core files;
 *   - unless mesh.trust_geo, it cannot start programs, write files or open connections once Gmsh is
 *     initialised (gmsh_sandbox.c; no RLIMIT_FSIZE: Gmsh's initialisation rewrites FLTK's preference
 *     files), and a .geo that uses a command doing so (or Includes a file that does) is refused before Gmsh
 *     starts, naming file, line and command (scan_geo below);
 *   - mesh.file must be a regular file of at most mesh.file_limit MB (a FIFO or /dev/zero would block
 *     Gmsh or feed it for ever).
 * The helper's stream (gmsh_proto.h) is read with a deadline and validated: counts against each other,
 * ids against the mesh, before anything is used. Orientation and the checks run here, on the received
 * mesh. An unlabelled boundary edge is reported with the Gmsh curves that have no physical name and how to
 * name them, since edge labels are Gmsh physical names.
 *
 * Run-time .geo numbers (opts "set.NAME=VALUE") are passed through a temporary wrapper file that defines
 * them and Includes the original (Gmsh 4.8's API has no parser variables); it is written here, in
 * $TMPDIR, and removed after the read.
 */
#define _GNU_SOURCE /* pipe2 */
#include "mesh/gmsh_proto.h"
#include "mesh/mesh.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
#define DS_NO_AS_LIMIT 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DS_NO_AS_LIMIT 1
#endif
#endif

#define MAX_OPTS DS_GMSH_MAX_OPTS
#define HELPER_NAME "deshell-gmsh"
#define GEO_MAX_DEPTH 16
#define GEO_MAX_FILES 256

void ds_mesh_gmsh_limits_default(ds_mesh_gmsh_limits *lim)
{
  lim->trust_geo = 0;
  lim->time_s = DS_MESH_GMSH_TIME_S;
  lim->memory_mb = DS_MESH_GMSH_MEMORY_MB;
  lim->file_mb = DS_MESH_GMSH_FILE_MB;
}

/* Parsed opts string. */
typedef struct {
  char *buf;                 /* owned copy of opts, tokens point into it */
  double size;               /* Mesh.MeshSizeMax, <= 0: not set */
  int orient_mode;           /* enum ds_mesh_orient_mode */
  double orient_v[3];        /* its point or direction */
  int label_flags;           /* enum ds_mesh_check_flags */
  int raise_linear;          /* raise=linear */
  int nopt;                  /* gmsh.NAME=VALUE options */
  const char *opt_name[MAX_OPTS], *opt_val[MAX_OPTS];
  int nset;                  /* set.NAME=VALUE geo numbers */
  const char *set_name[MAX_OPTS], *set_val[MAX_OPTS];
} read_opts;

/* A decimal number (hexadecimal ones are refused: strtod would take "0x10" as 16). */
static int parse_number(const char *s, double *v)
{
  const char *d = s + (*s == '+' || *s == '-');
  if (d[0] == '0' && (d[1] == 'x' || d[1] == 'X'))
    return 0;
  char *end;
  errno = 0;
  *v = strtod(s, &end);
  return end != s && *end == '\0' && errno == 0 && isfinite(*v);
}

static int is_identifier(const char *s)
{
  if (!((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') || *s == '_'))
    return 0;
  for (; *s; s++)
    if (!((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') || *s == '_'))
      return 0;
  return 1;
}

static int parse_opts(ds_ctx *ctx, const char *path, const char *opts, read_opts *o)
{
  memset(o, 0, sizeof *o);
  o->orient_mode = DS_MESH_ORIENT_KEEP;
  o->label_flags = DS_MESH_CHECK_LABELS_ERROR;
  if (!opts || !opts[0])
    return DS_OK;
  o->buf = ds_strdup(ctx, opts);
  DS_CHECK_ALLOC(ctx, o->buf);
  char *save = NULL;
  for (char *tok = strtok_r(o->buf, ",; \t\n", &save); tok; tok = strtok_r(NULL, ",; \t\n", &save)) {
    char *eq = strchr(tok, '=');
    DS_CHECK(ctx, eq && eq != tok && eq[1], DS_ERR_INPUT, "%s: mesh option '%s': expected key=value", path, tok);
    *eq = '\0';
    const char *key = tok, *val = eq + 1;
    double v;
    if (strcmp(key, "size") == 0) {
      DS_CHECK(ctx, parse_number(val, &v) && v > 0, DS_ERR_INPUT, "%s: mesh option size=%s: must be a number > 0",
               path, val);
      o->size = v;
    } else if (strcmp(key, "orient") == 0) {
      static const char *const dirs[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
      int found = 0;
      memset(o->orient_v, 0, sizeof o->orient_v);
      if (strcmp(val, "keep") == 0) {
        o->orient_mode = DS_MESH_ORIENT_KEEP;
        found = 1;
      } else if (strcmp(val, "origin") == 0) {
        o->orient_mode = DS_MESH_ORIENT_AWAY;
        found = 1;
      }
      for (int d = 0; d < 6 && !found; d++)
        if (strcmp(val, dirs[d]) == 0) {
          o->orient_mode = DS_MESH_ORIENT_ALONG;
          o->orient_v[d / 2] = d % 2 ? -1.0 : 1.0;
          found = 1;
        }
      DS_CHECK(ctx, found, DS_ERR_INPUT, "%s: mesh option orient=%s: expected keep, origin, +x, -x, +y, -y, +z or -z",
               path, val);
    } else if (strcmp(key, "unlabelled") == 0) {
      if (strcmp(val, "error") == 0)
        o->label_flags = DS_MESH_CHECK_LABELS_ERROR;
      else if (strcmp(val, "warn") == 0)
        o->label_flags = DS_MESH_CHECK_LABELS_WARN;
      else if (strcmp(val, "ignore") == 0)
        o->label_flags = DS_MESH_CHECK_LABELS_IGNORE;
      else
        return DS_ERROR(ctx, DS_ERR_INPUT, "%s: mesh option unlabelled=%s: expected error, warn or ignore", path, val);
    } else if (strcmp(key, "raise") == 0) {
      if (strcmp(val, "flat") == 0)
        o->raise_linear = 0;
      else if (strcmp(val, "linear") == 0)
        o->raise_linear = 1;
      else
        return DS_ERROR(ctx, DS_ERR_INPUT, "%s: mesh option raise=%s: expected flat or linear", path, val);
    } else if (strncmp(key, "gmsh.", 5) == 0 && key[5]) {
      DS_CHECK(ctx, o->nopt < MAX_OPTS, DS_ERR_INPUT, "%s: more than %d gmsh.* mesh options", path, MAX_OPTS);
      o->opt_name[o->nopt] = key + 5;
      o->opt_val[o->nopt++] = val;
    } else if (strncmp(key, "set.", 4) == 0 && key[4]) {
      DS_CHECK(ctx, o->nset < MAX_OPTS, DS_ERR_INPUT, "%s: more than %d set.* mesh options", path, MAX_OPTS);
      DS_CHECK(ctx, is_identifier(key + 4) && parse_number(val, &v), DS_ERR_INPUT,
               "%s: mesh option %s=%s: expected set.NAME=NUMBER with NAME an identifier and a decimal number", path,
               key, val);
      o->set_name[o->nset] = key + 4;
      o->set_val[o->nset++] = val;
    } else {
      return DS_ERROR(ctx, DS_ERR_INPUT,
                      "%s: mesh option '%s': unknown key (known: size, orient, unlabelled, raise, gmsh.NAME, set.NAME)",
                      path, key);
    }
  }
  return DS_OK;
}

static int has_ext(const char *path, const char *ext)
{
  size_t n = strlen(path), e = strlen(ext);
  return n > e && strcasecmp(path + n - e, ext) == 0;
}

/* ---- the file itself ----------------------------------------------------------------------- */

/* path must be a regular file of at most lim->file_mb; opened without blocking (a FIFO would block
 * open()), checked on the open descriptor. what: "mesh file" or "file included by ...". */
static int check_regular(ds_ctx *ctx, const char *path, const ds_mesh_gmsh_limits *lim, const char *what)
{
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  DS_CHECK(ctx, fd >= 0, DS_ERR_INPUT, "%s: cannot open the %s: %s", path, what, strerror(errno));
  struct stat st;
  int ok = fstat(fd, &st) == 0;
  const int err = errno;
  close(fd);
  DS_CHECK(ctx, ok, DS_ERR_INPUT, "%s: cannot stat the %s: %s", path, what, strerror(err));
  DS_CHECK(ctx, !S_ISDIR(st.st_mode), DS_ERR_INPUT, "%s: is a directory, not a mesh file", path);
  DS_CHECK(ctx, !S_ISFIFO(st.st_mode), DS_ERR_INPUT,
           "%s: is a FIFO (named pipe), not a mesh file: Gmsh would wait for it for ever", path);
  DS_CHECK(ctx, !S_ISCHR(st.st_mode) && !S_ISBLK(st.st_mode), DS_ERR_INPUT,
           "%s: is a device, not a mesh file: Gmsh would read it for ever", path);
  DS_CHECK(ctx, S_ISREG(st.st_mode), DS_ERR_INPUT, "%s: is not a regular file (a socket?), not a mesh file", path);
  const double mb = (double)st.st_size / (1024.0 * 1024.0);
  DS_CHECK(ctx, mb <= lim->file_mb, DS_ERR_INPUT, "%s: the %s has %lld bytes (%.1f MB), more than mesh.file_limit = "
           "%g MB (raise it if the file is meant to be this large)", path, what, (long long)st.st_size, mb,
           lim->file_mb);
  return DS_OK;
}

/* ---- the .geo trust scan ------------------------------------------------------------------- *
 * Gmsh's .geo commands that run programs or write files. A command is a name used as a statement: the
 * next token is a string, a name (a string expression such as StrCat(...) or View[...]) or, for OnelabRun,
 * '('; "Save = 1;" or "x = Print + 1" are variables. Printf writes a file when its ')' is followed by '>'
 * or '>>'. Comments and strings are skipped; Includes (and Merges of .geo files) given as a string are
 * followed, relative to the including file, as Gmsh does. */

typedef struct {
  const char *word, *does;
} geo_cmd;

static const geo_cmd GEO_CMDS[] = {
    {"SystemCall", "runs a shell command"},  {"System", "runs a shell command"},
    {"NonBlockingSystemCall", "runs a shell command"}, {"OnelabRun", "runs a program"},
    {"CreateDir", "creates a directory"},      {"Print", "writes a picture file"},
    {"Save", "writes a file"},                 {"SendToServer", "sends data to a server"},
};

typedef struct {
  const char *s;
  size_t n, i;
  int line;
} geo_lexer;

static int is_name0(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
static int is_name(char c) { return is_name0(c) || (c >= '0' && c <= '9'); }

/* Skip blanks and comments; returns the next character (0 at the end). */
static char geo_skip(geo_lexer *L)
{
  while (L->i < L->n) {
    char c = L->s[L->i];
    if (c == '\n') {
      L->line++;
      L->i++;
    } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      L->i++;
    } else if (c == '/' && L->i + 1 < L->n && L->s[L->i + 1] == '/') {
      while (L->i < L->n && L->s[L->i] != '\n')
        L->i++;
    } else if (c == '/' && L->i + 1 < L->n && L->s[L->i + 1] == '*') {
      L->i += 2;
      while (L->i + 1 < L->n && !(L->s[L->i] == '*' && L->s[L->i + 1] == '/')) {
        if (L->s[L->i] == '\n')
          L->line++;
        L->i++;
      }
      L->i = L->i + 2 < L->n ? L->i + 2 : L->n;
    } else {
      return c;
    }
  }
  return '\0';
}

/* At a '"': skip the string; *lit gets its contents' span (escapes kept). */
static void geo_string(geo_lexer *L, size_t *lit0, size_t *lit1)
{
  L->i++;
  *lit0 = L->i;
  while (L->i < L->n && L->s[L->i] != '"') {
    if (L->s[L->i] == '\\' && L->i + 1 < L->n)
      L->i++;
    if (L->s[L->i] == '\n')
      L->line++;
    L->i++;
  }
  *lit1 = L->i;
  if (L->i < L->n)
    L->i++;
}

static int scan_geo(ds_ctx *ctx, const char *path, const ds_mesh_gmsh_limits *lim, int depth, int *nfiles);

/* A literal Include/Merge target: the path relative to the including file, scanned as a .geo. */
static int scan_include(ds_ctx *ctx, const char *from, const char *lit, size_t n, const ds_mesh_gmsh_limits *lim,
                        int depth, int *nfiles)
{
  char target[4096];
  const char *slash = strrchr(from, '/');
  int w;
  if (lit[0] == '/' || !slash)
    w = snprintf(target, sizeof target, "%.*s", (int)n, lit);
  else
    w = snprintf(target, sizeof target, "%.*s/%.*s", (int)(slash - from), from, (int)n, lit);
  if (w < 0 || (size_t)w >= sizeof target || memchr(lit, '\\', n))
    return DS_OK; /* not a plain path: Gmsh resolves it, the sandbox covers it */
  struct stat st;
  if (stat(target, &st) != 0)
    return DS_OK; /* Gmsh will report the missing file */
  return scan_geo(ctx, target, lim, depth + 1, nfiles);
}

static int scan_geo(ds_ctx *ctx, const char *path, const ds_mesh_gmsh_limits *lim, int depth, int *nfiles)
{
  DS_CHECK(ctx, depth <= GEO_MAX_DEPTH && *nfiles < GEO_MAX_FILES, DS_ERR_INPUT,
           "%s: Includes nested deeper than %d or more than %d files: deshell cannot check them (mesh.trust_geo = "
           "true reads the file unchecked)", path, GEO_MAX_DEPTH, GEO_MAX_FILES);
  (*nfiles)++;
  DS_CALL(ctx, check_regular(ctx, path, lim, depth ? "included file" : "mesh file"));
  FILE *f = fopen(path, "rb");
  DS_CHECK(ctx, f, DS_ERR_INPUT, "%s: cannot open the file: %s", path, strerror(errno));
  char *buf = NULL;
  size_t n = 0, cap = 0;
  int rc = DS_OK;
  for (;;) {
    if (n == cap) {
      size_t nc = cap ? 2 * cap : 65536;
      char *nb = ds_realloc(ctx, buf, nc, 1);
      DS_CHECK_ALLOC_GOTO(ctx, rc, done, nb);
      buf = nb;
      cap = nc;
    }
    size_t r = fread(buf + n, 1, cap - n, f);
    n += r;
    if (r == 0)
      break;
  }
  DS_CHECK_GOTO(ctx, rc, done, !ferror(f), DS_ERR_INPUT, "%s: cannot read the file: %s", path, strerror(errno));
  geo_lexer L = {buf, n, 0, 1};
  char c;
  while ((c = geo_skip(&L)) != '\0') {
    if (c == '"') {
      size_t a, b;
      geo_string(&L, &a, &b);
      continue;
    }
    if (!is_name0(c)) {
      L.i++;
      continue;
    }
    const size_t w0 = L.i;
    while (L.i < L.n && is_name(L.s[L.i]))
      L.i++;
    const size_t wn = L.i - w0;
    const char *word = L.s + w0;
    const int line = L.line;
    const char next = geo_skip(&L);
    for (size_t k = 0; k < sizeof GEO_CMDS / sizeof GEO_CMDS[0]; k++)
      if (strlen(GEO_CMDS[k].word) == wn && !strncmp(word, GEO_CMDS[k].word, wn) &&
          (next == '"' || is_name0(next) || (next == '(' && !strcmp(GEO_CMDS[k].word, "OnelabRun")))) {
        rc = DS_ERROR(ctx, DS_ERR_INPUT,
                      "%s:%d: %s %s, which deshell does not let a .geo do unless mesh.trust_geo = true (set it if "
                      "you trust the file)", path, line, GEO_CMDS[k].word, GEO_CMDS[k].does);
        goto done;
      }
    if (wn == 6 && !strncmp(word, "Printf", 6) && next == '(') {
      int nest = 0;
      do {
        char d = geo_skip(&L);
        if (d == '"') {
          size_t a, b;
          geo_string(&L, &a, &b);
          continue;
        }
        if (d == '\0')
          break;
        nest += (d == '(') - (d == ')');
        L.i++;
      } while (nest > 0);
      if (geo_skip(&L) == '>') {
        rc = DS_ERROR(ctx, DS_ERR_INPUT,
                      "%s:%d: Printf(...) > file writes a file, which deshell does not let a .geo do unless "
                      "mesh.trust_geo = true (set it if you trust the file)", path, line);
        goto done;
      }
    }
    const int inc = wn == 7 && !strncmp(word, "Include", 7), mrg = wn == 5 && !strncmp(word, "Merge", 5);
    if ((inc || mrg) && next == '"') {
      size_t a, b;
      geo_string(&L, &a, &b);
      char lit[4096];
      if (b - a < sizeof lit) {
        memcpy(lit, L.s + a, b - a);
        lit[b - a] = '\0';
        if (inc || has_ext(lit, ".geo"))
          DS_CALL_GOTO(ctx, rc, done, scan_include(ctx, path, lit, b - a, lim, depth, nfiles));
      }
    }
  }
done:
  fclose(f);
  ds_free(ctx, buf);
  return rc;
}

/* Write the wrapper "NAME = VALUE; ... Include "<abs path>";" to a new temporary .geo file. */
static int write_wrapper(ds_ctx *ctx, const char *path, const read_opts *o, char *tmp, size_t ntmp)
{
  char *abs = realpath(path, NULL);
  DS_CHECK(ctx, abs, DS_ERR_INPUT, "%s: cannot resolve the path: %s", path, strerror(errno));
  int rc = DS_OK;
  FILE *f = NULL;
  tmp[0] = '\0';
  if (strchr(abs, '"')) {
    rc = DS_ERROR(ctx, DS_ERR_INPUT, "%s: set.* options need a path without '\"'", path);
    goto done;
  }
  const char *dir = getenv("TMPDIR");
  int w = snprintf(tmp, ntmp, "%s/deshell_mesh_XXXXXX.geo", dir && dir[0] ? dir : "/tmp");
  if (w < 0 || (size_t)w >= ntmp) {
    tmp[0] = '\0';
    rc = DS_ERROR(ctx, DS_ERR_IO, "%s: temporary directory path too long", path);
    goto done;
  }
  int fd = mkstemps(tmp, 4);
  if (fd < 0) {
    rc = DS_ERROR(ctx, DS_ERR_IO, "%s: cannot create the temporary file %s: %s", path, tmp, strerror(errno));
    tmp[0] = '\0';
    goto done;
  }
  f = fdopen(fd, "w");
  if (!f) {
    close(fd);
    rc = DS_ERROR(ctx, DS_ERR_IO, "%s: cannot write the temporary file %s: %s", path, tmp, strerror(errno));
    goto done;
  }
  for (int i = 0; i < o->nset; i++)
    fprintf(f, "%s = %s;\n", o->set_name[i], o->set_val[i]);
  fprintf(f, "Include \"%s\";\n", abs);
  if (fclose(f) != 0)
    rc = DS_ERROR(ctx, DS_ERR_IO, "%s: cannot write the temporary file %s: %s", path, tmp, strerror(errno));
done:
  free(abs);
  return rc;
}

/* ---- the helper process -------------------------------------------------------------------- */

static int executable(const char *p)
{
  struct stat st;
  return stat(p, &st) == 0 && S_ISREG(st.st_mode) && access(p, X_OK) == 0;
}

/* $DESHELL_GMSH_HELPER, or deshell-gmsh next to the running program, or in ../libexec/deshell/. */
static int find_helper(ds_ctx *ctx, char *buf, size_t n)
{
  const char *env = getenv("DESHELL_GMSH_HELPER");
  if (env && env[0]) {
    DS_CHECK(ctx, strlen(env) < n && executable(env), DS_ERR_LIBRARY,
             "DESHELL_GMSH_HELPER = %s: not an executable file (the Gmsh helper " HELPER_NAME ")", env);
    snprintf(buf, n, "%s", env);
    return DS_OK;
  }
  char exe[4096];
  ssize_t l = readlink("/proc/self/exe", exe, sizeof exe - 1);
  DS_CHECK(ctx, l > 0, DS_ERR_LIBRARY, "cannot find the running program (/proc/self/exe: %s), so not the Gmsh helper "
           HELPER_NAME ": set DESHELL_GMSH_HELPER", strerror(errno));
  exe[l] = '\0';
  char *slash = strrchr(exe, '/');
  if (slash)
    *slash = '\0';
  const char *dir = slash ? exe : ".";
  int w = snprintf(buf, n, "%s/" HELPER_NAME, dir);
  if (w > 0 && (size_t)w < n && executable(buf))
    return DS_OK;
  w = snprintf(buf, n, "%s/../libexec/deshell/" HELPER_NAME, dir);
  if (w > 0 && (size_t)w < n && executable(buf))
    return DS_OK;
  return DS_ERROR(ctx, DS_ERR_LIBRARY,
                  "the Gmsh helper " HELPER_NAME " is neither in %s nor in %s/../libexec/deshell: deshell reads .msh "
                  "and .geo files through it (build the target " HELPER_NAME ", or set DESHELL_GMSH_HELPER)",
                  dir, dir);
}


/* Start the helper on file (name = path for messages) with its descriptor 3 the write end of a new pipe;
 * *rfd the read end. Everything the child does between fork and exec is async-signal-safe. */
static int spawn_helper(ds_ctx *ctx, const char *helper, const char *path, const char *file, int k,
                        const read_opts *o, const ds_mesh_gmsh_limits *lim, pid_t *pid_out, int *rfd)
{
  char korder[16], ksize[64], optbuf[MAX_OPTS][512];
  const char *argv[16 + 2 * MAX_OPTS];
  int a = 0;
  argv[a++] = helper;
  argv[a++] = "--name";
  argv[a++] = path;
  snprintf(korder, sizeof korder, "%d", k);
  argv[a++] = "--order";
  argv[a++] = korder;
  if (o->size > 0) {
    snprintf(ksize, sizeof ksize, "%.17g", o->size);
    argv[a++] = "--size";
    argv[a++] = ksize;
  }
  if (o->raise_linear) {
    argv[a++] = "--raise";
    argv[a++] = "linear";
  }
  for (int i = 0; i < o->nopt; i++) {
    int w = snprintf(optbuf[i], sizeof optbuf[i], "%s=%s", o->opt_name[i], o->opt_val[i]);
    DS_CHECK(ctx, w > 0 && (size_t)w < sizeof optbuf[i], DS_ERR_INPUT, "%s: mesh option gmsh.%s: too long", path,
             o->opt_name[i]);
    argv[a++] = "--option";
    argv[a++] = optbuf[i];
  }
  if (lim->trust_geo)
    argv[a++] = "--trust";
  if (ds_ctx_verbosity(ctx) >= DS_LOG_DEBUG)
    argv[a++] = "--verbose";
  argv[a++] = file;
  argv[a] = NULL;

  /* limits, computed before fork */
  const rlim_t cpu = (rlim_t)ceil(lim->time_s) + 1;
  const struct rlimit rl_cpu = {cpu, cpu + 1}, rl_zero = {0, 0};
#ifndef DS_NO_AS_LIMIT
  const int as_limit = lim->memory_mb > 0;
  const double as_bytes = lim->memory_mb * 1024.0 * 1024.0;
  const rlim_t as = as_bytes >= (double)RLIM_INFINITY ? RLIM_INFINITY : (rlim_t)as_bytes;
  const struct rlimit rl_as = {as, as};
#endif
  int pfd[2];
  DS_CHECK(ctx, pipe2(pfd, O_CLOEXEC) == 0, DS_ERR_IO, "%s: cannot create a pipe for the Gmsh helper: %s", path,
           strerror(errno));
  const pid_t parent = getpid();
  fflush(NULL); /* nothing buffered may be written twice */
  pid_t pid = fork();
  if (pid < 0) {
    const int err = errno;
    close(pfd[0]);
    close(pfd[1]);
    return DS_ERROR(ctx, DS_ERR_IO, "%s: cannot start the Gmsh helper: %s", path, strerror(err));
  }
  if (pid == 0) {
    /* child: die with deshell, own session (no terminal), descriptors 0-2 /dev/null and 3 the pipe */
    if (prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || getppid() != parent)
      _exit(126);
    setsid();
    int dn = open("/dev/null", O_RDWR);
    if (dn < 0 || dup2(dn, 0) < 0 || dup2(dn, 1) < 0 || dup2(dn, 2) < 0 || dup2(pfd[1], DS_GMSH_FD) < 0)
      _exit(126);
    for (int fd = DS_GMSH_FD + 1; fd < 1024; fd++) /* the rest (O_CLOEXEC or not) */
      close(fd);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, NULL);
    signal(SIGPIPE, SIG_DFL);
    if (setrlimit(RLIMIT_CPU, &rl_cpu) != 0 || setrlimit(RLIMIT_CORE, &rl_zero) != 0)
      _exit(126);
#ifndef DS_NO_AS_LIMIT
    if (as_limit && setrlimit(RLIMIT_AS, &rl_as) != 0)
      _exit(126);
#endif
    extern char **environ;
    execve(helper, (char *const *)argv, environ);
    _exit(127);
  }
  close(pfd[1]);
  *pid_out = pid;
  *rfd = pfd[0];
  return DS_OK;
}

/* ---- the helper's stream ------------------------------------------------------------------- */

enum { RD_OK = 0, RD_EOF = 1, RD_TIMEOUT = 2, RD_ERROR = 3 };

typedef struct {
  int fd;
  double deadline;
} stream;

static int rd(stream *s, void *p, size_t n)
{
  char *c = p;
  while (n > 0) {
    const double left = s->deadline - ds_wall_seconds();
    if (left <= 0)
      return RD_TIMEOUT;
    struct pollfd pf = {s->fd, POLLIN, 0};
    const int r = poll(&pf, 1, left > 3600 ? 3600000 : (int)ceil(left * 1000));
    if (r < 0 && errno == EINTR)
      continue;
    if (r < 0)
      return RD_ERROR;
    if (r == 0)
      continue; /* the deadline is checked above */
    ssize_t got = read(s->fd, c, n);
    if (got < 0 && (errno == EINTR || errno == EAGAIN))
      continue;
    if (got < 0)
      return RD_ERROR;
    if (got == 0)
      return RD_EOF;
    c += got;
    n -= (size_t)got;
  }
  return RD_OK;
}

#define RD(s, p, n)                                                                     \
  do {                                                                                  \
    int rd_rc_ = rd((s), (p), (n));                                                     \
    if (rd_rc_ != RD_OK) {                                                              \
      *how = rd_rc_;                                                                    \
      goto done;                                                                        \
    }                                                                                   \
  } while (0)

/* What the helper sent besides the mesh: the curves in no physical curve. */
typedef struct {
  int n;
  int *tag, *nedge, **edges;
} free_curves;

static void free_curves_free(ds_ctx *ctx, free_curves *fc)
{
  for (int i = 0; i < fc->n; i++)
    ds_free(ctx, fc->edges ? fc->edges[i] : NULL);
  ds_free(ctx, fc->tag);
  ds_free(ctx, fc->nedge);
  ds_free(ctx, fc->edges);
  memset(fc, 0, sizeof *fc);
}

/* The MESH record's body (its [type][len] already read): every count and id validated. On a short stream
 * *how is set and DS_OK returned with *out = NULL. */
static int get_mesh(ds_ctx *ctx, stream *s, const char *path, double memory_mb, ds_mesh **out, free_curves *fc,
                    int *how)
{
  int rc = DS_OK;
  ds_mesh *m = NULL;
  int *items = NULL;
  char *name = NULL;
  int hdr[5];
  RD(s, hdr, sizeof hdr);
  const int order = hdr[0], nnode = hdr[1], nelem = hdr[2], nlabel = hdr[3], ncurve = hdr[4];
  DS_CHECK_GOTO(ctx, rc, done,
                order >= 1 && order <= DS_MESH_MAX_ORDER && nelem >= 1 && nelem <= INT_MAX / DS_MESH_NLOC(order) &&
                    nnode >= 3 && nnode <= nelem * DS_MESH_NLOC(order) && nlabel >= 0 && nlabel <= 1 << 20 &&
                    ncurve >= 0 && ncurve <= 1 << 20,
                DS_ERR_INPUT, "%s: the Gmsh helper sent an inconsistent mesh (order %d, %d nodes, %d elements)", path,
                order, nnode, nelem);
  /* the helper held the mesh within its memory limit: a larger claim is not allocated */
  DS_CHECK_GOTO(ctx, rc, done,
                memory_mb <= 0 ||
                    24.0 * nnode + 4.0 * DS_MESH_NLOC(order) * (double)nelem <= memory_mb * 1024.0 * 1024.0,
                DS_ERR_INPUT, "%s: the Gmsh helper sent a mesh larger than its memory limit (%d nodes, %d elements)",
                path, nnode, nelem);
  DS_CALL_GOTO(ctx, rc, done, ds_mesh_create(ctx, order, nnode, nelem, path, &m));
  RD(s, m->x, sizeof(double) * 3 * (size_t)nnode);
  RD(s, m->elem, sizeof(int) * (size_t)nelem * (size_t)m->nloc);
  DS_CALL_GOTO(ctx, rc, done, ds_mesh_build(ctx, m));
  for (int l = 0; l < nlabel; l++) {
    int lh[3];
    RD(s, lh, sizeof lh);
    const int dim = lh[0], n = lh[1], nl = lh[2];
    DS_CHECK_GOTO(ctx, rc, done,
                  (dim == DS_MESH_EDGES || dim == DS_MESH_ELEMENTS) && n >= 0 &&
                      n <= (dim == DS_MESH_EDGES ? m->nedge : m->nelem) && nl >= 1 && nl <= 4096,
                  DS_ERR_INPUT, "%s: the Gmsh helper sent an inconsistent label (%d items of dimension %d)", path, n,
                  dim);
    name = ds_malloc(ctx, (size_t)nl + 1, 1);
    items = ds_malloc(ctx, (size_t)n, sizeof *items);
    DS_CHECK_ALLOC_GOTO(ctx, rc, done, name && items);
    RD(s, name, (size_t)nl);
    RD(s, items, sizeof *items * (size_t)n);
    name[nl] = '\0';
    DS_CHECK_GOTO(ctx, rc, done, strlen(name) == (size_t)nl, DS_ERR_INPUT, "%s: a physical name contains a NUL byte",
                  path);
    DS_CALL_GOTO(ctx, rc, done, ds_mesh_label_add(ctx, m, name, dim, n, items));
    ds_free(ctx, name);
    ds_free(ctx, items);
    name = NULL;
    items = NULL;
  }
  if (ncurve > 0) {
    fc->tag = ds_calloc(ctx, (size_t)ncurve, sizeof *fc->tag);
    fc->nedge = ds_calloc(ctx, (size_t)ncurve, sizeof *fc->nedge);
    fc->edges = ds_calloc(ctx, (size_t)ncurve, sizeof *fc->edges);
    DS_CHECK_ALLOC_GOTO(ctx, rc, done, fc->tag && fc->nedge && fc->edges);
  }
  for (int c = 0; c < ncurve; c++) {
    int ch[2];
    RD(s, ch, sizeof ch);
    DS_CHECK_GOTO(ctx, rc, done, ch[1] >= 0 && ch[1] <= m->nedge, DS_ERR_INPUT,
                  "%s: the Gmsh helper sent an inconsistent curve (%d edges)", path, ch[1]);
    fc->tag[c] = ch[0];
    fc->nedge[c] = ch[1];
    fc->edges[c] = ds_malloc(ctx, (size_t)ch[1], sizeof(int));
    DS_CHECK_ALLOC_GOTO(ctx, rc, done, fc->edges[c]);
    fc->n = c + 1;
    RD(s, fc->edges[c], sizeof(int) * (size_t)ch[1]);
    for (int i = 0; i < ch[1]; i++)
      DS_CHECK_GOTO(ctx, rc, done, fc->edges[c][i] >= 0 && fc->edges[c][i] < m->nedge, DS_ERR_INPUT,
                    "%s: the Gmsh helper sent an edge id out of range", path);
  }
  *out = m;
  m = NULL;
done:
  ds_free(ctx, name);
  ds_free(ctx, items);
  ds_mesh_destroy(&m);
  return rc;
}

/* Read records until the result. Returns DS_OK with *out (a mesh); or DS_OK with *err_st (< 0) and text the
 * helper's ERROR; or DS_OK with *out = NULL, *err_st = 0 and *how the reason the stream ended (RD_*); or an
 * error of its own (a malformed stream, memory). text has DS_GMSH_MAX_TEXT + 1 bytes. */
static int receive(ds_ctx *ctx, stream *s, const char *path, double memory_mb, ds_mesh **out, free_curves *fc,
                   int *how, int *err_st, char *text)
{
  int rc = DS_OK;
  *out = NULL;
  *how = RD_OK;
  *err_st = 0;
  for (;;) {
    int head[2];
    RD(s, head, sizeof head);
    if (head[0] == DS_GMSH_REC_MESH && head[1] == 0) {
      rc = get_mesh(ctx, s, path, memory_mb, out, fc, how);
      goto done;
    }
    DS_CHECK_GOTO(ctx, rc, done,
                  (head[0] == DS_GMSH_REC_LOG || head[0] == DS_GMSH_REC_ERROR) && head[1] >= (int)sizeof(int) &&
                      head[1] <= DS_GMSH_MAX_TEXT,
                  DS_ERR_INPUT, "%s: the Gmsh helper sent a malformed record (type %d, length %d)", path, head[0],
                  head[1]);
    int level;
    const size_t len = (size_t)head[1] - sizeof(int);
    RD(s, &level, sizeof level);
    RD(s, text, len);
    text[len] = '\0';
    for (char *c = text; *c; c++) /* shown on a terminal: no control characters */
      if ((unsigned char)*c < 0x20 && *c != '\n')
        *c = '?';
    if (head[0] == DS_GMSH_REC_ERROR) {
      *err_st = level < 0 && level >= DS_ERR_INTERNAL ? level : DS_ERR_INPUT;
      goto done;
    }
    if (level >= DS_LOG_WARN && level <= DS_LOG_DEBUG) {
      if (!strncmp(text, path, strlen(path))) /* the session's own message */
        ds_log(ctx, level, "%s", text);
      else
        ds_log(ctx, level, "gmsh: %s", text);
    }
  }
done:
  return rc;
}

/* The first boundary edge in no edge label, -1 if none. */
static int first_unlabelled(ds_ctx *ctx, const ds_mesh *m, int *nun)
{
  unsigned char *lab = ds_calloc(ctx, (size_t)m->nedge, 1);
  if (!lab)
    return -2;
  for (int l = 0; l < m->nlabel; l++)
    if (m->label[l].dim == DS_MESH_EDGES)
      for (int i = 0; i < m->label[l].n; i++)
        lab[m->label[l].items[i]] = 1;
  int first = -1;
  *nun = 0;
  for (int E = 0; E < m->nedge; E++)
    if (m->edge_nelem[E] == 1 && !lab[E]) {
      if (first < 0)
        first = E;
      (*nun)++;
    }
  ds_free(ctx, lab);
  return first;
}

/* The unlabelled-boundary error, with the Gmsh curves that carry such edges and how to name them. */
static int unlabelled_error(ds_ctx *ctx, const ds_mesh *m, const char *path, const free_curves *fc)
{
  int nun = 0;
  const int first = first_unlabelled(ctx, m, &nun);
  DS_CHECK(ctx, first != -2, DS_ERR_MEMORY, "%s: out of memory", path);
  if (first < 0)
    return DS_OK;
  char curves[256] = "";
  size_t w = 0;
  int ncur = 0, firstcur = -1;
  for (int c = 0; c < fc->n; c++) {
    int bnd = 0;
    for (int i = 0; i < fc->nedge[c] && !bnd; i++)
      bnd = m->edge_nelem[fc->edges[c][i]] == 1;
    if (!bnd)
      continue;
    for (int i = 0; i < fc->nedge[c]; i++)
      if (fc->edges[c][i] == first)
        firstcur = fc->tag[c];
    if (ncur < 8 && w < sizeof curves - 16)
      w += (size_t)snprintf(curves + w, sizeof curves - w, "%s%d", ncur ? ", " : "", fc->tag[c]);
    else if (ncur == 8 && w < sizeof curves - 8)
      w += (size_t)snprintf(curves + w, sizeof curves - w, ", ...");
    ncur++;
  }
  const double *a = m->x[m->vert_node[m->edge_vert[first][0]]], *b = m->x[m->vert_node[m->edge_vert[first][1]]];
  char where[sizeof curves + 128];
  if (ncur > 0)
    snprintf(where, sizeof where, "; it lies on Gmsh curve %d, and the boundary curve%s %s %s in no physical curve",
             firstcur >= 0 ? firstcur : fc->tag[0], ncur > 1 ? "s" : "", curves, ncur > 1 ? "are" : "is");
  else
    where[0] = '\0';
  const int is_msh = has_ext(path, ".msh");
  return DS_ERROR(ctx, DS_ERR_INPUT,
                  "%s: boundary edge %d ((%g, %g, %g)-(%g, %g, %g)) of element %d is in no edge label (%d unlabelled "
                  "boundary edges)%s: edge labels are Gmsh physical curve names; name the curves in the .geo%s, e.g. "
                  "Physical Curve(\"clamp\") = {%d}; (mesh.options = unlabelled=warn accepts unlabelled free edges)",
                  path, first, a[0], a[1], a[2], b[0], b[1], b[2], m->edge_elem[first][0], nun, where,
                  is_msh ? " the mesh was made from and mesh it again" : "", firstcur >= 0 ? firstcur : 1);
}

/* Orientation and checks of the received mesh. */
static int finish(ds_ctx *ctx, ds_mesh *m, const char *path, const read_opts *o, const free_curves *fc)
{
  /* duplicates and non-manifold edges are named before orienting */
  DS_CALL(ctx, ds_mesh_check_ex(ctx, m, DS_MESH_CHECK_TOPOLOGY | DS_MESH_CHECK_LABELS_IGNORE, NULL));
  DS_CALL(ctx, ds_mesh_orient(ctx, m, o->orient_mode, o->orient_v, NULL));
  if (o->label_flags == DS_MESH_CHECK_LABELS_ERROR) {
    DS_CALL(ctx, ds_mesh_check_ex(ctx, m, DS_MESH_CHECK_LABELS_IGNORE, NULL));
    DS_CALL(ctx, unlabelled_error(ctx, m, path, fc));
  } else {
    DS_CALL(ctx, ds_mesh_check_ex(ctx, m, o->label_flags, NULL));
  }
  return DS_OK;
}

/* Reap pid; kill it first if it is still running after `grace` seconds. *maxrss_mb: its peak resident
 * memory (0 if unknown). */
static int reap(pid_t pid, double grace, int *wst, double *maxrss_mb)
{
  const double until = ds_wall_seconds() + grace;
  *maxrss_mb = 0;
  for (;;) {
    struct rusage ru;
    pid_t r = wait4(pid, wst, grace > 0 ? WNOHANG : 0, &ru);
    if (r == pid)
      *maxrss_mb = (double)ru.ru_maxrss / 1024.0;
    if (r == pid)
      return 0;
    if (r < 0 && errno == EINTR)
      continue;
    if (r < 0) { /* ECHILD: SIGCHLD ignored by the caller, the child was reaped already, status unknown */
      *wst = 0;
      return errno == ECHILD ? 0 : -1;
    }
    if (ds_wall_seconds() >= until) {
      kill(pid, SIGKILL);
      grace = 0;
    } else {
      struct timespec ts = {0, 2000000};
      nanosleep(&ts, NULL);
    }
  }
}

int ds_mesh_gmsh_collect(ds_ctx *ctx, const char *path, const char *opts, const ds_mesh_gmsh_limits *lim_in, int fd,
                         pid_t pid, ds_mesh **out)
{
  ds_mesh_gmsh_limits lim;
  if (lim_in)
    lim = *lim_in;
  else
    ds_mesh_gmsh_limits_default(&lim);
  *out = NULL;
  read_opts o;
  free_curves fc;
  memset(&fc, 0, sizeof fc);
  ds_mesh *m = NULL;
  int how = RD_OK, err_st = 0, wst = 0;
  char *text = ds_malloc(ctx, DS_GMSH_MAX_TEXT + 1, 1);
  int rc = text ? parse_opts(ctx, path, opts, &o) : ds_ctx_trace(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__);
  if (!text)
    memset(&o, 0, sizeof o);
  stream s = {fd, ds_wall_seconds() + lim.time_s};
  if (rc == DS_OK)
    rc = receive(ctx, &s, path, lim.memory_mb, &m, &fc, &how, &err_st, text);
  close(fd);
  /* the stream is over: the helper exits now (its result is in, or it died), or it is stuck (time limit)
   * or sent something unusable: then it is killed */
  const int stop = how == RD_TIMEOUT || rc != DS_OK;
  if (stop)
    kill(pid, SIGKILL);
  double rss_mb = 0;
  const int reaped = reap(pid, stop ? 0 : 5.0, &wst, &rss_mb);
  if (rc == DS_OK && err_st) {
    if (err_st == DS_ERR_MEMORY && lim.memory_mb > 0) /* an allocation failed: the helper's SIGABRT handler */
      rc = DS_ERROR(ctx, DS_ERR_INPUT,
                    "%s: Gmsh ran out of memory (at %.0f MB resident): mesh.memory_limit = %g MB (raise it if the mesh "
                    "is meant to be this large)", path, rss_mb, lim.memory_mb);
    else if (reaped == 0 && WIFEXITED(wst) && WEXITSTATUS(wst) == DS_GMSH_EXIT_BLOCKED)
      rc = DS_ERROR(ctx, DS_ERR_INPUT,
                    "%s: Gmsh was stopped: %s, which deshell does not let a .geo do unless mesh.trust_geo = true (set "
                    "it if you trust the file)", path, text);
    else if (!strncmp(text, path, strlen(path))) /* the helper's message: the file and the entity, then its trace */
      rc = ds_error(ctx, err_st, __FILE__, __LINE__, __func__, "%s", text);
    else
      rc = ds_error(ctx, err_st, __FILE__, __LINE__, __func__, "%s: %s", path, text);
  } else if (rc == DS_OK && !m) {
    if (how == RD_TIMEOUT || (WIFSIGNALED(wst) && WTERMSIG(wst) == SIGXCPU))
      rc = DS_ERROR(ctx, DS_ERR_INPUT,
                    "%s: Gmsh did not finish within mesh.time_limit = %g s (a .geo that loops, a file that never ends, "
                    "or a mesh that takes longer: raise mesh.time_limit if it is meant to)",
                    path, lim.time_s);
    else if (reaped != 0)
      rc = DS_ERROR(ctx, DS_ERR_IO, "%s: waitpid for the Gmsh helper failed: %s", path, strerror(errno));
    else if (WIFSIGNALED(wst) && WTERMSIG(wst) == SIGSYS) /* a denied call with signals blocked (system()) */
      rc = DS_ERROR(ctx, DS_ERR_INPUT,
                    "%s: Gmsh was stopped: the file tried to start a program, or to write, create or delete a file, "
                    "which deshell does not let a .geo do unless mesh.trust_geo = true (set it if you trust the file)",
                    path);
    else if (WIFSIGNALED(wst) && lim.memory_mb > 0 && rss_mb >= 0.5 * lim.memory_mb)
      /* killed with most of the limit resident (the kernel's OOM killer, or an abort the handler did not
       * recognise) */
      rc = DS_ERROR(ctx, DS_ERR_INPUT,
                    "%s: Gmsh ran out of memory (signal %d, %s, at %.0f MB resident): mesh.memory_limit = %g MB (raise "
                    "it if the mesh is meant to be this large)", path, WTERMSIG(wst), strsignal(WTERMSIG(wst)), rss_mb,
                    lim.memory_mb);
    else if (WIFSIGNALED(wst))
      rc = DS_ERROR(ctx, DS_ERR_INPUT, "%s: Gmsh crashed reading the file (signal %d, %s): the file is malformed",
                    path, WTERMSIG(wst), strsignal(WTERMSIG(wst)));
    else if (WIFEXITED(wst) && (WEXITSTATUS(wst) == 126 || WEXITSTATUS(wst) == 127))
      rc = DS_ERROR(ctx, DS_ERR_LIBRARY, "%s: the Gmsh helper could not be started (exit status %d)", path,
                    WEXITSTATUS(wst));
    else
      rc = DS_ERROR(ctx, DS_ERR_INPUT, "%s: Gmsh stopped reading the file (exit status %d): the file is malformed",
                    path, WIFEXITED(wst) ? WEXITSTATUS(wst) : -1);
  }
  ds_free(ctx, text);
  if (rc == DS_OK)
    rc = finish(ctx, m, path, &o, &fc);
  free_curves_free(ctx, &fc);
  ds_free(ctx, o.buf);
  if (rc != DS_OK) {
    ds_mesh_destroy(&m);
    return ds_ctx_trace(ctx, rc, __FILE__, __LINE__, __func__);
  }
  *out = m;
  return DS_OK;
}

int ds_mesh_read_gmsh_ex(ds_ctx *ctx, const char *path, int k, const char *opts, const ds_mesh_gmsh_limits *lim_in,
                         ds_mesh **out)
{
  DS_CHECK(ctx, out && path && path[0], DS_ERR_INPUT, "ds_mesh_read_gmsh: no file name or output pointer");
  *out = NULL;
  DS_CHECK(ctx, k >= 0 && k <= DS_MESH_MAX_ORDER, DS_ERR_INPUT,
           "%s: element order k = %d: must be 1..%d (or 0 = the file's)", path, k, DS_MESH_MAX_ORDER);
  ds_mesh_gmsh_limits lim;
  if (lim_in)
    lim = *lim_in;
  else
    ds_mesh_gmsh_limits_default(&lim);
  DS_CHECK(ctx, lim.time_s > 0 && lim.time_s <= 1e7 && lim.memory_mb >= 0 && lim.file_mb > 0, DS_ERR_INPUT,
           "%s: Gmsh limits: time %g s, memory %g MB, file %g MB: must be positive", path, lim.time_s, lim.memory_mb,
           lim.file_mb);
  read_opts o;
  int rc = parse_opts(ctx, path, opts, &o);
  char tmp[4096] = "", helper[4096];
  pid_t pid = 0;
  int fd = -1;
  const int is_msh = has_ext(path, ".msh");
  if (rc != DS_OK)
    goto done;
  DS_CALL_GOTO(ctx, rc, done, check_regular(ctx, path, &lim, "mesh file"));
  DS_CHECK_GOTO(ctx, rc, done, !is_msh || (o.nset == 0 && o.size <= 0), DS_ERR_INPUT,
                "%s: mesh options size= and set.* apply only to files Gmsh meshes (not .msh)", path);
  if (!is_msh && !lim.trust_geo) {
    int nfiles = 0;
    DS_CALL_GOTO(ctx, rc, done, scan_geo(ctx, path, &lim, 0, &nfiles));
  }
  DS_CALL_GOTO(ctx, rc, done, find_helper(ctx, helper, sizeof helper));
  if (o.nset > 0)
    DS_CALL_GOTO(ctx, rc, done, write_wrapper(ctx, path, &o, tmp, sizeof tmp));
  DS_CALL_GOTO(ctx, rc, done, spawn_helper(ctx, helper, path, tmp[0] ? tmp : path, k, &o, &lim, &pid, &fd));
  rc = ds_mesh_gmsh_collect(ctx, path, opts, &lim, fd, pid, out);
done:
  if (tmp[0])
    unlink(tmp);
  ds_free(ctx, o.buf);
  if (rc != DS_OK)
    return ds_ctx_trace(ctx, rc, __FILE__, __LINE__, __func__);
  ds_mesh_log_summary(ctx, *out);
  return DS_OK;
}

int ds_mesh_read_gmsh(ds_ctx *ctx, const char *path, int k, const char *opts, ds_mesh **out)
{
  return ds_mesh_read_gmsh_ex(ctx, path, k, opts, NULL, out);
}
