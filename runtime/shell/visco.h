/* runtime/shell/visco.h: the viscous branches of finite viscoelasticity at a batch of material points: the local
 * update of their internal variables over a time step and its condensation into the host density (docs/time.md).
 *
 * Model (derive/visco.py): per branch b the internal variable c_b = C_v,b^-1 in coordinates y (shell: the
 * convected contravariant in-plane components c^11, c^12, c^22, with c^33 = det Q / det y; solid: c11, c12, c13,
 * c22, c23 with det c = 1), evolving by dC_v/dt = (1/eta)[C_v S C - 1/3 tr(S C) C_v] (Hossain, Vu & Steinmann
 * 2012). One step from the committed state (y_n, h_n) is the stationary point of the generated incremental
 * potential Pi(x, y) = [Psi_b + cv/2 (y - y_n)^T M(y_s) (y - y_n)]/dfp + h_n . y (kind DSK_KIND_VISCO):
 *   DS_VISCO_EULER      implicit Euler: cv = 1/dt, y_s = y_n, no h_n (first order);
 *   DS_VISCO_TRAPEZOID  trapezoidal rule: cv = 2/dt, h_n = dPsi_b/dy of the committed state, the metric frozen at
 *                       the explicit half step y_s = y_n - dt/2 M(y_n)^-1 h_n (second order).
 * Here Pi_y = 0 is solved by Newton at every point (the kernel's gradient and Hessian in y), and y is condensed:
 * the host density gets the value Pi, the gradient Pi_x (the branch stress at the solved y) and the algorithmic
 * tangent Pi_xx - Pi_xy Pi_yy^-1 Pi_yx (the implicit-function theorem; symmetric). With dt = 0 the internal
 * variables are frozen (y = y_n: the instantaneous elastic response, used for the equilibrium at t = 0 and for
 * static paths). Nothing here differentiates: every derivative comes from the generated kernel.
 *
 * History of a point: nhist = nbranch * 2 ny doubles, branch b at [b 2ny]: y_n [ny], then h_n [ny].
 */
#pragma once
#include "core/ctx.h"
#include "kernels/kernel_abi.h"

#define DS_VISCO_MAXBRANCH 4
#define DS_VISCO_MAXPRM 4

enum ds_visco_scheme { DS_VISCO_EULER = 0, DS_VISCO_TRAPEZOID = 1 };

/* One viscous branch (all fields inputs). */
typedef struct ds_visco_branch {
  const char *law;                 /* "neohooke" or "mooneyrivlin" (kernels visco_<law>_*) */
  int nprm;                        /* number of constants: the law's (kernel order), then tau */
  double prm[DS_VISCO_MAXPRM];     /* the law's moduli [Pa], then the relaxation time tau [s] (> 0) */
} ds_visco_branch;

/* The viscous part of a material model (all fields inputs). */
typedef struct ds_visco_opts {
  int nbranch;                     /* 0..DS_VISCO_MAXBRANCH (0: hyperelastic) */
  ds_visco_branch branch[DS_VISCO_MAXBRANCH];
  int scheme;                      /* enum ds_visco_scheme */
} ds_visco_opts;

/* What one evaluation does with the history (all fields inputs; hist is read, and written by init/commit). */
typedef struct ds_visco_step {
  double dt;      /* time step from the committed state [s]; 0: the internal variables are frozen */
  int init;       /* 1: write the natural state (y_n = Q, or the identity; h_n = 0) and nothing else */
  int commit;     /* 1: write the solved y and its branch force dPsi_b/dy as the new committed state */
  double *hist;   /* [npoint][nhist] of the caller's points (see ds_visco_eval's hidx) */
} ds_visco_step;

typedef struct ds_visco ds_visco;

/* Branch kernels for the host density kernel `host` (a 3D-stretch shell kernel "shell_<law>_<field>_<kin>..." or a
 * solid kernel "solid_<law>_..."), for batches of up to cap points. Errors (DS_ERR_INPUT): no branch kernel for that
 * host (kl, Koiter), unknown branch law, wrong number of constants, tau <= 0. */
int ds_visco_create(ds_ctx *ctx, const dsk_kernel *host, int nbranch, const ds_visco_branch *br, int scheme, int cap,
                    ds_visco **v);
void ds_visco_destroy(ds_visco **v);
/* Doubles of history per point. */
int ds_visco_nhist(const ds_visco *v);
int ds_visco_nbranch(const ds_visco *v);

/* Add the branches to a batch of np <= cap points of the host kernel: geo[ngeo_host][np] and in[nin_host][np] as
 * the host kernel got them, out[nout_host][np] its outputs (value, gradient and packed Hessian are added to; only
 * the rows the host needs: want = 0 value, 1 value and gradient, 2 all). Point p's history is st->hist +
 * hidx[p] nhist (hidx NULL: p). Returns DS_OK, or DS_DOMAIN when a point left the branch's domain or its local
 * Newton did not converge (the step must be cut). */
int ds_visco_eval(ds_visco *v, int np, const double *geo, const double *in, const ds_visco_step *st,
                  const int *hidx, int want, double *out);
