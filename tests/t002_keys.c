/* tests/t002_keys.c: the declared key tables and the registries of the scene.
 *
 * Checks:
 *  - every key table (the central scene keys, every registry row's own keys, the reference commands')
 *    passes ds_keytable_check: names, types, ranges that parse, literal defaults that are valid values in
 *    their range and among their choices;
 *  - a key declared twice (by two rows, e.g. mesh.nx of rectangle and arc) has the same type everywhere;
 *  - the solver keys' literal defaults are ds_solver_opts_default's values (the library's defaults for
 *    programs that do not read a scene): they cannot drift apart;
 *  - ds_range_parse on every form and on malformed texts; the table-driven getters: literal default,
 *    computed default, range errors naming the origin, undeclared keys and default misuse as
 *    DS_ERR_INTERNAL, family patterns;
 *  - the registries: every name unique within its registry, found by name, the closest name to a typo.
 * All checks are exact.
 */
#include "app/case_impl.h"
#include "app/reference.h"
#include "core/keys.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void check_table(ds_ctx *ctx, const char *what, const ds_keyspec *t, int n)
{
  int rc = ds_keytable_check(ctx, t, n);
  TCHECK(rc == DS_OK, "%s: %s", what, ds_ctx_message(ctx));
  ds_ctx_clear(ctx);
}

static void check_registry(const ds_registry *r)
{
  for (int i = 0; i < r->n; i++) {
    const ds_named *a = ds_registry_at(r, i);
    TCHECK(a && a->name && a->name[0] && a->help && a->help[0], "%s %d: needs a name and help", r->what, i);
    TCHECK(ds_registry_find(r, a->name) == a, "%s %s: not found by its name (or a duplicate before it)", r->what,
           a->name);
  }
  TCHECK(ds_registry_at(r, r->n) == NULL && ds_registry_at(r, -1) == NULL, "%s: rows out of range", r->what);
}

typedef struct {
  ds_named id;
  const ds_keyspec *keys;
  int nkeys;
} row_keys;

int main(void)
{
  ds_ctx *ctx = NULL;
  TCHECK(ds_ctx_create(&ctx) == DS_OK, "context");
  ds_ctx_set_log(ctx, NULL);

  /* every table */
  int n;
  const ds_keyspec *central = ds_case_central_keys(&n);
  check_table(ctx, "central scene keys", central, n);
  const ds_registry *regs[] = {&ds_case_meshgens, &ds_case_bckinds, &ds_case_loadkinds, &ds_case_monkinds};
  for (size_t r = 0; r < sizeof regs / sizeof regs[0]; r++) {
    check_registry(regs[r]);
    for (int i = 0; i < regs[r]->n; i++) {
      const row_keys *row = (const row_keys *)ds_registry_at(regs[r], i);
      char what[128];
      snprintf(what, sizeof what, "%s %s", regs[r]->what, row->id.name);
      check_table(ctx, what, row->keys, row->nkeys);
      for (int j = 0; j < row->nkeys; j++) {
        const ds_keyspec *c = ds_keyspec_find(central, n, row->keys[j].name);
        TCHECK(!c || c->type == row->keys[j].type, "%s: %s declared with another type centrally", what,
               row->keys[j].name);
      }
    }
  }
  check_registry(&ds_path_methods);
  check_registry(&ds_case_stages);
  check_registry(&ds_case_comps);
  const ds_keyspec *rk = ds_reference_sector_keys(&n);
  check_table(ctx, "reference sector", rk, n);
  rk = ds_reference_plate_keys(&n);
  check_table(ctx, "reference plate", rk, n);
  ds_keyspec *all;
  int nall;
  TCHECK(ds_case_all_keys(ctx, &all, &nall) == DS_OK, "all keys");
  for (int i = 0; i < nall; i++)
    for (int j = i + 1; j < nall; j++)
      TCHECK(strcmp(all[i].name, all[j].name) != 0, "%s twice in the joined table", all[i].name);
  ds_free(ctx, all);

  /* the solver keys' defaults are the library's */
  {
    ds_solver_opts o;
    ds_solver_opts_default(&o);
    ds_params *p = NULL;
    TCHECK(ds_params_create(ctx, &p) == DS_OK, "store");
    central = ds_case_central_keys(&n);
    struct {
      const char *key;
      double lib;
    } d[] = {{"solver.steps", o.nsteps},       {"solver.lambda", o.lambda_end},  {"solver.rtol", o.rtol},
             {"solver.atol", o.atol},          {"solver.xtol", o.xtol},          {"solver.maxit", o.maxit},
             {"solver.max_cuts", o.max_cuts},  {"solver.max_steps", o.max_steps}, {"solver.psi", o.psi},
             {"solver.rot_scale", o.rot_scale}, {"solver.target_its", o.target_its}, {"solver.ds_max", o.ds_max},
             {"solver.locate_tol", o.locate_tol}, {"solver.branch_tau", o.branch_tau},
             {"solver.max_total_cuts", o.max_total_cuts}};
    for (size_t i = 0; i < sizeof d / sizeof d[0]; i++) {
      const ds_keyspec *s = ds_keyspec_find(central, n, d[i].key);
      double v = NAN;
      int iv;
      if (s && s->type == DS_KEY_INT && ds_key_int(ctx, p, central, n, d[i].key, &iv) == DS_OK)
        v = iv;
      else if (s && s->type == DS_KEY_DOUBLE)
        ds_key_double(ctx, p, central, n, d[i].key, &v);
      TCHECK(v == d[i].lib, "%s: the scene default %.17g is not ds_solver_opts_default's %.17g", d[i].key, v,
             d[i].lib);
      ds_ctx_clear(ctx);
    }
    const ds_named *m;
    TCHECK(ds_key_choice(ctx, p, central, n, "solver.method", &m) == DS_OK &&
               ((const ds_path_method_info *)m)->method == o.method,
           "solver.method: default differs from the library's");
    ds_params_destroy(&p);
  }

  /* ranges */
  {
    double lo, hi;
    int fl;
    TCHECK(ds_range_parse("> 0", &lo, &hi, &fl) == 0 && lo == 0 && isinf(hi) && fl == DS_PARAM_LO_OPEN, "> 0");
    TCHECK(ds_range_parse(">= 1", &lo, &hi, &fl) == 0 && lo == 1 && fl == 0, ">= 1");
    TCHECK(ds_range_parse("< 2", &lo, &hi, &fl) == 0 && hi == 2 && isinf(lo) && fl == DS_PARAM_HI_OPEN, "< 2");
    TCHECK(ds_range_parse("[0, 1)", &lo, &hi, &fl) == 0 && lo == 0 && hi == 1 && fl == DS_PARAM_HI_OPEN, "[0, 1)");
    TCHECK(ds_range_parse("(-1, 0.5]", &lo, &hi, &fl) == 0 && lo == -1 && hi == 0.5 && fl == DS_PARAM_LO_OPEN,
           "(-1, 0.5]");
    TCHECK(ds_range_parse(NULL, &lo, &hi, &fl) == 0 && isinf(lo) && isinf(hi), "none");
    const char *bad[] = {"0", "> x", "[1, 0]", "[0, 1", "(0 1)", ">= 1 2", "=> 1"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
      TCHECK(ds_range_parse(bad[i], &lo, &hi, &fl) != 0, "malformed range '%s' accepted", bad[i]);
  }

  /* the getters */
  {
    static const ds_choice CH[] = {{{"alpha", "a"}, 7}, {{"beta", "b"}, 9}};
    static const ds_registry CHR = DS_REGISTRY_ROWS("thing", CH);
    static const ds_keyspec T[] = {
        {"s.x", DS_KEY_DOUBLE, .help = "x", .def = "2.5", .range = "> 0"},
        {"s.n", DS_KEY_INT, .help = "n", .def_doc = "computed", .range = "[1, 4]"},
        {"s.c", DS_KEY_CHOICE, .help = "c", .def = "beta", .choices = &CHR},
        {"f.*.v", DS_KEY_DOUBLE_LIST, .help = "v", .nmin = 2, .nmax = 2},
        {"s.req", DS_KEY_DOUBLE, .help = "required"},
    };
    const int nt = (int)(sizeof T / sizeof T[0]);
    check_table(ctx, "test table", T, nt);
    ds_params *p = NULL;
    TCHECK(ds_params_create(ctx, &p) == DS_OK, "store");
    double x = 0, v[2];
    int k = 0, cnt;
    const ds_named *row;
    TCHECK(ds_key_double(ctx, p, T, nt, "s.x", &x) == DS_OK && x == 2.5, "literal default");
    TCHECK(ds_key_int_or(ctx, p, T, nt, "s.n", 3, &k) == DS_OK && k == 3, "computed default");
    TCHECK(ds_key_choice(ctx, p, T, nt, "s.c", &row) == DS_OK && ds_choice_value(row) == 9, "choice default");
    TCHECK(ds_key_double(ctx, p, T, nt, "s.y", &x) == DS_ERR_INTERNAL, "undeclared key");
    ds_ctx_clear(ctx);
    TCHECK(ds_key_double_or(ctx, p, T, nt, "s.x", 1.0, &x) == DS_ERR_INTERNAL, "computed default on a literal one");
    ds_ctx_clear(ctx);
    TCHECK(ds_key_double(ctx, p, T, nt, "s.req", &x) == DS_ERR_INPUT, "required key");
    ds_ctx_clear(ctx);
    TCHECK(ds_params_set(ctx, p, "s.x=-1") == DS_OK && ds_params_set(ctx, p, "s.n=5") == DS_OK &&
               ds_params_set(ctx, p, "s.c=alpah") == DS_OK && ds_params_set(ctx, p, "f.a.v=1,2") == DS_OK &&
               ds_params_set(ctx, p, "f.b.v=1") == DS_OK,
           "set");
    TCHECK(ds_key_double(ctx, p, T, nt, "s.x", &x) == DS_ERR_INPUT &&
               strstr(ds_ctx_message(ctx), "--set s.x=-1: must be > 0"),
           "range of a double: %s", ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    TCHECK(ds_key_int_or(ctx, p, T, nt, "s.n", 3, &k) == DS_ERR_INPUT &&
               strstr(ds_ctx_message(ctx), "must be in [1, 4]"),
           "range of an int: %s", ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    TCHECK(ds_key_choice(ctx, p, T, nt, "s.c", &row) == DS_ERR_INPUT &&
               strstr(ds_ctx_message(ctx), "must be one of alpha, beta (did you mean 'alpha'?)"),
           "choice: %s", ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    TCHECK(ds_key_list(ctx, p, T, nt, "f.a.v", v, 2, &cnt) == DS_OK && cnt == 2 && v[1] == 2, "family list");
    TCHECK(ds_key_list(ctx, p, T, nt, "f.b.v", v, 2, &cnt) == DS_ERR_INPUT &&
               strstr(ds_ctx_message(ctx), "expected 2 numbers, got 1"),
           "list count: %s", ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    ds_params_destroy(&p);
  }
  ds_ctx_destroy(&ctx);
  printf("%s: %d failure(s)\n", t_failures ? "FAILED" : "passed", t_failures);
  return tdone();
}
