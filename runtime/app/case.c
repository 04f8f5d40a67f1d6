/* runtime/app/case.c: scene files -> mesh + model + boundary conditions + loads + solver options (the
 * scene parser of `deshell run`; the keys are in keys.c, monitors in monitors.c, the driver in run.c).
 *
 * Every key is declared once in the key table (type and one line of help); unknown keys are rejected with
 * the closest valid one, values are validated by the typed getters (errors name file, line, key).
 * The kernel variant is the leanest that covers the scene, each choice exact (same equations, so
 * results agree with the general variant to round-off, tests/t701): flat meshes select the b = 0
 * kernels; scenes without voltage the field-free ones (also when model.efield names a field: with
 * no voltage the field and the e_j vanish); on flat meshes the uncoupled fields are the constant
 * field V/t (mu = 1, H = 0); a pre-stretch 1, 1 is none. model.general switches any of these off
 * (for checks and benchmarks). K = 1 and the constant field need no switch: their unknown layout
 * already carries only lam_0, p_0 and no e_j. The run prints the kernel it uses.
 */
#include "app/case_impl.h"
#include "kernels/kernels.h"
#include "shell/problem_shell.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


const char *const ds_case_stage_names[] = {"prestretch", "gravity", "forces", "voltage", NULL};

struct ds_model *ds_case_model(ds_case *c) { return c->model; }
const struct ds_problem *ds_case_problem(const ds_case *c) { return &c->prob; }
const struct ds_solver_opts *ds_case_solver_opts(const ds_case *c) { return &c->sopt; }
const struct ds_mesh *ds_case_mesh(const ds_case *c) { return c->mesh; }

void ds_case_destroy(ds_case **cp)
{
  if (!cp || !*cp)
    return;
  ds_case *c = *cp;
  ds_problem_destroy(&c->prob);
  ds_model_destroy(&c->model);
  ds_solid_destroy(&c->solid);
  ds_mesh_destroy(&c->mesh);
  ds_params_destroy(&c->p);
  ds_free(c->ctx, c->tfn.t);
  ds_free(c->ctx, c->tfn.v);
  ds_free(c->ctx, c->path);
  ds_free(c->ctx, c);
  *cp = NULL;
}

/* distinct NAMEs of sections "prefix.NAME" in insertion order */
int ds_case_sections(const ds_params *p, const char *prefix, char names[][64], int nmax)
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

int ds_case_need_label(ds_case *c, const char *key, int dim, const ds_mesh_label **out)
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

int ds_case_get3(ds_case *c, const char *key, double *v)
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
int ds_case_reraise(ds_case *c, const char *name, int rc)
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
int ds_case_check_point(ds_case *c, const char *key, const double x[3])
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
    ds_mesh_gmsh_limits lim;
    ds_mesh_gmsh_limits_default(&lim);
    DS_CALL(ctx, ds_params_get_bool(ctx, p, "mesh.trust_geo", 0, DS_PARAM_DEFAULT, &lim.trust_geo));
    DS_CALL(ctx, ds_params_get_double(ctx, p, "mesh.time_limit", lim.time_s, 0, 1e7,
                                      DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &lim.time_s));
    DS_CALL(ctx, ds_params_get_double(ctx, p, "mesh.memory_limit", lim.memory_mb, 0, 1e9, DS_PARAM_DEFAULT,
                                      &lim.memory_mb));
    DS_CALL(ctx, ds_params_get_double(ctx, p, "mesh.file_limit", lim.file_mb, 0, 1e9,
                                      DS_PARAM_DEFAULT | DS_PARAM_LO_OPEN, &lim.file_mb));
    int rc = ds_mesh_read_gmsh_ex(ctx, full, k, optbuf, &lim, &c->mesh);
    if (rc) /* the reader's message names the mesh file and entity; name the key that caused it */
      return ds_case_reraise(c, strstr(ds_ctx_message(ctx), ": mesh option ") ? "mesh.options" : "mesh.file", rc);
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
  else if (nvreg > 0 && ds_case_sections(p, "voltage", fs, MAXSEC) > 0)
    snprintf(key, sizeof key, "voltage.%s.V", fs[0]);
  else if (ds_case_sections(p, "force", fs, MAXSEC) > 0)
    snprintf(key, sizeof key, "force.%s.type", fs[0]);
  if (key[0])
    return DS_PARAMS_ERROR(ctx, p, key, DS_ERR_INPUT,
                           "model.solid = 3d: this part of the scene has no 3D counterpart yet (supported: a "
                           "generated law, load.V on the whole body, bc.*, monitor.*, the path methods and stages)");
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
    return ds_case_reraise(c, m->order != 2 ? "model.order" : efield == DS_EFIELD_UNCOUPLED_LINEAR ? "model.efield" : "model.solid", rc);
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
    for (int i = 0; ds_case_stage_names[i]; i++)
      if (!strcmp(tok, ds_case_stage_names[i]))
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
      return DS_PARAMS_ERROR(ctx, p, "load.stages", DS_ERR_INPUT, "no stage for the scene's %s", ds_case_stage_names[g]);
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
    int NK, nk;
    const ds_keyspec *keys = ds_case_keys(&NK);
    ds_keyspec *table = ds_malloc(ctx, (size_t)NK + 64, sizeof *table);
    char names[64][80];
    if (!table) {
      rc = DS_ERR_MEMORY;
      goto fail;
    }
    int n = NK;
    memcpy(table, keys, sizeof *table * (size_t)NK);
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
    rc = ds_params_check_known(ctx, c->p, table, n);
    ds_free(ctx, table);
    if (rc)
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
  int nvreg = ds_case_sections(p, "voltage", vsec, MAXSEC);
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
      CALL(ds_case_get3(c, "material.prestretch_dir", d));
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
      CALL(ds_case_get3(c, "material.prestretch_dir", d));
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
  CALL(ds_case_load_visco(c));
  ds_model_opts mo = {k, membrane, edgem, qdeg, &c->topt, c->has_pre ? &c->pre : NULL, nthreads,
                      c->visco.nbranch ? &c->visco : NULL};
  rc = ds_model_create(ctx, c->mesh, &mo, &c->model);
  if (rc == DS_ERR_INPUT) {
    /* no kernel for this combination, or a model option it does not support: name the key that selects it */
    char vkey[96];
    if (c->visco.nbranch) {
      char vs[MAXSEC][64];
      ds_case_sections(p, "viscous", vs, MAXSEC);
      snprintf(vkey, sizeof vkey, "viscous.%s.law", vs[0]);
    }
    const char *key = c->visco.nbranch && (shell == 1 || koiter) ? vkey
                      : shell == 1 && efield == DS_EFIELD_COUPLED ? "model.efield"
                      : c->has_pre                              ? "material.prestretch"
                      : kin                                     ? "model.kinematics"
                      : ds_params_has(p, "model.nxi")           ? "model.nxi"
                                                                : "model.shell";
    rc = ds_case_reraise(c, key, rc);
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
    if (solid && c->visco.nbranch)
      CALL(ds_solid_set_visco(c->solid, &c->visco));
  }
  /* ---- boundary conditions ---- */
  char secs[MAXSEC][64];
  ds_bc bcs[MAXSEC];
  int nb = ds_case_sections(p, "bc", secs, MAXSEC);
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
      CALL(ds_case_get3(c, key, bc.point));
      CALL(ds_case_check_point(c, key, bc.point));
    } else {
      snprintf(key, sizeof key, "bc.%s.label", secs[b]);
      CALL(ds_case_need_label(c, key, DS_MESH_EDGES, &bc.label));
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
      rc = ds_case_reraise(c, key, rc);
      goto fail;
    }
  }
  /* ---- loads ---- */
  nb = ds_case_sections(p, "force", secs, MAXSEC);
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
      CALL(ds_case_get3(c, key, ld.vec));
    }
    if (ld.type == DS_LOAD_POINT) {
      snprintf(key, sizeof key, "force.%s.point", secs[b]);
      CALL(ds_case_get3(c, key, ld.point));
      CALL(ds_case_check_point(c, key, ld.point));
    } else if (ld.type != DS_LOAD_SURFACE) {
      snprintf(key, sizeof key, "force.%s.label", secs[b]);
      CALL(ds_case_need_label(c, key, DS_MESH_EDGES, &ld.label));
    }
    CALL(add_load(c, STAGE_FORCES, &ld));
  }
  if (ds_params_has(p, "load.gravity")) {
    double g[3], rho;
    CALL(ds_case_get3(c, "load.gravity", g));
    CALL(ds_params_get_double(ctx, p, "material.density", 0, 0, INFINITY, DS_PARAM_LO_OPEN, &rho));
    double mass = rho * c->t / (c->has_pre ? c->pre.lp1 * c->pre.lp2 : 1.0);
    ds_load ld = {DS_LOAD_SURFACE, NULL, {0, 0, 0}, {mass * g[0], mass * g[1], mass * g[2]}, 0};
    CALL(add_load(c, STAGE_GRAVITY, &ld));
  }
  CALL(add_voltage(c, NULL, c->Vmax));
  if (c->solid && (!c->nstage || c->stage_group[0] == STAGE_VOLTAGE))
    ds_solid_set_voltage(c->solid, c->Vmax); /* a later voltage stage sets it when it starts */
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
    CALL(ds_case_need_label(c, key, DS_MESH_ELEMENTS, &reg));
    snprintf(key, sizeof key, "voltage.%s.V", vsec[b]);
    CALL(ds_params_get_double(ctx, p, key, 0, -INFINITY, INFINITY, 0, &V));
    CALL(add_voltage(c, reg, V));
  }
  /* ---- monitors ---- */
  CALL(ds_case_load_monitors(c));
  /* ---- solver and output ---- */
  ds_solver_opts_default(&c->sopt);
  static const char *const methods[] = {"load", "crisfield", "riks", "transient", NULL};
  static const char *const branches[] = {"off", "plus", "minus", NULL};
  int method, branch;
  CALL(ds_params_get_choice(ctx, p, "solver.method", "load", DS_PARAM_DEFAULT, methods, &method));
  c->transient = method == 3; /* time integration (app/timecase.c); its static parts use load control */
  c->sopt.method = c->transient ? DS_PATH_LOAD : method; /* the choice order is enum ds_path_method */
  if (c->transient)
    method = DS_PATH_LOAD;
  CALL(ds_params_get_int(ctx, p, "solver.max_steps", 500, 1, 1000000, DS_PARAM_DEFAULT, &c->sopt.max_steps));
  CALL(ds_params_get_double(ctx, p, "solver.psi", 0.0, 0, INFINITY, DS_PARAM_DEFAULT, &c->sopt.psi));
  CALL(ds_params_get_double(ctx, p, "solver.rot_scale", 0.0, 0, INFINITY, DS_PARAM_DEFAULT, &c->sopt.rot_scale));
  CALL(ds_params_get_int(ctx, p, "solver.target_its", 5, 1, 100, DS_PARAM_DEFAULT, &c->sopt.target_its));
  CALL(ds_params_get_double(ctx, p, "solver.ds_max", 4.0, 1, INFINITY, DS_PARAM_DEFAULT, &c->sopt.ds_max));
  CALL(ds_params_get_bool(ctx, p, "solver.inertia", !c->solid, DS_PARAM_DEFAULT, &c->sopt.inertia));
  if (c->solid && c->sopt.inertia) {
    /* the saddle-point tangent's inertia needs a pivoted LDLᵀ; CHOLMOD's is not pivoted */
    rc = DS_PARAMS_ERROR(ctx, p, "solver.inertia", DS_ERR_INPUT, "model.solid = 3d: the inertia of the 3D "
                         "counterpart's saddle-point tangent needs a pivoted LDLT factorisation, which this build's "
                         "linear solver does not have (turn solver.inertia off)");
    goto fail;
  }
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
  CALL(ds_case_load_time(c));
  rc = ds_model_setup(c->model);
  if (rc == DS_ERR_INPUT) {
    /* a dof-level conflict between conditions on different labels or points (a shared corner node):
     * the model names the condition; name its section's key */
    const char *key = NULL;
    char kb[160];
    int nbc = ds_case_sections(p, "bc", secs, MAXSEC);
    for (int b = 0; b < nbc && !key; b++) {
      char q[80];
      snprintf(q, sizeof q, "'%s'", secs[b]);
      snprintf(kb, sizeof kb, "bc.%s.type", secs[b]);
      if (strstr(ds_ctx_message(ctx), q))
        key = kb;
    }
    if (key)
      rc = ds_case_reraise(c, key, rc);
  }
  if (rc)
    goto fail;
  if (c->solid) {
    CALL(ds_solid_setup(c->solid));
    ds_log(ctx, DS_LOG_WARN, "3D counterpart of %s: %d tetrahedra (P2/P1%s, %d layers), %d nodes, %d dofs (%d free)",
           c->mesh->source, ds_solid_nelem(c->solid), efield == DS_EFIELD_COUPLED ? "/P2 potential" : "", layers_of(c),
           ds_solid_nnode(c->solid), ds_solid_ndof(c->solid), ds_solid_nfree(c->solid));
    CALL(ds_problem_solid(ctx, c->solid, &c->prob));
  } else {
    CALL(ds_problem_shell(ctx, c->model, &c->prob));
  }
#undef CALL
  *out = c;
  return DS_OK;
fail:
  ds_case_destroy(&c);
  return rc;
}
