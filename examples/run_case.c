/* examples/run_case.c: run a deshell scene from C through the library (deshell.h) and print its load path.
 *
 * Build against an installed deshell and run:
 *   cc examples/run_case.c -o run_case $(pkg-config --cflags --libs deshell)
 *   ./run_case cases/arc.ini out/arc load.V=20000
 * Prints every history row's load factor, voltage and monitors, then the largest midsurface displacement
 * of the last step read back from solution.h5. Exit status as deshell's: 0, 2 bad input, 3 the solver
 * gave up, 1 other errors.
 */
#include <deshell.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* print the first line of the context's message and return deshell's exit status for st */
static int fail(ds_ctx *ctx, int st)
{
  const char *msg = ds_ctx_message(ctx);
  int n = 0;
  while (msg[n] && msg[n] != '\n')
    n++;
  fprintf(stderr, "run_case: error: %.*s\n", n, msg);
  return st == DS_ERR_INPUT ? 2 : st > 0 ? 3 : 1;
}

int main(int argc, char **argv)
{
  if (argc < 3) {
    fprintf(stderr, "usage: %s CASE.ini OUTDIR [section.key=value]...\n", argv[0]);
    return 2;
  }
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx) != DS_OK)
    return 1;
  ds_case *c = NULL;
  ds_results *r = NULL;
  int code = 0;
  int st = ds_case_load(ctx, argv[1], argc - 3, (const char *const *)argv + 3, &c);
  if (st == DS_OK)
    st = ds_case_run(ctx, c, argv[2], 0);
  if (st != DS_OK)
    code = fail(ctx, st);
  if (st < 0)
    goto done;
  /* the history is there after a completed run and after one the solver gave up */
  ds_ctx_clear(ctx);
  if ((st = ds_results_open(ctx, argv[2], &r)) != DS_OK) {
    code = fail(ctx, st);
    goto done;
  }
  const int nrow = ds_results_rows(r), ncol = ds_results_columns(r);
  const int last = ds_results_column_index(r, "newton_its"); /* the monitors come before it */
  for (int j = 1; j < last; j++)
    printf("%14s", ds_results_column_name(r, j));
  printf("\n");
  for (int i = 0; i < nrow; i++) {
    for (int j = 1; j < last && j < ncol; j++)
      printf("%14.6g", ds_results_column(r, j)[i]);
    printf("\n");
  }
  const int nsaved = ds_results_saved_steps(r);
  if (nsaved > 0) {
    const int step = ds_results_saved_step(r, nsaved - 1);
    size_t n, nc;
    double *u = NULL;
    if ((st = ds_results_field_shape(ctx, r, step, "displacement", &n, &nc)) == DS_OK &&
        (u = malloc(sizeof(double) * n * nc)) &&
        (st = ds_results_field_read(ctx, r, step, "displacement", u, n * nc)) == DS_OK) {
      double umax = 0;
      for (size_t a = 0; a < n; a++) {
        double s = 0;
        for (size_t k = 0; k < nc; k++)
          s += u[a * nc + k] * u[a * nc + k];
        umax = fmax(umax, sqrt(s));
      }
      printf("step %d: largest displacement %.6g m over %zu nodes\n", step, umax, n);
    } else if (st != DS_OK) {
      code = fail(ctx, st);
    } else {
      fputs("run_case: error: out of memory\n", stderr);
      code = 1;
    }
    free(u);
  }
done:
  ds_results_destroy(&r);
  ds_case_destroy(&c);
  ds_ctx_destroy(&ctx);
  return code;
}
