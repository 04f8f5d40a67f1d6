/* runtime/mesh/mesh_monitor.c: monitor quantities of a nodal displacement field on a mesh: a component
 * (x, y, z, spherical radial, cylindrical radial) at a node, and its length-weighted mean and nodal
 * maximum over an edge label (the shell model and the 3D counterpart's midsurface alike).
 */
#include "mesh/mesh.h"
#include <math.h>

double ds_mesh_comp_value(const double X[3], const double u[3], int comp)
{
  if (comp == DS_COMP_UX || comp == DS_COMP_UY || comp == DS_COMP_UZ)
    return u[comp];
  if (comp == DS_COMP_UR) {
    double l = sqrt(X[0] * X[0] + X[1] * X[1] + X[2] * X[2]);
    return l > 0 ? (u[0] * X[0] + u[1] * X[1] + u[2] * X[2]) / l : 0.0;
  }
  double l = sqrt(X[0] * X[0] + X[1] * X[1]);
  return l > 0 ? (u[0] * X[0] + u[1] * X[1]) / l : 0.0;
}

int ds_mesh_edge_integrals(ds_ctx *ctx, const ds_mesh *mesh, const double *u, const ds_mesh_label *label, int comp,
                           double *mean, double *vmax)
{
  DS_CHECK(ctx, label && label->dim == DS_MESH_EDGES, DS_ERR_INPUT, "edge monitor needs an edge label");
  const int k = mesh->order;
  double sum = 0, len = 0, mx = -INFINITY;
  const double gs[4] = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281, 0.9305681557970263};
  const double gw[4] = {0.1739274225687269, 0.3260725774312731, 0.3260725774312731, 0.1739274225687269};
  for (int it = 0; it < label->n; it++) {
    const int *en = mesh->edge_node + (size_t)label->items[it] * (k + 1);
    for (int j = 0; j <= k; j++) {
      double v = ds_mesh_comp_value(mesh->x[en[j]], u + 3 * en[j], comp);
      mx = fmax(mx, v);
    }
    for (int g = 0; g < 4; g++) {
      /* 1-D Lagrange on equispaced nodes s_j = j/k */
      double L[8], dL[8];
      for (int j = 0; j <= k; j++) {
        double p = 1, dp = 0;
        for (int l = 0; l <= k; l++) {
          if (l == j)
            continue;
          double den = (double)(j - l) / k;
          double term = (gs[g] - (double)l / k) / den;
          dp = dp * term + p / den;
          p *= term;
        }
        L[j] = p;
        dL[j] = dp;
      }
      double Xs[3] = {0, 0, 0}, us[3] = {0, 0, 0}, dX[3] = {0, 0, 0};
      for (int j = 0; j <= k; j++)
        for (int i = 0; i < 3; i++) {
          Xs[i] += L[j] * mesh->x[en[j]][i];
          dX[i] += dL[j] * mesh->x[en[j]][i];
          us[i] += L[j] * u[3 * en[j] + i];
        }
      double ds = gw[g] * sqrt(dX[0] * dX[0] + dX[1] * dX[1] + dX[2] * dX[2]);
      sum += ds * ds_mesh_comp_value(Xs, us, comp);
      len += ds;
    }
  }
  DS_CHECK(ctx, len > 0, DS_ERR_INPUT, "edge monitor on empty label '%s'", label->name);
  if (mean)
    *mean = sum / len;
  if (vmax)
    *vmax = mx;
  return DS_OK;
}

