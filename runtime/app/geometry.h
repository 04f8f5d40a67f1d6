/* runtime/app/geometry.h: the geometric keys shared by several commands and generators (declared once
 * here) and their validity rules, the same for `deshell run` and `deshell reference`. */
#pragma once
#include "core/keys.h"
#include "mesh/mesh.h"

/* geometry.t, geometry.R, geometry.a: thickness, radius of a curved midsurface, half chord of an arc */
#define DS_KEY_GEOMETRY_T                                                                                      \
  {"geometry.t", DS_KEY_DOUBLE, "reference (stress-free) thickness of the shell", .unit = "m", .def = "1e-3", \
   .range = "> 0"}
#define DS_KEY_GEOMETRY_R                                                                                      \
  {"geometry.R", DS_KEY_DOUBLE, "radius of the midsurface (arc: of the cylinder, sphere: of the sphere); "      \
                                "geometry.t < 2 R", .unit = "m", .def = "0.02", .range = "> 0"}
#define DS_KEY_GEOMETRY_A                                                                                      \
  {"geometry.a", DS_KEY_DOUBLE, "half chord of the arc, Theta0 = asin(a/R); a <= R", .unit = "m", .def = "0.01", \
   .range = "> 0"}
/* mesh.pattern of the structured generators */
extern const ds_registry ds_mesh_patterns;
#define DS_KEY_MESH_PATTERN                                                                                    \
  {"mesh.pattern", DS_KEY_CHOICE, "how each cell is split into triangles", .def = "right",                   \
   .choices = &ds_mesh_patterns}

/* The range of t/R and h/t the model is verified for (tests/t201, t202, t518, t590; t513, t514); outside
 * it the run works but its accuracy is not checked. */
#define DS_GEOMETRY_TR_MIN 1e-4
#define DS_GEOMETRY_TR_MAX 0.1
#define DS_GEOMETRY_HT_MIN 0.1
#define DS_GEOMETRY_HT_MAX 2000.0

/* t < 2 R (the inner face at radius R - t/2 exists) and a <= R (a_key NULL: no half chord), raised at the
 * key whose value breaks the rule. */
int ds_geometry_check_curved(ds_ctx *ctx, const ds_params *p, double t, double R, double a, const char *a_key);
/* Warnings (log) when t/R (R > 0: the smallest radius of curvature) or h/t (h the longest element edge;
 * h <= 0: no mesh) are outside the verified range above. */
void ds_geometry_warn_range(ds_ctx *ctx, double t, double R, double h);
