/* tests/t501_reference_sector.c: plane-strain dielectric sector reference (FORMULATION §8), all fields and laws.
 *
 * Case: R_mid = 0.02, t = 0.001, half chord 0.01, eps = 4e-11, V = 25000 (and V = 0), laws
 * neo-Hooke mu = 1e5, Mooney-Rivlin (4e4, 6e4), Arruda-Boyce (1e5, N = 8), Gent (1e5, Jm = 50);
 * fields coupled, uncoupled, constant. Checks and tolerances:
 * The reference is solved to the rounding floor; the tolerances are about 10 times the largest
 * differences measured (Release and Debug+ASan builds, x86-64 long double):
 *  - equilibrium (traction-free faces + zero moment) and stationarity of Pi are solved
 *    independently; their (a, omega) agree to 8.4e-16 relative (tolerance 1e-14);
 *  - residuals at the solution: sigma_rr(b)/mu0 and the moment by nested quadrature (scaled by
 *    mu0 t R), summed in extended precision: 9.3e-21 and 2.3e-19 (tolerances 1e-19, 2.5e-18);
 *  - constant field = homogeneous closed form (omega = lambda^2, a = A/lambda, dW/dlambda = 0) to
 *    1.9e-16 (a) and 3.9e-16 (omega) (tolerances 2e-15, 4e-15), solved from the undeformed state so
 *    the closed form is not the starting point; for neo-Hooke lambda^-4 = 1 - eps V^2/(mu t^2) exactly
 *    (2.1e-16, 2e-15);
 *  - plane strain has I1 = I2, so Mooney-Rivlin equals neo-Hooke with mu = mu1 + mu2 (1e-13:
 *    the two laws' kernels round differently);
 *  - V = 0 gives a = A, omega = 1 and zero displacements exactly (1e-15);
 *  - the start value does not matter (homogeneous vs undeformed start agree to 1e-12) and the
 *    64-point Gauss rule is converged (32 and 128 points give the same bits; tolerance 1e-15);
 *  - bad input and an unreachable state give the right statuses (DS_ERR_INPUT, positive).
 * Prints omega - 1 and the measured differences for every case.
 */
#include "core/ctx.h"
#include "core/params.h"
#include "app/reference.h"
#include "testutil.h"

#include <math.h>
#include <string.h>

static const char *const law_names[] = {"neohooke", "mooneyrivlin", "arrudaboyce", "gent"};
static const double law_prm[4][2] = {{1e5, 0}, {4e4, 6e4}, {1e5, 8}, {1e5, 50}};
static const char *const field_names[] = {"coupled", "uncoupled", "constant"};

static double rel(double a, double b)
{
  return fabs(a - b) / tmax(fabs(b), 1e-300);
}

static void setup(ds_ctx *ctx, ds_sector_in *in, int law, int field, double V)
{
  memset(in, 0, sizeof *in);
  int rc = ds_reference_material_init(ctx, &in->mat, law_names[law], law_prm[law], 4e-11);
  TCHECK(rc == DS_OK, "material %s: %s", law_names[law], ds_ctx_message(ctx));
  in->R = 0.02;
  in->t = 0.001;
  in->a_half = 0.01;
  in->V = V;
  in->efield = field;
}

int main(void)
{
  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx) != DS_OK)
    return 2;
  double worst_stat = 0, worst_res = 0;
  ds_sector_out nh[3];

  printf("%-13s %-10s %8s %24s %24s %10s %10s %10s\n", "law", "field", "V", "omega - 1", "a [m]", "eq-vs-Pi",
         "res_t", "res_m");
  for (int law = 0; law < 4; law++) {
    for (int field = 0; field < 3; field++) {
      for (int iv = 0; iv < 2; iv++) {
        double V = iv ? 0.0 : 25000.0;
        ds_sector_in in;
        ds_sector_out out;
        setup(ctx, &in, law, field, V);
        int rc = ds_reference_sector(ctx, &in, &out);
        TCHECK(rc == DS_OK, "%s %s V=%g: status %d: %s", law_names[law], field_names[field], V, rc,
               ds_ctx_message(ctx));
        if (rc != DS_OK) {
          ds_ctx_clear(ctx);
          continue;
        }
        printf("%-13s %-10s %8.0f %24.17g %24.17g %10.2e %10.2e %10.2e\n", law_names[law], field_names[field], V,
               out.omega - 1.0, out.a, out.stationarity_diff, out.res_traction, out.res_moment);
        const char *row = tfmt("%s %s V=%g", law_names[law], field_names[field], V);
        TFIG(row, "equilibrium vs stationarity", out.stationarity_diff, "<", 1e-14);
        TFIG(row, "traction residual", fabs(out.res_traction), "<", 1e-19);
        TFIG(row, "moment residual", fabs(out.res_moment), "<", 2.5e-18);
        tinfo(row, "omega - 1", out.omega - 1.0);
        worst_stat = tmax(worst_stat, out.stationarity_diff);
        worst_res = tmax(worst_res, tmax(fabs(out.res_traction), fabs(out.res_moment)));
        TCHECK(out.A == 0.0195 && out.B == 0.0205 && fabs(out.theta0 - M_PI / 6) < 1e-15, "geometry A, B, Theta0");
        TCHECK(fabs(out.thickness - (out.b - out.a)) < 1e-17 && fabs(out.r_mid - 0.5 * (out.a + out.b)) < 1e-17,
               "r_mid, thickness (a few ulps of b)");
        double T0 = out.theta0, rm = out.r_mid;
        TCHECK(out.ux_edge == 2.0 * (rm * sin(out.omega * T0) - in.R * sin(T0)) &&
                   out.uy_apex == in.R * cos(T0) - rm * cos(out.omega * T0) + rm - in.R,
               "displacement formulas");
        if (V == 0.0) {
          TCHECK(rel(out.a, out.A) < 1e-15 && fabs(out.omega - 1.0) < 1e-15 && fabs(out.ux_edge) < 1e-17 &&
                     fabs(out.uy_apex) < 1e-17 && fabs(out.hoop_mean - 1.0) < 1e-15,
                 "%s %s V=0: a/A-1 = %.3e, omega-1 = %.3e, ux = %.3e", law_names[law], field_names[field],
                 out.a / out.A - 1.0, out.omega - 1.0, out.ux_edge);
          continue;
        }
        if (law == 0)
          nh[field] = out;
        if (law == 1) {
          TCHECK(rel(out.a, nh[field].a) < 1e-13 && rel(out.omega, nh[field].omega) < 1e-13,
                 "Mooney-Rivlin (mu1 + mu2 = mu) differs from neo-Hooke in plane strain: %.3e %.3e",
                 rel(out.a, nh[field].a), rel(out.omega, nh[field].omega));
        }
        /* solve again from the undeformed state */
        ds_sector_out o2;
        in.start = 1;
        rc = ds_reference_sector(ctx, &in, &o2);
        TCHECK(rc == DS_OK, "undeformed start: %s", ds_ctx_message(ctx));
        ds_ctx_clear(ctx);
        if (rc == DS_OK)
          TCHECK(rel(o2.a, out.a) < 1e-12 && rel(o2.omega, out.omega) < 1e-12,
                 "%s %s: start values give different solutions: %.3e %.3e", law_names[law], field_names[field],
                 rel(o2.a, out.a), rel(o2.omega, out.omega));
        in.start = 0;
        if (field == DS_REF_CONSTANT) {
          double lam;
          rc = ds_reference_sector_homogeneous(ctx, &in, &lam);
          TCHECK(rc == DS_OK, "homogeneous: %s", ds_ctx_message(ctx));
          double ea = rel(o2.a, out.A / lam), eo = rel(o2.omega, lam * lam);
          printf("    constant field vs closed form (undeformed start): a %.2e, omega %.2e, lambda = %.17g\n", ea,
                 eo, lam);
          TFIG(tfmt("%s constant V=%g", law_names[law], V), "a vs closed form", ea, "<", 2e-15);
          TFIG(tfmt("%s constant V=%g", law_names[law], V), "omega vs closed form", eo, "<", 4e-15);
          TCHECK(rel(out.hoop_mean, lam) < 1e-12 && rel(out.hoop_mid, lam) < 1e-12, "uniform hoop stretch");
          if (law == 0) {
            double lam_nh = pow(1.0 - 4e-11 * V * V / (1e5 * 1e-6), -0.25);
            TFIG("neohooke constant V=25000", "lambda vs lambda^-4 = 1 - eps V^2/(mu t^2)", rel(lam, lam_nh), "<", 2e-15);
          }
        }
      }
    }
  }
  TCHECK(rel(nh[0].omega, nh[1].omega) > 1e-3 && rel(nh[1].omega, nh[2].omega) > 1e-3,
         "the three field variants should differ");

  /* quadrature convergence (neo-Hooke, coupled) */
  {
    ds_sector_in in;
    ds_sector_out o32, o128;
    setup(ctx, &in, 0, DS_REF_COUPLED, 25000.0);
    in.nquad = 32;
    TCHECK(ds_reference_sector(ctx, &in, &o32) == DS_OK, "nquad 32");
    in.nquad = 128;
    TCHECK(ds_reference_sector(ctx, &in, &o128) == DS_OK, "nquad 128");
    double d = tmax(rel(o32.omega, nh[0].omega), rel(o128.omega, nh[0].omega));
    d = tmax(d, tmax(rel(o32.a, nh[0].a), rel(o128.a, nh[0].a)));
    printf("quadrature 32/64/128 points: max relative difference %.2e\n", d);
    TFIG("neohooke coupled V=25000", "32/64/128-point quadrature difference", d, "<", 1e-15);
  }

  /* key table and parameters */
  {
    ds_params *p = NULL;
    ds_sector_in in;
    ds_sector_out out;
    ds_params_create(ctx, &p);
    int nk;
    const ds_keyspec *keys = ds_reference_sector_keys(&nk);
    TCHECK(ds_law_check_known(ctx, p, keys, nk) == DS_OK, "empty store");
    TCHECK(ds_reference_sector_from_params(ctx, p, &in) == DS_OK, "defaults: %s", ds_ctx_message(ctx));
    TCHECK(in.R == 0.02 && in.t == 0.001 && in.a_half == 0.01 && in.V == 25000 && in.efield == DS_REF_COUPLED &&
               in.mat.eps == 4e-11 && in.mat.prm[0] == 1e5 && strcmp(in.mat.law->law, "neohooke") == 0,
           "defaults");
    TCHECK(ds_reference_sector(ctx, &in, &out) == DS_OK && out.a == nh[0].a && out.omega == nh[0].omega,
           "defaults reproduce the neo-Hooke coupled case");
    ds_params_set(ctx, p, "model.efield=uncoupled");
    ds_params_set(ctx, p, "material.law=gent");
    ds_params_set(ctx, p, "material.mu=1e5");
    ds_params_set(ctx, p, "material.Jm=50");
    TCHECK(ds_law_check_known(ctx, p, keys, nk) == DS_OK, "known keys: %s", ds_ctx_message(ctx));
    TCHECK(ds_reference_sector_from_params(ctx, p, &in) == DS_OK && in.efield == DS_REF_UNCOUPLED &&
               in.mat.prm[1] == 50.0,
           "gent uncoupled from keys: %s", ds_ctx_message(ctx));
    ds_params_set(ctx, p, "material.law=mooneyrivlin");
    int rc = ds_reference_sector_from_params(ctx, p, &in);
    TCHECK(rc == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "[material] mu1: required key not set"),
           "mooneyrivlin without mu1: %s", ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    ds_params_set(ctx, p, "material.law=neohooke");
    ds_params_set(ctx, p, "geometry.a=0.03");
    rc = ds_reference_sector_from_params(ctx, p, &in);
    TCHECK(rc == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "--set geometry.a=0.03: the half chord must be <"),
           "a > R: %s", ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    ds_params_set(ctx, p, "geometry.a=0.01");
    ds_params_set(ctx, p, "model.field=coupled");
    rc = ds_law_check_known(ctx, p, keys, nk);
    TCHECK(rc == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "closest valid key: model.efield"), "unknown key: %s",
           ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    ds_params_destroy(&p);
  }

  /* no equilibrium: the constant field beyond the plane-strain limit eps V^2/(mu t^2) >= 1 */
  {
    ds_sector_in in;
    ds_sector_out out;
    setup(ctx, &in, 0, DS_REF_CONSTANT, 60000.0);
    int rc = ds_reference_sector(ctx, &in, &out);
    printf("constant field, V = 60000 (beyond the limit): status %s\n", ds_status_name(rc));
    TCHECK(rc > 0, "expected a numerical failure, got %d: %s", rc, ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    setup(ctx, &in, 0, DS_REF_COUPLED, 25000.0);
    in.a_half = 0.021;
    TCHECK(ds_reference_sector(ctx, &in, &out) == DS_ERR_INPUT, "a_half > R accepted");
    ds_ctx_clear(ctx);
    in.a_half = 0.02; /* a = R: the half circle of the paper's Fig. 9 (a/R = 1) */
    TCHECK(ds_reference_sector(ctx, &in, &out) == DS_OK && fabs(out.theta0 - M_PI / 2) < 1e-15,
           "a_half = R (half circle) rejected");
    ds_ctx_clear(ctx);
  }

  printf("worst equilibrium-vs-stationarity difference %.2e, worst residual %.2e\n", worst_stat, worst_res);
  TCHECK(ds_ctx_alloc_live(ctx) == 0, "allocations leaked: %ld", ds_ctx_alloc_live(ctx));
  ds_ctx_destroy(&ctx);
  return tdone();
}
