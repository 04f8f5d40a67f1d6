/* bench/element_speed.c: elements/s of the element work (evaluation + condensation + scatter) on a scene (not a test).
 *
 * Usage: element_speed CASE.ini [reps=7] [--dump FILE | --compare FILE] [section.key=value]...
 * Loads the scene (e.g. cases/sphere_uniform.ini mesh.n=16 model.order=2 solver.threads=1),
 * moves it to a generic state (load factor 0.4, then one linearised update with a fixed pseudo-random
 * dx of size 1e-3 t, so displacements, locals and field are all non-trivial) and times
 *   - ds_elem_eval alone (through ds_model_element_system, one thread, every element),
 *   - ds_model_assemble(wantK = 1): the full element work (evaluate, condense, scatter), on the
 *     scene's solver.threads,
 * each the median of `reps` runs; prints wall time, elements/s and elements per CPU second (all threads
 * of the process: elements/s per core, less sensitive to other load on a shared machine).
 * --dump writes the residual, load derivative and matrix values of the last assembly, and the
 * uncondensed blocks of the middle element, to FILE;
 * --compare reads such a file and prints the largest difference relative to the largest entry
 * (to check an optimisation changes results by round-off only).
 */
#include "benchutil.h"
#include "app/case.h"
#include "shell/model.h"
#include "solve/sparse.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double maxdiff(const double *a, const double *b, long n)
{
  double mx = 0, d = 0;
  for (long i = 0; i < n; i++) {
    mx = fmax(mx, fabs(a[i]));
    d = fmax(d, fabs(a[i] - b[i]));
  }
  return mx > 0 ? d / mx : d;
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    fprintf(stderr, "usage: element_speed CASE.ini [reps] [--dump FILE | --compare FILE] [section.key=value]...\n");
    return 2;
  }
  const char *path = argv[1], *dump = NULL, *compare = NULL;
  int reps = 7, nset = 0;
  const char *sets[64];
  for (int i = 2; i < argc; i++) {
    if (!strcmp(argv[i], "--dump") && i + 1 < argc)
      dump = argv[++i];
    else if (!strcmp(argv[i], "--compare") && i + 1 < argc)
      compare = argv[++i];
    else if (strchr(argv[i], '=') && nset < 64)
      sets[nset++] = argv[i];
    else
      reps = atoi(argv[i]);
  }
  if (reps < 1 || reps > 1000) {
    fprintf(stderr, "reps must be in 1..1000\n");
    return 2;
  }
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  ds_ctx_set_verbosity(ctx, DS_LOG_QUIET);
  ds_case *c = NULL;
  if (ds_case_load(ctx, path, nset, sets, &c)) {
    fprintf(stderr, "%s\n", ds_ctx_message(ctx));
    return 1;
  }
  ds_model *m = ds_case_model(c);
  const int nf = ds_model_nfree(m), ne = ds_model_nelem(m);
  double *r = malloc(sizeof(double) * (size_t)nf), *rl = malloc(sizeof(double) * (size_t)nf);
  double *dx = malloc(sizeof(double) * (size_t)nf);
  if (!r || !rl || !dx) {
    fprintf(stderr, "out of memory\n");
    return 1;
  }
  /* a generic state: lambda 0.4, then a linearised update by a fixed pseudo-random dx */
  ds_model_set_lambda(m, 0.4);
  if (ds_model_assemble(m, r, rl, 0)) {
    fprintf(stderr, "%s\n", ds_ctx_message(ctx));
    return 1;
  }
  unsigned long long s = 88172645463325252ULL;
  for (int i = 0; i < nf; i++) {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    dx[i] = 2e-6 * ((double)(s % 2000001) / 1e6 - 1.0);
  }
  ds_model_update(m, dx, 0.0);

  double te[1000], ta[1000], ce[1000], ca[1000];
  for (int rep = 0; rep < reps; rep++) {
    double t0 = bench_wall(), c0 = bench_cpu_process();
    for (int e = 0; e < ne; e++) {
      const double *KUU, *KUY, *KYY, *rU, *rY;
      const int *ef;
      if (ds_model_element_system(m, e, &KUU, &KUY, &KYY, &rU, &rY, &ef)) {
        fprintf(stderr, "element %d: %s\n", e, ds_ctx_message(ctx));
        return 1;
      }
    }
    te[rep] = bench_wall() - t0;
    ce[rep] = bench_cpu_process() - c0;
    t0 = bench_wall();
    c0 = bench_cpu_process();
    if (ds_model_assemble(m, r, rl, 1)) {
      fprintf(stderr, "%s\n", ds_ctx_message(ctx));
      return 1;
    }
    ta[rep] = bench_wall() - t0;
    ca[rep] = bench_cpu_process() - c0;
  }
  qsort(te, (size_t)reps, sizeof te[0], bench_cmp_double);
  qsort(ta, (size_t)reps, sizeof ta[0], bench_cmp_double);
  qsort(ce, (size_t)reps, sizeof ce[0], bench_cmp_double);
  qsort(ca, (size_t)reps, sizeof ca[0], bench_cmp_double);
  const ds_elem_space *S = ds_model_space(m);
  const dss_density *dss = ds_thick_density(ds_model_thick(m));
  printf("%s: k = %d, %d elements, nU = %d, nY = %d, %d free dofs, kernel %s, n_xi = %d, density %s\n", path,
         ds_elem_order(S), ne, ds_elem_nU(S), ds_elem_nY(S), nf, ds_thick_kernel(ds_model_thick(m))->name,
         ds_thick_nxi(ds_model_thick(m)), dss ? dss->name : "generic");
  printf("median (best) of %d runs            wall ms     elements/s          elements/CPU-s\n", reps);
  printf("element evaluation (1 thread)   : %8.2f  %7.0f (%7.0f)  %7.0f (%7.0f)\n", 1e3 * te[reps / 2],
         ne / te[reps / 2], ne / te[0], ne / ce[reps / 2], ne / ce[0]);
  printf("element work (assemble, wantK)  : %8.2f  %7.0f (%7.0f)  %7.0f (%7.0f)\n", 1e3 * ta[reps / 2],
         ne / ta[reps / 2], ne / ta[0], ne / ca[reps / 2], ne / ca[0]);

  /* uncondensed blocks of the middle element (KUU, KUY, KYY, rU, rY), to compare element-level round-off */
  const int nU = ds_model_nU(m), nY = ds_model_nY(m);
  const long nel = (long)nU * nU + (long)nU * nY + (long)nY * nY + nU + nY;
  double *eb = malloc(sizeof(double) * (size_t)nel);
  {
    const double *KUU, *KUY, *KYY, *rU, *rY;
    const int *ef;
    if (!eb || ds_model_element_system(m, ne / 2, &KUU, &KUY, &KYY, &rU, &rY, &ef)) {
      fprintf(stderr, "element blocks: %s\n", ds_ctx_message(ctx));
      return 1;
    }
    double *p = eb;
    memcpy(p, KUU, sizeof(double) * nU * nU);
    p += nU * nU;
    memcpy(p, KUY, sizeof(double) * nU * nY);
    p += nU * nY;
    memcpy(p, KYY, sizeof(double) * nY * nY);
    p += nY * nY;
    memcpy(p, rU, sizeof(double) * nU);
    memcpy(p + nU, rY, sizeof(double) * nY);
  }
  ds_sparse *A = ds_model_matrix(m);
  const int *Ap;
  double *Ax;
  ds_sparse_csc(A, &Ap, NULL, &Ax);
  const long nnz = ds_sparse_nnz(A);
  int rc = 0;
  if (dump) {
    FILE *f = fopen(dump, "wb");
    long n[2] = {nf, nnz};
    if (!f || fwrite(n, sizeof n, 1, f) != 1 || fwrite(r, sizeof(double), (size_t)nf, f) != (size_t)nf ||
        fwrite(rl, sizeof(double), (size_t)nf, f) != (size_t)nf ||
        fwrite(Ax, sizeof(double), (size_t)nnz, f) != (size_t)nnz ||
        fwrite(eb, sizeof(double), (size_t)nel, f) != (size_t)nel) {
      fprintf(stderr, "cannot write %s\n", dump);
      rc = 1;
    }
    if (f)
      fclose(f);
  }
  if (compare) {
    FILE *f = fopen(compare, "rb");
    long n[2];
    double *b = NULL;
    const size_t nall = (size_t)(2 * nf + nnz + nel);
    if (!f || fread(n, sizeof n, 1, f) != 1 || n[0] != nf || n[1] != nnz || !(b = malloc(sizeof(double) * nall)) ||
        fread(b, sizeof(double), nall, f) != nall) {
      fprintf(stderr, "cannot read %s (or different sizes)\n", compare);
      rc = 1;
    } else {
      const double *e0 = b + 2 * nf + nnz;
      printf("relative difference to %s (to the largest entry):\n  condensed: r %.2e  dr/dlambda %.2e  K %.2e\n"
             "  element %d: KUU %.2e  KUY %.2e  KYY %.2e  rU %.2e  rY %.2e\n",
             compare, maxdiff(b, r, nf), maxdiff(b + nf, rl, nf), maxdiff(b + 2 * nf, Ax, nnz), ne / 2,
             maxdiff(e0, eb, (long)nU * nU), maxdiff(e0 + nU * nU, eb + nU * nU, (long)nU * nY),
             maxdiff(e0 + nU * nU + nU * nY, eb + nU * nU + nU * nY, (long)nY * nY),
             maxdiff(e0 + nel - nU - nY, eb + nel - nU - nY, nU), maxdiff(e0 + nel - nY, eb + nel - nY, nY));
    }
    free(b);
    if (f)
      fclose(f);
  }
  free(eb);
  free(r);
  free(rl);
  free(dx);
  ds_case_destroy(&c);
  ds_ctx_destroy(&ctx);
  return rc;
}
