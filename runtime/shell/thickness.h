/* runtime/shell/thickness.h: the shell energy density w at one midsurface point (FORMULATION §4-5),
 * integrated through the thickness by chaining a generated pointwise kernel.
 *
 * Unknowns at a midsurface point, y[nunk] (order fixed here and used by the element):
 *   model shell : E11 E12 E22  K11 K12 K22  lam_0..lam_{K-1}  p_0..p_{K-1}  e_1..e_KE
 *                 (e_j only for the coupled field)
 *   model kl    : E11 E12 E22  K11 K12 K22
 *   model koiter: E11 E12 E22  K11 K12 K22
 * E_ab = (x_a.x_b - a_ab)/2 and kappa_ab = x_ab.N - b_ab are covariant components; E12 and K12
 * are single unknowns (the off-diagonal pair counted once).
 *
 *   w = int_{-t/2}^{t/2} f(E, kappa, zeta(xi), lam(xi), p(xi), E3(xi); a, b, G(xi)) mu(xi) dxi
 *
 * evaluated with n_xi Gauss-Legendre points. zeta, lam, p and E3 are linear in (lam_i, p_i, e_j)
 * through Legendre values in eta = 2 xi / t; the chain is y -> x_q = L_q y + x0_q at each xi_q,
 * w = sum_q W_q f(x_q), grad = sum_q W_q L_q^T f_x, hess = sum_q W_q L_q^T f_xx L_q.
 */
#pragma once
#include "core/ctx.h"
#include "kernels/kernel_abi.h"
#include "shell/visco.h"

enum ds_shell_model { DS_MODEL_SHELL = 0, DS_MODEL_KL = 1, DS_MODEL_KOITER = 2 };
enum ds_efield {
  DS_EFIELD_NONE = 0,             /* no electric term */
  DS_EFIELD_CONSTANT = 1,         /* E3 = V/t */
  DS_EFIELD_UNCOUPLED = 2,        /* E3 = V / (mu(xi) int mu^-1), charge conservation (exact) */
  DS_EFIELD_UNCOUPLED_LINEAR = 3, /* E3 = (V/t)(1 + 2 H xi), the paper's linearisation */
  DS_EFIELD_COUPLED = 4           /* E3 = V/t + sum_j e_j P_j(2 xi/t), e_j unknowns */
};
enum ds_kinematics { DS_KIN_EXACT = 0, DS_KIN_TRUNCATED = 1 };

#define DS_THICK_MAX_K 8
#define DS_THICK_MAX_NXI 32
#define DS_THICK_MAX_PRM 8

/* Options of a through-thickness model (all fields are inputs). */
typedef struct ds_thick_opts {
  int model;          /* enum ds_shell_model */
  const char *law;    /* "neohooke", "mooneyrivlin", "arrudaboyce", "gent" (not used by koiter) */
  int K;              /* terms of lam(xi), p(xi): 1..DS_THICK_MAX_K (model shell) */
  int KE;             /* terms e_1..e_KE of the coupled field: 1..DS_THICK_MAX_K */
  int efield;         /* enum ds_efield */
  int kinematics;     /* enum ds_kinematics (kl is always truncated) */
  int nxi;            /* thickness Gauss points, 1..DS_THICK_MAX_NXI (0: default K + 3) */
  int flat;           /* 1: reference curvature b is zero (selects the flat kernel) */
  int prestretch;     /* 1: a pre-stretch Q^{ab}, det F_p is supplied to ds_thick_eval */
  double t;           /* reference thickness [m] (> 0) */
  const double *prm;  /* material constants in the kernel's prm order (law params, then eps) */
  int nprm;           /* their number (checked against the kernel) */
  int specialise;     /* 1: use a scene-specialised density of this build (ds_spec_all) if one matches */
  const dss_density *density; /* a specialised density to use (must match the options), or NULL */
} ds_thick_opts;

typedef struct ds_thick ds_thick;

/* Create the integrator: selects the leanest generated kernel for the options and sizes all
 * workspace once. Errors (DS_ERR_INPUT): unknown law, K/KE/nxi out of range, variant not
 * generated (names the kernel), wrong number of constants. */
int ds_thick_create(ds_ctx *ctx, const ds_thick_opts *o, ds_thick **th);
/* The same with viscous branches (vo may be NULL or have nbranch = 0: ds_thick_create); model shell only
 * (DS_ERR_INPUT otherwise). */
int ds_thick_create_visco(ds_ctx *ctx, const ds_thick_opts *o, const ds_visco_opts *vo, ds_thick **th);
void ds_thick_destroy(ds_thick **th);

/* Number of unknowns y at a midsurface point. */
int ds_thick_nunk(const ds_thick *th);
/* The generated kernel in use (borrowed). */
const dsk_kernel *ds_thick_kernel(const ds_thick *th);
/* Number of thickness points in use. */
int ds_thick_nxi(const ds_thick *th);
/* The scene-specialised density in use (borrowed), or NULL: the generic chaining of the kernel. */
const dss_density *ds_thick_density(const ds_thick *th);
/* The scene-specialised densities compiled into this build (DESHELL_SPECIALISE): *n receives their number. */
const dss_density *ds_spec_all(int *n);
/* The specialised density of the registry `reg` [n] that matches the options (o->nxi 0: default), or NULL. */
const dss_density *ds_spec_match(const dss_density *reg, int n, const ds_thick_opts *o);

/* Evaluate w and its derivatives at one midsurface point.
 * [in]  a[3], b[3]   reference metric and curvature (covariant; b ignored when flat)
 *       pre[4]       (Q11, Q12, Q22, det F_p) of the pre-stretch at the midsurface, or NULL
 *       V            voltage [V]
 *       y[nunk]      unknowns
 * [out] w            energy per unit reference area [J/m^2]
 *       g[nunk]      gradient (may be NULL: then H and gV must be NULL too)
 *       H[nunk*nunk] full symmetric Hessian, row-major (may be NULL)
 *       gV[nunk]     derivative of g with respect to V (may be NULL)
 * Returns 0, or DS_DOMAIN (> 0) if a thickness point left the model's domain (J <= 0,
 * lam <= 0, Gent lock-up); outputs are then invalid. */
int ds_thick_eval(ds_thick *th, const double a[3], const double b[3], const double pre[4], double V,
                  const double *y, double *w, double *g, double *H, double *gV);

/* The same at np midsurface points at once (faster: one vectorised kernel call per batch):
 * a[np][3], b[np][3] (NULL when flat), pre[np][4] or NULL, one voltage V, y[np][nunk];
 * w[np], g[np][nunk], H[np][nunk*nunk], gV[np][nunk] (g, H, gV may be NULL as above); and wV[np][2]
 * (may be NULL): dw/dV and d2w/dV2 at fixed y, the kernel's E3 derivatives chained by dE3/dV (the
 * electric displacement and the capacitance per unit area: -dw/dV, -d2w/dV2).
 * Results equal np calls of ds_thick_eval. Returns 0 or DS_DOMAIN (some point left the domain). */
int ds_thick_eval_batch(ds_thick *th, int np, const double *a, const double *b, const double *pre, double V,
                        const double *y, double *w, double *g, double *H, double *gV, double *wV);

/* ds_thick_eval_batch with viscous branches: vs gives the time step and the history of the np midsurface points
 * (vs->hist: [np][ds_thick_nhist], point p's thickness point q at p ds_thick_nhist + q ds_visco_nhist), read and,
 * with vs->init or vs->commit, written. w, g, H then hold the reduced density (internal variables condensed,
 * runtime/shell/visco.h). vs must be given if the model has branches and is ignored (may be NULL) if not.
 * Returns 0, DS_DOMAIN (also when a branch's local update failed: cut the step), or an error. */
int ds_thick_eval_batch_visco(ds_thick *th, int np, const double *a, const double *b, const double *pre, double V,
                              const double *y, const ds_visco_step *vs, double *w, double *g, double *H, double *gV,
                              double *wV);
/* History doubles per midsurface point (n_xi points of every branch; 0 without branches). */
int ds_thick_nhist(const ds_thick *th);

/* Initial values of the unknowns (undeformed, stress-free state): E = kappa = 0, lam_0 = 1,
 * p_0 = 0 (or the pre-stretch state lam_0 = 1/det F_p when pre is given), others 0. */
void ds_thick_initial(const ds_thick *th, const double pre[4], double *y);
