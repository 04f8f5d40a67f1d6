/* runtime/app/mesh_sphere.c: mesh generator "sphere": a quarter, half or the whole of the hemisphere z >= 0
 * of radius R about the origin (mesh/mesh.h ds_mesh_sphere), outward normal; labels symx (x = 0), symy
 * (y = 0), base (z = 0) as the part has them. */
#include "app/case_impl.h"
#include "app/geometry.h"

static const ds_choice PARTS[] = {
    {{"quarter", "x >= 0, y >= 0: labels symx, symy, base"}, DS_MESH_SPHERE_QUARTER},
    {{"half", "y >= 0: labels symy, base"}, DS_MESH_SPHERE_HALF},
    {{"full", "the whole hemisphere: label base"}, DS_MESH_SPHERE_FULL},
};
static const ds_registry PART_R = DS_REGISTRY_ROWS("hemisphere part", PARTS);

static const ds_keyspec KEYS[] = {
    DS_KEY_GEOMETRY_R,
    {"mesh.n", DS_KEY_INT, "element edges along a quarter of the base circle", .def = "4", .range = "[1, 10000]"},
    {"mesh.part", DS_KEY_CHOICE, "part of the hemisphere", .def = "quarter", .choices = &PART_R},
};
#define NKEYS ((int)(sizeof KEYS / sizeof KEYS[0]))

static int build_sphere(ds_case *c, int k, ds_mesh **m)
{
  double R;
  int n;
  const ds_named *part;
  DS_CALL(c->ctx, ds_case_row_double(c, KEYS, NKEYS, "geometry.R", &R));
  DS_CALL(c->ctx, ds_geometry_check_curved(c->ctx, c->p, c->t, R, 0.0, NULL));
  DS_CALL(c->ctx, ds_case_row_int(c, KEYS, NKEYS, "mesh.n", &n));
  DS_CALL(c->ctx, ds_case_row_choice(c, KEYS, NKEYS, "mesh.part", &part));
  DS_CALL(c->ctx, ds_case_check_cells(c, "mesh.n", (double)n * n * ds_choice_value(part)));
  const int rc = ds_mesh_sphere(c->ctx, k, R, ds_choice_value(part), n, m);
  return rc ? ds_case_reraise(c, "mesh.n", rc) : DS_OK;
}

const ds_meshgen ds_meshgen_sphere = {{"sphere", "part of the hemisphere z >= 0 of radius R about the origin, pole "
                                       "(0, 0, R), outward normal"},
                                      KEYS, NKEYS, build_sphere};
