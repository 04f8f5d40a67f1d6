/* runtime/core/ctx.c: run context: first error with call trace, logging, checked allocation, GSL status translation.
 *
 * The message buffer is a fixed array inside the context, so recording an error needs no allocation
 * (it must work when memory is exhausted): a first message longer than half the buffer is cut in the
 * middle (its end says what went wrong) through one temporary copy, or at its end when even that
 * cannot be allocated; trace lines that do not fit are cut and end in "...". All functions accept ctx == NULL (nothing is recorded or logged; allocation still works),
 * so a failed ds_ctx_create cannot crash later cleanup code.
 */
#include "core/ctx.h"

#include <gsl/gsl_errno.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MSG_CAP 8192

struct ds_ctx {
  char msg[MSG_CAP];  /* first error message, then "\n  at file:line func" trace lines */
  size_t len;         /* strlen(msg) */
  int status;         /* code of the recorded error, DS_OK if none */
  int truncated;      /* 1 once the buffer overflowed ("..." appended) */
  FILE *log;          /* log stream, borrowed; default stderr; NULL = silent */
  ds_log_fn log_fn;   /* log sink (replaces the stream), NULL: none */
  void *log_user;
  int verbosity;      /* enum ds_log_level; default DS_LOG_WARN */
  long n_alloc;       /* allocations made through this context */
  long n_live;        /* allocations not yet freed */
  long fail_at;       /* test hook: allocation number that fails (0 = never) */
};

int ds_ctx_create(ds_ctx **ctx)
{
  if (!ctx)
    return DS_ERR_INPUT;
  *ctx = NULL;
  ds_ctx *c = calloc(1, sizeof *c);
  if (!c)
    return DS_ERR_MEMORY;
  c->log = stderr;
  c->verbosity = DS_LOG_WARN;
  /* process-wide: GSL returns status codes instead of calling abort() (see ctx.h) */
  gsl_set_error_handler_off();
  *ctx = c;
  return DS_OK;
}

void ds_ctx_destroy(ds_ctx **ctx)
{
  if (!ctx || !*ctx)
    return;
  free(*ctx);
  *ctx = NULL;
}

/* Shorten a compiler path to its last two components ("runtime/core/params.c"). */
static const char *short_path(const char *file)
{
  if (!file)
    return "?";
  const char *last = strrchr(file, '/');
  if (!last)
    return file;
  const char *p = last;
  while (p > file) {
    p--;
    if (*p == '/')
      return p + 1;
  }
  return file;
}

/* Append formatted text to the message buffer, marking truncation. */
static void msg_vappend(ds_ctx *c, const char *fmt, va_list ap)
{
  if (c->truncated)
    return;
  size_t room = MSG_CAP - c->len;
  int w = vsnprintf(c->msg + c->len, room, fmt, ap);
  if (w < 0) {
    c->msg[c->len] = '\0';
    return;
  }
  if ((size_t)w >= room) {
    c->len = MSG_CAP - 1;
    memcpy(c->msg + MSG_CAP - 4, "...", 4);
    c->truncated = 1;
    return;
  }
  c->len += (size_t)w;
}

static void msg_append(ds_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void msg_append(ds_ctx *c, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  msg_vappend(c, fmt, ap);
  va_end(ap);
}

/* The first message: if it does not fit (a long path or value quoted in it), its middle is cut so that the
 * end, which says what went wrong, is kept: "head [... N bytes cut ...] tail", the trace lines after it. */
#define MSG_FIRST_MAX (MSG_CAP / 2)
static void msg_first(ds_ctx *c, const char *fmt, va_list ap)
{
  va_list aq;
  va_copy(aq, ap);
  const int w = vsnprintf(c->msg, MSG_FIRST_MAX, fmt, ap);
  if (w >= 0 && w < MSG_FIRST_MAX) {
    c->len = (size_t)w;
    va_end(aq);
    return;
  }
  char *full = w > 0 ? malloc((size_t)w + 1) : NULL;
  if (full && vsnprintf(full, (size_t)w + 1, fmt, aq) == w) {
    const size_t keep = MSG_FIRST_MAX / 2 - 64;
    c->len = (size_t)snprintf(c->msg, MSG_FIRST_MAX, "%.*s [... %zu bytes cut ...] %s", (int)keep, full,
                              (size_t)w - 2 * keep, full + w - keep);
  } else {
    c->len = strlen(c->msg); /* the head only (out of memory) */
  }
  free(full);
  va_end(aq);
}

int ds_error(ds_ctx *ctx, int code, const char *file, int line, const char *func, const char *fmt, ...)
{
  if (!ctx || ctx->status != DS_OK || ctx->len > 0)
    return code;
  ctx->status = code;
  va_list ap;
  va_start(ap, fmt);
  msg_first(ctx, fmt, ap);
  va_end(ap);
  msg_append(ctx, "\n  at %s:%d %s", short_path(file), line, func ? func : "?");
  return code;
}

int ds_ctx_trace(ds_ctx *ctx, int code, const char *file, int line, const char *func)
{
  if (!ctx || code == DS_OK)
    return code;
  if (ctx->len == 0) {
    ctx->status = code;
    msg_append(ctx, "status %d (%s)", code, ds_status_name(code));
  }
  msg_append(ctx, "\n  at %s:%d %s", short_path(file), line, func ? func : "?");
  return code;
}

const char *ds_ctx_message(const ds_ctx *ctx)
{
  return ctx ? ctx->msg : "";
}

int ds_ctx_status(const ds_ctx *ctx)
{
  return ctx ? ctx->status : DS_OK;
}

void ds_ctx_clear(ds_ctx *ctx)
{
  if (!ctx)
    return;
  ctx->msg[0] = '\0';
  ctx->len = 0;
  ctx->status = DS_OK;
  ctx->truncated = 0;
}

const char *ds_status_name(int code)
{
  switch (code) {
  case DS_OK: return "DS_OK";
  case DS_ERR_INPUT: return "DS_ERR_INPUT";
  case DS_ERR_MEMORY: return "DS_ERR_MEMORY";
  case DS_ERR_IO: return "DS_ERR_IO";
  case DS_ERR_LIBRARY: return "DS_ERR_LIBRARY";
  case DS_ERR_INTERNAL: return "DS_ERR_INTERNAL";
  case DS_NOT_CONVERGED: return "DS_NOT_CONVERGED";
  case DS_NOT_POSDEF: return "DS_NOT_POSDEF";
  case DS_DOMAIN: return "DS_DOMAIN";
  case DS_STEP_TOO_SMALL: return "DS_STEP_TOO_SMALL";
  case DS_UNSTABLE: return "DS_UNSTABLE";
  default: return "unknown status";
  }
}

/* The escaped form of byte c into out (at most 4 bytes + NUL); returns its length. */
static size_t escape_byte(unsigned char c, char *out)
{
  if (c == '\n')
    return (size_t)snprintf(out, 5, "\\n");
  if (c == '\r')
    return (size_t)snprintf(out, 5, "\\r");
  if (c == '\t')
    return (size_t)snprintf(out, 5, "\\t");
  if (c < 0x20 || c == 0x7f)
    return (size_t)snprintf(out, 5, "\\x%02x", c);
  out[0] = (char)c;
  out[1] = '\0';
  return 1;
}

const char *ds_quote(char *buf, size_t n, const char *s)
{
  if (!buf || n < 16)
    return "";
  if (!s)
    s = "(null)";
  /* the escaped length, then head and tail so that head + "..." + tail fits */
  size_t len = 0;
  char e[5];
  for (const char *q = s; *q; q++)
    len += escape_byte((unsigned char)*q, e);
  const size_t room = n - 1;
  const size_t head = len <= room ? len : (room - 3) * 2 / 3, tail = len <= room ? 0 : room - 3 - head;
  size_t w = 0, pos = 0;
  for (const char *q = s; *q; q++) {
    const size_t k = escape_byte((unsigned char)*q, e);
    if ((pos + k <= head) || (tail && pos >= len - tail)) {
      memcpy(buf + w, e, k);
      w += k;
    } else if (tail && pos < head + 1 && pos + k > head) {
      memcpy(buf + w, "...", 3);
      w += 3;
    }
    pos += k;
  }
  buf[w] = '\0';
  return buf;
}

void ds_ctx_set_log(ds_ctx *ctx, FILE *stream)
{
  if (ctx)
    ctx->log = stream;
}

void ds_ctx_set_verbosity(ds_ctx *ctx, int verbosity)
{
  if (ctx)
    ctx->verbosity = verbosity;
}

int ds_ctx_verbosity(const ds_ctx *ctx)
{
  return ctx ? ctx->verbosity : DS_LOG_QUIET;
}

void ds_ctx_set_log_fn(ds_ctx *ctx, ds_log_fn fn, void *user)
{
  if (ctx) {
    ctx->log_fn = fn;
    ctx->log_user = user;
  }
}

/* Format, drop the trace lines below DEBUG, hand to the sink or write to the stream. */
static void log_v(ds_ctx *ctx, int level, const char *fmt, va_list ap)
{
  const int shown = level == DS_LOG_PROGRESS ? DS_LOG_INFO : level;
  if (!ctx || (!ctx->log && !ctx->log_fn) || shown > ctx->verbosity || shown <= DS_LOG_QUIET)
    return;
  char buf[MSG_CAP];
  vsnprintf(buf, sizeof buf, fmt, ap);
  /* a trace line is "\n  at " path ":" line " " function (ds_ctx_trace's format): cut exactly that */
  if (ctx->verbosity < DS_LOG_DEBUG)
    for (char *t; (t = strstr(buf, "\n  at ")) != NULL;) {
      const char *e = t + 6;
      while (*e && *e != ' ' && *e != '\n')
        e++;
      if (*e == ' ')
        for (e++; *e == '_' || (*e >= '0' && *e <= '9') || (*e >= 'a' && *e <= 'z') || (*e >= 'A' && *e <= 'Z'); e++)
          ;
      memmove(t, e, strlen(e) + 1);
    }
  if (ctx->log_fn) {
    ctx->log_fn(ctx->log_user, level, buf);
    return;
  }
  const char *tag = level == DS_LOG_WARN ? "warning: " : level == DS_LOG_DEBUG ? "debug: " : "";
  fprintf(ctx->log, "deshell: %s%s\n", tag, buf);
}

void ds_log(ds_ctx *ctx, int level, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  log_v(ctx, level, fmt, ap);
  va_end(ap);
}

void ds_log_progress(ds_ctx *ctx, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  log_v(ctx, DS_LOG_PROGRESS, fmt, ap);
  va_end(ap);
}

/* ---- allocation -------------------------------------------------------------------------- */

/* n*size with overflow check; 0 bytes become 1. Returns 0 on overflow. */
static int alloc_size(size_t n, size_t size, size_t *bytes)
{
  if (size != 0 && n > SIZE_MAX / size)
    return 0;
  *bytes = (n != 0 && size != 0) ? n * size : 1;
  return 1;
}

/* Count one allocation attempt; returns 0 if the test hook makes it fail. */
static int alloc_permit(ds_ctx *ctx)
{
  if (!ctx)
    return 1;
  ctx->n_alloc++;
  if (ctx->fail_at > 0 && ctx->n_alloc == ctx->fail_at)
    return 0;
  return 1;
}

static void *alloc_common(ds_ctx *ctx, void *old, size_t n, size_t size, int zero, const char *func)
{
  size_t bytes;
  if (!alloc_size(n, size, &bytes)) {
    ds_error(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, func,
             "allocation of %zu x %zu bytes: size overflows size_t (problem too large)", n, size);
    return NULL;
  }
  void *p = NULL;
  if (alloc_permit(ctx))
    p = old ? realloc(old, bytes) : zero ? calloc(1, bytes) : malloc(bytes);
  if (!p) {
    ds_error(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, func, "out of memory allocating %zu bytes", bytes);
    return NULL;
  }
  if (ctx && !old)
    ctx->n_live++;
  return p;
}

void *ds_malloc(ds_ctx *ctx, size_t n, size_t size)
{
  return alloc_common(ctx, NULL, n, size, 0, __func__);
}

void *ds_calloc(ds_ctx *ctx, size_t n, size_t size)
{
  return alloc_common(ctx, NULL, n, size, 1, __func__);
}

void *ds_realloc(ds_ctx *ctx, void *p, size_t n, size_t size)
{
  if (!p)
    return alloc_common(ctx, NULL, n, size, 0, __func__);
  return alloc_common(ctx, p, n, size, 0, __func__);
}

char *ds_strdup(ds_ctx *ctx, const char *s)
{
  size_t n = strlen(s) + 1;
  char *d = ds_malloc(ctx, n, 1);
  if (d)
    memcpy(d, s, n);
  return d;
}

void ds_free(ds_ctx *ctx, void *p)
{
  if (!p)
    return;
  free(p);
  if (ctx)
    ctx->n_live--;
}

void ds_ctx_fail_alloc(ds_ctx *ctx, long n)
{
  if (ctx)
    ctx->fail_at = n > 0 ? ctx->n_alloc + n : 0;
}

long ds_ctx_alloc_count(const ds_ctx *ctx)
{
  return ctx ? ctx->n_alloc : 0;
}

long ds_ctx_alloc_live(const ds_ctx *ctx)
{
  return ctx ? ctx->n_live : 0;
}

/* ---- GSL ---------------------------------------------------------------------------------- */

int ds_gsl_status(ds_ctx *ctx, int gsl_status, const char *file, int line, const char *func, const char *what)
{
  int code;
  switch (gsl_status) {
  case GSL_SUCCESS: return DS_OK;
  case GSL_ENOMEM: code = DS_ERR_MEMORY; break;
  case GSL_EMAXITER:
  case GSL_ENOPROG:
  case GSL_ENOPROGJ:
  case GSL_ETOL:
  case GSL_EROUND:
  case GSL_CONTINUE: code = DS_NOT_CONVERGED; break;
  case GSL_EDOM: code = DS_DOMAIN; break;
  case GSL_ESING: code = DS_NOT_POSDEF; break;
  case GSL_EINVAL:
  case GSL_EBADLEN: code = DS_ERR_INPUT; break;
  default: code = DS_ERR_LIBRARY; break;
  }
  return ds_error(ctx, code, file, line, func, "%s: GSL: %s (GSL status %d)", what ? what : "GSL call",
                  gsl_strerror(gsl_status), gsl_status);
}

double ds_wall_seconds(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
