/* runtime/app/distribute.c: a loaded scene made a distributed run (`mpirun -np P deshell run`): every rank checks that it reads the same scene, the elements are partitioned (PETSc MatPartitioning on the element graph), and the shell model assembles its own part.
 *
 * Every rank builds the whole mesh and model (memory per rank is that of a serial run); each evaluates,
 * condenses and assembles only the elements of its part, the global matrix is PETSc's, distributed by
 * rows, and the path algebra runs on whole vectors that every rank holds (shell/model.h,
 * solve/comm.h). The 3D counterpart (model.solid = 3d) runs on one process only.
 */
#include "app/case_impl.h"
#include "io/restart.h"
#include "solve/comm.h"
#include <stdint.h>
#include <string.h>

static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
  const unsigned char *b = p;
  for (size_t i = 0; i < n; i++) {
    h ^= b[i];
    h *= 1099511628211ull;
  }
  return h;
}

/* the scene as this rank read it: its effective keys (case file, --case, --set) and its mesh */
static int scene_hash(ds_case *c, uint64_t *h)
{
  char *text = NULL;
  DS_CALL(c->ctx, ds_restart_params_text(c->ctx, c->p, &text));
  uint64_t v = fnv(1469598103934665603ull, text, strlen(text));
  ds_free(c->ctx, text);
  const ds_mesh *m = c->mesh;
  v = fnv(v, &m->nnode, sizeof m->nnode);
  v = fnv(v, &m->nelem, sizeof m->nelem);
  v = fnv(v, m->x, sizeof m->x[0] * (size_t)m->nnode);
  v = fnv(v, m->elem, sizeof m->elem[0] * (size_t)m->nelem * (size_t)m->nloc);
  *h = v;
  return DS_OK;
}

/* the element graph: elements that share an edge (CSR, no self loops) */
static int dual_graph(ds_case *c, int **xadj, int **adj)
{
  ds_ctx *ctx = c->ctx;
  const ds_mesh *m = c->mesh;
  *xadj = ds_calloc(ctx, (size_t)m->nelem + 1, sizeof **xadj);
  *adj = ds_malloc(ctx, 3 * (size_t)m->nelem + 1, sizeof **adj);
  DS_CHECK_ALLOC(ctx, *xadj);
  DS_CHECK_ALLOC(ctx, *adj);
  int at = 0;
  for (int e = 0; e < m->nelem; e++) {
    for (int le = 0; le < 3; le++) {
      const int E = m->elem_edge[e][le];
      if (m->edge_nelem[E] < 2)
        continue;
      const int o = m->edge_elem[E][0] == e ? m->edge_elem[E][1] : m->edge_elem[E][0];
      if (o >= 0 && o != e)
        (*adj)[at++] = o;
    }
    (*xadj)[e + 1] = at;
  }
  return DS_OK;
}

int ds_case_distribute(ds_case *c)
{
  const ds_comm *comm = c->comm;
  ds_ctx *ctx = c->ctx;
  if (!ds_comm_parallel(comm))
    return DS_OK;
  /* the same scene on every rank */
  uint64_t h[2] = {0, 0};
  DS_CALL(ctx, scene_hash(c, &h[0]));
  h[1] = h[0];
  DS_CALL(ctx, ds_comm_bcast(comm, ctx, &h[1], sizeof h[1], 0));
  int differ = h[0] != h[1] ? comm->rank : -1;
  DS_CALL(ctx, ds_comm_reduce_int(comm, ctx, &differ, 1, DS_COMM_MAX));
  DS_CHECK(ctx, differ < 0, DS_ERR_INPUT,
           "the %d processes of this run read different scenes (rank %d's case file, --case/--set options or mesh "
           "differ from rank 0's): every process must run the same case",
           comm->size, differ);
  DS_CHECK(ctx, !c->solid, DS_ERR_INPUT,
           "model.solid = 3d runs on one process: run deshell without mpirun (distributed runs support the shell)");
  int *xadj = NULL, *adj = NULL, *part = NULL;
  int rc = dual_graph(c, &xadj, &adj);
  char method[96] = "";
  if (rc == DS_OK) {
    part = ds_malloc(ctx, (size_t)c->mesh->nelem, sizeof *part);
    rc = part ? DS_OK : ds_ctx_trace(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__);
  }
  if (rc == DS_OK)
    rc = comm->ops->partition(comm->impl, ctx, c->mesh->nelem, xadj, adj, NULL, part, method, sizeof method);
  if (rc == DS_OK) {
    /* elements per rank and the edges cut (each counted from both sides) */
    int mine = 0, cut = 0;
    for (int e = 0; e < c->mesh->nelem; e++)
      if (part[e] == comm->rank) {
        mine++;
        for (int k = xadj[e]; k < xadj[e + 1]; k++)
          cut += part[adj[k]] != part[e];
      }
    for (int e = 0; e < c->mesh->nelem && rc == DS_OK; e++)
      if (part[e] < 0 || part[e] >= comm->size)
        rc = DS_ERROR(ctx, DS_ERR_LIBRARY, "%s: element %d in part %d of %d", method, e, part[e], comm->size);
    int cnt[2] = {mine, mine}, tot[1] = {cut};
    if (rc == DS_OK)
      rc = ds_comm_reduce_int(comm, ctx, &cnt[0], 1, DS_COMM_MIN);
    if (rc == DS_OK)
      rc = ds_comm_reduce_int(comm, ctx, &cnt[1], 1, DS_COMM_MAX);
    if (rc == DS_OK)
      rc = ds_comm_reduce_int(comm, ctx, tot, 1, DS_COMM_SUM);
    if (rc == DS_OK)
      ds_log(ctx, DS_LOG_INFO, "distributed run: %d processes, %d elements (%d to %d per process, %s), %d element "
             "edges between parts; every process holds the whole mesh", comm->size, c->mesh->nelem, cnt[0], cnt[1],
             method, tot[0] / 2);
  }
  if (rc == DS_OK)
    rc = ds_model_set_partition(c->model, comm, part);
  ds_free(ctx, part);
  ds_free(ctx, adj);
  ds_free(ctx, xadj);
  return rc;
}
