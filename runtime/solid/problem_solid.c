/* runtime/solid/problem_solid.c: the 3D counterpart (solid/solid.h) as a ds_problem (solve/problem.h):
 * the monolithic Taylor-Hood system (displacement, potential, pressure), a saddle point factored by LU;
 * its output fields (displacement, pressure, potential on the quadratic tetrahedra).
 */
#include "solid/solid.h"
#include "io/output.h"

typedef struct solid_problem {
  ds_ctx *ctx;
  ds_solid *s;          /* borrowed */
  int coupled;          /* the potential is an unknown (output field) */
  double *u, *p, *phi;  /* [nnode][3], [nnode], [nnode] output buffers */
} solid_problem;

#define S(d) (((const solid_problem *)(d))->s)

static int nfree_solid(const void *d) { return ds_solid_nfree(S(d)); }
static void free_kinds_solid(const void *d, int *kind, double *scale) { ds_solid_free_kinds(S(d), kind, scale); }
static int assemble_solid(void *d, double *r, double *rl, int wantK) { return ds_solid_assemble(S(d), r, rl, wantK); }
static ds_sparse *matrix_solid(void *d) { return ds_solid_matrix(S(d)); }
static double lambda_solid(const void *d) { return ds_solid_lambda(S(d)); }
static void set_lambda_solid(void *d, double lambda) { ds_solid_set_lambda(S(d), lambda); }
static void update_solid(void *d, const double *dx, double dlam) { ds_solid_update(S(d), dx, dlam); }
static int commit_solid(void *d)
{
  return ds_solid_commit(S(d));
}
static void restore_solid(void *d) { ds_solid_restore(S(d)); }
static double xmax_solid(const void *d) { return ds_solid_xmax(S(d)); }
static int stable_negatives_solid(const void *d) { return ds_solid_stable_negatives(S(d)); }
static const ds_mesh *mesh_solid(const void *d) { return ds_solid_shell_mesh(S(d)); }
static const double *midsurface_u_solid(const void *d) { return ds_solid_midsurface_u(S(d)); }
static double thickness_stretch_solid(void *d, int a) { return ds_solid_normal_stretch(S(d), a); }

static int output_mesh_solid(void *d, ds_output_mesh *om)
{
  const ds_solid *s = S(d);
  *om = (ds_output_mesh){ds_solid_nnode(s), ds_solid_x(s), ds_solid_nelem(s), 10, ds_solid_conn(s), "m"};
  return DS_OK;
}

static int fields_solid(void *d, double V, const double *mode, ds_output_field *f, int *nf)
{
  (void)V;
  (void)mode;
  solid_problem *sp = d;
  ds_solid_nodal_fields(sp->s, sp->u, sp->p, sp->phi);
  f[0] = (ds_output_field){"displacement", DS_OUTPUT_NODE, 3, sp->u, "m"};
  f[1] = (ds_output_field){"pressure", DS_OUTPUT_NODE, 1, sp->p, "Pa"};
  f[2] = (ds_output_field){"potential", DS_OUTPUT_NODE, 1, sp->phi, "V"};
  *nf = sp->coupled ? 3 : 2;
  return DS_OK;
}

static void state_solid(const void *d, int *ndof, const double **x, int *nelem, int *nY, const double **Y)
{
  const ds_solid *s = S(d);
  *ndof = ds_solid_ndof(s);
  *x = ds_solid_state(s);
  *nelem = ds_solid_nelem(s);
  *nY = 0;
  *Y = NULL;
}

static int set_state_solid(void *d, const double *x, const double *Y, double lambda)
{
  (void)Y;
  return ds_solid_set_state(S(d), x, lambda);
}

static int hold_loads_solid(void *d)
{
  ds_solid_hold_loads(S(d));
  return DS_OK;
}

static int add_load_solid(void *d, const ds_load *ld)
{
  (void)ld;
  return ds_error(((solid_problem *)d)->ctx, DS_ERR_INPUT, __FILE__, __LINE__, __func__,
                  "the 3D counterpart has no forces or gravity (only voltage and supports)");
}

static int set_voltage_solid(void *d, const ds_mesh_label *region, double V)
{
  if (region)
    return ds_error(((solid_problem *)d)->ctx, DS_ERR_INPUT, __FILE__, __LINE__, __func__,
                    "the 3D counterpart has one voltage between its electrode faces, not per region ('%s')",
                    region->name);
  ds_solid_set_voltage(S(d), V);
  return DS_OK;
}

static void destroy_solid(void *d)
{
  solid_problem *sp = d;
  ds_free(sp->ctx, sp->u);
  ds_free(sp->ctx, sp->p);
  ds_free(sp->ctx, sp->phi);
  ds_free(sp->ctx, sp);
}

static int set_time_step_solid(void *d, double dt) { return ds_solid_set_time_step(S(d), dt); }
static int internal_state_solid(void *d, size_t *n, const double **z)
{
  const ds_solid *s = S(d);
  *n = ds_solid_nhist(s);
  *z = ds_solid_hist(s);
  return DS_OK;
}
static int set_internal_state_solid(void *d, const double *z, size_t n) { return ds_solid_set_hist(S(d), z, n); }

static const ds_problem_ops OPS_SOLID = {
    .name = "solid",
    .nfree = nfree_solid,
    .free_kinds = free_kinds_solid,
    .assemble = assemble_solid,
    .matrix = matrix_solid,
    .lambda = lambda_solid,
    .set_lambda = set_lambda_solid,
    .update = update_solid,
    .commit = commit_solid,
    .restore = restore_solid,
    .local_increment = NULL,
    .xmax = xmax_solid,
    .stable_negatives = stable_negatives_solid,
    .saddle = 1,
    .mesh = mesh_solid,
    .midsurface_u = midsurface_u_solid,
    .thickness_stretch = thickness_stretch_solid,
    .output_mesh = output_mesh_solid,
    .fields = fields_solid,
    .state = state_solid,
    .set_state = set_state_solid,
    .hold_loads = hold_loads_solid,
    .add_load = add_load_solid,
    .set_voltage = set_voltage_solid,
    .destroy = destroy_solid,
    .set_time_step = set_time_step_solid,
    .internal_state = internal_state_solid,
    .set_internal_state = set_internal_state_solid,
};

int ds_problem_solid(ds_ctx *ctx, ds_solid *s, ds_problem *p)
{
  p->ops = NULL;
  p->data = NULL;
  solid_problem *sp = ds_calloc(ctx, 1, sizeof *sp);
  DS_CHECK_ALLOC(ctx, sp);
  const size_t nn = (size_t)ds_solid_nnode(s);
  sp->ctx = ctx;
  sp->s = s;
  sp->coupled = ds_solid_has_potential(s);
  sp->u = ds_calloc(ctx, 3 * nn, sizeof(double));
  sp->p = ds_calloc(ctx, nn, sizeof(double));
  sp->phi = ds_calloc(ctx, nn, sizeof(double));
  if (!sp->u || !sp->p || !sp->phi) {
    destroy_solid(sp);
    return ds_error(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__, "out of memory");
  }
  p->ops = &OPS_SOLID;
  p->data = sp;
  return DS_OK;
}
