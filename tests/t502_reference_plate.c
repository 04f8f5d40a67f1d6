/* tests/t502_reference_plate.c: pull-in of the free flat plate (FORMULATION §8, Zhao & Suo 2007) for all laws.
 *
 * Checks and where the tolerances come from (round-off checks: about 10 times the largest difference
 * measured in the Release and Debug+ASan builds):
 *  - neo-Hooke: (V/t) sqrt(eps/mu) = sqrt(s^-2 - s^-8) at several s (measured 2.2e-16, tolerance
 *    3e-15); the peak at s = 2^(1/3) with value 2^(-1/3) sqrt(3)/2 = 0.687364... (1.8e-16, 2e-15:
 *    the peak is a simple root of dV^2/ds found by Brent to a few ulps); dV/ds against a central
 *    difference with step 1e-6 (round-off eps / 1e-6 ~ 1e-10 of V/(s V'): measured 1.7e-11, 2e-10);
 *  - exact curves of the other laws (their Psi_1, Psi_2 are known in closed form on the
 *    equibiaxial path): Mooney-Rivlin V^2 = t^2 (mu1 + s^2 mu2)(s^-2 - s^-8)/eps; Gent
 *    V = V_nh / sqrt(1 - (I1-3)/Jm); Arruda-Boyce V = V_nh sqrt(2 sum_i i c_i (I1/N)^(i-1))
 *    (3.1e-16, 3e-15);
 *  - round trip V(s) -> (s_lower, s_upper) -> s on both branches (Brent on V^2(s) - V^2 brackets to
 *    2 ulps; away from the peak |s V'/V| = O(1): 6.3e-16, 6e-15);
 *  - Gent (Jm = 50) and Arruda-Boyce (N = 8) peaks are finite, are maxima (s V'/V = 0: 1.2e-15,
 *    1e-14; V(s_peak(1 +- 1e-3)) < V_peak) and lie above the neo-Hooke peak (both stiffen);
 *  - limits: Gent -> neo-Hooke as Jm -> inf: V_g/V_nh - 1 = x/(2 Jm) + O((x/Jm)^2), x = I1 - 3, so
 *    |V_g/V_nh - 1| <= x/Jm on s in [1.01, 3] for Jm >= 1e3; Arruda-Boyce -> neo-Hooke as N -> inf:
 *    V_ab/V_nh - 1 = I1/(10 N) + O((I1/N)^2), so |V_ab/V_nh - 1| <= I1/(5 N) for N >= 1e3 (factor-2
 *    margins over the leading terms); the peaks converge at first order (the deviation times Jm or
 *    N is constant to 10% between 1e4 and 1e5);
 *  - V above the peak is a positive status naming V_peak; s < 1 is DS_ERR_INPUT; a Gent law that
 *    stiffens before any maximum (Jm = 5) reports DS_NOT_CONVERGED;
 *  - the key table and ds_reference_plate_from_params (defaults, load.V, load.stretch).
 */
#include "core/ctx.h"
#include "core/params.h"
#include "app/reference.h"
#include "testutil.h"

#include <math.h>
#include <string.h>

static const double eps = 4e-11, t = 0.001, mu = 1e5;

static double rel(double a, double b)
{
  return fabs(a - b) / tmax(fabs(b), 1e-300);
}

static void plate(ds_ctx *ctx, ds_plate_in *in, const char *law, double p0, double p1)
{
  const double prm[2] = {p0, p1};
  memset(in, 0, sizeof *in);
  int rc = ds_reference_material_init(ctx, &in->mat, law, prm, eps);
  TCHECK(rc == DS_OK, "material %s: %s", law, ds_ctx_message(ctx));
  in->t = t;
}

static double Vof(ds_ctx *ctx, const ds_plate_in *in, double s)
{
  double V = NAN;
  int rc = ds_reference_plate_voltage(ctx, in, s, &V);
  TCHECK(rc == DS_OK, "V(%g): %s", s, ds_ctx_message(ctx));
  return V;
}

/* neo-Hooke closed form */
static double V_nh(double s)
{
  return t * sqrt(mu / eps) * sqrt(pow(s, -2) - pow(s, -8));
}

/* Round trip on both branches for the stretches in s[n]; returns the worst relative error. */
static double round_trip(ds_ctx *ctx, const ds_plate_in *in, const double *s, int n, const char *name)
{
  double worst = 0.0, sp, Vp;
  TCHECK(ds_reference_plate_peak(ctx, in, &sp, &Vp) == DS_OK, "%s peak: %s", name, ds_ctx_message(ctx));
  for (int i = 0; i < n; i++) {
    double V = Vof(ctx, in, s[i]);
    ds_plate_roots r;
    int rc = ds_reference_plate_stretches(ctx, in, V, &r);
    TCHECK(rc == DS_OK, "%s stretches(V(%g)): %s", name, s[i], ds_ctx_message(ctx));
    if (rc) {
      ds_ctx_clear(ctx);
      continue;
    }
    double got = s[i] < sp ? r.s_lower : r.s_upper;
    TCHECK(s[i] < sp || r.has_upper, "%s: no upper root for s = %g", name, s[i]);
    double e = rel(got, s[i]);
    worst = tmax(worst, e);
    TCHECK(r.s_lower < sp && (!r.has_upper || r.s_upper > sp), "%s: branches out of order", name);
  }
  printf("  %-13s round trip over %d stretches: worst relative error %.2e\n", name, n, worst);
  TFIG(name, "round trip V(s) -> s", worst, "<", 6e-15);
  return worst;
}

int main(void)
{
  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx) != DS_OK)
    return 2;
  ds_plate_in nh, mr, ge, ab;

  /* ---- neo-Hooke: formula and peak */
  plate(ctx, &nh, "neohooke", mu, 0);
  double worst = 0;
  for (double s = 1.0; s <= 10.0; s *= 1.07)
    worst = tmax(worst, s > 1.0 ? rel(Vof(ctx, &nh, s), V_nh(s)) : fabs(Vof(ctx, &nh, s)));
  printf("neo-Hooke V(s) vs sqrt(s^-2 - s^-8): worst relative difference %.2e\n", worst);
  TFIG("neo-Hooke", "V(s) vs closed form", worst, "<", 3e-15);
  double sp, Vp;
  TCHECK(ds_reference_plate_peak(ctx, &nh, &sp, &Vp) == DS_OK, "peak: %s", ds_ctx_message(ctx));
  double norm = sqrt(eps / nh.mat.mu0) / t, s_exact = cbrt(2.0), vn_exact = sqrt(3.0) / 2.0 / cbrt(2.0);
  printf("neo-Hooke peak: s = %.17g (2^(1/3) = %.17g, rel %.2e), Vnorm = %.17g (%.17g, rel %.2e)\n", sp, s_exact,
         rel(sp, s_exact), Vp * norm, vn_exact, rel(Vp * norm, vn_exact));
  TFIG("neo-Hooke", "peak stretch vs 2^(1/3)", rel(sp, s_exact), "<", 2e-15);
  TFIG("neo-Hooke", "peak voltage vs closed form", rel(Vp * norm, vn_exact), "<", 2e-15);
  double dV;
  TCHECK(ds_reference_plate_dvoltage(ctx, &nh, 1.1, &dV) == DS_OK, "dV/ds");
  double fd = (V_nh(1.1 + 1e-6) - V_nh(1.1 - 1e-6)) / 2e-6;
  TFIG("neo-Hooke", "dV/ds vs central difference", rel(dV, fd), "<", 2e-10);

  /* ---- exact curves of the other laws */
  plate(ctx, &mr, "mooneyrivlin", 4e4, 6e4);
  plate(ctx, &ge, "gent", mu, 50);
  plate(ctx, &ab, "arrudaboyce", mu, 8);
  static const double c[5] = {0.5, 0.05, 11.0 / 1050.0, 19.0 / 7000.0, 519.0 / 673750.0};
  double w_mr = 0, w_ge = 0, w_ab = 0;
  for (double s = 1.01; s <= 4.0; s *= 1.05) {
    double I1 = 2 * s * s + pow(s, -4), x = I1 - 3, q = pow(s, -2) - pow(s, -8);
    w_mr = tmax(w_mr, rel(Vof(ctx, &mr, s), t * sqrt((4e4 + s * s * 6e4) * q / eps)));
    if (x < 50)
      w_ge = tmax(w_ge, rel(Vof(ctx, &ge, s), V_nh(s) / sqrt(1 - x / 50)));
    double f = 0;
    for (int i = 1; i <= 5; i++)
      f += 2.0 * i * c[i - 1] * pow(I1 / 8.0, i - 1);
    w_ab = tmax(w_ab, rel(Vof(ctx, &ab, s), V_nh(s) * sqrt(f)));
  }
  printf("closed-form curves: Mooney-Rivlin %.2e, Gent %.2e, Arruda-Boyce %.2e\n", w_mr, w_ge, w_ab);
  TFIG("Mooney-Rivlin", "V(s) vs closed form", w_mr, "<", 3e-15);
  TFIG("Gent Jm=50", "V(s) vs closed form", w_ge, "<", 3e-15);
  TFIG("Arruda-Boyce N=8", "V(s) vs closed form", w_ab, "<", 3e-15);

  /* ---- round trips */
  printf("round trips V(s) -> s:\n");
  static const double s_nh[] = {1.001, 1.05, 1.1, 1.2, 1.35, 1.5, 2, 3, 5, 10, 50};
  round_trip(ctx, &nh, s_nh, (int)(sizeof s_nh / sizeof s_nh[0]), "neo-Hooke");
  static const double s_mr[] = {1.01, 1.2, 1.4, 1.8, 2.0};  /* MR: V falls towards t sqrt(mu2/eps) */
  round_trip(ctx, &mr, s_mr, (int)(sizeof s_mr / sizeof s_mr[0]), "Mooney-Rivlin");
  static const double s_ge[] = {1.01, 1.1, 1.2, 1.4, 1.6};
  round_trip(ctx, &ge, s_ge, (int)(sizeof s_ge / sizeof s_ge[0]), "Gent Jm=50");
  static const double s_ab[] = {1.01, 1.1, 1.2, 1.4, 1.6};
  round_trip(ctx, &ab, s_ab, (int)(sizeof s_ab / sizeof s_ab[0]), "Arruda-Boyce N=8");

  /* ---- Gent and Arruda-Boyce peaks */
  printf("peaks:\n");
  const ds_plate_in *stiff[2] = {&ge, &ab};
  const char *stiff_name[2] = {"Gent Jm=50", "Arruda-Boyce N=8"};
  for (int k = 0; k < 2; k++) {
    double s, V, d, Vm, Vq;
    int rc = ds_reference_plate_peak(ctx, stiff[k], &s, &V);
    TCHECK(rc == DS_OK, "%s peak: %s", stiff_name[k], ds_ctx_message(ctx));
    ds_reference_plate_dvoltage(ctx, stiff[k], s, &d);
    Vm = Vof(ctx, stiff[k], s * (1 - 1e-3));
    Vq = Vof(ctx, stiff[k], s * (1 + 1e-3));
    double vn = V * sqrt(eps / stiff[k]->mat.mu0) / t;
    printf("  %-17s s_peak = %.17g  V_peak = %.17g  Vnorm_peak (mu0 = %.6g) = %.17g  s V'/V = %.1e\n", stiff_name[k],
           s, V, stiff[k]->mat.mu0, vn, s * d / V);
    TCHECK(rc == DS_OK && isfinite(s) && isfinite(V) && s > 1.0 && s < 3.0, "%s: finite peak", stiff_name[k]);
    TFIG(stiff_name[k], "|s V'/V| at the peak", fabs(s * d / V), "<", 1e-14);
    TCHECK(Vm < V && Vq < V, "%s: not a maximum", stiff_name[k]);
    TCHECK(V > Vp && s > sp, "%s: peak below neo-Hooke's", stiff_name[k]);
  }

  /* ---- limits Jm, N -> inf */
  printf("limits (deviation from neo-Hooke: max over s of |V/V_nh - 1| / bound, peak deviation):\n");
  double dev_g[3], dev_a[3];
  const double big[3] = {1e3, 1e4, 1e5};
  for (int k = 0; k < 3; k++) {
    ds_plate_in g, a;
    plate(ctx, &g, "gent", mu, big[k]);
    plate(ctx, &a, "arrudaboyce", mu, big[k]);
    double rg = 0, ra = 0;
    for (double s = 1.01; s <= 3.0; s *= 1.03) {
      double I1 = 2 * s * s + pow(s, -4), x = I1 - 3, vn = V_nh(s);
      rg = tmax(rg, fabs(Vof(ctx, &g, s) / vn - 1) / (x / big[k]));
      ra = tmax(ra, fabs(Vof(ctx, &a, s) / vn - 1) / (I1 / (5 * big[k])));
    }
    double sg, Vg, sa, Va;
    TCHECK(ds_reference_plate_peak(ctx, &g, &sg, &Vg) == DS_OK && ds_reference_plate_peak(ctx, &a, &sa, &Va) == DS_OK,
           "peaks at %g", big[k]);
    dev_g[k] = Vg / Vp - 1;
    dev_a[k] = Va / Vp - 1;
    printf("  Jm = N = %-6g Gent %.3f of bound, peak %+.3e;  Arruda-Boyce %.3f of bound, peak %+.3e\n", big[k], rg,
           dev_g[k], ra, dev_a[k]);
    TCHECK(rg <= 1.0 && ra <= 1.0, "curves outside the first-order bound at %g: %.3f %.3f", big[k], rg, ra);
    TCHECK(dev_g[k] > 0 && dev_a[k] > 0, "stiffening laws must raise the peak");
  }
  TCHECK(fabs(dev_g[1] / dev_g[2] - 10) < 1 && fabs(dev_a[1] / dev_a[2] - 10) < 1,
         "peak deviations not first order: %.3f %.3f", dev_g[1] / dev_g[2], dev_a[1] / dev_a[2]);

  /* ---- statuses */
  {
    ds_plate_roots r;
    int rc = ds_reference_plate_stretches(ctx, &nh, 1.01 * Vp, &r);
    TCHECK(rc == DS_NOT_CONVERGED && strstr(ds_ctx_message(ctx), "exceeds the pull-in voltage V_peak = "),
           "V above the peak: %d %s", rc, ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    rc = ds_reference_plate_stretches(ctx, &nh, Vp, &r);
    TCHECK(rc == DS_OK && r.s_lower == sp && r.s_upper == sp, "V = V_peak");
    rc = ds_reference_plate_stretches(ctx, &nh, 0.0, &r);
    TCHECK(rc == DS_OK && r.s_lower == 1.0 && !r.has_upper, "V = 0");
    double V;
    rc = ds_reference_plate_voltage(ctx, &nh, 0.9, &V);
    TCHECK(rc == DS_ERR_INPUT, "s < 1 accepted");
    ds_ctx_clear(ctx);
    ds_plate_in g5;
    plate(ctx, &g5, "gent", mu, 5);
    double s5, V5;
    rc = ds_reference_plate_peak(ctx, &g5, &s5, &V5);
    printf("Gent Jm = 5 (stiffens before any maximum): %s\n", ds_status_name(rc));
    TCHECK(rc == DS_NOT_CONVERGED, "Gent Jm = 5 should have no pull-in: %d", rc);
    ds_ctx_clear(ctx);
    rc = ds_reference_plate_voltage(ctx, &g5, 3.0, &V);
    TCHECK(rc == DS_DOMAIN, "Gent Jm = 5 at s = 3 (I1 - 3 = 15 > Jm): status %d", rc);
    ds_ctx_clear(ctx);
  }

  /* ---- keys */
  {
    ds_params *p = NULL;
    ds_plate_in in;
    ds_plate_load load;
    ds_params_create(ctx, &p);
    TCHECK(ds_reference_plate_from_params(ctx, p, &in, &load) == DS_OK && in.t == 0.001 && !load.has_V &&
               !load.has_stretch && in.mat.mu0 == 1e5,
           "plate defaults: %s", ds_ctx_message(ctx));
    ds_params_set(ctx, p, "load.V=30000");
    ds_params_set(ctx, p, "load.stretch=1.5");
    ds_params_set(ctx, p, "material.law=mooneyrivlin");
    ds_params_set(ctx, p, "material.mu1=4e4");
    ds_params_set(ctx, p, "material.mu2=6e4");
    int nk;
    const ds_keyspec *keys = ds_reference_plate_keys(&nk);
    TCHECK(ds_law_check_known(ctx, p, keys, nk) == DS_OK, "plate keys: %s", ds_ctx_message(ctx));
    TCHECK(ds_reference_plate_from_params(ctx, p, &in, &load) == DS_OK && load.has_V && load.V == 30000 &&
               load.has_stretch && load.stretch == 1.5 && in.mat.mu0 == 1e5,
           "plate keys read: %s", ds_ctx_message(ctx));
    ds_params_set(ctx, p, "load.stretch=0.5");
    int rc = ds_reference_plate_from_params(ctx, p, &in, &load);
    TCHECK(rc == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "--set load.stretch=0.5: must be >= 1"),
           "stretch < 1: %s", ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    ds_params_set(ctx, p, "model.efield=coupled");
    rc = ds_law_check_known(ctx, p, keys, nk);
    TCHECK(rc == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "unknown key model.efield"),
           "sector key rejected by the plate table: %s", ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    ds_params_destroy(&p);
  }

  TCHECK(ds_ctx_alloc_live(ctx) == 0, "allocations leaked: %ld", ds_ctx_alloc_live(ctx));
  ds_ctx_destroy(&ctx);
  return tdone();
}
