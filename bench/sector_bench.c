/* bench/sector_bench.c: error against run time of the shell path on the plane-strain sector
 * (issue 7 part 5; a benchmark, not a test).
 *
 * Usage: sector_bench [--quick] [--cases DIR] [--csv FILE] [--reps N]
 *   (from the source tree; about 2-4 minutes on 2 cores, --quick ~20 s)
 *
 * cases/arc_planestrain.ini (coupled field, 25 kV, neo-Hooke) against the semi-analytic 3D sector
 * (`deshell reference sector`, runtime/app/reference.c). The measured quantity is the change of the
 * opening angle, omega - 1 = theta/Theta0 - 1 (1.04e-2 at 25 kV). The shell's opening angle is
 * recovered from its two midsurface monitors, the roller displacement ux_edge and the apex
 * displacement uy_apex, by the same circle relations the reference uses to define them
 *   R sin T0 + ux/2 = r sin(w T0),  uy + R (1 - cos T0) = r (1 - cos(w T0))
 *   =>  w T0 = 2 atan(s / c),  c = R sin T0 + ux/2,  s = uy + R (1 - cos T0)
 * (applied to the reference's material-midsurface displacements it returns omega to round-off;
 * printed as a check). Error = |(w - 1) - (omega - 1)| / |omega - 1|; the table also gives the
 * larger relative error of ux_edge and uy_apex themselves.
 *
 * Sweep: (K, K_E) in {(2,1), (2,2), (3,1), (3,2)}, k in {1, 2, 3}, cells nx in {2, 4, 8, 16} (and
 * the scene's 31), load steps in {1, 2, 4, 18}, Newton rtol in {1e-9, 1e-6}; each setting is run
 * once without output (ds_case_load + ds_solve_path, the solver statistics split assembly,
 * factorisation and solve; the settings are ranked by the CPU time of the thread, which other jobs
 * on the shared cores do not inflate, wall times are kept in the CSV); the 6 cheapest that reach 1e-3 are re-timed (median of --reps) and the
 * fastest by median is kept, then lower quadrature degrees (2k+1 .. 2k-1), fewer thickness
 * points (K+2, K+1) and no stability check (solver.inertia = false) are tried on it. For it (and for the scene as shipped) the whole `deshell run` path (ds_case_load + ds_case_run, history + HDF5 + XDMF
 * written) is then timed, median of --reps (default 7), with the breakdown
 *   setup   ds_case_load: scene file, mesh, model set-up (dofs, pattern, normals, colouring)
 *   solve   ds_solve_path: assembly (element work incl. kernels, condensation, scatter),
 *           factorisation (incl. the one symbolic analysis), triangular solves, stability (the
 *           inertia after each step), rest (recovery, commits)
 *   output  ds_case_run minus its solve: output files, monitors, history rows
 * Last, side by side: the fastest shell setting and the 3D counterpart (model.solid = 3d) on a few
 * meshes, each a whole run with output, process CPU time, interleaved; the ratio of the cheapest 3D run
 * reaching 1e-3 in the opening angle to the shell's (issue 7 part 5). Each of these runs starts after a
 * 0.2 s pause: after a multi-threaded BLAS call (UMFPACK's dtrsm in the larger 3D runs) OpenBLAS's worker
 * thread spins for ~0.13 s at a full core, which the process clock would otherwise charge to the run
 * that follows (a 12 ms shell run measured twice its own CPU time after a 3D run).
 */
#include "benchutil.h"
#include "app/case.h"
#include "mesh/mesh.h"
#include "shell/model.h"
#include "io/output.h"
#include "app/reference.h"
#include "solve/solve.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define MAXREP 32

static const double R0 = 0.02, A0 = 0.01; /* scene: midsurface radius, half chord */

/* opening-angle ratio from the two midsurface displacements */
static double omega_of(double ux, double uy)
{
  const double T0 = asin(A0 / R0);
  const double c = R0 * sin(T0) + 0.5 * ux, s = uy + R0 * (1 - cos(T0));
  return 2 * atan(s / c) / T0;
}

typedef struct setting {
  int K, KE, k, nx, steps;
  double rtol;
  int qdeg, nxi; /* 0: the defaults 2k + 2 and K + 3 */
  int noinertia; /* 1: solver.inertia = false (no stability check after each step) */
} setting;

typedef struct result {
  int rc, nfree, newton, steps_done;
  double ux, uy, err_angle, err_disp;
  double t_setup, t_solve, t_asm, t_fac, t_sol, t_stab, t_total; /* ds_case_load, ds_solve_path and its parts */
  double cpu_setup, cpu_solve; /* the same in CPU time of the thread */
} result;

static int make_sets(const setting *s, char buf[12][64], const char **sets)
{
  int n = 0;
  snprintf(buf[n], 64, "model.K=%d", s->K);
  sets[n] = buf[n], n++;
  snprintf(buf[n], 64, "model.KE=%d", s->KE);
  sets[n] = buf[n], n++;
  snprintf(buf[n], 64, "model.order=%d", s->k);
  sets[n] = buf[n], n++;
  snprintf(buf[n], 64, "mesh.nx=%d", s->nx);
  sets[n] = buf[n], n++;
  snprintf(buf[n], 64, "solver.steps=%d", s->steps);
  sets[n] = buf[n], n++;
  snprintf(buf[n], 64, "solver.rtol=%g", s->rtol);
  sets[n] = buf[n], n++;
  snprintf(buf[n], 64, "solver.threads=1");
  sets[n] = buf[n], n++;
  if (s->qdeg) {
    snprintf(buf[n], 64, "model.qdeg=%d", s->qdeg);
    sets[n] = buf[n], n++;
  }
  if (s->nxi) {
    snprintf(buf[n], 64, "model.nxi=%d", s->nxi);
    sets[n] = buf[n], n++;
  }
  if (s->noinertia) {
    snprintf(buf[n], 64, "solver.inertia=false");
    sets[n] = buf[n], n++;
  }
  return n;
}

/* the load path without output: accuracy and the solver's breakdown */
static void run_solve(ds_ctx *ctx, const char *path, const setting *s, double omega3, double ux3, double uy3,
                      result *r)
{
  char buf[12][64];
  const char *sets[12];
  const int n = make_sets(s, buf, sets);
  memset(r, 0, sizeof *r);
  ds_case *c = NULL;
  double t0 = bench_wall(), c0 = bench_cpu_thread();
  r->rc = ds_case_load(ctx, path, n, sets, &c);
  double t1 = bench_wall(), c1 = bench_cpu_thread();
  r->t_setup = t1 - t0;
  r->cpu_setup = c1 - c0;
  if (r->rc) {
    ds_case_destroy(&c);
    return;
  }
  ds_model *m = ds_case_model(c);
  r->nfree = ds_model_nfree(m);
  ds_solve_stats st;
  memset(&st, 0, sizeof st);
  r->rc = ds_solve_path(ctx, ds_case_problem(c), ds_case_solver_opts(c), NULL, NULL, &st);
  r->t_solve = bench_wall() - t1;
  r->cpu_solve = bench_cpu_thread() - c1;
  r->t_asm = st.wall_assemble;
  r->t_fac = st.wall_factor;
  r->t_sol = st.wall_solve;
  r->t_stab = st.wall_stability;
  r->newton = st.newton_total;
  r->steps_done = st.steps;
  if (!r->rc) {
    /* the scene's monitors: ux_edge = mean u_x of the edge "right", uy_apex = u_y at the apex */
    const double apex[3] = {0, R0, 0.005};
    r->rc = ds_problem_node_value(ctx, ds_case_problem(c), ds_mesh_nearest_node(ds_case_mesh(c), apex), DS_COMP_UY, &r->uy);
    const ds_mesh_label *right = ds_mesh_label_find(ds_case_mesh(c), "right");
    if (!r->rc)
      r->rc = right ? ds_problem_edge_value(ctx, ds_case_problem(c), right, DS_COMP_UX, &r->ux, NULL) : DS_ERR_INPUT;
  }
  if (!r->rc) {
    const double w = omega_of(r->ux, r->uy);
    r->err_angle = fabs((w - 1) - (omega3 - 1)) / fabs(omega3 - 1);
    r->err_disp = fmax(fabs(r->ux - ux3) / fabs(ux3), fabs(r->uy - uy3) / fabs(uy3));
  }
  ds_case_destroy(&c);
}

/* the whole `deshell run` path with output: setup, run (solve + output), medians of reps */
static void run_full(ds_ctx *ctx, const char *path, const setting *s, int reps, double *setup, double *run,
                     double *total)
{
  char buf[12][64];
  const char *sets[12];
  const int n = make_sets(s, buf, sets);
  char out[256];
  snprintf(out, sizeof out, "/tmp/deshell_sector_bench_%d", (int)getpid());
  double ts[MAXREP], tr[MAXREP], tt[MAXREP];
  for (int i = 0; i < reps; i++) {
    ds_case *c = NULL;
    double t0 = bench_wall();
    int rc = ds_case_load(ctx, path, n, sets, &c);
    double t1 = bench_wall();
    if (!rc)
      rc = ds_case_run(ctx, c, out, 0);
    double t2 = bench_wall();
    ds_case_destroy(&c);
    double t3 = bench_wall();
    if (rc) {
      fprintf(stderr, "sector_bench: run failed (%d): %s\n", rc, ds_ctx_message(ctx));
      exit(1);
    }
    ts[i] = t1 - t0;
    tr[i] = t2 - t1;
    tt[i] = t3 - t0;
  }
  ds_output_remove(out);
  *setup = bench_median(ts, reps);
  *run = bench_median(tr, reps);
  *total = bench_median(tt, reps);
}

/* Wait until an OpenBLAS worker woken by the previous run has gone to sleep (it spins ~0.13 s after its
 * last job, at a full core; measured on this machine with OpenBLAS 0.3.21), so the process CPU time of
 * the next run is its own. */
static void settle(void)
{
  struct timespec ts = {0, 200000000};
  while (nanosleep(&ts, &ts) != 0)
    ;
}

/* One whole run (ds_case_load + ds_case_run with output into a scratch directory), the shell or its 3D
 * counterpart (model.solid = 3d in sets), after settle(): process CPU and wall time, the monitors of the
 * last history row, the errors against the 3D sector. Returns 0 or the run's status. */
static int run_side(ds_ctx *ctx, const char *path, int n, const char **sets, double omega3, double ux3, double uy3,
                    double *cpu, double *wall, double *err_angle, double *err_disp)
{
  char out[256];
  snprintf(out, sizeof out, "/tmp/deshell_sector_side_%d", (int)getpid());
  ds_case *c = NULL;
  settle();
  const double c0 = bench_cpu_process(), t0 = bench_wall();
  int rc = ds_case_load(ctx, path, n, sets, &c);
  if (!rc)
    rc = ds_case_run(ctx, c, out, 0);
  ds_case_destroy(&c);
  *cpu = bench_cpu_process() - c0;
  *wall = bench_wall() - t0;
  double ux = NAN, uy = NAN;
  char p[512], line[8192], head[8192] = "", last[8192] = "";
  snprintf(p, sizeof p, "%s/history.csv", out);
  FILE *f = rc ? NULL : fopen(p, "r");
  if (f) {
    if (fgets(head, sizeof head, f))
      while (fgets(line, sizeof line, f))
        memcpy(last, line, sizeof line);
    fclose(f);
    int col = 0;
    char *sh = NULL, *sl = NULL;
    for (char *h = strtok_r(head, ",\n", &sh), *v = strtok_r(last, ",\n", &sl); h && v;
         h = strtok_r(NULL, ",\n", &sh), v = strtok_r(NULL, ",\n", &sl), col++) {
      if (!strcmp(h, "ux_edge"))
        ux = atof(v);
      if (!strcmp(h, "uy_apex"))
        uy = atof(v);
    }
  }
  ds_output_remove(out);
  if (!rc && !(isfinite(ux) && isfinite(uy)))
    rc = DS_ERR_IO;
  const double w = omega_of(ux, uy);
  *err_angle = fabs((w - 1) - (omega3 - 1)) / fabs(omega3 - 1);
  *err_disp = fmax(fabs(ux - ux3) / fabs(ux3), fabs(uy - uy3) / fabs(uy3));
  return rc;
}

int main(int argc, char **argv)
{
  int quick = 0, reps = 7;
  const char *casedir = "cases", *csv = "sector_bench.csv";
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--quick"))
      quick = 1;
    else if (!strcmp(argv[i], "--cases") && i + 1 < argc)
      casedir = argv[++i];
    else if (!strcmp(argv[i], "--csv") && i + 1 < argc)
      csv = argv[++i];
    else if (!strcmp(argv[i], "--reps") && i + 1 < argc)
      reps = atoi(argv[++i]);
    else {
      fprintf(stderr, "usage: sector_bench [--quick] [--cases DIR] [--csv FILE] [--reps N (1..%d)]\n", MAXREP);
      return 2;
    }
  }
  if (reps < 1 || reps > MAXREP) {
    fprintf(stderr, "sector_bench: --reps must be in 1..%d\n", MAXREP);
    return 2;
  }
  char path[4096];
  snprintf(path, sizeof path, "%s/arc_planestrain.ini", casedir);
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  ds_ctx_set_verbosity(ctx, DS_LOG_QUIET);
  /* the exact 3D sector, timed */
  ds_sector_in in;
  ds_sector_out o;
  memset(&in, 0, sizeof in);
  const double prm[1] = {1e5};
  int rc = ds_reference_material_init(ctx, &in.mat, "neohooke", prm, 4e-11);
  in.R = R0;
  in.t = 1e-3;
  in.a_half = A0;
  in.V = 25000;
  in.efield = DS_REF_COUPLED;
  double tref[MAXREP];
  for (int i = 0; i < reps && !rc; i++) {
    double t0 = bench_wall();
    rc = ds_reference_sector(ctx, &in, &o);
    tref[i] = bench_wall() - t0;
  }
  if (rc) {
    fprintf(stderr, "sector_bench: reference failed: %s\n", ds_ctx_message(ctx));
    return 1;
  }
  const double omega3 = o.omega, ux3 = o.ux_edge_material, uy3 = o.uy_apex_material;
  printf("3D sector (semi-analytic, %.2g s): omega - 1 = %.10e; from its material-midsurface displacements: %.10e "
         "(check)\n\n",
         bench_median(tref, reps), omega3 - 1, omega_of(ux3, uy3) - 1);

  const int KK[4][2] = {{2, 1}, {2, 2}, {3, 1}, {3, 2}};
  const int ks[3] = {1, 2, 3}, nxs[5] = {2, 4, 8, 16, 31}, steps[4] = {1, 2, 4, 18};
  const double rtols[2] = {1e-9, 1e-6};
  FILE *f = fopen(csv, "w");
  if (!f) {
    fprintf(stderr, "sector_bench: cannot write %s\n", csv);
    return 1;
  }
  fprintf(f, "K,KE,k,nx,steps,rtol,status,nfree,newton,setup_s,solve_s,assemble_s,factor_s,trisolve_s,"
             "err_angle,err_disp,cpu_setup_s,cpu_solve_s\n");
  setting cand[512];
  double cand_t[512];
  int ncand = 0, nrun = 0;
  for (int a = 0; a < 4; a++)
    for (int b = 0; b < 3; b++)
      for (int c = 0; c < 5; c++)
        for (int d = 0; d < 4; d++)
          for (int e = 0; e < 2; e++) {
            if (quick && (ks[b] == 3 || nxs[c] > 8 || KK[a][0] == 2 || e == 1))
              continue;
            if (nxs[c] == 31 && !(steps[d] == 18 && e == 0))
              continue; /* the shipped mesh: only as shipped */
            setting s = {KK[a][0], KK[a][1], ks[b], nxs[c], steps[d], rtols[e], 0, 0, 0};
            result r;
            run_solve(ctx, path, &s, omega3, ux3, uy3, &r);
            nrun++;
            const double t = r.cpu_setup + r.cpu_solve;
            fprintf(f, "%d,%d,%d,%d,%d,%g,%d,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", s.K, s.KE, s.k,
                    s.nx, s.steps, s.rtol, r.rc, r.nfree, r.newton, r.t_setup, r.t_solve, r.t_asm, r.t_fac, r.t_sol,
                    r.rc ? NAN : r.err_angle, r.rc ? NAN : r.err_disp, r.cpu_setup, r.cpu_solve);
            if (!r.rc && r.err_angle <= 1e-3 && ncand < 512) {
              cand[ncand] = s;
              cand_t[ncand++] = t;
            }
          }
  fclose(f);
  printf("%d settings swept (one run each, no output; %s), %d reach 1e-3\n", nrun, csv, ncand);
  if (!ncand) {
    printf("no setting reached 1e-3\n");
    return 1;
  }
  /* the 6 cheapest single runs that reach 1e-3, re-timed (setup + solve, median of reps): the
   * fastest by median */
  setting best = cand[0];
  double best_t = INFINITY;
  printf("%-40s %9s %10s %10s   (CPU time of setup + load path)\n", "candidate", "err", "1 run [s]", "median [s]");
  for (int pick = 0; pick < 6 && pick < ncand; pick++) {
    int j = -1;
    for (int i = 0; i < ncand; i++)
      if (cand_t[i] >= 0 && (j < 0 || cand_t[i] < cand_t[j]))
        j = i;
    double tm[MAXREP], err = NAN;
    for (int rr = 0; rr < reps; rr++) {
      result r;
      run_solve(ctx, path, &cand[j], omega3, ux3, uy3, &r);
      tm[rr] = r.cpu_setup + r.cpu_solve;
      err = r.err_angle;
    }
    const double med = bench_median(tm, reps);
    char lab[96];
    snprintf(lab, sizeof lab, "K=%d KE=%d k=%d nx=%d steps=%d rtol=%g", cand[j].K, cand[j].KE, cand[j].k, cand[j].nx,
             cand[j].steps, cand[j].rtol);
    printf("%-40s %9.2e %10.4f %10.4f\n", lab, err, cand_t[j], med);
    if (med < best_t) {
      best_t = med;
      best = cand[j];
    }
    cand_t[j] = -1; /* taken */
  }
  /* then the quadrature degree and the thickness points of the fastest: lower than the defaults
   * where the error stays below 1e-3 */
  {
    const setting b0 = best;
    for (int qd = 2 * b0.k + 2; qd >= 2 * b0.k - 1; qd--)
      for (int nx = b0.K + 3; nx >= b0.K + 1; nx--) {
        setting s = b0;
        s.qdeg = qd == 2 * b0.k + 2 ? 0 : qd;
        s.nxi = nx == b0.K + 3 ? 0 : nx;
        if (!s.qdeg && !s.nxi)
          continue;
        double tm[MAXREP], err = NAN;
        int bad = 0;
        for (int rr = 0; rr < reps && !bad; rr++) {
          result r;
          run_solve(ctx, path, &s, omega3, ux3, uy3, &r);
          bad = r.rc != 0;
          tm[rr] = r.cpu_setup + r.cpu_solve;
          err = r.err_angle;
        }
        if (bad)
          continue;
        const double med = bench_median(tm, reps);
        char lab[96];
        snprintf(lab, sizeof lab, "  + qdeg=%d nxi=%d", qd, nx);
        printf("%-40s %9.2e %10s %10.4f\n", lab, err, "", med);
        if (err <= 1e-3 && med < best_t) {
          best_t = med;
          best = s;
        }
      }
  }
  printf("\n");
  /* and without the stability check after each step (the sector's path is monotone) */
  {
    setting s = best;
    s.noinertia = 1;
    double tm[MAXREP], err = NAN;
    for (int rr = 0; rr < reps; rr++) {
      result r;
      run_solve(ctx, path, &s, omega3, ux3, uy3, &r);
      tm[rr] = r.rc ? INFINITY : r.cpu_setup + r.cpu_solve;
      err = r.err_angle;
    }
    const double med = bench_median(tm, reps);
    printf("%-40s %9.2e %10s %10.4f\n", "  + solver.inertia=false", err, "", med);
    if (err <= 1e-3 && med < best_t) {
      best_t = med;
      best = s;
    }
  }
  printf("\n");
  const setting shipped = {2, 1, 2, 31, 18, 1e-9, 0, 0, 0};
  const setting show[2] = {best, shipped};
  char bestname[128];
  snprintf(bestname, sizeof bestname, "fastest: K=%d KE=%d k=%d nx=%d st=%d q=%d nxi=%d%s", best.K, best.KE, best.k,
           best.nx, best.steps, best.qdeg ? best.qdeg : 2 * best.k + 2, best.nxi ? best.nxi : best.K + 3,
           best.noinertia ? " noin" : "");
  const char *names[2] = {bestname, "scene as shipped (K=2 KE=1 k=2 nx=31, 18 st)"};
  printf("%-52s %6s %7s %9s | %8s %8s %8s %8s %8s %8s %8s | %8s %8s %8s | %8s\n", "setting", "dofs", "newton", "err",
         "setup", "assemble", "factor", "trisolve", "stabilty", "other", "output", "no-out", "(min)", "no-out", "total");
  printf("%-52s %6s %7s %9s | %8s %8s %8s %8s %8s %8s %8s | %8s %8s %8s | %8s\n", "", "", "", "", "wall", "wall",
         "wall", "wall", "wall", "wall", "wall", "wall", "wall", "CPU", "wall");
  for (int i = 0; i < 2; i++) {
    double as[MAXREP], fa[MAXREP], so[MAXREP], sv[MAXREP], su[MAXREP], no[MAXREP], cp[MAXREP], sb[MAXREP];
    result r;
    for (int j = 0; j < reps; j++) {
      run_solve(ctx, path, &show[i], omega3, ux3, uy3, &r);
      as[j] = r.t_asm;
      fa[j] = r.t_fac;
      so[j] = r.t_sol;
      sv[j] = r.t_solve;
      su[j] = r.t_setup;
      no[j] = r.t_setup + r.t_solve;
      cp[j] = r.cpu_setup + r.cpu_solve;
      sb[j] = r.t_stab;
    }
    double setup, run, total;
    run_full(ctx, path, &show[i], reps, &setup, &run, &total);
    const double ma = bench_median(as, reps), mf = bench_median(fa, reps), ms = bench_median(so, reps), mv = bench_median(sv, reps);
    (void)su;
    const double mno = bench_median(no, reps), mcp = bench_median(cp, reps), msb = bench_median(sb, reps);
    printf("%-52s %6d %7d %9.2e | %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f | %8.4f %8.4f %8.4f | %8.4f\n",
           names[i], r.nfree, r.newton, r.err_angle, setup, ma, mf, ms, msb, mv - ma - mf - ms - msb, run - mv, mno,
           no[0], mcp, total);
  }
  printf("(medians of %d; setup = ds_case_load, other = the rest of ds_solve_path, output = ds_case_run minus the "
         "solve; no-out = setup + solve without output (min: the fastest of the %d); total = load + run + destroy, in "
         "process: a `deshell run` process adds its start-up, bench/process_bench)\n",
         reps, reps);

  /* side by side with the 3D counterpart (model.solid = 3d: Taylor-Hood tetrahedra through the
   * thickness, UMFPACK Newton), both as whole runs with output, process CPU time, interleaved */
  {
    char bbuf[12][64];
    const char *bsets[12];
    const int bn = make_sets(&best, bbuf, bsets);
    static const int solid_mesh[][3] = {{4, 1, 1}, {8, 1, 1}, {8, 2, 1}, {16, 2, 1}, {16, 2, 4}, {32, 2, 1}};
    const int nsolid = quick ? 3 : (int)(sizeof solid_mesh / sizeof solid_mesh[0]);
    const int sreps = reps < 3 ? reps : 3;
    printf("\nside by side, whole run with output (process CPU, median of %d, interleaved with the shell's):\n",
           sreps);
    printf("%-44s %9s %9s %10s %10s\n", "setting", "err angle", "err disp", "CPU [s]", "wall [s]");
    double shell_cpu[MAXREP], shell_wall[MAXREP], best3d = INFINITY, shell_err = NAN;
    int nshell = 0;
    for (int i = 0; i < nsolid; i++) {
      char sbuf[6][64];
      const char *ssets[6];
      snprintf(sbuf[0], 64, "model.solid=3d");
      snprintf(sbuf[1], 64, "mesh.nx=%d", solid_mesh[i][0]);
      snprintf(sbuf[2], 64, "model.layers=%d", solid_mesh[i][1]);
      snprintf(sbuf[3], 64, "solver.steps=%d", solid_mesh[i][2]);
      snprintf(sbuf[4], 64, "solver.threads=1");
      snprintf(sbuf[5], 64, "output.every=0");
      for (int j = 0; j < 6; j++)
        ssets[j] = sbuf[j];
      double cpu[MAXREP], wl[MAXREP], ea = NAN, ed = NAN;
      int ok = 1;
      for (int r = 0; r < sreps && ok; r++) {
        ok = run_side(ctx, path, 6, ssets, omega3, ux3, uy3, &cpu[r], &wl[r], &ea, &ed) == 0;
        double sc, sw, sa, sd;
        if (nshell < MAXREP && run_side(ctx, path, bn, bsets, omega3, ux3, uy3, &sc, &sw, &sa, &sd) == 0) {
          shell_cpu[nshell] = sc;
          shell_wall[nshell++] = sw;
          shell_err = sa;
        }
      }
      char lab[64];
      snprintf(lab, sizeof lab, "3D %d cells x %d layers, %d step%s", solid_mesh[i][0], solid_mesh[i][1],
               solid_mesh[i][2], solid_mesh[i][2] > 1 ? "s" : "");
      if (!ok) {
        printf("%-44s %9s\n", lab, "failed");
        ds_ctx_clear(ctx);
        continue;
      }
      const double mc = bench_median(cpu, sreps);
      printf("%-44s %9.2e %9.2e %10.4f %10.4f\n", lab, ea, ed, mc, bench_median(wl, sreps));
      if (ea <= 1e-3 && mc < best3d)
        best3d = mc;
    }
    if (nshell) {
      const double sc = bench_median(shell_cpu, nshell);
      printf("%-44s %9.2e %9s %10.4f %10.4f\n", "shell (fastest setting above)", shell_err, "", sc,
             bench_median(shell_wall, nshell));
      if (isfinite(best3d))
        printf("to 1e-3 in the opening angle: the cheapest 3D run takes %.3g s CPU, the shell %.3g s: %.0fx\n",
               best3d, sc, best3d / sc);
      else
        printf("no 3D run reached 1e-3 in the opening angle\n");
    }
  }
  ds_ctx_destroy(&ctx);
  return 0;
}
