/* runtime/core/ctx.h: the explicit run context (error message and trace, log stream, checked allocation) and status codes.
 *
 * Every deshell routine that can fail takes a ds_ctx and returns an int status (ds_status).
 * There is no global mutable state: the context holds the first error message and the call trace
 * appended by DS_CALL on the way up, the log stream and verbosity, and the allocation counters
 * (with a test hook that fails the n-th allocation so error paths can be exercised).
 *
 * Status convention (sign matters):
 *   0         DS_OK
 *   < 0       fatal: the run cannot continue (bad input, out of memory, I/O, library, internal bug)
 *   > 0       numerical outcome the caller may handle (not converged, not positive definite,
 *             left the model's domain, step too small); the caller reacts and then calls
 *             ds_ctx_clear() before carrying on.
 *
 * Only the first error raised with ds_error() is kept (later ds_error() calls while an error is
 * recorded are ignored, since they are usually consequences); each DS_CALL frame on the way up adds
 * one trace line "file:line function".
 */
#pragma once
#include "deshell.h"
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

/* The status codes (enum ds_status) and the public context functions are declared in deshell.h, the
 * library's public interface; the declarations below repeat those functions for the runtime, and the
 * compiler checks that both agree. */

/* Log levels for ds_log(): a message is written when level <= verbosity. */
enum ds_log_level {
  DS_LOG_QUIET = 0,       /* verbosity only: write nothing */
  DS_LOG_WARN = 1,        /* default verbosity: something the user should act on or know is doubtful */
  DS_LOG_INFO = 2,        /* what a run does and finds (deshell run shows it by default) */
  DS_LOG_DEBUG = 3,       /* details (deshell run -v): solver steps, source locations of reported failures */
  DS_LOG_PROGRESS = 100   /* a progress line (ds_log_progress), shown at DS_LOG_INFO */
};

typedef struct ds_ctx ds_ctx;

/* Create a context (log stream stderr, verbosity DS_LOG_WARN, no error recorded).
 * [out] *ctx  new context, owned by the caller (free with ds_ctx_destroy).
 * Also calls gsl_set_error_handler_off(): GSL's handler is process-wide, and deshell wants GSL to
 * return status codes (translated by ds_gsl_status) instead of aborting. This is the one
 * process-level setting deshell makes; it is idempotent.
 * Returns DS_OK or DS_ERR_MEMORY (then *ctx = NULL and no message is available). */
int ds_ctx_create(ds_ctx **ctx);

/* Destroy a context; accepts NULL or a pointer to NULL, leaves *ctx = NULL. */
void ds_ctx_destroy(ds_ctx **ctx);

/* Record an error: the first one keeps the printf-style message and the location as first trace
 * line; later calls (while an error is recorded) are ignored. Returns code, so `return ds_error(...)`.
 * [in] file, line, func: location (normally from the DS_CHECK / DS_ERROR macros). */
int ds_error(ds_ctx *ctx, int code, const char *file, int line, const char *func, const char *fmt, ...)
    __attribute__((format(printf, 6, 7)));

/* Append one trace line "file:line func" for a status passing through; if no message is recorded
 * yet (a callee returned a numerical status without ds_error), records "status N (name)" first.
 * Returns code. Used by DS_CALL. */
int ds_ctx_trace(ds_ctx *ctx, int code, const char *file, int line, const char *func);

/* The recorded message with its trace lines ("" if none). Borrowed, valid until the context changes. */
const char *ds_ctx_message(const ds_ctx *ctx);

/* The monotonic wall clock in seconds (CLOCK_MONOTONIC: differences of two readings are elapsed time). */
double ds_wall_seconds(void);

/* The status code of the recorded error (DS_OK if none). */
int ds_ctx_status(const ds_ctx *ctx);

/* Forget the recorded error (after a caller handled a positive status). */
void ds_ctx_clear(ds_ctx *ctx);

/* Name of a status code ("DS_ERR_INPUT", ...), a static string. */
const char *ds_status_name(int code);

/* User text for a message, written into buf[n] (n >= 16) and returned: control characters escaped (\n, \r,
 * \t, \xNN: a message stays one line and cannot drive a terminal), and a text longer than n - 1 cut in
 * the middle ("head...tail"), so what follows it in the message (the reason) is never lost. */
const char *ds_quote(char *buf, size_t n, const char *s);

/* Log stream (borrowed, not closed; NULL silences logging) and verbosity (enum ds_log_level). */
void ds_ctx_set_log(ds_ctx *ctx, FILE *stream);
void ds_ctx_set_verbosity(ds_ctx *ctx, int verbosity);
int ds_ctx_verbosity(const ds_ctx *ctx);

/* Write a printf-style line to the log stream if level <= verbosity (a newline is added). Below DS_LOG_DEBUG
 * the source locations of a recorded error quoted in it (its "\n  at file:line func" trace lines) are left
 * out: they are for -v. */
void ds_log(ds_ctx *ctx, int level, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* A progress line (level DS_LOG_PROGRESS, shown at DS_LOG_INFO): a log sink may keep it on one terminal line,
 * the stream gets it as a line. */
void ds_log_progress(ds_ctx *ctx, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* A log sink (main's) that receives the messages that pass the verbosity filter instead of the stream:
 * level (enum ds_log_level) and the text without prefix and newline. NULL: the stream. */
typedef void (*ds_log_fn)(void *user, int level, const char *text);
void ds_ctx_set_log_fn(ds_ctx *ctx, ds_log_fn fn, void *user);

/* Checked allocation of n objects of `size` bytes: n*size is overflow-checked; on failure returns
 * NULL and records DS_ERR_MEMORY in ctx (with the requested size). ds_calloc zero-fills.
 * n*size == 0 allocates one byte so the result is a valid unique pointer. */
void *ds_malloc(ds_ctx *ctx, size_t n, size_t size);
void *ds_calloc(ds_ctx *ctx, size_t n, size_t size);
/* Resize to n*size bytes; on failure returns NULL, records DS_ERR_MEMORY, and p stays valid. */
void *ds_realloc(ds_ctx *ctx, void *p, size_t n, size_t size);
/* Copy of a NUL-terminated string (ds_malloc'ed), NULL + DS_ERR_MEMORY on failure. */
char *ds_strdup(ds_ctx *ctx, const char *s);
/* Free memory from ds_malloc/ds_calloc/ds_realloc/ds_strdup; NULL is a no-op. */
void ds_free(ds_ctx *ctx, void *p);

/* Test hook: make the n-th allocation from now fail (n >= 1); n = 0 disables. */
void ds_ctx_fail_alloc(ds_ctx *ctx, long n);
/* Number of allocations made through ctx so far, and number currently live (allocated - freed). */
long ds_ctx_alloc_count(const ds_ctx *ctx);
long ds_ctx_alloc_live(const ds_ctx *ctx);

/* Translate a GSL status into a deshell status, recording an error with gsl_strerror text:
 *   GSL_SUCCESS -> DS_OK (nothing recorded)
 *   GSL_ENOMEM -> DS_ERR_MEMORY
 *   GSL_EMAXITER, GSL_ENOPROG, GSL_ENOPROGJ, GSL_ETOL, GSL_EROUND, GSL_CONTINUE -> DS_NOT_CONVERGED
 *   GSL_EDOM (our callbacks return it when a point leaves the model's domain) -> DS_DOMAIN
 *   GSL_ESING -> DS_NOT_POSDEF
 *   GSL_EINVAL, GSL_EBADLEN -> DS_ERR_INPUT (caller passed bad arguments to GSL: report as input)
 *   anything else -> DS_ERR_LIBRARY
 * [in] what: short description of the call ("gsl_multiroot_fsolver_iterate (sector equilibrium)"). */
int ds_gsl_status(ds_ctx *ctx, int gsl_status, const char *file, int line, const char *func, const char *what);

/* ---- macros -------------------------------------------------------------------------------- */

/* Raise an error with the current location; evaluates to code: `return DS_ERROR(ctx, DS_ERR_INPUT, "...")`. */
#define DS_ERROR(ctx, code, ...) ds_error((ctx), (code), __FILE__, __LINE__, __func__, __VA_ARGS__)

/* If cond is false, raise code with a printf-style message and return it. */
#define DS_CHECK(ctx, cond, code, ...)                                                  \
  do {                                                                                  \
    if (!(cond))                                                                        \
      return ds_error((ctx), (code), __FILE__, __LINE__, __func__, __VA_ARGS__);        \
  } while (0)

/* Evaluate an int expression; if nonzero, append "file:line func" to the trace and return it. */
#define DS_CALL(ctx, expr)                                                              \
  do {                                                                                  \
    int ds_call_rc_ = (expr);                                                           \
    if (ds_call_rc_ != 0)                                                               \
      return ds_ctx_trace((ctx), ds_call_rc_, __FILE__, __LINE__, __func__);            \
  } while (0)

/* Variants for functions with cleanup: store the status in rc and jump to label. */
#define DS_CHECK_GOTO(ctx, rc, label, cond, code, ...)                                  \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      (rc) = ds_error((ctx), (code), __FILE__, __LINE__, __func__, __VA_ARGS__);        \
      goto label;                                                                       \
    }                                                                                   \
  } while (0)

#define DS_CALL_GOTO(ctx, rc, label, expr)                                              \
  do {                                                                                  \
    (rc) = (expr);                                                                      \
    if ((rc) != 0) {                                                                    \
      (rc) = ds_ctx_trace((ctx), (rc), __FILE__, __LINE__, __func__);                   \
      goto label;                                                                       \
    }                                                                                   \
  } while (0)

/* After a ds_malloc/ds_calloc/ds_realloc/ds_strdup: if p is NULL (error already recorded by the
 * allocator), append the trace line and return DS_ERR_MEMORY / jump to label. */
#define DS_CHECK_ALLOC(ctx, p)                                                          \
  do {                                                                                  \
    if (!(p))                                                                           \
      return ds_ctx_trace((ctx), DS_ERR_MEMORY, __FILE__, __LINE__, __func__);          \
  } while (0)

#define DS_CHECK_ALLOC_GOTO(ctx, rc, label, p)                                          \
  do {                                                                                  \
    if (!(p)) {                                                                         \
      (rc) = ds_ctx_trace((ctx), DS_ERR_MEMORY, __FILE__, __LINE__, __func__);          \
      goto label;                                                                       \
    }                                                                                   \
  } while (0)

/* Evaluate a GSL call returning a GSL status; on failure translate it (ds_gsl_status) and return. */
#define DS_GSL(ctx, expr, what)                                                         \
  do {                                                                                  \
    int ds_gsl_rc_ = (expr);                                                            \
    if (ds_gsl_rc_ != 0)                                                                \
      return ds_gsl_status((ctx), ds_gsl_rc_, __FILE__, __LINE__, __func__, (what));   \
  } while (0)

#define DS_GSL_GOTO(ctx, rc, label, expr, what)                                         \
  do {                                                                                  \
    int ds_gsl_rc_ = (expr);                                                            \
    if (ds_gsl_rc_ != 0) {                                                              \
      (rc) = ds_gsl_status((ctx), ds_gsl_rc_, __FILE__, __LINE__, __func__, (what));   \
      goto label;                                                                       \
    }                                                                                   \
  } while (0)
