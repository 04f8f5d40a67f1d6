/* runtime/app/cli.c: the deshell executable (arguments, references, kernel list); the only code that prints and exits.
 *
 * Exit status: 0 success; 2 bad input (usage, unknown key, bad value); 3 numerical failure (a
 * positive ds_status: not converged, domain, ...); 1 any other fatal error (memory, I/O, library,
 * internal). Results go to stdout as "name = value" lines (%.17g), errors to stderr.
 */
#include "app/case.h"
#include "core/ctx.h"
#include "kernels/kernels.h"
#include "kernels/laws.h"
#include "core/params.h"
#include "app/reference.h"
#include "core/registry.h"

#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

enum { EXIT_OK = 0, EXIT_FATAL = 1, EXIT_INPUT = 2, EXIT_NUMERIC = 3 };


/* The commands, options and exit codes: one text for `deshell --help` and the man page. */
static const struct {
  const char *synopsis, *help;
} COMMANDS[] = {
    {"deshell run CASE.ini [--case MORE.ini]... [--set section.key=value]... [--out DIR] [--restart DIR] [-v|-q]",
     "follow the load path of a scene; writes DIR/history.csv, DIR/solution.h5 and DIR/solution.xdmf (default DIR: "
     "out) and the checkpoint DIR/restart.bin; --restart DIR continues the killed (or given-up) run in DIR with the "
     "same case"},
    {"deshell reference sector [--case FILE.ini]... [--set section.key=value]...",
     "the exact plane-strain dielectric sector (FORMULATION 8)"},
    {"deshell reference plate [--case FILE.ini]... [--set section.key=value]...",
     "the pull-in of a free flat plate (FORMULATION 8)"},
    {"deshell kernels", "list the generated kernels"},
    {"deshell help [run [--markdown] | reference]", "this text; the keys of scene files (as Markdown: "
                                                    "docs/scene-reference.md) or of the references"},
    {"deshell --version", "the version and the build's options"},
};
static const struct {
  const char *opt, *help;
} OPTIONS[] = {
    {"--set section.key=value", "set a case key (repeatable; wins over the files)"},
    {"--case FILE.ini", "read more case keys from an INI file (repeatable; a later file wins over an earlier one, "
                        "the case file of run comes first)"},
    {"--out DIR", "run: the output folder (default out)"},
    {"--restart DIR", "run: continue the run in DIR from its checkpoint"},
    {"-v, --verbose", "more log output (every message with its source location, the call trace of an error)"},
    {"-q, --quiet", "no log output, errors only"},
};
static const struct {
  int code;
  const char *brief, *help;
} EXITS[] = {
    {0, "ok", "the run completed (a warning says so if it passed an unstable state, solver.on_unstable = warn)"},
    {2, "bad input", "bad input: usage, an unknown key, a bad value, a mesh that cannot be used"},
    {3, "numerical failure", "numerical failure: the solver gave up (the converged steps are kept), or solver.on_unstable = stop"},
    {1, "other errors", "any other error (memory, I/O, a library, an internal error)"},
};
#define NELEM(a) ((int)(sizeof(a) / sizeof((a)[0])))

static void wrap(FILE *f, const char *s, int indent, int width, int col);
static void md_cell(FILE *f, const char *s);

static void usage(FILE *f)
{
  fputs("usage:\n", f);
  for (int i = 0; i < NELEM(COMMANDS); i++) {
    fprintf(f, "  %s\n", COMMANDS[i].synopsis);
    wrap(f, COMMANDS[i].help, 6, 100, 0);
  }
  fputs("options:\n", f);
  for (int i = 0; i < NELEM(OPTIONS); i++) {
    fprintf(f, "  %-24s ", OPTIONS[i].opt);
    wrap(f, OPTIONS[i].help, 27, 100, 27);
  }
  fputs("exit status:", f);
  for (int i = 0; i < NELEM(EXITS); i++)
    fprintf(f, "%s %d %s", i ? "," : "", EXITS[i].code, EXITS[i].brief);
  fputs("\n", f);
}

/* ---- help texts: every key from its declaration (core/params.h ds_keyspec) ------------------------- */

static const char *type_name(const ds_keyspec *k)
{
  switch (k->type) {
  case DS_KEY_DOUBLE: return "number";
  case DS_KEY_INT: return "integer";
  case DS_KEY_STRING: return "text";
  case DS_KEY_CHOICE: return "choice";
  case DS_KEY_DOUBLE_LIST: return "numbers";
  default: return "on/off";
  }
}

/* "3 numbers", "1 to 4 numbers", "numbers" */
static void type_text(const ds_keyspec *k, char *buf, size_t n)
{
  if (k->type == DS_KEY_STRING && k->choices)
    snprintf(buf, n, "list of names");
  else if (k->type != DS_KEY_DOUBLE_LIST)
    snprintf(buf, n, "%s", type_name(k));
  else if (k->nmin == k->nmax)
    snprintf(buf, n, "%d number%s", k->nmin, k->nmin == 1 ? "" : "s");
  else
    snprintf(buf, n, "%d to %d numbers", k->nmin, k->nmax);
}

/* "default 1e-3", "default: K + 3", "" */
static void default_text(const ds_keyspec *k, char *buf, size_t n)
{
  if (k->def)
    snprintf(buf, n, "%s", k->def[0] ? k->def : "(empty)");
  else if (k->def_doc)
    snprintf(buf, n, "%s", k->def_doc);
  else
    buf[0] = '\0';
}

/* Text s, words wrapped before column width, lines from column indent; col: the column the cursor is at
 * (below indent: the first line is indented from there). */
static void wrap(FILE *f, const char *s, int indent, int width, int col)
{
  int start = 1; /* nothing on this line after the indent yet */
  if (col < indent)
    col += fprintf(f, "%*s", indent - col, "");
  while (*s) {
    const int w = (int)strcspn(s, " ");
    if (!start && col + 1 + w > width) {
      fputc('\n', f);
      col = fprintf(f, "%*s", indent, "");
      start = 1;
    }
    if (!start)
      col += fprintf(f, " ");
    col += fprintf(f, "%.*s", w, s);
    start = 0;
    s += w;
    while (*s == ' ')
      s++;
  }
  fputc('\n', f);
}

/* One key in the text help: name, type, unit, range or choices, default, then the help on the next line. */
static void print_key(FILE *f, const ds_keyspec *k)
{
  char ty[64], def[256], choices[512] = "";
  type_text(k, ty, sizeof ty);
  default_text(k, def, sizeof def);
  if (k->choices)
    ds_registry_list(k->choices, " | ", choices, sizeof choices);
  fprintf(f, "  %-24s %s%s%s%s%s%s%s%s%s%s\n", k->name, ty, k->unit ? " [" : "", k->unit ? k->unit : "",
          k->unit ? "]" : "", k->range ? " " : "", k->range ? k->range : "", choices[0] ? ": " : "", choices,
          def[0] ? "; default " : k->def_doc ? "" : "", def);
  wrap(f, k->help, 27, 100, 0);
}

static void print_keys(FILE *f, const char *title, const ds_keyspec *keys, int n)
{
  fprintf(f, "keys of %s:\n", title);
  for (int i = 0; i < n; i++)
    print_key(f, &keys[i]);
}

/* The laws of the registry (generated/registry.c, derive/laws.py) with their constants' metadata:
 * material.law = NAME, material.<constant> = value. */
static void print_laws(FILE *f, int markdown)
{
  int nl;
  const dsk_law *laws = ds_laws_all(&nl);
  fputs(markdown ? "\n## Material laws\n\n`material.law = NAME` selects a law; its constants are "
                   "`material.<constant>` (docs/laws.md). The 3D solid (`model.solid = 3d`) takes the laws in "
                   "the invariants.\n\n"
                 : "material laws (material.law = NAME; constants material.<constant> = value; docs/laws.md):\n",
        f);
  for (int i = 0; i < nl; i++) {
    const dsk_law *L = &laws[i];
    const char *form = L->form == DSK_LAW_STRETCHES ? "principal stretches; shell models only" : "invariants";
    if (markdown)
      fprintf(f, "- `%s`: %s (%s; %s)\n", L->name, L->title, form, L->reference);
    else
      fprintf(f, "  %-14s %s\n  %-14s %s (%s)\n", L->name, L->title, "", L->reference, form);
    for (int j = 0; j < L->nprm; j++) {
      char d[512];
      ds_law_describe_constant(L, j, d, sizeof d);
      if (markdown) {
        fprintf(f, "  - `material.%s`: ", L->prm[j].name);
        md_cell(f, d);
        fputc('\n', f);
      } else
        fprintf(f, "    material.%-10s %s\n", L->prm[j].name, d);
    }
    for (int j = 0; j < L->ncond; j++)
      fprintf(f, markdown ? "  - %s %s\n" : "    %s %s\n", j ? "and" : "with", L->cond[j]);
  }
  fputs(markdown ? "- `koiter`: `material.E`, `material.nu` (an elastic Koiter shell; no field)\n"
                 : "  koiter         material.E, material.nu (an elastic Koiter shell; no field)\n",
        f);
}

/* The scene keys: the central ones, then each registry row's own. */
static void help_run(FILE *f)
{
  ds_keygroup g[64];
  const int ng = ds_case_key_groups(g, 64);
  wrap(f, "scene files ('deshell run'): [section] lines and key = value lines, or --set section.key=value; SI "
          "units throughout. A point key acts at the mesh node nearest to the point, within the longest element "
          "edge (the two sides of a slit: name the side's edge label with the section's label key); ur and urho "
          "are measured about the origin and the z axis of the mesh coordinates. The full reference: "
          "docs/scene-reference.md.", 0, 100, 0);
  for (int i = 0; i < ng; i++) {
    if (!g[i].key)
      print_keys(f, "every scene", g[i].keys, g[i].nkeys);
    else if (g[i].nkeys) {
      fprintf(f, "keys of %s = %s (%s):\n", g[i].key, g[i].value, g[i].help);
      for (int j = 0; j < g[i].nkeys; j++)
        print_key(f, &g[i].keys[j]);
    }
  }
  print_laws(f, 0);
}

/* Markdown: a table cell (| and newlines escaped). */
static void md_cell(FILE *f, const char *s)
{
  for (; s && *s; s++) {
    if (*s == '|')
      fputs("\\|", f);
    else if (*s == '\n')
      fputc(' ', f);
    else
      fputc(*s, f);
  }
}

static void md_table(FILE *f, const ds_keyspec *keys, int n)
{
  fputs("| key | type | unit | range | default | meaning |\n|---|---|---|---|---|---|\n", f);
  for (int i = 0; i < n; i++) {
    const ds_keyspec *k = &keys[i];
    char ty[64], def[256];
    type_text(k, ty, sizeof ty);
    default_text(k, def, sizeof def);
    fprintf(f, "| `%s` | %s | ", k->name, ty);
    md_cell(f, k->unit ? k->unit : "");
    fputs(" | ", f);
    md_cell(f, k->range ? k->range : "");
    fputs(" | ", f);
    md_cell(f, def);
    fputs(" | ", f);
    md_cell(f, k->help);
    if (k->choices) {
      fputs(": ", f);
      for (int c = 0; c < k->choices->n; c++) {
        const ds_named *row = ds_registry_at(k->choices, c);
        fprintf(f, "%s`%s`", c ? "; " : "", row->name);
        if (row->help) {
          fputs(" (", f);
          md_cell(f, row->help);
          fputs(")", f);
        }
      }
    }
    fputs(" |\n", f);
  }
}

/* roff text: backslashes and hyphens escaped, a leading '.' or '\'' guarded. */
static void roff(FILE *f, const char *s)
{
  if (*s == '.' || *s == '\'')
    fputs("\\&", f);
  for (; *s; s++) {
    if (*s == '\\')
      fputs("\\e", f);
    else if (*s == '-')
      fputs("\\-", f);
    else
      fputc(*s, f);
  }
}

/* The man page deshell.1 (deshell help --man): the usage, options and exit codes above and every scene key. */
static void help_man(FILE *f)
{
  fprintf(f, ".TH DESHELL 1 \"\" \"deshell %s\" \"User Commands\"\n.SH NAME\ndeshell \\- finite elements for "
          "thin dielectric elastomer shells\n.SH SYNOPSIS\n", ds_version());
  for (int i = 0; i < NELEM(COMMANDS); i++) {
    fputs(".TP\n.B ", f);
    roff(f, COMMANDS[i].synopsis);
    fputs("\n", f);
    roff(f, COMMANDS[i].help);
    fputs("\n", f);
  }
  fputs(".SH OPTIONS\n", f);
  for (int i = 0; i < NELEM(OPTIONS); i++) {
    fputs(".TP\n.B ", f);
    roff(f, OPTIONS[i].opt);
    fputs("\n", f);
    roff(f, OPTIONS[i].help);
    fputs("\n", f);
  }
  fputs(".SH EXIT STATUS\n", f);
  for (int i = 0; i < NELEM(EXITS); i++) {
    fprintf(f, ".TP\n.B %d\n", EXITS[i].code);
    roff(f, EXITS[i].help);
    fputs("\n", f);
  }
  fputs(".SH SCENE KEYS\n", f);
  ds_keygroup g[64];
  const int ng = ds_case_key_groups(g, 64);
  for (int i = 0; i < ng; i++) {
    if (!g[i].nkeys)
      continue;
    if (g[i].key) {
      fputs(".SS ", f);
      roff(f, g[i].key);
      fputs(" = ", f);
      roff(f, g[i].value);
      fputs("\n", f);
    }
    for (int j = 0; j < g[i].nkeys; j++) {
      const ds_keyspec *k = &g[i].keys[j];
      char ty[64], def[256], choices[512] = "";
      type_text(k, ty, sizeof ty);
      default_text(k, def, sizeof def);
      if (k->choices)
        ds_registry_list(k->choices, " | ", choices, sizeof choices);
      fputs(".TP\n.B ", f);
      roff(f, k->name);
      fputs("\n", f);
      roff(f, k->help);
      fprintf(f, " (%s", ty);
      if (k->unit) {
        fputs(" [", f);
        roff(f, k->unit);
        fputs("]", f);
      }
      if (k->range) {
        fputs(" ", f);
        roff(f, k->range);
      }
      if (choices[0]) {
        fputs(": ", f);
        roff(f, choices);
      }
      if (def[0]) {
        fputs("; default ", f);
        roff(f, def);
      }
      fputs(")\n", f);
    }
  }
  fputs(".SH FILES\nDIR/history.csv (one row per step), DIR/solution.h5 and DIR/solution.xdmf (fields, for "
        "ParaView), DIR/restart.bin (the checkpoint).\n.SH SEE ALSO\ndocs/scene-reference.md, docs/monitors.md "
        "and README.md in the source tree.\n",
        f);
}

/* docs/scene-reference.md */
static void help_run_markdown(FILE *f)
{
  ds_keygroup g[64];
  const int ng = ds_case_key_groups(g, 64);
  fputs("# Scene reference\n\n"
        "<!-- Generated by `deshell help run --markdown` from the runtime's key declarations (runtime/app/keys.c and "
        "the registry rows of runtime/app/); do not edit: tests/t616_scene_reference.sh fails when this file is "
        "stale. -->\n\n"
        "A scene is an INI file of `[section]` lines and `key = value` lines; any key can also be given on the "
        "command line as `--set section.key=value`, which wins over the file. Units are SI. Families of "
        "sections (`[bc.NAME]`, `[force.NAME]`, `[voltage.NAME]`, `[monitor.NAME]`) take any NAME; a monitor's "
        "NAME is its history column. A key that the scene does not use (one of another mesh generator, say) "
        "is named in a warning.\n\n"
        "Point keys (`bc.*.point`, `force.*.point`, `monitor.*.point`) act at the mesh node nearest to the "
        "point, within the longest element edge; where two nodes coincide (the two sides of a slit) the point "
        "is refused unless the section's `label` names the edge label of the side it belongs to. The radial "
        "components are measured about the origin of the mesh coordinates (`ur`: spherical, u . X/|X|) and "
        "about the z axis (`urho`: cylindrical).\n",
        f);
  for (int i = 0; i < ng; i++) {
    if (!g[i].key) {
      fputs("\n## Keys of every scene\n\n", f);
      md_table(f, g[i].keys, g[i].nkeys);
      continue;
    }
    fprintf(f, "\n## `%s = %s`\n\n", g[i].key, g[i].value);
    md_cell(f, g[i].help);
    fputs(g[i].nkeys ? ".\n\n" : ". No keys of its own.\n", f);
    if (g[i].nkeys)
      md_table(f, g[i].keys, g[i].nkeys);
  }
  print_laws(f, 1);
}

static void help_reference(FILE *f)
{
  int n;
  const ds_keyspec *k = ds_reference_sector_keys(&n);
  print_keys(f, "'deshell reference sector'", k, n);
  k = ds_reference_plate_keys(&n);
  print_keys(f, "'deshell reference plate'", k, n);
  print_laws(f, 0);
}

/* the law and its constants as used */
static void put_material(const ds_ref_material *m)
{
  printf("law = %s\n", m->desc->name);
  for (int i = 0; i < m->desc->nprm; i++)
    printf("material.%s = %.17g\n", m->desc->prm[i].name, m->prm[i]);
  printf("material.eps = %.17g\n", m->eps);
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
  /* control characters that reached a message are shown escaped, never sent to the terminal */
  fputs("deshell: error: ", stderr);
  for (size_t i = 0; i < n; i++) {
    const unsigned char ch = (unsigned char)msg[i];
    if (ch == '\n' && i + 1 < n)
      fputc('\n', stderr);
    else if (ch < 0x20 || ch == 0x7f)
      fprintf(stderr, "\\x%02x", ch);
    else
      fputc(ch, stderr);
  }
  fputc('\n', stderr);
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
  DS_CALL(ctx, ds_law_check_known(ctx, p, keys, n));
  ds_sector_in in;
  ds_sector_out out;
  DS_CALL(ctx, ds_reference_sector_from_params(ctx, p, &in));
  DS_CALL(ctx, ds_reference_sector(ctx, &in, &out));
  put_material(&in.mat);
  printf("efield = %s\n", ds_reference_efield_name(in.efield));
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
  DS_CALL(ctx, ds_law_check_known(ctx, p, keys, n));
  ds_plate_in in;
  ds_plate_load load;
  DS_CALL(ctx, ds_reference_plate_from_params(ctx, p, &in, &load));
  double s_peak, V_peak;
  DS_CALL(ctx, ds_reference_plate_peak(ctx, &in, &s_peak, &V_peak));
  double norm = sqrt(in.mat.eps / in.mat.mu0) / in.t;
  put_material(&in.mat);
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
  static const char *const kinds[] = {"law", "shell", "kl", "koiter", "geom", "solid"};
  const dsk_kernel *k = ds_kernels_all(&n);
  printf("# %-44s %-7s %4s %5s %5s %8s\n", "name", "kind", "nin", "ngeo", "nprm", "ops");
  for (int i = 0; i < n; i++) {
    const char *kind = k[i].kind >= 0 && k[i].kind <= DSK_KIND_SOLID ? kinds[k[i].kind] : "?";
    printf("  %-44s %-7s %4d %5d %5d %8ld\n", k[i].name, kind, k[i].nin, k[i].ngeo, k[i].nprm, k[i].ops);
  }
  printf("# %d kernels\n", n);
  return DS_OK;
}

/* The console of deshell run: log lines on stderr; on a terminal the progress line of the current step stays
 * on one line (rewritten in place, cleared before any other message); in a log (not a terminal) every
 * progress line is a line. */
typedef struct console {
  FILE *f;
  int tty;
  int status;  /* a progress line is on the terminal's last line */
} console;

static void console_clear(console *k)
{
  if (k->status) {
    fputs("\r\033[K", k->f);
    k->status = 0;
  }
}

static void console_log(void *user, int level, const char *text)
{
  console *k = user;
  if (level == DS_LOG_PROGRESS && k->tty) {
    fprintf(k->f, "\r\033[Kdeshell: %s", text);
    fflush(k->f);
    k->status = 1;
    return;
  }
  console_clear(k);
  const char *tag = level == DS_LOG_WARN ? "warning: " : level == DS_LOG_DEBUG ? "debug: " : "";
  fprintf(k->f, "deshell: %s%s\n", tag, text);
}

/* deshell run CASE.ini [--case MORE.ini]... [--set k=v]... [--out DIR] [--restart DIR] [-v|-q] */
static int cmd_run(int argc, char **argv)
{
  const char *outdir = NULL, *restart = NULL;
  const char **sets = malloc(sizeof(char *) * (size_t)argc), **files = malloc(sizeof(char *) * (size_t)argc);
  int nset = 0, nfile = 0, verb = DS_LOG_INFO;
  if (!sets || !files) {
    fputs("deshell: error: out of memory\n", stderr);
    free(sets);
    free(files);
    return EXIT_FATAL;
  }
  files[nfile++] = NULL; /* the case file, first */
  for (int i = 2; i < argc; i++) {
    const char *a = argv[i];
    if ((strcmp(a, "--set") == 0 || strcmp(a, "--out") == 0 || strcmp(a, "--restart") == 0 ||
         strcmp(a, "--case") == 0) && i + 1 >= argc) {
      fprintf(stderr, "deshell: error: %s needs an argument\n", a);
      free(sets);
      free(files);
      return EXIT_INPUT;
    }
    if (strcmp(a, "--set") == 0)
      sets[nset++] = argv[++i];
    else if (strncmp(a, "--set=", 6) == 0)
      sets[nset++] = a + 6;
    else if (strcmp(a, "--case") == 0)
      files[nfile++] = argv[++i];
    else if (strncmp(a, "--case=", 7) == 0)
      files[nfile++] = a + 7;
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
    else if (a[0] == '-' || files[0]) {
      char q[320];
      fprintf(stderr, "deshell: error: unexpected argument '%s' (usage: deshell run CASE.ini [--case MORE.ini]... "
              "[--set k=v]... [--out DIR] [--restart DIR])\n", ds_quote(q, sizeof q, a));
      free(sets);
      free(files);
      return EXIT_INPUT;
    } else
      files[0] = a;
  }
  const char *casefile = files[0];
  if (restart && outdir && strcmp(restart, outdir) != 0) {
    char q1[320], q2[320];
    fprintf(stderr, "deshell: error: --restart %s continues the run in that directory; --out %s names another one\n",
            ds_quote(q1, sizeof q1, restart), ds_quote(q2, sizeof q2, outdir));
    free(sets);
    free(files);
    return EXIT_INPUT;
  }
  if (restart && !restart[0]) {
    fputs("deshell: error: --restart needs the output directory of the run to continue\n", stderr);
    free(sets);
    free(files);
    return EXIT_INPUT;
  }
  if (!outdir)
    outdir = restart ? restart : "out";
  if (!casefile) {
    fputs("deshell: error: deshell run needs a case file (deshell run CASE.ini [--set k=v]... [--out DIR])\n", stderr);
    free(sets);
    free(files);
    return EXIT_INPUT;
  }
  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx) != DS_OK) {
    fputs("deshell: error: out of memory creating the context\n", stderr);
    free(sets);
    free(files);
    return EXIT_FATAL;
  }
  ds_ctx_set_verbosity(ctx, verb);
  console con = {stderr, isatty(fileno(stderr)), 0};
  ds_ctx_set_log_fn(ctx, console_log, &con);
  ds_case *c = NULL;
  int st = ds_case_load_files(ctx, nfile, files, nset, sets, &c);
  if (st == DS_OK)
    st = ds_case_run(ctx, c, outdir, restart != NULL);
  console_clear(&con);
  int code = EXIT_OK;
  if (st != DS_OK) {
    /* the log runs at INFO by default here: show the call trace only with -v */
    if (verb <= DS_LOG_INFO)
      ds_ctx_set_verbosity(ctx, DS_LOG_WARN);
    code = fail(ctx, st);
  }
  ds_case_destroy(&c);
  ds_ctx_destroy(&ctx);
  free(sets);
  free(files);
  return code;
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    usage(stderr);
    return EXIT_INPUT;
  }
  const char *cmd = argv[1];
  if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "-V") == 0) {
    char info[2048];
    ds_build_info(info, sizeof info);
    fputs(info, stdout);
    return EXIT_OK;
  }
  if (strcmp(cmd, "help") == 0 && argc == 3 && strcmp(argv[2], "--man") == 0) {
    help_man(stdout);
    return EXIT_OK;
  }
  if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
    const char *topic = argc > 2 ? argv[2] : NULL, *fmt = argc > 3 ? argv[3] : NULL;
    if (argc > 4 || (topic && strcmp(topic, "run") && strcmp(topic, "reference")) ||
        (fmt && (strcmp(fmt, "--markdown") || strcmp(topic, "run")))) {
      fprintf(stderr, "deshell: error: usage: deshell help [run [--markdown] | reference]\n");
      return EXIT_INPUT;
    }
    if (fmt) {
      help_run_markdown(stdout);
      return EXIT_OK;
    }
    usage(stdout);
    if (topic && !strcmp(topic, "reference"))
      help_reference(stdout);
    else if (topic)
      help_run(stdout);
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
    char q[320];
    fprintf(stderr, "deshell: error: unknown command '%s' (see deshell --help)\n", ds_quote(q, sizeof q, cmd));
    return EXIT_INPUT;
  }
  if (argc < 3 || (strcmp(argv[2], "sector") != 0 && strcmp(argv[2], "plate") != 0)) {
    if (argc >= 3 && (strcmp(argv[2], "--help") == 0 || strcmp(argv[2], "-h") == 0)) {
      usage(stdout);
      help_reference(stdout);
      return EXIT_OK;
    }
    char q[320];
    fprintf(stderr, "deshell: error: 'deshell reference' needs 'sector' or 'plate'%s%s\n",
            argc >= 3 ? ", not " : "", argc >= 3 ? ds_quote(q, sizeof q, argv[2]) : "");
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
