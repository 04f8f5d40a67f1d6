/* tests/t513_arc_planestrain.c: cases/arc_planestrain.ini (62 triangles, k = 2) at V_max against
 * the semi-analytic 3D plane-strain sector (runtime/app/reference.c; displacements of the material
 * midsurface R = R_mid, which is what the shell's midsurface is) for each field variant:
 * coupled (K, K_E) = (2, 1), uncoupled K = 2, constant K = 1: ux_edge and uy_apex within 1e-3
 * relative to the 3D values. The errors are the model's own (t/R = 0.05: for K = 2 ~2.5e-3 in the change
 * of opening angle, t204) and the mesh's (the constant field with K = 1 is exact in the model, so its
 * errors are the discretisation's; uy_apex is a small difference of displacements, its relative error
 * the larger). Measured (Release and Debug+ASan) ux_edge / uy_apex: coupled 3.5e-5 / 3.0e-4, uncoupled
 * 4.1e-5 / 9.2e-4, constant 5.8e-9 / 4.6e-5; tolerances about 10 times these, at most 1e-3 (the
 * uncoupled uy_apex is held to 1e-3, a margin of 1.1). The Kirchhoff-Love shell (uncoupled field, its
 * best case) deviates from the coupled 3D solution by 0.15 (ux_edge) and 1.4 (uy_apex): asserted
 * > 0.05 and > 0.5.
 * Every other law of the registry, with the representative constants of its metadata set by --set
 * over the scene's neo-Hooke law (as a user runs the scene with another law), against the sector
 * with the same law: coupled (K, K_E) = (2, 1), within the neo-Hooke coupled case's tolerances.
 * TEST_TIMEOUT: 600
 */
#include "app/reference.h"
#include "kernels/laws.h"
#include "testcase.h"
#include "testutil.h"

int main(void)
{
  struct { const char *sets[3]; int nset, ref; double tolx, toly; int expect_off; const char *label; } cases[] = {
      {{"model.efield=coupled", "model.K=2", "model.KE=1"}, 3, DS_REF_COUPLED, 3e-4, 1e-3, 0, "coupled K=2 KE=1"},
      {{"model.efield=uncoupled", "model.K=2", NULL}, 2, DS_REF_UNCOUPLED, 4e-4, 1e-3, 0, "uncoupled K=2"},
      {{"model.efield=constant", "model.K=1", NULL}, 2, DS_REF_CONSTANT, 5e-8, 4e-4, 0, "constant K=1"},
      {{"model.shell=kl", "model.efield=uncoupled", NULL}, 2, DS_REF_COUPLED, 0.05, 0.5, 1,
       "KL (uncoupled) vs coupled 3D"},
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
    double lam = tc_last(&h, "lambda"), ux = tc_last(&h, "ux_edge"), uy = tc_last(&h, "uy_apex");
    double eux = fabs(ux - rux) / fabs(rux), euy = fabs(uy - ruy) / fabs(ruy);
    printf("%-30s ux_edge %.6e (3D %.6e, %.2e)  uy_apex %.6e (3D %.6e, %.2e)\n", cases[i].label, ux, rux, eux, uy,
           ruy, euy);
    TCHECK(fabs(lam - 1) < 1e-12, "%s: did not reach V_max", cases[i].label);
    TFIG(cases[i].label, "ux_edge rel. error", eux, cases[i].expect_off ? ">" : "<", cases[i].tolx);
    TFIG(cases[i].label, "uy_apex rel. error", euy, cases[i].expect_off ? ">" : "<", cases[i].toly);
    tc_free(&h);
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
    double lam = tc_last(&h, "lambda"), ux = tc_last(&h, "ux_edge"), uy = tc_last(&h, "uy_apex");
    double rux = o.ux_edge_material, ruy = o.uy_apex_material;
    double eux = fabs(ux - rux) / fabs(rux), euy = fabs(uy - ruy) / fabs(ruy);
    printf("%-30s ux_edge %.6e (3D %.6e, %.2e)  uy_apex %.6e (3D %.6e, %.2e)\n", L->name, ux, rux, eux, uy, ruy, euy);
    TCHECK(fabs(lam - 1) < 1e-12, "%s: did not reach V_max", L->name);
    TFIG(L->name, "ux_edge rel. error", eux, "<", cases[0].tolx);
    TFIG(L->name, "uy_apex rel. error", euy, "<", cases[0].toly);
    tc_free(&h);
    tc_rmdir(out);
  }
  return tdone();
}
