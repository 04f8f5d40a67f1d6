/* runtime/app/load_kinds.c: the load kinds of a scene (force.NAME.type = KIND): point, edge, moment,
 * surface; each fills a ds_load (shell/model.h) from its section's keys. Every load is per unit load
 * factor (it ramps with lambda, or with its stage).
 *
 * How to write another kind: its keys, a parse function that fills the ds_load, a ds_loadkind row listed
 * in app/registries.c (and, for a new ds_load_type, its assembly in the models).
 */
#include "app/case_impl.h"
#include <math.h>

static const ds_keyspec POINT_KEYS[] = {
    {"force.*.point", DS_KEY_DOUBLE_LIST, .help = "where: it acts at the mesh node nearest to the point", .unit = "m",
     .nmin = 3, .nmax = 3},
    {"force.*.value", DS_KEY_DOUBLE_LIST, .help = "force fx, fy, fz", .unit = "N", .nmin = 3, .nmax = 3},
    {"force.*.label", DS_KEY_STRING, .help = "the edge label the point's node belongs to (tells the sides of a slit apart)",
     .def_doc = "none"},
};
#define NPOINT ((int)(sizeof POINT_KEYS / sizeof POINT_KEYS[0]))

static int parse_point(ds_case *c, const char *sec, ds_load *ld)
{
  char key[DS_CASE_KEY_MAX], lkey[DS_CASE_KEY_MAX];
  int n;
  ld->type = DS_LOAD_POINT;
  DS_CALL(c->ctx, ds_case_row_list(c, POINT_KEYS, NPOINT, ds_case_key(key, "force", sec, "value"), ld->vec, 3, &n));
  DS_CALL(c->ctx, ds_case_row_list(c, POINT_KEYS, NPOINT, ds_case_key(key, "force", sec, "point"), ld->point, 3, &n));
  DS_CALL(c->ctx, ds_case_point_node(c, key, ds_case_key(lkey, "force", sec, "label"), ld->point, &ld->node));
  return DS_OK;
}

static const ds_keyspec EDGE_KEYS[] = {
    {"force.*.label", DS_KEY_STRING, .help = "edge label the load acts on"},
    {"force.*.value", DS_KEY_DOUBLE_LIST, .help = "line force fx, fy, fz per unit reference length", .unit = "N/m", .nmin = 3,
     .nmax = 3},
};

static int parse_edge(ds_case *c, const char *sec, ds_load *ld)
{
  char key[DS_CASE_KEY_MAX];
  int n;
  ld->type = DS_LOAD_EDGE_FORCE;
  DS_CALL(c->ctx, ds_case_row_list(c, EDGE_KEYS, 2, ds_case_key(key, "force", sec, "value"), ld->vec, 3, &n));
  DS_CALL(c->ctx, ds_case_need_label(c, ds_case_key(key, "force", sec, "label"), DS_MESH_EDGES, &ld->label));
  return DS_OK;
}

static const ds_keyspec MOMENT_KEYS[] = {
    {"force.*.label", DS_KEY_STRING, .help = "edge label the load acts on"},
    {"force.*.value", DS_KEY_DOUBLE_LIST, .help = "edge moment per unit reference length, about the edge (positive: "
                                          "rotating the co-normal towards the normal)", .unit = "N", .nmin = 1,
     .nmax = 1},
};

static int parse_moment(ds_case *c, const char *sec, ds_load *ld)
{
  char key[DS_CASE_KEY_MAX];
  int n;
  ld->type = DS_LOAD_EDGE_MOMENT;
  DS_CALL(c->ctx, ds_case_row_list(c, MOMENT_KEYS, 2, ds_case_key(key, "force", sec, "value"), &ld->value, 1, &n));
  DS_CALL(c->ctx, ds_case_need_label(c, ds_case_key(key, "force", sec, "label"), DS_MESH_EDGES, &ld->label));
  return DS_OK;
}

static const ds_keyspec SURFACE_KEYS[] = {
    {"force.*.value", DS_KEY_DOUBLE_LIST, .help = "dead load fx, fy, fz per unit reference area, on all elements",
     .unit = "N/m^2", .nmin = 3, .nmax = 3},
};

static int parse_surface(ds_case *c, const char *sec, ds_load *ld)
{
  char key[DS_CASE_KEY_MAX];
  int n;
  ld->type = DS_LOAD_SURFACE;
  DS_CALL(c->ctx, ds_case_row_list(c, SURFACE_KEYS, 1, ds_case_key(key, "force", sec, "value"), ld->vec, 3, &n));
  return DS_OK;
}

const ds_loadkind ds_loadkind_point = {{"point", "a force at a node"}, POINT_KEYS, NPOINT, parse_point};
const ds_loadkind ds_loadkind_edge = {{"edge", "a line force on an edge label"}, EDGE_KEYS, 2, parse_edge};
const ds_loadkind ds_loadkind_moment = {{"moment", "an edge moment on an edge label"}, MOMENT_KEYS, 2, parse_moment};
const ds_loadkind ds_loadkind_surface = {{"surface", "a surface load on all elements"}, SURFACE_KEYS, 1,
                                         parse_surface};
