/* runtime/solve/comm.c: the collective helpers of a distributed run (comm.h): no-ops on one process, the PETSc module's operations on several. */
#include "solve/comm.h"
#include <stdio.h>
#include <string.h>

int ds_comm_sum(const ds_comm *c, ds_ctx *ctx, double *v, int n)
{
  if (!ds_comm_parallel(c) || n <= 0)
    return DS_OK;
  DS_CHECK(ctx, c->ops->reduce_double(c->impl, v, n, DS_COMM_SUM) == DS_OK, DS_ERR_LIBRARY,
           "MPI: sum over %d ranks of %d values failed", c->size, n);
  return DS_OK;
}

int ds_comm_max(const ds_comm *c, ds_ctx *ctx, double *v, int n)
{
  if (!ds_comm_parallel(c) || n <= 0)
    return DS_OK;
  DS_CHECK(ctx, c->ops->reduce_double(c->impl, v, n, DS_COMM_MAX) == DS_OK, DS_ERR_LIBRARY,
           "MPI: maximum over %d ranks of %d values failed", c->size, n);
  return DS_OK;
}

int ds_comm_reduce_int(const ds_comm *c, ds_ctx *ctx, int *v, int n, int op)
{
  if (!ds_comm_parallel(c) || n <= 0)
    return DS_OK;
  DS_CHECK(ctx, c->ops->reduce_int(c->impl, v, n, op) == DS_OK, DS_ERR_LIBRARY,
           "MPI: reduction over %d ranks of %d integers failed", c->size, n);
  return DS_OK;
}

int ds_comm_bcast(const ds_comm *c, ds_ctx *ctx, void *buf, size_t n, int root)
{
  if (!ds_comm_parallel(c) || n == 0)
    return DS_OK;
  DS_CHECK(ctx, c->ops->bcast(c->impl, buf, n, root) == DS_OK, DS_ERR_LIBRARY,
           "MPI: broadcast of %zu bytes from rank %d failed", n, root);
  return DS_OK;
}

int ds_comm_agree(const ds_comm *c, ds_ctx *ctx, int status)
{
  if (!ds_comm_parallel(c))
    return status;
  /* the lowest failing rank: min over the ranks of (rank if failed, else size) */
  int first[2] = {status != DS_OK ? c->rank : c->size, 0};
  int rc = ds_comm_reduce_int(c, ctx, first, 1, DS_COMM_MIN);
  if (rc)
    return rc;
  if (first[0] == c->size)
    return DS_OK;
  const int root = first[0];
  struct {
    int status;
    char msg[1024];
  } m;
  memset(&m, 0, sizeof m);
  if (c->rank == root) {
    m.status = status;
    snprintf(m.msg, sizeof m.msg, "%s", ds_ctx_message(ctx));
  }
  if ((rc = ds_comm_bcast(c, ctx, &m, sizeof m, root)))
    return rc;
  if (c->rank != root) {
    ds_ctx_clear(ctx);
    return ds_error(ctx, m.status, __FILE__, __LINE__, __func__, "rank %d: %s", root,
                    m.msg[0] ? m.msg : ds_status_name(m.status));
  }
  return status;
}
