/* tests/t203_uniform_plate.c: the generated shell kernels reproduce the pull-in curve of a free
 * flat plate (FORMULATION §8) on both sides of its maximum, for every model with a field.
 *
 * Homogeneous equibiaxial state with in-plane stretch s: E11 = E22 = (s^2 - 1)/2, E12 = kappa = 0.
 * For each s the voltage V and the local unknowns (lam_i, p_i, e_j) are solved from
 *     dw/dE11 = 0 (free edges),  dw/dlam_i = dw/dp_i = dw/de_j = 0
 * by Newton (Jacobian from the kernel Hessian and dgrad/dV), and V is compared with the 3D
 * reference V(s) = t sqrt(2(Psi_1 + s^2 Psi_2)(s^-2 - s^-8)/eps) of runtime/app/reference.c.
 * The homogeneous state is exactly representable by every model (lam constant through the
 * thickness, e_j = 0), so the only error is round-off in the Newton solution: measured <= 1.2e-15
 * relative over all laws, models and stretches (Release and Debug+ASan), tolerance 1e-14.
 */
#include "app/reference.h"
#include "testutil.h"
#include "shell/thickness.h"
#include <string.h>

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  const double t = 1e-3, eps = 4e-11;
  const char *laws[] = {"neohooke", "mooneyrivlin", "arrudaboyce", "gent"};
  const double lawprm[4][2] = {{1e5, 0}, {4e4, 6e4}, {1e5, 8.0}, {1e5, 50.0}};
  const int nlawprm[4] = {1, 2, 2, 2};
  struct { int model, K, KE, efield, kin, flat; const char *label; } models[] = {
      {DS_MODEL_SHELL, 1, 0, DS_EFIELD_CONSTANT, DS_KIN_EXACT, 1, "shell K=1 constant"},
      {DS_MODEL_SHELL, 2, 0, DS_EFIELD_UNCOUPLED, DS_KIN_EXACT, 1, "shell K=2 uncoupled"},
      {DS_MODEL_SHELL, 2, 1, DS_EFIELD_COUPLED, DS_KIN_EXACT, 1, "shell K=2 KE=1 coupled"},
      {DS_MODEL_SHELL, 3, 2, DS_EFIELD_COUPLED, DS_KIN_EXACT, 1, "shell K=3 KE=2 coupled"},
      {DS_MODEL_SHELL, 4, 3, DS_EFIELD_COUPLED, DS_KIN_EXACT, 1, "shell K=4 KE=3 coupled"},
      {DS_MODEL_SHELL, 2, 1, DS_EFIELD_COUPLED, DS_KIN_TRUNCATED, 1, "shell K=2 KE=1 truncated"},
      {DS_MODEL_SHELL, 2, 1, DS_EFIELD_COUPLED, DS_KIN_EXACT, 0, "shell K=2 KE=1 curved kernel"},
      {DS_MODEL_KL, 0, 0, DS_EFIELD_CONSTANT, DS_KIN_TRUNCATED, 1, "KL constant"},
      {DS_MODEL_KL, 0, 0, DS_EFIELD_UNCOUPLED, DS_KIN_TRUNCATED, 0, "KL uncoupled"},
  };
  const double stretches[] = {1.05, 1.15, 1.25, 1.259921049894873, 1.3, 1.5, 1.8, 2.0, 2.5};
  const int ns = sizeof stretches / sizeof stretches[0];
  double worst = 0;
  for (int il = 0; il < 4; il++) {
    ds_plate_in ref;
    if (ds_reference_material_init(ctx, &ref.mat, laws[il], lawprm[il], eps)) {
      TCHECK(0, "material %s: %s", laws[il], ds_ctx_message(ctx));
      return 1;
    }
    ref.t = t;
    double sp, Vp;
    TCHECK(ds_reference_plate_peak(ctx, &ref, &sp, &Vp) == 0, "peak %s", laws[il]);
    for (size_t im = 0; im < sizeof models / sizeof models[0]; im++) {
      double prm[3] = {lawprm[il][0], lawprm[il][1], 0};
      prm[nlawprm[il]] = eps;
      ds_thick_opts o = {models[im].model, laws[il], models[im].K, models[im].KE, models[im].efield,
                         models[im].kin, 0, models[im].flat, 0, t, prm, nlawprm[il] + 1};
      ds_thick *th;
      if (ds_thick_create(ctx, &o, &th)) {
        TCHECK(0, "%s: %s", models[im].label, ds_ctx_message(ctx));
        ds_ctx_clear(ctx);
        continue;
      }
      const int n = ds_thick_nunk(th);
      const double a[3] = {1, 0, 1}, b[3] = {0, 0, 0};
      double werr = 0, below = 0, above = 0;
      for (int is = 0; is < ns; is++) {
        const double s = stretches[is];
        double Vref;
        if (ds_reference_plate_voltage(ctx, &ref, s, &Vref)) {
          TCHECK(0, "reference V(%g)", s);
          ds_ctx_clear(ctx);
          continue;
        }
        double y[32];
        ds_thick_initial(th, NULL, y);
        y[0] = y[2] = 0.5 * (s * s - 1);
        if (o.model == DS_MODEL_SHELL)
          y[6] = 1.0 / (s * s);
        double V = Vref * 0.97; /* start off the solution */
        /* unknown vector z = (V, y[6..n-1]); equations (g[0], g[6..n-1]) */
        int nz = 1 + (n - 6), conv = 0;
        for (int it = 0; it < 50 && !conv; it++) {
          double w, g[32], H[32 * 32], gV[32], J[32 * 32], rhs[32], dz[32];
          if (ds_thick_eval(th, a, b, NULL, V, y, &w, g, H, gV)) {
            TCHECK(0, "%s %s: domain at s=%g", laws[il], models[im].label, s);
            break;
          }
          int idx[32];
          idx[0] = 0;
          for (int i = 6; i < n; i++)
            idx[i - 5] = i;
          double rn = 0;
          for (int r = 0; r < nz; r++) {
            rhs[r] = -g[idx[r]];
            rn = tmax(rn, fabs(rhs[r]));
            J[r * nz + 0] = gV[idx[r]];
            for (int c = 1; c < nz; c++)
              J[r * nz + c] = H[idx[r] * n + idx[c]];
          }
          if (tsolve(nz, J, rhs, dz)) {
            TCHECK(0, "singular Jacobian");
            break;
          }
          V += dz[0];
          double dn = fabs(dz[0]) / fabs(V);
          for (int c = 1; c < nz; c++)
            y[idx[c]] += dz[c];
          if (dn < 1e-15 && it > 1)
            conv = 1;
        }
        TCHECK(conv, "%s %s s=%g: Newton did not converge", laws[il], models[im].label, s);
        double e = conv ? fabs(V - Vref) / Vref : NAN;
        werr = tmax(werr, e);
        if (s < sp) below = tmax(below, e);
        else above = tmax(above, e);
      }
      printf("%-13s %-30s max rel. error in V(s): rising %.2e  falling %.2e\n", laws[il], models[im].label,
             below, above);
      TFIG(tfmt("%s, %s", laws[il], models[im].label), "rel. error of V(s)", werr, "<=", 1e-14);
      worst = tmax(worst, werr);
      ds_thick_destroy(&th);
    }
  }
  printf("worst relative error %.3e over s in [1.05, 2.5] (pull-in at s = 2^(1/3) for neo-Hooke)\n", worst);
  ds_ctx_destroy(&ctx);
  return tdone();
}
