/* runtime/solid/solid.h: the 3D counterpart of a shell scene: thick-shell tetrahedral body extruded from the shell mesh,
 * Taylor-Hood electromechanical tetrahedra (FORMULATION §1), the monolithic system, load stages, monitors. Path
 * following (Newton, load control, arc-length, stages, restart) is the shared solver's through
 * solid/problem_solid.c.
 *
 * Body. The reference body of a shell scene is X(θ) + ξ n(θ), ξ ∈ [−t/2, t/2] (FORMULATION §2). From a
 * shell mesh of order 2 (6-node curved triangles) each triangle is extruded into nlayer prisms through
 * the thickness, and each prism is split into 3 tetrahedra (Dompierre et al.: the diagonal of every quad
 * face starts at the lower-numbered vertex on the lower level, so neighbouring prisms agree). Every
 * 3D node is a (shell node a, level j) pair, j = 0..2 nlayer, at X_a + ξ_j n_a with ξ_j = −t/2 + j t/(2 nlayer):
 * shell corner and mid-edge nodes at every level give exactly the vertex and edge nodes of the P2
 * tetrahedra (vertical edges, horizontal edges and face diagonals all have their midpoints there).
 * Node (a, j) has index j nshell + a. n_a is the exact unit normal when the caller knows the surface
 * (generators), else the normalised mean of the element normals at the node; the P2 geometry then
 * interpolates the exact body at its nodes (quadratic, curved). Electrode faces: level 0 ("bottom",
 * ξ = −t/2, potential λV) and level 2 nlayer ("top", ξ = +t/2, potential 0), so E ≈ (V/t) n.
 *
 * Element (Taylor-Hood): P2 displacement (10 nodes, VTK_QUADRATIC_TETRA order: vertices 0..3, then
 * mid-edge nodes of 01, 12, 02, 03, 13, 23), continuous P1 pressure at the vertices, P2 potential φ
 * (coupled field only). Density Ω(F, E, p) from the generated kernels solid_<law>_{coupled,prescribed}
 * (derive/solid.py); E = −Grad φ (coupled), −Grad φ₀ of the potential solved once in the undeformed
 * body (uncoupled), or (V/t) n with n the interpolated shell normal (constant). Quadrature: collapsed
 * Gauss (Legendre x Jacobi(1,0) x Jacobi(2,0)), m^3 points exact for degree 2m − 1 (default m = 3).
 *
 * Linear solver: the tangent is the Hessian of a saddle-point Lagrangian (min in u, max in φ, p a
 * multiplier), symmetric indefinite with a zero pressure-pressure block. CHOLMOD's LDLᵀ does not pivot,
 * so a zero or tiny pivot of the pressure block breaks it (or destroys accuracy) whatever the ordering;
 * UMFPACK's LU pivots and is used for every factorisation (the problem is marked saddle, solve/problem.h).
 *
 * Supports, as in the paper, act on the midsurface line of a shell edge: fix/simple constrain the nodes
 * (a, nlayer) of the label's edges (and point constraints the node nearest to the point, at ξ = 0);
 * symmetry (u·e_axis = 0) and clamped (u = 0) constrain the whole side face (all levels) — a symmetry
 * plane or a built-in edge is a face condition in 3D. Monitors read the midsurface nodes (a, nlayer)
 * through the same functions as the shell model (ds_mesh_comp_value, ds_mesh_edge_integrals); the
 * point monitor "lam" is the stretch of the material normal line, |x(a, 2 nlayer) − x(a, 0)| / t.
 */
#pragma once
#include "core/ctx.h"
#include "mesh/mesh.h"
#include "shell/model.h"
#include "solve/problem.h"
#include "shell/visco.h"

typedef struct ds_solid ds_solid;

typedef struct ds_solid_opts {
  const char *law;          /* law name ("neohooke", ...): kernels solid_<law>_coupled / _prescribed */
  const double *prm;        /* the law's constants in kernel order (material.<name>) */
  double eps;               /* permittivity [F/m] */
  int efield;               /* enum ds_efield (thickness.h): NONE, CONSTANT, UNCOUPLED, COUPLED
                               (UNCOUPLED_LINEAR is a shell linearisation: rejected) */
  double t;                 /* reference thickness [m] */
  int nlayer;               /* element layers through the thickness (>= 1) */
  int qm;                   /* 0: 14-point degree-5 rule (default); m = 1..6: collapsed Gauss m^3 points */
  const double (*normal)[3];/* [shell nnode] unit normals at the shell nodes, or NULL (averaged) */
  int nthreads;             /* element loop threads (0: OpenMP default) */
} ds_solid_opts;

/* Build the body and the element data on a shell mesh of order 2 (borrowed; must outlive the object).
 * Returns DS_OK, DS_ERR_INPUT (order != 2, bad options, unknown law, an inverted tetrahedron: the
 * thickness exceeds a radius of curvature), DS_ERR_MEMORY. */
int ds_solid_create(ds_ctx *ctx, const ds_mesh *shell, const ds_solid_opts *o, ds_solid **s);
void ds_solid_destroy(ds_solid **s);

/* Boundary conditions of the shell scene (types and meaning: see the head comment). Before setup.
 * Conflicting prescribed values on one dof are an input error naming both conditions; bc->name is
 * borrowed until ds_solid_setup returns (it names the condition in those messages). */
int ds_solid_add_bc(ds_solid *s, const ds_bc *bc);
/* Voltage between the electrode faces at load factor 1 [V]: before setup, or after ds_solid_hold_loads. */
void ds_solid_set_voltage(ds_solid *s, double V);
/* Number the dofs, build the sparse pattern, solve the undeformed-body potential (uncoupled field). */
int ds_solid_setup(ds_solid *s);

/* Sizes: 3D nodes, tetrahedra, all dofs, free dofs, layers. */
int ds_solid_nnode(const ds_solid *s);
int ds_solid_nelem(const ds_solid *s);
int ds_solid_ndof(const ds_solid *s);
int ds_solid_nfree(const ds_solid *s);
/* Reference coordinates [nnode][3] and connectivity [nelem][10] (borrowed). */
const double *ds_solid_x(const ds_solid *s);
const int *ds_solid_conn(const ds_solid *s);
/* Current state: all dofs (borrowed): u at [3 node + i], then φ at [3 nnode + node] (coupled), then
 * p at the vertex nodes; and the nodal fields for output: u[3 nnode], p[nnode] (P1 interpolated to
 * edge nodes), φ[nnode] (0 without the coupled field). */
const double *ds_solid_state(const ds_solid *s);
void ds_solid_nodal_fields(const ds_solid *s, double *u, double *p, double *phi);
double ds_solid_lambda(const ds_solid *s);

/* Element e at the current load factor, with the state xe[nde] of its dofs in element order (u_a,i
 * at 3a + i for the 10 nodes, then φ_a (coupled), then p at the 4 vertices): energy, residual
 * re[nde] and, if Ke != NULL, tangent Ke[nde*nde] (row-major). For tests (FD checks).
 * [out] *nde (may be NULL). Returns DS_OK or DS_DOMAIN (J <= 0 or the law's domain left). */
int ds_solid_element(ds_solid *s, int e, const double *xe, double *energy, double *re, double *Ke, int *nde);
/* The element's current dof values in element order: xe[nde] (prescribed values at lambda). */
int ds_solid_element_state(ds_solid *s, int e, double *xe);

/* Assemble at the current state: residual on the free dofs r[nfree], its load derivative rl[nfree] (may
 * be NULL; needs the element blocks, which are then computed whether or not wantK) and, if wantK, the
 * tangent into the sparse matrix (ds_solid_matrix). Threaded over the tetrahedra, results independent
 * of the thread count. Returns DS_OK, DS_DOMAIN (names the element), or an error. */
int ds_solid_assemble(ds_solid *s, double *r, double *rl, int wantK);
ds_sparse *ds_solid_matrix(ds_solid *s);
/* x += dx on the free dofs, lambda += dlam (prescribed dofs follow). */
void ds_solid_update(ds_solid *s, const double *dx, double dlam);
/* Remember the current state (a converged step) / go back to it. */
int ds_solid_commit(ds_solid *s);
void ds_solid_restore(ds_solid *s);
/* Set the current state (all dofs x[ndof], load factor) and commit it (restart). DS_ERR_INPUT for
 * non-finite values. */
int ds_solid_set_state(ds_solid *s, const double *x, double lambda);
/* End a load stage: the prescribed values and the voltage reached are held, lambda and the values per
 * unit lambda become 0; the next stage sets its voltage (ds_solid_set_voltage). */
void ds_solid_hold_loads(ds_solid *s);
/* Kind of every free dof (enum ds_dof_kind: displacement, or potential/pressure with their length per
 * unit: body size / voltage, body size / shear modulus): kind[nfree], scale[nfree]. */
void ds_solid_free_kinds(const ds_solid *s, int *kind, double *scale);
/* max |u| over the displacement dofs [m]. */
double ds_solid_xmax(const ds_solid *s);
/* Negative eigenvalues of the tangent at a stable state: one per free pressure and potential dof (a
 * saddle point: p a multiplier, phi maximising). */
int ds_solid_stable_negatives(const ds_solid *s);
/* The midsurface displacement [shell nnode][3] (borrowed) and the stretch of the material normal line
 * at shell node a. */
const double *ds_solid_midsurface_u(const ds_solid *s);
double ds_solid_normal_stretch(const ds_solid *s, int a);
/* The shell mesh the body is extruded from (borrowed). */
const ds_mesh *ds_solid_shell_mesh(const ds_solid *s);

/* Set the load factor (prescribed potential and displacements follow). */
void ds_solid_set_lambda(ds_solid *s, double lambda);

/* The body as a ds_problem (solid/problem_solid.c) of a set-up body (borrowed; must outlive p); free with
 * ds_problem_destroy. */
int ds_problem_solid(ds_ctx *ctx, ds_solid *s, ds_problem *p);

/* Reference volume of the body (quadrature of the P2 geometry) [m^3]. */
double ds_solid_volume(const ds_solid *s);
/* 1 if the potential is an unknown (coupled field). */
int ds_solid_has_potential(const ds_solid *s);

/* Viscous branches of the material (runtime/shell/visco.h, kernels visco_<law>_solid; before setup), their time
 * step from the committed state (0, the default: frozen), and the committed history of every quadrature point
 * (restart: n = ds_solid_nhist values, 0 without branches). ds_solid_commit updates the history. */
int ds_solid_set_visco(ds_solid *s, const ds_visco_opts *vo);
int ds_solid_set_time_step(ds_solid *s, double dt);
size_t ds_solid_nhist(const ds_solid *s);
const double *ds_solid_hist(const ds_solid *s);
int ds_solid_set_hist(ds_solid *s, const double *h, size_t n);
