/* runtime/app/bc_kinds.c: the boundary-condition kinds of a scene (bc.NAME.type = KIND): clamped, simple,
 * symmetry, fix, free; each fills a ds_bc (shell/model.h) from its section's keys, which the shell model
 * and the 3D counterpart apply. The section's edge label or point is read by the parser (case.c).
 *
 * How to write another kind: its keys (a ds_keyspec table), a parse function that fills the ds_bc from
 * them, and a ds_bckind row listed in app/registries.c; a kind whose constraint the models do not know
 * yet also needs its enum ds_bc_type in the models (shell/model.c, solid/solid.c).
 */
#include "app/case_impl.h"
#include <string.h>

/* kinds without keys of their own: the type says it all */
static int parse_nothing(ds_case *c, const char *sec, ds_bc *bc)
{
  (void)c;
  (void)sec;
  (void)bc;
  return DS_OK;
}

static const ds_choice AXES[] = {
    {{"x", "the plane x = const"}, 0},
    {{"y", "the plane y = const"}, 1},
    {{"z", "the plane z = const"}, 2},
};
static const ds_registry AXIS_R = DS_REGISTRY_ROWS("axis", AXES);
static const ds_keyspec SYMMETRY_KEYS[] = {
    {"bc.*.axis", DS_KEY_CHOICE, .help = "normal of the symmetry plane", .choices = &AXIS_R},
};

static int parse_symmetry(ds_case *c, const char *sec, ds_bc *bc)
{
  char key[DS_CASE_KEY_MAX];
  const ds_named *axis;
  DS_CALL(c->ctx, ds_case_row_choice(c, SYMMETRY_KEYS, 1, ds_case_key(key, "bc", sec, "axis"), &axis));
  bc->mask = ds_choice_value(axis);
  return DS_OK;
}

static const ds_choice ALPHAS[] = {
    {{"free", "the edge rotation is free"}, 0},
    {{"fixed", "the edge rotation is held (alpha = 0)"}, 1},
};
static const ds_registry ALPHA_R = DS_REGISTRY_ROWS("edge rotation", ALPHAS);
static const ds_keyspec FIX_KEYS[] = {
    {"bc.*.ux", DS_KEY_DOUBLE, .help = "prescribed u_x per unit load factor (not given: u_x free)", .unit = "m"},
    {"bc.*.uy", DS_KEY_DOUBLE, .help = "prescribed u_y per unit load factor", .unit = "m"},
    {"bc.*.uz", DS_KEY_DOUBLE, .help = "prescribed u_z per unit load factor", .unit = "m"},
    {"bc.*.alpha", DS_KEY_CHOICE, .help = "the edge rotation", .def = "free", .choices = &ALPHA_R},
};
#define NFIX ((int)(sizeof FIX_KEYS / sizeof FIX_KEYS[0]))

static int parse_fix(ds_case *c, const char *sec, ds_bc *bc)
{
  static const char *const comp[3] = {"ux", "uy", "uz"};
  char key[DS_CASE_KEY_MAX];
  for (int i = 0; i < 3; i++)
    if (ds_params_has(c->p, ds_case_key(key, "bc", sec, comp[i]))) {
      bc->mask |= 1 << i;
      DS_CALL(c->ctx, ds_case_row_double(c, FIX_KEYS, NFIX, key, &bc->value[i]));
    }
  const ds_named *alpha;
  DS_CALL(c->ctx, ds_case_row_choice(c, FIX_KEYS, NFIX, ds_case_key(key, "bc", sec, "alpha"), &alpha));
  bc->fix_alpha = ds_choice_value(alpha);
  if (!bc->mask && !bc->fix_alpha)
    return DS_PARAMS_ERROR(c->ctx, c->p, key, DS_ERR_INPUT,
                           "bc '%s' of type fix constrains nothing (give ux, uy or uz)", sec);
  return DS_OK;
}


const ds_bckind ds_bckind_clamped = {{"clamped", "u = 0, edge rotation 0, normal held (3D: the whole side face)"},
                                     NULL, 0, DS_BC_CLAMPED, parse_nothing};
const ds_bckind ds_bckind_simple = {{"simple", "u = 0 on the midsurface edge, edge rotation free"}, NULL, 0,
                                    DS_BC_SIMPLE, parse_nothing};
const ds_bckind ds_bckind_symmetry = {{"symmetry", "u . e_axis = 0, edge rotation 0 (3D: the whole side face)"},
                                      SYMMETRY_KEYS, 1, DS_BC_SYMMETRY, parse_symmetry};
const ds_bckind ds_bckind_fix = {{"fix", "prescribed components of u (each per unit load factor), rotation free or "
                                  "fixed"},
                                 FIX_KEYS, NFIX, DS_BC_FIX, parse_fix};
const ds_bckind ds_bckind_free = {{"free", "nothing (documents a free edge; conflicts with any other condition "
                                   "there)"},
                                  NULL, 0, DS_BC_FREE, parse_nothing};
