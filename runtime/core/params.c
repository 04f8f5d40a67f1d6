/* runtime/core/params.c: the case-key store: INI reader, --set assignments, typed validated getters, unknown-key check.
 *
 * Entries live in one growing array; each entry's strings sit in a single allocation
 * (section\0key\0value\0origin\0[arg\0]). A hash index over "section.key" (open addressing, FNV-1a)
 * holds for every distinct name its effective entry (the precedence rule of params.h) and its latest
 * entry from a file (the duplicate check), so reading a case, looking a key up and listing sections
 * cost time linear in the number of entries, whatever their number (up to DS_PARAMS_MAX_ENTRIES).
 * Nothing here prints.
 */
#include "core/params.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#define LINE_MAX_BYTES 4096   /* longest accepted INI line (without the line end) */
#define NAME_MAX_DIST 255     /* names are compared on at most this many bytes for suggestions */

typedef struct entry {
  char *mem;           /* owns all strings below */
  const char *section;
  const char *key;
  const char *value;
  const char *origin;  /* "path:line" or "--set" */
  const char *arg;     /* --set: the argument as given; file: NULL */
  size_t sec_n;        /* strlen(section) */
  uint64_t hash;       /* hash of "section.key" (name_hash) */
  int from_set;        /* 1: --set */
  int read;            /* 1 once a typed getter returned this entry's value (ds_params_entry_read) */
  int source;          /* id of the ds_params_read_ini call (0 for --set) */
  int line;            /* file line, 0 for --set */
} entry;

/* One distinct name "section.key" of the hash index. */
typedef struct slot {
  int eff;             /* its effective entry (index into e), -1: empty slot */
  int last_file;       /* its latest entry from a file, -1 if none */
} slot;

struct ds_params {
  ds_ctx *ctx;         /* borrowed: allocations */
  entry *e;            /* [cap] */
  int n, cap;
  slot *slots;         /* [nslot] hash index of the names, nslot a power of 2 >= 2 n (or 0) */
  int nslot, nname;    /* slots, distinct names in them */
  int n_sources;       /* ds_params_read_ini calls so far */
  char *last_file;     /* path of the last INI file read (owned; NULL if none): named in messages about
                          keys that are absent from it */
};

int ds_params_create(ds_ctx *ctx, ds_params **p)
{
  DS_CHECK(ctx, p, DS_ERR_INTERNAL, "ds_params_create: NULL output");
  *p = ds_calloc(ctx, 1, sizeof **p);
  DS_CHECK_ALLOC(ctx, *p);
  (*p)->ctx = ctx;
  return DS_OK;
}

/* FNV-1a of the section (sec_n bytes), a dot and the key: the name the getters are called with. */
static uint64_t name_hash(const char *sec, size_t sec_n, const char *key)
{
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < sec_n; i++)
    h = (h ^ (unsigned char)sec[i]) * 1099511628211ull;
  h = (h ^ (unsigned char)'.') * 1099511628211ull;
  for (; *key; key++)
    h = (h ^ (unsigned char)*key) * 1099511628211ull;
  return h;
}

static int entry_is(const entry *e, uint64_t h, const char *sec, size_t sec_n, const char *key)
{
  return e->hash == h && e->sec_n == sec_n && memcmp(e->section, sec, sec_n) == 0 && strcmp(e->key, key) == 0;
}

/* The slot of name (sec, key) with hash h: the one holding it, or the empty one where it would go. */
static slot *find_slot(const ds_params *p, uint64_t h, const char *sec, size_t sec_n, const char *key)
{
  if (!p->nslot)
    return NULL;
  const size_t mask = (size_t)p->nslot - 1;
  for (size_t i = (size_t)h & mask;; i = (i + 1) & mask) {
    slot *s = &p->slots[i];
    if (s->eff < 0 || entry_is(&p->e[s->eff], h, sec, sec_n, key))
      return s;
  }
}

/* Record entry i in the index (which has room): it becomes the effective entry of its name unless the
 * effective one is from --set and i is from a file (any --set beats any file; otherwise the last wins). */
static void index_entry(ds_params *p, int i)
{
  const entry *e = &p->e[i];
  slot *s = find_slot(p, e->hash, e->section, e->sec_n, e->key);
  if (s->eff < 0) {
    s->eff = i;
    s->last_file = -1;
    p->nname++;
  } else if (e->from_set || !p->e[s->eff].from_set) {
    s->eff = i;
  }
  if (!e->from_set)
    s->last_file = i;
}

/* (Re)build the index with nslot slots from the entries. */
static int index_build(ds_params *p, int nslot)
{
  slot *s = ds_malloc(p->ctx, (size_t)nslot, sizeof *s);
  DS_CHECK_ALLOC(p->ctx, s);
  for (int i = 0; i < nslot; i++)
    s[i].eff = s[i].last_file = -1;
  ds_free(p->ctx, p->slots);
  p->slots = s;
  p->nslot = nslot;
  p->nname = 0;
  for (int i = 0; i < p->n; i++)
    index_entry(p, i);
  return DS_OK;
}

static void truncate_entries(ds_params *p, int n)
{
  while (p->n > n) {
    p->n--;
    ds_free(p->ctx, p->e[p->n].mem);
  }
  /* the index shrinks in place: same slot count, which fits the fewer names (cannot fail) */
  if (p->nslot) {
    for (int i = 0; i < p->nslot; i++)
      p->slots[i].eff = p->slots[i].last_file = -1;
    p->nname = 0;
    for (int i = 0; i < p->n; i++)
      index_entry(p, i);
  }
}

void ds_params_destroy(ds_params **p)
{
  if (!p || !*p)
    return;
  ds_params *q = *p;
  truncate_entries(q, 0);
  ds_free(q->ctx, q->slots);
  ds_free(q->ctx, q->e);
  ds_free(q->ctx, q->last_file);
  ds_free(q->ctx, q);
  *p = NULL;
}

/* ---- small string helpers ---------------------------------------------------------------- */

static int is_blank(int c)
{
  return c == ' ' || c == '\t';
}

/* Trim blanks in place on [*s, *s+*n). */
static void trim(const char **s, size_t *n)
{
  while (*n > 0 && is_blank((unsigned char)(*s)[0])) {
    (*s)++;
    (*n)--;
  }
  while (*n > 0 && is_blank((unsigned char)(*s)[*n - 1]))
    (*n)--;
}

static int name_char(int c, int allow_dot)
{
  return isalnum(c) || c == '_' || c == '-' || (allow_dot && c == '.');
}

/* Validate a section (allow_dot) or key name of length n; returns NULL or a reason. */
static const char *bad_name(const char *s, size_t n, int allow_dot)
{
  if (n == 0)
    return "empty name";
  for (size_t i = 0; i < n; i++) {
    unsigned char c = (unsigned char)s[i];
    if (!name_char(c, allow_dot))
      return allow_dot ? "section names may contain only letters, digits, '_', '-' and '.'"
                       : "key names may contain only letters, digits, '_' and '-'";
    if (c == '.' && (i == 0 || i == n - 1 || s[i - 1] == '.'))
      return "empty component in a dotted section name";
  }
  return NULL;
}

/* Split "section.key" at the last dot. Returns 0 if there is no dot. */
static int split_name(const char *name, size_t *sec_len, const char **key)
{
  const char *dot = strrchr(name, '.');
  if (!dot)
    return 0;
  *sec_len = (size_t)(dot - name);
  *key = dot + 1;
  return 1;
}

int ds_edit_distance(const char *a, const char *b)
{
  int m = (int)strlen(a), n = (int)strlen(b);
  if (m > NAME_MAX_DIST)
    m = NAME_MAX_DIST;
  if (n > NAME_MAX_DIST)
    n = NAME_MAX_DIST;
  int r0[NAME_MAX_DIST + 1], r1[NAME_MAX_DIST + 1], r2[NAME_MAX_DIST + 1];
  int *pp = r0, *prev = r1, *cur = r2;  /* rows i-2, i-1, i */
  for (int j = 0; j <= n; j++)
    prev[j] = j;
  for (int i = 1; i <= m; i++) {
    cur[0] = i;
    for (int j = 1; j <= n; j++) {
      int cost = a[i - 1] != b[j - 1];
      int v = prev[j] + 1;
      if (cur[j - 1] + 1 < v)
        v = cur[j - 1] + 1;
      if (prev[j - 1] + cost < v)
        v = prev[j - 1] + cost;
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] && pp[j - 2] + 1 < v)
        v = pp[j - 2] + 1;
      cur[j] = v;
    }
    int *t = pp;
    pp = prev;
    prev = cur;
    cur = t;
  }
  return prev[n];
}

/* Check a line for text: no control bytes except tab, valid UTF-8. Returns -1 or the bad index. */
static long bad_text(const unsigned char *s, size_t n)
{
  size_t i = 0;
  while (i < n) {
    unsigned char c = s[i];
    if (c < 0x80) {
      if ((c < 0x20 && c != '\t') || c == 0x7f)
        return (long)i;
      i++;
      continue;
    }
    size_t len;
    unsigned cp;
    if (c >= 0xc2 && c <= 0xdf) {
      len = 2;
      cp = c & 0x1f;
    } else if (c >= 0xe0 && c <= 0xef) {
      len = 3;
      cp = c & 0x0f;
    } else if (c >= 0xf0 && c <= 0xf4) {
      len = 4;
      cp = c & 0x07;
    } else {
      return (long)i;
    }
    if (i + len > n)
      return (long)i;
    for (size_t k = 1; k < len; k++) {
      if ((s[i + k] & 0xc0) != 0x80)
        return (long)i;
      cp = (cp << 6) | (s[i + k] & 0x3f);
    }
    if ((len == 3 && (cp < 0x800 || (cp >= 0xd800 && cp <= 0xdfff))) || (len == 4 && (cp < 0x10000 || cp > 0x10ffff)))
      return (long)i;
    i += len;
  }
  return -1;
}

/* ---- entries ------------------------------------------------------------------------------- */

/* Append an entry copying the given strings. */
static int add_entry(ds_ctx *ctx, ds_params *p, const char *sec, size_t sec_n, const char *key, size_t key_n,
                     const char *val, size_t val_n, const char *origin, const char *arg, int from_set, int source,
                     int line)
{
  DS_CHECK(ctx, p->n < DS_PARAMS_MAX_ENTRIES, DS_ERR_INPUT,
           "%s: more than %d case keys (DS_PARAMS_MAX_ENTRIES): not a scene a run can use", origin,
           DS_PARAMS_MAX_ENTRIES);
  if (2 * (p->nname + 1) > p->nslot)
    DS_CALL(ctx, index_build(p, p->nslot ? 2 * p->nslot : 64));
  if (p->n == p->cap) {
    int cap = p->cap ? 2 * p->cap : 16;
    entry *e = ds_realloc(ctx, p->e, (size_t)cap, sizeof *e);
    DS_CHECK_ALLOC(ctx, e);
    p->e = e;
    p->cap = cap;
  }
  size_t org_n = strlen(origin), arg_n = arg ? strlen(arg) : 0;
  size_t total = sec_n + key_n + val_n + org_n + (arg ? arg_n + 1 : 0) + 4;
  char *mem = ds_malloc(ctx, total, 1);
  DS_CHECK_ALLOC(ctx, mem);
  entry *e = &p->e[p->n];
  char *w = mem;
  e->section = w;
  memcpy(w, sec, sec_n);
  w[sec_n] = '\0';
  w += sec_n + 1;
  e->key = w;
  memcpy(w, key, key_n);
  w[key_n] = '\0';
  w += key_n + 1;
  e->value = w;
  memcpy(w, val, val_n);
  w[val_n] = '\0';
  w += val_n + 1;
  e->origin = w;
  memcpy(w, origin, org_n + 1);
  w += org_n + 1;
  e->arg = NULL;
  if (arg) {
    memcpy(w, arg, arg_n + 1);
    e->arg = w;
  }
  e->mem = mem;
  e->sec_n = sec_n;
  e->hash = name_hash(e->section, sec_n, e->key);
  e->from_set = from_set;
  e->read = 0;
  e->source = source;
  e->line = line;
  index_entry(p, p->n);
  p->n++;
  return DS_OK;
}

/* The effective entry of "section.key" (sec_n bytes of section, then key), or NULL. */
static const entry *find_entry(const ds_params *p, const char *sec, size_t sec_n, const char *key)
{
  const slot *s = find_slot(p, name_hash(sec, sec_n, key), sec, sec_n, key);
  return s && s->eff >= 0 ? &p->e[s->eff] : NULL;
}

static const entry *lookup(const ds_params *p, const char *name)
{
  size_t sec_n;
  const char *key;
  if (!p || !name || !split_name(name, &sec_n, &key))
    return NULL;
  return find_entry(p, name, sec_n, key);
}

/* "cases/arc.ini:14: [material] mu = -1" or "--set material.mu=abc": the user's text quoted (ds_quote:
 * control characters escaped, long parts cut in the middle), so the reason after it always fits */
static void describe(const entry *e, char *buf, size_t n)
{
  char q1[320], q2[208], q3[208], q4[320];
  if (e->from_set)
    snprintf(buf, n, "--set %s", ds_quote(q1, sizeof q1, e->arg));
  else
    snprintf(buf, n, "%s: [%s] %s = %s", ds_quote(q1, sizeof q1, e->origin), ds_quote(q2, sizeof q2, e->section),
             ds_quote(q3, sizeof q3, e->key), ds_quote(q4, sizeof q4, e->value));
}

#define DESC_CAP (2 * LINE_MAX_BYTES + 256)

/* Where an absent key "section.key" would go: "path:line: [section] key<what>" with the line of the
 * section's first entry from a file, else "path: [section] key<what>" with the last file read, else
 * "[section] key<what>". */
static void absent_desc(const ds_params *p, const char *sec, size_t sec_n, const char *key, const char *what,
                        char *buf, size_t n)
{
  const entry *first = NULL;
  for (int i = 0; p && i < p->n && !first; i++)
    if (!p->e[i].from_set && strlen(p->e[i].section) == sec_n && strncmp(p->e[i].section, sec, sec_n) == 0)
      first = &p->e[i];
  if (first)
    snprintf(buf, n, "%s: [%.*s] %s%s", first->origin, (int)sec_n, sec, key, what);
  else if (p && p->last_file)
    snprintf(buf, n, "%s: [%.*s] %s%s", p->last_file, (int)sec_n, sec, key, what);
  else
    snprintf(buf, n, "[%.*s] %s%s", (int)sec_n, sec, key, what);
}

/* Raise DS_ERR_INPUT "<origin>: <problem>" about entry e. */
static int entry_error(ds_ctx *ctx, const entry *e, const char *func, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int entry_error(ds_ctx *ctx, const entry *e, const char *func, const char *fmt, ...)
{
  char desc[DESC_CAP], what[1024];
  describe(e, desc, sizeof desc);
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(what, sizeof what, fmt, ap);
  va_end(ap);
  return ds_error(ctx, DS_ERR_INPUT, __FILE__, __LINE__, func, "%s: %s", desc, what);
}

int ds_params_error(ds_ctx *ctx, const ds_params *p, const char *name, int code, const char *file, int line,
                    const char *func, const char *fmt, ...)
{
  char desc[DESC_CAP], what[1024];
  const entry *e = lookup(p, name);
  if (e) {
    describe(e, desc, sizeof desc);
  } else {
    size_t sec_n = 0;
    const char *key = name;
    if (name && split_name(name, &sec_n, &key))
      absent_desc(p, name, sec_n, key, " (default)", desc, sizeof desc);
    else
      snprintf(desc, sizeof desc, "%s", name ? name : "?");
  }
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(what, sizeof what, fmt, ap);
  va_end(ap);
  return ds_error(ctx, code, file, line, func, "%s: %s", desc, what);
}

/* ---- INI reader ---------------------------------------------------------------------------- */

/* Read one line (without '\n') into buf[cap]; *n its length; returns 0 at EOF with nothing read,
 * 1 for a line, -1 if longer than cap-1 bytes, -2 on a read error. */
static int read_line(FILE *f, char *buf, size_t cap, size_t *n)
{
  size_t k = 0;
  int c, any = 0;
  while ((c = getc(f)) != EOF) {
    any = 1;
    if (c == '\n')
      break;
    if (k + 1 >= cap)
      return -1;
    buf[k++] = (char)c;
  }
  if (ferror(f))
    return -2;
  buf[k] = '\0';
  *n = k;
  return any ? 1 : 0;
}

/* Parse one INI line (already checked to be text, no line end). cur_sec is updated on headers. */
static int parse_line(ds_ctx *ctx, ds_params *p, const char *path, int lineno, const char *s, size_t n,
                      char *cur_sec, int *have_sec, int source, int first_new)
{
  trim(&s, &n);
  if (n == 0 || s[0] == ';' || s[0] == '#')
    return DS_OK;
  if (s[0] == '[') {
    const char *close = memchr(s, ']', n);
    DS_CHECK(ctx, close, DS_ERR_INPUT, "%s:%d: section header without closing ']': %.*s", path, lineno, (int)n, s);
    const char *rest = close + 1;
    size_t rest_n = n - (size_t)(rest - s);
    trim(&rest, &rest_n);
    DS_CHECK(ctx, rest_n == 0 || rest[0] == ';' || rest[0] == '#', DS_ERR_INPUT,
             "%s:%d: unexpected text after section header: %.*s", path, lineno, (int)rest_n, rest);
    const char *name = s + 1;
    size_t name_n = (size_t)(close - name);
    trim(&name, &name_n);
    const char *why = bad_name(name, name_n, 1);
    DS_CHECK(ctx, !why, DS_ERR_INPUT, "%s:%d: bad section name [%.*s]: %s", path, lineno, (int)name_n, name, why);
    memcpy(cur_sec, name, name_n);
    cur_sec[name_n] = '\0';
    *have_sec = 1;
    return DS_OK;
  }
  const char *eq = memchr(s, '=', n);
  DS_CHECK(ctx, eq, DS_ERR_INPUT, "%s:%d: expected 'key = value' or '[section]', found: %.*s", path, lineno,
           (int)n, s);
  const char *key = s;
  size_t key_n = (size_t)(eq - s);
  trim(&key, &key_n);
  const char *why = bad_name(key, key_n, 0);
  DS_CHECK(ctx, !why, DS_ERR_INPUT, "%s:%d: bad key name '%.*s': %s", path, lineno, (int)key_n, key, why);
  DS_CHECK(ctx, *have_sec, DS_ERR_INPUT, "%s:%d: key '%.*s' outside a section (add a [section] line above it)",
           path, lineno, (int)key_n, key);
  const char *val = eq + 1;
  size_t val_n = n - (size_t)(val - s);
  for (size_t i = 0; i < val_n; i++) {
    if ((val[i] == ';' || val[i] == '#') && (i == 0 || is_blank((unsigned char)val[i - 1]))) {
      val_n = i;
      break;
    }
  }
  trim(&val, &val_n);
  /* duplicate inside this file: its entries are the ones from first_new on */
  char keybuf[LINE_MAX_BYTES + 1];
  memcpy(keybuf, key, key_n);
  keybuf[key_n] = '\0';
  size_t sec_n = strlen(cur_sec);
  const slot *sl = find_slot(p, name_hash(cur_sec, sec_n, keybuf), cur_sec, sec_n, keybuf);
  if (sl && sl->eff >= 0 && sl->last_file >= first_new && p->e[sl->last_file].source == source)
    return ds_error(ctx, DS_ERR_INPUT, __FILE__, __LINE__, __func__,
                    "%s:%d: duplicate key '%s' in section [%s] (first set at line %d)", path, lineno, keybuf,
                    cur_sec, p->e[sl->last_file].line);
  char origin[LINE_MAX_BYTES + 64];
  snprintf(origin, sizeof origin, "%s:%d", path, lineno);
  DS_CALL(ctx, add_entry(ctx, p, cur_sec, sec_n, key, key_n, val, val_n, origin, NULL, 0, source, lineno));
  return DS_OK;
}

int ds_params_read_ini(ds_ctx *ctx, ds_params *p, const char *path)
{
  DS_CHECK(ctx, p && path, DS_ERR_INTERNAL, "ds_params_read_ini: NULL argument");
  FILE *f = fopen(path, "rb");
  DS_CHECK(ctx, f, DS_ERR_INPUT, "%s: cannot open case file: %s", path, strerror(errno));
  int rc = DS_OK;
  char *buf = NULL, *cur_sec = NULL;
  int first_new = p->n;
  struct stat st;
  DS_CHECK_GOTO(ctx, rc, done, fstat(fileno(f), &st) == 0, DS_ERR_IO, "%s: cannot stat: %s", path,
                strerror(errno));
  DS_CHECK_GOTO(ctx, rc, done, !S_ISDIR(st.st_mode), DS_ERR_INPUT, "%s: is a directory, not a case file", path);
  buf = ds_malloc(ctx, LINE_MAX_BYTES + 2, 1);
  DS_CHECK_ALLOC_GOTO(ctx, rc, done, buf);
  cur_sec = ds_malloc(ctx, LINE_MAX_BYTES + 1, 1);
  DS_CHECK_ALLOC_GOTO(ctx, rc, done, cur_sec);
  cur_sec[0] = '\0';
  int have_sec = 0, source = ++p->n_sources;
  for (int lineno = 1;; lineno++) {
    size_t n = 0;
    int got = read_line(f, buf, LINE_MAX_BYTES + 2, &n);
    if (got == 0)
      break;
    DS_CHECK_GOTO(ctx, rc, done, got != -2, DS_ERR_IO, "%s:%d: read error: %s", path, lineno, strerror(errno));
    if (got == 1 && n > 0 && buf[n - 1] == '\r')
      buf[--n] = '\0';
    DS_CHECK_GOTO(ctx, rc, done, got == 1 && n <= LINE_MAX_BYTES, DS_ERR_INPUT,
                  "%s:%d: line longer than %d bytes", path, lineno, LINE_MAX_BYTES);
    const char *s = buf;
    if (lineno == 1 && n >= 3 && memcmp(s, "\xef\xbb\xbf", 3) == 0) {
      s += 3;
      n -= 3;
    }
    long bad = bad_text((const unsigned char *)s, n);
    DS_CHECK_GOTO(ctx, rc, done, bad < 0, DS_ERR_INPUT,
                  "%s:%d: byte 0x%02x at column %ld is not text (binary file, or not UTF-8)", path, lineno,
                  (unsigned)(unsigned char)s[bad], bad + 1);
    DS_CALL_GOTO(ctx, rc, done, parse_line(ctx, p, path, lineno, s, n, cur_sec, &have_sec, source, first_new));
  }
done:
  if (rc == DS_OK) {
    char *lf = ds_strdup(ctx, path);
    if (!lf) {
      rc = ds_ctx_trace(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__);
    } else {
      ds_free(ctx, p->last_file);
      p->last_file = lf;
    }
  }
  if (rc != DS_OK)
    truncate_entries(p, first_new);
  ds_free(ctx, buf);
  ds_free(ctx, cur_sec);
  fclose(f);
  return rc;
}

int ds_params_set(ds_ctx *ctx, ds_params *p, const char *assignment)
{
  DS_CHECK(ctx, p && assignment, DS_ERR_INTERNAL, "ds_params_set: NULL argument");
  char qa[320];
  ds_quote(qa, sizeof qa, assignment);
  const char *eq = strchr(assignment, '=');
  DS_CHECK(ctx, eq, DS_ERR_INPUT, "--set %s: expected section.key=value", qa);
  const char *name = assignment;
  size_t name_n = (size_t)(eq - assignment);
  trim(&name, &name_n);
  const char *dot = NULL;
  for (size_t i = 0; i < name_n; i++)
    if (name[i] == '.')
      dot = name + i;
  DS_CHECK(ctx, dot, DS_ERR_INPUT, "--set %s: expected section.key=value (the key name has no section)", qa);
  size_t sec_n = (size_t)(dot - name), key_n = name_n - sec_n - 1;
  const char *why = bad_name(name, sec_n, 1);
  char part[256], qp[128];
  snprintf(part, sizeof part, "%.*s", (int)sec_n, name);
  DS_CHECK(ctx, !why, DS_ERR_INPUT, "--set %s: bad section name '%s': %s", qa, ds_quote(qp, sizeof qp, part), why);
  why = bad_name(dot + 1, key_n, 0);
  snprintf(part, sizeof part, "%.*s", (int)key_n, dot + 1);
  DS_CHECK(ctx, !why, DS_ERR_INPUT, "--set %s: bad key name '%s': %s", qa, ds_quote(qp, sizeof qp, part), why);
  const char *val = eq + 1;
  size_t val_n = strlen(val);
  trim(&val, &val_n);
  long bad = bad_text((const unsigned char *)val, val_n);
  DS_CHECK(ctx, bad < 0, DS_ERR_INPUT, "--set %s: byte 0x%02x at position %ld of the value is not text (a control "
           "character, or not UTF-8)", qa, bad >= 0 ? (unsigned)(unsigned char)val[bad] : 0u, bad + 1);
  DS_CALL(ctx, add_entry(ctx, p, name, sec_n, dot + 1, key_n, val, val_n, "--set", assignment, 1, 0, 0));
  return DS_OK;
}

int ds_params_has(const ds_params *p, const char *name)
{
  return lookup(p, name) != NULL;
}

/* ---- getters -------------------------------------------------------------------------------- */

/* Common prologue: find the entry; if absent, either use the default (returns 1 in *use_def) or fail. */
static int get_entry(ds_ctx *ctx, const ds_params *p, const char *name, int flags, const entry **e, int *use_def,
                     const char *func)
{
  size_t sec_n;
  const char *key;
  if (!p || !name || !split_name(name, &sec_n, &key))
    return ds_error(ctx, DS_ERR_INTERNAL, __FILE__, __LINE__, func, "bad key name '%s' (expected section.key)",
                    name ? name : "(null)");
  *e = find_entry(p, name, sec_n, key);
  *use_def = 0;
  if (*e) {
    /* the store's entries are not const (only the caller's view is): record the read */
    p->e[*e - p->e].read = 1;
    return DS_OK;
  }
  if (flags & DS_PARAM_DEFAULT) {
    *use_def = 1;
    return DS_OK;
  }
  char desc[DESC_CAP];
  absent_desc(p, name, sec_n, key, "", desc, sizeof desc);
  return ds_error(ctx, DS_ERR_INPUT, __FILE__, __LINE__, func,
                  "%s: required key not set (add it to the case file or use --set %s=...)", desc, name);
}

/* Text of the range condition, e.g. "must be > 0", "must be in [0, 1)". */
static void range_text(double lo, double hi, int flags, char *buf, size_t n)
{
  int lo_open = (flags & DS_PARAM_LO_OPEN) != 0, hi_open = (flags & DS_PARAM_HI_OPEN) != 0;
  if (isfinite(lo) && isfinite(hi))
    snprintf(buf, n, "must be in %c%.10g, %.10g%c", lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']');
  else if (isfinite(lo))
    snprintf(buf, n, "must be %s %.10g", lo_open ? ">" : ">=", lo);
  else if (isfinite(hi))
    snprintf(buf, n, "must be %s %.10g", hi_open ? "<" : "<=", hi);
  else
    snprintf(buf, n, "must be finite");
}

static int in_range(double v, double lo, double hi, int flags)
{
  if (flags & DS_PARAM_LO_OPEN ? !(v > lo) : !(v >= lo))
    return 0;
  if (flags & DS_PARAM_HI_OPEN ? !(v < hi) : !(v <= hi))
    return 0;
  return 1;
}

/* Parse a whole string (s[n], trimmed) as a finite double. Returns NULL or the reason. */
static const char *parse_double(const char *s, size_t n, double *v)
{
  char tmp[128];
  if (n == 0)
    return "empty value, expected a number";
  if (n >= sizeof tmp)
    return "not a number (too long)";
  memcpy(tmp, s, n);
  tmp[n] = '\0';
  const char *d = tmp + (tmp[0] == '+' || tmp[0] == '-');
  if (d[0] == '0' && (d[1] == 'x' || d[1] == 'X')) /* strtod reads hexadecimal (0x186a0 = 100000) */
    return "a hexadecimal number: write it in decimal (e.g. 1e5)";
  char *end;
  errno = 0;
  double x = strtod(tmp, &end);
  if (end == tmp)
    return "not a number";
  if (*end != '\0')
    return "not a number (trailing characters)";
  if (isnan(x) || isinf(x))
    return "must be a finite number";
  if (errno == ERANGE && fabs(x) > 1.0)
    return "number out of the range of double";
  *v = x;
  return NULL;
}

int ds_params_get_double(ds_ctx *ctx, const ds_params *p, const char *name, double def, double lo, double hi,
                         int flags, double *out)
{
  const entry *e;
  int use_def;
  DS_CALL(ctx, get_entry(ctx, p, name, flags, &e, &use_def, __func__));
  if (use_def) {
    *out = def;
    return DS_OK;
  }
  double v;
  const char *why = parse_double(e->value, strlen(e->value), &v);
  if (why)
    return entry_error(ctx, e, __func__, "%s", why);
  if (!in_range(v, lo, hi, flags)) {
    char r[128];
    range_text(lo, hi, flags, r, sizeof r);
    return entry_error(ctx, e, __func__, "%s", r);
  }
  *out = v;
  return DS_OK;
}

int ds_params_get_int(ds_ctx *ctx, const ds_params *p, const char *name, int def, int lo, int hi, int flags,
                      int *out)
{
  const entry *e;
  int use_def;
  DS_CALL(ctx, get_entry(ctx, p, name, flags, &e, &use_def, __func__));
  if (use_def) {
    *out = def;
    return DS_OK;
  }
  const char *s = e->value;
  if (*s == '\0')
    return entry_error(ctx, e, __func__, "empty value, expected an integer");
  char *end;
  errno = 0;
  long v = strtol(s, &end, 10);
  if (end == s || *end != '\0')
    return entry_error(ctx, e, __func__, "not an integer");
  if (errno == ERANGE || v < INT_MIN || v > INT_MAX)
    return entry_error(ctx, e, __func__, "integer out of range");
  if (!in_range((double)v, (double)lo, (double)hi, flags)) {
    char r[128];
    range_text(lo == INT_MIN ? -INFINITY : lo, hi == INT_MAX ? INFINITY : hi, flags, r, sizeof r);
    return entry_error(ctx, e, __func__, "%s", r);
  }
  *out = (int)v;
  return DS_OK;
}

int ds_params_get_bool(ds_ctx *ctx, const ds_params *p, const char *name, int def, int flags, int *out)
{
  static const char *const yes[] = {"true", "yes", "on", "1"}, *const no[] = {"false", "no", "off", "0"};
  const entry *e;
  int use_def;
  DS_CALL(ctx, get_entry(ctx, p, name, flags, &e, &use_def, __func__));
  if (use_def) {
    *out = def ? 1 : 0;
    return DS_OK;
  }
  for (int i = 0; i < 4; i++) {
    if (strcasecmp(e->value, yes[i]) == 0) {
      *out = 1;
      return DS_OK;
    }
    if (strcasecmp(e->value, no[i]) == 0) {
      *out = 0;
      return DS_OK;
    }
  }
  return entry_error(ctx, e, __func__, "not a boolean (use true/false, yes/no, on/off or 1/0)");
}

int ds_params_get_string(ds_ctx *ctx, const ds_params *p, const char *name, const char *def, int flags,
                         const char **out)
{
  const entry *e;
  int use_def;
  DS_CALL(ctx, get_entry(ctx, p, name, flags, &e, &use_def, __func__));
  *out = use_def ? def : e->value;
  return DS_OK;
}

int ds_params_get_choice(ds_ctx *ctx, const ds_params *p, const char *name, const char *def, int flags,
                         const char *const *choices, int *index)
{
  DS_CHECK(ctx, choices && choices[0], DS_ERR_INTERNAL, "%s: empty list of choices", name ? name : "?");
  const entry *e;
  int use_def;
  DS_CALL(ctx, get_entry(ctx, p, name, flags, &e, &use_def, __func__));
  const char *v = use_def ? def : e->value;
  DS_CHECK(ctx, v, DS_ERR_INTERNAL, "%s: NULL default choice", name);
  int best = 0, best_d = INT_MAX;
  for (int i = 0; choices[i]; i++) {
    if (strcmp(v, choices[i]) == 0) {
      *index = i;
      return DS_OK;
    }
    int d = ds_edit_distance(v, choices[i]);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  DS_CHECK(ctx, !use_def, DS_ERR_INTERNAL, "%s: default '%s' is not one of the choices", name, def);
  char list[1024];
  size_t w = 0;
  list[0] = '\0';
  for (int i = 0; choices[i] && w < sizeof list; i++) {
    int k = snprintf(list + w, sizeof list - w, "%s%s", i ? ", " : "", choices[i]);
    if (k < 0)
      break;
    w += (size_t)k;
  }
  return entry_error(ctx, e, __func__, "must be one of %s (did you mean '%s'?)", list, choices[best]);
}

int ds_params_get_double_list(ds_ctx *ctx, const ds_params *p, const char *name, double lo, double hi, int flags,
                              int nmax, double *vals, int *n)
{
  const entry *e;
  int use_def;
  *n = 0;
  DS_CALL(ctx, get_entry(ctx, p, name, flags, &e, &use_def, __func__));
  if (use_def || e->value[0] == '\0')
    return DS_OK;
  const char *s = e->value;
  int count = 0;
  for (;;) {
    const char *comma = strchr(s, ',');
    size_t len = comma ? (size_t)(comma - s) : strlen(s);
    const char *item = s;
    trim(&item, &len);
    double v;
    const char *why = parse_double(item, len, &v);
    if (why)
      return entry_error(ctx, e, __func__, "item %d of the list: %s", count + 1, why);
    if (!in_range(v, lo, hi, flags)) {
      char r[128];
      range_text(lo, hi, flags, r, sizeof r);
      return entry_error(ctx, e, __func__, "item %d of the list (%.*s): %s", count + 1, (int)len, item, r);
    }
    if (count >= nmax)
      return entry_error(ctx, e, __func__, "more than %d values", nmax);
    vals[count++] = v;
    if (!comma)
      break;
    s = comma + 1;
  }
  *n = count;
  return DS_OK;
}

/* ---- unknown keys -------------------------------------------------------------------------- */

/* Does entry (sec, key) match the table name pat? If it does not and cand is not NULL, write into
 * cand the candidate name to compare with for a suggestion (the pattern with the entry's own parts
 * filled in). */
static int match_spec(const char *pat, const char *sec, const char *key, char *cand, size_t cand_n)
{
  size_t psec_n;
  const char *pkey;
  if (!split_name(pat, &psec_n, &pkey)) {
    if (cand)
      snprintf(cand, cand_n, "%s", pat);
    return 0;
  }
  size_t sec_n = strlen(sec);
  int family = psec_n >= 2 && pat[psec_n - 2] == '.' && pat[psec_n - 1] == '*';
  size_t pre = family ? psec_n - 1 : 0; /* family: prefix length including the dot */
  int in_family = family && sec_n > pre && strncmp(sec, pat, pre) == 0;
  int sec_ok = family ? in_family : psec_n == sec_n && strncmp(sec, pat, sec_n) == 0;
  int key_any = strcmp(pkey, "*") == 0;
  if (sec_ok && (key_any || strcmp(pkey, key) == 0))
    return 1;
  if (!cand)
    return 0;
  const char *key_fill = key_any ? key : pkey;
  if (in_family)
    snprintf(cand, cand_n, "%s.%s", sec, key_fill);
  else
    snprintf(cand, cand_n, "%.*s.%s", (int)psec_n, pat, key_fill);
  return 0;
}

/* FNV-1a of a NUL-terminated string. */
static uint64_t str_hash(const char *s)
{
  uint64_t h = 1469598103934665603ull;
  for (; *s; s++)
    h = (h ^ (unsigned char)*s) * 1099511628211ull;
  return h;
}

/* Is name one of the table's names? set[nset] (a power of 2) holds table indices by str_hash, -1 empty. */
static int in_spec_set(const int *set, int nset, const ds_keyspec *table, const char *name)
{
  const size_t mask = (size_t)nset - 1;
  for (size_t i = (size_t)str_hash(name) & mask; set[i] >= 0; i = (i + 1) & mask)
    if (strcmp(table[set[i]].name, name) == 0)
      return 1;
  return 0;
}

/* Is entry (sec, key) declared? The patterns that can match it are "sec.key", "sec.*", and for every
 * prefix of sec that ends at a dot, "prefix*.key" and "prefix*.*" (match_spec's families), each looked
 * up in the set: a few lookups per entry whatever the size of the table. */
static int entry_known(const int *set, int nset, const ds_keyspec *table, const char *sec, size_t sec_n,
                       const char *key, char *buf, size_t buf_n)
{
  if (sec_n + strlen(key) + 4 > buf_n)
    return 0; /* longer than any declared name */
  snprintf(buf, buf_n, "%s.%s", sec, key);
  if (in_spec_set(set, nset, table, buf))
    return 1;
  snprintf(buf, buf_n, "%s.*", sec);
  if (in_spec_set(set, nset, table, buf))
    return 1;
  for (size_t i = 0; i + 1 < sec_n; i++) {
    if (sec[i] != '.')
      continue;
    snprintf(buf, buf_n, "%.*s*.%s", (int)(i + 1), sec, key);
    if (in_spec_set(set, nset, table, buf))
      return 1;
    snprintf(buf, buf_n, "%.*s*.*", (int)(i + 1), sec);
    if (in_spec_set(set, nset, table, buf))
      return 1;
  }
  return 0;
}

int ds_key_matches(const char *pattern, const char *name)
{
  size_t sec_n;
  const char *key;
  if (!pattern || !name || !split_name(name, &sec_n, &key) || sec_n > LINE_MAX_BYTES)
    return 0;
  char sec[LINE_MAX_BYTES + 1];
  memcpy(sec, name, sec_n);
  sec[sec_n] = '\0';
  return match_spec(pattern, sec, key, NULL, 0);
}

int ds_params_check_known(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n)
{
  DS_CHECK(ctx, p && (table || n == 0), DS_ERR_INTERNAL, "ds_params_check_known: NULL argument");
  int nset = 16;
  while (nset < 2 * n)
    nset *= 2;
  int *set = ds_malloc(ctx, (size_t)nset, sizeof *set);
  DS_CHECK_ALLOC(ctx, set);
  for (int i = 0; i < nset; i++)
    set[i] = -1;
  for (int j = 0; j < n; j++) {
    const size_t mask = (size_t)nset - 1;
    size_t i = (size_t)str_hash(table[j].name) & mask;
    while (set[i] >= 0)
      i = (i + 1) & mask;
    set[i] = j;
  }
  char buf[2 * LINE_MAX_BYTES + 16];
  for (int i = 0; i < p->n; i++) {
    const entry *e = &p->e[i];
    if (entry_known(set, nset, table, e->section, e->sec_n, e->key, buf, sizeof buf))
      continue;
    ds_free(ctx, set);
    /* unknown: the closest valid key (computed only now, it is most of the cost of the check) */
    char full[2 * NAME_MAX_DIST + 2], cand[2 * NAME_MAX_DIST + 2], best[2 * NAME_MAX_DIST + 2];
    snprintf(full, sizeof full, "%s.%s", e->section, e->key);
    int best_d = INT_MAX;
    best[0] = '\0';
    for (int j = 0; j < n; j++) {
      if (match_spec(table[j].name, e->section, e->key, cand, sizeof cand))
        continue; /* not reached: no pattern matched above */
      int d = ds_edit_distance(full, cand);
      if (d < best_d) {
        best_d = d;
        snprintf(best, sizeof best, "%s", cand);
      }
    }
    if (best[0])
      return entry_error(ctx, e, __func__, "unknown key %s (closest valid key: %s)", full, best);
    return entry_error(ctx, e, __func__, "unknown key %s", full);
  }
  ds_free(ctx, set);
  return DS_OK;
}

int ds_params_sections(ds_ctx *ctx, const ds_params *p, const char *prefix, const char ***names, int *n)
{
  *names = NULL;
  *n = 0;
  const size_t lp = strlen(prefix);
  int cnt = 0;
  for (int i = 0; i < p->n; i++)
    cnt += p->e[i].sec_n > lp + 1 && p->e[i].section[lp] == '.' && memcmp(p->e[i].section, prefix, lp) == 0;
  if (!cnt)
    return DS_OK;
  int nset = 16;
  while (nset < 2 * cnt)
    nset *= 2;
  int *set = ds_malloc(ctx, (size_t)nset, sizeof *set);
  const char **out = ds_malloc(ctx, (size_t)cnt, sizeof *out);
  if (!set || !out) {
    ds_free(ctx, set);
    ds_free(ctx, out);
    return ds_ctx_trace(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__);
  }
  for (int i = 0; i < nset; i++)
    set[i] = -1;
  const size_t mask = (size_t)nset - 1;
  int k = 0;
  for (int i = 0; i < p->n; i++) {
    const entry *e = &p->e[i];
    if (!(e->sec_n > lp + 1 && e->section[lp] == '.' && memcmp(e->section, prefix, lp) == 0))
      continue;
    const char *nm = e->section + lp + 1;
    size_t j = (size_t)str_hash(nm) & mask;
    while (set[j] >= 0 && strcmp(out[set[j]], nm) != 0)
      j = (j + 1) & mask;
    if (set[j] < 0) {
      set[j] = k;
      out[k++] = nm;
    }
  }
  ds_free(ctx, set);
  *names = out;
  *n = k;
  return DS_OK;
}

/* ---- iteration ------------------------------------------------------------------------------ */

int ds_params_entry_read(const ds_params *p, int i)
{
  return p && i >= 0 && i < p->n && p->e[i].read;
}

int ds_params_count(const ds_params *p)
{
  return p ? p->n : 0;
}

int ds_params_entry(const ds_params *p, int i, const char **section, const char **key, const char **value,
                    const char **origin, int *effective)
{
  if (!p || i < 0 || i >= p->n)
    return DS_ERR_INPUT;
  const entry *e = &p->e[i];
  if (section)
    *section = e->section;
  if (key)
    *key = e->key;
  if (value)
    *value = e->value;
  if (origin)
    *origin = e->origin;
  if (effective)
    *effective = find_entry(p, e->section, strlen(e->section), e->key) == e;
  return DS_OK;
}
