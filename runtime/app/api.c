/* runtime/app/api.c: the problem accessors of the public interface (deshell.h) that the modules do not
 * provide themselves: the name, size, load factor and midsurface state of a scene's problem, through the
 * problem interface (solve/problem.h), and a monitor quantity at the node nearest to a point. */
#include "deshell.h"
#include "solve/problem.h"

_Static_assert(DS_COMP_LAM == DS_MONITOR_LAM, "deshell.h's component numbers are the monitors'");

const char *ds_problem_name(const ds_problem *p) { return p->ops->name; }

int ds_problem_nfree(const ds_problem *p) { return p->ops->nfree(p->data); }

double ds_problem_lambda(const ds_problem *p) { return p->ops->lambda(p->data); }

int ds_problem_nnode(const ds_problem *p) { return p->ops->mesh(p->data)->nnode; }

const double *ds_problem_nodes(const ds_problem *p) { return &p->ops->mesh(p->data)->x[0][0]; }

const double *ds_problem_displacement(const ds_problem *p) { return p->ops->midsurface_u(p->data); }

int ds_problem_point_value(ds_ctx *ctx, const ds_problem *p, const double pt[3], int comp, double *v)
{
  DS_CHECK(ctx, comp >= DS_COMP_UX && comp <= DS_COMP_LAM, DS_ERR_INPUT,
           "point value: component %d is not one of enum ds_component (0..%d)", comp, (int)DS_COMP_LAM);
  const int a = ds_mesh_nearest_node(p->ops->mesh(p->data), pt);
  DS_CHECK(ctx, a >= 0, DS_ERR_INPUT, "point value: the problem's mesh has no nodes");
  return ds_problem_node_value(ctx, p, a, comp, v);
}
