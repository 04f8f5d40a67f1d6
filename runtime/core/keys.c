/* runtime/core/keys.c: table-driven key reading (core/keys.h): the declaration of a key gives its
 * default, range and choices to the typed getters of core/params.h.
 */
#include "core/keys.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

const ds_keyspec *ds_keyspec_find(const ds_keyspec *table, int n, const char *name)
{
  if (!table || !name)
    return NULL;
  for (int i = 0; i < n; i++)
    if (strcmp(table[i].name, name) == 0)
      return &table[i];
  for (int i = 0; i < n; i++)
    if (strchr(table[i].name, '*') && ds_key_matches(table[i].name, name))
      return &table[i];
  return NULL;
}

/* One bound of a range text: a number or [+-]inf; *end past it. */
static int parse_bound(const char *s, double *v, const char **end)
{
  while (*s == ' ')
    s++;
  char *e;
  errno = 0;
  *v = strtod(s, &e);
  if (e == s || errno == ERANGE || isnan(*v))
    return -1;
  *end = e;
  return 0;
}

int ds_range_parse(const char *range, double *lo, double *hi, int *flags)
{
  *lo = -INFINITY;
  *hi = INFINITY;
  *flags = 0;
  if (!range || !range[0])
    return 0;
  const char *s = range, *e;
  double v;
  if (s[0] == '[' || s[0] == '(') {
    if (s[0] == '(')
      *flags |= DS_PARAM_LO_OPEN;
    if (parse_bound(s + 1, lo, &e) || *e != ',' || parse_bound(e + 1, hi, &e))
      return -1;
    while (*e == ' ')
      e++;
    if (*e == ')')
      *flags |= DS_PARAM_HI_OPEN;
    else if (*e != ']')
      return -1;
    return e[1] == '\0' && *lo < *hi ? 0 : -1;
  }
  int open = 0, upper;
  if (s[0] == '>')
    upper = 0;
  else if (s[0] == '<')
    upper = 1;
  else
    return -1;
  s++;
  if (*s == '=')
    s++;
  else
    open = 1;
  if (parse_bound(s, &v, &e) || *e != '\0')
    return -1;
  if (upper) {
    *hi = v;
    *flags |= open ? DS_PARAM_HI_OPEN : 0;
  } else {
    *lo = v;
    *flags |= open ? DS_PARAM_LO_OPEN : 0;
  }
  return 0;
}

/* The declaration of name, which must have type `type`; DS_ERR_INTERNAL otherwise. */
static int spec_of(ds_ctx *ctx, const ds_keyspec *table, int n, const char *name, int type, const ds_keyspec **spec)
{
  *spec = ds_keyspec_find(table, n, name);
  DS_CHECK(ctx, *spec, DS_ERR_INTERNAL, "key %s is read but not declared in its key table", name ? name : "(null)");
  DS_CHECK(ctx, (*spec)->type == type, DS_ERR_INTERNAL, "key %s is declared with type %d, read as type %d", name,
           (*spec)->type, type);
  return DS_OK;
}

static int spec_range(ds_ctx *ctx, const ds_keyspec *s, double *lo, double *hi, int *flags)
{
  DS_CHECK(ctx, ds_range_parse(s->range, lo, hi, flags) == 0, DS_ERR_INTERNAL, "key %s: malformed range '%s'",
           s->name, s->range);
  return DS_OK;
}

/* Default handling shared by the getters: a literal default (plain getters), a computed one (_or
 * getters: the declaration has none), or required. */
static int default_flags(ds_ctx *ctx, const ds_keyspec *s, int computed, int *flags)
{
  *flags = 0;
  DS_CHECK(ctx, !computed || !s->def, DS_ERR_INTERNAL,
           "key %s has the literal default %s in its declaration: read it without a computed default", s->name, s->def);
  *flags = computed || s->def ? DS_PARAM_DEFAULT : 0;
  return DS_OK;
}

static int literal_double(ds_ctx *ctx, const ds_keyspec *s, double *v)
{
  char *e;
  errno = 0;
  *v = s->def ? strtod(s->def, &e) : 0.0;
  DS_CHECK(ctx, !s->def || (*e == '\0' && e != s->def && isfinite(*v)), DS_ERR_INTERNAL,
           "key %s: default '%s' is not a number", s->name, s->def);
  return DS_OK;
}

static int literal_bool(ds_ctx *ctx, const ds_keyspec *s, int *v)
{
  static const char *const yes[] = {"true", "yes", "on", "1"}, *const no[] = {"false", "no", "off", "0"};
  *v = 0;
  if (!s->def)
    return DS_OK;
  for (int i = 0; i < 4; i++) {
    if (strcasecmp(s->def, yes[i]) == 0) {
      *v = 1;
      return DS_OK;
    }
    if (strcasecmp(s->def, no[i]) == 0)
      return DS_OK;
  }
  return DS_ERROR(ctx, DS_ERR_INTERNAL, "key %s: default '%s' is not a boolean", s->name, s->def);
}

static int get_double(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, int computed,
                      double def, double *out)
{
  const ds_keyspec *s;
  double lo, hi;
  int flags;
  DS_CALL(ctx, spec_of(ctx, table, n, name, DS_KEY_DOUBLE, &s));
  DS_CALL(ctx, spec_range(ctx, s, &lo, &hi, &flags));
  int df = 0;
  DS_CALL(ctx, default_flags(ctx, s, computed, &df));
  if (!computed)
    DS_CALL(ctx, literal_double(ctx, s, &def));
  return ds_params_get_double(ctx, p, name, def, lo, hi, flags | df, out);
}

int ds_key_double(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, double *out)
{
  return get_double(ctx, p, table, n, name, 0, 0.0, out);
}

int ds_key_double_or(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, double def,
                     double *out)
{
  return get_double(ctx, p, table, n, name, 1, def, out);
}

static int get_int(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, int computed,
                   int def, int *out)
{
  const ds_keyspec *s;
  double lo, hi;
  int flags;
  DS_CALL(ctx, spec_of(ctx, table, n, name, DS_KEY_INT, &s));
  DS_CALL(ctx, spec_range(ctx, s, &lo, &hi, &flags));
  int df = 0;
  DS_CALL(ctx, default_flags(ctx, s, computed, &df));
  if (!computed && s->def) {
    char *e;
    errno = 0;
    long v = strtol(s->def, &e, 10);
    DS_CHECK(ctx, *e == '\0' && e != s->def && errno == 0 && v >= INT_MIN && v <= INT_MAX, DS_ERR_INTERNAL,
             "key %s: default '%s' is not an integer", s->name, s->def);
    def = (int)v;
  }
  /* integer bounds: infinite ones are the int limits; finite ones are whole numbers */
  const int ilo = isfinite(lo) ? (int)lo : INT_MIN, ihi = isfinite(hi) ? (int)hi : INT_MAX;
  return ds_params_get_int(ctx, p, name, def, ilo, ihi, flags | df, out);
}

int ds_key_int(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, int *out)
{
  return get_int(ctx, p, table, n, name, 0, 0, out);
}

int ds_key_int_or(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, int def, int *out)
{
  return get_int(ctx, p, table, n, name, 1, def, out);
}

static int get_bool(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, int computed,
                    int def, int *out)
{
  const ds_keyspec *s;
  DS_CALL(ctx, spec_of(ctx, table, n, name, DS_KEY_BOOL, &s));
  int df = 0;
  DS_CALL(ctx, default_flags(ctx, s, computed, &df));
  if (!computed)
    DS_CALL(ctx, literal_bool(ctx, s, &def));
  return ds_params_get_bool(ctx, p, name, def, df, out);
}

int ds_key_bool(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, int *out)
{
  return get_bool(ctx, p, table, n, name, 0, 0, out);
}

int ds_key_bool_or(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, int def,
                   int *out)
{
  return get_bool(ctx, p, table, n, name, 1, def, out);
}

int ds_key_string(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name,
                  const char **out)
{
  const ds_keyspec *s;
  DS_CALL(ctx, spec_of(ctx, table, n, name, DS_KEY_STRING, &s));
  return ds_params_get_string(ctx, p, name, s->def, s->def ? DS_PARAM_DEFAULT : 0, out);
}

static int get_choice(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, int computed,
                      const char *def, const ds_named **row)
{
  const ds_keyspec *s;
  DS_CALL(ctx, spec_of(ctx, table, n, name, DS_KEY_CHOICE, &s));
  DS_CHECK(ctx, s->choices, DS_ERR_INTERNAL, "key %s: no registry of choices in its declaration", name);
  int df = 0;
  DS_CALL(ctx, default_flags(ctx, s, computed, &df));
  const char *v;
  DS_CALL(ctx, ds_params_get_string(ctx, p, name, computed ? def : s->def, df, &v));
  *row = ds_registry_find(s->choices, v);
  if (*row)
    return DS_OK;
  DS_CHECK(ctx, ds_params_has(p, name), DS_ERR_INTERNAL, "key %s: default '%s' is not one of its choices", name, v);
  char list[1024];
  ds_registry_list(s->choices, ", ", list, sizeof list);
  const ds_named *best = ds_registry_closest(s->choices, v);
  return DS_PARAMS_ERROR(ctx, p, name, DS_ERR_INPUT, "must be one of %s (did you mean '%s'?)", list,
                         best ? best->name : "");
}

int ds_key_choice(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name,
                  const ds_named **row)
{
  return get_choice(ctx, p, table, n, name, 0, NULL, row);
}

int ds_key_choice_or(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name,
                     const char *def, const ds_named **row)
{
  return get_choice(ctx, p, table, n, name, 1, def, row);
}

int ds_key_list(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, double *vals,
                int cap, int *cnt)
{
  const ds_keyspec *s;
  double lo, hi;
  int flags;
  *cnt = 0;
  DS_CALL(ctx, spec_of(ctx, table, n, name, DS_KEY_DOUBLE_LIST, &s));
  DS_CALL(ctx, spec_range(ctx, s, &lo, &hi, &flags));
  DS_CHECK(ctx, s->nmax > 0 && s->nmax <= cap, DS_ERR_INTERNAL, "key %s: list of up to %d items read into %d", name,
           s->nmax, cap);
  DS_CHECK(ctx, !s->def, DS_ERR_INTERNAL, "key %s: lists have no literal default", name);
  DS_CALL(ctx, ds_params_get_double_list(ctx, p, name, lo, hi, flags | (s->def_doc ? DS_PARAM_DEFAULT : 0), s->nmax,
                                         vals, cnt));
  if (!ds_params_has(p, name))
    return DS_OK;
  if (*cnt < s->nmin || *cnt > s->nmax) {
    if (s->nmin == s->nmax)
      return DS_PARAMS_ERROR(ctx, p, name, DS_ERR_INPUT, "expected %d numbers, got %d", s->nmin, *cnt);
    return DS_PARAMS_ERROR(ctx, p, name, DS_ERR_INPUT, "expected %d to %d numbers, got %d", s->nmin, s->nmax, *cnt);
  }
  return DS_OK;
}

int ds_keytable_check(ds_ctx *ctx, const ds_keyspec *table, int n)
{
  for (int i = 0; i < n; i++) {
    const ds_keyspec *s = &table[i];
    DS_CHECK(ctx, s->name && strchr(s->name, '.') && s->help && s->help[0], DS_ERR_INTERNAL,
             "declaration %d: needs a name section.key and help", i);
    DS_CHECK(ctx, s->type >= DS_KEY_DOUBLE && s->type <= DS_KEY_BOOL, DS_ERR_INTERNAL, "key %s: bad type %d", s->name,
             s->type);
    double lo, hi;
    int flags;
    DS_CHECK(ctx, ds_range_parse(s->range, &lo, &hi, &flags) == 0, DS_ERR_INTERNAL, "key %s: malformed range '%s'",
             s->name, s->range);
    const int numeric = s->type == DS_KEY_DOUBLE || s->type == DS_KEY_INT || s->type == DS_KEY_DOUBLE_LIST;
    DS_CHECK(ctx, numeric || !s->range, DS_ERR_INTERNAL, "key %s: a range on a non-numeric key", s->name);
    DS_CHECK(ctx, numeric || !s->unit, DS_ERR_INTERNAL, "key %s: a unit on a non-numeric key", s->name);
    DS_CHECK(ctx, !(s->def && s->def_doc), DS_ERR_INTERNAL, "key %s: both a literal and a computed default", s->name);
    DS_CHECK(ctx, s->type == DS_KEY_CHOICE || s->type == DS_KEY_STRING || !s->choices, DS_ERR_INTERNAL,
             "key %s: choices on a key that is neither a choice nor a list of them (text)", s->name);
    DS_CHECK(ctx, s->type != DS_KEY_CHOICE || s->choices || !s->def, DS_ERR_INTERNAL,
             "key %s: a choice default without its registry", s->name);
    DS_CHECK(ctx, s->type != DS_KEY_DOUBLE_LIST || (s->nmax >= 1 && s->nmin >= 0 && s->nmin <= s->nmax),
             DS_ERR_INTERNAL, "key %s: list counts %d..%d", s->name, s->nmin, s->nmax);
    if (!s->def)
      continue;
    /* a literal default must be a value the key accepts */
    if (s->type == DS_KEY_DOUBLE || s->type == DS_KEY_INT) {
      double v;
      DS_CALL(ctx, literal_double(ctx, s, &v));
      const int in = (flags & DS_PARAM_LO_OPEN ? v > lo : v >= lo) && (flags & DS_PARAM_HI_OPEN ? v < hi : v <= hi);
      DS_CHECK(ctx, in, DS_ERR_INTERNAL, "key %s: default %s outside its range %s", s->name, s->def, s->range);
      DS_CHECK(ctx, s->type != DS_KEY_INT || v == floor(v), DS_ERR_INTERNAL, "key %s: default %s not an integer",
               s->name, s->def);
    } else if (s->type == DS_KEY_BOOL) {
      int b;
      DS_CALL(ctx, literal_bool(ctx, s, &b));
    } else if (s->type == DS_KEY_CHOICE) {
      DS_CHECK(ctx, ds_registry_find(s->choices, s->def), DS_ERR_INTERNAL, "key %s: default %s is not a choice",
               s->name, s->def);
    } else {
      DS_CHECK(ctx, s->type == DS_KEY_STRING, DS_ERR_INTERNAL, "key %s: lists have no literal default", s->name);
    }
  }
  return DS_OK;
}
