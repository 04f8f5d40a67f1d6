/* runtime/app/reference.c: mesh-free references (FORMULATION §8), with GSL: plate pull-in, plane-strain dielectric sector.
 *
 * Plate. V^2(s) = (2t^2/eps) P(s) Q(s), P = Psi_1 + s^2 Psi_2, Q = s^-2 - s^-8 (Q by expm1 so it
 * is accurate near s = 1), and dV^2/ds = (2t^2/eps)(P'Q + PQ') with
 * P' = Psi_11 I1' + Psi_12 I2' + 2s Psi_2 + s^2 (Psi_12 I1' + Psi_22 I2'), I1' = 4s - 4s^-5,
 * I2' = 4s^3 - 4s^-3, Q' = -2s^-3 + 8s^-9. The peak is the first sign change of dV^2/ds
 * (geometric scan from s = 1, where dV^2/ds = 6 (2t^2/eps)(Psi_1 + Psi_2) > 0), refined by Brent;
 * the stretches for a given V are Brent roots of V^2(s) - V^2 on [1, s_peak] and on the falling
 * branch after the peak.
 *
 * Sector (FORMULATION §8). Everything is integrated in the reference radius R with n-point
 * Gauss-Legendre (default 64) on [A, B]; the integrands are smooth there. With
 * r^2 = a^2 + (R^2 - A^2)/omega, dr/dR = R/(omega r), lambda = lambda_theta = omega r/R,
 * I = I1 = I2 = lambda^2 + lambda^-2 + 1 and Psi' = dPsi/dI = Psi_1 + Psi_2,
 *     D = s_rr - s_tt = 2 Psi' (lambda^-2 - lambda^2) + eps e^2.
 * Equilibrium: sigma_rr(a) = 0 and radial equilibrium give sigma_rr(r) = -int_a^r D/r' dr', so
 *     F1 = int_a^b D/r dr = int_A^B D R/(omega r^2) dR = 0      (sigma_rr(b) = 0)
 * and, integrating by parts with sigma_rr(a) = sigma_rr(b) = 0,
 *     int_a^b sigma_tt r dr = int (sigma_rr - D) r dr = -1/2 int_a^b D r dr,
 * so the zero-moment condition is F2 = int_a^b D r dr = int_A^B D R/omega dR = 0. (The edge force
 * int sigma_tt dr = [r sigma_rr]_a^b vanishes with F1.) The moment is also evaluated directly with
 * sigma_rr from a nested quadrature (res_moment) as an independent check of this reduction.
 * Residuals are scaled to O(strain): (R_mid F1/(mu0 t), F2/(mu0 t R_mid)).
 * Stationarity: Pi = int_A^B [Psi(I) - (eps/2) e^2] R dR with analytic
 *     dPi/dx = int [Psi' dI/dlambda dlambda/dx - eps e de/dx] R dR,
 * dr/da = a/r, dr/domega = -(R^2 - A^2)/(2 omega^2 r), dlambda/dx = (omega/R) dr/dx (+ r/R for omega),
 * de/dx = (V/t) dlambda/dx (constant), (V/(R ln(B/A))) dlambda/dx (uncoupled),
 * -e (dr/dx / r + dL/dx / L) (coupled, L = ln(b/a), dL/da = a/b^2 - 1/a, dL/domega = -(B^2-A^2)/(2 omega^2 b^2)).
 * (scaled: (A dPi/da, dPi/domega)/(mu0 t R_mid)). Both systems are solved by
 * gsl_multiroot_fsolver_hybrids for y = (lambda_m, omega) (hoop stretch at R_mid, opening-angle
 * ratio; see y_to_a for why not (a, omega)) as offsets from the start point: the homogeneous
 * constant-field state, or if that fails, continuation in V from the undeformed state (4, 16, 64
 * steps); then once more from the rebased solution. The residual arithmetic is long double. The
 * equilibrium and stationarity solutions then agree to ~1e-15 (tests/t501).
 *
 * Failure: a law evaluation outside its domain makes the GSL callback return GSL_EDOM (reported
 * as DS_DOMAIN with the invariant); no convergence gives DS_NOT_CONVERGED.
 */
#include "app/reference.h"
#include "kernels/laws.h"
#include "app/geometry.h"
#include "core/keys.h"

#include <float.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_multiroots.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_sf_ellint.h>
#include <gsl/gsl_vector.h>
#include <math.h>
#include <string.h>

#define MAX_LAWS 64
#define NQUAD_DEFAULT 64
#define NQUAD_MAX 1024
#define ROOT_MAX_ITER 300
#define MULTIROOT_MAX_ITER 200


/* ---- keys ---------------------------------------------------------------------------------- */

/* the constants material.<constant> of every law are added by ds_law_check_known (runtime/kernels/laws.h) */
#define MATERIAL_KEYS                                                                                          \
  {"material.law", DS_KEY_CHOICE, .help = "a law of the registry (listed below); without it neo-Hooke with mu = 1e5 Pa"}, \
  {"material.eps", DS_KEY_DOUBLE, .help = "permittivity eps", .unit = "F/m", .def = "4e-11", .range = "> 0"}

static const ds_choice EFIELDS[] = {
    {{"coupled", "e = V / (r ln(b/a)): Gauss's law in the deformed body"}, DS_REF_COUPLED},
    {{"uncoupled", "e = lambda_theta V / (R ln(B/A)): the undeformed body's field"}, DS_REF_UNCOUPLED},
    {{"constant", "e = lambda_theta V / (B - A): the nominal field V/t"}, DS_REF_CONSTANT},
};
static const ds_registry EFIELD_R = DS_REGISTRY_ROWS("electric field", EFIELDS);

/* the geometric keys are the scene's (app/geometry.h): the same defaults and validity rules */
static const ds_keyspec sector_keys[] = {
    DS_KEY_GEOMETRY_R,
    DS_KEY_GEOMETRY_T,
    DS_KEY_GEOMETRY_A,
    MATERIAL_KEYS,
    {"load.V", DS_KEY_DOUBLE, .help = "voltage between the faces", .unit = "V", .def = "25000", .range = ">= 0"},
    {"model.efield", DS_KEY_CHOICE, .help = "electric field", .def = "coupled", .choices = &EFIELD_R},
};
#define NSECTOR ((int)(sizeof sector_keys / sizeof sector_keys[0]))

const char *ds_reference_efield_name(int v)
{
  for (int i = 0; i < EFIELD_R.n; i++)
    if (ds_choice_value(ds_registry_at(&EFIELD_R, i)) == v)
      return ds_registry_at(&EFIELD_R, i)->name;
  return "?";
}

static const ds_keyspec plate_keys[] = {
    DS_KEY_GEOMETRY_T,
    MATERIAL_KEYS,
    {"load.V", DS_KEY_DOUBLE, .help = "voltage: report the stretches s_lower, s_upper", .unit = "V", .range = ">= 0",
     .def_doc = "none"},
    {"load.stretch", DS_KEY_DOUBLE, .help = "in-plane stretch: report V(s)", .range = ">= 1", .def_doc = "none"},
};
#define NPLATE ((int)(sizeof plate_keys / sizeof plate_keys[0]))

const ds_keyspec *ds_reference_sector_keys(int *n)
{
  *n = (int)(sizeof sector_keys / sizeof sector_keys[0]);
  return sector_keys;
}

const ds_keyspec *ds_reference_plate_keys(int *n)
{
  *n = (int)(sizeof plate_keys / sizeof plate_keys[0]);
  return plate_keys;
}

/* ---- material -------------------------------------------------------------------------------- */

static int law_eval(const ds_ref_material *m, double I1, double I2, double out[6])
{
  return ds_law_eval(m->law, m->prm, I1, I2, out);
}

static int stretch_law(const ds_ref_material *m)
{
  return m->desc->form == DSK_LAW_STRETCHES;
}

/* W_i and W_ij of a law in principal stretches at (l1, l2, l3), o[10] as ds_law_eval_stretches */
static int law_eval3(const ds_ref_material *m, double l1, double l2, double l3, double o[10])
{
  return ds_law_eval_stretches(m->law, m->prm, l1, l2, l3, o);
}

/* Shape checks of the law kernel and the initial shear modulus mu0 from it: 2(Psi_1 + Psi_2) at
 * I1 = I2 = 3, or (W_11 + W_1)/2 at l = (1, 1, 1) for a law in stretches; m->desc, law, prm, eps set. */
static int material_finish(ds_ctx *ctx, ds_ref_material *m)
{
  const dsk_kernel *k = m->law;
  const int nin = stretch_law(m) ? 3 : 2;
  DS_CHECK(ctx, k->nin == nin && k->nout == 1 + nin + nin * (nin + 1) / 2 && k->nprm <= DS_REFERENCE_MAX_PRM,
           DS_ERR_INTERNAL, "kernel %s: expected a law kernel with %d inputs and at most %d constants (has %d, %d)",
           k->name, nin, DS_REFERENCE_MAX_PRM, k->nin, k->nprm);
  double o[10];
  if (stretch_law(m)) {
    DS_CHECK(ctx, law_eval3(m, 1.0, 1.0, 1.0, o) == 0, DS_ERR_INPUT,
             "material law %s: the undeformed state is outside its domain", k->law);
    m->mu0 = 0.5 * (o[4] + o[1]);
  } else {
    DS_CHECK(ctx, law_eval(m, 3.0, 3.0, o) == 0, DS_ERR_INPUT,
             "material law %s: the undeformed state I1 = I2 = 3 is outside its domain", k->law);
    m->mu0 = 2.0 * (o[1] + o[2]);
  }
  DS_CHECK(ctx, isfinite(m->mu0) && m->mu0 > 0.0, DS_ERR_INPUT,
           "material law %s: initial shear modulus %g must be > 0", k->law, m->mu0);
  return DS_OK;
}

static int material_kernel(ds_ctx *ctx, ds_ref_material *m, const char *law)
{
  m->desc = ds_law_find(law);
  DS_CHECK(ctx, m->desc, DS_ERR_INPUT, "material law '%s' is not in the registry", law);
  m->law = ds_law_kernel(m->desc);
  DS_CHECK(ctx, m->law, DS_ERR_INTERNAL, "material law '%s': no kernel law_%s in the registry", law, law);
  DS_CHECK(ctx, m->desc->nprm <= DS_REFERENCE_MAX_PRM && m->law->nprm == m->desc->nprm, DS_ERR_INTERNAL,
           "law %s: %d constants, kernel %s %d (at most %d)", law, m->desc->nprm, m->law->name, m->law->nprm,
           DS_REFERENCE_MAX_PRM);
  return DS_OK;
}

int ds_reference_material_init(ds_ctx *ctx, ds_ref_material *m, const char *law, const double *prm, double eps)
{
  DS_CHECK(ctx, m && law && prm, DS_ERR_INTERNAL, "ds_reference_material_init: NULL argument");
  memset(m, 0, sizeof *m);
  DS_CALL(ctx, material_kernel(ctx, m, law));
  DS_CHECK(ctx, isfinite(eps) && eps > 0.0, DS_ERR_INPUT, "permittivity eps = %g must be > 0", eps);
  DS_CALL(ctx, ds_law_check(ctx, m->desc, prm, NULL, NULL));
  memcpy(m->prm, prm, sizeof(double) * (size_t)m->desc->nprm);
  m->eps = eps;
  DS_CALL(ctx, material_finish(ctx, m));
  return DS_OK;
}

int ds_reference_material_from_params(ds_ctx *ctx, const ds_params *p, ds_ref_material *m)
{
  DS_CHECK(ctx, p && m, DS_ERR_INTERNAL, "ds_reference_material_from_params: NULL argument");
  memset(m, 0, sizeof *m);
  /* the choices are the laws in the registry, so a new law needs no edit here */
  const char *laws[MAX_LAWS + 1];
  int nl, n = 0;
  const dsk_law *all = ds_laws_all(&nl);
  for (int i = 0; i < nl && n < MAX_LAWS; i++)
    laws[n++] = all[i].name;
  laws[n] = NULL;
  DS_CHECK(ctx, n > 0, DS_ERR_INTERNAL, "no material laws in the registry");
  int idx;
  const char *def = ds_law_find("neohooke") ? "neohooke" : laws[0];
  DS_CALL(ctx, ds_params_get_choice(ctx, p, "material.law", def, DS_PARAM_DEFAULT, laws, &idx));
  DS_CALL(ctx, material_kernel(ctx, m, laws[idx]));
  /* the default law (no material.law) takes its representative constants unless they are given;
   * a law that is named needs its constants, as in a scene file */
  const int flags = ds_params_has(p, "material.law") ? 0 : DS_LAW_SAMPLE_DEFAULTS;
  DS_CALL(ctx, ds_law_read(ctx, p, m->desc, flags, m->prm, NULL));
  static const ds_keyspec material_keys[] = {MATERIAL_KEYS};
  DS_CALL(ctx, ds_key_double(ctx, p, material_keys, (int)(sizeof material_keys / sizeof material_keys[0]),
                             "material.eps", &m->eps));
  /* keys of other laws: harmless here but probably a mistake */
  static const char *const also[] = {"law", "eps", NULL};
  DS_CALL(ctx, ds_law_check_foreign(ctx, p, m->desc->name, m->desc, also, 1));
  DS_CALL(ctx, material_finish(ctx, m));
  return DS_OK;
}

/* ---- 1-D root finding ------------------------------------------------------------------------- */

/* Callback state shared by the 1-D problems: the function may set dom (left the law's domain). */
typedef struct cb1 {
  const ds_ref_material *m;
  double t;       /* plate thickness or sector thickness */
  double target;  /* V^2 target (plate) or eps V^2/t^2 (homogeneous sector) */
  int dom;        /* 1 once a law evaluation failed */
  double dom_s;   /* where */
} cb1;

/* Brent root of F on [lo, hi] with f(lo), f(hi) of opposite sign (or zero); stops at an interval of
 * a few ulps. Returns DS_OK, DS_DOMAIN (callback left the domain), DS_NOT_CONVERGED, DS_ERR_MEMORY. */
static int brent(ds_ctx *ctx, gsl_function *F, cb1 *cb, double lo, double hi, double *root, const char *what)
{
  double flo = GSL_FN_EVAL(F, lo), fhi = GSL_FN_EVAL(F, hi);
  if (cb->dom)
    return DS_ERROR(ctx, DS_DOMAIN, "%s: the material law left its domain at s = %.17g", what, cb->dom_s);
  if (flo == 0.0) {
    *root = lo;
    return DS_OK;
  }
  if (fhi == 0.0) {
    *root = hi;
    return DS_OK;
  }
  DS_CHECK(ctx, (flo < 0) != (fhi < 0), DS_ERR_INTERNAL, "%s: [%.17g, %.17g] does not bracket a root (f = %g, %g)",
           what, lo, hi, flo, fhi);
  gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  DS_CHECK(ctx, s, DS_ERR_MEMORY, "%s: gsl_root_fsolver_alloc failed", what);
  int rc = DS_OK;
  DS_GSL_GOTO(ctx, rc, done, gsl_root_fsolver_set(s, F, lo, hi), what);
  int ok = 0;
  for (int it = 0; it < ROOT_MAX_ITER && !ok; it++) {
    int st = gsl_root_fsolver_iterate(s);
    if (cb->dom) {
      rc = DS_ERROR(ctx, DS_DOMAIN, "%s: the material law left its domain at s = %.17g", what, cb->dom_s);
      goto done;
    }
    DS_GSL_GOTO(ctx, rc, done, st, what);
    double xl = gsl_root_fsolver_x_lower(s), xh = gsl_root_fsolver_x_upper(s);
    ok = gsl_root_test_interval(xl, xh, 0.0, 2.0 * DBL_EPSILON) == GSL_SUCCESS ||
         GSL_FN_EVAL(F, gsl_root_fsolver_root(s)) == 0.0;
    if (!ok && it == ROOT_MAX_ITER - 1 && fabs(xh - xl) <= 1e-13 * fabs(xh))
      ok = 1;
  }
  DS_CHECK_GOTO(ctx, rc, done, ok, DS_NOT_CONVERGED, "%s: Brent did not converge in %d iterations", what,
                ROOT_MAX_ITER);
  *root = gsl_root_fsolver_root(s);
done:
  gsl_root_fsolver_free(s);
  return rc;
}

/* ---- plate ------------------------------------------------------------------------------------ */

/* V^2(s) = (2t^2/eps) PQ and d(V^2)/ds for a law in principal stretches: with the equibiaxial
 * stress difference Delta = s W_1 - s^-2 W_3 at (s, s, s^-2), PQ = Delta/(2 s^4) (the invariant
 * form's P Q). */
static int plate_eval_stretches(const ds_ref_material *m, double t, double s, double *V2, double *dV2)
{
  double s2 = s * s, s3 = s2 * s, o[10];
  if (law_eval3(m, s, s, 1.0 / s2, o) != 0)
    return DS_DOMAIN;
  double D = s * o[1] - o[3] / s2;
  /* dW_i/ds = W_i1 + W_i2 - 2 s^-3 W_i3 along the path */
  double dW1 = o[4] + o[5] - 2.0 * o[6] / s3, dW3 = o[6] + o[8] - 2.0 * o[9] / s3;
  double dD = o[1] + s * dW1 + 2.0 * o[3] / s3 - dW3 / s2;
  double c = 2.0 * t * t / m->eps, s4 = s2 * s2;
  if (V2)
    *V2 = c * D / (2.0 * s4);
  if (dV2)
    *dV2 = c * (dD / (2.0 * s4) - 2.0 * D / (s4 * s));
  return 0;
}

/* V^2(s) and d(V^2)/ds at s >= 1. Returns 0 or DS_DOMAIN (law outside its domain). */
static int plate_eval(const ds_ref_material *m, double t, double s, double *V2, double *dV2)
{
  if (stretch_law(m))
    return plate_eval_stretches(m, t, s, V2, dV2);
  double s2 = s * s, si2 = 1.0 / s2, si6 = si2 * si2 * si2;
  double I1 = 2.0 * s2 + si2 * si2, I2 = s2 * s2 + 2.0 * si2;
  double o[6];
  if (law_eval(m, I1, I2, o) != 0)
    return DS_DOMAIN;
  double c = 2.0 * t * t / m->eps;
  double one_m = -expm1(-6.0 * log(s)); /* 1 - s^-6 */
  double P = o[1] + s2 * o[2], Q = si2 * one_m;
  double dI1 = 4.0 * s * one_m, dI2 = 4.0 * s * s2 * one_m;
  double dP = o[3] * dI1 + o[4] * dI2 + 2.0 * s * o[2] + s2 * (o[4] * dI1 + o[5] * dI2);
  double dQ = -2.0 * si2 / s + 8.0 * si6 * si2 / s;
  if (V2)
    *V2 = c * P * Q;
  if (dV2)
    *dV2 = c * (dP * Q + P * dQ);
  return 0;
}

static double cb_plate_g(double s, void *vp)
{
  cb1 *cb = vp;
  double g;
  if (plate_eval(cb->m, cb->t, s, NULL, &g)) {
    cb->dom = 1;
    cb->dom_s = s;
    return GSL_NAN;
  }
  return g;
}

static double cb_plate_f(double s, void *vp)
{
  cb1 *cb = vp;
  double V2;
  if (plate_eval(cb->m, cb->t, s, &V2, NULL)) {
    cb->dom = 1;
    cb->dom_s = s;
    return GSL_NAN;
  }
  return V2 - cb->target;
}

static int plate_check(ds_ctx *ctx, const ds_plate_in *in)
{
  DS_CHECK(ctx, in && in->mat.law, DS_ERR_INTERNAL, "plate reference: no material law");
  DS_CHECK(ctx, isfinite(in->t) && in->t > 0.0, DS_ERR_INPUT, "plate reference: thickness t = %g must be > 0",
           in->t);
  DS_CHECK(ctx, isfinite(in->mat.eps) && in->mat.eps > 0.0, DS_ERR_INPUT,
           "plate reference: permittivity eps = %g must be > 0", in->mat.eps);
  return DS_OK;
}

int ds_reference_plate_voltage(ds_ctx *ctx, const ds_plate_in *in, double s, double *V)
{
  DS_CALL(ctx, plate_check(ctx, in));
  DS_CHECK(ctx, isfinite(s) && s >= 1.0, DS_ERR_INPUT, "plate reference: stretch s = %g must be >= 1", s);
  double V2;
  DS_CHECK(ctx, plate_eval(&in->mat, in->t, s, &V2, NULL) == 0, DS_DOMAIN,
           "plate reference: s = %.17g is outside the domain of law %s", s, in->mat.law->law);
  DS_CHECK(ctx, V2 >= 0.0, DS_DOMAIN, "plate reference: Psi_1 + s^2 Psi_2 < 0 at s = %.17g (law %s)", s,
           in->mat.law->law);
  *V = sqrt(V2);
  return DS_OK;
}

int ds_reference_plate_dvoltage(ds_ctx *ctx, const ds_plate_in *in, double s, double *dVds)
{
  DS_CALL(ctx, plate_check(ctx, in));
  DS_CHECK(ctx, isfinite(s) && s > 1.0, DS_ERR_INPUT, "plate reference: dV/ds needs s > 1 (s = %g)", s);
  double V2, dV2;
  DS_CHECK(ctx, plate_eval(&in->mat, in->t, s, &V2, &dV2) == 0, DS_DOMAIN,
           "plate reference: s = %.17g is outside the domain of law %s", s, in->mat.law->law);
  DS_CHECK(ctx, V2 > 0.0, DS_DOMAIN, "plate reference: Psi_1 + s^2 Psi_2 <= 0 at s = %.17g (law %s)", s,
           in->mat.law->law);
  *dVds = dV2 / (2.0 * sqrt(V2));
  return DS_OK;
}

/* Advance s by the factor (1 + *h), halving *h while the law rejects the new point.
 * Returns 1 with *s_new, or 0 if the domain limit is closer than a relative 1e-12. */
static int plate_step(const ds_ref_material *m, double t, double s, double *h, double *s_new)
{
  while (*h > 1e-12) {
    double sn = s * (1.0 + *h), V2;
    if (plate_eval(m, t, sn, &V2, NULL) == 0) {
      *s_new = sn;
      return 1;
    }
    *h *= 0.5;
  }
  return 0;
}

int ds_reference_plate_peak(ds_ctx *ctx, const ds_plate_in *in, double *s_peak, double *V_peak)
{
  DS_CALL(ctx, plate_check(ctx, in));
  const ds_ref_material *m = &in->mat;
  const double s_max = 1e3;
  double s = 1.0, h = 0.01, g;
  DS_CHECK(ctx, plate_eval(m, in->t, 1.0, NULL, &g) == 0 && g > 0.0, DS_ERR_INPUT,
           "plate reference: V(s) does not rise from s = 1 (law %s)", m->law->law);
  for (;;) {
    double sn, gn;
    if (!plate_step(m, in->t, s, &h, &sn))
      return DS_ERROR(ctx, DS_NOT_CONVERGED,
                      "plate reference: V(s) has no maximum before the domain limit s = %.6g of law %s "
                      "(no pull-in: the law stiffens first)", s, m->law->law);
    DS_CHECK(ctx, plate_eval(m, in->t, sn, NULL, &gn) == 0, DS_ERR_INTERNAL, "plate_eval failed after a step");
    if (gn <= 0.0) {
      cb1 cb = {.m = m, .t = in->t};
      gsl_function F = {cb_plate_g, &cb};
      DS_CALL(ctx, brent(ctx, &F, &cb, s, sn, s_peak, "plate pull-in stretch (root of dV^2/ds)"));
      DS_CALL(ctx, ds_reference_plate_voltage(ctx, in, *s_peak, V_peak));
      return DS_OK;
    }
    s = sn;
    DS_CHECK(ctx, s < s_max, DS_NOT_CONVERGED,
             "plate reference: V(s) has no maximum for 1 < s < %g (law %s: no pull-in)", s_max, m->law->law);
    h = fmin(1.05 * h, 0.5);
  }
}

int ds_reference_plate_stretches(ds_ctx *ctx, const ds_plate_in *in, double V, ds_plate_roots *out)
{
  DS_CALL(ctx, plate_check(ctx, in));
  DS_CHECK(ctx, isfinite(V) && V >= 0.0, DS_ERR_INPUT, "plate reference: voltage V = %g must be >= 0", V);
  const ds_ref_material *m = &in->mat;
  out->s_upper = GSL_NAN;
  out->has_upper = 0;
  DS_CALL(ctx, ds_reference_plate_peak(ctx, in, &out->s_peak, &out->V_peak));
  if (V > out->V_peak)
    return DS_ERROR(ctx, DS_NOT_CONVERGED,
                    "plate reference: V = %.17g exceeds the pull-in voltage V_peak = %.17g (at s = %.17g): no "
                    "equilibrium on the stable branch", V, out->V_peak, out->s_peak);
  if (V == out->V_peak) {
    out->s_lower = out->s_upper = out->s_peak;
    out->has_upper = 1;
    return DS_OK;
  }
  if (V == 0.0) {
    out->s_lower = 1.0;
    return DS_OK;
  }
  cb1 cb = {.m = m, .t = in->t, .target = V * V};
  gsl_function F = {cb_plate_f, &cb};
  DS_CALL(ctx, brent(ctx, &F, &cb, 1.0, out->s_peak, &out->s_lower, "plate stretch on the rising branch"));
  /* falling branch: scan from the peak until V(s) < V, or until V(s) turns up again */
  const double s_max = 1e6;
  double s = out->s_peak, h = 0.01;
  for (;;) {
    double sn, V2, g;
    if (!plate_step(m, in->t, s, &h, &sn) || sn > s_max)
      return DS_OK;
    DS_CHECK(ctx, plate_eval(m, in->t, sn, &V2, &g) == 0, DS_ERR_INTERNAL, "plate_eval failed after a step");
    double hi = sn;
    if (V2 >= V * V && g > 0.0) {
      /* a valley lies in (s, sn): does V(s) dip below V there? */
      cb1 cbg = {.m = m, .t = in->t};
      gsl_function G = {cb_plate_g, &cbg};
      double sv, V2v;
      DS_CALL(ctx, brent(ctx, &G, &cbg, s, sn, &sv, "plate valley stretch (root of dV^2/ds)"));
      DS_CHECK(ctx, plate_eval(m, in->t, sv, &V2v, NULL) == 0, DS_ERR_INTERNAL, "plate_eval failed at the valley");
      if (V2v >= V * V)
        return DS_OK; /* the curve stays above V: only the stiffened branch far away reaches it */
      hi = sv;
      V2 = V2v;
    }
    if (V2 < V * V) {
      DS_CALL(ctx, brent(ctx, &F, &cb, s, hi, &out->s_upper, "plate stretch on the falling branch"));
      out->has_upper = 1;
      return DS_OK;
    }
    s = sn;
    h = fmin(1.1 * h, 1.0);
  }
}

int ds_reference_plate_from_params(ds_ctx *ctx, const ds_params *p, ds_plate_in *in, ds_plate_load *load)
{
  DS_CHECK(ctx, p && in, DS_ERR_INTERNAL, "ds_reference_plate_from_params: NULL argument");
  memset(in, 0, sizeof *in);
  DS_CALL(ctx, ds_reference_material_from_params(ctx, p, &in->mat));
  DS_CALL(ctx, ds_key_double(ctx, p, plate_keys, NPLATE, "geometry.t", &in->t));
  if (load) {
    memset(load, 0, sizeof *load);
    load->has_V = ds_params_has(p, "load.V");
    if (load->has_V)
      DS_CALL(ctx, ds_key_double_or(ctx, p, plate_keys, NPLATE, "load.V", 0.0, &load->V));
    load->has_stretch = ds_params_has(p, "load.stretch");
    if (load->has_stretch)
      DS_CALL(ctx, ds_key_double_or(ctx, p, plate_keys, NPLATE, "load.stretch", 1.0, &load->stretch));
  }
  return DS_OK;
}

/* ---- sector: homogeneous constant-field state ------------------------------------------------ */

/* h(lambda) = dW/dlambda / lambda = 2 Psi'(I) (1 - lambda^-4) - eps V^2/t^2
 * (stretch form: dW/dlambda = W_1 - lambda^-2 W_2 at (lambda, 1/lambda, 1)). */
static double cb_homog(double lam, void *vp)
{
  cb1 *cb = vp;
  if (stretch_law(cb->m)) {
    double o[10];
    if (law_eval3(cb->m, lam, 1.0 / lam, 1.0, o) != 0) {
      cb->dom = 1;
      cb->dom_s = lam;
      return GSL_NAN;
    }
    return (o[1] - o[2] / (lam * lam)) / lam - cb->target;
  }
  double l2 = lam * lam, I = l2 + 1.0 / l2 + 1.0, o[6];
  if (law_eval(cb->m, I, I, o) != 0) {
    cb->dom = 1;
    cb->dom_s = lam;
    return GSL_NAN;
  }
  return 2.0 * (o[1] + o[2]) * (-expm1(-4.0 * log(lam))) - cb->target;
}

int ds_reference_sector_homogeneous(ds_ctx *ctx, const ds_sector_in *in, double *lambda)
{
  DS_CHECK(ctx, in && in->mat.law && lambda, DS_ERR_INTERNAL, "ds_reference_sector_homogeneous: NULL argument");
  DS_CHECK(ctx, isfinite(in->t) && in->t > 0.0 && isfinite(in->V), DS_ERR_INPUT,
           "sector reference: bad thickness t = %g or voltage V = %g", in->t, in->V);
  cb1 cb = {.m = &in->mat, .t = in->t, .target = in->mat.eps * in->V * in->V / (in->t * in->t)};
  if (cb.target == 0.0) {
    *lambda = 1.0;
    return DS_OK;
  }
  gsl_function F = {cb_homog, &cb};
  double lam = 1.0, h = 0.01;
  for (;;) {
    double ln = lam * (1.0 + h), f = cb_homog(ln, &cb);
    if (cb.dom) {
      cb.dom = 0;
      h *= 0.5;
      DS_CHECK(ctx, h > 1e-12, DS_NOT_CONVERGED,
               "sector reference: no homogeneous equilibrium before the domain limit lambda = %.6g of law %s", lam,
               in->mat.law->law);
      continue;
    }
    if (f >= 0.0) {
      DS_CALL(ctx, brent(ctx, &F, &cb, lam, ln, lambda, "homogeneous constant-field hoop stretch"));
      return DS_OK;
    }
    lam = ln;
    DS_CHECK(ctx, lam < 1e3, DS_NOT_CONVERGED,
             "sector reference: no homogeneous equilibrium for lambda < 1e3 (eps V^2/t^2 = %g exceeds the law's "
             "plane-strain limit)", cb.target);
    h = fmin(1.05 * h, 0.5);
  }
}

/* ---- sector: residuals ---------------------------------------------------------------------- */

/* The residual integrands are evaluated in long double (x87 extended on x86-64): the bending
 * residual is a small difference of membrane-size terms and changes only ~1e-4 per unit of omega
 * at fixed lambda_m (t/R = 0.05), so rounding r, lambda, e or a to double would limit omega to
 * ~1e-13. With extended intermediates the floor is ~1e-16 (where long double is double, ~1e-13). */
typedef long double xreal;

typedef struct sector_ws {
  const ds_ref_material *m;
  int efield;
  double A, B, Rm, t;   /* geometry [m]; t = B - A */
  double V;             /* voltage of the current (continuation) step [V] */
  double L0;            /* ln(B/A) */
  double scale;         /* mu0 t R_mid: residual scale [Pa m^2] */
  int nq;
  double *xq, *wq;      /* [nq] Gauss-Legendre nodes and weights on [A, B] */
  const gsl_integration_glfixed_table *tab;
  xreal base[2];        /* start point (lambda_m, omega) of the current 2-D solve; unknowns are offsets */
  int dom;              /* 1 once a law evaluation failed */
  double dom_I, dom_R;  /* where */
  int off;              /* 1 once an iterate left a > 0, omega > 0 */
} sector_ws;

/* Pointwise quantities at reference radius R. */
typedef struct spoint {
  xreal r, lam, I, e, D;
  xreal dW;             /* dW/dlambda of the plane-strain state (lambda, 1/lambda, 1) */
  xreal dlam[2], de[2]; /* derivatives with respect to (a, omega) (only if wanted) */
} spoint;

/* Per-(a, omega) data of the coupled field: L = ln(b/a) and its derivatives. */
typedef struct sglobal {
  xreal a, om, L, dL[2];
} sglobal;

static void sector_global(const sector_ws *w, xreal a, xreal om, sglobal *g)
{
  xreal A = w->A, B = w->B, al = a, oml = om;
  xreal d = (B - A) * (B + A); /* B^2 - A^2 */
  xreal b2 = al * al + d / oml;
  g->a = al;
  g->om = oml;
  g->L = 0.5L * log1pl(d / (oml * al * al));
  g->dL[0] = al / b2 - 1.0L / al;
  g->dL[1] = -d / (2.0L * oml * oml * b2);
}

/* Evaluate at R; with deriv, also d lambda and d e with respect to (a, omega). Returns 0 or GSL_EDOM. */
static int sector_point(sector_ws *w, const sglobal *g, double Rd, int deriv, spoint *q)
{
  xreal a = g->a, om = g->om, R = Rd, A = w->A;
  xreal dR = (R - A) * (R + A); /* R^2 - A^2 */
  xreal r2 = a * a + dR / om;
  if (!(r2 > 0.0L))
    return GSL_EDOM;
  xreal r = sqrtl(r2), lam = om * r / R, l2 = lam * lam;
  xreal I = l2 + 1.0L / l2 + 1.0L;
  double o[10];
  const int sl = stretch_law(w->m);
  if (sl ? law_eval3(w->m, (double)lam, (double)(1.0L / lam), 1.0, o) != 0 : law_eval(w->m, (double)I, (double)I, o) != 0) {
    if (!w->dom) {
      w->dom = 1;
      w->dom_I = (double)I;
      w->dom_R = Rd;
    }
    return GSL_EDOM;
  }
  q->r = r;
  q->lam = lam;
  q->I = I;
  xreal dpsi = (xreal)o[1] + (xreal)o[2];                        /* Psi_1 + Psi_2 */
  if (sl)
    q->dW = (xreal)o[1] - (xreal)o[2] / l2;                       /* W_1 - lambda^-2 W_2 */
  else
    q->dW = dpsi * (2.0L * lam - 2.0L / (lam * lam * lam));       /* Psi' dI/dlambda */
  xreal V = w->V, L0 = w->L0, t = w->t;
  switch (w->efield) {
  case DS_REF_COUPLED: q->e = V / (r * g->L); break;
  case DS_REF_UNCOUPLED: q->e = lam * V / (R * L0); break;
  default: q->e = lam * V / t; break;
  }
  /* sigma_rr - sigma_tt = -lambda dW/dlambda + eps e^2 (invariant form: 2 Psi' (lambda^-2 - lambda^2)) */
  q->D = (sl ? -lam * q->dW : 2.0L * dpsi * (1.0L / l2 - l2)) + (xreal)w->m->eps * q->e * q->e;
  if (deriv) {
    xreal dr[2] = {a / r, -dR / (2.0L * om * om * r)};
    q->dlam[0] = om / R * dr[0];
    q->dlam[1] = r / R + om / R * dr[1];
    for (int k = 0; k < 2; k++) {
      switch (w->efield) {
      case DS_REF_COUPLED: q->de[k] = -q->e * (dr[k] / r + g->dL[k] / g->L); break;
      case DS_REF_UNCOUPLED: q->de[k] = V / (R * L0) * q->dlam[k]; break;
      default: q->de[k] = V / t * q->dlam[k]; break;
      }
    }
  }
  return 0;
}

/* Equilibrium residuals (scaled) at (a, omega). */
static int sector_eq(sector_ws *w, xreal a, xreal om, double f[2])
{
  if (!(a > 0.0L) || !(om > 0.0L) || !isfinite(a) || !isfinite(om))
    return GSL_EDOM;
  sglobal g;
  sector_global(w, a, om, &g);
  xreal F1 = 0.0L, F2 = 0.0L;
  for (int i = 0; i < w->nq; i++) {
    spoint q;
    int st = sector_point(w, &g, w->xq[i], 0, &q);
    if (st)
      return st;
    xreal wR = (xreal)w->wq[i] * (xreal)w->xq[i] / g.om;
    F1 += wR * q.D / (q.r * q.r);
    F2 += wR * q.D;
  }
  f[0] = (double)(F1 * (xreal)w->Rm * (xreal)w->Rm / (xreal)w->scale); /* = R_mid F1/(mu0 t) */
  f[1] = (double)(F2 / (xreal)w->scale);
  return 0;
}

/* Scaled gradient of Pi at (a, omega): (A dPi/da, dPi/domega) / (mu0 t R_mid). */
static int sector_grad(sector_ws *w, xreal a, xreal om, double gr[2])
{
  if (!(a > 0.0L) || !(om > 0.0L) || !isfinite(a) || !isfinite(om))
    return GSL_EDOM;
  sglobal g;
  sector_global(w, a, om, &g);
  xreal G[2] = {0.0L, 0.0L}, eps = w->m->eps;
  for (int i = 0; i < w->nq; i++) {
    spoint q;
    int st = sector_point(w, &g, w->xq[i], 1, &q);
    if (st)
      return st;
    xreal wR = (xreal)w->wq[i] * (xreal)w->xq[i];
    for (int k = 0; k < 2; k++)
      G[k] += wR * (q.dW * q.dlam[k] - eps * q.e * q.de[k]);
  }
  gr[0] = (double)((xreal)w->A * G[0] / (xreal)w->scale);
  gr[1] = (double)(G[1] / (xreal)w->scale);
  return 0;
}

/* Unknowns of the 2-D solves: y = (lambda_m, omega), lambda_m = hoop stretch at R = R_mid. In
 * (a/A, omega) the Jacobian is nearly singular (membrane and bending modes mix, condition
 * ~ (R/t)^2) and hybrids creeps along the valley; lambda_m^2 R_m^2 = omega^2 a^2 + omega (R_m^2 - A^2)
 * separates the membrane mode (lambda_m) from the bending mode (omega at fixed lambda_m).
 * The bending mode is still soft (the residual changes ~1e-4 per unit of omega at fixed lambda_m
 * for t/R = 0.05), so a one-ulp error in lambda_m would move omega by ~1e-12: GSL therefore iterates
 * on the offsets z = y - base from the start point, and y, a are formed in extended precision. */
static int y_to_a(const sector_ws *w, xreal lm, xreal om, xreal *a)
{
  xreal Rm = w->Rm, A = w->A;
  xreal a2 = (lm * lm * Rm * Rm - om * (Rm - A) * (Rm + A)) / (om * om);
  if (!(lm > 0.0L) || !(om > 0.0L) || !(a2 > 0.0L) || !isfinite(a2))
    return GSL_EDOM;
  *a = sqrtl(a2);
  return GSL_SUCCESS;
}

/* (a, omega) of the offsets z (a GSL vector). */
static int z_to_a(sector_ws *w, const gsl_vector *z, xreal *a, xreal *om)
{
  xreal lm = w->base[0] + (xreal)gsl_vector_get(z, 0);
  *om = w->base[1] + (xreal)gsl_vector_get(z, 1);
  int st = y_to_a(w, lm, *om, a);
  if (st)
    w->off = 1;
  return st;
}

static int gsl_eq(const gsl_vector *y, void *vp, gsl_vector *f)
{
  sector_ws *w = vp;
  double r[2];
  xreal a, om;
  int st = z_to_a(w, y, &a, &om);
  if (st == GSL_SUCCESS)
    st = sector_eq(w, a, om, r);
  if (st)
    return st;
  gsl_vector_set(f, 0, r[0]);
  gsl_vector_set(f, 1, r[1]);
  return GSL_SUCCESS;
}

static int gsl_grad(const gsl_vector *y, void *vp, gsl_vector *f)
{
  sector_ws *w = vp;
  double r[2];
  xreal a, om;
  int st = z_to_a(w, y, &a, &om);
  if (st == GSL_SUCCESS)
    st = sector_grad(w, a, om, r);
  if (st)
    return st;
  gsl_vector_set(f, 0, r[0]);
  gsl_vector_set(f, 1, r[1]);
  return GSL_SUCCESS;
}

/* Set up geometry and quadrature. Owns w->xq/wq/tab (sector_ws_free). */
static int sector_ws_init(ds_ctx *ctx, const ds_sector_in *in, sector_ws *w)
{
  memset(w, 0, sizeof *w);
  DS_CHECK(ctx, in && in->mat.law, DS_ERR_INTERNAL, "sector reference: no material law");
  DS_CHECK(ctx, isfinite(in->R) && isfinite(in->t) && isfinite(in->a_half) && isfinite(in->V), DS_ERR_INPUT,
           "sector reference: non-finite input");
  DS_CHECK(ctx, in->R > 0.0 && in->t > 0.0 && in->t < 2.0 * in->R, DS_ERR_INPUT,
           "sector reference: need 0 < t < 2R (R = %g, t = %g)", in->R, in->t);
  DS_CHECK(ctx, in->a_half > 0.0 && in->a_half <= in->R, DS_ERR_INPUT,
           "sector reference: need 0 < a <= R for the half chord (a = %g, R = %g)", in->a_half, in->R);
  DS_CHECK(ctx, in->efield >= DS_REF_COUPLED && in->efield <= DS_REF_CONSTANT, DS_ERR_INPUT,
           "sector reference: unknown field variant %d", in->efield);
  DS_CHECK(ctx, isfinite(in->mat.eps) && in->mat.eps > 0.0 && in->mat.mu0 > 0.0, DS_ERR_INPUT,
           "sector reference: material not set up (eps = %g, mu0 = %g)", in->mat.eps, in->mat.mu0);
  DS_CHECK(ctx, in->start == 0 || in->start == 1, DS_ERR_INPUT, "sector reference: start = %d must be 0 or 1",
           in->start);
  int nq = in->nquad > 0 ? in->nquad : NQUAD_DEFAULT;
  DS_CHECK(ctx, nq >= 2 && nq <= NQUAD_MAX, DS_ERR_INPUT, "sector reference: nquad = %d must be in [2, %d]", nq,
           NQUAD_MAX);
  w->m = &in->mat;
  w->efield = in->efield;
  w->Rm = in->R;
  w->A = in->R - 0.5 * in->t;
  w->B = in->R + 0.5 * in->t;
  w->t = in->t;
  w->V = in->V;
  w->L0 = log1p(in->t / w->A);
  w->scale = in->mat.mu0 * in->t * in->R;
  w->nq = nq;
  gsl_integration_glfixed_table *tab = gsl_integration_glfixed_table_alloc((size_t)nq);
  DS_CHECK(ctx, tab, DS_ERR_MEMORY, "gsl_integration_glfixed_table_alloc(%d) failed", nq);
  w->tab = tab;
  w->xq = ds_malloc(ctx, (size_t)nq, sizeof(double));
  w->wq = ds_malloc(ctx, (size_t)nq, sizeof(double));
  if (!w->xq || !w->wq) {
    ds_free(ctx, w->xq);
    ds_free(ctx, w->wq);
    gsl_integration_glfixed_table_free(tab);
    w->xq = w->wq = NULL;
    w->tab = NULL;
    return ds_ctx_trace(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__);
  }
  for (int i = 0; i < nq; i++) {
    int st = gsl_integration_glfixed_point(w->A, w->B, (size_t)i, &w->xq[i], &w->wq[i], tab);
    if (st) {
      int rc = ds_gsl_status(ctx, st, __FILE__, __LINE__, __func__, "gsl_integration_glfixed_point");
      ds_free(ctx, w->xq);
      ds_free(ctx, w->wq);
      gsl_integration_glfixed_table_free(tab);
      w->xq = w->wq = NULL;
      w->tab = NULL;
      return rc;
    }
  }
  return DS_OK;
}

static void sector_ws_free(ds_ctx *ctx, sector_ws *w)
{
  ds_free(ctx, w->xq);
  ds_free(ctx, w->wq);
  if (w->tab)
    gsl_integration_glfixed_table_free((gsl_integration_glfixed_table *)w->tab);
  w->xq = w->wq = NULL;
  w->tab = NULL;
}

/* Why a 2-D solve failed (kept out of ctx until the last attempt). */
typedef struct fail_info {
  int code;
  char why[256];
} fail_info;

/* Solve eq (which = 0) or grad Pi (which = 1) = 0 for the offsets x[2] = z from w->base at the
 * current w->V. Converged when a step is below STEP_TOL (absolute, on lambda_m and omega of order
 * one), or when hybrids stops making progress with a residual below RES_TOL (the rounding floor
 * of the scaled residuals is ~1e-19 with neo-Hooke and ~1e-17 with laws whose Psi' the
 * double-precision kernel rounds). Returns 0 (x updated) or a DS status with fi filled; records
 * nothing in ctx. */
#define STEP_TOL 1e-16
#define RES_TOL 1e-15
static int solve2(sector_ws *w, int which, double x[2], int *iters, fail_info *fi)
{
  gsl_multiroot_function F = {which ? gsl_grad : gsl_eq, 2, w};
  gsl_multiroot_fsolver *s = gsl_multiroot_fsolver_alloc(gsl_multiroot_fsolver_hybrids, 2);
  gsl_vector *xv = gsl_vector_alloc(2);
  int rc = 0;
  *iters = 0;
  if (!s || !xv) {
    fi->code = DS_ERR_MEMORY;
    snprintf(fi->why, sizeof fi->why, "gsl_multiroot_fsolver_alloc failed");
    rc = DS_ERR_MEMORY;
    goto done;
  }
  gsl_vector_set(xv, 0, x[0]);
  gsl_vector_set(xv, 1, x[1]);
  w->dom = 0;
  w->off = 0;
  int st = gsl_multiroot_fsolver_set(s, &F, xv);
  int converged = 0;
  if (st == GSL_SUCCESS && fmax(fabs(gsl_vector_get(s->f, 0)), fabs(gsl_vector_get(s->f, 1))) == 0.0)
    converged = 1;
  for (int it = 0; st == GSL_SUCCESS && !converged && it < MULTIROOT_MAX_ITER; it++) {
    st = gsl_multiroot_fsolver_iterate(s);
    *iters = it + 1;
    double fn = fmax(fabs(gsl_vector_get(s->f, 0)), fabs(gsl_vector_get(s->f, 1)));
    if (st == GSL_ENOPROG || st == GSL_ENOPROGJ) {
      /* no progress: accept if the residual is at the rounding level of the integrals */
      if (fn < RES_TOL)
        converged = 1, st = GSL_SUCCESS;
      break;
    }
    if (st != GSL_SUCCESS)
      break;
    if (fn == 0.0 || gsl_multiroot_test_delta(s->dx, s->x, STEP_TOL, 0.0) == GSL_SUCCESS)
      converged = 1;
  }
  if (converged) {
    x[0] = gsl_vector_get(s->x, 0);
    x[1] = gsl_vector_get(s->x, 1);
  } else if (w->dom) {
    rc = fi->code = DS_DOMAIN;
    snprintf(fi->why, sizeof fi->why, "law %s left its domain at I1 = I2 = %.6g (R = %.6g)", w->m->law->law,
             w->dom_I, w->dom_R);
  } else if (w->off) {
    rc = fi->code = DS_NOT_CONVERGED;
    snprintf(fi->why, sizeof fi->why, "the iterates left the admissible set a > 0, omega > 0 (no equilibrium?)");
  } else {
    rc = fi->code = DS_NOT_CONVERGED;
    if (st != GSL_SUCCESS)
      snprintf(fi->why, sizeof fi->why, "gsl hybrids: %s after %d iterations", gsl_strerror(st), *iters);
    else
      snprintf(fi->why, sizeof fi->why, "no convergence in %d iterations", MULTIROOT_MAX_ITER);
  }
done:
  gsl_multiroot_fsolver_free(s);
  gsl_vector_free(xv);
  return rc;
}

/* Start value: the homogeneous constant-field state at voltage V (identity if it has none). The
 * closed-form solve may record an error; it is forgotten unless one was recorded before. */
static void sector_guess(ds_ctx *ctx, const ds_sector_in *in, double V, xreal x[2])
{
  ds_sector_in tmp = *in;
  tmp.V = V;
  double lam = 1.0;
  int had_error = ds_ctx_status(ctx) != DS_OK;
  if (ds_reference_sector_homogeneous(ctx, &tmp, &lam) != DS_OK) {
    if (!had_error)
      ds_ctx_clear(ctx);
    lam = 1.0;
  }
  x[0] = lam;
  x[1] = (xreal)lam * (xreal)lam;
}

/* Solve from the homogeneous start (or the identity, in->start = 1) at full V, then by
 * continuation in V from the identity (4, 16, 64 equal steps); refine once from the rebased
 * solution. [out] y = (lambda_m, omega) in extended precision. Records an error only if every
 * attempt fails. */
static int solve_sector(ds_ctx *ctx, const ds_sector_in *in, sector_ws *w, int which, xreal y[2], int *iters)
{
  static const int steps[] = {1, 4, 16, 64};
  fail_info fi = {0, ""};
  int rc = DS_NOT_CONVERGED;
  for (size_t k = 0; k < sizeof steps / sizeof steps[0]; k++) {
    int n = steps[k], its = 0;
    w->base[0] = w->base[1] = 1.0L;
    if (n == 1 && in->start == 0)
      sector_guess(ctx, in, in->V, w->base);
    double z[2] = {0.0, 0.0};
    *iters = 0;
    rc = 0;
    for (int j = 1; j <= n && rc == 0; j++) {
      w->V = in->V * (double)j / (double)n;
      rc = solve2(w, which, z, &its, &fi);
      *iters += its;
    }
    w->V = in->V;
    if (rc == 0) {
      /* refine: rebase at the solution so the offsets, and their rounding, become tiny */
      w->base[0] += (xreal)z[0];
      w->base[1] += (xreal)z[1];
      z[0] = z[1] = 0.0;
      fail_info fi2 = {0, ""};
      if (solve2(w, which, z, &its, &fi2) == 0) {
        *iters += its;
        w->base[0] += (xreal)z[0];
        w->base[1] += (xreal)z[1];
      }
      y[0] = w->base[0];
      y[1] = w->base[1];
      return DS_OK;
    }
    if (rc == DS_ERR_MEMORY)
      break;
  }
  return DS_ERROR(ctx, rc,
                  "sector reference (%s field, law %s, V = %g): %s solve failed from the start value and by "
                  "continuation in V (up to 64 steps): %s",
                  ds_reference_efield_name(in->efield), in->mat.law->law, in->V, which ? "stationarity" : "equilibrium", fi.why);
}

/* Moment int_a^b sigma_tt r dr (scaled by mu0 t R_mid) with sigma_rr from a nested quadrature, and
 * sigma_rr(b)/mu0. */
static int sector_check(ds_ctx *ctx, sector_ws *w, xreal a, xreal om, double *res_t, double *res_m)
{
  sglobal g;
  sector_global(w, a, om, &g);
  xreal M = 0.0L, F1 = 0.0L;
  for (int i = 0; i < w->nq; i++) {
    spoint q;
    DS_CHECK(ctx, sector_point(w, &g, w->xq[i], 0, &q) == 0, DS_DOMAIN, "sector check: law left its domain");
    xreal Ri = w->xq[i], srr = 0.0L;
    for (int j = 0; j < w->nq; j++) {
      double Rj, wj;
      spoint qj;
      DS_GSL(ctx, gsl_integration_glfixed_point(w->A, Ri, (size_t)j, &Rj, &wj, w->tab), "glfixed_point");
      DS_CHECK(ctx, sector_point(w, &g, Rj, 0, &qj) == 0, DS_DOMAIN, "sector check: law left its domain");
      srr -= (xreal)wj * qj.D * (xreal)Rj / (g.om * qj.r * qj.r);
    }
    M += (xreal)w->wq[i] * (srr - q.D) * Ri / g.om;
    F1 += (xreal)w->wq[i] * q.D * Ri / (g.om * q.r * q.r);
  }
  *res_t = (double)(-F1 / (xreal)w->m->mu0);
  *res_m = (double)(M / (xreal)w->scale);
  return DS_OK;
}

int ds_reference_sector_residual(ds_ctx *ctx, const ds_sector_in *in, double a, double omega, double eq[2],
                                 double grad[2])
{
  sector_ws w;
  DS_CALL(ctx, sector_ws_init(ctx, in, &w));
  int rc = DS_OK;
  if (eq && sector_eq(&w, a, omega, eq) != 0)
    rc = DS_ERROR(ctx, DS_DOMAIN, "sector residual: (a, omega) = (%g, %g) outside the domain", a, omega);
  if (rc == DS_OK && grad && sector_grad(&w, a, omega, grad) != 0)
    rc = DS_ERROR(ctx, DS_DOMAIN, "sector residual: (a, omega) = (%g, %g) outside the domain", a, omega);
  sector_ws_free(ctx, &w);
  return rc;
}

/* Hinge at x = -a, roller at x = +a, apex at (0, R): the displacements of the arc of reference
 * radius R and half angle T0 that deforms into radius r with opening ratio om. */
static void arc_displacements(double R, double T0, double r, double om, double *ux_edge, double *uy_apex)
{
  *ux_edge = 2.0 * (r * sin(om * T0) - R * sin(T0));
  *uy_apex = R * cos(T0) - r * cos(om * T0) + r - R;
}

int ds_reference_sector(ds_ctx *ctx, const ds_sector_in *in, ds_sector_out *out)
{
  DS_CHECK(ctx, out, DS_ERR_INTERNAL, "ds_reference_sector: NULL output");
  memset(out, 0, sizeof *out);
  sector_ws w;
  DS_CALL(ctx, sector_ws_init(ctx, in, &w));
  int rc = DS_OK;
  xreal y[2], yp[2];
  DS_CALL_GOTO(ctx, rc, done, solve_sector(ctx, in, &w, 0, y, &out->iterations));
  DS_CALL_GOTO(ctx, rc, done, solve_sector(ctx, in, &w, 1, yp, &out->iterations_pi));
  xreal al, apl, oml = y[1], ompl = yp[1];
  DS_CHECK_GOTO(ctx, rc, done, y_to_a(&w, y[0], y[1], &al) == 0 && y_to_a(&w, yp[0], yp[1], &apl) == 0,
                DS_ERR_INTERNAL, "sector reference: solution outside a > 0");
  xreal Al = w.A, Bl = w.B, bl = sqrtl(al * al + (Bl - Al) * (Bl + Al) / oml), rml = 0.5L * (al + bl);
  double a = (double)al, om = (double)oml;
  out->A = w.A;
  out->B = w.B;
  out->a = a;
  out->omega = om;
  out->b = (double)bl;
  out->r_mid = (double)rml;
  out->thickness = (double)(bl - al);
  double T0 = asin(in->a_half / in->R), Rm = in->R, rm = out->r_mid;
  out->theta0 = T0;
  arc_displacements(Rm, T0, rm, om, &out->ux_edge, &out->uy_apex);
  /* the same for the material midsurface R = R_mid, which is what a shell's midsurface is */
  out->r_material = sqrt(out->a * out->a + (Rm * Rm - out->A * out->A) / om);
  arc_displacements(Rm, T0, out->r_material, om, &out->ux_edge_material, &out->uy_apex_material);
  out->a_pi = (double)apl;
  out->omega_pi = (double)ompl;
  out->stationarity_diff = (double)fmaxl(fabsl(al - apl) / al, fabsl(oml - ompl) / oml);
  /* hoop stretches */
  sglobal g;
  sector_global(&w, al, oml, &g);
  double hm = 0.0;
  for (int i = 0; i < w.nq; i++) {
    spoint q;
    DS_CHECK_GOTO(ctx, rc, done, sector_point(&w, &g, w.xq[i], 0, &q) == 0, DS_DOMAIN,
                  "sector reference: law left its domain at the solution");
    hm += w.wq[i] * (double)q.lam;
  }
  out->hoop_mean = hm / in->t;
  spoint qm;
  DS_CHECK_GOTO(ctx, rc, done, sector_point(&w, &g, Rm, 0, &qm) == 0, DS_DOMAIN,
                "sector reference: law left its domain at the solution");
  out->hoop_mid = (double)qm.lam;
  DS_CALL_GOTO(ctx, rc, done, sector_check(ctx, &w, al, oml, &out->res_traction, &out->res_moment));
  double gr[2];
  DS_CHECK_GOTO(ctx, rc, done, sector_grad(&w, al, oml, gr) == 0, DS_DOMAIN,
                "sector reference: law left its domain at the solution");
  out->grad_pi = hypot(gr[0], gr[1]);
done:
  sector_ws_free(ctx, &w);
  return rc;
}

int ds_reference_sector_from_params(ds_ctx *ctx, const ds_params *p, ds_sector_in *in)
{
  DS_CHECK(ctx, p && in, DS_ERR_INTERNAL, "ds_reference_sector_from_params: NULL argument");
  memset(in, 0, sizeof *in);
  DS_CALL(ctx, ds_reference_material_from_params(ctx, p, &in->mat));
  const ds_named *ef;
  DS_CALL(ctx, ds_key_double(ctx, p, sector_keys, NSECTOR, "geometry.R", &in->R));
  DS_CALL(ctx, ds_key_double(ctx, p, sector_keys, NSECTOR, "geometry.t", &in->t));
  DS_CALL(ctx, ds_key_double(ctx, p, sector_keys, NSECTOR, "geometry.a", &in->a_half));
  DS_CALL(ctx, ds_key_double(ctx, p, sector_keys, NSECTOR, "load.V", &in->V));
  DS_CALL(ctx, ds_key_choice(ctx, p, sector_keys, NSECTOR, "model.efield", &ef));
  in->efield = ds_choice_value(ef);
  DS_CALL(ctx, ds_geometry_check_curved(ctx, p, in->t, in->R, in->a_half, "geometry.a"));
  ds_geometry_warn_range(ctx, in->t, in->R, 0.0);
  in->nquad = NQUAD_DEFAULT;
  return DS_OK;
}

/* ---- elastica ----------------------------------------------------------------------------- */

static double elastica_eq(double p, void *par)
{
  return 2.0 * gsl_sf_ellint_Kcomp(p, GSL_PREC_DOUBLE) / 3.14159265358979323846 - sqrt(*(const double *)par);
}

int ds_reference_elastica(ds_ctx *ctx, double ratio, double *w, double *d, double *p)
{
  DS_CHECK(ctx, isfinite(ratio) && ratio >= 1.0, DS_ERR_INPUT, "elastica: P / P_cr = %g must be >= 1", ratio);
  double pp = 0.0;
  if (ratio > 1.0) {
    /* 2 K(p) / pi rises monotonically from 1 at p = 0 to infinity at p = 1 */
    gsl_function F = {elastica_eq, &ratio};
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    DS_CHECK(ctx, s, DS_ERR_MEMORY, "elastica: root solver");
    double hi = 1.0 - 1e-15;
    if (elastica_eq(hi, &ratio) < 0) {
      gsl_root_fsolver_free(s);
      return ds_error(ctx, DS_NOT_CONVERGED, __FILE__, __LINE__, __func__, "elastica: P / P_cr = %g too large",
                      ratio);
    }
    int st = gsl_root_fsolver_set(s, &F, 0.0, hi), it = 0;
    while (!st && it++ < 200) {
      st = gsl_root_fsolver_iterate(s);
      if (st)
        break;
      const double lo = gsl_root_fsolver_x_lower(s), up = gsl_root_fsolver_x_upper(s);
      if (gsl_root_test_interval(lo, up, 0.0, 4e-16) == GSL_SUCCESS)
        break;
    }
    pp = gsl_root_fsolver_root(s);
    gsl_root_fsolver_free(s);
    DS_CHECK(ctx, !st && it <= 200, DS_NOT_CONVERGED, "elastica: Brent failed (GSL status %d, %d iterations)", st,
             it);
  }
  const double K = gsl_sf_ellint_Kcomp(pp, GSL_PREC_DOUBLE), E = gsl_sf_ellint_Ecomp(pp, GSL_PREC_DOUBLE);
  *w = 2.0 * pp / K;
  *d = 2.0 - 2.0 * E / K;
  if (p)
    *p = pp;
  return DS_OK;
}

/* ---- thick sphere under voltage ----------------------------------------------------------- */

typedef struct sphere_par {
  const ds_ref_material *mat;
  double a3mA3; /* a^3 - A^3 */
  int bad;
} sphere_par;

/* 4 (l^2 - l^-4)(Psi_1 + l^2 Psi_2) / r at the deformed radius r (stretch form: 2 (l W_1 - l^-2 W_3) / r
 * at (l, l, l^-2), the same equibiaxial stress difference) */
static double sphere_integrand(double r, void *vp)
{
  sphere_par *sp = vp;
  const double R = cbrt(r * r * r - sp->a3mA3), l = r / R, l2 = l * l;
  if (stretch_law(sp->mat)) {
    double o[10];
    if (law_eval3(sp->mat, l, l, 1.0 / l2, o)) {
      sp->bad = 1;
      return 0.0;
    }
    return 2.0 * (l * o[1] - o[3] / l2) / r;
  }
  double o[6];
  if (law_eval(sp->mat, 2.0 * l2 + 1.0 / (l2 * l2), l2 * l2 + 2.0 / l2, o)) {
    sp->bad = 1;
    return 0.0;
  }
  return 4.0 * (l2 - 1.0 / (l2 * l2)) * (o[1] + l2 * o[2]) / r;
}

/* The thick sphere's radial equilibrium at the deformed midsurface radius r_mid: the mechanical integral I (the
 * inner pressure it carries without a field) and den with I - V^2 den = p (see reference.h), and the deformed
 * inner radius a. */
static int sphere_terms(ds_ctx *ctx, const ds_ref_material *mat, double R_mid, double t, double r_mid, double *I,
                        double *den, double *ain)
{
  DS_CHECK(ctx, mat && mat->law, DS_ERR_INTERNAL, "sphere reference: no material law");
  DS_CHECK(ctx, isfinite(R_mid) && isfinite(t) && t > 0.0 && t < 2.0 * R_mid, DS_ERR_INPUT,
           "sphere reference: need 0 < t < 2 R_mid (R_mid = %g, t = %g)", R_mid, t);
  DS_CHECK(ctx, isfinite(r_mid) && r_mid >= R_mid, DS_ERR_INPUT,
           "sphere reference: deformed midsurface radius %g below R_mid = %g", r_mid, R_mid);
  const double A = R_mid - 0.5 * t, B = R_mid + 0.5 * t;
  const double a3mA3 = r_mid * r_mid * r_mid - R_mid * R_mid * R_mid;
  const double a = cbrt(A * A * A + a3mA3), b = cbrt(B * B * B + a3mA3);
  const double g = a * b / (b - a);
  *ain = a;
  *den = mat->eps * g * g * (1.0 / (a * a * a * a) - 1.0 / (b * b * b * b)) / 2.0;
  *I = 0;
  if (r_mid == R_mid)
    return DS_OK;
  sphere_par sp = {mat, a3mA3, 0};
  /* the integrand is smooth over the thickness: Gauss-Legendre with 64 points on 4 panels is exact
   * to rounding for t / R up to 1/2 */
  gsl_integration_glfixed_table *gl = gsl_integration_glfixed_table_alloc(64);
  DS_CHECK(ctx, gl, DS_ERR_MEMORY, "sphere reference: quadrature table");
  gsl_function F = {sphere_integrand, &sp};
  for (int k = 0; k < 4; k++)
    *I += gsl_integration_glfixed(&F, a + k * (b - a) / 4, a + (k + 1) * (b - a) / 4, gl);
  gsl_integration_glfixed_table_free(gl);
  DS_CHECK(ctx, !sp.bad, DS_DOMAIN, "sphere reference: a stretch left the domain of law %s", mat->law->law);
  return DS_OK;
}

int ds_reference_sphere_voltage(ds_ctx *ctx, const ds_ref_material *mat, double R_mid, double t, double r_mid,
                                double *V)
{
  return ds_reference_sphere_voltage_p(ctx, mat, R_mid, t, r_mid, 0.0, V);
}

int ds_reference_sphere_voltage_p(ds_ctx *ctx, const ds_ref_material *mat, double R_mid, double t, double r_mid,
                                  double p, double *V)
{
  double I, den, a;
  DS_CALL(ctx, sphere_terms(ctx, mat, R_mid, t, r_mid, &I, &den, &a));
  if (r_mid == R_mid && p == 0.0) {
    *V = 0.0;
    return DS_OK;
  }
  DS_CHECK(ctx, I - p >= 0.0, DS_DOMAIN, "sphere reference: V^2 < 0 at r_mid = %.17g", r_mid);
  *V = sqrt((I - p) / den);
  return DS_OK;
}

int ds_reference_sphere_pressure(ds_ctx *ctx, const ds_ref_material *mat, double R_mid, double t, double r_mid,
                                 double V, double *p)
{
  double I, den, a;
  DS_CALL(ctx, sphere_terms(ctx, mat, R_mid, t, r_mid, &I, &den, &a));
  *p = I - V * V * den;
  return DS_OK;
}
