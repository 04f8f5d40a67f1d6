/* runtime/app/timecase.c: the time part of a scene: the viscous branches ([viscous.*]), the time integration and
 * the load function lambda(t) ([time], solver.method = transient), and the function's values (docs/time.md).
 */
#include "app/case_impl.h"
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int load_branches(ds_case *c, const char **secs, int nb);

int ds_case_load_visco(ds_case *c)
{
  ds_ctx *ctx = c->ctx;
  ds_params *p = c->p;
  const char **secs = NULL;
  int nb = 0;
  DS_CALL(ctx, ds_params_sections(ctx, p, "viscous", &secs, &nb));
  int rc = load_branches(c, secs, nb);
  ds_free(ctx, secs);
  return rc;
}

/* the branches of the sections secs[nb] into c->visco */
static int load_branches(ds_case *c, const char **secs, int nb)
{
  ds_ctx *ctx = c->ctx;
  ds_params *p = c->p;
  memset(&c->visco, 0, sizeof c->visco);
  static const char *const schemes[] = {"euler", "trapezoidal", NULL};
  int scheme;
  DS_CALL(ctx, ds_params_get_choice(ctx, p, "time.internal", "trapezoidal", DS_PARAM_DEFAULT, schemes, &scheme));
  c->visco.scheme = scheme == 0 ? DS_VISCO_EULER : DS_VISCO_TRAPEZOID;
  if (nb == 0)
    return DS_OK;
  if (nb > DS_VISCO_MAXBRANCH) {
    char key[96];
    snprintf(key, sizeof key, "viscous.%.63s.law", secs[DS_VISCO_MAXBRANCH]);
    return DS_PARAMS_ERROR(ctx, p, key, DS_ERR_INPUT, "at most %d viscous branches", DS_VISCO_MAXBRANCH);
  }
  static const char *const laws[] = {"neohooke", "mooneyrivlin", NULL};
  for (int b = 0; b < nb; b++) {
    char key[128];
    int law;
    snprintf(key, sizeof key, "viscous.%.63s.law", secs[b]);
    DS_CALL(ctx, ds_params_get_choice(ctx, p, key, "neohooke", DS_PARAM_DEFAULT, laws, &law));
    ds_visco_branch *br = &c->visco.branch[b];
    br->law = laws[law];
    /* the law's constants by name (as material.<name>), then the relaxation time */
    const char *const names[2][3] = {{"mu", NULL, NULL}, {"mu1", "mu2", NULL}};
    br->nprm = 0;
    for (int i = 0; names[law][i]; i++) {
      snprintf(key, sizeof key, "viscous.%.63s.%s", secs[b], names[law][i]);
      DS_CALL(ctx, ds_params_get_double(ctx, p, key, 0, 0, INFINITY, strcmp(names[law][i], "mu2") ? DS_PARAM_LO_OPEN : 0,
                                        &br->prm[br->nprm++]));
    }
    /* a constant of the other law is a mistake */
    const char *const other[3] = {law == 0 ? "mu1" : "mu", law == 0 ? "mu2" : NULL, NULL};
    for (int i = 0; other[i]; i++) {
      snprintf(key, sizeof key, "viscous.%.63s.%s", secs[b], other[i]);
      if (ds_params_has(p, key))
        return DS_PARAMS_ERROR(ctx, p, key, DS_ERR_INPUT, "not a constant of the branch law '%s'", laws[law]);
    }
    snprintf(key, sizeof key, "viscous.%.63s.tau", secs[b]);
    DS_CALL(ctx, ds_params_get_double(ctx, p, key, 0, 0, INFINITY, DS_PARAM_LO_OPEN, &br->prm[br->nprm++]));
  }
  c->visco.nbranch = nb;
  return DS_OK;
}

/* ---- the load function ---------------------------------------------------------------------------- */

/* rows "t, lambda" (comma or white space; '#' and ';' comments) of the table file (relative to the scene file) */
static int read_table(ds_case *c, const char *key, const char *file)
{
  ds_ctx *ctx = c->ctx;
  char path[1024];
  const char *slash = strrchr(c->path, '/');
  if (file[0] == '/' || !slash)
    snprintf(path, sizeof path, "%s", file);
  else
    snprintf(path, sizeof path, "%.*s/%s", (int)(slash - c->path), c->path, file);
  FILE *f = fopen(path, "r");
  if (!f)
    return DS_PARAMS_ERROR(ctx, c->p, key, DS_ERR_INPUT, "cannot open the table '%s'", path);
  char line[512];
  int n = 0, cap = 0, ln = 0, rc = DS_OK;
  double *t = NULL, *v = NULL;
  while (fgets(line, sizeof line, f)) {
    ln++;
    char *s = line;
    while (isspace((unsigned char)*s))
      s++;
    if (!*s || *s == '#' || *s == ';')
      continue;
    char *e1, *e2;
    const double a = strtod(s, &e1);
    while (*e1 == ',' || isspace((unsigned char)*e1))
      e1++;
    const double b = strtod(e1, &e2);
    while (isspace((unsigned char)*e2))
      e2++;
    if (e1 == s || e2 == e1 || (*e2 && *e2 != '#' && *e2 != ';') || !isfinite(a) || !isfinite(b) ||
        (n > 0 && !(a > t[n - 1]))) {
      rc = DS_PARAMS_ERROR(ctx, c->p, key, DS_ERR_INPUT,
                           "%s:%d: expected two numbers 't, lambda' with t increasing from row to row", path, ln);
      break;
    }
    if (n == cap) {
      cap = cap ? 2 * cap : 64;
      double *tn = ds_realloc(ctx, t, (size_t)cap, sizeof(double)), *vn = tn ? ds_realloc(ctx, v, (size_t)cap, sizeof(double)) : NULL;
      if (tn)
        t = tn;
      if (vn)
        v = vn;
      if (!tn || !vn) {
        rc = ds_ctx_trace(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__);
        break;
      }
    }
    t[n] = a;
    v[n++] = b;
  }
  fclose(f);
  if (rc == DS_OK && n < 1)
    rc = DS_PARAMS_ERROR(ctx, c->p, key, DS_ERR_INPUT, "the table '%s' has no rows", path);
  if (rc) {
    ds_free(ctx, t);
    ds_free(ctx, v);
    return rc;
  }
  c->tfn.n = n;
  c->tfn.t = t;
  c->tfn.v = v;
  return DS_OK;
}

double ds_case_time_load(const void *user, double t, double *next_break)
{
  const ds_time_fn *f = &((const ds_case *)user)->tfn;
  *next_break = INFINITY;
  switch (f->kind) {
  case DS_TFN_RAMP:
    if (t < f->ramp)
      *next_break = f->ramp;
    return f->level * (t >= f->ramp ? 1.0 : t / f->ramp);
  case DS_TFN_SINE:
    return f->offset + f->amplitude * sin(2.0 * M_PI * f->frequency * t);
  case DS_TFN_TABLE: {
    int i = 0;
    while (i < f->n && f->t[i] <= t)
      i++;
    if (i < f->n)
      *next_break = f->t[i];
    if (i == 0)
      return f->v[0];
    if (i == f->n)
      return f->v[f->n - 1];
    const double s = (t - f->t[i - 1]) / (f->t[i] - f->t[i - 1]);
    return (1 - s) * f->v[i - 1] + s * f->v[i];
  }
  default:
    return f->level;
  }
}

int ds_case_load_time(ds_case *c)
{
  ds_ctx *ctx = c->ctx;
  ds_params *p = c->p;
  /* [time] keys without solver.method = transient are a mistake, not something to ignore */
  if (!c->transient) {
    for (int i = 0; i < ds_params_count(p); i++) {
      const char *sec, *key;
      int eff;
      ds_params_entry(p, i, &sec, &key, NULL, NULL, &eff);
      if (eff && !strcmp(sec, "time") && strcmp(key, "internal")) {
        char full[96];
        snprintf(full, sizeof full, "time.%s", key);
        return DS_PARAMS_ERROR(ctx, p, full, DS_ERR_INPUT, "needs solver.method = transient");
      }
    }
    return DS_OK;
  }
  ds_transient_opts *o = &c->tropt;
  ds_transient_opts_default(o);
  DS_CALL(ctx, ds_params_get_double(ctx, p, "time.end", 0, 0, INFINITY, DS_PARAM_LO_OPEN, &o->t_end));
  DS_CALL(ctx, ds_params_get_double(ctx, p, "time.dt", o->t_end / 100, 0, o->t_end, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN,
                                    &o->dt));
  DS_CALL(ctx, ds_params_get_double(ctx, p, "time.dt_min", 1e-9 * o->t_end, 0, INFINITY, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN,
                                    &o->dt_min));
  DS_CALL(ctx, ds_params_get_double(ctx, p, "time.dt_max", o->t_end, 0, INFINITY, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN,
                                    &o->dt_max));
  DS_CALL(ctx, ds_params_get_bool(ctx, p, "time.adapt", 1, DS_PARAM_DEFAULT, &o->adapt));
  DS_CALL(ctx, ds_params_get_double(ctx, p, "time.tol", 1e-4, 0, 1, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &o->tol));
  DS_CALL(ctx, ds_params_get_int(ctx, p, "time.max_steps", 100000, 1, 100000000, DS_PARAM_DEFAULT, &o->max_steps));
  DS_CALL(ctx, ds_params_get_bool(ctx, p, "time.inertia_check", 0, DS_PARAM_DEFAULT, &o->inertia_check));
  o->order = c->visco.scheme == DS_VISCO_EULER ? 1 : 2;
  /* the Newton settings of the path solver */
  o->rtol = c->sopt.rtol;
  o->atol = c->sopt.atol;
  o->xtol = c->sopt.xtol;
  o->xscale = c->sopt.xscale;
  o->maxit = c->sopt.maxit;
  o->max_cuts = c->sopt.max_cuts;
  o->target_its = c->sopt.target_its;
  o->verbose = c->sopt.verbose;
  /* inertia */
  DS_CALL(ctx, ds_params_get_bool(ctx, p, "time.inertia", 0, DS_PARAM_DEFAULT, &c->inertia));
  static const char *const integ[] = {"newmark", "galpha", NULL};
  int ig;
  DS_CALL(ctx, ds_params_get_choice(ctx, p, "time.integrator", "newmark", DS_PARAM_DEFAULT, integ, &ig));
  DS_CALL(ctx, ds_params_get_double(ctx, p, "time.rho_inf", 0.8, 0, 1, DS_PARAM_DEFAULT, &o->rho_inf));
  if (!c->inertia && (ds_params_has(p, "time.integrator") || ds_params_has(p, "time.rho_inf")))
    return DS_PARAMS_ERROR(ctx, p, ds_params_has(p, "time.integrator") ? "time.integrator" : "time.rho_inf",
                           DS_ERR_INPUT, "needs time.inertia = on");
  if (ig == 0 && ds_params_has(p, "time.rho_inf"))
    return DS_PARAMS_ERROR(ctx, p, "time.rho_inf", DS_ERR_INPUT, "needs time.integrator = galpha");
  o->integrator = !c->inertia ? DS_TIME_QUASISTATIC : ig == 0 ? DS_TIME_NEWMARK : DS_TIME_GALPHA;
  if (c->inertia) {
    if (c->solid)
      return DS_PARAMS_ERROR(ctx, p, "time.inertia", DS_ERR_INPUT, "model.solid = 3d has no mass yet (quasi-static "
                                                                    "time integration only)");
    double rho;
    DS_CALL(ctx, ds_params_get_double(ctx, p, "material.density", 0, 0, INFINITY, DS_PARAM_LO_OPEN, &rho));
    const double dfp = c->has_pre ? c->pre.lp1 * c->pre.lp2 : 1.0;
    DS_CALL(ctx, ds_model_set_mass(c->model, rho * c->t / dfp));
  }
  double ra;
  DS_CALL(ctx, ds_params_get_double(ctx, p, "time.refresh_angle", c->inertia ? 0.1 : 0.0, 0, 1,
                                    DS_PARAM_DEFAULT | DS_PARAM_HI_OPEN, &ra));
  if (c->model)
    DS_CALL(ctx, ds_model_set_refresh_angle(c->model, ra));
  /* the initial state: the static equilibrium at initial_level (frozen internal variables), or the current
   * state at rest */
  static const char *const inits[] = {"static", "rest", NULL};
  int init;
  DS_CALL(ctx, ds_params_get_choice(ctx, p, "time.initial", c->inertia ? "rest" : "static", DS_PARAM_DEFAULT, inits,
                                    &init));
  c->init_static = init == 0;
  /* the load function */
  static const char *const kinds[] = {"step", "ramp", "sine", "table", NULL};
  int kind;
  ds_time_fn *f = &c->tfn;
  DS_CALL(ctx, ds_params_get_choice(ctx, p, "time.load", "step", DS_PARAM_DEFAULT, kinds, &kind));
  f->kind = kind;
  const char *need[4][3] = {{NULL}, {"time.ramp", NULL}, {"time.frequency", NULL}, {"time.table", NULL}};
  const char *allowed[4][4] = {{"time.level", NULL},
                               {"time.level", "time.ramp", NULL},
                               {"time.frequency", "time.amplitude", "time.offset", NULL},
                               {"time.table", NULL}};
  const char *all[] = {"time.level", "time.ramp", "time.frequency", "time.amplitude", "time.offset", "time.table", NULL};
  for (int i = 0; all[i]; i++) {
    int ok = 0;
    for (int j = 0; allowed[kind][j]; j++)
      ok |= !strcmp(all[i], allowed[kind][j]);
    if (!ok && ds_params_has(p, all[i]))
      return DS_PARAMS_ERROR(ctx, p, all[i], DS_ERR_INPUT, "not a parameter of time.load = %s", kinds[kind]);
  }
  for (int i = 0; need[kind][i]; i++)
    if (!ds_params_has(p, need[kind][i]))
      return DS_PARAMS_ERROR(ctx, p, need[kind][i], DS_ERR_INPUT, "required by time.load = %s", kinds[kind]);
  DS_CALL(ctx, ds_params_get_double(ctx, p, "time.level", 1.0, -INFINITY, INFINITY, DS_PARAM_DEFAULT, &f->level));
  DS_CALL(ctx, ds_params_get_double(ctx, p, "time.ramp", 1.0, 0, INFINITY, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &f->ramp));
  DS_CALL(ctx, ds_params_get_double(ctx, p, "time.frequency", 1.0, 0, INFINITY, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN,
                                    &f->frequency));
  DS_CALL(ctx, ds_params_get_double(ctx, p, "time.amplitude", 1.0, -INFINITY, INFINITY, DS_PARAM_DEFAULT, &f->amplitude));
  DS_CALL(ctx, ds_params_get_double(ctx, p, "time.offset", 0.0, -INFINITY, INFINITY, DS_PARAM_DEFAULT, &f->offset));
  if (kind == DS_TFN_TABLE) {
    const char *file;
    DS_CALL(ctx, ds_params_get_string(ctx, p, "time.table", "", 0, &file));
    DS_CALL(ctx, read_table(c, "time.table", file));
  }
  double nb;
  const double l0 = ds_case_time_load(c, 0.0, &nb);
  DS_CALL(ctx, ds_params_get_double(ctx, p, "time.initial_level", l0, -INFINITY, INFINITY, DS_PARAM_DEFAULT,
                                    &c->init_level));
  if (!c->init_static && ds_params_has(p, "time.initial_level"))
    return DS_PARAMS_ERROR(ctx, p, "time.initial_level", DS_ERR_INPUT, "needs time.initial = static");
  if (!c->inertia && c->init_level != l0)
    return DS_PARAMS_ERROR(ctx, p, "time.initial_level", DS_ERR_INPUT,
                           "a quasi-static run starts in equilibrium with lambda(0) = %g", l0);
  return DS_OK;
}
