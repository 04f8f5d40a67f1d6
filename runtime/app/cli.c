/* runtime/app/cli.c: the deshell executable (arguments, references, kernel list); the only code that prints and exits.
 *
 * Exit status: 0 success; 2 bad input (usage, unknown key, bad value); 3 numerical failure (a
 * positive ds_status: not converged, domain, ...); 1 any other fatal error (memory, I/O, library,
 * internal). Results go to stdout as "name = value" lines (%.17g), errors to stderr.
 */
#include "app/case.h"
#include "core/ctx.h"
#include "kernels/kernels.h"
#include "core/params.h"
#include "app/reference.h"
#include "solve/comm.h"

#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

enum { EXIT_OK = 0, EXIT_FATAL = 1, EXIT_INPUT = 2, EXIT_NUMERIC = 3 };

static const char *const efield_label[] = {"coupled", "uncoupled", "constant"};

static void usage(FILE *f)
{
  fputs("usage:\n"
        "  deshell reference sector [options]   plane-strain dielectric sector (FORMULATION 8)\n"
        "  deshell reference plate  [options]   pull-in of a free flat plate (FORMULATION 8)\n"
        "  deshell kernels                      list the generated kernels\n"
        "  deshell run CASE.ini [--set section.key=value]... [--out DIR] [--restart DIR] [-v|-q]\n"
        "                                       follow the load path of a scene; writes DIR/history.csv,\n"
        "                                       DIR/solution.h5 and DIR/solution.xdmf (default DIR: out)\n"
        "                                       and the checkpoint DIR/restart.bin; --restart DIR continues\n"
        "                                       the killed (or given-up) run in DIR with the same case\n"
        "  deshell --help | help [reference | run]\n"
        "options:\n"
        "  --set section.key=value   set a case key (repeatable; overrides --case files)\n"
        "  --case FILE.ini           read case keys from an INI file (repeatable)\n"
        "  -v, --verbose             more log output and full error traces\n"
        "  -q, --quiet               no log output\n"
        "exit status: 0 ok, 2 bad input, 3 numerical failure, 1 other errors\n",
        f);
}

static void print_keys(FILE *f, const char *title, const ds_keyspec *keys, int n)
{
  fprintf(f, "keys of %s:\n", title);
  for (int i = 0; i < n; i++)
    fprintf(f, "  %-16s %s\n", keys[i].name, keys[i].help);
}

static void help_reference(FILE *f)
{
  int n;
  const ds_keyspec *k = ds_reference_sector_keys(&n);
  print_keys(f, "'deshell reference sector'", k, n);
  k = ds_reference_plate_keys(&n);
  print_keys(f, "'deshell reference plate'", k, n);
}

static int exit_code(int status)
{
  if (status == DS_OK)
    return EXIT_OK;
  if (status == DS_ERR_INPUT)
    return EXIT_INPUT;
  if (status > 0)
    return EXIT_NUMERIC;
  return EXIT_FATAL;
}

/* Print the recorded error: the first line only for input errors and numerical failures (unless verbose),
 * else all (the call trace of an I/O, library or internal error is part of its report). */
static int fail(ds_ctx *ctx, int status)
{
  const char *msg = ds_ctx_message(ctx);
  if (!msg[0])
    msg = ds_status_name(status);
  int full = (status != DS_ERR_INPUT && status <= 0) || ds_ctx_verbosity(ctx) >= DS_LOG_INFO;
  size_t n = full ? strlen(msg) : strcspn(msg, "\n");
  fprintf(stderr, "deshell: error: %.*s\n", (int)n, msg);
  return exit_code(status);
}

/* Parse [--set k=v | --case f | -v | -q]... into p. Returns a status (usage errors are DS_ERR_INPUT). */
static int parse_options(ds_ctx *ctx, ds_params *p, int argc, char **argv, int first)
{
  for (int i = first; i < argc; i++) {
    const char *a = argv[i];
    if (strcmp(a, "--set") == 0 || strcmp(a, "--case") == 0) {
      DS_CHECK(ctx, i + 1 < argc, DS_ERR_INPUT, "%s needs an argument", a);
      if (strcmp(a, "--set") == 0)
        DS_CALL(ctx, ds_params_set(ctx, p, argv[++i]));
      else
        DS_CALL(ctx, ds_params_read_ini(ctx, p, argv[++i]));
    } else if (strncmp(a, "--set=", 6) == 0) {
      DS_CALL(ctx, ds_params_set(ctx, p, a + 6));
    } else if (strncmp(a, "--case=", 7) == 0) {
      DS_CALL(ctx, ds_params_read_ini(ctx, p, a + 7));
    } else if (strcmp(a, "-v") == 0 || strcmp(a, "--verbose") == 0) {
      ds_ctx_set_verbosity(ctx, ds_ctx_verbosity(ctx) + 1);
    } else if (strcmp(a, "-q") == 0 || strcmp(a, "--quiet") == 0) {
      ds_ctx_set_verbosity(ctx, DS_LOG_QUIET);
    } else {
      return DS_ERROR(ctx, DS_ERR_INPUT, "unknown argument '%s' (see deshell --help)", a);
    }
  }
  return DS_OK;
}

static void put(const char *name, double v)
{
  printf("%s = %.17g\n", name, v);
}

static int cmd_sector(ds_ctx *ctx, const ds_params *p)
{
  int n;
  const ds_keyspec *keys = ds_reference_sector_keys(&n);
  DS_CALL(ctx, ds_params_check_known(ctx, p, keys, n));
  ds_sector_in in;
  ds_sector_out out;
  DS_CALL(ctx, ds_reference_sector_from_params(ctx, p, &in));
  DS_CALL(ctx, ds_reference_sector(ctx, &in, &out));
  printf("law = %s\n", in.mat.law->law);
  printf("efield = %s\n", efield_label[in.efield]);
  put("R", in.R);
  put("t", in.t);
  put("a_half", in.a_half);
  put("V", in.V);
  put("theta0", out.theta0);
  put("a", out.a);
  put("b", out.b);
  put("omega", out.omega);
  put("r_mid", out.r_mid);
  put("thickness", out.thickness);
  put("ux_edge", out.ux_edge);
  put("uy_apex", out.uy_apex);
  put("r_material", out.r_material);
  put("ux_edge_material", out.ux_edge_material);
  put("uy_apex_material", out.uy_apex_material);
  put("hoop_stretch_mean", out.hoop_mean);
  put("hoop_stretch_mid", out.hoop_mid);
  put("a_stationary", out.a_pi);
  put("omega_stationary", out.omega_pi);
  put("stationarity_diff", out.stationarity_diff);
  put("residual_traction", out.res_traction);
  put("residual_moment", out.res_moment);
  return DS_OK;
}

static int cmd_plate(ds_ctx *ctx, const ds_params *p)
{
  int n;
  const ds_keyspec *keys = ds_reference_plate_keys(&n);
  DS_CALL(ctx, ds_params_check_known(ctx, p, keys, n));
  ds_plate_in in;
  ds_plate_load load;
  DS_CALL(ctx, ds_reference_plate_from_params(ctx, p, &in, &load));
  double s_peak, V_peak;
  DS_CALL(ctx, ds_reference_plate_peak(ctx, &in, &s_peak, &V_peak));
  double norm = sqrt(in.mat.eps / in.mat.mu0) / in.t;
  printf("law = %s\n", in.mat.law->law);
  put("t", in.t);
  put("mu0", in.mat.mu0);
  put("s_peak", s_peak);
  put("V_peak", V_peak);
  put("Vnorm_peak", V_peak * norm);
  if (load.has_V) {
    ds_plate_roots r;
    DS_CALL(ctx, ds_reference_plate_stretches(ctx, &in, load.V, &r));
    put("load_V", load.V);
    put("s_lower", r.s_lower);
    put("s_upper", r.has_upper ? r.s_upper : NAN);
  }
  if (load.has_stretch) {
    double V;
    DS_CALL(ctx, ds_reference_plate_voltage(ctx, &in, load.stretch, &V));
    put("stretch", load.stretch);
    put("V", V);
    put("Vnorm", V * norm);
  }
  return DS_OK;
}

static int cmd_kernels(void)
{
  int n;
  static const char *const kinds[] = {"law", "shell", "kl", "koiter", "geom"};
  const dsk_kernel *k = ds_kernels_all(&n);
  printf("# %-44s %-7s %4s %5s %5s %8s\n", "name", "kind", "nin", "ngeo", "nprm", "ops");
  for (int i = 0; i < n; i++) {
    const char *kind = k[i].kind >= 0 && k[i].kind <= DSK_KIND_GEOM ? kinds[k[i].kind] : "?";
    printf("  %-44s %-7s %4d %5d %5d %8ld\n", k[i].name, kind, k[i].nin, k[i].ngeo, k[i].nprm, k[i].ops);
  }
  printf("# %d kernels\n", n);
  return DS_OK;
}

/* deshell run CASE.ini [--set k=v]... [--out DIR] [--restart DIR] [-v|-q] */
static int cmd_run(int argc, char **argv)
{
  const char *casefile = NULL, *outdir = NULL, *restart = NULL;
  const char **sets = malloc(sizeof(char *) * (size_t)argc);
  int nset = 0, verb = DS_LOG_INFO;
  if (!sets) {
    fputs("deshell: error: out of memory\n", stderr);
    return EXIT_FATAL;
  }
  for (int i = 2; i < argc; i++) {
    const char *a = argv[i];
    if ((strcmp(a, "--set") == 0 || strcmp(a, "--out") == 0 || strcmp(a, "--restart") == 0) && i + 1 >= argc) {
      fprintf(stderr, "deshell: error: %s needs an argument\n", a);
      free(sets);
      return EXIT_INPUT;
    }
    if (strcmp(a, "--set") == 0)
      sets[nset++] = argv[++i];
    else if (strncmp(a, "--set=", 6) == 0)
      sets[nset++] = a + 6;
    else if (strcmp(a, "--out") == 0)
      outdir = argv[++i];
    else if (strncmp(a, "--out=", 6) == 0)
      outdir = a + 6;
    else if (strcmp(a, "--restart") == 0)
      restart = argv[++i];
    else if (strncmp(a, "--restart=", 10) == 0)
      restart = a + 10;
    else if (strcmp(a, "-v") == 0 || strcmp(a, "--verbose") == 0)
      verb++;
    else if (strcmp(a, "-q") == 0 || strcmp(a, "--quiet") == 0)
      verb = DS_LOG_QUIET;
    else if (a[0] == '-' || casefile) {
      fprintf(stderr, "deshell: error: unexpected argument '%s' (usage: deshell run CASE.ini [--set k=v]... [--out DIR] [--restart DIR])\n", a);
      free(sets);
      return EXIT_INPUT;
    } else
      casefile = a;
  }
  if (restart && outdir && strcmp(restart, outdir) != 0) {
    fprintf(stderr, "deshell: error: --restart %s continues the run in that directory; --out %s names another one\n",
            restart, outdir);
    free(sets);
    return EXIT_INPUT;
  }
  if (restart && !restart[0]) {
    fputs("deshell: error: --restart needs the output directory of the run to continue\n", stderr);
    free(sets);
    return EXIT_INPUT;
  }
  if (!outdir)
    outdir = restart ? restart : "out";
  if (!casefile) {
    fputs("deshell: error: deshell run needs a case file (deshell run CASE.ini [--set k=v]... [--out DIR])\n", stderr);
    free(sets);
    return EXIT_INPUT;
  }
  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx) != DS_OK) {
    fputs("deshell: error: out of memory creating the context\n", stderr);
    free(sets);
    return EXIT_FATAL;
  }
  ds_ctx_set_verbosity(ctx, verb);
  /* under mpirun with several processes: a distributed run, whose log and errors rank 0 prints (every
   * rank ends with the same status: solve/comm.h) */
  ds_comm comm;
  ds_case *c = NULL;
  int st = ds_comm_world(ctx, &comm);
  const int quiet_rank = st == DS_OK && comm.rank > 0 && verb <= DS_LOG_INFO;
  if (quiet_rank)
    ds_ctx_set_verbosity(ctx, DS_LOG_QUIET);
  if (st == DS_OK)
    st = ds_case_load_mpi(ctx, &comm, casefile, nset, sets, &c);
  if (st == DS_OK)
    st = ds_case_run(ctx, c, outdir, restart != NULL);
  int code = EXIT_OK;
  if (st != DS_OK && quiet_rank)
    code = exit_code(st);
  else if (st != DS_OK) {
    /* the log runs at INFO by default here: show the call trace only with -v */
    if (verb <= DS_LOG_INFO)
      ds_ctx_set_verbosity(ctx, DS_LOG_WARN);
    code = fail(ctx, st);
  }
  ds_case_destroy(&c);
  ds_ctx_destroy(&ctx);
  free(sets);
  return code;
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    usage(stderr);
    return EXIT_INPUT;
  }
  const char *cmd = argv[1];
  if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
    usage(stdout);
    if (argc > 2 && strcmp(argv[2], "reference") == 0)
      help_reference(stdout);
    if (argc > 2 && strcmp(argv[2], "run") == 0) {
      int n;
      const ds_keyspec *k = ds_case_keys(&n);
      print_keys(stdout, "scene files ('deshell run')", k, n);
    }
    return EXIT_OK;
  }
  if (strcmp(cmd, "run") == 0)
    return cmd_run(argc, argv);
  if (strcmp(cmd, "kernels") == 0) {
    if (argc > 2) {
      fprintf(stderr, "deshell: error: 'deshell kernels' takes no arguments\n");
      return EXIT_INPUT;
    }
    return exit_code(cmd_kernels());
  }
  if (strcmp(cmd, "reference") != 0) {
    fprintf(stderr, "deshell: error: unknown command '%s' (see deshell --help)\n", cmd);
    return EXIT_INPUT;
  }
  if (argc < 3 || (strcmp(argv[2], "sector") != 0 && strcmp(argv[2], "plate") != 0)) {
    if (argc >= 3 && (strcmp(argv[2], "--help") == 0 || strcmp(argv[2], "-h") == 0)) {
      usage(stdout);
      help_reference(stdout);
      return EXIT_OK;
    }
    fprintf(stderr, "deshell: error: 'deshell reference' needs 'sector' or 'plate'%s%s\n",
            argc >= 3 ? ", not " : "", argc >= 3 ? argv[2] : "");
    return EXIT_INPUT;
  }
  if (argc >= 4 && (strcmp(argv[3], "--help") == 0 || strcmp(argv[3], "-h") == 0)) {
    usage(stdout);
    help_reference(stdout);
    return EXIT_OK;
  }

  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx) != DS_OK) {
    fputs("deshell: error: out of memory creating the context\n", stderr);
    return EXIT_FATAL;
  }
  ds_params *p = NULL;
  int st = ds_params_create(ctx, &p);
  if (st == DS_OK)
    st = parse_options(ctx, p, argc, argv, 3);
  if (st == DS_OK)
    st = strcmp(argv[2], "sector") == 0 ? cmd_sector(ctx, p) : cmd_plate(ctx, p);
  int code = st == DS_OK ? EXIT_OK : fail(ctx, st);
  ds_params_destroy(&p);
  ds_ctx_destroy(&ctx);
  return code;
}
