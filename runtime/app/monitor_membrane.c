/* runtime/app/monitor_membrane.c: monitor kind "membrane": a component of the true membrane resultant (force
 * per unit deformed length, through the thickness) at the mesh node nearest to a point, the mean of the
 * elements around it; from the thickness density's derivative with respect to the membrane strain (the
 * generated kernel's), pushed forward to the deformed midsurface (solve/problem.h membrane). */
#include "app/case_impl.h"

static const ds_choice COMPS[] = {
    {{"nxx", "N_xx"}, 0}, {{"nyy", "N_yy"}, 4}, {{"nzz", "N_zz"}, 8},
    {{"nxy", "N_xy"}, 1}, {{"nxz", "N_xz"}, 2}, {{"nyz", "N_yz"}, 5},
};
static const ds_registry COMP_R = DS_REGISTRY_ROWS("membrane resultant component", COMPS);

static const ds_keyspec KEYS[] = {
    {"monitor.*.point", DS_KEY_DOUBLE_LIST, .help = "reference point; the mean of the elements around its nearest "
                                                   "mesh node", .unit = "m", .nmin = 3, .nmax = 3},
    {"monitor.*.comp", DS_KEY_CHOICE, .help = "component of the membrane resultant in the global frame",
     .choices = &COMP_R},
    {"monitor.*.label", DS_KEY_STRING, .help = "the edge label the point's node belongs to (tells the sides of a slit "
                                               "apart)", .def_doc = "none"},
};
#define NKEYS ((int)(sizeof KEYS / sizeof KEYS[0]))

static int parse_membrane(ds_case *c, ds_case_monitor *mn)
{
  char key[DS_CASE_KEY_MAX], lkey[DS_CASE_KEY_MAX];
  const ds_named *comp;
  int n;
  if (c->solid)
    return DS_PARAMS_ERROR(c->ctx, c->p, ds_case_key(key, "monitor", mn->name, "type"), DS_ERR_INPUT,
                           "model.solid = 3d: the membrane monitor has no 3D counterpart yet");
  DS_CALL(c->ctx, ds_case_row_choice(c, KEYS, NKEYS, ds_case_key(key, "monitor", mn->name, "comp"), &comp));
  mn->comp = ds_choice_value(comp);
  DS_CALL(c->ctx, ds_case_row_list(c, KEYS, NKEYS, ds_case_key(key, "monitor", mn->name, "point"), mn->point, 3, &n));
  DS_CALL(c->ctx, ds_case_point_node(c, key, ds_case_key(lkey, "monitor", mn->name, "label"), mn->point, &mn->node));
  return DS_OK;
}

static int eval_membrane(ds_case *c, ds_case_monitor *mn, double *v)
{
  const ds_problem *p = &c->prob;
  double N[9];
  DS_CHECK(c->ctx, p->ops->membrane, DS_ERR_INPUT, "%s: no membrane resultants", p->ops->name);
  DS_CALL(c->ctx, p->ops->membrane(p->data, mn->node, N));
  *v = N[mn->comp];
  return DS_OK;
}

static const char *unit_membrane(const ds_case_monitor *mn)
{
  (void)mn;
  return "N/m";
}

const ds_monkind ds_monkind_membrane = {{"membrane", "a component of the membrane resultant at a node (N/m)"}, KEYS,
                                        NKEYS, parse_membrane, eval_membrane, unit_membrane, NULL};
