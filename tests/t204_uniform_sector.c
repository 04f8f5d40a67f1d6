/* tests/t204_uniform_sector.c: the generated shell kernels in the uniform cylindrical state
 * against the semi-analytic plane-strain 3D sector (FORMULATION §8).
 *
 * Shell reference: arc-length coordinates (s, z), a = I, b = diag(-1/R, 0) (outward normal).
 * Uniform deformed state: midsurface radius r_m, opening ratio omega, hoop stretch
 * l = omega r_m / R, i.e. E11 = (l^2 - 1)/2, K11 = 1/R - l^2/r_m, all other E, kappa zero
 * (plane strain). Stationarity of w in (E11, K11) (free edges, no moment) and in the locals is
 * solved by Newton with load stepping in V; omega = l R / r_m. Error measure: the relative
 * error of the change of opening angle, |omega_shell - omega_3D| / |omega_3D - 1|.
 * R = 20 mm, t = 1 mm, neo-Hooke mu = 1e5 Pa, eps = 4e-11 F/m, V = 0.5 t sqrt(mu/eps) = 25 kV,
 * exact kinematics, n_xi = 8. The model's own accuracy (measured, Release and Debug+ASan; the
 * tolerances are about 10 times these, 4 times for (2, 1), held to the model's design accuracy 1e-2):
 * coupled (K, KE) = (2, 1) 2.5e-3 (< 1e-2), (3, 2) 4.1e-7 (< 4e-6), (4, 3) 3.1e-11 (< 3e-10); the
 * constant field is exact with K = 1 (the 3D solution is homogeneous, representable with constant
 * lam): 2.2e-14 and 1.0e-14 for K = 1, 2 (< 2e-13, round-off of the Newton solution); uncoupled
 * K = 2 8.8e-4 (< 9e-3), K = 3 2.9e-7 (< 3e-6). K = 1 cannot represent the thickness change of the
 * coupled and uncoupled fields: errors 8.3 and 2.5, asserted > 0.8 and > 0.25 (a tenth).
 */
#include "app/reference.h"
#include "testutil.h"
#include "testuniform.h"
#include "shell/thickness.h"
#include <string.h>

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  const double R = 0.02, t = 1e-3, mu = 1e5, eps = 4e-11, V = 0.5 * t * sqrt(mu / eps);
  double prm[2] = {mu, eps};
  struct { int K, KE, efield, ref; double lo, hi; const char *label; } cases[] = {
      {2, 1, DS_EFIELD_COUPLED, DS_REF_COUPLED, 0, 1e-2, "coupled K=2 KE=1"},
      {3, 2, DS_EFIELD_COUPLED, DS_REF_COUPLED, 0, 4e-6, "coupled K=3 KE=2"},
      {4, 3, DS_EFIELD_COUPLED, DS_REF_COUPLED, 0, 3e-10, "coupled K=4 KE=3"},
      {1, 1, DS_EFIELD_COUPLED, DS_REF_COUPLED, 0.8, INFINITY, "coupled K=1 KE=1"},
      {1, 0, DS_EFIELD_CONSTANT, DS_REF_CONSTANT, 0, 2e-13, "constant K=1"},
      {2, 0, DS_EFIELD_CONSTANT, DS_REF_CONSTANT, 0, 2e-13, "constant K=2"},
      {1, 0, DS_EFIELD_UNCOUPLED, DS_REF_UNCOUPLED, 0.25, INFINITY, "uncoupled K=1"},
      {2, 0, DS_EFIELD_UNCOUPLED, DS_REF_UNCOUPLED, 0, 9e-3, "uncoupled K=2"},
      {3, 0, DS_EFIELD_UNCOUPLED, DS_REF_UNCOUPLED, 0, 3e-6, "uncoupled K=3"},
  };
  printf("%-20s %14s %14s %12s  (3D omega-1)\n", "model", "omega shell", "omega 3D", "rel.err");
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    ds_sector_in in;
    memset(&in, 0, sizeof in);
    TCHECK(ds_reference_material_init(ctx, &in.mat, "neohooke", prm, eps) == 0, "material");
    in.R = R;
    in.t = t;
    in.a_half = 0.01;
    in.V = V;
    in.efield = cases[c].ref;
    ds_sector_out ref;
    if (ds_reference_sector(ctx, &in, &ref)) {
      TCHECK(0, "reference: %s", ds_ctx_message(ctx));
      ds_ctx_clear(ctx);
      continue;
    }
    ds_thick_opts o = {DS_MODEL_SHELL, "neohooke", cases[c].K, cases[c].KE, cases[c].efield, DS_KIN_EXACT,
                       8, 0, 0, t, prm, 2};
    ds_thick *th;
    if (ds_thick_create(ctx, &o, &th)) {
      TCHECK(0, "%s", ds_ctx_message(ctx));
      ds_ctx_clear(ctx);
      continue;
    }
    double om, l0;
    int its;
    int rc = solve_uniform(ctx, th, R, V, &om, &l0, &its, NULL);
    TCHECK(rc == 0, "%s: uniform solve failed (%d)", cases[c].label, rc);
    if (rc == 0) {
      double err = fabs(om - ref.omega) / fabs(ref.omega - 1);
      printf("%-20s %14.10f %14.10f %12.3e  (%.4e, %d Newton its)\n", cases[c].label, om, ref.omega, err,
             ref.omega - 1, its);
      if (cases[c].lo > 0)
        TFIG(cases[c].label, "rel. error of omega - 1", err, ">=", cases[c].lo);
      else
        TFIG(cases[c].label, "rel. error of omega - 1", err, "<", cases[c].hi);
      tinfo(cases[c].label, "Newton iterations", its);
    }
    ds_thick_destroy(&th);
  }
  ds_ctx_destroy(&ctx);
  return tdone();
}
