/* runtime/app/case.c: scene files -> mesh + model + solver + monitors + output, and the `deshell run` driver.
 *
 * Every key is declared once in KEYS (type and one line of help); unknown keys are rejected with
 * the closest valid one, values are validated by the typed getters (errors name file, line, key).
 * The kernel variant is the leanest that covers the scene, each choice exact (same equations, so
 * results agree with the general variant to round-off, tests/t701): flat meshes select the b = 0
 * kernels; scenes without voltage the field-free ones (also when model.efield names a field: with
 * no voltage the field and the e_j vanish); on flat meshes the uncoupled fields are the constant
 * field V/t (mu = 1, H = 0); a pre-stretch 1, 1 is none. model.general switches any of these off
 * (for checks and benchmarks). K = 1 and the constant field need no switch: their unknown layout
 * already carries only lam_0, p_0 and no e_j. The run prints the kernel it uses.
 */
#include "app/case.h"
#include "kernels/kernels.h"
#include "mesh/mesh.h"
#include "shell/model.h"
#include "io/output.h"
#include "io/restart.h"
#include "solid/solid.h"
#include "solve/solve.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#define MAXMON 32
#define MAXSEC 64
#define MAXSTAGE 4
_Static_assert(MAXSTAGE == DS_RESTART_MAXSTAGE, "the checkpoint records the end of every stage");

enum stage_group { STAGE_PRESTRETCH = 0, STAGE_GRAVITY = 1, STAGE_FORCES = 2, STAGE_VOLTAGE = 3 };
static const char *const STAGE_NAMES[] = {"prestretch", "gravity", "forces", "voltage", NULL};

static const ds_keyspec KEYS[] = {
    {"mesh.generator", DS_KEY_CHOICE, "rectangle | arc | sphere | file (default rectangle)"},
    {"mesh.file", DS_KEY_STRING, "Gmsh .msh or .geo file (generator = file), relative to the case file"},
    {"mesh.nx", DS_KEY_INT, "cells along x / theta (rectangle, arc)"},
    {"mesh.ny", DS_KEY_INT, "cells along y / z (rectangle, arc)"},
    {"mesh.n", DS_KEY_INT, "element edges along a quarter circle (sphere)"},
    {"mesh.part", DS_KEY_CHOICE, "quarter | half | full hemisphere (sphere)"},
    {"mesh.pattern", DS_KEY_CHOICE, "right | left | alternate | crossed cell split"},
    {"mesh.size", DS_KEY_DOUBLE, "Gmsh Mesh.MeshSizeMax for .geo files [m]"},
    {"mesh.options", DS_KEY_STRING, "extra reader options (see ds_mesh_read_gmsh)"},
    {"geometry.t", DS_KEY_DOUBLE, "reference thickness [m]"},
    {"geometry.R", DS_KEY_DOUBLE, "radius of the arc / sphere midsurface [m]"},
    {"geometry.a", DS_KEY_DOUBLE, "half chord of the arc [m]"},
    {"geometry.h", DS_KEY_DOUBLE, "height of the arc along z [m]"},
    {"geometry.lx", DS_KEY_DOUBLE, "rectangle length along x [m]"},
    {"geometry.ly", DS_KEY_DOUBLE, "rectangle width along y [m]"},
    {"geometry.x0", DS_KEY_DOUBLE, "rectangle origin x [m] (default 0)"},
    {"geometry.y0", DS_KEY_DOUBLE, "rectangle origin y [m] (default 0)"},
    {"material.law", DS_KEY_CHOICE, "a generated law (deshell kernels: law_*) or koiter; its constants are "
                                    "material.<name> (neohooke: mu; mooneyrivlin: mu1, mu2; arrudaboyce: mu, N; "
                                    "gent: mu, Jm)"},
    {"material.E", DS_KEY_DOUBLE, "Young's modulus of the Koiter law [Pa]"},
    {"material.nu", DS_KEY_DOUBLE, "Poisson's ratio of the Koiter law"},
    {"material.eps", DS_KEY_DOUBLE, "permittivity [F/m] (default 4e-11)"},
    {"material.density", DS_KEY_DOUBLE, "mass density [kg/m^3]"},
    {"material.prestretch", DS_KEY_DOUBLE_LIST, "pre-stretch lp1, lp2 along prestretch_dir and its in-plane normal"},
    {"material.prestretch_dir", DS_KEY_DOUBLE_LIST, "pre-stretch direction d1 (default 1,0,0)"},
    {"model.shell", DS_KEY_CHOICE, "hhj (3D-stretch shell or Koiter) | kl (Kirchhoff-Love comparison model)"},
    {"model.K", DS_KEY_INT, "terms of the thickness stretch and pressure expansions (default 2)"},
    {"model.KE", DS_KEY_INT, "terms of the coupled field expansion (default 1)"},
    {"model.efield", DS_KEY_CHOICE, "none | constant | uncoupled | uncoupled_linear | coupled"},
    {"model.kinematics", DS_KEY_CHOICE, "exact | truncated"},
    {"model.membrane", DS_KEY_CHOICE, "regge | plain"},
    {"model.edge_measure", DS_KEY_CHOICE, "weighted | plain"},
    {"model.nxi", DS_KEY_INT, "thickness Gauss points (default K + 3)"},
    {"model.order", DS_KEY_INT, "element order k (1..4, default 2)"},
    {"model.qdeg", DS_KEY_INT, "triangle quadrature degree (default 2k + 2)"},
    {"model.solid", DS_KEY_CHOICE, "shell (default) | 3d: run the 3D counterpart of the scene instead (the body "
                                   "X + xi n, |xi| <= t/2, of the k = 2 shell mesh in Taylor-Hood tetrahedra, "
                                   "runtime/solid/solid.h); supports act on the midsurface line"},
    {"model.layers", DS_KEY_INT, "3d: element layers through the thickness (default 2)"},
    {"model.general", DS_KEY_STRING, "lean specialisations to switch off, comma-separated (default none): flat "
                                     "(curved kernel with b = 0 on a flat mesh), nofield (field kernel with E3 = 0 "
                                     "when no voltage is applied), efield (the uncoupled field formula on a flat "
                                     "mesh instead of the equal constant field), prestretch (pre-stretch kernel "
                                     "with F_p = I, flat meshes); results agree with the lean run to round-off"},
    {"bc.*.type", DS_KEY_CHOICE, "clamped | simple | symmetry | fix | free"},
    {"bc.*.label", DS_KEY_STRING, "edge label the condition acts on"},
    {"bc.*.point", DS_KEY_DOUBLE_LIST, "point constraint at the nearest node: x, y, z [m]"},
    {"bc.*.axis", DS_KEY_CHOICE, "x | y | z: normal of the symmetry plane"},
    {"bc.*.ux", DS_KEY_DOUBLE, "prescribed u_x per unit load factor [m] (fix)"},
    {"bc.*.uy", DS_KEY_DOUBLE, "prescribed u_y [m] (fix)"},
    {"bc.*.uz", DS_KEY_DOUBLE, "prescribed u_z [m] (fix)"},
    {"bc.*.alpha", DS_KEY_CHOICE, "free | fixed: the edge rotation (fix)"},
    {"load.V", DS_KEY_DOUBLE, "voltage at load factor 1 [V] (all elements)"},
    {"load.pressure", DS_KEY_DOUBLE, "follower pressure on the midsurface at load factor 1 [Pa] (all elements; "
                                     "along the element normal)"},
    {"load.gravity", DS_KEY_DOUBLE_LIST, "gravity vector gx, gy, gz [m/s^2] (mass rho t / det F_p)"},
    {"load.stages", DS_KEY_STRING, "load groups applied one after another, comma-separated; each stage ramps its "
                                   "group with lambda 0 -> 1 while the earlier ones stay applied: prestretch (no load: "
                                   "one step to the equilibrium of the pre-stretched reference), gravity, forces "
                                   "([force.*]; prescribed displacements ramp with the first stage), voltage (load.V, "
                                   "[voltage.*]); every load of the scene must be in a stage (default: all at once)"},
    {"load.stage_steps", DS_KEY_DOUBLE_LIST, "solver.steps of each stage (default solver.steps; prestretch: 1)"},
    {"force.*.type", DS_KEY_CHOICE, "point | edge | moment | surface"},
    {"force.*.label", DS_KEY_STRING, "edge label (edge, moment)"},
    {"force.*.point", DS_KEY_DOUBLE_LIST, "point of a point force [m]"},
    {"force.*.value", DS_KEY_DOUBLE_LIST, "force [N], line force [N/m], surface load [N/m^2] (3 comps) or moment [N]"},
    {"voltage.*.label", DS_KEY_STRING, "element region label"},
    {"voltage.*.V", DS_KEY_DOUBLE, "voltage of the region at load factor 1 [V]"},
    {"solver.steps", DS_KEY_INT, "load levels (default 10)"},
    {"solver.lambda", DS_KEY_DOUBLE, "final load factor (default 1)"},
    {"solver.rtol", DS_KEY_DOUBLE, "relative residual tolerance (default 1e-9)"},
    {"solver.atol", DS_KEY_DOUBLE, "absolute residual [N] below which a step is accepted early if the energy of the "
                                 "next correction is below rtol^2 of the step's too, or nothing drives the step (default 1e-13)"},
    {"solver.xtol", DS_KEY_DOUBLE, "relative increment tolerance (default 1e-9)"},
    {"solver.maxit", DS_KEY_INT, "Newton iterations per step (default 25)"},
    {"solver.max_cuts", DS_KEY_INT, "successive step halvings before giving up (default 10)"},
    {"solver.max_total_cuts", DS_KEY_INT, "step halvings in the whole run before giving up (default 200; 0: no limit)"},
    {"solver.method", DS_KEY_CHOICE, "load (load control with step cutting) | crisfield (arc-length, spherical "
                                     "constraint) | riks (arc-length, linearised constraint)"},
    {"solver.max_steps", DS_KEY_INT, "arc-length: steps before giving up (default 500)"},
    {"solver.psi", DS_KEY_DOUBLE, "arc-length: load weight of the constraint [m] (default: from the first step)"},
    {"solver.rot_scale", DS_KEY_DOUBLE, "arc-length: length that makes edge rotations displacements [m] (default: model size)"},
    {"solver.target_its", DS_KEY_INT, "Newton iterations the step adaptation aims for (default 5; load control: a cut step grows back while a step takes at most this many)"},
    {"solver.ds_max", DS_KEY_DOUBLE, "arc-length: largest arc length as a multiple of the first (default 4)"},
    {"solver.inertia", DS_KEY_BOOL, "negative eigenvalues of the tangent after every step (history neg_eig; default on)"},
    {"solver.locate", DS_KEY_BOOL, "locate critical points where the inertia changes (default on for crisfield and "
                                   "riks, off for load)"},
    {"solver.locate_tol", DS_KEY_DOUBLE, "relative load tolerance of the location (default 1e-6)"},
    {"solver.branch", DS_KEY_CHOICE, "off | plus | minus: switch to the bifurcated branch u_c +- tau phi at the first "
                                     "bifurcation (arc-length; default off)"},
    {"solver.branch_tau", DS_KEY_DOUBLE, "branch perturbation length tau [m] (default: the current arc length)"},
    {"solver.stop_monitor", DS_KEY_STRING, "monitor whose crossing of stop_value completes the path"},
    {"solver.stop_value", DS_KEY_DOUBLE, "value of stop_monitor that completes the path"},
    {"solver.stop_critical", DS_KEY_INT, "N: the N-th located critical point of the path (of the load stage) completes "
                                         "it (on = 1; default off = 0)"},
    {"solver.backend", DS_KEY_CHOICE, "embedded | petsc: linear solver (default embedded: CHOLMOD LLᵀ, UMFPACK LU where "
                                      "LLᵀ fails; petsc: MUMPS's pivoted LDLᵀ through PETSc, see docs/parallel.md)"},
    {"solver.petsc_options", DS_KEY_STRING, "PETSc options of solver.backend = petsc, e.g. -mat_mumps_icntl_14 40"},
    {"solver.threads", DS_KEY_INT, "threads of the element loop (default 0: OMP_NUM_THREADS or all cores, at most one per 64 elements); results "
                                   "are bitwise independent of it"},
    {"monitor.*.type", DS_KEY_CHOICE, "point | edge_mean | edge_max"},
    {"monitor.*.label", DS_KEY_STRING, "edge label (edge_mean, edge_max)"},
    {"monitor.*.point", DS_KEY_DOUBLE_LIST, "reference point (point) [m]"},
    {"monitor.*.comp", DS_KEY_CHOICE, "ux | uy | uz | ur (spherical radial) | urho (cylindrical radial) | lam"},
    {"monitor.*.scale", DS_KEY_DOUBLE, "the monitor is offset + scale * value (default 1)"},
    {"monitor.*.offset", DS_KEY_DOUBLE, "see scale (default 0)"},
    {"output.every", DS_KEY_INT, "save fields every n-th load level (default 1; 0: last only); sub-steps after a "
                                 "cut, critical points and the last step are always saved"},
    {"output.verbose", DS_KEY_BOOL, "log every Newton iteration"},
    {"output.checkpoint", DS_KEY_BOOL, "write the solver state to restart.bin after every step, for deshell run --restart "
                                       "(default on)"},
};

const ds_keyspec *ds_case_keys(int *n)
{
  *n = (int)(sizeof KEYS / sizeof KEYS[0]);
  return KEYS;
}

typedef struct monitor {
  char name[64];
  int type; /* 0 point, 1 edge mean, 2 edge max */
  const ds_mesh_label *label;
  double point[3];
  int comp;
  double scale, offset;
} monitor;

struct ds_case {
  ds_ctx *ctx;
  ds_params *p;
  char *path;
  ds_mesh *mesh;
  ds_model *model;
  ds_solid *solid;     /* model.solid = 3d: the 3D counterpart that ds_case_run solves instead */
  ds_thick_opts topt;
  double prm[8];
  char law[32];
  ds_prestretch pre;
  int has_pre;
  ds_solver_opts sopt;
  int nmon;
  monitor mon[MAXMON];
  double Vmax;
  int layers;          /* model.layers (3d) */
  int every;
  int checkpoint;      /* write restart.bin after every step */
  int stop_mon;        /* monitor index of the stop condition, -1 if none */
  int stop_critical;   /* the stop_critical-th located critical point completes the path (0: off) */
  double stop_value;
  double t;
  /* load stages (load.stages); nstage = 0: all loads in one path */
  int nstage;
  int stage_group[MAXSTAGE];   /* enum stage_group */
  int stage_steps[MAXSTAGE];
  int npend;                   /* loads of the later stages, added when their stage starts */
  ds_load pend[MAXSEC + 1];
  int pend_group[MAXSEC + 1];
  int nvpend;                  /* voltages of the voltage stage (region NULL: all elements) */
  const ds_mesh_label *vpend_reg[MAXSEC + 1];
  double vpend_V[MAXSEC + 1];
};

struct ds_model *ds_case_model(ds_case *c) { return c->model; }
const struct ds_solver_opts *ds_case_solver_opts(const ds_case *c) { return &c->sopt; }
const struct ds_mesh *ds_case_mesh(const ds_case *c) { return c->mesh; }

void ds_case_destroy(ds_case **cp)
{
  if (!cp || !*cp)
    return;
  ds_case *c = *cp;
  ds_model_destroy(&c->model);
  ds_solid_destroy(&c->solid);
  ds_mesh_destroy(&c->mesh);
  ds_params_destroy(&c->p);
  ds_free(c->ctx, c->path);
  ds_free(c->ctx, c);
  *cp = NULL;
}

/* distinct NAMEs of sections "prefix.NAME" in insertion order */
static int sections(const ds_params *p, const char *prefix, char names[][64], int nmax)
{
  int n = 0;
  size_t lp = strlen(prefix);
  for (int i = 0; i < ds_params_count(p); i++) {
    const char *sec, *key, *val, *org;
    int eff;
    ds_params_entry(p, i, &sec, &key, &val, &org, &eff);
    if (strncmp(sec, prefix, lp) || sec[lp] != '.')
      continue;
    const char *nm = sec + lp + 1;
    int found = 0;
    for (int j = 0; j < n; j++)
      found |= !strcmp(names[j], nm);
    if (!found && n < nmax)
      snprintf(names[n++], 64, "%s", nm);
  }
  return n;
}

static int need_label(ds_case *c, const char *key, int dim, const ds_mesh_label **out)
{
  const char *nm;
  DS_CALL(c->ctx, ds_params_get_string(c->ctx, c->p, key, NULL, 0, &nm));
  const ds_mesh_label *l = ds_mesh_label_find(c->mesh, nm);
  if (!l)
    return DS_PARAMS_ERROR(c->ctx, c->p, key, DS_ERR_INPUT, "label '%s' does not exist in the mesh %s", nm,
                           c->mesh->source);
  if (l->dim != dim)
    return DS_PARAMS_ERROR(c->ctx, c->p, key, DS_ERR_INPUT, "label '%s' is a set of %s, not of %s", nm,
                           l->dim == DS_MESH_EDGES ? "edges" : "elements", dim == DS_MESH_EDGES ? "edges" : "elements");
  *out = l;
  return DS_OK;
}

static int get3(ds_case *c, const char *key, double *v)
{
  int n;
  DS_CALL(c->ctx, ds_params_get_double_list(c->ctx, c->p, key, -INFINITY, INFINITY, 0, 3, v, &n));
  if (n != 3)
    return DS_PARAMS_ERROR(c->ctx, c->p, key, DS_ERR_INPUT, "expected 3 numbers, got %d", n);
  return DS_OK;
}

/* Re-raise the recorded error (status rc) as an error about key `name`: "<origin of name>: <first line of
 * the message>", so that failures found below the case layer (mesh reader, kernel selection) name the
 * case file, line and key. */
static int reraise(ds_case *c, const char *name, int rc)
{
  char msg[1024];
  const char *m = ds_ctx_message(c->ctx);
  snprintf(msg, sizeof msg, "%.*s", (int)strcspn(m, "\n"), m[0] ? m : ds_status_name(rc));
  ds_ctx_clear(c->ctx);
  return DS_PARAMS_ERROR(c->ctx, c->p, name, rc, "%s", msg);
}

/* "path:line" (or "--set ...") of the effective value of key name, "" if absent. */
static const char *origin_of(const ds_params *p, const char *name)
{
  for (int i = 0; i < ds_params_count(p); i++) {
    const char *sec, *key, *org;
    int eff;
    ds_params_entry(p, i, &sec, &key, NULL, &org, &eff);
    size_t ls = strlen(sec);
    if (eff && !strncmp(name, sec, ls) && name[ls] == '.' && !strcmp(name + ls + 1, key))
      return org;
  }
  return "";
}

/* A point key (bc/force/monitor .point) acts at the nearest node: reject points farther from every node
 * than the longest element edge (a point off the surface, usually a unit or sign slip). */
static int check_point(ds_case *c, const char *key, const double x[3])
{
  const ds_mesh *m = c->mesh;
  double hmax = 0;
  for (int e = 0; e < m->nelem; e++)
    for (int a = 0; a < 3; a++) {
      const double *p = m->x[m->elem[(size_t)e * m->nloc + a]], *q = m->x[m->elem[(size_t)e * m->nloc + (a + 1) % 3]];
      hmax = fmax(hmax, sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2])));
    }
  int nd = ds_mesh_nearest_node(m, x);
  if (nd < 0)
    return DS_PARAMS_ERROR(c->ctx, c->p, key, DS_ERR_INPUT, "the mesh has no nodes");
  const double *y = m->x[nd];
  double d = sqrt((x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) + (x[2] - y[2]) * (x[2] - y[2]));
  if (!(d <= hmax))
    return DS_PARAMS_ERROR(c->ctx, c->p, key, DS_ERR_INPUT,
                           "the point is %.3g from the nearest node (%.6g, %.6g, %.6g) of the mesh %s, farther than its "
                           "longest element edge %.3g: not on the surface", d, y[0], y[1], y[2], m->source, hmax);
  return DS_OK;
}

/* What a boundary condition asserts on an edge: constrained displacement components and their values, the
 * edge rotation (+1 fixed, -1 free by definition (simple), 0 not said), and "nothing" (free). */
typedef struct bc_claim {
  int mask, alpha, free, sym_axis;
  double v[3];
} bc_claim;

static bc_claim bc_claim_of(const ds_bc *b)
{
  bc_claim q = {0, 0, 0, -1, {0, 0, 0}};
  switch (b->type) {
  case DS_BC_CLAMPED: q.mask = 7; q.alpha = 1; break;
  case DS_BC_SIMPLE: q.mask = 7; q.alpha = -1; break;
  case DS_BC_SYMMETRY: q.mask = 1 << b->mask; q.alpha = 1; q.sym_axis = b->mask; break;
  case DS_BC_FIX:
    q.mask = b->mask;
    q.alpha = b->fix_alpha ? 1 : 0;
    for (int i = 0; i < 3; i++)
      q.v[i] = b->value[i];
    break;
  default: q.free = 1; break;
  }
  return q;
}

/* Two [bc.*] sections whose edge labels share an edge conflict when they contradict each other there: one is
 * `free`; one keeps the rotation free (simple) and the other fixes it (clamped, symmetry, fix with
 * alpha = fixed); both prescribe a displacement component with different values; or two symmetry planes.
 * Redundant, consistent conditions (clamped and fix uz = 0, two fix sections on distinct components) pass. */
static int check_bc_conflicts(ds_case *c, const ds_bc *bcs, char (*names)[64], int nb)
{
  static const char *const comp[3] = {"u_x", "u_y", "u_z"};
  for (int a = 0; a < nb; a++)
    for (int b = a + 1; b < nb; b++) {
      const ds_mesh_label *la = bcs[a].label, *lb = bcs[b].label;
      if (!la || !lb)
        continue;
      bc_claim qa = bc_claim_of(&bcs[a]), qb = bc_claim_of(&bcs[b]);
      char why[160] = "";
      if (qa.free || qb.free)
        snprintf(why, sizeof why, "one of them is 'free'");
      else if (qa.alpha * qb.alpha < 0)
        snprintf(why, sizeof why, "one keeps the edge rotation free (simple), the other fixes it");
      else if (qa.sym_axis >= 0 && qb.sym_axis >= 0 && qa.sym_axis != qb.sym_axis)
        snprintf(why, sizeof why, "two different symmetry planes");
      else
        for (int i = 0; i < 3 && !why[0]; i++)
          if ((qa.mask & qb.mask) >> i & 1 && fabs(qa.v[i] - qb.v[i]) > 1e-14 * (fabs(qa.v[i]) + fabs(qb.v[i])))
            snprintf(why, sizeof why, "%s = %g and %s = %g", comp[i], qa.v[i], comp[i], qb.v[i]);
      if (!why[0])
        continue;
      int shared = -1;
      for (int i = 0, j = 0; i < la->n && j < lb->n && shared < 0;) /* items ascending */
        if (la->items[i] == lb->items[j])
          shared = la->items[i];
        else if (la->items[i] < lb->items[j])
          i++;
        else
          j++;
      if (shared < 0)
        continue;
      char ka[160], kb[160];
      snprintf(ka, sizeof ka, "bc.%s.label", names[a]);
      snprintf(kb, sizeof kb, "bc.%s.label", names[b]);
      const double *p = c->mesh->x[c->mesh->vert_node[c->mesh->edge_vert[shared][0]]];
      const double *q = c->mesh->x[c->mesh->vert_node[c->mesh->edge_vert[shared][1]]];
      return DS_PARAMS_ERROR(c->ctx, c->p, kb, DS_ERR_INPUT,
                             "conflicting boundary conditions on edge %d ((%.6g, %.6g, %.6g)-(%.6g, %.6g, %.6g)), which is "
                             "also in label '%s' of [bc.%s] (%s): %s",
                             shared, p[0], p[1], p[2], q[0], q[1], q[2], la->name, names[a], origin_of(c->p, ka), why);
    }
  return DS_OK;
}

static int build_mesh(ds_case *c, int k)
{
  ds_ctx *ctx = c->ctx;
  ds_params *p = c->p;
  static const char *const gens[] = {"rectangle", "arc", "sphere", "file", NULL};
  static const char *const pats[] = {"right", "left", "alternate", "crossed", NULL};
  int gen, pat;
  DS_CALL(ctx, ds_params_get_choice(ctx, p, "mesh.generator", "rectangle", DS_PARAM_DEFAULT, gens, &gen));
  DS_CALL(ctx, ds_params_get_choice(ctx, p, "mesh.pattern", "right", DS_PARAM_DEFAULT, pats, &pat));
  if (gen == 0) {
    double lx, ly, x0, y0;
    int nx, ny;
    DS_CALL(ctx, ds_params_get_double(ctx, p, "geometry.lx", 1.0, 0, INFINITY, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &lx));
    DS_CALL(ctx, ds_params_get_double(ctx, p, "geometry.ly", 1.0, 0, INFINITY, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &ly));
    DS_CALL(ctx, ds_params_get_double(ctx, p, "geometry.x0", 0.0, -INFINITY, INFINITY, DS_PARAM_DEFAULT, &x0));
    DS_CALL(ctx, ds_params_get_double(ctx, p, "geometry.y0", 0.0, -INFINITY, INFINITY, DS_PARAM_DEFAULT, &y0));
    DS_CALL(ctx, ds_params_get_int(ctx, p, "mesh.nx", 4, 1, 100000, DS_PARAM_DEFAULT, &nx));
    DS_CALL(ctx, ds_params_get_int(ctx, p, "mesh.ny", 4, 1, 100000, DS_PARAM_DEFAULT, &ny));
    DS_CALL(ctx, ds_mesh_rectangle_ex(ctx, k, x0, x0 + lx, y0, y0 + ly, nx, ny, pat, &c->mesh));
  } else if (gen == 1) {
    double R, a, h;
    int nx, ny;
    DS_CALL(ctx, ds_params_get_double(ctx, p, "geometry.R", 0.02, 0, INFINITY, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &R));
    DS_CALL(ctx, ds_params_get_double(ctx, p, "geometry.a", 0.01, 0, R, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &a));
    DS_CALL(ctx, ds_params_get_double(ctx, p, "geometry.h", 0.01, 0, INFINITY, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &h));
    DS_CALL(ctx, ds_params_get_int(ctx, p, "mesh.nx", 8, 1, 100000, DS_PARAM_DEFAULT, &nx));
    DS_CALL(ctx, ds_params_get_int(ctx, p, "mesh.ny", 4, 1, 100000, DS_PARAM_DEFAULT, &ny));
    DS_CALL(ctx, ds_mesh_arc_ex(ctx, k, R, a, h, nx, ny, pat, &c->mesh));
  } else if (gen == 2) {
    double R;
    int n, part;
    static const char *const parts[] = {"quarter", "half", "full", NULL};
    DS_CALL(ctx, ds_params_get_double(ctx, p, "geometry.R", 0.02, 0, INFINITY, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &R));
    DS_CALL(ctx, ds_params_get_int(ctx, p, "mesh.n", 4, 1, 10000, DS_PARAM_DEFAULT, &n));
    DS_CALL(ctx, ds_params_get_choice(ctx, p, "mesh.part", "quarter", DS_PARAM_DEFAULT, parts, &part));
    const int pv[3] = {DS_MESH_SPHERE_QUARTER, DS_MESH_SPHERE_HALF, DS_MESH_SPHERE_FULL};
    DS_CALL(ctx, ds_mesh_sphere(ctx, k, R, pv[part], n, &c->mesh));
  } else {
    const char *file, *opts;
    DS_CALL(ctx, ds_params_get_string(ctx, p, "mesh.file", NULL, 0, &file));
    if (!file[0])
      return DS_PARAMS_ERROR(ctx, p, "mesh.file", DS_ERR_INPUT, "empty file name");
    DS_CALL(ctx, ds_params_get_string(ctx, p, "mesh.options", "", DS_PARAM_DEFAULT, &opts));
    char full[4096], optbuf[4096];
    if (file[0] != '/' && c->path && strchr(c->path, '/')) {
      int dl = (int)(strrchr(c->path, '/') - c->path);
      snprintf(full, sizeof full, "%.*s/%s", dl, c->path, file);
    } else {
      snprintf(full, sizeof full, "%s", file);
    }
    double size = 0;
    DS_CALL(ctx, ds_params_get_double(ctx, p, "mesh.size", 0.0, 0, INFINITY, DS_PARAM_DEFAULT, &size));
    if (size > 0)
      snprintf(optbuf, sizeof optbuf, "size=%.17g %s", size, opts);
    else
      snprintf(optbuf, sizeof optbuf, "%s", opts);
    int rc = ds_mesh_read_gmsh(ctx, full, k, optbuf, &c->mesh);
    if (rc) /* the reader's message names the mesh file and entity; name the key that caused it */
      return reraise(c, strstr(ds_ctx_message(ctx), ": mesh option ") ? "mesh.options" : "mesh.file", rc);
  }
  return DS_OK;
}

/* 1 if all nodes lie in one plane (relative tolerance 1e-12) */
static int mesh_is_flat(const ds_mesh *m)
{
  double c[3] = {0, 0, 0}, n[3] = {0, 0, 0}, size = 0;
  for (int i = 0; i < m->nnode; i++)
    for (int j = 0; j < 3; j++)
      c[j] += m->x[i][j] / m->nnode;
  for (int e = 0; e < m->nelem; e++) {
    const int *en = m->elem + (size_t)e * m->nloc;
    const double *a = m->x[en[0]], *b = m->x[en[1]], *d = m->x[en[2]];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    n[0] += u[1] * v[2] - u[2] * v[1];
    n[1] += u[2] * v[0] - u[0] * v[2];
    n[2] += u[0] * v[1] - u[1] * v[0];
  }
  double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(l > 0))
    return 0;
  for (int i = 0; i < m->nnode; i++)
    for (int j = 0; j < 3; j++)
      size = fmax(size, fabs(m->x[i][j] - c[j]));
  for (int i = 0; i < m->nnode; i++) {
    double d = 0;
    for (int j = 0; j < 3; j++)
      d += (m->x[i][j] - c[j]) * n[j] / l;
    if (fabs(d) > 1e-12 * size)
      return 0;
  }
  return 1;
}

/* model.solid = 3d: the 3D body of the scene (runtime/solid/solid.h) with the exact normals of the generators
 * (arc: radial from the z axis; sphere: radial; rectangle: +z), averaged ones for files. Scene parts
 * without a 3D counterpart here are rejected by key. */
static int make_solid(ds_case *c, int efield, int koiter, int nvreg, int layers)
{
  ds_ctx *ctx = c->ctx;
  ds_params *p = c->p;
  char key[160] = "", fs[MAXSEC][64];
  if (koiter)
    snprintf(key, sizeof key, "material.law");
  else if (c->has_pre)
    snprintf(key, sizeof key, "material.prestretch");
  else if (ds_params_has(p, "load.gravity"))
    snprintf(key, sizeof key, "load.gravity");
  else if (ds_params_has(p, "load.pressure"))
    snprintf(key, sizeof key, "load.pressure");
  else if (nvreg > 0 && sections(p, "voltage", fs, MAXSEC) > 0)
    snprintf(key, sizeof key, "voltage.%s.V", fs[0]);
  else if (sections(p, "force", fs, MAXSEC) > 0)
    snprintf(key, sizeof key, "force.%s.type", fs[0]);
  else if (ds_params_has(p, "solver.method")) {
    static const char *const methods[] = {"load", "crisfield", "riks", NULL};
    int method;
    DS_CALL(ctx, ds_params_get_choice(ctx, p, "solver.method", "load", DS_PARAM_DEFAULT, methods, &method));
    if (method != DS_PATH_LOAD)
      snprintf(key, sizeof key, "solver.method");
  }
  if (key[0])
    return DS_PARAMS_ERROR(ctx, p, key, DS_ERR_INPUT,
                           "model.solid = 3d: this part of the scene has no 3D counterpart yet (supported: a "
                           "generated law, load.V on the whole body, bc.*, monitor.*, load control)");
  static const char *const gens[] = {"rectangle", "arc", "sphere", "file", NULL};
  int gen;
  DS_CALL(ctx, ds_params_get_choice(ctx, p, "mesh.generator", "rectangle", DS_PARAM_DEFAULT, gens, &gen));
  const ds_mesh *m = c->mesh;
  double(*n)[3] = NULL;
  if (gen != 3) {
    n = ds_malloc(ctx, (size_t)m->nnode, sizeof *n);
    DS_CHECK_ALLOC(ctx, n);
    for (int a = 0; a < m->nnode; a++) {
      const double *X = m->x[a];
      const double l = gen == 1 ? hypot(X[0], X[1]) : sqrt(X[0] * X[0] + X[1] * X[1] + X[2] * X[2]);
      n[a][0] = gen == 0 ? 0.0 : X[0] / l;
      n[a][1] = gen == 0 ? 0.0 : X[1] / l;
      n[a][2] = gen == 0 ? 1.0 : gen == 1 ? 0.0 : X[2] / l;
    }
  }
  ds_solid_opts so = {c->law, c->prm, 0.0, efield, c->t, layers, 0, (const double(*)[3])n, 0};
  if (efield != DS_EFIELD_NONE)
    so.eps = c->prm[c->topt.nprm - 1];
  int nthreads;
  DS_CALL(ctx, ds_params_get_int(ctx, p, "solver.threads", 0, 0, 64, DS_PARAM_DEFAULT, &nthreads));
  so.nthreads = nthreads;
  int rc = ds_solid_create(ctx, m, &so, &c->solid);
  ds_free(ctx, n);
  if (rc)
    return reraise(c, m->order != 2 ? "model.order" : efield == DS_EFIELD_UNCOUPLED_LINEAR ? "model.efield" : "model.solid", rc);
  c->layers = layers;
  return DS_OK;
}

static int layers_of(const ds_case *c) { return c->layers; }

/* load.stages and load.stage_steps: the sequence of load groups; every load group the scene has must
 * be in it, and every listed group must have a load (prestretch: a pre-stretch) */
static int parse_stages(ds_case *c, int has_forces, int has_gravity, int has_voltage)
{
  ds_ctx *ctx = c->ctx;
  ds_params *p = c->p;
  c->nstage = 0;
  if (!ds_params_has(p, "load.stages"))
    return DS_OK;
  const char *sv;
  DS_CALL(ctx, ds_params_get_string(ctx, p, "load.stages", NULL, 0, &sv));
  char buf[256];
  snprintf(buf, sizeof buf, "%s", sv);
  int seen[MAXSTAGE] = {0};
  const int has[MAXSTAGE] = {c->has_pre, has_gravity, has_forces, has_voltage};
  for (char *sp = NULL, *tok = strtok_r(buf, ", ", &sp); tok; tok = strtok_r(NULL, ", ", &sp)) {
    int g = -1;
    for (int i = 0; STAGE_NAMES[i]; i++)
      if (!strcmp(tok, STAGE_NAMES[i]))
        g = i;
    if (g < 0)
      return DS_PARAMS_ERROR(ctx, p, "load.stages", DS_ERR_INPUT,
                             "unknown stage '%s' (expected prestretch, gravity, forces or voltage)", tok);
    if (seen[g])
      return DS_PARAMS_ERROR(ctx, p, "load.stages", DS_ERR_INPUT, "stage '%s' listed twice", tok);
    if (!has[g])
      return DS_PARAMS_ERROR(ctx, p, "load.stages", DS_ERR_INPUT, "stage '%s': the scene has no %s", tok,
                             g == STAGE_PRESTRETCH ? "pre-stretch (material.prestretch)"
                             : g == STAGE_GRAVITY  ? "gravity (load.gravity)"
                             : g == STAGE_FORCES   ? "[force.*]"
                                                   : "voltage (load.V or [voltage.*])");
    seen[g] = 1;
    c->stage_group[c->nstage++] = g;
  }
  if (!c->nstage)
    return DS_PARAMS_ERROR(ctx, p, "load.stages", DS_ERR_INPUT, "no stage given");
  for (int g = 1; g < MAXSTAGE; g++)
    if (has[g] && !seen[g])
      return DS_PARAMS_ERROR(ctx, p, "load.stages", DS_ERR_INPUT, "no stage for the scene's %s", STAGE_NAMES[g]);
  int steps;
  DS_CALL(ctx, ds_params_get_int(ctx, p, "solver.steps", 10, 1, 1000000, DS_PARAM_DEFAULT, &steps));
  for (int s = 0; s < c->nstage; s++)
    c->stage_steps[s] = c->stage_group[s] == STAGE_PRESTRETCH ? 1 : steps;
  if (ds_params_has(p, "load.stage_steps")) {
    double v[MAXSTAGE];
    int n;
    DS_CALL(ctx, ds_params_get_double_list(ctx, p, "load.stage_steps", 1, 1e6, 0, MAXSTAGE, v, &n));
    if (n != c->nstage)
      return DS_PARAMS_ERROR(ctx, p, "load.stage_steps", DS_ERR_INPUT, "%d values for %d stages", n, c->nstage);
    for (int s = 0; s < n; s++) {
      if (v[s] != floor(v[s]))
        return DS_PARAMS_ERROR(ctx, p, "load.stage_steps", DS_ERR_INPUT, "%g is not a whole number of steps", v[s]);
      c->stage_steps[s] = (int)v[s];
    }
  }
  return DS_OK;
}

/* a load of group g: into the model now (no stages, or g is the first stage) or when its stage starts */
static int add_load(ds_case *c, int g, const ds_load *ld)
{
  if (!c->nstage || c->stage_group[0] == g)
    return ds_model_add_load(c->model, ld);
  DS_CHECK(c->ctx, c->npend < MAXSEC + 1, DS_ERR_INPUT, "too many loads");
  c->pend[c->npend] = *ld;
  c->pend_group[c->npend++] = g;
  return DS_OK;
}

static int add_voltage(ds_case *c, const ds_mesh_label *reg, double V)
{
  if (!c->nstage || c->stage_group[0] == STAGE_VOLTAGE)
    return ds_model_set_voltage(c->model, reg, V);
  DS_CHECK(c->ctx, c->nvpend < MAXSEC + 1, DS_ERR_INPUT, "too many voltage regions");
  c->vpend_reg[c->nvpend] = reg;
  c->vpend_V[c->nvpend++] = V;
  return DS_OK;
}

int ds_case_load(ds_ctx *ctx, const char *path, int nset, const char *const *sets, ds_case **out)
{
  *out = NULL;
  ds_case *c = ds_calloc(ctx, 1, sizeof *c);
  if (!c)
    return DS_ERR_MEMORY;
  c->ctx = ctx;
  int rc = ds_params_create(ctx, &c->p);
  if (rc)
    goto fail;
  if (path) {
    c->path = ds_strdup(ctx, path);
    if (!c->path) {
      rc = DS_ERR_MEMORY;
      goto fail;
    }
    if ((rc = ds_params_read_ini(ctx, c->p, path)))
      goto fail;
    if (ds_params_count(c->p) == 0) {
      rc = DS_ERROR(ctx, DS_ERR_INPUT, "%s: empty case file (no key = value line in any [section])", path);
      goto fail;
    }
  }
  for (int i = 0; i < nset; i++)
    if ((rc = ds_params_set(ctx, c->p, sets[i])))
      goto fail;
  {
    /* the declared keys plus material.<constant> of every generated law (adding a law needs no
     * runtime edit) */
    enum { NK = sizeof KEYS / sizeof KEYS[0] };
    ds_keyspec table[NK + 64];
    char names[64][80];
    int n = NK, nk;
    memcpy(table, KEYS, sizeof KEYS);
    const dsk_kernel *all = ds_kernels_all(&nk);
    for (int i = 0; i < nk && n < NK + 64; i++) {
      if (all[i].kind != DSK_KIND_LAW)
        continue;
      for (int j = 0; j < all[i].nprm && n < NK + 64; j++) {
        snprintf(names[n - NK], sizeof names[0], "material.%s", all[i].prm_names[j]);
        int dup = 0;
        for (int l = 0; l < n; l++)
          dup |= !strcmp(table[l].name, names[n - NK]);
        if (!dup) {
          table[n] = (ds_keyspec){names[n - NK], DS_KEY_DOUBLE, "constant of a material law"};
          n++;
        }
      }
    }
    if ((rc = ds_params_check_known(ctx, c->p, table, n)))
      goto fail;
  }
  ds_params *p = c->p;
#define CALL(x)                                                                                                  \
  do {                                                                                                           \
    if ((rc = (x)))                                                                                              \
      goto fail;                                                                                                 \
  } while (0)
  /* ---- model ---- */
  int k, shell, efield, kin, membrane, edgem, K, KE, nxi, qdeg, law;
  static const char *const shells[] = {"hhj", "kl", NULL};
  static const char *const efields[] = {"none", "constant", "uncoupled", "uncoupled_linear", "coupled", NULL};
  static const char *const kins[] = {"exact", "truncated", NULL};
  static const char *const membs[] = {"regge", "plain", NULL};
  static const char *const edges[] = {"weighted", "plain", NULL};
  const char *lawname;
  CALL(ds_params_get_int(ctx, p, "model.order", 2, 1, 4, DS_PARAM_DEFAULT, &k));
  CALL(ds_params_get_choice(ctx, p, "model.shell", "hhj", DS_PARAM_DEFAULT, shells, &shell));
  CALL(ds_params_get_choice(ctx, p, "model.kinematics", "exact", DS_PARAM_DEFAULT, kins, &kin));
  CALL(ds_params_get_choice(ctx, p, "model.membrane", "regge", DS_PARAM_DEFAULT, membs, &membrane));
  CALL(ds_params_get_choice(ctx, p, "model.edge_measure", "weighted", DS_PARAM_DEFAULT, edges, &edgem));
  CALL(ds_params_get_int(ctx, p, "model.K", 2, 1, DS_THICK_MAX_K, DS_PARAM_DEFAULT, &K));
  CALL(ds_params_get_int(ctx, p, "model.KE", 1, 1, DS_THICK_MAX_K, DS_PARAM_DEFAULT, &KE));
  CALL(ds_params_get_int(ctx, p, "model.nxi", 0, 1, DS_THICK_MAX_NXI, DS_PARAM_DEFAULT, &nxi));
  CALL(ds_params_get_int(ctx, p, "model.qdeg", 0, 1, 31, DS_PARAM_DEFAULT, &qdeg));
  CALL(ds_params_get_string(ctx, p, "material.law", "neohooke", DS_PARAM_DEFAULT, &lawname));
  const dsk_kernel *lawk = NULL;
  law = !strcmp(lawname, "koiter") ? 4 : 0;
  if (law != 4) {
    char kn[80];
    snprintf(kn, sizeof kn, "law_%s", lawname);
    lawk = ds_kernel_find(kn);
    if (!lawk || strlen(lawname) >= sizeof c->law) {
      char list[512] = "";
      int nk;
      const dsk_kernel *all = ds_kernels_all(&nk);
      for (int i = 0; i < nk; i++)
        if (all[i].kind == DSK_KIND_LAW && strlen(list) + strlen(all[i].law) + 3 < sizeof list) {
          strcat(list, all[i].law);
          strcat(list, ", ");
        }
      rc = DS_PARAMS_ERROR(ctx, p, "material.law", DS_ERR_INPUT, "unknown law '%s' (generated: %skoiter)", lawname,
                           list);
      goto fail;
    }
  }
  CALL(ds_params_get_double(ctx, p, "load.V", 0.0, -INFINITY, INFINITY, DS_PARAM_DEFAULT, &c->Vmax));
  char vsec[MAXSEC][64];
  int nvreg = sections(p, "voltage", vsec, MAXSEC);
  int has_field_load = c->Vmax != 0.0 || nvreg > 0;
  CALL(ds_params_get_choice(ctx, p, "model.efield", has_field_load ? "coupled" : "none", DS_PARAM_DEFAULT, efields,
                            &efield));
  if (efield == 0 && has_field_load) {
    rc = DS_PARAMS_ERROR(ctx, p, "model.efield", DS_ERR_INPUT,
                         "a voltage is applied (load.V or [voltage.*]) but the scene has no electric field");
    goto fail;
  }
  /* lean variants (see the head comment) and the model.general switches */
  int gen_flat = 0, gen_nofield = 0, gen_efield = 0, gen_pre = 0;
  {
    const char *gs;
    CALL(ds_params_get_string(ctx, p, "model.general", "none", DS_PARAM_DEFAULT, &gs));
    char buf[256];
    snprintf(buf, sizeof buf, "%s", gs);
    for (char *sv = NULL, *tok = strtok_r(buf, ", ", &sv); tok; tok = strtok_r(NULL, ", ", &sv)) {
      if (!strcmp(tok, "flat"))
        gen_flat = 1;
      else if (!strcmp(tok, "nofield"))
        gen_nofield = 1;
      else if (!strcmp(tok, "efield"))
        gen_efield = 1;
      else if (!strcmp(tok, "prestretch"))
        gen_pre = 1;
      else if (strcmp(tok, "none")) {
        rc = DS_PARAMS_ERROR(ctx, p, "model.general", DS_ERR_INPUT,
                             "unknown specialisation '%s' (expected flat, nofield, efield, prestretch or none)", tok);
        goto fail;
      }
    }
    if ((gen_flat || gen_nofield || gen_efield || gen_pre) && law == 4) {
      rc = DS_PARAMS_ERROR(ctx, p, "model.general", DS_ERR_INPUT, "the Koiter law has only one kernel");
      goto fail;
    }
  }
  if (!has_field_load && efield != DS_EFIELD_NONE && !gen_nofield) {
    ds_log(ctx, DS_LOG_INFO, "no voltage applied: electric terms dropped (model.general = nofield keeps them)");
    efield = DS_EFIELD_NONE;
  } else if (!has_field_load && efield == DS_EFIELD_NONE && gen_nofield) {
    efield = DS_EFIELD_CONSTANT; /* the field kernel with E3 = 0 */
  }
  CALL(ds_params_get_double(ctx, p, "geometry.t", 1e-3, 0, INFINITY, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &c->t));
  /* material constants */
  int np = 0;
  const int koiter = law == 4;
  if (koiter) {
    if (shell == 1 || efield != 0) {
      rc = DS_PARAMS_ERROR(ctx, p, "material.law", DS_ERR_INPUT,
                           "the Koiter law is a purely elastic hhj shell (no kl model, no electric field)");
      goto fail;
    }
    double E, nu;
    CALL(ds_params_get_double(ctx, p, "material.E", 0, 0, INFINITY, DS_PARAM_LO_OPEN, &E));
    CALL(ds_params_get_double(ctx, p, "material.nu", 0.0, -1.0, 0.5, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &nu));
    c->prm[np++] = c->t;
    c->prm[np++] = E;
    c->prm[np++] = nu;
  } else {
    /* the law's constants by the names the generator gave them: each must be > 0, except N > 1
     * (Arruda-Boyce chain segments) and mu2 >= 0 (a Mooney-Rivlin law may have no I2 term) */
    for (int j = 0; j < lawk->nprm; j++) {
      char key[80];
      const char *pname = lawk->prm_names[j];
      snprintf(key, sizeof key, "material.%s", pname);
      if (!strcmp(pname, "mu2"))
        CALL(ds_params_get_double(ctx, p, key, 0, 0, INFINITY, 0, &c->prm[np]));
      else
        CALL(ds_params_get_double(ctx, p, key, 0, !strcmp(pname, "N") ? 1.0 : 0.0, INFINITY, DS_PARAM_LO_OPEN,
                                  &c->prm[np]));
      np++;
    }
    if (efield != 0) {
      double eps;
      CALL(ds_params_get_double(ctx, p, "material.eps", 4e-11, 0, INFINITY, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &eps));
      c->prm[np++] = eps;
    }
  }
  snprintf(c->law, sizeof c->law, "%s", lawname);
  /* a constant of another law is a mistake, not something to ignore */
  for (int i = 0; i < ds_params_count(p); i++) {
    const char *sec, *key, *val, *org;
    int eff;
    ds_params_entry(p, i, &sec, &key, &val, &org, &eff);
    if (strcmp(sec, "material") || !strcmp(key, "law") || !strcmp(key, "eps") || !strcmp(key, "density") ||
        !strncmp(key, "prestretch", 10))
      continue;
    int ok = 0;
    if (koiter)
      ok = !strcmp(key, "E") || !strcmp(key, "nu");
    else
      for (int j = 0; j < lawk->nprm; j++)
        ok |= !strcmp(key, lawk->prm_names[j]);
    if (!ok) {
      char full[96];
      snprintf(full, sizeof full, "material.%s", key);
      rc = DS_PARAMS_ERROR(ctx, p, full, DS_ERR_INPUT, "not a constant of the law '%s'", lawname);
      goto fail;
    }
  }
  /* pre-stretch */
  if (ds_params_has(p, "material.prestretch")) {
    double v[3];
    int n;
    CALL(ds_params_get_double_list(ctx, p, "material.prestretch", 0, INFINITY, DS_PARAM_LO_OPEN, 2, v, &n));
    if (n != 2) {
      rc = DS_PARAMS_ERROR(ctx, p, "material.prestretch", DS_ERR_INPUT, "expected two stretches lp1, lp2");
      goto fail;
    }
    double d[3] = {1, 0, 0};
    if (ds_params_has(p, "material.prestretch_dir"))
      CALL(get3(c, "material.prestretch_dir", d));
    double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(l > 0)) {
      rc = DS_PARAMS_ERROR(ctx, p, "material.prestretch_dir", DS_ERR_INPUT, "zero direction");
      goto fail;
    }
    c->has_pre = !(v[0] == 1.0 && v[1] == 1.0) || gen_pre; /* F_p = I is no pre-stretch */
    c->pre.lp1 = v[0];
    c->pre.lp2 = v[1];
    for (int i = 0; i < 3; i++)
      c->pre.d1[i] = d[i] / l;
  } else if (gen_pre) {
    /* the pre-stretch kernel with F_p = I (direction from material.prestretch_dir, default x) */
    double d[3] = {1, 0, 0};
    if (ds_params_has(p, "material.prestretch_dir"))
      CALL(get3(c, "material.prestretch_dir", d));
    double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(l > 0)) {
      rc = DS_PARAMS_ERROR(ctx, p, "material.prestretch_dir", DS_ERR_INPUT, "zero direction");
      goto fail;
    }
    c->has_pre = 1;
    c->pre.lp1 = c->pre.lp2 = 1.0;
    for (int i = 0; i < 3; i++)
      c->pre.d1[i] = d[i] / l;
  }
  /* ---- mesh ---- */
  CALL(build_mesh(c, k));
  const int mesh_flat = mesh_is_flat(c->mesh);
  int flat = mesh_flat && !gen_flat;
  if (gen_flat && !mesh_flat) {
    rc = DS_PARAMS_ERROR(ctx, p, "model.general", DS_ERR_INPUT, "flat: the mesh is not flat (the curved kernel "
                                                                 "is in use anyway)");
    goto fail;
  }
  if (gen_pre && !mesh_flat) {
    rc = DS_PARAMS_ERROR(ctx, p, "model.general", DS_ERR_INPUT, "prestretch: pre-stretch kernels exist for flat "
                                                                 "meshes only");
    goto fail;
  }
  if (mesh_flat && !gen_efield && (efield == DS_EFIELD_UNCOUPLED || efield == DS_EFIELD_UNCOUPLED_LINEAR)) {
    ds_log(ctx, DS_LOG_INFO, "flat mesh: the uncoupled field is the constant field V/t (model.general = efield keeps "
                             "its formula)");
    efield = DS_EFIELD_CONSTANT;
  }
  if (c->has_pre && !flat) {
    rc = DS_PARAMS_ERROR(ctx, p, gen_flat ? "model.general" : "material.prestretch", DS_ERR_INPUT,
                         gen_flat ? "flat and a pre-stretch: there is no curved pre-stretch kernel"
                                  : "pre-stretch needs a flat reference surface");
    goto fail;
  }
  if (c->has_pre) {
    /* d2 = n x d1 with the mesh normal */
    double A[6], X[3], th[2] = {1.0 / 3.0, 1.0 / 3.0};
    ds_mesh_eval(c->mesh, 0, th, X, A);
    double n[3] = {A[1] * A[5] - A[2] * A[4], A[2] * A[3] - A[0] * A[5], A[0] * A[4] - A[1] * A[3]};
    double ln = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    double *d1 = c->pre.d1, dn = (d1[0] * n[0] + d1[1] * n[1] + d1[2] * n[2]) / ln;
    if (fabs(dn) > 1e-8) {
      rc = DS_PARAMS_ERROR(ctx, p, "material.prestretch_dir", DS_ERR_INPUT, "direction is not in the membrane plane");
      goto fail;
    }
    c->pre.d2[0] = (n[1] * d1[2] - n[2] * d1[1]) / ln;
    c->pre.d2[1] = (n[2] * d1[0] - n[0] * d1[2]) / ln;
    c->pre.d2[2] = (n[0] * d1[1] - n[1] * d1[0]) / ln;
  }
  ds_thick_opts to = {koiter ? DS_MODEL_KOITER : shell == 1 ? DS_MODEL_KL : DS_MODEL_SHELL, c->law, K, KE, efield,
                      kin, nxi, flat, c->has_pre, c->t, c->prm, np};
  c->topt = to;
  int nthreads;
  CALL(ds_params_get_int(ctx, p, "solver.threads", 0, 0, 64, DS_PARAM_DEFAULT, &nthreads));
  ds_model_opts mo = {k, membrane, edgem, qdeg, &c->topt, c->has_pre ? &c->pre : NULL, nthreads};
  rc = ds_model_create(ctx, c->mesh, &mo, &c->model);
  if (rc == DS_ERR_INPUT) {
    /* no kernel for this combination, or a model option it does not support: name the key that selects it */
    const char *key = shell == 1 && efield == DS_EFIELD_COUPLED ? "model.efield"
                      : c->has_pre                              ? "material.prestretch"
                      : kin                                     ? "model.kinematics"
                      : ds_params_has(p, "model.nxi")           ? "model.nxi"
                                                                : "model.shell";
    rc = reraise(c, key, rc);
  }
  if (rc)
    goto fail;
  ds_log(ctx, DS_LOG_INFO, "kernel: %s (K=%d, KE=%d, n_xi=%d), element order %d, %s membrane, %s edge measure",
         ds_thick_kernel(ds_model_thick(c->model))->name, K, KE, ds_thick_nxi(ds_model_thick(c->model)), k,
         membrane ? "plain" : "Regge", edgem ? "plain" : "weighted");
  /* ---- the 3D counterpart (model.solid = 3d) ---- */
  {
    static const char *const solids[] = {"shell", "3d", NULL};
    int solid, layers;
    CALL(ds_params_get_choice(ctx, p, "model.solid", "shell", DS_PARAM_DEFAULT, solids, &solid));
    CALL(ds_params_get_int(ctx, p, "model.layers", 2, 1, 1000, DS_PARAM_DEFAULT, &layers));
    if (!solid && ds_params_has(p, "model.layers")) {
      rc = DS_PARAMS_ERROR(ctx, p, "model.layers", DS_ERR_INPUT, "needs model.solid = 3d");
      goto fail;
    }
    if (solid)
      CALL(make_solid(c, efield, koiter, nvreg, layers));
  }
  /* ---- boundary conditions ---- */
  char secs[MAXSEC][64];
  ds_bc bcs[MAXSEC];
  int nb = sections(p, "bc", secs, MAXSEC);
  for (int b = 0; b < nb; b++) {
    char key[160];
    static const char *const types[] = {"clamped", "simple", "symmetry", "fix", "free", NULL};
    static const char *const axes[] = {"x", "y", "z", NULL};
    static const char *const alph[] = {"free", "fixed", NULL};
    const int tmap[5] = {DS_BC_CLAMPED, DS_BC_SIMPLE, DS_BC_SYMMETRY, DS_BC_FIX, DS_BC_FREE};
    ds_bc bc;
    memset(&bc, 0, sizeof bc);
    int t;
    snprintf(key, sizeof key, "bc.%s.type", secs[b]);
    CALL(ds_params_get_choice(ctx, p, key, NULL, 0, types, &t));
    bc.type = tmap[t];
    bc.name = secs[b];
    snprintf(key, sizeof key, "bc.%s.point", secs[b]);
    if (ds_params_has(p, key)) {
      bc.has_point = 1;
      CALL(get3(c, key, bc.point));
      CALL(check_point(c, key, bc.point));
    } else {
      snprintf(key, sizeof key, "bc.%s.label", secs[b]);
      CALL(need_label(c, key, DS_MESH_EDGES, &bc.label));
    }
    if (bc.type == DS_BC_SYMMETRY) {
      snprintf(key, sizeof key, "bc.%s.axis", secs[b]);
      CALL(ds_params_get_choice(ctx, p, key, NULL, 0, axes, &bc.mask));
    }
    if (bc.type == DS_BC_FIX) {
      const char *cn[3] = {"ux", "uy", "uz"};
      for (int i = 0; i < 3; i++) {
        snprintf(key, sizeof key, "bc.%s.%s", secs[b], cn[i]);
        if (ds_params_has(p, key)) {
          bc.mask |= 1 << i;
          CALL(ds_params_get_double(ctx, p, key, 0, -INFINITY, INFINITY, 0, &bc.value[i]));
        }
      }
      int a;
      snprintf(key, sizeof key, "bc.%s.alpha", secs[b]);
      CALL(ds_params_get_choice(ctx, p, key, "free", DS_PARAM_DEFAULT, alph, &a));
      bc.fix_alpha = a;
      if (!bc.mask && !bc.fix_alpha) {
        rc = DS_PARAMS_ERROR(ctx, p, key, DS_ERR_INPUT, "bc '%s' of type fix constrains nothing (give ux, uy or uz)",
                             secs[b]);
        goto fail;
      }
    }
    bcs[b] = bc;
  }
  CALL(check_bc_conflicts(c, bcs, secs, nb));
  for (int b = 0; b < nb; b++) {
    CALL(ds_model_add_bc(c->model, &bcs[b]));
    if (c->solid && (rc = ds_solid_add_bc(c->solid, &bcs[b]))) {
      char key[160];
      snprintf(key, sizeof key, "bc.%s.type", secs[b]);
      rc = reraise(c, key, rc);
      goto fail;
    }
  }
  /* ---- loads ---- */
  nb = sections(p, "force", secs, MAXSEC);
  CALL(parse_stages(c, nb > 0, ds_params_has(p, "load.gravity"), c->Vmax != 0.0 || nvreg > 0));
  for (int b = 0; b < nb; b++) {
    char key[160];
    static const char *const types[] = {"point", "edge", "moment", "surface", NULL};
    ds_load ld;
    memset(&ld, 0, sizeof ld);
    snprintf(key, sizeof key, "force.%s.type", secs[b]);
    CALL(ds_params_get_choice(ctx, p, key, NULL, 0, types, &ld.type));
    snprintf(key, sizeof key, "force.%s.value", secs[b]);
    if (ld.type == DS_LOAD_EDGE_MOMENT) {
      int n;
      CALL(ds_params_get_double_list(ctx, p, key, -INFINITY, INFINITY, 0, 1, &ld.value, &n));
    } else {
      CALL(get3(c, key, ld.vec));
    }
    if (ld.type == DS_LOAD_POINT) {
      snprintf(key, sizeof key, "force.%s.point", secs[b]);
      CALL(get3(c, key, ld.point));
      CALL(check_point(c, key, ld.point));
    } else if (ld.type != DS_LOAD_SURFACE) {
      snprintf(key, sizeof key, "force.%s.label", secs[b]);
      CALL(need_label(c, key, DS_MESH_EDGES, &ld.label));
    }
    CALL(add_load(c, STAGE_FORCES, &ld));
  }
  if (ds_params_has(p, "load.gravity")) {
    double g[3], rho;
    CALL(get3(c, "load.gravity", g));
    CALL(ds_params_get_double(ctx, p, "material.density", 0, 0, INFINITY, DS_PARAM_LO_OPEN, &rho));
    double mass = rho * c->t / (c->has_pre ? c->pre.lp1 * c->pre.lp2 : 1.0);
    ds_load ld = {DS_LOAD_SURFACE, NULL, {0, 0, 0}, {mass * g[0], mass * g[1], mass * g[2]}, 0};
    CALL(add_load(c, STAGE_GRAVITY, &ld));
  }
  CALL(add_voltage(c, NULL, c->Vmax));
  if (c->solid)
    ds_solid_set_voltage(c->solid, c->Vmax);
  {
    double pr = 0.0;
    CALL(ds_params_get_double(ctx, p, "load.pressure", 0.0, -INFINITY, INFINITY, DS_PARAM_DEFAULT, &pr));
    if (pr != 0.0 && c->nstage) {
      rc = DS_PARAMS_ERROR(ctx, p, "load.stages", DS_ERR_INPUT, "a follower pressure (load.pressure) cannot be held "
                                                                 "between stages: remove load.stages or the pressure");
      goto fail;
    }
    if (pr != 0.0)
      CALL(ds_model_set_pressure(c->model, NULL, pr));
  }
  for (int b = 0; b < nvreg; b++) {
    char key[160];
    const ds_mesh_label *reg;
    double V;
    snprintf(key, sizeof key, "voltage.%s.label", vsec[b]);
    CALL(need_label(c, key, DS_MESH_ELEMENTS, &reg));
    snprintf(key, sizeof key, "voltage.%s.V", vsec[b]);
    CALL(ds_params_get_double(ctx, p, key, 0, -INFINITY, INFINITY, 0, &V));
    CALL(add_voltage(c, reg, V));
  }
  /* ---- monitors ---- */
  c->nmon = sections(p, "monitor", secs, MAXMON);
  for (int b = 0; b < c->nmon; b++) {
    char key[160];
    static const char *const types[] = {"point", "edge_mean", "edge_max", NULL};
    static const char *const comps[] = {"ux", "uy", "uz", "ur", "urho", "lam", NULL};
    monitor *mn = &c->mon[b];
    snprintf(mn->name, sizeof mn->name, "%s", secs[b]);
    snprintf(key, sizeof key, "monitor.%s.type", secs[b]);
    CALL(ds_params_get_choice(ctx, p, key, NULL, 0, types, &mn->type));
    snprintf(key, sizeof key, "monitor.%s.comp", secs[b]);
    CALL(ds_params_get_choice(ctx, p, key, NULL, 0, comps, &mn->comp));
    if (mn->type == 0) {
      snprintf(key, sizeof key, "monitor.%s.point", secs[b]);
      CALL(get3(c, key, mn->point));
      CALL(check_point(c, key, mn->point));
    } else {
      if (mn->comp == 5) {
        rc = DS_PARAMS_ERROR(ctx, p, key, DS_ERR_INPUT, "comp lam is available for point monitors only");
        goto fail;
      }
      snprintf(key, sizeof key, "monitor.%s.label", secs[b]);
      CALL(need_label(c, key, DS_MESH_EDGES, &mn->label));
    }
    snprintf(key, sizeof key, "monitor.%s.scale", secs[b]);
    CALL(ds_params_get_double(ctx, p, key, 1.0, -INFINITY, INFINITY, DS_PARAM_DEFAULT, &mn->scale));
    snprintf(key, sizeof key, "monitor.%s.offset", secs[b]);
    CALL(ds_params_get_double(ctx, p, key, 0.0, -INFINITY, INFINITY, DS_PARAM_DEFAULT, &mn->offset));
  }
  /* ---- solver and output ---- */
  ds_solver_opts_default(&c->sopt);
  static const char *const methods[] = {"load", "crisfield", "riks", NULL};
  static const char *const branches[] = {"off", "plus", "minus", NULL};
  int method, branch;
  CALL(ds_params_get_choice(ctx, p, "solver.method", "load", DS_PARAM_DEFAULT, methods, &method));
  c->sopt.method = method; /* the choice order is enum ds_path_method */
  CALL(ds_params_get_int(ctx, p, "solver.max_steps", 500, 1, 1000000, DS_PARAM_DEFAULT, &c->sopt.max_steps));
  CALL(ds_params_get_double(ctx, p, "solver.psi", 0.0, 0, INFINITY, DS_PARAM_DEFAULT, &c->sopt.psi));
  CALL(ds_params_get_double(ctx, p, "solver.rot_scale", 0.0, 0, INFINITY, DS_PARAM_DEFAULT, &c->sopt.rot_scale));
  CALL(ds_params_get_int(ctx, p, "solver.target_its", 5, 1, 100, DS_PARAM_DEFAULT, &c->sopt.target_its));
  CALL(ds_params_get_double(ctx, p, "solver.ds_max", 4.0, 1, INFINITY, DS_PARAM_DEFAULT, &c->sopt.ds_max));
  CALL(ds_params_get_bool(ctx, p, "solver.inertia", 1, DS_PARAM_DEFAULT, &c->sopt.inertia));
  /* locating costs a bisection of Newton solves per inertia change: by default only on arc-length
   * paths (load control cannot pass a limit point anyway) */
  CALL(ds_params_get_bool(ctx, p, "solver.locate", method != DS_PATH_LOAD, DS_PARAM_DEFAULT, &c->sopt.locate));
  CALL(ds_params_get_double(ctx, p, "solver.locate_tol", 1e-6, 0, 1, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN,
                            &c->sopt.locate_tol));
  CALL(ds_params_get_choice(ctx, p, "solver.branch", "off", DS_PARAM_DEFAULT, branches, &branch));
  c->sopt.branch = branch == 0 ? 0 : (branch == 1 ? 1 : -1);
  if (branch && method == DS_PATH_LOAD) {
    rc = DS_PARAMS_ERROR(ctx, p, "solver.branch", DS_ERR_INPUT, "branch switching needs solver.method = crisfield or riks");
    goto fail;
  }
  if (branch && !(c->sopt.inertia && c->sopt.locate)) {
    rc = DS_PARAMS_ERROR(ctx, p, "solver.branch", DS_ERR_INPUT, "branch switching needs solver.inertia and solver.locate on");
    goto fail;
  }
  CALL(ds_params_get_double(ctx, p, "solver.branch_tau", 0.0, 0, INFINITY, DS_PARAM_DEFAULT, &c->sopt.branch_tau));
  {
    const char *sm = NULL;
    CALL(ds_params_get_string(ctx, p, "solver.stop_monitor", "", DS_PARAM_DEFAULT, &sm));
    c->stop_mon = -1;
    if (sm && sm[0]) {
      for (int i = 0; i < c->nmon; i++)
        if (!strcmp(c->mon[i].name, sm))
          c->stop_mon = i;
      if (c->stop_mon < 0) {
        rc = DS_PARAMS_ERROR(ctx, p, "solver.stop_monitor", DS_ERR_INPUT, "no monitor named '%s'", sm);
        goto fail;
      }
      CALL(ds_params_get_double(ctx, p, "solver.stop_value", 0.0, -INFINITY, INFINITY, 0, &c->stop_value));
    }
  }
  /* a count, or on/off (the first) */
  if (ds_params_get_int(ctx, p, "solver.stop_critical", 0, 0, 1000000, DS_PARAM_DEFAULT, &c->stop_critical)) {
    ds_ctx_clear(ctx);
    if (ds_params_get_bool(ctx, p, "solver.stop_critical", 0, DS_PARAM_DEFAULT, &c->stop_critical)) {
      ds_ctx_clear(ctx);
      rc = DS_PARAMS_ERROR(ctx, p, "solver.stop_critical", DS_ERR_INPUT,
                           "not a count of critical points (0, 1, 2, ...) nor on/off");
      goto fail;
    }
  }
  if (c->stop_critical && !(c->sopt.inertia && c->sopt.locate)) {
    rc = DS_PARAMS_ERROR(ctx, p, "solver.stop_critical", DS_ERR_INPUT, "needs solver.inertia and solver.locate on");
    goto fail;
  }
  CALL(ds_params_get_int(ctx, p, "solver.steps", 10, 1, 1000000, DS_PARAM_DEFAULT, &c->sopt.nsteps));
  CALL(ds_params_get_double(ctx, p, "solver.lambda", 1.0, 0, INFINITY, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN,
                            &c->sopt.lambda_end));
  CALL(ds_params_get_double(ctx, p, "solver.rtol", 1e-9, 0, 1, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &c->sopt.rtol));
  CALL(ds_params_get_double(ctx, p, "solver.atol", 1e-13, 0, INFINITY, DS_PARAM_DEFAULT, &c->sopt.atol));
  CALL(ds_params_get_double(ctx, p, "solver.xtol", 1e-9, 0, 1, DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &c->sopt.xtol));
  CALL(ds_params_get_int(ctx, p, "solver.maxit", 25, 1, 1000, DS_PARAM_DEFAULT, &c->sopt.maxit));
  CALL(ds_params_get_int(ctx, p, "solver.max_cuts", 10, 0, 60, DS_PARAM_DEFAULT, &c->sopt.max_cuts));
  CALL(ds_params_get_int(ctx, p, "solver.max_total_cuts", 200, 0, 100000000, DS_PARAM_DEFAULT,
                         &c->sopt.max_total_cuts));
  CALL(ds_params_get_int(ctx, p, "output.every", 1, 0, 1000000, DS_PARAM_DEFAULT, &c->every));
  CALL(ds_params_get_bool(ctx, p, "output.verbose", 0, DS_PARAM_DEFAULT, &c->sopt.verbose));
  CALL(ds_params_get_bool(ctx, p, "output.checkpoint", 1, DS_PARAM_DEFAULT, &c->checkpoint));
  /* dof scale for the increment test: the mesh size */
  {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < c->mesh->nnode; i++)
      for (int j = 0; j < 3; j++) {
        lo[j] = fmin(lo[j], c->mesh->x[i][j]);
        hi[j] = fmax(hi[j], c->mesh->x[i][j]);
      }
    c->sopt.xscale = fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2]));
  }
  rc = ds_model_setup(c->model);
  if (rc == DS_ERR_INPUT) {
    /* a dof-level conflict between conditions on different labels or points (a shared corner node):
     * the model names the condition; name its section's key */
    const char *key = NULL;
    char kb[160];
    int nbc = sections(p, "bc", secs, MAXSEC);
    for (int b = 0; b < nbc && !key; b++) {
      char q[80];
      snprintf(q, sizeof q, "'%s'", secs[b]);
      snprintf(kb, sizeof kb, "bc.%s.type", secs[b]);
      if (strstr(ds_ctx_message(ctx), q))
        key = kb;
    }
    if (key)
      rc = reraise(c, key, rc);
  }
  if (rc)
    goto fail;
  {
    /* the linear solver of the global system (the 3D counterpart keeps the embedded one) */
    static const char *const backends[] = {"embedded", "petsc", NULL};
    int be;
    const char *po = NULL;
    CALL(ds_params_get_choice(ctx, p, "solver.backend", "embedded", DS_PARAM_DEFAULT, backends, &be));
    CALL(ds_params_get_string(ctx, p, "solver.petsc_options", "", DS_PARAM_DEFAULT, &po));
    if (!be && po && po[0]) {
      rc = DS_PARAMS_ERROR(ctx, p, "solver.petsc_options", DS_ERR_INPUT, "needs solver.backend = petsc");
      goto fail;
    }
    rc = ds_sparse_set_backend(ds_model_matrix(c->model), backends[be], po);
    if (rc == DS_ERR_INPUT)
      rc = reraise(c, strstr(ds_ctx_message(ctx), "PETSc option") ? "solver.petsc_options" : "solver.backend", rc);
    if (rc)
      goto fail;
  }
  if (c->solid) {
    CALL(ds_solid_setup(c->solid));
    ds_log(ctx, DS_LOG_INFO, "3D counterpart: %d tetrahedra (%d layers), %d nodes, %d dofs (%d free)",
           ds_solid_nelem(c->solid), layers_of(c), ds_solid_nnode(c->solid), ds_solid_ndof(c->solid),
           ds_solid_nfree(c->solid));
  }
#undef CALL
  *out = c;
  return DS_OK;
fail:
  ds_case_destroy(&c);
  return rc;
}

/* ---- run driver --------------------------------------------------------------------------- */

typedef struct runstate {
  ds_case *c;
  ds_output *out;
  double *mon;
  double t0;
  int level;
  double stop_start;  /* stop monitor at the start of the path */
  double *umode;      /* [nnode][3] critical mode */
  /* output mesh: linear sub-triangles (k != 2) or Triangle_6 (k = 2) */
  ds_output_mesh om;
  int *conn;
  int nsub;          /* output cells per element */
  double *u, *cellbuf;
  char *params;      /* parameter text of the checkpoints */
  /* load stages */
  int stage;         /* current stage (0 without stages) */
  int step_off;      /* converged steps of the earlier stages */
  double stage_end[DS_RESTART_MAXSTAGE]; /* load factor at the end of each stage */
  int stop;          /* the stop condition ended the path */
} runstate;

/* the voltage at load factor lambda of the current stage [V] */
static double run_voltage(const runstate *s, double lambda)
{
  const ds_case *c = s->c;
  if (!c->nstage)
    return lambda * c->Vmax;
  for (int i = 0; i < s->stage; i++)
    if (c->stage_group[i] == STAGE_VOLTAGE)
      return c->Vmax;
  return c->stage_group[s->stage] == STAGE_VOLTAGE ? lambda * c->Vmax : 0.0;
}

static double wall(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int eval_monitors(ds_case *c, double *v)
{
  for (int i = 0; i < c->nmon; i++) {
    monitor *mn = &c->mon[i];
    if (c->solid && mn->type == 0)
      DS_CALL(c->ctx, ds_solid_point_value(c->solid, mn->point, mn->comp, &v[i]));
    else if (c->solid && mn->type == 1)
      DS_CALL(c->ctx, ds_solid_edge_mean(c->solid, mn->label, mn->comp, &v[i]));
    else if (c->solid)
      DS_CALL(c->ctx, ds_solid_edge_max(c->solid, mn->label, mn->comp, &v[i]));
    else if (mn->type == 0)
      DS_CALL(c->ctx, ds_model_point_value(c->model, mn->point, mn->comp, &v[i]));
    else if (mn->type == 1)
      DS_CALL(c->ctx, ds_model_edge_mean(c->model, mn->label, mn->comp, &v[i]));
    else
      DS_CALL(c->ctx, ds_model_edge_max(c->model, mn->label, mn->comp, &v[i]));
    v[i] = mn->offset + mn->scale * v[i];
  }
  return DS_OK;
}

/* node index of lattice point (i, j) (Gmsh node order of a P^k triangle) */
static int lattice_node(int k, int i, int j)
{
  double th[64 * 2];
  int nl = ds_mesh_ref_nodes(k, th);
  for (int a = 0; a < nl; a++)
    if ((int)lround(th[2 * a] * k) == i && (int)lround(th[2 * a + 1] * k) == j)
      return a;
  return -1;
}

static int make_output_mesh(runstate *s)
{
  const ds_mesh *m = s->c->mesh;
  const int k = m->order;
  ds_ctx *ctx = s->c->ctx;
  if (k == 1 || k == 2) {
    s->nsub = 1;
    s->conn = ds_malloc(ctx, (size_t)m->nelem * m->nloc, sizeof(int));
    if (!s->conn)
      return DS_ERR_MEMORY;
    memcpy(s->conn, m->elem, sizeof(int) * m->nelem * m->nloc);
    s->om.npe = m->nloc;
  } else {
    s->nsub = k * k;
    s->conn = ds_malloc(ctx, (size_t)m->nelem * s->nsub * 3, sizeof(int));
    if (!s->conn)
      return DS_ERR_MEMORY;
    int idx[9][9];
    for (int i = 0; i <= k; i++)
      for (int j = 0; i + j <= k; j++)
        idx[i][j] = lattice_node(k, i, j);
    for (int e = 0; e < m->nelem; e++) {
      const int *en = m->elem + (size_t)e * m->nloc;
      int *cc = s->conn + (size_t)e * s->nsub * 3, n = 0;
      for (int i = 0; i < k; i++)
        for (int j = 0; i + j < k; j++) {
          cc[3 * n] = en[idx[i][j]];
          cc[3 * n + 1] = en[idx[i + 1][j]];
          cc[3 * n + 2] = en[idx[i][j + 1]];
          n++;
          if (i + j + 1 < k) {
            cc[3 * n] = en[idx[i + 1][j]];
            cc[3 * n + 1] = en[idx[i + 1][j + 1]];
            cc[3 * n + 2] = en[idx[i][j + 1]];
            n++;
          }
        }
    }
    s->om.npe = 3;
  }
  s->om.nnode = m->nnode;
  s->om.x = &m->x[0][0];
  s->om.nelem = m->nelem * s->nsub;
  s->om.conn = s->conn;
  return DS_OK;
}

static int write_fields(runstate *s, const ds_step_info *info)
{
  ds_case *c = s->c;
  const ds_mesh *m = c->mesh;
  const double *x = ds_model_x(c->model), *Y = ds_model_Y(c->model);
  const int nY = ds_model_nY(c->model), ne = m->nelem, ncell = ne * s->nsub;
  for (int i = 0; i < m->nnode; i++)
    for (int j = 0; j < 3; j++)
      s->u[3 * i + j] = x[3 * i + j];
  /* cell fields at element centroids: thickness stretch lam(0), field at bottom/mid/top, moments */
  double *lam = s->cellbuf, *ebot = lam + ncell, *emid = ebot + ncell, *etop = emid + ncell, *mom = etop + ncell;
  const ds_elem_space *S = ds_model_space(c->model);
  const double cen[2] = {1.0 / 3.0, 1.0 / 3.0};
  for (int e = 0; e < ne; e++) {
    double vals[64];
    ds_elem_eval_locals(S, Y + (size_t)e * nY, cen, vals);
    double l0 = 1, eb = 0, em = 0, et = 0;
    if (c->topt.model == DS_MODEL_SHELL) {
      const int K = c->topt.K;
      double Pm[8], Pp[8], P0[8];
      /* Legendre at eta = -1, 0, 1 */
      for (int i = 0; i < 8; i++) {
        Pm[i] = (i % 2) ? -1 : 1;
        Pp[i] = 1;
      }
      P0[0] = 1; P0[1] = 0; P0[2] = -0.5; P0[3] = 0; P0[4] = 0.375; P0[5] = 0; P0[6] = -0.3125; P0[7] = 0;
      double lb = 0, lt = 0;
      l0 = 0;
      for (int i = 0; i < K; i++) {
        l0 += vals[6 + i] * P0[i];
        lb += vals[6 + i] * Pm[i];
        lt += vals[6 + i] * Pp[i];
      }
      const double V = run_voltage(s, info->lambda);
      double E3b = V / c->t, E3m = V / c->t, E3t = V / c->t;
      if (c->topt.efield == DS_EFIELD_COUPLED)
        for (int j = 1; j <= c->topt.KE; j++) {
          E3b += vals[6 + 2 * K + j - 1] * Pm[j];
          E3m += vals[6 + 2 * K + j - 1] * P0[j];
          E3t += vals[6 + 2 * K + j - 1] * Pp[j];
        }
      if (c->topt.efield != DS_EFIELD_NONE) {
        eb = E3b / lb;
        em = E3m / l0;
        et = E3t / lt;
      }
    }
    /* moments as a physical tensor sigma = sigma^{ab} A_a (x) A_b at the centroid */
    double X[3], A[6];
    ds_mesh_eval(m, e, cen, X, A);
    double sg[3] = {vals[0], vals[1], vals[2]}, T[3][3];
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++)
        T[i][j] = sg[0] * A[i] * A[j] + sg[1] * (A[i] * A[3 + j] + A[3 + i] * A[j]) + sg[2] * A[3 + i] * A[3 + j];
    for (int sc = 0; sc < s->nsub; sc++) {
      int cidx = e * s->nsub + sc;
      lam[cidx] = l0;
      ebot[cidx] = eb;
      emid[cidx] = em;
      etop[cidx] = et;
      double *mm = mom + 6 * (size_t)cidx;
      mm[0] = T[0][0]; mm[1] = T[0][1]; mm[2] = T[0][2]; mm[3] = T[1][1]; mm[4] = T[1][2]; mm[5] = T[2][2];
    }
  }
  ds_output_field f[7] = {
      {"displacement", DS_OUTPUT_NODE, 3, s->u},  {"thickness_stretch", DS_OUTPUT_CELL, 1, lam},
      {"E_bottom", DS_OUTPUT_CELL, 1, ebot},      {"E_mid", DS_OUTPUT_CELL, 1, emid},
      {"E_top", DS_OUTPUT_CELL, 1, etop},         {"moments", DS_OUTPUT_CELL, 6, mom},
      {"critical_mode", DS_OUTPUT_NODE, 3, s->umode},
  };
  int nf = 6;
  if (info->mode) {
    ds_model_free_to_nodes(c->model, info->mode, s->umode);
    nf = 7;
  }
  const double extra[3] = {info->neg_eig, info->critical, s->stage + 1};
  return ds_output_step(s->out, s->step_off + info->step, info->lambda, run_voltage(s, info->lambda), s->mon,
                        info->newton_its, info->wall, extra, nf, f);
}

static int on_step(void *user, ds_model *m, const ds_step_info *info)
{
  (void)m;
  runstate *s = user;
  ds_case *c = s->c;
  DS_CALL(c->ctx, eval_monitors(c, s->mon));
  if (info->at_target)
    s->level++;
  const int arc = c->sopt.method != DS_PATH_LOAD;
  /* the stop condition: the monitor reached stop_value from the side it started on */
  int done = 0;
  if (c->stop_mon >= 0) {
    const double v = s->mon[c->stop_mon];
    if (s->step_off + info->step == 1)
      s->stop_start = v;
    done = (s->stop_start - c->stop_value) * (v - c->stop_value) <= 0;
  }
  const int crit_done = c->stop_critical && (info->critical == DS_CRIT_LIMIT || info->critical == DS_CRIT_BIFURCATION) &&
                        info->ncritical >= c->stop_critical;
  done = done || crit_done;
  const int nsteps = c->nstage ? c->stage_steps[s->stage] : c->sopt.nsteps;
  const double lend = c->nstage ? 1.0 : c->sopt.lambda_end;
  const int last = done || (info->at_target && fabs(info->lambda - lend) <= 1e-12 * fabs(lend) &&
                            (arc || s->level == nsteps));
  /* sub-steps between target levels (after a cut) are saved too: a run that then gives up keeps its
   * last converged state in solution.h5 */
  int save = (info->at_target && c->every > 0 && s->level % c->every == 0) || last || info->critical ||
             !info->at_target;
  int rc;
  if (save)
    rc = write_fields(s, info);
  else {
    /* history row only */
    const double extra[3] = {info->neg_eig, info->critical, s->stage + 1};
    rc = ds_output_step(s->out, s->step_off + info->step, info->lambda, run_voltage(s, info->lambda), s->mon,
                        info->newton_its, info->wall, extra, 0, NULL);
  }
  if (rc)
    return rc;
  s->stop = done;
  if (crit_done)
    ds_log(c->ctx, DS_LOG_WARN, "stop at critical point %d (solver.stop_critical), lambda = %.9g", info->ncritical,
           info->lambda);
  else if (done)
    ds_log(c->ctx, DS_LOG_WARN, "stop condition reached: %s = %.9g (stop_value %.9g) at lambda = %.9g",
           c->mon[c->stop_mon].name, s->mon[c->stop_mon], c->stop_value, info->lambda);
  return done ? DS_PATH_DONE : DS_OK;
}

/* ---- run driver of the 3D counterpart (model.solid = 3d) --------------------------------- */

typedef struct solidrun {
  ds_case *c;
  ds_output *out;
  double *mon, *u, *p, *phi;
  int level;
} solidrun;

static int on_solid_step(void *user, ds_solid *S, const ds_solid_step *info)
{
  solidrun *r = user;
  ds_case *c = r->c;
  DS_CALL(c->ctx, eval_monitors(c, r->mon));
  if (info->at_target)
    r->level++;
  const int last = info->at_target && r->level == c->sopt.nsteps;
  const int save = (info->at_target && c->every > 0 && r->level % c->every == 0) || last || !info->at_target;
  const double extra[2] = {NAN, 0.0}; /* the 3D path computes no inertia */
  if (!save)
    return ds_output_step(r->out, info->step, info->lambda, info->lambda * c->Vmax, r->mon, info->newton_its,
                          info->wall, extra, 0, NULL);
  ds_solid_nodal_fields(S, r->u, r->p, r->phi);
  ds_output_field f[3] = {{"displacement", DS_OUTPUT_NODE, 3, r->u},
                          {"pressure", DS_OUTPUT_NODE, 1, r->p},
                          {"potential", DS_OUTPUT_NODE, 1, r->phi}};
  return ds_output_step(r->out, info->step, info->lambda, info->lambda * c->Vmax, r->mon, info->newton_its,
                        info->wall, extra, c->topt.efield == DS_EFIELD_COUPLED ? 3 : 2, f);
}

static int solid_run(ds_ctx *ctx, ds_case *c, const char *outdir)
{
  ds_solid *S = c->solid;
  solidrun r;
  memset(&r, 0, sizeof r);
  r.c = c;
  const int nn = ds_solid_nnode(S);
  ds_output_mesh om = {nn, ds_solid_x(S), ds_solid_nelem(S), 10, ds_solid_conn(S)};
  const char *names[MAXMON];
  for (int i = 0; i < c->nmon; i++)
    names[i] = c->mon[i].name;
  r.mon = ds_calloc(ctx, (size_t)(c->nmon + 1), sizeof(double));
  r.u = ds_calloc(ctx, (size_t)nn * 3, sizeof(double));
  r.p = ds_calloc(ctx, (size_t)nn, sizeof(double));
  r.phi = ds_calloc(ctx, (size_t)nn, sizeof(double));
  int rc = DS_OK;
  DS_CHECK_ALLOC_GOTO(ctx, rc, done, r.mon && r.u && r.p && r.phi ? r.u : NULL);
  static const char *const extra_names[2] = {"neg_eig", "critical"};
  rc = ds_output_create(ctx, outdir, &om, names, c->nmon, extra_names, 2, &r.out);
  if (rc == DS_ERR_IO)
    rc = DS_ERR_INPUT;
  if (rc)
    goto done;
  ds_log(ctx, DS_LOG_WARN, "3D counterpart of %s: %d tetrahedra (P2/P1%s, %d layers), %d nodes, %d dofs (%d free)",
         c->mesh->source, ds_solid_nelem(S), c->topt.efield == DS_EFIELD_COUPLED ? "/P2 potential" : "", c->layers, nn,
         ds_solid_ndof(S), ds_solid_nfree(S));
  ds_solid_solver so = {c->sopt.nsteps, c->sopt.lambda_end, c->sopt.maxit, c->sopt.max_cuts, c->sopt.xtol,
                        c->sopt.xscale, c->sopt.verbose};
  ds_solid_stats st;
  rc = ds_solid_solve_path(S, &so, on_solid_step, &r, &st);
  ds_log(ctx, DS_LOG_WARN,
         "summary (3d): %s at lambda = %.6g after %d steps (%d cuts), %d Newton iterations (UMFPACK LU), "
         "assembly %.3f s, factor %.3f s, solve %.3f s, total %.3f s",
         rc == 0 ? "completed" : "stopped", ds_solid_lambda(S), st.steps, st.cuts, st.newton_total, st.wall_assemble,
         st.wall_factor, st.wall_solve, st.wall_total);
done:;
  int crc = ds_output_close(&r.out);
  if (!rc)
    rc = crc;
  ds_free(ctx, r.mon);
  ds_free(ctx, r.u);
  ds_free(ctx, r.p);
  ds_free(ctx, r.phi);
  return rc;
}

/* The path options of load stage i (the case's without stages): stage i ramps its group from 0 to 1 in
 * stage_steps[i] levels; the pre-stretch stage is one load-control step with nothing to locate. */
static ds_solver_opts stage_opts(const ds_case *c, int i)
{
  ds_solver_opts o = c->sopt;
  if (!c->nstage)
    return o;
  o.nsteps = c->stage_steps[i];
  o.lambda_end = 1.0;
  if (c->stage_group[i] == STAGE_PRESTRETCH) {
    o.method = DS_PATH_LOAD;
    o.locate = 0;
  }
  return o;
}

/* Checkpoint after a converged step (ds_checkpoint_fn): the path state, the committed model state and
 * the driver's own state, as restart.bin in the output directory. */
static int on_checkpoint(void *user, ds_model *m, const ds_path_state *ps)
{
  runstate *s = user;
  ds_case *c = s->c;
  if (!c->checkpoint)
    return DS_OK;
  ds_restart r = {.ps = *ps, .level = s->level, .stop_start = s->stop_start, .stage = s->stage,
                  .step_off = s->step_off, .ndof = ds_model_ndof(m), .nelem = ds_model_nelem(m), .nY = ds_model_nY(m),
                  .lambda = ds_model_lambda(m), .x = ds_model_x(m), .Y = ds_model_Y(m), .params = s->params};
  memcpy(r.stage_end, s->stage_end, sizeof r.stage_end);
  void *buf;
  size_t n;
  DS_CALL(c->ctx, ds_restart_pack(c->ctx, &r, &buf, &n));
  int rc = ds_output_checkpoint(s->out, buf, n);
  ds_free(c->ctx, buf);
  return rc;
}

/* Restart: read the checkpoint of outdir and put the model, the driver and *ps in its state. Sets *have
 * to 0 when there is none (the run starts from the beginning) and *done when the run had completed. */
static int load_checkpoint(runstate *s, const char *outdir, ds_restart *r, int *have)
{
  ds_case *c = s->c;
  ds_ctx *ctx = c->ctx;
  *have = 0;
  void *buf;
  size_t n;
  DS_CALL(ctx, ds_output_read_checkpoint(ctx, outdir, &buf, &n));
  if (!buf)
    return DS_OK;
  size_t wl = strlen(outdir) + 16;
  char *where = ds_malloc(ctx, wl, 1);
  int rc = where ? DS_OK : ds_ctx_trace(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__);
  if (where)
    snprintf(where, wl, "%s/restart.bin", outdir);
  if (rc == DS_OK)
    rc = ds_restart_unpack(ctx, where, buf, n, r);
  ds_free(ctx, buf);
  if (rc == DS_OK)
    rc = ds_restart_params_check(ctx, where, r->params, s->params);
  ds_model *m = c->model;
  if (rc == DS_OK && r->stage >= (c->nstage ? c->nstage : 1))
    rc = DS_ERROR(ctx, DS_ERR_INPUT, "%s: checkpoint in load stage %d of a case with %d", where, r->stage + 1,
                  c->nstage ? c->nstage : 1);
  const int method = rc == DS_OK ? stage_opts(c, r->stage).method : c->sopt.method;
  if (rc == DS_OK && (r->ndof != ds_model_ndof(m) || r->nelem != ds_model_nelem(m) || r->nY != ds_model_nY(m) ||
                      r->ps.nfree != ds_model_nfree(m) || r->ps.method != method))
    rc = DS_ERROR(ctx, DS_ERR_INPUT,
                  "%s: checkpoint of a model with %d dofs (%d free), %d elements, %d locals each; this case has %d "
                  "(%d), %d, %d", where, r->ndof, r->ps.nfree, r->nelem, r->nY, ds_model_ndof(m), ds_model_nfree(m),
                  ds_model_nelem(m), ds_model_nY(m));
  /* with stages, run_stages rebuilds the stage's loads before it sets the state */
  if (rc == DS_OK && !r->ps.done && !c->nstage)
    rc = ds_model_set_state(m, r->x, r->Y, r->lambda);
  if (rc == DS_OK) {
    s->level = r->level;
    s->stop_start = r->stop_start;
    s->stage = r->stage;
    s->step_off = r->step_off;
    memcpy(s->stage_end, r->stage_end, sizeof s->stage_end);
    *have = 1;
  }
  ds_free(ctx, where);
  return rc;
}

/* Stage i's loads: hold what the earlier stages applied at the load factor the model has now (the
 * end of stage i - 1), then add the loads of stage i's group. */
static int start_stage(ds_case *c, int i)
{
  ds_ctx *ctx = c->ctx;
  const int g = c->stage_group[i];
  DS_CALL(ctx, ds_model_hold_loads(c->model));
  for (int l = 0; l < c->npend; l++)
    if (c->pend_group[l] == g)
      DS_CALL(ctx, ds_model_add_load(c->model, &c->pend[l]));
  if (g == STAGE_VOLTAGE)
    for (int l = 0; l < c->nvpend; l++)
      DS_CALL(ctx, ds_model_set_voltage(c->model, c->vpend_reg[l], c->vpend_V[l]));
  return DS_OK;
}

/* The load stages one after another: stage i ramps its group with lambda 0 -> 1 in stage_steps[i]
 * levels (the prestretch stage: one load-control step with nothing ramped), then holds it
 * (ds_model_hold_loads) and adds the next group's loads. st sums the stages (its critical point is
 * the first one of any stage). resume (restart; may be NULL): the checkpoint, whose stage's loads are
 * rebuilt from the stage ends it recorded before its state is set. */
static int run_stages(runstate *s, ds_solve_stats *st, const ds_restart *resume)
{
  ds_case *c = s->c;
  ds_ctx *ctx = c->ctx;
  memset(st, 0, sizeof *st);
  st->lambda_critical = NAN;
  int rc = DS_OK, i0 = 0;
  const ds_path_state *ps = NULL;
  if (resume) {
    i0 = resume->stage;
    for (int j = 1; j <= i0; j++) {
      ds_model_set_lambda(c->model, resume->stage_end[j - 1]);
      DS_CALL(ctx, start_stage(c, j));
    }
    DS_CALL(ctx, ds_model_set_state(c->model, resume->x, resume->Y, resume->lambda));
    if (resume->ps.done) {
      /* that stage had completed: the next one starts from its end */
      s->step_off += resume->ps.step;
      s->stage_end[i0++] = resume->lambda;
    } else
      ps = &resume->ps;
  }
  for (int i = i0; i < c->nstage && !rc && !s->stop; i++) {
    const int g = c->stage_group[i];
    if (i > 0 && !ps)
      DS_CALL(ctx, start_stage(c, i));
    const ds_solver_opts o = stage_opts(c, i);
    s->stage = i;
    if (!ps)
      s->level = 0;
    ds_log(ctx, DS_LOG_INFO, "stage %d: %s", i + 1, STAGE_NAMES[g]);
    ds_solve_stats si;
    rc = ds_solve_path_resume(ctx, c->model, &o, on_step, on_checkpoint, s, ps, &si);
    s->step_off += ps ? si.steps + ps->step : si.steps;
    ps = NULL;
    s->stage_end[i] = ds_model_lambda(c->model);
    st->steps += si.steps;
    st->cuts += si.cuts;
    st->newton_total += si.newton_total;
    st->factorizations += si.factorizations;
    st->lu_fallbacks += si.lu_fallbacks;
    if (si.ncritical && !st->ncritical) {
      st->lambda_critical = si.lambda_critical;
      st->critical_kind = si.critical_kind;
    }
    st->ncritical += si.ncritical;
    st->wall_assemble += si.wall_assemble;
    st->wall_factor += si.wall_factor;
    st->wall_solve += si.wall_solve;
    st->wall_stability += si.wall_stability;
    st->wall_total += si.wall_total;
    st->lambda_reached = si.lambda_reached;
  }
  return rc;
}

int ds_case_run(ds_ctx *ctx, ds_case *c, const char *outdir, int restart)
{
  if (c->solid && restart)
    return DS_ERROR(ctx, DS_ERR_INPUT, "--restart: not available for the 3D counterpart (model.solid = 3d); run it again");
  if (c->solid)
    return solid_run(ctx, c, outdir);
  runstate s;
  memset(&s, 0, sizeof s);
  s.c = c;
  ds_restart r;
  memset(&r, 0, sizeof r);
  int have = 0;
  int rc = make_output_mesh(&s);
  if (rc)
    return rc;
  const char *names[MAXMON];
  for (int i = 0; i < c->nmon; i++)
    names[i] = c->mon[i].name;
  s.mon = ds_calloc(ctx, (size_t)(c->nmon + 1), sizeof(double));
  s.u = ds_calloc(ctx, (size_t)c->mesh->nnode * 3, sizeof(double));
  s.cellbuf = ds_calloc(ctx, (size_t)s.om.nelem * 10, sizeof(double));
  s.umode = ds_calloc(ctx, (size_t)c->mesh->nnode * 3, sizeof(double));
  if (!s.mon || !s.u || !s.cellbuf || !s.umode) {
    rc = DS_ERR_MEMORY;
    goto done;
  }
  if ((rc = ds_restart_params_text(ctx, c->p, &s.params)))
    goto done;
  if (restart) {
    struct stat sb;
    if (stat(outdir, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
      rc = DS_ERROR(ctx, DS_ERR_INPUT, "--restart %s: no such directory (the output directory of the run to continue)",
                    outdir);
      goto done;
    }
    if ((rc = load_checkpoint(&s, outdir, &r, &have)))
      goto done;
    if (!have)
      ds_log(ctx, DS_LOG_WARN, "restart: no checkpoint in '%s': the run starts from the beginning", outdir);
    else if (r.ps.done && (!c->nstage || r.stage == c->nstage - 1)) {
      ds_log(ctx, DS_LOG_WARN, "restart: the run in '%s' completed at step %d (lambda = %.9g): nothing to do",
             outdir, r.step_off + r.ps.step, r.lambda);
      goto done;
    }
  }
  static const char *const extra_names[3] = {"neg_eig", "critical", "stage"};
  const int nextra = c->nstage ? 3 : 2;
  if (have)
    rc = ds_output_open_append(ctx, outdir, &s.om, names, c->nmon, extra_names, nextra, s.step_off + r.ps.step,
                               &s.out);
  else
    rc = ds_output_create(ctx, outdir, &s.om, names, c->nmon, extra_names, nextra, &s.out);
  if (rc == DS_ERR_IO)
    rc = DS_ERR_INPUT; /* the output folder is the user's input (--out): unwritable is bad input */
  if (rc)
    goto done;
  if (have)
    ds_log(ctx, DS_LOG_WARN, "restart: continuing the run in '%s' after step %d (lambda = %.9g%s)", outdir,
           r.step_off + r.ps.step, r.lambda, r.ps.done ? ", at the end of its load stage" : "");
  ds_log(ctx, DS_LOG_INFO, "mesh %s: %d elements of order %d, %d nodes; %d global dofs (%d free), %d local per element",
         c->mesh->source, c->mesh->nelem, c->mesh->order, c->mesh->nnode, ds_model_ndof(c->model),
         ds_model_nfree(c->model), ds_model_nY(c->model));
  ds_solve_stats st;
  double t0 = wall();
  if (!c->nstage)
    rc = ds_solve_path_resume(ctx, c->model, &c->sopt, on_step, on_checkpoint, &s, have ? &r.ps : NULL, &st);
  else
    rc = run_stages(&s, &st, have ? &r : NULL);
  ds_log(ctx, DS_LOG_WARN,
         "summary: %s at lambda = %.6g after %d steps (%d cuts), %d Newton iterations, %d factorisations (%d LU), "
         "assembly %.3f s, factor %.3f s, solve %.3f s, stability %.3f s, total %.3f s",
         rc == 0 ? "completed" : "stopped", st.lambda_reached, st.steps, st.cuts, st.newton_total, st.factorizations,
         st.lu_fallbacks, st.wall_assemble, st.wall_factor, st.wall_solve, st.wall_stability, wall() - t0);
  if (st.ncritical)
    ds_log(ctx, DS_LOG_WARN, "critical points: %d; first: %s at lambda = %.9g (V = %.9g)", st.ncritical,
           st.critical_kind == DS_CRIT_LIMIT ? "limit point" : "bifurcation", st.lambda_critical,
           st.lambda_critical * c->Vmax);
done:;
  int crc = ds_output_close(&s.out);
  if (!rc)
    rc = crc;
  ds_restart_free(ctx, &r);
  ds_free(ctx, s.params);
  ds_free(ctx, s.mon);
  ds_free(ctx, s.u);
  ds_free(ctx, s.cellbuf);
  ds_free(ctx, s.umode);
  ds_free(ctx, s.conn);
  return rc;
}
