/* fuzz/fuzz_gmsh_stream.c: libFuzzer target for deshell's side of the Gmsh reader: the input is what a hostile deshell-gmsh helper writes to deshell's pipe.
 *
 * The helper runs Gmsh on untrusted files, so deshell trusts nothing it sends (runtime/mesh/gmsh_proto.h):
 * a forked child writes the input bytes to a pipe and exits; ds_mesh_gmsh_collect reads them (limits:
 * 5 s, 256 MB: larger claimed meshes are refused before anything is allocated). The result must be
 * DS_ERR_INPUT naming the file (a malformed or truncated stream, counts or ids out of range, a mesh that
 * fails its checks), or a mesh with the invariants deshell relies on; no crash, no sanitizer report,
 * every allocation freed. Seeds: fuzz/corpus/stream, the streams of real reads of fuzz/corpus/msh and of
 * an ERROR record (made with `deshell-gmsh --name x.msh --order 0 x.msh 3> x.bin`).
 * Build: cmake -B build-fuzz -DDESHELL_FUZZ=ON -DCMAKE_C_COMPILER=clang; run: build-fuzz/fuzz_gmsh_stream DIR
 */
#define FUZZ_TARGET "fuzz_gmsh_stream"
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

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  static const char path[] = "/tmp/fuzz_gmsh_stream.msh"; /* named in messages only */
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
    const uint8_t *p = data;
    size_t n = size;
    while (n > 0) {
      ssize_t w = write(pfd[1], p, n);
      if (w <= 0)
        break;
      p += w;
      n -= (size_t)w;
    }
    _exit(0);
  }
  close(pfd[1]);
  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx) != DS_OK)
    fail("ds_ctx_create");
  ds_ctx_set_log(ctx, NULL);
  ds_mesh_gmsh_limits lim;
  ds_mesh_gmsh_limits_default(&lim);
  lim.time_s = 5;
  lim.memory_mb = 256;
  ds_mesh *m = NULL;
  int rc = ds_mesh_gmsh_collect(ctx, path, "unlabelled=ignore", &lim, pfd[0], pid, &m);
  if (rc != DS_OK) {
    if ((rc != DS_ERR_INPUT && rc != DS_ERR_MEMORY) || !strstr(ds_ctx_message(ctx), path))
      fail("a failure other than DS_ERR_INPUT / DS_ERR_MEMORY, or a message that does not name the file");
    if (m)
      fail("failed read returned a mesh");
  } else {
    if (!m || m->nelem < 1 || m->nnode < 3 || !m->edge_vert)
      fail("empty mesh accepted");
    for (int e = 0; e < m->nelem; e++)
      for (int a = 0; a < m->nloc; a++)
        if (m->elem[(size_t)e * m->nloc + a] < 0 || m->elem[(size_t)e * m->nloc + a] >= m->nnode)
          fail("node index out of range");
    for (int i = 0; i < m->nnode; i++)
      for (int c = 0; c < 3; c++)
        if (!isfinite(m->x[i][c]))
          fail("non-finite node coordinate accepted");
    ds_mesh_destroy(&m);
  }
  if (ds_ctx_alloc_live(ctx) != 0)
    fail("allocations not all freed");
  ds_ctx_destroy(&ctx);
  return 0;
}
