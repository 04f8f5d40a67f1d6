/* fuzz/fuzzutil.h: what the libFuzzer targets share: stop with a message (a finding), and write an
 * input to the target's per-process temporary file. Each target defines FUZZ_TARGET (its name). */
#pragma once
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

static inline void fail(const char *what)
{
  fprintf(stderr, "%s: %s\n", FUZZ_TARGET, what);
  abort();
}

/* the n bytes of data into /tmp/<FUZZ_TARGET>_<pid><suffix>; returns the path (static storage) */
static inline const char *fuzz_write_temp(const char *suffix, const uint8_t *data, size_t n)
{
  static char path[96];
  if (!path[0])
    snprintf(path, sizeof path, "/tmp/%s_%d%s", FUZZ_TARGET, (int)getpid(), suffix);
  FILE *f = fopen(path, "wb");
  if (!f)
    fail("cannot write the temporary input file");
  if (n && fwrite(data, 1, n, f) != n)
    fail("short write");
  if (fclose(f) != 0)
    fail("fclose");
  return path;
}
