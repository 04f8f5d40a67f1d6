/* runtime/app/monitor_edge.c: monitor kinds "edge_mean" and "edge_max": the length-weighted mean and the
 * nodal maximum of a displacement component over an edge label (3D: the midsurface line). */
#include "app/case_impl.h"

static const ds_keyspec KEYS[] = {
    {"monitor.*.label", DS_KEY_STRING, .help = "edge label"},
    {"monitor.*.comp", DS_KEY_CHOICE, .help = "displacement component", .choices = &ds_case_disp_comps},
};

static int parse_edge(ds_case *c, ds_case_monitor *mn)
{
  char key[DS_CASE_KEY_MAX];
  const ds_named *comp;
  DS_CALL(c->ctx, ds_case_row_choice(c, KEYS, 2, ds_case_key(key, "monitor", mn->name, "comp"), &comp));
  mn->comp = ds_choice_value(comp);
  DS_CALL(c->ctx, ds_case_need_label(c, ds_case_key(key, "monitor", mn->name, "label"), DS_MESH_EDGES, &mn->label));
  return DS_OK;
}

static int eval_mean(ds_case *c, ds_case_monitor *mn, double *v)
{
  return ds_problem_edge_value(c->ctx, &c->prob, mn->label, mn->comp, v, NULL);
}

static int eval_max(ds_case *c, ds_case_monitor *mn, double *v)
{
  return ds_problem_edge_value(c->ctx, &c->prob, mn->label, mn->comp, NULL, v);
}

static const char *unit_m(const ds_case_monitor *mn)
{
  (void)mn;
  return "m";
}

const ds_monkind ds_monkind_edge_mean = {{"edge_mean", "mean of a displacement component over an edge label (m)"},
                                         KEYS, 2, parse_edge, eval_mean, unit_m, NULL};
const ds_monkind ds_monkind_edge_max = {{"edge_max", "nodal maximum of a displacement component over an edge label "
                                         "(m)"},
                                        KEYS, 2, parse_edge, eval_max, unit_m, NULL};
