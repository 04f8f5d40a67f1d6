/* runtime/solve/comm.h: the processes of a distributed run (`mpirun -np P deshell run ...`) as the runtime sees them: rank, size and the few collective operations the model, the matrix and the driver need.
 *
 * The operations come from the PETSc module (backend_petsc.c: MPI_COMM_WORLD); the runtime itself
 * never calls MPI, so a deshell without PETSc, or a run on one process, has none (size 1, ops NULL:
 * every helper below is then a no-op). Every operation is collective: all ranks call it, in the same
 * order, with the same n. Reductions give the same bits on every rank (reduced on rank 0 in a fixed
 * order, then broadcast), so that all ranks take the same decisions from the vectors they hold.
 */
#pragma once
#include "core/ctx.h"
#include <stddef.h>

enum ds_comm_op { DS_COMM_SUM = 0, DS_COMM_MAX = 1, DS_COMM_MIN = 2 };

typedef struct ds_comm_ops {
  /* v[n] <- op over the ranks of v[n] (doubles / ints); DS_OK or DS_ERR_LIBRARY */
  int (*reduce_double)(void *impl, double *v, int n, int op);
  int (*reduce_int)(void *impl, int *v, int n, int op);
  /* buf[n bytes] of rank root to every rank */
  int (*bcast)(void *impl, void *buf, size_t n, int root);
  /* part[e] in 0..size-1 for every element of the dual graph (element e's neighbours are
   * adj[xadj[e] .. xadj[e+1]-1]; the same graph on every rank): PETSc's MatPartitioning (PT-Scotch
   * unless -mat_partitioning_type in options says otherwise); the same part on every rank */
  int (*partition)(void *impl, ds_ctx *ctx, int nelem, const int *xadj, const int *adj, const char *options,
                   int *part, char *method, size_t method_size);
} ds_comm_ops;

typedef struct ds_comm {
  int rank, size;
  const ds_comm_ops *ops; /* NULL on one process */
  void *impl;
} ds_comm;

/* 1 when c is a run on several processes */
static inline int ds_comm_parallel(const ds_comm *c) { return c && c->size > 1 && c->ops; }

/* The processes of this run: started by mpirun (or another launcher that sets OMPI_COMM_WORLD_SIZE,
 * PMI_SIZE or PMIX_SIZE) with more than one process, the PETSc module is loaded and MPI started
 * (DS_ERR_INPUT in a deshell built without PETSc: the message says how to get it); otherwise
 * *c = {0, 1, NULL, NULL}. */
int ds_comm_world(ds_ctx *ctx, ds_comm *c);

/* Collective wrappers (no-ops on one process). */
int ds_comm_sum(const ds_comm *c, ds_ctx *ctx, double *v, int n);
int ds_comm_max(const ds_comm *c, ds_ctx *ctx, double *v, int n);
int ds_comm_reduce_int(const ds_comm *c, ds_ctx *ctx, int *v, int n, int op);
int ds_comm_bcast(const ds_comm *c, ds_ctx *ctx, void *buf, size_t n, int root);

/* Make every rank return the same status: the status of the lowest rank whose status is not DS_OK
 * (with its message, prefixed "rank K: " on the other ranks), else DS_OK. Returns that status. */
int ds_comm_agree(const ds_comm *c, ds_ctx *ctx, int status);
