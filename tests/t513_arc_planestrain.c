/* tests/t513_arc_planestrain.c: cases/arc_planestrain.ini (62 triangles, k = 2) at V_max against
 * the semi-analytic 3D plane-strain sector (runtime/app/reference.c; displacements of the material
 * midsurface R = R_mid, which is what the shell's midsurface is) for each field variant:
 * coupled (K, K_E) = (2, 1), uncoupled K = 2, constant K = 1: ux_edge and uy_apex within 1e-3
 * relative (the model's own error for K = 2 is ~2.5e-3 in the change of opening angle, < 3e-4 in
 * these displacements; the discretisation error of this mesh is ~1e-7); the Kirchhoff-Love shell
 * (uncoupled field, its best case) deviates from the coupled 3D solution by more than 5 %.
 * Every other law of the registry, with the representative constants of its metadata set by --set
 * over the scene's neo-Hooke law (as a user runs the scene with another law), against the sector
 * with the same law: coupled (K, K_E) = (2, 1), within 1e-3 as for neo-Hooke.
 * TEST_TIMEOUT: 600
 */
#include "app/reference.h"
#include "kernels/laws.h"
#include "testcase.h"
#include "testutil.h"

int main(void)
{
  struct { const char *sets[3]; int nset, ref; double tol; int expect_off; const char *label; } cases[] = {
      {{"model.efield=coupled", "model.K=2", "model.KE=1"}, 3, DS_REF_COUPLED, 1e-3, 0, "coupled K=2 KE=1"},
      {{"model.efield=uncoupled", "model.K=2", NULL}, 2, DS_REF_UNCOUPLED, 1e-3, 0, "uncoupled K=2"},
      {{"model.efield=constant", "model.K=1", NULL}, 2, DS_REF_CONSTANT, 1e-3, 0, "constant K=1"},
      {{"model.shell=kl", "model.efield=uncoupled", NULL}, 2, DS_REF_COUPLED, 0.05, 1, "KL (uncoupled) vs coupled 3D"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    double rux = NAN, ruy = NAN;
    TCHECK(tc_arc_sector(cases[i].ref, 1e-3, 25000, &rux, &ruy) == 0, "reference");
    tc_hist h;
    char msg[1024], out[256];
    snprintf(out, sizeof out, "/tmp/deshell_t513_%d_%zu", (int)getpid(), i);
    int rc = tc_run("cases/arc_planestrain.ini", cases[i].nset, cases[i].sets, out, &h, msg, sizeof msg);
    TCHECK(rc == 0, "%s: run failed (%d): %s", cases[i].label, rc, msg);
    if (rc)
      continue;
    int last = h.nrow - 1;
    double lam = tc_get(&h, last, "lambda"), ux = tc_get(&h, last, "ux_edge"), uy = tc_get(&h, last, "uy_apex");
    double eux = fabs(ux - rux) / fabs(rux), euy = fabs(uy - ruy) / fabs(ruy);
    printf("%-30s ux_edge %.6e (3D %.6e, %.2e)  uy_apex %.6e (3D %.6e, %.2e)\n", cases[i].label, ux, rux, eux, uy,
           ruy, euy);
    TCHECK(fabs(lam - 1) < 1e-12, "%s: did not reach V_max", cases[i].label);
    if (cases[i].expect_off)
      TCHECK(eux > cases[i].tol && euy > cases[i].tol, "%s: expected a deviation > %.0f %%", cases[i].label,
             100 * cases[i].tol);
    else
      TCHECK(eux < cases[i].tol && euy < cases[i].tol, "%s: deviation above %.0e", cases[i].label, cases[i].tol);
    free(h.v);
    tc_rmdir(out);
  }
  /* the other laws */
  int nl;
  const dsk_law *laws = ds_laws_all(&nl);
  for (int il = 0; il < nl; il++) {
    const dsk_law *L = &laws[il];
    if (!strcmp(L->name, "neohooke"))
      continue;
    char buf[DS_LAW_MAX_PRM + 4][96];
    const char *sets[DS_LAW_MAX_PRM + 4];
    int ns = 0;
    double lp[DS_LAW_MAX_PRM];
    snprintf(buf[ns], sizeof buf[0], "material.law=%s", L->name);
    for (int j = 0; j < L->nprm; j++) {
      lp[j] = L->prm[j].sample;
      snprintf(buf[++ns], sizeof buf[0], "material.%s=%.17g", L->prm[j].name, lp[j]);
    }
    snprintf(buf[++ns], sizeof buf[0], "model.efield=coupled");
    ns++;
    for (int j = 0; j < ns; j++)
      sets[j] = buf[j];
    ds_ctx *ctx;
    TCHECK(ds_ctx_create(&ctx) == 0, "context");
    ds_sector_in in;
    ds_sector_out o;
    memset(&in, 0, sizeof in);
    int rc = ds_reference_material_init(ctx, &in.mat, L->name, lp, 4e-11);
    in.R = 0.02;
    in.t = 1e-3;
    in.a_half = 0.01;
    in.V = 25000;
    in.efield = DS_REF_COUPLED;
    if (!rc)
      rc = ds_reference_sector(ctx, &in, &o);
    TCHECK(rc == 0, "%s: reference: %s", L->name, ds_ctx_message(ctx));
    ds_ctx_destroy(&ctx);
    if (rc)
      continue;
    tc_hist h;
    char msg[1024], out[256];
    snprintf(out, sizeof out, "/tmp/deshell_t513_%d_law%d", (int)getpid(), il);
    rc = tc_run("cases/arc_planestrain.ini", ns, sets, out, &h, msg, sizeof msg);
    TCHECK(rc == 0, "%s: run failed (%d): %s", L->name, rc, msg);
    if (rc)
      continue;
    int last = h.nrow - 1;
    double lam = tc_get(&h, last, "lambda"), ux = tc_get(&h, last, "ux_edge"), uy = tc_get(&h, last, "uy_apex");
    double rux = o.ux_edge_material, ruy = o.uy_apex_material;
    double eux = fabs(ux - rux) / fabs(rux), euy = fabs(uy - ruy) / fabs(ruy);
    printf("%-30s ux_edge %.6e (3D %.6e, %.2e)  uy_apex %.6e (3D %.6e, %.2e)\n", L->name, ux, rux, eux, uy, ruy, euy);
    TCHECK(fabs(lam - 1) < 1e-12, "%s: did not reach V_max", L->name);
    TCHECK(eux < 1e-3 && euy < 1e-3, "%s: deviation above 1e-3 (or not finite)", L->name);
    free(h.v);
    tc_rmdir(out);
  }
  printf("%d failures\n", t_failures);
  return t_failures ? 1 : 0;
}
