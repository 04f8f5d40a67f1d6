/* fuzz/fuzz_restart.c: libFuzzer target for the checkpoint reader (ds_restart_unpack, runtime/io/restart.c).
 *
 * The input is a restart.bin. It is checked against the case of every seed checkpoint of
 * fuzz/corpus/restart (the counts, method and parameter text of its header; read once at start-up), twice:
 * as it is, and with its trailing hash recomputed, so that mutations reach every check after the hash (a
 * forger can always make the hash match). Each call must either fail with DS_ERR_INPUT and a message, or
 * succeed with a checkpoint that fits the case (counts, ranges, finite values) and packs back to exactly
 * the input's bytes; nothing may stay allocated. Any other outcome, a sanitizer report or a leak is a
 * finding.
 * Build: cmake -B build-fuzz -DDESHELL_FUZZ=ON -DCMAKE_C_COMPILER=clang; run: bash fuzz/run.sh, or
 * build-fuzz/fuzz_restart fuzz/corpus/restart
 */
#define FUZZ_TARGET "fuzz_restart"
#include "core/ctx.h"
#include "fuzzutil.h"
#include "io/restart.h"

#include <dirent.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef FUZZ_RESTART_SEEDS
#define FUZZ_RESTART_SEEDS "fuzz/corpus/restart"
#endif

/* header offsets (restart.h): magic 16, 3 u32, then the i32 fields, the f64 fields and the text */
enum { OFF_INT = 28, NINT = 16, OFF_DBL = OFF_INT + 4 * NINT, NDBL = 11, OFF_TEXT = OFF_DBL + 8 * NDBL };
enum { I_METHOD = 0, I_NFREE = 1, I_TARGET = 3, I_NDOF = 10, I_NELEM = 11, I_NY = 12, I_PLEN = 13, I_STAGE = 14 };
#define MAXCASE 8

static ds_restart_expect cases[MAXCASE];
static char *case_params[MAXCASE];
static int ncase = -1;

static int32_t geti(const uint8_t *b, int i)
{
  int32_t v;
  memcpy(&v, b + OFF_INT + 4 * i, 4);
  return v;
}

/* the case a seed checkpoint was made for: its counts, its method for every stage, room for its level */
static void add_case(const uint8_t *b, size_t n)
{
  if (ncase >= MAXCASE || n < OFF_TEXT + 8)
    return;
  const int32_t plen = geti(b, I_PLEN);
  if (plen < 0 || (size_t)plen > n - OFF_TEXT - 8)
    return;
  ds_restart_expect *e = &cases[ncase];
  e->ndof = geti(b, I_NDOF);
  e->nfree = geti(b, I_NFREE);
  e->nelem = geti(b, I_NELEM);
  e->nY = geti(b, I_NY);
  e->nstage = DS_RESTART_MAXSTAGE;
  for (int i = 0; i < DS_RESTART_MAXSTAGE; i++) {
    e->method[i] = geti(b, I_METHOD);
    e->nsteps[i] = geti(b, I_TARGET) > 0 && geti(b, I_TARGET) < 1000000 ? geti(b, I_TARGET) + 10 : 10;
  }
  char *t = malloc((size_t)plen + 1);
  if (!t)
    fail("malloc");
  memcpy(t, b + OFF_TEXT, (size_t)plen);
  t[plen] = '\0';
  if (strlen(t) != (size_t)plen) {
    free(t);
    return;
  }
  case_params[ncase] = t;
  e->params = t;
  ncase++;
}

static void load_cases(void)
{
  ncase = 0;
  /* a case no seed has: a tiny model without parameters */
  static const ds_restart_expect tiny = {3, 2, 1, 1, 2, {0, 1}, {2, 3}, "", 0, 0};
  cases[ncase++] = tiny;
  DIR *d = opendir(FUZZ_RESTART_SEEDS);
  if (!d)
    fail("cannot open the seed directory " FUZZ_RESTART_SEEDS);
  struct dirent *de;
  while ((de = readdir(d)) && ncase < MAXCASE) {
    if (de->d_name[0] == '.')
      continue;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", FUZZ_RESTART_SEEDS, de->d_name);
    FILE *f = fopen(path, "rb");
    if (!f)
      continue;
    uint8_t *b = malloc(1 << 22);
    size_t n = b ? fread(b, 1, 1 << 22, f) : 0;
    fclose(f);
    if (b)
      add_case(b, n);
    free(b);
  }
  closedir(d);
  if (ncase < 2)
    fail("no seed checkpoint in " FUZZ_RESTART_SEEDS);
}

/* what an accepted checkpoint must satisfy, and that it packs back to the same bytes */
static void check_accepted(ds_ctx *ctx, const ds_restart_expect *e, const ds_restart *r, const uint8_t *data,
                           size_t size)
{
  if (r->ndof != e->ndof || r->ps.nfree != e->nfree || r->nelem != e->nelem || r->nY != e->nY)
    fail("accepted a checkpoint of other counts");
  if (r->stage < 0 || r->stage >= e->nstage || r->ps.method != e->method[r->stage])
    fail("accepted a checkpoint of another stage or method");
  if (r->ps.step < 1 || r->step_off < 0 || (long long)r->step_off + r->ps.step >= INT_MAX)
    fail("accepted step counts that overflow the next step number");
  if (r->ps.target < 1 || r->ps.target > e->nsteps[r->stage] + 1 || r->level < 0 || r->level > r->ps.step ||
      r->ps.neg_prev < -1 || r->ps.neg_prev > r->ps.nfree || (r->ps.switched & ~1) || (r->ps.done & ~1) ||
      r->ps.ncritical < 0 || r->ps.ncritical > r->ps.step || r->ps.cuts < 0)
    fail("accepted a header field out of range");
  if (!isfinite(r->lambda) || !(r->ps.dl > 0) || !isfinite(r->ps.dl) || !isfinite(r->ps.tl))
    fail("accepted a non-finite or non-positive path value");
  for (int i = 0; i < r->ps.nfree; i++)
    if (!isfinite(r->ps.tx[i]))
      fail("accepted a non-finite direction");
  for (int i = 0; i < r->ndof; i++)
    if (!isfinite(r->x[i]))
      fail("accepted a non-finite state");
  for (size_t i = 0; i < (size_t)r->nelem * (size_t)r->nY; i++)
    if (!isfinite(r->Y[i]))
      fail("accepted non-finite locals");
  void *buf = NULL;
  size_t n = 0;
  if (ds_restart_pack(ctx, r, &buf, &n) != DS_OK)
    fail("pack of an accepted checkpoint failed");
  if (n != size || memcmp(buf, data, n) != 0)
    fail("an accepted checkpoint does not pack back to its bytes");
  ds_free(ctx, buf);
}

static void try_one(const uint8_t *data, size_t size)
{
  for (int k = 0; k < ncase; k++) {
    ds_ctx *ctx = NULL;
    if (ds_ctx_create(&ctx) != DS_OK)
      fail("ds_ctx_create");
    ds_ctx_set_log(ctx, NULL);
    ds_restart r;
    int rc = ds_restart_unpack(ctx, "fuzz/restart.bin", data, size, &cases[k], &r);
    if (rc == DS_OK)
      check_accepted(ctx, &cases[k], &r, data, size);
    else if (rc != DS_ERR_INPUT || !ds_ctx_message(ctx)[0])
      fail("unpack: a failure other than DS_ERR_INPUT, or without a message");
    else if (r.x || r.Y || r.params || r.ps.tx)
      fail("a refused checkpoint left arrays behind");
    ds_restart_free(ctx, &r);
    if (ds_ctx_alloc_live(ctx) != 0)
      fail("allocations of the reader not all freed");
    ds_ctx_destroy(&ctx);
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  if (ncase < 0)
    load_cases();
  try_one(data, size);
  if (size >= 8) {
    /* the same bytes with the hash a forger would compute */
    uint8_t *b = malloc(size);
    if (!b)
      fail("malloc");
    memcpy(b, data, size);
    const uint64_t h = ds_restart_hash(b, size - 8);
    memcpy(b + size - 8, &h, 8);
    try_one(b, size);
    free(b);
  }
  return 0;
}
