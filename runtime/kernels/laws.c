/* runtime/kernels/laws.c: the material laws of the registry: lookup, and the one parser of their constants (metadata from derive/laws.py). */
#include "kernels/laws.h"
#include "kernels/kernels.h"
#include "registry.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define MAX_LAW_KEYS 128   /* distinct material.<constant> keys over all laws */

const dsk_law *ds_laws_all(int *n)
{
  *n = dsk_law_count;
  return dsk_laws;
}

const dsk_law *ds_law_find(const char *name)
{
  for (int i = 0; i < dsk_law_count; i++)
    if (strcmp(dsk_laws[i].name, name) == 0)
      return &dsk_laws[i];
  return NULL;
}

const dsk_kernel *ds_law_kernel(const dsk_law *law)
{
  char kn[96];
  int w = snprintf(kn, sizeof kn, "law_%s", law->name);
  if (w < 0 || (size_t)w >= sizeof kn)
    return NULL;
  const dsk_kernel *k = ds_kernel_find(kn);
  return k && k->kind == DSK_KIND_LAW ? k : NULL;
}

int ds_law_prm_index(const dsk_law *law, const char *name)
{
  for (int i = 0; i < law->nprm; i++)
    if (strcmp(law->prm[i].name, name) == 0)
      return i;
  return -1;
}

static int bound_flags(const dsk_constant *c)
{
  return (c->lo_open ? DS_PARAM_LO_OPEN : 0) | (c->hi_open ? DS_PARAM_HI_OPEN : 0);
}

static int in_bounds(const dsk_constant *c, double v)
{
  if (!isfinite(v))
    return 0;
  if (c->lo_open ? !(v > c->lo) : !(v >= c->lo))
    return 0;
  if (c->hi_open ? !(v < c->hi) : !(v <= c->hi))
    return 0;
  return 1;
}

/* "> 0", "in [-20, 20]", "any real" */
static void bounds_text(const dsk_constant *c, char *buf, size_t n)
{
  int lo = isfinite(c->lo), hi = isfinite(c->hi);
  if (lo && hi)
    snprintf(buf, n, "in %c%.10g, %.10g%c", c->lo_open ? '(' : '[', c->lo, c->hi, c->hi_open ? ')' : ']');
  else if (lo)
    snprintf(buf, n, "%s %.10g", c->lo_open ? ">" : ">=", c->lo);
  else if (hi)
    snprintf(buf, n, "%s %.10g", c->hi_open ? "<" : "<=", c->hi);
  else
    snprintf(buf, n, "any real");
}

/* the admissibility conditions; p may be NULL (then errors name the law and constant only) */
static int check_conditions(ds_ctx *ctx, const dsk_law *law, const double *prm, const ds_params *p, double *mu0)
{
  double out[DS_LAW_MAX_PRM + 8];
  DS_CHECK(ctx, law->ncond >= 1 && law->ncond <= (int)(sizeof out / sizeof out[0]), DS_ERR_INTERNAL,
           "law %s: %d admissibility conditions", law->name, law->ncond);
  law->check(prm, out);
  /* the law's own conditions first (they say why, e.g. alpha1 != 0), mu0 > 0 last */
  for (int ii = 1; ii <= law->ncond; ii++) {
    const int i = ii % law->ncond;
    if (out[i] > 0.0)
      continue;
    const dsk_constant *c = &law->prm[law->cond_prm[i]];
    char key[96];
    snprintf(key, sizeof key, "material.%s", c->name);
    if (p)
      return DS_PARAMS_ERROR(ctx, p, key, DS_ERR_INPUT, "law %s: the condition %s does not hold (its value is %.6g)",
                             law->name, law->cond[i], out[i]);
    return DS_ERROR(ctx, DS_ERR_INPUT, "law %s, %s = %.10g: the condition %s does not hold (its value is %.6g)",
                    law->name, c->name, prm[law->cond_prm[i]], law->cond[i], out[i]);
  }
  if (mu0)
    *mu0 = out[0];
  return DS_OK;
}

int ds_law_check(ds_ctx *ctx, const dsk_law *law, const double *prm, const ds_params *p, double *mu0)
{
  DS_CHECK(ctx, law && prm, DS_ERR_INTERNAL, "ds_law_check: NULL argument");
  DS_CHECK(ctx, law->nprm <= DS_LAW_MAX_PRM, DS_ERR_INTERNAL, "law %s has %d constants (at most %d)", law->name,
           law->nprm, DS_LAW_MAX_PRM);
  for (int i = 0; i < law->nprm; i++) {
    const dsk_constant *c = &law->prm[i];
    if (!in_bounds(c, prm[i])) {
      char b[96];
      bounds_text(c, b, sizeof b);
      return DS_ERROR(ctx, DS_ERR_INPUT, "law %s: %s = %.10g must be %s", law->name, c->name, prm[i],
                      isfinite(prm[i]) ? b : "a finite number");
    }
  }
  return check_conditions(ctx, law, prm, p, mu0);
}

int ds_law_read(ds_ctx *ctx, const ds_params *p, const dsk_law *law, int flags, double *prm, double *mu0)
{
  DS_CHECK(ctx, p && law && prm, DS_ERR_INTERNAL, "ds_law_read: NULL argument");
  DS_CHECK(ctx, law->nprm <= DS_LAW_MAX_PRM, DS_ERR_INTERNAL, "law %s has %d constants (at most %d)", law->name,
           law->nprm, DS_LAW_MAX_PRM);
  for (int i = 0; i < law->nprm; i++) {
    const dsk_constant *c = &law->prm[i];
    char key[96];
    snprintf(key, sizeof key, "material.%s", c->name);
    if (!ds_params_has(p, key) && c->group > 0) {
      /* an optional group: the others of the group must be absent too */
      for (int j = 0; j < law->nprm; j++) {
        char kj[96];
        snprintf(kj, sizeof kj, "material.%s", law->prm[j].name);
        if (law->prm[j].group == c->group && ds_params_has(p, kj))
          return DS_PARAMS_ERROR(ctx, p, kj, DS_ERR_INPUT,
                                 "given without material.%s (law %s: these constants are given together or not "
                                 "at all)", c->name, law->name);
      }
    }
    int fl = bound_flags(c);
    double def = 0.0;
    if (c->has_default) {
      fl |= DS_PARAM_DEFAULT;
      def = c->def;
    } else if (flags & DS_LAW_SAMPLE_DEFAULTS) {
      fl |= DS_PARAM_DEFAULT;
      def = c->sample;
    }
    DS_CALL(ctx, ds_params_get_double(ctx, p, key, def, c->lo, c->hi, fl, &prm[i]));
  }
  return check_conditions(ctx, law, prm, p, mu0);
}

static int key_listed(const char *key, const char *const *also)
{
  for (int i = 0; also && also[i]; i++) {
    size_t n = strlen(also[i]);
    if (n > 0 && also[i][n - 1] == '*' ? strncmp(key, also[i], n - 1) == 0 : strcmp(key, also[i]) == 0)
      return 1;
  }
  return 0;
}

/* origin of the effective entry of section.key, or NULL if absent */
static const char *effective_origin(const ds_params *p, const char *sec_, const char *key_)
{
  for (int i = 0; i < ds_params_count(p); i++) {
    const char *sec, *key, *val, *org;
    int eff;
    ds_params_entry(p, i, &sec, &key, &val, &org, &eff);
    if (eff && !strcmp(sec, sec_) && !strcmp(key, key_))
      return org;
  }
  return NULL;
}

int ds_law_check_foreign(ds_ctx *ctx, const ds_params *p, const char *lawname, const dsk_law *law,
                         const char *const *also, int warn_only)
{
  /* a law chosen by --set over a case file's law leaves the file's constants behind: those are
   * ignored with a warning, so a scene runs with another law from the command line */
  const char *lorg = effective_origin(p, "material", "law");
  const int law_by_set = lorg && !strcmp(lorg, "--set");
  for (int i = 0; i < ds_params_count(p); i++) {
    const char *sec, *key, *val, *org;
    int eff;
    ds_params_entry(p, i, &sec, &key, &val, &org, &eff);
    if (strcmp(sec, "material") || !eff || key_listed(key, also) || (law && ds_law_prm_index(law, key) >= 0))
      continue;
    char full[96];
    snprintf(full, sizeof full, "material.%s", key);
    if (!warn_only && !(law_by_set && strcmp(org, "--set")))
      return DS_PARAMS_ERROR(ctx, p, full, DS_ERR_INPUT, "not a constant of the law '%s'", lawname);
    ds_log(ctx, DS_LOG_WARN, "%s: [material] %s = %s is not a constant of the law '%s'; ignored", org, key, val,
           lawname);
  }
  return DS_OK;
}

int ds_law_check_known(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n)
{
  DS_CHECK(ctx, n >= 0 && n <= 1024, DS_ERR_INTERNAL, "ds_law_check_known: %d keys", n);
  ds_keyspec all[1024 + MAX_LAW_KEYS];
  char names[MAX_LAW_KEYS][96];
  memcpy(all, table, sizeof(ds_keyspec) * (size_t)n);
  int m = n;
  for (int l = 0; l < dsk_law_count; l++) {
    for (int j = 0; j < dsk_laws[l].nprm; j++) {
      char nm[96];
      snprintf(nm, sizeof nm, "material.%s", dsk_laws[l].prm[j].name);
      int dup = 0;
      for (int i = 0; i < m && !dup; i++)
        dup = strcmp(all[i].name, nm) == 0;
      if (dup)
        continue;
      DS_CHECK(ctx, m - n < MAX_LAW_KEYS, DS_ERR_INTERNAL, "more than %d law constants in the registry",
               MAX_LAW_KEYS);
      snprintf(names[m - n], sizeof names[0], "%s", nm);
      all[m] = (ds_keyspec){names[m - n], DS_KEY_DOUBLE, .help = dsk_laws[l].prm[j].help};
      m++;
    }
  }
  return ds_params_check_known(ctx, p, all, m);
}

void ds_law_describe_constant(const dsk_law *law, int i, char *buf, size_t n)
{
  const dsk_constant *c = &law->prm[i];
  char b[96], d[160];
  bounds_text(c, b, sizeof b);
  if (c->has_default && c->group > 0) {
    int w = snprintf(d, sizeof d, "default %.10g, set together with", c->def);
    for (int j = 0, first = 1; j < law->nprm && w > 0 && (size_t)w < sizeof d; j++)
      if (j != i && law->prm[j].group == c->group) {
        w += snprintf(d + w, sizeof d - (size_t)w, "%s material.%s", first ? "" : ",", law->prm[j].name);
        first = 0;
      }
  } else if (c->has_default) {
    snprintf(d, sizeof d, "default %.10g", c->def);
  } else {
    snprintf(d, sizeof d, "required");
  }
  snprintf(buf, n, "[%s] %s; %s; %s (e.g. %.6g)", c->unit, c->help, b, d, c->sample);
}
