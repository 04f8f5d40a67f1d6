/* runtime/app/monitors.c: the scene's monitors, each a history column by name: the [monitor.NAME] sections
 * (their kind, a row of the monitor registry, reads its own keys and evaluates the column at the current
 * state of the scene's problem, the shell model or the 3D counterpart), and one column V_NAME per
 * [voltage.NAME] region with the region's voltage at every step; the unit of each column.
 */
#include "app/case_impl.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

/* the voltage of region column r at load factor lambda of stage `stage` [V]: ramped by its stage, held
 * after it, 0 before */
double ds_case_region_voltage(const ds_case *c, int r, int stage, double lambda)
{
  const double V = c->vreg[r].V;
  if (!c->nstage)
    return lambda * V;
  for (int i = 0; i < stage; i++)
    if (c->stage_group[i] == STAGE_VOLTAGE)
      return V;
  return c->stage_group[stage] == STAGE_VOLTAGE ? lambda * V : 0.0;
}

/* the region-voltage columns: a monitor kind of their own, made by the parser (not a [monitor.*] kind) */
static int eval_voltage(ds_case *c, ds_case_monitor *mn, double *v)
{
  const ds_problem *p = &c->prob;
  *v = ds_case_region_voltage(c, mn->comp, c->cur_stage, p->ops->lambda(p->data));
  return DS_OK;
}

static const char *unit_voltage(const ds_case_monitor *mn)
{
  (void)mn;
  return "V";
}

static const ds_monkind REGION_VOLTAGE = {{"voltage", "the voltage of a [voltage.*] region (V)"}, NULL, 0, NULL,
                                          eval_voltage, unit_voltage, NULL};

/* A column name: at most DS_CASE_MONITOR_NAME_MAX characters, unique. */
static int check_name(ds_case *c, const char *name, const char *key)
{
  if (strlen(name) > DS_CASE_MONITOR_NAME_MAX)
    return DS_PARAMS_ERROR(c->ctx, c->p, key, DS_ERR_INPUT,
                           "the monitor name '%.40s...' has %zu characters: a history column name has at most %d",
                           name, strlen(name), DS_CASE_MONITOR_NAME_MAX);
  for (int i = 0; i < c->nmon; i++)
    if (!strcmp(c->mon[i].name, name))
      return DS_PARAMS_ERROR(c->ctx, c->p, key, DS_ERR_INPUT, "the history already has a column '%s'", name);
  return DS_OK;
}

int ds_case_load_monitors(ds_case *c)
{
  ds_ctx *ctx = c->ctx;
  const char **secs = NULL;
  int n = 0, rc = DS_OK;
  DS_CALL(ctx, ds_params_sections(ctx, c->p, "monitor", &secs, &n));
  int nv = 0;
  for (int r = 0; r < c->nvreg; r++)
    nv += c->vreg[r].name != NULL;
  if (n > DS_CASE_MAX_MONITORS) {
    char key[DS_CASE_KEY_MAX];
    rc = DS_PARAMS_ERROR(ctx, c->p, ds_case_key(key, "monitor", secs[DS_CASE_MAX_MONITORS], "type"), DS_ERR_INPUT,
                         "more than %d [monitor.*] sections: a history has at most %d monitor columns",
                         DS_CASE_MAX_MONITORS, DS_CASE_MAX_MONITORS);
    ds_free(ctx, secs);
    return rc;
  }
  c->mon = ds_calloc(ctx, (size_t)(n + nv + 1), sizeof *c->mon);
  if (!c->mon) {
    ds_free(ctx, secs);
    return ds_ctx_trace(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__);
  }
  for (int b = 0; b < n && rc == DS_OK; b++) {
    char key[DS_CASE_KEY_MAX];
    const ds_named *row;
    ds_case_monitor *mn = &c->mon[c->nmon];
    mn->name = secs[b];
    mn->node = -1;
    rc = check_name(c, secs[b], ds_case_key(key, "monitor", secs[b], "type"));
    if (rc == DS_OK)
      rc = ds_case_choice(c, key, &row);
    if (rc == DS_OK) {
      mn->kind = (const ds_monkind *)row;
      c->nmon++; /* from here on its data is the case's to free */
      rc = mn->kind->parse(c, mn);
    }
    if (rc == DS_OK)
      rc = ds_case_double(c, ds_case_key(key, "monitor", secs[b], "scale"), &mn->scale);
    if (rc == DS_OK)
      rc = ds_case_double(c, ds_case_key(key, "monitor", secs[b], "offset"), &mn->offset);
  }
  ds_free(ctx, secs);
  DS_CALL(ctx, rc);
  /* V_<region> columns */
  for (int r = 0; r < c->nvreg; r++) {
    if (!c->vreg[r].name)
      continue;
    char col[DS_CASE_KEY_MAX], key[DS_CASE_KEY_MAX];
    snprintf(col, sizeof col, "V_%s", c->vreg[r].name);
    DS_CALL(ctx, check_name(c, col, ds_case_key(key, "voltage", c->vreg[r].name, "V")));
    ds_case_monitor *mn = &c->mon[c->nmon++];
    /* the name lives in the monitor's data */
    mn->data = ds_strdup(ctx, col);
    DS_CHECK_ALLOC(ctx, mn->data);
    mn->name = mn->data;
    mn->kind = &REGION_VOLTAGE;
    mn->label = c->vreg[r].reg;
    mn->comp = r;
    mn->node = -1;
    mn->scale = 1.0;
  }
  return DS_OK;
}

void ds_case_free_monitors(ds_case *c)
{
  for (int i = 0; i < c->nmon; i++) {
    ds_case_monitor *mn = &c->mon[i];
    if (mn->kind && mn->kind->destroy)
      mn->kind->destroy(c, mn);
    else
      ds_free(c->ctx, mn->data);
    mn->data = NULL;
  }
  ds_free(c->ctx, c->mon);
  c->mon = NULL;
  c->nmon = 0;
}

int ds_case_eval_monitors(ds_case *c, double *v)
{
  for (int i = 0; i < c->nmon; i++) {
    ds_case_monitor *mn = &c->mon[i];
    DS_CALL(c->ctx, mn->kind->eval(c, mn, &v[i]));
    v[i] = mn->offset + mn->scale * v[i];
  }
  return DS_OK;
}

void ds_case_monitor_units(const ds_case *c, char (*buf)[48], const char **units)
{
  for (int i = 0; i < c->nmon; i++) {
    const ds_case_monitor *mn = &c->mon[i];
    const char *u = mn->kind->unit(mn);
    if (mn->scale == 1.0)
      units[i] = u;
    else if (mn->scale == 0.0 || !isfinite(mn->scale))
      units[i] = NULL;
    else {
      if (!strcmp(u, "1"))
        snprintf(buf[i], 48, "%.9g", 1.0 / mn->scale);
      else
        snprintf(buf[i], 48, "%.9g %s", 1.0 / mn->scale, u);
      units[i] = buf[i];
    }
  }
}
