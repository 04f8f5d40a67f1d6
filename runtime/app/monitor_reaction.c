/* runtime/app/monitor_reaction.c: monitor kind "reaction": the force and moment the supports exert on the
 * shell along an edge label (the blocking force of an actuator, the frame force of a membrane): the internal
 * forces of the elements at the label's nodes less the loads there (solve/problem.h reaction), the moment
 * about a point with the couples of the edge-rotation reactions. */
#include "app/case_impl.h"

enum { R_FX, R_FY, R_FZ, R_MX, R_MY, R_MZ };
static const ds_choice COMPS[] = {
    {{"fx", "force component x (N)"}, R_FX}, {{"fy", "force component y (N)"}, R_FY},
    {{"fz", "force component z (N)"}, R_FZ}, {{"mx", "moment component x about the point (N m)"}, R_MX},
    {{"my", "moment component y (N m)"}, R_MY}, {{"mz", "moment component z (N m)"}, R_MZ},
};
static const ds_registry COMP_R = DS_REGISTRY_ROWS("reaction component", COMPS);

static const ds_keyspec KEYS[] = {
    {"monitor.*.label", DS_KEY_STRING, .help = "the constrained edge label"},
    {"monitor.*.comp", DS_KEY_CHOICE, .help = "component of the reaction", .choices = &COMP_R},
    {"monitor.*.point", DS_KEY_DOUBLE_LIST, .help = "the point the moment is taken about", .unit = "m",
     .def_doc = "0, 0, 0 (the origin)", .nmin = 3, .nmax = 3},
};
#define NKEYS ((int)(sizeof KEYS / sizeof KEYS[0]))

static int parse_reaction(ds_case *c, ds_case_monitor *mn)
{
  char key[DS_CASE_KEY_MAX];
  const ds_named *comp;
  int n;
  if (c->solid)
    return DS_PARAMS_ERROR(c->ctx, c->p, ds_case_key(key, "monitor", mn->name, "type"), DS_ERR_INPUT,
                           "model.solid = 3d: the reaction monitor has no 3D counterpart yet");
  DS_CALL(c->ctx, ds_case_row_choice(c, KEYS, NKEYS, ds_case_key(key, "monitor", mn->name, "comp"), &comp));
  mn->comp = ds_choice_value(comp);
  DS_CALL(c->ctx, ds_case_need_label(c, ds_case_key(key, "monitor", mn->name, "label"), DS_MESH_EDGES, &mn->label));
  if (ds_params_has(c->p, ds_case_key(key, "monitor", mn->name, "point")))
    DS_CALL(c->ctx, ds_case_row_list(c, KEYS, NKEYS, key, mn->point, 3, &n));
  return DS_OK;
}

static int eval_reaction(ds_case *c, ds_case_monitor *mn, double *v)
{
  const ds_problem *p = &c->prob;
  double F[3], M[3];
  DS_CHECK(c->ctx, p->ops->reaction, DS_ERR_INPUT, "%s: no reactions", p->ops->name);
  DS_CALL(c->ctx, p->ops->reaction(p->data, mn->label, mn->point, F, M));
  *v = mn->comp < R_MX ? F[mn->comp - R_FX] : M[mn->comp - R_MX];
  return DS_OK;
}

static const char *unit_reaction(const ds_case_monitor *mn)
{
  return mn->comp < R_MX ? "N" : "N m";
}

const ds_monkind ds_monkind_reaction = {{"reaction", "the supports' force (N) or moment (N m) on an edge label"},
                                        KEYS, NKEYS, parse_reaction, eval_reaction, unit_reaction, NULL};
