/* runtime/app/monitor_point.c: monitor kind "point": a displacement component or the thickness stretch at
 * the mesh node nearest to a point (3D: the midsurface node). */
#include "app/case_impl.h"

static const ds_keyspec KEYS[] = {
    {"monitor.*.point", DS_KEY_DOUBLE_LIST, .help = "reference point; the monitor reads the mesh node nearest to it",
     .unit = "m", .nmin = 3, .nmax = 3},
    {"monitor.*.comp", DS_KEY_CHOICE, .help = "what is read", .choices = &ds_case_comps},
    {"monitor.*.label", DS_KEY_STRING, .help = "the edge label the point's node belongs to (tells the sides of a slit apart)",
     .def_doc = "none"},
};
#define NKEYS ((int)(sizeof KEYS / sizeof KEYS[0]))

static int parse_point(ds_case *c, ds_case_monitor *mn)
{
  char key[DS_CASE_KEY_MAX], lkey[DS_CASE_KEY_MAX];
  const ds_named *comp;
  int n;
  DS_CALL(c->ctx, ds_case_row_choice(c, KEYS, NKEYS, ds_case_key(key, "monitor", mn->name, "comp"), &comp));
  mn->comp = ds_choice_value(comp);
  DS_CALL(c->ctx, ds_case_row_list(c, KEYS, NKEYS, ds_case_key(key, "monitor", mn->name, "point"), mn->point, 3, &n));
  DS_CALL(c->ctx, ds_case_point_node(c, key, ds_case_key(lkey, "monitor", mn->name, "label"), mn->point, &mn->node));
  return DS_OK;
}

static int eval_point(ds_case *c, ds_case_monitor *mn, double *v)
{
  return ds_problem_node_value(c->ctx, &c->prob, mn->node, mn->comp, v);
}

static const char *unit_point(const ds_case_monitor *mn)
{
  return mn->comp == DS_MONITOR_LAM ? "1" : "m";
}

const ds_monkind ds_monkind_point = {{"point", "a displacement component (m) or the thickness stretch (1) at a node"},
                                     KEYS, NKEYS, parse_point, eval_point, unit_point, NULL};
