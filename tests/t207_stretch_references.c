/* tests/t207_stretch_references.c: the mesh-free references (runtime/app/reference.c) for a law in principal stretches.
 *
 * The plate, sector and sphere references evaluate a law in stretches through the principal
 * stress differences (s W_1 - s^-2 W_3 equibiaxially, W_1 - lambda^-2 W_2 in plane strain) and an
 * invariant law through Psi_1, Psi_2. An Ogden law equal to an invariant law must give the same
 * results: one term with alpha = 2 is neo-Hooke with mu = mu1; terms alpha = 2 and alpha = -2 are
 * Mooney-Rivlin (mu1, -mu2) on these incompressible states. The two paths round differently, by a
 * few roundings of O(1) terms amplified by the cancellation of the stress difference, 1/(s - 1):
 * tolerance 1e-14 relative for the plate's V(s), dV/ds and peak (s >= 1.05: amplification <= 20),
 * 1e-13 for the sphere's V (hoop stretch down to 1.005: <= 200); measured <= 4e-16. The sector's
 * omega - 1 comes from the 2-D solve of residuals that differ by that rounding: measured 3e-13
 * relative, tolerance 3e-12. The three-term fit's dV/ds is checked
 * against the fourth-order central difference of V with step 1e-4 s, relative to V/s: V ~ (s - 1)^(1/2)
 * near s = 1, so the truncation (h^4 V^(5)/30) is ~5e-11 at s = 1.05 (measured 5.4e-11), round-off
 * ~1e-12; tolerance 5e-10. Skipped (with a message) if the registry has no Ogden law.
 */
#include "app/reference.h"
#include "kernels/laws.h"
#include "testutil.h"

#include <math.h>
#include <string.h>

static double rel(double a, double b)
{
  return fabs(a - b) / fmax(fabs(b), 1e-300);
}

static void mat(ds_ctx *ctx, ds_ref_material *m, const char *law, const double *prm)
{
  TCHECK(ds_reference_material_init(ctx, m, law, prm, 4e-11) == DS_OK, "material %s: %s", law, ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
}

/* compare plate, sector (three fields) and sphere of two materials */
static void compare(ds_ctx *ctx, const ds_ref_material *a, const ds_ref_material *b, const char *what)
{
  double wv = 0, wd = 0, wo = 0, ws = 0;
  ds_plate_in pa = {*a, 1e-3}, pb = {*b, 1e-3};
  static const double s[] = {1.05, 1.2, 1.26, 1.5, 2.0, 3.0};
  for (size_t i = 0; i < sizeof s / sizeof s[0]; i++) {
    double Va, Vb, da, db;
    TCHECK(ds_reference_plate_voltage(ctx, &pa, s[i], &Va) == DS_OK &&
               ds_reference_plate_voltage(ctx, &pb, s[i], &Vb) == DS_OK &&
               ds_reference_plate_dvoltage(ctx, &pa, s[i], &da) == DS_OK &&
               ds_reference_plate_dvoltage(ctx, &pb, s[i], &db) == DS_OK,
           "%s: plate at s = %g: %s", what, s[i], ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    wv = fmax(wv, rel(Va, Vb));
    wd = fmax(wd, fabs(da - db) / fmax(fabs(db), Vb / s[i]));   /* dV/ds vanishes at the peak */
  }
  double spa, Vpa, spb, Vpb;
  TCHECK(ds_reference_plate_peak(ctx, &pa, &spa, &Vpa) == DS_OK && ds_reference_plate_peak(ctx, &pb, &spb, &Vpb) == DS_OK,
         "%s: plate peak: %s", what, ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
  for (int f = 0; f < 3; f++) {
    ds_sector_in ia, ib;
    memset(&ia, 0, sizeof ia);
    ia.mat = *a;
    ia.R = 0.02;
    ia.t = 1e-3;
    ia.a_half = 0.01;
    ia.V = 25000;
    ia.efield = f;
    ib = ia;
    ib.mat = *b;
    ds_sector_out oa, ob;
    TCHECK(ds_reference_sector(ctx, &ia, &oa) == DS_OK && ds_reference_sector(ctx, &ib, &ob) == DS_OK,
           "%s: sector field %d: %s", what, f, ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    wo = fmax(wo, rel(oa.omega - 1, ob.omega - 1));
  }
  for (double rm = 0.0201; rm < 0.0251; rm += 0.001) {
    double Va, Vb;
    TCHECK(ds_reference_sphere_voltage(ctx, a, 0.02, 1e-3, rm, &Va) == DS_OK &&
               ds_reference_sphere_voltage(ctx, b, 0.02, 1e-3, rm, &Vb) == DS_OK,
           "%s: sphere: %s", what, ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    ws = fmax(ws, rel(Va, Vb));
  }
  printf("%-40s plate V %.2e, dV/ds %.2e, peak s %.2e V %.2e; sector omega - 1 %.2e; sphere V %.2e\n", what, wv, wd,
         rel(spa, spb), rel(Vpa, Vpb), wo, ws);
  TCHECK(wv < 1e-14 && wd < 1e-14 && rel(spa, spb) < 1e-14 && rel(Vpa, Vpb) < 1e-14, "%s: plate differs", what);
  TCHECK(ws < 1e-13, "%s: sphere differs", what);
  TCHECK(wo < 3e-12, "%s: sector differs (%.3e)", what, wo);
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  const dsk_law *og = ds_law_find("ogden");
  if (!og) {
    printf("no Ogden law in the registry: nothing to check\n");
    ds_ctx_destroy(&ctx);
    return 0;
  }
  TCHECK(og->nprm == 6 && og->form == DSK_LAW_STRETCHES, "ogden: 6 constants in stretches");
  ds_ref_material a, b;
  {
    const double po[6] = {2e5, 2, 0, 1, 0, 1}, pn[1] = {2e5};
    mat(ctx, &a, "ogden", po);
    mat(ctx, &b, "neohooke", pn);
    compare(ctx, &a, &b, "ogden (2e5, 2) vs neohooke 2e5");
  }
  {
    const double po[6] = {4e4, 2, -6e4, -2, 0, 1}, pm[2] = {4e4, 6e4};
    mat(ctx, &a, "ogden", po);
    mat(ctx, &b, "mooneyrivlin", pm);
    compare(ctx, &a, &b, "ogden (4e4, 2; -6e4, -2) vs mooneyrivlin");
  }
  /* the representative three-term fit: dV/ds against central differences */
  {
    double po[6];
    for (int j = 0; j < 6; j++)
      po[j] = og->prm[j].sample;
    mat(ctx, &a, "ogden", po);
    ds_plate_in p = {a, 1e-3};
    double worst = 0;
    for (double s = 1.05; s < 3.01; s += 0.25) {
      double d, V, Vs[4], h = 1e-4 * s, off[4] = {h, -h, 2 * h, -2 * h};
      int rc = ds_reference_plate_dvoltage(ctx, &p, s, &d) | ds_reference_plate_voltage(ctx, &p, s, &V);
      for (int k = 0; k < 4; k++)
        rc |= ds_reference_plate_voltage(ctx, &p, s + off[k], &Vs[k]);
      TCHECK(rc == DS_OK, "ogden fit plate at %g: %s", s, ds_ctx_message(ctx));
      ds_ctx_clear(ctx);
      worst = fmax(worst, fabs(d - (8 * (Vs[0] - Vs[1]) - (Vs[2] - Vs[3])) / (12 * h)) / (V / s));
    }
    double sp, Vpk;
    TCHECK(ds_reference_plate_peak(ctx, &p, &sp, &Vpk) == DS_OK, "ogden fit peak: %s", ds_ctx_message(ctx));
    printf("ogden representative fit: plate dV/ds vs central differences %.2e (scaled by V/s); pull-in at s = %.6f, "
           "V = %.6g V\n", worst, sp, Vpk);
    TCHECK(worst < 5e-10, "ogden fit: dV/ds vs central differences %.3e", worst);
  }
  ds_ctx_destroy(&ctx);
  return tdone();
}
