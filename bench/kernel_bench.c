/* bench/kernel_bench.c: throughput of every generated pointwise kernel (not a test).
 *
 * Usage: kernel_bench [batch=64] [seconds_per_run=0.05] [name-substring]
 * For each registry entry: evaluations per second (median of 5 runs over batches of `batch`
 * points at an admissible state), operations per point counted in the generated body, the
 * resulting GFlop/s, and the size of the generated body. Also the through-thickness density
 * (runtime/shell/thickness.c) per midsurface point for the paper's default model (K=2, KE=1, n_xi=5).
 */
#include "benchutil.h"
#include "kernels/kernels.h"
#include "kernels/laws.h"
#include "shell/thickness.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

int main(int argc, char **argv)
{
  int nq = argc > 1 ? atoi(argv[1]) : 64;
  double tr = argc > 2 ? atof(argv[2]) : 0.05;
  const char *filt = argc > 3 ? argv[3] : NULL;
  if (nq < 1 || nq > 4096 || !(tr > 0)) {
    fprintf(stderr, "usage: kernel_bench [batch 1..4096] [seconds > 0] [filter]\n");
    return 2;
  }
  int nk;
  const dsk_kernel *all = ds_kernels_all(&nk);
  printf("%-46s %4s %12s %8s %8s %9s\n", "kernel", "nin", "Mevals/s", "ops/pt", "GFlop/s", "bytes");
  for (int i = 0; i < nk; i++) {
    const dsk_kernel *k = &all[i];
    if (filt && !strstr(k->name, filt))
      continue;
    double prm[16];
    const dsk_law *law = k->law[0] ? ds_law_find(k->law) : NULL;
    for (int j = 0; j < k->nprm; j++) {
      const char *n = k->prm_names[j];
      int lj = law ? ds_law_prm_index(law, n) : -1;   /* a law constant: its representative value */
      prm[j] = lj >= 0 ? law->prm[lj].sample : !strcmp(n, "eps") ? 4e-11 : !strcmp(n, "nu") ? 0.3
             : !strcmp(n, "t") ? 0.1 : 1e5;
    }
    double *geo = malloc(sizeof(double) * (size_t)(k->ngeo + 1) * nq);
    double *in = malloc(sizeof(double) * (size_t)k->nin * nq);
    double *out = malloc(sizeof(double) * (size_t)k->nout * nq);
    if (!geo || !in || !out) {
      fprintf(stderr, "out of memory\n");
      return 1;
    }
    for (int q = 0; q < nq; q++) {
      for (int j = 0; j < k->ngeo; j++)
        geo[j * nq + q] = bench_geo_value(k->geo_names[j]);
      for (int j = 0; j < k->nin; j++)
        in[j * nq + q] = bench_in_value(k->in_names[j]) * (1.0 + 1e-3 * q);
    }
    double rate[5];
    for (int r = 0; r < 5; r++) {
      long cnt = 0;
      double t0 = bench_wall(), t1;
      do {
        for (int rep = 0; rep < 16; rep++)
          if (k->fn(prm, nq, geo, in, out) != 0) {
            fprintf(stderr, "%s: state outside the domain\n", k->name);
            return 1;
          }
        cnt += 16L * nq;
        t1 = bench_wall();
      } while (t1 - t0 < tr);
      rate[r] = cnt / (t1 - t0);
    }
    qsort(rate, 5, sizeof rate[0], bench_cmp_double);
    printf("%-46s %4d %12.3f %8ld %8.3f %9ld\n", k->name, k->nin, rate[2] * 1e-6, k->ops,
           rate[2] * k->ops * 1e-9, k->code_bytes);
    free(geo);
    free(in);
    free(out);
  }
  /* the chained density at one midsurface point, paper's default model */
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  double prm[2] = {1e5, 4e-11};
  ds_thick_opts o = {DS_MODEL_SHELL, "neohooke", 2, 1, DS_EFIELD_COUPLED, DS_KIN_EXACT, 0, 0, 0, 1e-3, prm, 2};
  ds_thick *th;
  if (ds_thick_create(ctx, &o, &th)) {
    fprintf(stderr, "%s\n", ds_ctx_message(ctx));
    return 1;
  }
  double y[32], g[32], H[32 * 32], w;
  const double a[3] = {1, 0, 1}, b[3] = {-50, 0, 0};
  ds_thick_initial(th, NULL, y);
  y[0] = 0.1;
  y[3] = 2.0;
  double rate[5];
  for (int r = 0; r < 5; r++) {
    long cnt = 0;
    double t0 = bench_wall(), t1;
    do {
      for (int rep = 0; rep < 64; rep++)
        ds_thick_eval(th, a, b, NULL, 2e4, y, &w, g, H, NULL);
      cnt += 64;
      t1 = bench_wall();
    } while (t1 - t0 < tr);
    rate[r] = cnt / (t1 - t0);
  }
  qsort(rate, 5, sizeof rate[0], bench_cmp_double);
  printf("thickness-integrated w + gradient + Hessian (K=2, KE=1, n_xi=%d, %d unknowns): %.0f points/s\n",
         ds_thick_nxi(th), ds_thick_nunk(th), rate[2]);
  ds_thick_destroy(&th);
  ds_ctx_destroy(&ctx);
  return 0;
}
