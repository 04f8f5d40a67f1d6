/* runtime/solve/problem.c: the monitor quantities of a problem through its interface (solve/problem.h):
 * a displacement component or the thickness stretch at a midsurface node, and the
 * mean or maximum of a component over an edge label. */
#include "solve/problem.h"

int ds_problem_node_value(ds_ctx *ctx, const ds_problem *p, int node, int comp, double *v)
{
  const ds_mesh *m = p->ops->mesh(p->data);
  const int a = node;
  DS_CHECK(ctx, a >= 0 && a < m->nnode, DS_ERR_INPUT, "monitor: node %d is not a node of the mesh", a);
  if (comp == DS_MONITOR_LAM) {
    *v = p->ops->thickness_stretch(p->data, a);
    return DS_OK;
  }
  *v = ds_mesh_comp_value(m->x[a], p->ops->midsurface_u(p->data) + 3 * (size_t)a, comp);
  return DS_OK;
}

int ds_problem_edge_value(ds_ctx *ctx, const ds_problem *p, const ds_mesh_label *label, int comp, double *mean,
                          double *vmax)
{
  DS_CHECK(ctx, comp != DS_MONITOR_LAM, DS_ERR_INPUT, "the thickness stretch is a point monitor only");
  return ds_mesh_edge_integrals(ctx, p->ops->mesh(p->data), p->ops->midsurface_u(p->data), label, comp, mean, vmax);
}
