/* fuzz/fuzz_params.c: libFuzzer target for the case-file parser (ds_params_read_ini, --set, getters, unknown-key check).
 *
 * The input is split at the first NUL byte: the part before is written to a temporary file and read as an
 * INI case file, each line of the part after is passed to ds_params_set. Then every stored entry is read
 * through every typed getter and checked against a small key table. Any error must come back as a status
 * with a message (never a crash, a sanitizer report or a leak); the store's allocations must all be freed.
 * Build: cmake -B build-fuzz -DDESHELL_FUZZ=ON -DCMAKE_C_COMPILER=clang; run: build-fuzz/fuzz_params fuzz/corpus/params
 */
#define FUZZ_TARGET "fuzz_params"
#include "core/ctx.h"
#include "fuzzutil.h"
#include "core/params.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  const uint8_t *nul = memchr(data, 0, size);
  const size_t ini_n = nul ? (size_t)(nul - data) : size;
  const char *ini_path = fuzz_write_temp(".ini", data, ini_n);

  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx) != DS_OK)
    fail("ds_ctx_create");
  ds_ctx_set_log(ctx, NULL);
  ds_params *p = NULL;
  if (ds_params_create(ctx, &p) != DS_OK)
    fail("ds_params_create");
  int rc = ds_params_read_ini(ctx, p, ini_path);
  if (rc != DS_OK && (rc != DS_ERR_INPUT || !ds_ctx_message(ctx)[0]))
    fail("read_ini: a failure other than DS_ERR_INPUT, or without a message");
  if (rc != DS_OK && ds_params_count(p) != 0)
    fail("read_ini failed but kept entries");
  ds_ctx_clear(ctx);

  /* --set lines after the NUL */
  if (nul) {
    const char *s = (const char *)nul + 1;
    size_t left = size - ini_n - 1;
    while (left > 0) {
      const char *nl = memchr(s, '\n', left);
      size_t n = nl ? (size_t)(nl - s) : left;
      char *a = malloc(n + 1);
      if (!a)
        fail("malloc");
      memcpy(a, s, n);
      a[n] = '\0';
      rc = ds_params_set(ctx, p, a);
      if (rc != DS_OK && (rc != DS_ERR_INPUT || !ds_ctx_message(ctx)[0]))
        fail("ds_params_set: a failure other than DS_ERR_INPUT, or without a message");
      ds_ctx_clear(ctx);
      free(a);
      s += n + (nl ? 1 : 0);
      left -= n + (nl ? 1 : 0);
    }
  }

  /* every entry through every getter */
  static const char *const choices[] = {"neohooke", "gent", "file", "arc", NULL};
  for (int i = 0; i < ds_params_count(p); i++) {
    const char *sec, *key, *val, *org;
    int eff;
    if (ds_params_entry(p, i, &sec, &key, &val, &org, &eff) != DS_OK)
      fail("ds_params_entry");
    char name[8300];
    snprintf(name, sizeof name, "%s.%s", sec, key);
    if (!ds_params_has(p, name))
      fail("an entry is not found by its own name");
    double d, list[4];
    int iv, n, idx;
    const char *sv;
    int r[7];
    r[0] = ds_params_get_double(ctx, p, name, 0, -INFINITY, INFINITY, 0, &d);
    ds_ctx_clear(ctx);
    r[1] = ds_params_get_double(ctx, p, name, 0, 0, 1, DS_PARAM_LO_OPEN | DS_PARAM_HI_OPEN, &d);
    ds_ctx_clear(ctx);
    r[2] = ds_params_get_int(ctx, p, name, 0, -5, 100000, 0, &iv);
    ds_ctx_clear(ctx);
    r[3] = ds_params_get_bool(ctx, p, name, 0, 0, &iv);
    ds_ctx_clear(ctx);
    r[4] = ds_params_get_string(ctx, p, name, NULL, 0, &sv);
    ds_ctx_clear(ctx);
    r[5] = ds_params_get_choice(ctx, p, name, NULL, 0, choices, &idx);
    ds_ctx_clear(ctx);
    r[6] = ds_params_get_double_list(ctx, p, name, -1e300, 1e300, 0, 4, list, &n);
    ds_ctx_clear(ctx);
    for (int j = 0; j < 7; j++)
      if (r[j] != DS_OK && r[j] != DS_ERR_INPUT)
        fail("a getter returned an unexpected status");
    if (r[0] == DS_OK && !isfinite(d))
      fail("get_double returned a non-finite value");
    if (r[6] == DS_OK && (n < 0 || n > 4))
      fail("get_double_list count out of range");
    rc = DS_PARAMS_ERROR(ctx, p, name, DS_ERR_INPUT, "fuzz %d", i);
    if (rc != DS_ERR_INPUT || !ds_ctx_message(ctx)[0])
      fail("ds_params_error");
    ds_ctx_clear(ctx);
  }
  static const ds_keyspec table[] = {
      {"mesh.generator", DS_KEY_CHOICE, .help = ""}, {"material.mu", DS_KEY_DOUBLE, .help = ""}, {"bc.*.type", DS_KEY_CHOICE, .help = ""},
      {"voltage.*.*", DS_KEY_DOUBLE, .help = ""},    {"solver.steps", DS_KEY_INT, .help = ""},
  };
  rc = ds_params_check_known(ctx, p, table, 5);
  if (rc != DS_OK && rc != DS_ERR_INPUT)
    fail("check_known: unexpected status");
  ds_ctx_clear(ctx);
  ds_params_destroy(&p);
  if (ds_ctx_alloc_live(ctx) != 0)
    fail("allocations of the store not all freed");
  ds_ctx_destroy(&ctx);
  return 0;
}
