/* runtime/app/reference.h: mesh-free references (FORMULATION §8): free flat plate pull-in, plane-strain dielectric sector.
 *
 * Both references use the generated material-law kernels (DSK_KIND_LAW, "law_<name>") for Psi and
 * its derivatives, so they test exactly the laws the shell code uses: Psi(I1, I2) of an invariant
 * law, or Psi(l1, l2, l3) of a law in principal stretches (the same equations written with the
 * principal stress differences), and read the laws' constants through runtime/kernels/laws.h as
 * `deshell run` does. Units are SI.
 *
 * Plate (homogeneous, incompressible, equibiaxial in-plane stretch s, thickness stretch s^-2,
 * electrodes on both faces, voltage V, thickness t): I1 = 2s^2 + s^-4, I2 = s^4 + 2s^-2 and
 *     V(s) = t sqrt( 2 (Psi_1 + s^2 Psi_2)(s^-2 - s^-8) / eps ).
 * The peak (pull-in) is the first local maximum of V(s) for s > 1, found as the root of dV^2/ds.
 *
 * Sector (plane strain, annulus A <= R <= B, |Theta| <= Theta0, electrodes on R = A, B, free
 * faces and edges): r^2 = a^2 + (R^2 - A^2)/omega, theta = omega Theta; unknowns (a, omega) from
 * traction-free faces and zero edge moment, cross-checked by stationarity of the potential
 * Pi(a, omega) = int_A^B [Psi - (eps/2) e^2] R dR. See reference.c for the equations.
 */
#pragma once
#include "core/ctx.h"
#include "kernels/kernels.h"
#include "core/params.h"
#include "kernels/laws.h"

#define DS_REFERENCE_MAX_PRM DS_LAW_MAX_PRM

/* Electric-field variant of the sector (key model.efield). */
enum ds_ref_efield {
  DS_REF_COUPLED = 0,    /* e = V / (r ln(b/a)): Gauss's law in the deformed body */
  DS_REF_UNCOUPLED = 1,  /* e = lambda_theta V / (R ln(B/A)): undeformed-body field held fixed */
  DS_REF_CONSTANT = 2    /* e = lambda_theta V / (B - A): nominal field V/t */
};

/* The key value of an electric-field variant ("coupled", ...). */
const char *ds_reference_efield_name(int efield);

/* Material of a reference problem. */
typedef struct ds_ref_material {
  const dsk_law *desc;               /* the law (metadata), borrowed from the registry */
  const dsk_kernel *law;             /* its kernel law_<name> (kind DSK_KIND_LAW), borrowed */
  double prm[DS_REFERENCE_MAX_PRM];  /* law constants in desc->prm order [Pa or -] */
  double eps;                        /* permittivity [F/m] */
  double mu0;                        /* initial shear modulus [Pa]: 2(Psi_1 + Psi_2) at I1 = I2 = 3, or
                                        (W_11 + W_1)/2 at l = (1, 1, 1) for a law in stretches
                                        (mu for neo-Hooke and Gent, mu1 + mu2 for Mooney-Rivlin,
                                        sum_p mu_p alpha_p / 2 for Ogden) */
} ds_ref_material;

/* Set up a material from the name of a law of the registry (`deshell help reference` lists them).
 * [in] prm[nprm] in the law's order (dsk_law.prm), validated by ds_law_check (bounds and the law's
 * admissibility), eps [F/m]. [out] *m (mu0 computed). Returns DS_OK or DS_ERR_INPUT. */
int ds_reference_material_init(ds_ctx *ctx, ds_ref_material *m, const char *law, const double *prm, double eps);

/* Read material.law (default neohooke), the law's constants material.<constant> by ds_law_read
 * (as `deshell run` does: required unless the law gives a default; without material.law the
 * neo-Hooke constants default to their representative values, mu = 1e5 Pa) and material.eps
 * (default 4e-11 F/m). Keys of other laws that are set are reported with a warning in the log.
 * Returns DS_OK or DS_ERR_INPUT. */
int ds_reference_material_from_params(ds_ctx *ctx, const ds_params *p, ds_ref_material *m);

/* ---- plate pull-in ------------------------------------------------------------------------ */

typedef struct ds_plate_in {
  ds_ref_material mat;
  double t;  /* reference thickness [m] */
} ds_plate_in;

/* Optional loads read from the keys (flags tell which were given). */
typedef struct ds_plate_load {
  int has_V;        /* load.V given */
  double V;         /* [V] */
  int has_stretch;  /* load.stretch given */
  double stretch;   /* in-plane stretch s [-] */
} ds_plate_load;

typedef struct ds_plate_roots {
  double s_peak, V_peak;  /* pull-in stretch and voltage [-, V] */
  double s_lower;         /* root of V(s) = V on the rising branch, 1 <= s_lower <= s_peak */
  double s_upper;         /* first root beyond the peak (falling branch), NaN if none */
  int has_upper;          /* 1 if s_upper exists (a stiffening law may stay above V after the peak) */
} ds_plate_roots;

/* Keys read by ds_reference_plate_from_params but the law constants material.<constant>: table[*n],
 * static const (check a store with ds_law_check_known, which adds the constants of every law). */
const ds_keyspec *ds_reference_plate_keys(int *n);

/* Read geometry.t (default 0.001 m), the material keys, and the optional load.V, load.stretch.
 * Does not reject unknown keys (call ds_law_check_known with ds_reference_plate_keys for that).
 * [out] *in, *load (may be NULL). Returns DS_OK or DS_ERR_INPUT. */
int ds_reference_plate_from_params(ds_ctx *ctx, const ds_params *p, ds_plate_in *in, ds_plate_load *load);

/* Voltage V(s) of the homogeneous state with stretch s >= 1 [in] ; [out] *V [V].
 * Returns DS_OK, DS_ERR_INPUT (s < 1), DS_DOMAIN (s outside the law's domain, or Psi_1 + s^2 Psi_2 < 0). */
int ds_reference_plate_voltage(ds_ctx *ctx, const ds_plate_in *in, double s, double *V);

/* Derivative dV/ds [V] at s > 1. Same statuses as ds_reference_plate_voltage. */
int ds_reference_plate_dvoltage(ds_ctx *ctx, const ds_plate_in *in, double s, double *dVds);

/* Pull-in: the first local maximum of V(s), s > 1, as the root of dV^2/ds (Brent, bracketed by a
 * geometric scan). [out] *s_peak, *V_peak. Returns DS_OK, DS_NOT_CONVERGED (no maximum before
 * s = 1e3 or the law's domain limit: the law stiffens too fast for pull-in), DS_ERR_LIBRARY. */
int ds_reference_plate_peak(ds_ctx *ctx, const ds_plate_in *in, double *s_peak, double *V_peak);

/* The two stretches with V(s) = V for 0 <= V [in]: s_lower on the rising branch and s_upper on the
 * falling branch after the peak (if the curve reaches V again before rising). [out] *out.
 * Returns DS_OK, DS_NOT_CONVERGED if V > V_peak (no equilibrium below the pull-in stretch; the
 * message gives V_peak), DS_ERR_INPUT for V < 0. */
int ds_reference_plate_stretches(ds_ctx *ctx, const ds_plate_in *in, double V, ds_plate_roots *out);

/* ---- plane-strain sector ------------------------------------------------------------------ */

typedef struct ds_sector_in {
  ds_ref_material mat;
  double R;       /* reference midsurface radius R_mid [m] (geometry.R, default 0.02) */
  double t;       /* reference thickness [m] (geometry.t, default 0.001) */
  double a_half;  /* half chord of the arc [m] (geometry.a, default 0.01); Theta0 = asin(a_half/R) */
  double V;       /* voltage between the faces R = A, B [V] (load.V, default 25000) */
  int efield;     /* enum ds_ref_efield (model.efield, default coupled) */
  int nquad;      /* Gauss-Legendre points across the thickness; 0 = default 64 */
  int start;      /* start of the 2-D solves: 0 = homogeneous constant-field state (default, exact for
                     the constant field), 1 = undeformed state (a test of the solver's robustness) */
} ds_sector_in;

typedef struct ds_sector_out {
  double A, B;              /* reference inner/outer radius R_mid -/+ t/2 [m] */
  double theta0;            /* reference half opening angle [rad] */
  double a, b;              /* deformed inner/outer radius [m] */
  double omega;             /* opening-angle ratio theta/Theta [-] */
  double r_mid;             /* (a + b)/2 [m] */
  double thickness;         /* b - a [m] */
  double ux_edge;           /* roller displacement 2(r_mid sin(omega Theta0) - R sin Theta0) [m] */
  double uy_apex;           /* apex displacement R cos Theta0 - r_mid cos(omega Theta0) + r_mid - R [m] */
  double r_material;        /* deformed radius of the material midsurface R = R_mid: r(R_mid) [m] */
  double ux_edge_material;  /* ux_edge, uy_apex with r_material instead of r_mid: the displacement of */
  double uy_apex_material;  /* the material midsurface, i.e. what a shell model's midsurface measures [m] */
  double hoop_mean;         /* thickness average (1/t) int_A^B lambda_theta dR [-] */
  double hoop_mid;          /* lambda_theta at R = R_mid [-] */
  double a_pi, omega_pi;    /* solution of grad Pi = 0 (stationarity cross-check) */
  double stationarity_diff; /* max(|a - a_pi|/a, |omega - omega_pi|/omega) */
  double res_traction;      /* sigma_rr(b) / mu0 at the equilibrium solution */
  double res_moment;        /* int_a^b sigma_thetatheta r dr / (mu0 t R), sigma_rr by nested quadrature */
  double grad_pi;           /* |grad Pi| scaled by mu0 t R (per unit a/A and omega) at the equilibrium solution */
  int iterations;           /* root-finder iterations of the equilibrium solve */
  int iterations_pi;        /* root-finder iterations of the stationarity solve */
} ds_sector_out;

/* Keys read by ds_reference_sector_from_params but the law constants: table[*n], static const
 * (check a store with ds_law_check_known). */
const ds_keyspec *ds_reference_sector_keys(int *n);

/* Read geometry.R, geometry.t, geometry.a, load.V, model.efield and the material keys (defaults
 * above); checks 0 < a < R and t < 2R. Does not reject unknown keys. Returns DS_OK or DS_ERR_INPUT. */
int ds_reference_sector_from_params(ds_ctx *ctx, const ds_params *p, ds_sector_in *in);

/* Solve the sector: equilibrium (traction-free faces, zero moment) and, independently from the
 * same start, stationarity of Pi, both by gsl_multiroot hybrids to the rounding floor (~1e-16 in
 * a and omega; the two solutions agree to ~1e-15). [out] *out.
 * Returns DS_OK, DS_ERR_INPUT (bad geometry), DS_NOT_CONVERGED, DS_DOMAIN (the law's domain was
 * left, e.g. Gent lock-up), DS_ERR_MEMORY, DS_ERR_LIBRARY. */
int ds_reference_sector(ds_ctx *ctx, const ds_sector_in *in, ds_sector_out *out);

/* Closed form of the constant-field sector: the state is homogeneous with hoop stretch lambda,
 * omega = lambda^2, a = A/lambda, where dW/dlambda = 0 for W = Psi(I) - (eps/2)(lambda V/t)^2,
 * I = lambda^2 + lambda^-2 + 1 (first root with lambda >= 1). [out] *lambda.
 * Returns DS_OK, DS_NOT_CONVERGED (no root before lambda = 1e3 or the domain limit), DS_DOMAIN. */
int ds_reference_sector_homogeneous(ds_ctx *ctx, const ds_sector_in *in, double *lambda);

/* Scaled residuals at (a, omega) for tests: eq[0] = (R/(mu0 t)) int_a^b (s_rr - s_tt)/r dr,
 * eq[1] = (1/(mu0 t R)) int_a^b (s_rr - s_tt) r dr (zero moment, given eq[0] = 0), and
 * grad[0] = A dPi/da / (mu0 t R), grad[1] = dPi/domega / (mu0 t R). Either output may be NULL.
 * Returns DS_OK, DS_DOMAIN, DS_ERR_INPUT, DS_ERR_MEMORY. */
int ds_reference_sector_residual(ds_ctx *ctx, const ds_sector_in *in, double a, double omega, double eq[2],
                                 double grad[2]);

/* ---- elastica ----------------------------------------------------------------------------- */

/* Post-buckled inextensible cantilever column (clamped-free, axial end load P; Euler's elastica):
 * with p = sin(theta_tip / 2), P / P_cr = (2 K(p) / pi)^2 (P_cr = pi^2 EI / (4 L^2)), tip
 * deflection w / L = 2 p / K(p), shortening d / L = 2 - 2 E(p) / K(p) (K, E complete elliptic
 * integrals of modulus p). [in] ratio = P / P_cr >= 1; [out] *w, *d (per unit length L), *p.
 * Returns DS_OK, DS_ERR_INPUT (ratio < 1 or not finite), DS_NOT_CONVERGED, DS_ERR_LIBRARY. */
int ds_reference_elastica(ds_ctx *ctx, double ratio, double *w, double *d, double *p);

/* ---- thick sphere under voltage ----------------------------------------------------------- */

/* Incompressible thick spherical shell A <= R <= B (A = R_mid - t/2, B = R_mid + t/2) with
 * electrodes on both faces, traction-free, inflated uniformly to r^3 = R^3 + a^3 - A^3; the field
 * in the deformed body is e = V a b / ((b - a) r^2) (Gauss). Radial equilibrium with
 * sigma_tt - sigma_rr = 2 (l^2 - l^-4)(Psi_1 + l^2 Psi_2) - eps e^2, l = r / R, and
 * sigma_rr(a) = sigma_rr(b) = 0 give, for a given deformation, the voltage in closed form:
 *   V^2 = int_a^b 4 (l^2 - l^-4)(Psi_1 + l^2 Psi_2) / r dr / ( eps (a b / (b - a))^2 (a^-4 - b^-4) / 2 ).
 * [in] r_mid  deformed radius of the material midsurface R_mid (>= R_mid) [m]
 * [out] *V    voltage [V] (the load path V(r_mid) has a maximum: pull-in)
 * Returns DS_OK, DS_ERR_INPUT (bad sizes), DS_DOMAIN (a stretch outside the law's domain or
 * V^2 < 0), DS_ERR_MEMORY. */
int ds_reference_sphere_voltage(ds_ctx *ctx, const ds_ref_material *mat, double R_mid, double t, double r_mid,
                                double *V);
/* The same sphere with an internal pressure p [Pa] on its inner face as well (the balloon actuator): the
 * inner face carries sigma_rr(a) = -p, so p = I - V^2 den with I = int_a^b 4 (l^2 - l^-4)(Psi_1 + l^2 Psi_2)/r dr
 * and den = eps (a b / (b - a))^2 (a^-4 - b^-4) / 2. By incompressibility the cavity and the midsurface
 * enclose volumes that change alike, so p is also the follower pressure on the midsurface of a shell model
 * (its potential -p V_enclosed). ds_reference_sphere_voltage_p: V for (r_mid, p); ds_reference_sphere_pressure:
 * p for (r_mid, V). Returns as ds_reference_sphere_voltage (DS_DOMAIN: V^2 < 0). */
int ds_reference_sphere_voltage_p(ds_ctx *ctx, const ds_ref_material *mat, double R_mid, double t, double r_mid,
                                  double p, double *V);
int ds_reference_sphere_pressure(ds_ctx *ctx, const ds_ref_material *mat, double R_mid, double t, double r_mid,
                                 double V, double *p);
