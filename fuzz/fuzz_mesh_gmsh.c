/* fuzz/fuzz_mesh_gmsh.c: libFuzzer target for the .msh reader: the Gmsh session (the helper's side) on the input as a .msh file, and deshell's side (stream validation, orientation, checks) on its result.
 *
 * The input is written to a temporary .msh file. As deshell-gmsh does, a forked child runs
 * ds_gmsh_session_run on it with k = 0 (the file's order) and writes the records to a pipe; this process
 * reads them with ds_mesh_gmsh_collect and the reader option unlabelled=warn (so label matching,
 * orientation and the checks run on meshes with unlabelled boundaries too), with a 20 s time limit and a
 * 1 GB memory bound on what it accepts. The exec and the sandbox of the real helper are left out: the
 * child has Gmsh loaded already, which keeps the rate up. A failure must be DS_ERR_INPUT with a message
 * naming the file; a mesh that is accepted must satisfy the invariants the rest of deshell relies on:
 * finite coordinates, node indices in range, three distinct corner vertices per element, edge labels
 * made of existing edges; and every allocation must be freed. Gmsh itself is not instrumented (Debian's
 * libgmsh): a crash inside it kills the child, which deshell reports as bad input (libFuzzer writes the
 * child's crash artifact; the target itself stopping is a deshell bug).
 * Build: cmake -B build-fuzz -DDESHELL_FUZZ=ON -DCMAKE_C_COMPILER=clang; run: build-fuzz/fuzz_mesh_gmsh fuzz/corpus/msh
 */
#define FUZZ_TARGET "fuzz_mesh_gmsh"
#include "core/ctx.h"
#include "fuzzutil.h"
#include "mesh/gmsh_proto.h"
#include "mesh/mesh.h"

#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void check_mesh(const ds_mesh *m)
{
  if (!m || m->nelem < 1 || m->nnode < 3)
    fail("empty mesh accepted");
  for (int i = 0; i < m->nnode; i++)
    for (int c = 0; c < 3; c++)
      if (!isfinite(m->x[i][c]))
        fail("non-finite node coordinate accepted");
  for (int e = 0; e < m->nelem; e++) {
    const int *en = m->elem + (size_t)e * m->nloc;
    for (int a = 0; a < m->nloc; a++)
      if (en[a] < 0 || en[a] >= m->nnode)
        fail("node index out of range");
    if (en[0] == en[1] || en[1] == en[2] || en[0] == en[2])
      fail("degenerate element accepted");
  }
  for (int l = 0; l < m->nlabel; l++) {
    const ds_mesh_label *L = &m->label[l];
    int lim = L->dim == DS_MESH_EDGES ? m->nedge : m->nelem;
    for (int i = 0; i < L->n; i++)
      if (L->items[i] < 0 || L->items[i] >= lim)
        fail("label item out of range");
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  const char *msh_path = fuzz_write_temp(".msh", data, size);
  int pfd[2];
  if (pipe(pfd) != 0)
    fail("pipe");
  fflush(NULL);
  pid_t pid = fork();
  if (pid < 0)
    fail("fork");
  if (pid == 0) {
    close(pfd[0]);
    signal(SIGPIPE, SIG_IGN);
    ds_ctx *cctx = NULL;
    if (ds_ctx_create(&cctx) != DS_OK)
      _exit(3);
    ds_ctx_set_log(cctx, NULL);
    ds_gmsh_request rq;
    memset(&rq, 0, sizeof rq);
    rq.name = rq.file = msh_path;
    ds_gmsh_session_run(cctx, &rq, pfd[1]);
    _exit(0);
  }
  close(pfd[1]);
  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx) != DS_OK)
    fail("ds_ctx_create");
  ds_ctx_set_log(ctx, NULL);
  ds_mesh_gmsh_limits lim;
  ds_mesh_gmsh_limits_default(&lim);
  lim.time_s = 20;
  lim.memory_mb = 1024;
  ds_mesh *m = NULL;
  int rc = ds_mesh_gmsh_collect(ctx, msh_path, "unlabelled=warn", &lim, pfd[0], pid, &m);
  if (rc != DS_OK) {
    if (rc != DS_ERR_INPUT || !strstr(ds_ctx_message(ctx), msh_path))
      fail("a failure other than DS_ERR_INPUT, or a message that does not name the file");
    if (m)
      fail("failed read returned a mesh");
  } else {
    check_mesh(m);
    ds_mesh_destroy(&m);
  }
  if (ds_ctx_alloc_live(ctx) != 0)
    fail("allocations not all freed");
  ds_ctx_destroy(&ctx);
  return 0;
}
