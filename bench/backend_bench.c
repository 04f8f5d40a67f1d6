/* bench/backend_bench.c: the embedded linear solver (CHOLMOD LLᵀ, UMFPACK LU where LLᵀ fails) against the petsc backend (MUMPS's pivoted LDLᵀ) on whole paths through indefinite stretches (a benchmark, not a test).
 *
 * Usage: backend_bench [--reps N] [--scene hemisphere|wrinkling|all] [--threads T] [--csv FILE]
 *   (run from the source tree; one repetition of both scenes and both backends takes ~5-10 minutes on
 *   a quiet 2-core machine: the wrinkling path is the long one)
 *
 * Scenes (each a complete `deshell run` of the scene through ds_case_load / ds_case_run, output into a
 * scratch folder):
 *   hemisphere  cases/hemisphere.ini with solver.stop_critical = 1: arc-length from 0 V through the
 *               first instability (a located bifurcation near 6.46 kV: the path's last steps and the
 *               bisection trials are indefinite); 9,909 free dofs.
 *   wrinkling   cases/wrinkling.ini as VHB 9473 on the 283-element mesh (geometry.t = 0.25 mm, density
 *               1050, mu1 = 9000, mu2 = 17810, mesh.options = set.h=0.0045 set.hf=0.002: 4,945 free dofs):
 *               pre-stretch, gravity, then the voltage on 125 V load-control levels to 2875 V
 *               (load.V = 2875, 23 levels: the README's levels); the window is 2.1-2.8 kV, the onset of
 *               the wrinkles and the levels where the tangent is indefinite.
 * The backends alternate within each repetition (embedded, petsc, then petsc, embedded, ...), with the
 * same thread settings (solver.threads = T, default 1: the element loop; the BLAS as solve.c sets it).
 * Measured per run: the whole path's wall time (ds_case_run), the factorisations' wall time and count
 * by kind (ds_sparse_stats: LLᵀ attempts, simplicial LDLᵀ, UMFPACK LU, MUMPS LDLᵀ; symbolic analyses
 * included in the first), the solves' wall time, and per converged step (read off the run's log
 * stream: each "step" line is written right after the step is committed) the same counters, so that
 * the window's steps give the time per factorisation there.
 * Table: medians over the repetitions of the path time, of the factorisation and solve totals, the
 * mean time per factorisation by kind over the path and over the window, and the median over the
 * window's steps of (factorisation time in the step / factorisations in the step) - the "time per
 * Newton iteration's factorisation" - with the embedded / petsc ratios. The histories are compared
 * too (largest relative difference of lambda and of the first monitor, neg_eig per step), so that the
 * two runs are known to have followed the same path. The load average is printed before and after.
 */
#define _GNU_SOURCE /* fopencookie */
#include "benchutil.h"
#include "app/case.h"
#include "solve/problem.h"
#include "solve/sparse.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define MAXSTEP 2000
#define MAXREP 20

typedef struct snap {
  int step;
  double t;                    /* wall since the start of the run */
  int calls;                   /* factorize + inertia calls */
  int n[DS_SPARSE_NKIND];
  double w[DS_SPARSE_NKIND];
  double wsolve;
} snap;

typedef struct run {
  double wall, cpu, hist_lambda[MAXSTEP], hist_mon[MAXSTEP], hist_V[MAXSTEP];
  int hist_neg[MAXSTEP], nhist;
  snap s[MAXSTEP + 1]; /* s[0]: the start */
  int ns;
  ds_sparse_stats end;
  int rc;
} run;

/* the log stream: lines are collected; after each "step" line the model's counters are read */
typedef struct watch {
  ds_case *c;
  run *r;
  double t0;
  char line[4096];
  size_t len;
} watch;

static void take(watch *w, snap *s)
{
  ds_sparse_stats st;
  const ds_problem *pb = ds_case_problem(w->c);
  ds_sparse_stats_get(pb->ops->matrix(pb->data), &st);
  s->t = bench_wall() - w->t0;
  s->calls = st.n_factorize + st.n_inertia;
  for (int k = 0; k < DS_SPARSE_NKIND; k++) {
    s->n[k] = st.n_factor[k];
    s->w[k] = st.wall_factor[k];
  }
  s->wsolve = st.wall_solve;
}

static ssize_t watch_write(void *cookie, const char *buf, size_t size)
{
  watch *w = cookie;
  for (size_t i = 0; i < size; i++) {
    if (buf[i] != '\n') {
      if (w->len + 1 < sizeof w->line)
        w->line[w->len++] = buf[i];
      continue;
    }
    w->line[w->len] = '\0';
    int step;
    if (sscanf(w->line, "deshell: step %d", &step) == 1 && w->r->ns < MAXSTEP) {
      snap *s = &w->r->s[++w->r->ns];
      take(w, s);
      s->step = step;
    }
    w->len = 0;
  }
  return (ssize_t)size;
}

typedef struct scene {
  const char *name, *path;
  const char *sets[12];
  int nset;
  double wlo, whi;  /* window in V [V] (0, 0: none) */
  const char *mon;  /* monitor column compared */
} scene;

static const scene SCENES[] = {
    {"hemisphere", "cases/hemisphere.ini", {"solver.stop_critical=1"}, 1, 0, 0, "ur_P1"},
    {"wrinkling",
     "cases/wrinkling.ini",
     {"geometry.t=0.00025", "material.density=1050", "material.mu1=9000", "material.mu2=17810",
      "mesh.options=set.h=0.0045 set.hf=0.002", "load.V=2875", "load.stage_steps=1,2,23"},
     7,
     2100,
     2800,
     "uz_center"},
};

/* history.csv of dir: lambda, V, monitor column mon, neg_eig per row */
static int read_history(const char *dir, const char *mon, run *r)
{
  char path[700], line[8192];
  snprintf(path, sizeof path, "%s/history.csv", dir);
  FILE *f = fopen(path, "r");
  if (!f)
    return -1;
  int cl = -1, cv = -1, cm = -1, cn = -1, col = 0;
  if (!fgets(line, sizeof line, f)) {
    fclose(f);
    return -1;
  }
  for (char *tok = strtok(line, ",\n"); tok; tok = strtok(NULL, ",\n"), col++) {
    if (!strcmp(tok, "lambda"))
      cl = col;
    if (!strcmp(tok, "V"))
      cv = col;
    if (!strcmp(tok, mon))
      cm = col;
    if (!strcmp(tok, "neg_eig"))
      cn = col;
  }
  r->nhist = 0;
  while (fgets(line, sizeof line, f) && r->nhist < MAXSTEP) {
    col = 0;
    for (char *tok = strtok(line, ",\n"); tok; tok = strtok(NULL, ",\n"), col++) {
      double v = atof(tok);
      if (col == cl)
        r->hist_lambda[r->nhist] = v;
      if (col == cv)
        r->hist_V[r->nhist] = v;
      if (col == cm)
        r->hist_mon[r->nhist] = v;
      if (col == cn)
        r->hist_neg[r->nhist] = (int)v;
    }
    r->nhist++;
  }
  fclose(f);
  return cl >= 0 && cv >= 0 && cm >= 0 && cn >= 0 ? 0 : -1;
}

static int run_scene(const scene *sc, const char *backend, int threads, const char *outdir, run *r)
{
  memset(r, 0, sizeof *r);
  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx))
    return -1;
  const char *sets[16];
  char be[64], th[64];
  int ns = 0;
  for (int i = 0; i < sc->nset; i++)
    sets[ns++] = sc->sets[i];
  snprintf(be, sizeof be, "solver.backend=%s", backend);
  snprintf(th, sizeof th, "solver.threads=%d", threads);
  sets[ns++] = be;
  sets[ns++] = th;
  sets[ns++] = "output.checkpoint=off";
  ds_case *c = NULL;
  int rc = ds_case_load(ctx, sc->path, ns, sets, &c);
  if (rc) {
    fprintf(stderr, "backend_bench: %s: %s\n", sc->path, ds_ctx_message(ctx));
    ds_ctx_destroy(&ctx);
    return rc;
  }
  watch w = {c, r, 0, "", 0};
  cookie_io_functions_t io = {NULL, watch_write, NULL, NULL};
  FILE *log = fopencookie(&w, "w", io);
  if (!log) {
    ds_case_destroy(&c);
    ds_ctx_destroy(&ctx);
    return -1;
  }
  setvbuf(log, NULL, _IOLBF, 0);
  ds_ctx_set_log(ctx, log);
  ds_ctx_set_verbosity(ctx, DS_LOG_INFO);
  w.t0 = bench_wall();
  take(&w, &r->s[0]);
  const double c0 = bench_cpu_process();
  rc = ds_case_run(ctx, c, outdir, 0);
  r->wall = bench_wall() - w.t0;
  r->cpu = bench_cpu_process() - c0;
  fflush(log);
  const ds_problem *pb = ds_case_problem(c);
  ds_sparse_stats_get(pb->ops->matrix(pb->data), &r->end);
  ds_ctx_set_log(ctx, stderr);
  fclose(log);
  if (rc)
    fprintf(stderr, "backend_bench: %s (%s): run ended with %d: %s\n", sc->name, backend, rc, ds_ctx_message(ctx));
  r->rc = rc;
  ds_case_destroy(&c);
  ds_ctx_destroy(&ctx);
  if (read_history(outdir, sc->mon, r))
    fprintf(stderr, "backend_bench: %s/history.csv unreadable\n", outdir);
  return 0;
}

static double sumw(const snap *s)
{
  double t = 0;
  for (int k = 0; k < DS_SPARSE_NKIND; k++)
    t += s->w[k];
  return t;
}

/* the V of converged step `step` (history row step-1) */
static double step_V(const run *r, int step)
{
  return step >= 1 && step <= r->nhist ? r->hist_V[step - 1] : NAN;
}

typedef struct figures {
  double wall, cpu, nsolve, factor, solve, per_factor_window_median, per_kind[DS_SPARSE_NKIND], per_kind_window[DS_SPARSE_NKIND];
  int n_kind[DS_SPARSE_NKIND], n_kind_window[DS_SPARSE_NKIND], calls, steps, window_steps;
} figures;

static void figures_of(const scene *sc, const run *r, figures *f)
{
  memset(f, 0, sizeof *f);
  const snap *e = &r->s[r->ns];
  f->wall = r->wall;
  f->cpu = r->cpu;
  f->nsolve = r->end.n_solve;
  f->factor = sumw(e);
  f->solve = e->wsolve;
  f->calls = e->calls;
  f->steps = r->ns;
  for (int k = 0; k < DS_SPARSE_NKIND; k++) {
    f->n_kind[k] = r->end.n_factor[k];
    f->per_kind[k] = r->end.n_factor[k] ? r->end.wall_factor[k] / r->end.n_factor[k] : NAN;
  }
  double per[MAXSTEP], wk[DS_SPARSE_NKIND] = {0};
  int np = 0;
  for (int i = 1; i <= r->ns; i++) {
    const double V = step_V(r, r->s[i].step);
    const int in = sc->whi > sc->wlo ? (V >= sc->wlo && V <= sc->whi) : 1;
    if (!in)
      continue;
    const int dc = r->s[i].calls - r->s[i - 1].calls;
    if (dc > 0)
      per[np++] = (sumw(&r->s[i]) - sumw(&r->s[i - 1])) / dc;
    for (int k = 0; k < DS_SPARSE_NKIND; k++) {
      f->n_kind_window[k] += r->s[i].n[k] - r->s[i - 1].n[k];
      wk[k] += r->s[i].w[k] - r->s[i - 1].w[k];
    }
    f->window_steps++;
  }
  for (int k = 0; k < DS_SPARSE_NKIND; k++)
    f->per_kind_window[k] = f->n_kind_window[k] ? wk[k] / f->n_kind_window[k] : NAN;
  f->per_factor_window_median = np ? bench_median(per, np) : NAN;
}

static void loadavg(char *buf, size_t n)
{
  FILE *f = fopen("/proc/loadavg", "r");
  buf[0] = '\0';
  if (f) {
    if (!fgets(buf, (int)n, f))
      buf[0] = '\0';
    fclose(f);
  }
  buf[strcspn(buf, "\n")] = '\0';
}

int main(int argc, char **argv)
{
  int reps = 3, threads = 1;
  const char *which = "all", *csv = NULL;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--reps") && i + 1 < argc)
      reps = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--scene") && i + 1 < argc)
      which = argv[++i];
    else if (!strcmp(argv[i], "--threads") && i + 1 < argc)
      threads = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--csv") && i + 1 < argc)
      csv = argv[++i];
    else {
      fprintf(stderr, "usage: backend_bench [--reps N] [--scene hemisphere|wrinkling|all] [--threads T] [--csv FILE]\n");
      return 2;
    }
  }
  if (reps < 1 || reps > MAXREP)
    reps = 3;
  char la[128], dir[] = "/tmp/backend_bench.XXXXXX";
  if (!mkdtemp(dir)) {
    perror("mkdtemp");
    return 1;
  }
  char blas[512];
  loadavg(la, sizeof la);
  printf("backend_bench: %d repetitions, solver.threads = %d, load average %s\nBLAS: %s\n", reps, threads, la,
         ds_sparse_blas_info(blas, sizeof blas));
  FILE *fc = csv ? fopen(csv, "w") : NULL;
  if (fc)
    fprintf(fc, "scene,backend,rep,wall_s,cpu_s,factor_s,solve_s,calls,steps,per_factor_window_median_s,n_llt,n_ldlt,n_lu,"
                "n_mumps,mean_llt_s,mean_ldlt_s,mean_lu_s,mean_mumps_s,window_mean_lu_s,window_mean_mumps_s\n");
  static run R[2];
  for (size_t si = 0; si < sizeof SCENES / sizeof SCENES[0]; si++) {
    const scene *sc = &SCENES[si];
    if (strcmp(which, "all") && strcmp(which, sc->name))
      continue;
    static figures F[2][MAXREP];
    double dl = 0, dm = 0;
    int negdiff = 0, rowdiff = 0;
    char ext[160] = "";
    for (int rep = 0; rep < reps; rep++)
      for (int o = 0; o < 2; o++) {
        const int b = rep % 2 ? 1 - o : o; /* embedded, petsc, then petsc, embedded, ... */
        const char *bn = b ? "petsc" : "embedded";
        char out[600];
        snprintf(out, sizeof out, "%s/%s_%s", dir, sc->name, bn);
        if (run_scene(sc, bn, threads, out, &R[b])) {
          fprintf(stderr, "backend_bench: %s with %s failed to start\n", sc->name, bn);
          return 1;
        }
        figures_of(sc, &R[b], &F[b][rep]);
        if (b)
          snprintf(ext, sizeof ext, "%s", R[1].end.ext_info);
        printf("  %s %-8s rep %d: %7.2f s (CPU %7.2f s), factor %6.2f s (%d), solve %5.2f s (%.0f), %d steps%s\n",
               sc->name, bn, rep + 1, F[b][rep].wall, F[b][rep].cpu, F[b][rep].factor, F[b][rep].calls,
               F[b][rep].solve, F[b][rep].nsolve, F[b][rep].steps,
               R[b].rc ? " (run ended with an error)" : "");
        fflush(stdout);
        if (fc) {
          const figures *f = &F[b][rep];
          fprintf(fc, "%s,%s,%d,%.6f,%.6f,%.6f,%.6f,%d,%d,%.6g,%d,%d,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", sc->name,
                  bn, rep + 1, f->wall, f->cpu, f->factor, f->solve, f->calls, f->steps, f->per_factor_window_median,
                  f->n_kind[1], f->n_kind[2], f->n_kind[3], f->n_kind[4], f->per_kind[1], f->per_kind[2],
                  f->per_kind[3], f->per_kind[4], f->per_kind_window[3], f->per_kind_window[4]);
        }
      }
    /* the two last runs followed the same path? */
    rowdiff = R[0].nhist != R[1].nhist;
    for (int i = 0; i < R[0].nhist && i < R[1].nhist; i++) {
      double ml = fmax(fabs(R[0].hist_lambda[i]), 1e-300), mm = 0;
      for (int j = 0; j < R[0].nhist; j++)
        mm = fmax(mm, fabs(R[0].hist_mon[j]));
      dl = fmax(dl, fabs(R[0].hist_lambda[i] - R[1].hist_lambda[i]) / ml);
      dm = fmax(dm, fabs(R[0].hist_mon[i] - R[1].hist_mon[i]) / fmax(mm, 1e-300));
      negdiff += R[0].hist_neg[i] != R[1].hist_neg[i];
    }
    /* medians over the repetitions */
    double med[2][9];
    for (int b = 0; b < 2; b++) {
      double v[9][MAXREP];
      for (int rep = 0; rep < reps; rep++) {
        const figures *f = &F[b][rep];
        v[0][rep] = f->wall;
        v[1][rep] = f->factor;
        v[2][rep] = f->solve;
        v[3][rep] = f->per_factor_window_median;
        v[4][rep] = b ? f->per_kind[4] : f->per_kind[3];
        v[5][rep] = b ? f->per_kind_window[4] : f->per_kind_window[3];
        v[6][rep] = b ? NAN : f->per_kind[1];
        v[7][rep] = f->factor / f->calls;
        v[8][rep] = f->cpu;
      }
      for (int q = 0; q < 9; q++)
        med[b][q] = bench_median(v[q], reps);
    }
    const figures *f0 = &F[0][reps - 1], *f1 = &F[1][reps - 1];
    printf("\n%s (%s): %d steps (%d in the window%s), %s\n", sc->name, sc->path, f0->steps, f0->window_steps,
           sc->whi > sc->wlo ? "" : ": the whole path", ext);
    printf("  factorisations: embedded %d calls = %d LLT attempts + %d LDLT + %d LU (window: %d LLT, %d LDLT, %d LU); "
           "petsc %d calls = %d MUMPS\n",
           f0->calls, f0->n_kind[1], f0->n_kind[2], f0->n_kind[3], f0->n_kind_window[1], f0->n_kind_window[2],
           f0->n_kind_window[3], f1->calls, f1->n_kind[4]);
    printf("  same path: %s rows, lambda within %.1e, %s within %.1e, neg_eig differs in %d rows\n",
           rowdiff ? "DIFFERENT" : "same", dl, sc->mon, dm, negdiff);
    printf("  %-46s %12s %12s %8s\n", "median over repetitions", "embedded", "petsc", "ratio");
    const char *names[9] = {"whole path [s]",
                            "factorisations, total [s]",
                            "solves, total [s]",
                            "per factorisation, window, median/step [ms]",
                            "UMFPACK LU / MUMPS LDLT, mean, path [ms]",
                            "UMFPACK LU / MUMPS LDLT, mean, window [ms]",
                            "CHOLMOD LLT attempt, mean, path [ms]",
                            "per factorisation call, path [ms]",
                            "whole path, CPU time of the process [s]"};
    for (int q = 0; q < 9; q++) {
      const double s = q >= 3 && q < 8 ? 1e3 : 1.0;
      if (q == 6)
        printf("  %-46s %12.2f %12s %8s\n", names[q], s * med[0][q], "-", "");
      else
        printf("  %-46s %12.2f %12.2f %8.2f\n", names[q], s * med[0][q], s * med[1][q], med[0][q] / med[1][q]);
    }
    printf("\n");
  }
  loadavg(la, sizeof la);
  printf("load average after: %s\n", la);
  if (fc)
    fclose(fc);
  char cmd[700];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  if (system(cmd) != 0)
    fprintf(stderr, "backend_bench: could not remove %s\n", dir);
  return 0;
}
