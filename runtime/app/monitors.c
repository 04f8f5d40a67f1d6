/* runtime/app/monitors.c: the scene's monitors ([monitor.NAME]: a displacement component or the
 * thickness stretch at a point, or its mean or maximum over an edge label): parsing and evaluation at
 * the current state of the scene's problem (the shell model or the 3D counterpart), and the unit of
 * each. Each is a history column by name.
 */
#include "app/case_impl.h"
#include <math.h>
#include <stdio.h>

int ds_case_load_monitors(ds_case *c)
{
  ds_ctx *ctx = c->ctx;
  ds_params *p = c->p;
  char secs[MAXSEC][64];
  c->nmon = ds_case_sections(p, "monitor", secs, MAXMON);
  for (int b = 0; b < c->nmon; b++) {
    char key[160];
    static const char *const types[] = {"point", "edge_mean", "edge_max", NULL};
    static const char *const comps[] = {"ux", "uy", "uz", "ur", "urho", "lam", NULL};
    monitor *mn = &c->mon[b];
    snprintf(mn->name, sizeof mn->name, "%.63s", secs[b]);
    snprintf(key, sizeof key, "monitor.%.63s.type", secs[b]);
    DS_CALL(ctx, ds_params_get_choice(ctx, p, key, NULL, 0, types, &mn->type));
    snprintf(key, sizeof key, "monitor.%.63s.comp", secs[b]);
    DS_CALL(ctx, ds_params_get_choice(ctx, p, key, NULL, 0, comps, &mn->comp));
    if (mn->type == 0) {
      snprintf(key, sizeof key, "monitor.%.63s.point", secs[b]);
      DS_CALL(ctx, ds_case_get3(c, key, mn->point));
      DS_CALL(ctx, ds_case_check_point(c, key, mn->point));
    } else {
      if (mn->comp == 5)
        return DS_PARAMS_ERROR(ctx, p, key, DS_ERR_INPUT, "comp lam is available for point monitors only");
      snprintf(key, sizeof key, "monitor.%.63s.label", secs[b]);
      DS_CALL(ctx, ds_case_need_label(c, key, DS_MESH_EDGES, &mn->label));
    }
    snprintf(key, sizeof key, "monitor.%.63s.scale", secs[b]);
    DS_CALL(ctx, ds_params_get_double(ctx, p, key, 1.0, -INFINITY, INFINITY, DS_PARAM_DEFAULT, &mn->scale));
    snprintf(key, sizeof key, "monitor.%.63s.offset", secs[b]);
    DS_CALL(ctx, ds_params_get_double(ctx, p, key, 0.0, -INFINITY, INFINITY, DS_PARAM_DEFAULT, &mn->offset));
  }
  return DS_OK;
}

int ds_case_eval_monitors(ds_case *c, double *v)
{
  for (int i = 0; i < c->nmon; i++) {
    monitor *mn = &c->mon[i];
    if (mn->type == 0)
      DS_CALL(c->ctx, ds_problem_point_value(c->ctx, &c->prob, mn->point, mn->comp, &v[i]));
    else
      DS_CALL(c->ctx, ds_problem_edge_value(c->ctx, &c->prob, mn->label, mn->comp, mn->type == 1 ? &v[i] : NULL,
                                            mn->type == 2 ? &v[i] : NULL));
    v[i] = mn->offset + mn->scale * v[i];
  }
  return DS_OK;
}

void ds_case_monitor_units(const ds_case *c, char (*buf)[32], const char **units)
{
  for (int i = 0; i < c->nmon; i++) {
    const monitor *mn = &c->mon[i];
    const int lam = mn->comp == 5; /* the thickness stretch; the other components are displacements */
    if (mn->scale == 1.0)
      units[i] = lam ? "1" : "m";
    else if (mn->scale == 0.0 || !isfinite(mn->scale))
      units[i] = NULL;
    else {
      snprintf(buf[i], 32, lam ? "%.9g" : "%.9g m", 1.0 / mn->scale);
      units[i] = buf[i];
    }
  }
}
