/* runtime/app/mesh_rectangle.c: mesh generator "rectangle": the flat rectangle [x0, x0 + lx] x [y0, y0 + ly]
 * in z = 0 (mesh/mesh.h ds_mesh_rectangle_ex), edge labels left, right, bottom, top.
 *
 * How to write another generator: a file like this one with its keys (a ds_keyspec table; keys it shares
 * with other generators come from app/geometry.h), a build function that reads them through
 * ds_case_row_* and makes the mesh (keeping its exact surface, ds_manifold, if it has one), and a
 * ds_meshgen row; then one line in the list of app/registries.c. docs/developing.md has the example.
 */
#include "app/case_impl.h"
#include "app/geometry.h"

static const ds_keyspec KEYS[] = {
    {"geometry.lx", DS_KEY_DOUBLE, "rectangle length along x", .unit = "m", .def = "1", .range = "> 0"},
    {"geometry.ly", DS_KEY_DOUBLE, "rectangle width along y", .unit = "m", .def = "1", .range = "> 0"},
    {"geometry.x0", DS_KEY_DOUBLE, "rectangle origin x", .unit = "m", .def = "0"},
    {"geometry.y0", DS_KEY_DOUBLE, "rectangle origin y", .unit = "m", .def = "0"},
    {"mesh.nx", DS_KEY_INT, "cells along x", .def = "4", .range = "[1, 100000]"},
    {"mesh.ny", DS_KEY_INT, "cells along y", .def = "4", .range = "[1, 100000]"},
    DS_KEY_MESH_PATTERN,
};
#define NKEYS ((int)(sizeof KEYS / sizeof KEYS[0]))

static int build_rectangle(ds_case *c, int k, ds_mesh **m)
{
  double lx, ly, x0, y0;
  int nx, ny;
  const ds_named *pat;
  DS_CALL(c->ctx, ds_case_row_double(c, KEYS, NKEYS, "geometry.lx", &lx));
  DS_CALL(c->ctx, ds_case_row_double(c, KEYS, NKEYS, "geometry.ly", &ly));
  DS_CALL(c->ctx, ds_case_row_double(c, KEYS, NKEYS, "geometry.x0", &x0));
  DS_CALL(c->ctx, ds_case_row_double(c, KEYS, NKEYS, "geometry.y0", &y0));
  DS_CALL(c->ctx, ds_case_row_int(c, KEYS, NKEYS, "mesh.nx", &nx));
  DS_CALL(c->ctx, ds_case_row_int(c, KEYS, NKEYS, "mesh.ny", &ny));
  DS_CALL(c->ctx, ds_case_row_choice(c, KEYS, NKEYS, "mesh.pattern", &pat));
  DS_CALL(c->ctx, ds_case_check_cells(c, "mesh.nx", (double)nx * ny * (ds_choice_value(pat) == DS_MESH_DIAG_CROSSED ? 4 : 2)));
  const int rc = ds_mesh_rectangle_ex(c->ctx, k, x0, x0 + lx, y0, y0 + ly, nx, ny, ds_choice_value(pat), m);
  return rc ? ds_case_reraise(c, "mesh.nx", rc) : DS_OK;
}

const ds_meshgen ds_meshgen_rectangle = {{"rectangle", "flat rectangle in z = 0, normal +z; labels left (x = x0), "
                                          "right, bottom (y = y0), top"},
                                         KEYS, NKEYS, build_rectangle};
