/* runtime/app/monitor_volume.c: monitor kind "volume": the volume the deformed midsurface encloses with the
 * origin of the mesh coordinates, (1/3) int x . n da over the elements (of a region): the enclosed volume of
 * a closed surface, or of one closed by planes through the origin (the symmetry planes of a quarter
 * balloon). The generated volume kernel of the follower pressure (shell/pressure.h). */
#include "app/case_impl.h"
#include "shell/pressure.h"

typedef struct volume_data {
  ds_pressure *P;
  double *work, *X, *U, *g;
} volume_data;

static const ds_keyspec KEYS[] = {
    {"monitor.*.label", DS_KEY_STRING, .help = "the element region", .def_doc = "all elements"},
};

static void destroy_volume(ds_case *c, ds_case_monitor *mn)
{
  volume_data *d = mn->data;
  if (!d)
    return;
  ds_pressure_destroy(&d->P);
  ds_free(c->ctx, d->work);
  ds_free(c->ctx, d->X);
  ds_free(c->ctx, d);
  mn->data = NULL;
}

static int parse_volume(ds_case *c, ds_case_monitor *mn)
{
  char key[DS_CASE_KEY_MAX];
  mn->label = NULL;
  if (ds_params_has(c->p, ds_case_key(key, "monitor", mn->name, "label")))
    DS_CALL(c->ctx, ds_case_need_label(c, key, DS_MESH_ELEMENTS, &mn->label));
  volume_data *d = ds_calloc(c->ctx, 1, sizeof *d);
  DS_CHECK_ALLOC(c->ctx, d);
  mn->data = d;
  DS_CALL(c->ctx, ds_pressure_create(c->ctx, c->mesh->order, &d->P));
  const size_t n3 = 3 * (size_t)c->mesh->nloc;
  d->work = ds_malloc(c->ctx, ds_pressure_work_size(d->P), sizeof(double));
  d->X = ds_malloc(c->ctx, 3 * n3, sizeof(double));
  DS_CHECK_ALLOC(c->ctx, d->work && d->X ? d->X : NULL);
  d->U = d->X + n3;
  d->g = d->U + n3;
  return DS_OK;
}

static int eval_volume(ds_case *c, ds_case_monitor *mn, double *v)
{
  const ds_problem *p = &c->prob;
  const ds_mesh *m = p->ops->mesh(p->data);
  const double *u = p->ops->midsurface_u(p->data);
  volume_data *d = mn->data;
  const int n = mn->label ? mn->label->n : m->nelem;
  double sum = 0.0;
  for (int i = 0; i < n; i++) {
    const int e = mn->label ? mn->label->items[i] : i;
    const int *en = m->elem + (size_t)e * m->nloc;
    for (int a = 0; a < m->nloc; a++)
      for (int k = 0; k < 3; k++) {
        d->X[3 * a + k] = m->x[en[a]][k];
        d->U[3 * a + k] = u[3 * (size_t)en[a] + k];
      }
    double vol;
    DS_CALL(c->ctx, ds_pressure_element(d->P, d->X, d->U, 0.0, &vol, d->g, NULL, 0, d->work));
    sum += vol;
  }
  *v = sum;
  return DS_OK;
}

static const char *unit_volume(const ds_case_monitor *mn)
{
  (void)mn;
  return "m^3";
}

const ds_monkind ds_monkind_volume = {{"volume", "the volume the deformed midsurface encloses with the origin "
                                       "(m^3)"},
                                      KEYS, 1, parse_volume, eval_volume, unit_volume, destroy_volume};
