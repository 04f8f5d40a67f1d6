/* bench/side_bench.c: the plane-strain sector as a user runs it: deshell's shell, deshell's 3D solid and a DOLFINx Taylor-Hood 3D solid as whole processes, alternated, against `deshell reference sector` (a benchmark, not a test).
 *
 * Usage: side_bench [--bin DESHELL] [--cases DIR] [--reps N] [--python PY] [--no-dolfinx] [--quick]
 *   (from the source tree; --bin defaults to the deshell next to this program; about 3-6 min on 2 cores
 *   with the defaults, --quick ~1 min)
 *
 * Scene: cases/arc_planestrain.ini (neo-Hooke, coupled field, 25 kV). Exact values: `deshell reference
 * sector` (semi-analytic 3D). Measured: the roller displacement ux_edge and the apex displacement uy_apex
 * of the material midsurface; the opening-angle ratio w from them by the circle relations of
 * bench/sector_bench.c; errors |(w - 1) - (omega - 1)| / |omega - 1| ("angle") and the larger relative
 * error of ux_edge, uy_apex ("disp").
 *
 * Runs, each a separate process, one after the other in every repetition (so all see the same load),
 * medians of --reps (default 3; the shell 3 times as often):
 *   shell     `deshell run` of the fastest setting reaching 1e-3 (bench/sector_bench.c: K=2 KE=2 k=3 nx=2,
 *             1 step, qdeg 7, nxi 3, no inertia check), history + HDF5 + XDMF written: process CPU time
 *   3D        `deshell run ... --set model.solid=3d` (Taylor-Hood P2/P1/P2 tetrahedra, UMFPACK) on nx cells x
 *             layers through the thickness: process CPU time; and its solve alone, the same scene loaded in
 *             this process (ds_case_load, not timed) and run (ds_case_run: load path and output, CPU time
 *             of the thread, one OpenMP and one OpenBLAS thread)
 *   DOLFINx   bench/dolfinx_sector.py, the same body, supports, law and field in DOLFINx 0.5 (Taylor-Hood
 *             P2/P1/P2, MUMPS): its solve alone (process CPU of the load steps), its Python import and
 *             its form compilation (cached by FFCx after the first run) reported separately
 * Every process runs single-threaded (OMP_NUM_THREADS = OPENBLAS_NUM_THREADS = 1 in its environment,
 * solver.threads = 1), so CPU times compare work on one core. The last lines give the ratios asked for:
 * the cheapest 3D run that reaches 1e-3 in the opening angle (its solve alone, for DOLFINx; the whole
 * process and its solve, for deshell's solid) against the shell as a whole process.
 */
#include "benchutil.h"
#include "app/case.h"
#include "core/ctx.h"
#include "io/output.h"
#include "solve/sparse.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define MAXREP 32
#define MAXARG 48

static const double R0 = 0.02, A0 = 0.01; /* scene: midsurface radius, half chord */

static double omega_of(double ux, double uy)
{
  const double T0 = asin(A0 / R0);
  const double c = R0 * sin(T0) + 0.5 * ux, s = uy + R0 * (1 - cos(T0));
  return 2 * atan(s / c) / T0;
}

/* Run argv with stdout to out_path (or /dev/null) and stderr to err_path (or /dev/null), one thread of
 * OpenMP and OpenBLAS; process CPU [s] and wall [s]. Returns the exit status, -1 if it did not exit. */
static int run(char *const argv[], const char *out_path, const char *err_path, double *cpu, double *wall)
{
  const double t0 = bench_wall();
  pid_t pid = fork();
  if (pid < 0)
    return -1;
  if (pid == 0) {
    int o = open(out_path ? out_path : "/dev/null", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int e = open(err_path ? err_path : "/dev/null", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o >= 0)
      dup2(o, 1);
    if (e >= 0)
      dup2(e, 2);
    setenv("OMP_NUM_THREADS", "1", 1);
    setenv("OPENBLAS_NUM_THREADS", "1", 1);
    execv(argv[0], argv);
    _exit(127);
  }
  int st = 0;
  struct rusage ru;
  while (wait4(pid, &st, 0, &ru) < 0)
    if (errno != EINTR)
      return -1;
  *wall = bench_wall() - t0;
  *cpu = (double)ru.ru_utime.tv_sec + (double)ru.ru_stime.tv_sec + 1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* The 3D scene's solve alone in this process: ds_case_run's CPU time on this thread (the load is not timed;
 * with solver.threads = 1 and one OpenBLAS thread all its work runs here, and idle threads of this process
 * do not count). */
static double solid_solve_cpu(const char *casefile, int nx, int layers, int steps, const char *outdir)
{
  char a[5][64];
  const char *sets[5] = {a[0], a[1], a[2], a[3], a[4]};
  snprintf(a[0], 64, "model.solid=3d");
  snprintf(a[1], 64, "mesh.nx=%d", nx);
  snprintf(a[2], 64, "model.layers=%d", layers);
  snprintf(a[3], 64, "solver.steps=%d", steps);
  snprintf(a[4], 64, "solver.threads=1");
  ds_ctx *ctx = NULL;
  ds_case *c = NULL;
  if (ds_ctx_create(&ctx) != DS_OK)
    return NAN;
  ds_ctx_set_verbosity(ctx, DS_LOG_QUIET);
  double t = NAN;
  if (ds_case_load(ctx, casefile, 5, sets, &c) == DS_OK) {
    const double c0 = bench_cpu_thread();
    if (ds_case_run(ctx, c, outdir, 0) == DS_OK)
      t = bench_cpu_thread() - c0;
  }
  ds_case_destroy(&c);
  ds_output_remove(outdir);
  ds_ctx_destroy(&ctx);
  return t;
}

/* "key = value" from `deshell reference sector`'s output */
static double ref_value(const char *text, const char *key)
{
  size_t n = strlen(key);
  for (const char *l = text; l && *l; l = strchr(l, '\n') ? strchr(l, '\n') + 1 : NULL)
    if (!strncmp(l, key, n) && !strncmp(l + n, " = ", 3))
      return atof(l + n + 3);
  return NAN;
}

static char *slurp(const char *path)
{
  FILE *f = fopen(path, "rb");
  if (!f)
    return NULL;
  char *buf = malloc(1 << 20);
  size_t n = buf ? fread(buf, 1, (1 << 20) - 1, f) : 0;
  fclose(f);
  if (buf)
    buf[n] = '\0';
  return buf;
}

/* ux_edge and uy_apex of the last history row */
static int history_last(const char *dir, double *ux, double *uy)
{
  char p[512], line[8192], head[8192] = "", last[8192] = "";
  snprintf(p, sizeof p, "%s/history.csv", dir);
  FILE *f = fopen(p, "r");
  *ux = *uy = NAN;
  if (!f)
    return -1;
  if (fgets(head, sizeof head, f))
    while (fgets(line, sizeof line, f))
      memcpy(last, line, sizeof line);
  fclose(f);
  char *sh = NULL, *sl = NULL;
  for (char *h = strtok_r(head, ",\n", &sh), *v = strtok_r(last, ",\n", &sl); h && v;
       h = strtok_r(NULL, ",\n", &sh), v = strtok_r(NULL, ",\n", &sl)) {
    if (!strcmp(h, "ux_edge"))
      *ux = atof(v);
    if (!strcmp(h, "uy_apex"))
      *uy = atof(v);
  }
  return isfinite(*ux) && isfinite(*uy) ? 0 : -1;
}

/* a number after "key": in a JSON line */
static double json_num(const char *s, const char *key)
{
  char k[64];
  snprintf(k, sizeof k, "\"%s\": ", key);
  const char *p = s ? strstr(s, k) : NULL;
  return p ? atof(p + strlen(k)) : NAN;
}

typedef struct {
  char label[64];
  int kind; /* 0 shell, 1 deshell 3D, 2 DOLFINx */
  int nx, layers, steps;
  double cpu[MAXREP], wall[MAXREP], solve[MAXREP], imp[MAXREP], jit[MAXREP];
  int n, failed, dofs, newton;
  double ux, uy;
} entry;

static void default_bin(char *buf, size_t n)
{
  char exe[3072];
  ssize_t l = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (l <= 0) {
    snprintf(buf, n, "build/deshell");
    return;
  }
  exe[l] = '\0';
  char *slash = strrchr(exe, '/');
  if (slash)
    *slash = '\0';
  snprintf(buf, n, "%s/deshell", exe);
}

int main(int argc, char **argv)
{
  char bin[4096];
  default_bin(bin, sizeof bin);
  const char *cases = "cases", *python = "/usr/bin/python3";
  int reps = 3, dolfinx = 1, quick = 0;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--bin") && i + 1 < argc)
      snprintf(bin, sizeof bin, "%s", argv[++i]);
    else if (!strcmp(argv[i], "--cases") && i + 1 < argc)
      cases = argv[++i];
    else if (!strcmp(argv[i], "--reps") && i + 1 < argc)
      reps = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--python") && i + 1 < argc)
      python = argv[++i];
    else if (!strcmp(argv[i], "--no-dolfinx"))
      dolfinx = 0;
    else if (!strcmp(argv[i], "--quick"))
      quick = 1;
    else {
      fprintf(stderr, "usage: side_bench [--bin DESHELL] [--cases DIR] [--reps N (1..%d)] [--python PY] "
                      "[--no-dolfinx] [--quick]\n", MAXREP / 3);
      return 2;
    }
  }
  if (reps < 1 || 3 * reps > MAXREP) {
    fprintf(stderr, "side_bench: --reps must be in 1..%d\n", MAXREP / 3);
    return 2;
  }
  ds_blas_threads bt; /* the in-process solves on one thread too */
  ds_blas_threads_init(&bt);
  ds_blas_threads_set(&bt, 1);
  char tmp[256], outdir[300], errf[300], outf[300], casefile[4096], script[4096];
  snprintf(tmp, sizeof tmp, "/tmp/deshell_side_bench_%d", (int)getpid());
  if (mkdir(tmp, 0700) != 0) {
    fprintf(stderr, "side_bench: cannot create %s\n", tmp);
    return 1;
  }
  snprintf(outdir, sizeof outdir, "%s/out", tmp);
  snprintf(errf, sizeof errf, "%s/stderr", tmp);
  snprintf(outf, sizeof outf, "%s/stdout", tmp);
  snprintf(casefile, sizeof casefile, "%s/arc_planestrain.ini", cases);
  /* bench/dolfinx_sector.py next to cases/ */
  snprintf(script, sizeof script, "%s/../bench/dolfinx_sector.py", cases);

  /* the exact values */
  double c, w;
  {
    char *av[] = {bin, "reference", "sector", NULL};
    if (run(av, outf, errf, &c, &w) != 0) {
      fprintf(stderr, "side_bench: %s reference sector failed\n", bin);
      return 1;
    }
  }
  char *reftext = slurp(outf);
  const double omega3 = ref_value(reftext, "omega"), ux3 = ref_value(reftext, "ux_edge_material"),
               uy3 = ref_value(reftext, "uy_apex_material");
  free(reftext);
  if (!(isfinite(omega3) && isfinite(ux3) && isfinite(uy3))) {
    fprintf(stderr, "side_bench: no omega / ux_edge_material / uy_apex_material in the reference's output\n");
    return 1;
  }
  if (dolfinx) {
    char *av[] = {(char *)python, "-c", "import dolfinx, dolfinx.fem.petsc, dolfinx.nls.petsc", NULL};
    if (access(script, R_OK) != 0 || run(av, NULL, NULL, &c, &w) != 0) {
      printf("DOLFINx (python3-dolfinx) not importable by %s, or %s missing: DOLFINx runs skipped\n", python, script);
      dolfinx = 0;
    }
  }

  entry e[32];
  int ne = 0;
  memset(e, 0, sizeof e);
  e[ne].kind = 0;
  snprintf(e[ne++].label, sizeof e[0].label, "shell K=2 KE=2 k=3 nx=2, 1 step");
  static const int solid[][3] = {{4, 1, 1}, {8, 1, 1}, {8, 2, 1}, {16, 2, 1}, {24, 2, 1}, {32, 2, 1}, {16, 2, 10}};
  static const int dolf[][3] = {{4, 1, 1}, {8, 1, 1}, {8, 2, 1}, {16, 2, 1}, {24, 2, 1}, {32, 2, 1}, {16, 2, 10}};
  const int nsolid = quick ? 4 : (int)(sizeof solid / sizeof solid[0]);
  for (int i = 0; i < nsolid; i++) {
    e[ne].kind = 1;
    e[ne].nx = solid[i][0], e[ne].layers = solid[i][1], e[ne].steps = solid[i][2];
    snprintf(e[ne++].label, sizeof e[0].label, "deshell 3D %d x %d, %d step%s", solid[i][0], solid[i][1], solid[i][2],
             solid[i][2] > 1 ? "s" : "");
  }
  for (int i = 0; dolfinx && i < nsolid; i++) {
    e[ne].kind = 2;
    e[ne].nx = dolf[i][0], e[ne].layers = dolf[i][1], e[ne].steps = dolf[i][2];
    snprintf(e[ne++].label, sizeof e[0].label, "DOLFINx 3D %d x %d, %d step%s", dolf[i][0], dolf[i][1], dolf[i][2],
             dolf[i][2] > 1 ? "s" : "");
  }
  double la[3];
  if (getloadavg(la, 3) < 0)
    la[0] = la[1] = la[2] = -1;
  printf("side_bench: %s; exact omega - 1 = %.10e, ux_edge = %.10e, uy_apex = %.10e; %d repetitions; load %.2f %.2f "
         "%.2f\n", bin, omega3 - 1, ux3, uy3, reps, la[0], la[1], la[2]);
  fflush(stdout);

  for (int r = 0; r < reps; r++)
    for (int k = 0; k < ne; k++) {
      entry *x = &e[k];
      const int times = x->kind == 0 ? 3 : 1;
      for (int t = 0; t < times && !x->failed; t++) {
        char a[MAXARG][128];
        char *av[MAXARG];
        int n = 0;
#define ARG(...) (snprintf(a[n], sizeof a[n], __VA_ARGS__), av[n] = a[n], n++)
        if (x->kind == 2) {
          av[n++] = (char *)python;
          av[n++] = script;
          ARG("--nt");
          ARG("%d", x->nx);
          ARG("--nr");
          ARG("%d", x->layers);
          ARG("--steps");
          ARG("%d", x->steps);
        } else {
          av[n++] = bin;
          ARG("run");
          av[n++] = casefile;
          if (x->kind == 0) {
            const char *s[] = {"model.K=2", "model.KE=2", "model.order=3", "mesh.nx=2", "solver.steps=1",
                               "model.qdeg=7", "model.nxi=3", "solver.inertia=false", "solver.threads=1"};
            for (int j = 0; j < 9; j++) {
              ARG("--set");
              ARG("%s", s[j]);
            }
            ARG("-q");
          } else {
            ARG("--set");
            ARG("model.solid=3d");
            ARG("--set");
            ARG("mesh.nx=%d", x->nx);
            ARG("--set");
            ARG("model.layers=%d", x->layers);
            ARG("--set");
            ARG("solver.steps=%d", x->steps);
            ARG("--set");
            ARG("solver.threads=1");
          }
          ARG("--out");
          av[n++] = outdir;
        }
        av[n] = NULL;
#undef ARG
        double cpu, wall;
        int st = run(av, outf, errf, &cpu, &wall);
        if (st != 0) {
          char *err = slurp(errf);
          printf("%s: exit status %d: %.300s\n", x->label, st, err ? err : "");
          free(err);
          x->failed = 1;
          break;
        }
        double ux = NAN, uy = NAN, solve = NAN, imp = NAN, jit = NAN;
        if (x->kind == 2) {
          char *o = slurp(outf);
          ux = json_num(o, "ux_edge");
          uy = json_num(o, "uy_apex");
          solve = json_num(o, "solve_cpu_s");
          imp = json_num(o, "import_s");
          jit = json_num(o, "jit_s");
          x->dofs = (int)json_num(o, "dofs");
          x->newton = (int)json_num(o, "newton");
          free(o);
        } else {
          history_last(outdir, &ux, &uy);
          if (x->kind == 1)
            solve = solid_solve_cpu(casefile, x->nx, x->layers, x->steps, outdir);
        }
        if (!(isfinite(ux) && isfinite(uy))) {
          printf("%s: no ux_edge / uy_apex\n", x->label);
          x->failed = 1;
          break;
        }
        x->ux = ux, x->uy = uy;
        x->cpu[x->n] = cpu, x->wall[x->n] = wall, x->solve[x->n] = solve, x->imp[x->n] = imp, x->jit[x->n] = jit;
        x->n++;
      }
    }
  char rm[600];
  snprintf(rm, sizeof rm, "rm -rf '%s'", tmp);
  if (system(rm) != 0)
    fprintf(stderr, "side_bench: could not remove %s\n", tmp);

  printf("%-34s %9s %9s | %9s %9s | %10s | %9s %9s\n", "run (cells x layers, steps)", "err angle", "err disp",
         "CPU [s]", "wall [s]", "solve [s]", "import", "JIT");
  printf("%-34s %9s %9s | %9s %9s | %10s | %9s %9s\n", "", "", "", "process", "process", "alone", "[s]", "[s]");
  double shell_cpu = NAN, best_solid_cpu = NAN, best_solid_solve = INFINITY, best_dolf = INFINITY;
  const char *best_solid = NULL, *best_dolf_name = NULL;
  for (int k = 0; k < ne; k++) {
    entry *x = &e[k];
    if (x->failed || x->n == 0) {
      printf("%-34s %9s\n", x->label, "failed");
      continue;
    }
    const double w1 = omega_of(x->ux, x->uy);
    const double ea = fabs((w1 - 1) - (omega3 - 1)) / fabs(omega3 - 1);
    const double ed = fmax(fabs(x->ux - ux3) / fabs(ux3), fabs(x->uy - uy3) / fabs(uy3));
    const double mc = bench_median(x->cpu, x->n), mw = bench_median(x->wall, x->n);
    const double ms = x->kind ? bench_median(x->solve, x->n) : NAN;
    printf("%-34s %9.2e %9.2e | %9.4f %9.4f |", x->label, ea, ed, x->kind == 2 ? NAN : mc, mw);
    if (x->kind == 0)
      printf(" %10s | %9s %9s\n", "", "", "");
    else if (x->kind == 1)
      printf(" %10.4f | %9s %9s\n", ms, "", "");
    else
      printf(" %10.4f | %9.2f %9.2f  (%d dofs, %d Newton)\n", ms, bench_median(x->imp, x->n),
             bench_median(x->jit, x->n), x->dofs, x->newton);
    if (x->kind == 0)
      shell_cpu = mc;
    if (x->kind == 1 && ea <= 1e-3 && ms < best_solid_solve)
      best_solid_cpu = mc, best_solid_solve = ms, best_solid = x->label;
    if (x->kind == 2 && ea <= 1e-3 && ms < best_dolf)
      best_dolf = ms, best_dolf_name = x->label;
  }
  printf("(medians; CPU = user + system of the process, one thread; DOLFINx rows: the process CPU is not shown, "
         "as it includes Python's import, and 'solve alone' is the CPU time of its load steps)\n");
  if (isfinite(shell_cpu)) {
    if (best_solid)
      printf("to 1e-3 in the opening angle: %s solves in %.3g s CPU (%.3g s as a process), the shell takes %.3g s "
             "as a process: %.0fx (%.0fx process against process)\n",
             best_solid, best_solid_solve, best_solid_cpu, shell_cpu, best_solid_solve / shell_cpu,
             best_solid_cpu / shell_cpu);
    if (best_dolf_name)
      printf("to 1e-3 in the opening angle: %s solves in %.3g s CPU (import and JIT not counted), the shell "
             "takes %.3g s as a process: %.0fx\n", best_dolf_name, best_dolf, shell_cpu, best_dolf / shell_cpu);
    printf("target: the shell >= 100x faster than the cheapest 3D run reaching 1e-3 (whole process against the 3D "
           "solve alone)\n");
  }
  return 0;
}
