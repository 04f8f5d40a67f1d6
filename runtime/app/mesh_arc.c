/* runtime/app/mesh_arc.c: mesh generator "arc": the cylindrical arc of radius R about the z axis between
 * x = -a and x = +a, z in [0, h] (mesh/mesh.h ds_mesh_arc_ex), normal away from the axis; edge labels
 * left (x = -a), right, bottom (z = 0), top. */
#include "app/case_impl.h"
#include "app/geometry.h"

static const ds_keyspec KEYS[] = {
    DS_KEY_GEOMETRY_R,
    DS_KEY_GEOMETRY_A,
    {"geometry.h", DS_KEY_DOUBLE, "height of the arc along z", .unit = "m", .def = "0.01", .range = "> 0"},
    {"mesh.nx", DS_KEY_INT, "cells along theta", .def = "8", .range = "[1, 100000]"},
    {"mesh.ny", DS_KEY_INT, "cells along z", .def = "4", .range = "[1, 100000]"},
    DS_KEY_MESH_PATTERN,
};
#define NKEYS ((int)(sizeof KEYS / sizeof KEYS[0]))

static int build_arc(ds_case *c, int k, ds_mesh **m)
{
  double R, a, h;
  int nx, ny;
  const ds_named *pat;
  DS_CALL(c->ctx, ds_case_row_double(c, KEYS, NKEYS, "geometry.R", &R));
  DS_CALL(c->ctx, ds_case_row_double(c, KEYS, NKEYS, "geometry.a", &a));
  DS_CALL(c->ctx, ds_case_row_double(c, KEYS, NKEYS, "geometry.h", &h));
  DS_CALL(c->ctx, ds_geometry_check_curved(c->ctx, c->p, c->t, R, a, "geometry.a"));
  DS_CALL(c->ctx, ds_case_row_int(c, KEYS, NKEYS, "mesh.nx", &nx));
  DS_CALL(c->ctx, ds_case_row_int(c, KEYS, NKEYS, "mesh.ny", &ny));
  DS_CALL(c->ctx, ds_case_row_choice(c, KEYS, NKEYS, "mesh.pattern", &pat));
  DS_CALL(c->ctx, ds_case_check_cells(c, "mesh.nx", (double)nx * ny * (ds_choice_value(pat) == DS_MESH_DIAG_CROSSED ? 4 : 2)));
  const int rc = ds_mesh_arc_ex(c->ctx, k, R, a, h, nx, ny, ds_choice_value(pat), m);
  return rc ? ds_case_reraise(c, "mesh.nx", rc) : DS_OK;
}

const ds_meshgen ds_meshgen_arc = {{"arc", "cylindrical arc about the z axis, (R sin Theta, R cos Theta, z), |Theta| <= "
                                    "asin(a/R), z in [0, h], normal away from the axis; labels left (x = -a), right, "
                                    "bottom (z = 0), top"},
                                   KEYS, NKEYS, build_arc};
