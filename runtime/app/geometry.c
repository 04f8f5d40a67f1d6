/* runtime/app/geometry.c: validity rules of the geometric keys (app/geometry.h), shared by the scene
 * generators and the references. */
#include "app/geometry.h"

#include <math.h>

static const ds_choice PATTERNS[] = {
    {{"right", "one diagonal SW-NE ('/')"}, DS_MESH_DIAG_RIGHT},
    {{"left", "one diagonal SE-NW ('\\')"}, DS_MESH_DIAG_LEFT},
    {{"alternate", "'/' and '\\' alternating (union jack)"}, DS_MESH_DIAG_ALTERNATE},
    {{"crossed", "both diagonals, 4 triangles per cell"}, DS_MESH_DIAG_CROSSED},
};
const ds_registry ds_mesh_patterns = DS_REGISTRY_ROWS("cell pattern", PATTERNS);

int ds_geometry_check_curved(ds_ctx *ctx, const ds_params *p, double t, double R, double a, const char *a_key)
{
  if (!(t < 2.0 * R))
    return DS_PARAMS_ERROR(ctx, p, "geometry.t", DS_ERR_INPUT,
                           "must be < 2 geometry.R = %g (the inner face, at radius R - t/2, must exist)", 2.0 * R);
  if (a_key && !(a <= R))
    return DS_PARAMS_ERROR(ctx, p, a_key, DS_ERR_INPUT, "the half chord must be <= geometry.R = %g (Theta0 = "
                           "asin(a/R))", R);
  return DS_OK;
}

void ds_geometry_warn_range(ds_ctx *ctx, double t, double R, double h)
{
  if (R > 0 && !(t / R >= DS_GEOMETRY_TR_MIN && t / R <= DS_GEOMETRY_TR_MAX))
    ds_log(ctx, DS_LOG_WARN, "t/R = %.3g is outside the range the model is verified for (%g to %g): the run goes "
           "on, its accuracy is not checked there", t / R, DS_GEOMETRY_TR_MIN, DS_GEOMETRY_TR_MAX);
  if (h > 0 && !(h / t >= DS_GEOMETRY_HT_MIN && h / t <= DS_GEOMETRY_HT_MAX))
    ds_log(ctx, DS_LOG_WARN, "element size / thickness h/t = %.3g is outside the range the model is verified for "
           "(%g to %g): the run goes on, its accuracy is not checked there", h / t, DS_GEOMETRY_HT_MIN,
           DS_GEOMETRY_HT_MAX);
}
