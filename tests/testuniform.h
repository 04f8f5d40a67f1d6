/* tests/testuniform.h: the uniform cylindrical state of the shell kernels (no mesh): stationarity
 * of w in (E11, K11) and the local unknowns at fixed (E22, E12, K12, K22) = 0, by Newton with load
 * stepping in V (FORMULATION §8 sector, plane strain). Used by t204 and t516. */
#pragma once
#include "testutil.h"
#include "shell/thickness.h"

/* Uniform state of an arc of midsurface radius R at voltage V: opening ratio omega, lam_0, the
 * number of Newton iterations and the deformed midsurface radius r_m (may be NULL). */
static inline int solve_uniform(ds_ctx *ctx, ds_thick *th, double R, double V, double *omega, double *lam0, int *iters,
                                double *rmid)
{
  const int n = ds_thick_nunk(th);
  const double a[3] = {1, 0, 1}, b[3] = {-1.0 / R, 0, 0};
  double y[32];
  ds_thick_initial(th, NULL, y);
  int fr[32], nf = 0;
  fr[nf++] = 0;
  fr[nf++] = 3;
  for (int i = 6; i < n; i++)
    fr[nf++] = i;
  const int nsteps = 10;
  *iters = 0;
  for (int step = 1; step <= nsteps; step++) {
    double Vs = V * step / nsteps;
    int conv = 0, conv_next = 0;
    for (int it = 0; it < 60 && !conv; it++) {
      double w, g[32], H[32 * 32], J[32 * 32], rhs[32], dz[32];
      if (ds_thick_eval(th, a, b, NULL, Vs, y, &w, g, H, NULL)) {
        (void)ctx;
        return -1;
      }
      for (int r = 0; r < nf; r++) {
        rhs[r] = -g[fr[r]];
        for (int c = 0; c < nf; c++)
          J[r * nf + c] = H[fr[r] * n + fr[c]];
      }
      if (tsolve(nf, J, rhs, dz))
        return -2;
      double dn = 0;
      for (int c = 0; c < nf; c++) {
        y[fr[c]] += dz[c];
      }
      dn = tmax(fabs(dz[0]), fabs(dz[1]) * R);
      (*iters)++;
      /* quadratic convergence: once the update is below 1e-12 (unknowns are O(0.1)), the next
       * iterate is at round-off; take that one and stop */
      if (dn < 1e-12 && it > 0)
        conv = conv_next ? 1 : (conv_next = 1, 0);
    }
    if (!conv)
      return -3;
  }
  double l = sqrt(1 + 2 * y[0]);
  double bb = -1.0 / R + y[3];
  double rm = -l * l / bb;
  *omega = l * R / rm;
  *lam0 = y[6];
  if (rmid)
    *rmid = rm;
  return 0;
}

/* ux_edge, uy_apex of the hinge/roller arc of half chord a in the uniform state (r_m, omega) */
static inline void uniform_arc_displacements(double R, double a, double rm, double omega, double *ux, double *uy)
{
  const double th0 = asin(a / R);
  *ux = 2 * (rm * sin(omega * th0) - R * sin(th0));
  *uy = R * cos(th0) - rm * cos(omega * th0) + rm - R;
}


