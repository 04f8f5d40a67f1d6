/* runtime/app/monitor_charge.c: monitor kinds "charge" and "capacitance": the charge on the electrode of an
 * element region (all elements without a label), Q = -dL/dV of its elements' Lagrangian at fixed unknowns
 * (the total derivative at equilibrium), and its capacitance Q/V (where V = 0: -d2L/dV2 at fixed unknowns),
 * from the generated kernels' field derivatives (solve/problem.h charge). */
#include "app/case_impl.h"

static const ds_keyspec KEYS[] = {
    {"monitor.*.label", DS_KEY_STRING, .help = "the element region of the electrode", .def_doc = "all elements"},
};

static int parse_charge(ds_case *c, ds_case_monitor *mn)
{
  char key[DS_CASE_KEY_MAX];
  if (c->solid)
    return DS_PARAMS_ERROR(c->ctx, c->p, ds_case_key(key, "monitor", mn->name, "type"), DS_ERR_INPUT,
                           "model.solid = 3d: the charge monitors have no 3D counterpart yet");
  if (c->efield == DS_EFIELD_NONE)
    return DS_PARAMS_ERROR(c->ctx, c->p, ds_case_key(key, "monitor", mn->name, "type"), DS_ERR_INPUT,
                           "the scene has no electric field (no voltage applied, or model.efield = none)");
  mn->label = NULL;
  if (ds_params_has(c->p, ds_case_key(key, "monitor", mn->name, "label")))
    DS_CALL(c->ctx, ds_case_need_label(c, key, DS_MESH_ELEMENTS, &mn->label));
  return DS_OK;
}

static int eval_q(ds_case *c, ds_case_monitor *mn, double *Q, double *C)
{
  const ds_problem *p = &c->prob;
  DS_CHECK(c->ctx, p->ops->charge, DS_ERR_INPUT, "%s: no charges", p->ops->name);
  return p->ops->charge(p->data, mn->label, Q, C);
}

static int eval_charge(ds_case *c, ds_case_monitor *mn, double *v)
{
  double C;
  return eval_q(c, mn, v, &C);
}

static int eval_capacitance(ds_case *c, ds_case_monitor *mn, double *v)
{
  double Q;
  return eval_q(c, mn, &Q, v);
}

static const char *unit_charge(const ds_case_monitor *mn)
{
  (void)mn;
  return "C";
}

static const char *unit_capacitance(const ds_case_monitor *mn)
{
  (void)mn;
  return "F";
}

const ds_monkind ds_monkind_charge = {{"charge", "the charge on the electrode of an element region (C)"}, KEYS, 1,
                                      parse_charge, eval_charge, unit_charge, NULL};
const ds_monkind ds_monkind_capacitance = {{"capacitance", "the capacitance of an element region at the current "
                                            "deformation (F)"},
                                           KEYS, 1, parse_charge, eval_capacitance, unit_capacitance, NULL};
