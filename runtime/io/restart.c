/* runtime/io/restart.c: checkpoint bytes of a run (pack / unpack with a hash) and the parameter check of a
 * restart; layout in restart.h. */
#include "io/restart.h"
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static const char MAGIC[16] = "deshell-restart\n";
enum { VERSION = 2, NINT = 16, NDBL = 7 + DS_RESTART_MAXSTAGE };

static uint64_t fnv1a(const unsigned char *p, size_t n)
{
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; i++) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

/* a cursor over the bytes being written or read */
typedef struct cur {
  unsigned char *p;
  size_t n, at;
} cur;

static void put(cur *c, const void *v, size_t n)
{
  memcpy(c->p + c->at, v, n);
  c->at += n;
}

static int get(cur *c, void *v, size_t n)
{
  if (n > c->n - c->at)
    return 0;
  memcpy(v, c->p + c->at, n);
  c->at += n;
  return 1;
}

static size_t header_size(void)
{
  return sizeof MAGIC + 3 * sizeof(uint32_t) + NINT * sizeof(int32_t) + NDBL * sizeof(double);
}

int ds_restart_pack(ds_ctx *ctx, const ds_restart *r, void **buf, size_t *n)
{
  *buf = NULL;
  *n = 0;
  const size_t plen = strlen(r->params), ny = (size_t)r->nelem * (size_t)r->nY;
  const size_t nd = (size_t)r->ps.nfree + (size_t)r->ndof + ny + r->nint + r->ntime;
  const size_t total = header_size() + plen + nd * sizeof(double) + sizeof(int32_t) + 2 * sizeof(uint64_t) +
                       sizeof(uint64_t);
  cur c = {ds_malloc(ctx, total, 1), total, 0};
  DS_CHECK_ALLOC(ctx, c.p);
  const uint32_t u[3] = {VERSION, 0x01020304u, (uint32_t)sizeof(double)};
  const int32_t iv[NINT] = {r->ps.method, r->ps.nfree, r->ps.step,  r->ps.target, r->ps.neg_prev,
                            r->ps.switched, r->ps.ncritical, r->ps.cuts, r->ps.done, r->level,
                            r->ndof, r->nelem, r->nY, (int32_t)plen, r->stage, r->step_off};
  double dv[NDBL] = {r->ps.dl, r->ps.ds, r->ps.ds1, r->ps.psi, r->ps.tl, r->lambda, r->stop_start};
  for (int i = 0; i < DS_RESTART_MAXSTAGE; i++)
    dv[7 + i] = r->stage_end[i];
  put(&c, MAGIC, sizeof MAGIC);
  put(&c, u, sizeof u);
  put(&c, iv, sizeof iv);
  put(&c, dv, sizeof dv);
  put(&c, r->params, plen);
  put(&c, r->ps.tx, sizeof(double) * (size_t)r->ps.nfree);
  put(&c, r->x, sizeof(double) * (size_t)r->ndof);
  put(&c, r->Y, sizeof(double) * ny);
  const int32_t phase = r->phase;
  const uint64_t ni = r->nint, nt = r->ntime;
  put(&c, &phase, sizeof phase);
  put(&c, &ni, sizeof ni);
  if (ni)
    put(&c, r->zint, sizeof(double) * ni);
  put(&c, &nt, sizeof nt);
  if (nt)
    put(&c, r->ztime, sizeof(double) * nt);
  const uint64_t h = fnv1a(c.p, c.at);
  put(&c, &h, sizeof h);
  *buf = c.p;
  *n = c.at;
  return DS_OK;
}

void ds_restart_free(ds_ctx *ctx, ds_restart *r)
{
  ds_free(ctx, r->ps.tx);
  ds_free(ctx, (void *)r->x);
  ds_free(ctx, (void *)r->Y);
  ds_free(ctx, (void *)r->params);
  ds_free(ctx, (void *)r->zint);
  ds_free(ctx, (void *)r->ztime);
  memset(r, 0, sizeof *r);
}

int ds_restart_unpack(ds_ctx *ctx, const char *where, const void *buf, size_t n, ds_restart *r)
{
  memset(r, 0, sizeof *r);
  cur c = {(unsigned char *)buf, n, 0};
  char magic[sizeof MAGIC];
  uint32_t u[3];
  int32_t iv[NINT];
  double dv[NDBL];
  DS_CHECK(ctx, get(&c, magic, sizeof magic) && !memcmp(magic, MAGIC, sizeof MAGIC), DS_ERR_INPUT,
           "%s: not a deshell checkpoint", where);
  DS_CHECK(ctx, get(&c, u, sizeof u) && u[1] == 0x01020304u && u[2] == sizeof(double), DS_ERR_INPUT,
           "%s: checkpoint written on a machine with another byte order or double size", where);
  DS_CHECK(ctx, u[0] == 1 || u[0] == VERSION, DS_ERR_INPUT, "%s: checkpoint version %u, this deshell reads "
           "versions 1 and %d", where, u[0], VERSION);
  DS_CHECK(ctx, n >= sizeof(uint64_t) + header_size(), DS_ERR_INPUT, "%s: checkpoint truncated (%zu bytes)",
           where, n);
  uint64_t h;
  memcpy(&h, (const unsigned char *)buf + n - sizeof h, sizeof h);
  DS_CHECK(ctx, h == fnv1a(buf, n - sizeof h), DS_ERR_INPUT, "%s: checkpoint damaged (hash mismatch)", where);
  get(&c, iv, sizeof iv);
  get(&c, dv, sizeof dv);
  for (int i = 0; i < NINT; i++)
    DS_CHECK(ctx, iv[i] >= -1, DS_ERR_INPUT, "%s: checkpoint header field %d = %d", where, i, (int)iv[i]);
  r->ps = (ds_path_state){iv[0], iv[1], iv[2], iv[3], iv[4], iv[5], iv[6], iv[7], iv[8],
                          dv[0], dv[1], dv[2], dv[3], dv[4], NULL};
  r->level = iv[9];
  r->ndof = iv[10];
  r->nelem = iv[11];
  r->nY = iv[12];
  r->lambda = dv[5];
  r->stop_start = dv[6];
  r->stage = iv[14];
  r->step_off = iv[15];
  for (int i = 0; i < DS_RESTART_MAXSTAGE; i++)
    r->stage_end[i] = dv[7 + i];
  DS_CHECK(ctx, r->stage >= 0 && r->stage < DS_RESTART_MAXSTAGE && r->step_off >= 0, DS_ERR_INPUT,
           "%s: checkpoint stage %d, step offset %d", where, r->stage, r->step_off);
  const size_t plen = (size_t)iv[13], ny = (size_t)r->nelem * (size_t)r->nY;
  const size_t need = header_size() + plen + ((size_t)r->ps.nfree + (size_t)r->ndof + ny) * sizeof(double) +
                      sizeof(uint64_t);
  /* version 2: the phase and the sizes of the two optional arrays follow the state */
  uint64_t ni = 0, nt = 0;
  int32_t phase = 0;
  if (u[0] >= 2) {
    const size_t at = need - sizeof(uint64_t);
    DS_CHECK(ctx, n >= need + sizeof phase + 2 * sizeof(uint64_t), DS_ERR_INPUT,
             "%s: checkpoint size %zu does not match its header", where, n);
    memcpy(&phase, (const unsigned char *)buf + at, sizeof phase);
    memcpy(&ni, (const unsigned char *)buf + at + sizeof phase, sizeof ni);
    DS_CHECK(ctx, ni <= n / sizeof(double), DS_ERR_INPUT, "%s: checkpoint damaged", where);
    const size_t at2 = at + sizeof phase + sizeof ni + ni * sizeof(double);
    DS_CHECK(ctx, at2 + sizeof nt <= n, DS_ERR_INPUT, "%s: checkpoint damaged", where);
    memcpy(&nt, (const unsigned char *)buf + at2, sizeof nt);
    DS_CHECK(ctx, nt <= n / sizeof(double) && (phase == 0 || phase == 1), DS_ERR_INPUT, "%s: checkpoint damaged", where);
  }
  const size_t need2 = need + (u[0] >= 2 ? sizeof phase + 2 * sizeof(uint64_t) + (ni + nt) * sizeof(double) : 0);
  DS_CHECK(ctx, r->ps.nfree >= 0 && r->ndof >= 0 && need2 == n, DS_ERR_INPUT,
           "%s: checkpoint size %zu does not match its header (%zu)", where, n, need2);
  char *params = ds_malloc(ctx, plen + 1, 1);
  double *tx = ds_malloc(ctx, (size_t)r->ps.nfree + 1, sizeof(double));
  double *x = ds_malloc(ctx, (size_t)r->ndof + 1, sizeof(double));
  double *Y = ds_malloc(ctx, ny + 1, sizeof(double));
  r->params = params;
  r->ps.tx = tx;
  r->x = x;
  r->Y = Y;
  if (!params || !tx || !x || !Y) {
    ds_restart_free(ctx, r);
    return ds_ctx_trace(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__);
  }
  get(&c, params, plen);
  params[plen] = '\0';
  get(&c, tx, sizeof(double) * (size_t)r->ps.nfree);
  get(&c, x, sizeof(double) * (size_t)r->ndof);
  get(&c, Y, sizeof(double) * ny);
  r->phase = phase;
  if (u[0] >= 2) {
    double *zi = ds_malloc(ctx, (size_t)ni + 1, sizeof(double)), *zt = ds_malloc(ctx, (size_t)nt + 1, sizeof(double));
    r->zint = zi;
    r->ztime = zt;
    if (!zi || !zt) {
      ds_restart_free(ctx, r);
      return ds_ctx_trace(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__);
    }
    c.at += sizeof phase + sizeof ni;
    get(&c, zi, sizeof(double) * (size_t)ni);
    c.at += sizeof nt;
    get(&c, zt, sizeof(double) * (size_t)nt);
    r->nint = (size_t)ni;
    r->ntime = (size_t)nt;
  }
  return DS_OK;
}

static int cmp_str(const void *a, const void *b)
{
  return strcmp(*(char *const *)a, *(char *const *)b);
}

int ds_restart_params_text(ds_ctx *ctx, const ds_params *p, char **text)
{
  *text = NULL;
  const int n = ds_params_count(p);
  char **lines = ds_calloc(ctx, (size_t)n + 1, sizeof(char *));
  DS_CHECK_ALLOC(ctx, lines);
  int m = 0, rc = DS_OK;
  size_t total = 1;
  for (int i = 0; i < n && rc == DS_OK; i++) {
    const char *sec, *key, *val;
    int eff;
    if ((rc = ds_params_entry(p, i, &sec, &key, &val, NULL, &eff)) || !eff)
      continue;
    size_t len = strlen(sec) + strlen(key) + strlen(val) + 4;
    if (!(lines[m] = ds_malloc(ctx, len, 1))) {
      rc = ds_ctx_trace(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__);
      break;
    }
    snprintf(lines[m], len, "%s.%s=%s\n", sec, key, val);
    total += strlen(lines[m++]);
  }
  if (rc == DS_OK) {
    qsort(lines, (size_t)m, sizeof *lines, cmp_str);
    char *t = ds_malloc(ctx, total, 1);
    if (!t)
      rc = ds_ctx_trace(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__);
    else {
      t[0] = '\0';
      for (int i = 0, at = 0; i < m; i++) {
        size_t l = strlen(lines[i]);
        memcpy(t + at, lines[i], l + 1);
        at += (int)l;
      }
      *text = t;
    }
  }
  for (int i = 0; i < m; i++)
    ds_free(ctx, lines[i]);
  ds_free(ctx, lines);
  return rc;
}

/* keys a restart may change: budgets and reporting, not the path */
static int may_differ(const char *name, size_t len)
{
  static const char *const keys[] = {"solver.threads",         "solver.max_steps", "solver.max_cuts",
                                     "solver.max_total_cuts", "output.every",     "output.verbose"};
  for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
    if (strlen(keys[i]) == len && !strncmp(keys[i], name, len))
      return 1;
  return 0;
}

/* the next line of text at *s: name [*name, *nlen), value [*val, *vlen); advances *s; 0 at the end */
static int next_line(const char **s, const char **name, size_t *nlen, const char **val, size_t *vlen)
{
  if (!**s)
    return 0;
  const char *l = *s, *nl = strchr(l, '\n'), *end = nl ? nl : l + strlen(l), *eq = memchr(l, '=', (size_t)(end - l));
  *name = l;
  *nlen = eq ? (size_t)(eq - l) : (size_t)(end - l);
  *val = eq ? eq + 1 : end;
  *vlen = (size_t)(end - *val);
  *s = nl ? nl + 1 : end;
  return 1;
}

/* value of name in text, or NULL */
static const char *lookup(const char *text, const char *name, size_t nlen, size_t *vlen)
{
  const char *s = text, *n, *v;
  size_t nl;
  while (next_line(&s, &n, &nl, &v, vlen))
    if (nl == nlen && !strncmp(n, name, nlen))
      return v;
  return NULL;
}

static int check_one_way(ds_ctx *ctx, const char *where, const char *a, const char *b, int a_is_now)
{
  const char *s = a, *n, *v;
  size_t nl, vl;
  while (next_line(&s, &n, &nl, &v, &vl)) {
    if (may_differ(n, nl))
      continue;
    size_t wl = 0;
    const char *w = lookup(b, n, nl, &wl);
    if (w && wl == vl && !strncmp(v, w, vl))
      continue;
    const char *now = a_is_now ? v : w, *then = a_is_now ? w : v;
    size_t nowl = a_is_now ? vl : wl, thenl = a_is_now ? wl : vl;
    return DS_ERROR(ctx, DS_ERR_INPUT,
                    "restart: %.*s = %s%.*s%s here but %s%.*s%s in the run of %s: a restart continues the same run",
                    (int)nl, n, now ? "'" : "", now ? (int)nowl : 9, now ? now : "(not set)", now ? "'" : "",
                    then ? "'" : "", then ? (int)thenl : 9, then ? then : "(not set)", then ? "'" : "", where);
  }
  return DS_OK;
}

int ds_restart_params_check(ds_ctx *ctx, const char *where, const char *stored, const char *now)
{
  DS_CALL(ctx, check_one_way(ctx, where, now, stored, 1));
  DS_CALL(ctx, check_one_way(ctx, where, stored, now, 0));
  return DS_OK;
}
