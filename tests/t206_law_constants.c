/* tests/t206_law_constants.c: the laws' constants metadata (generated/registry.c) and the one parser of law constants (runtime/kernels/laws.c).
 *
 * For every law of the registry:
 *  - its representative constants lie within their bounds and are admissible, and the initial
 *    shear modulus of the generated check function equals the one of the law's own kernel
 *    (2(Psi_1 + Psi_2) at I1 = I2 = 3, or (W_11 + W_1)/2 at l = (1, 1, 1)) to 1e-14 relative (a
 *    few roundings of the same numbers);
 *  - every constant is a known key (ds_law_check_known), a required one missing is reported
 *    ("[material] <c>: required key not set"), a value beyond a finite bound is refused with the
 *    --set origin and the bound, and a NaN is refused;
 *  - the scene reader (ds_case_load) and the reference (ds_reference_material_from_params) give the
 *    same constants and the same first error line for the same keys: one parser.
 * And the laws' own conditions, by name where the law is in the registry: Mooney-Rivlin with a
 * negative mu2 (mu1 + mu2 > 0, the usual fit) is accepted and refused once mu1 + mu2 <= 0,
 * Arruda-Boyce N = 1 is refused (N > 1), Ogden alpha1 = 0 is refused at material.alpha1, an Ogden
 * term given without its partner is refused, the optional terms default to mu = 0, and the
 * representative fit (one negative mu_p) is accepted. Exact checks (strings, values) but mu0.
 */
#include "app/case.h"
#include "app/reference.h"
#include "kernels/laws.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* a scene without material constants (the law and its constants come from --set) */
static const char SCENE_TEXT[] = "[mesh]\ngenerator = rectangle\nnx = 2\nny = 1\n[geometry]\nlx = 0.01\nly = 0.005\n"
                                 "t = 0.001\n[bc.left]\ntype = clamped\nlabel = left\n";

static const char *scene_path(char *buf, size_t n)
{
  snprintf(buf, n, "/tmp/deshell_t206_%ld.ini", (long)getpid());
  return buf;
}

/* first line of the context's message into buf */
static const char *first_line(ds_ctx *ctx, char *buf, size_t n)
{
  const char *m = ds_ctx_message(ctx);
  snprintf(buf, n, "%.*s", (int)strcspn(m, "\n"), m);
  return buf;
}

/* Read the constants of `law` from the sets (plus material.law) through the scene reader and
 * the reference; both must agree (status, first error line, values). Returns the status; the
 * reference's message in msg. */
static int read_both(ds_ctx *ctx, const char *law, int nset, const char *const *sets, double *prm, char *msg, size_t n)
{
  const char *all[32];
  char lawset[96];
  snprintf(lawset, sizeof lawset, "material.law=%s", law);
  all[0] = lawset;
  for (int i = 0; i < nset; i++)
    all[1 + i] = sets[i];
  /* the reference */
  ds_params *p = NULL;
  TCHECK(ds_params_create(ctx, &p) == DS_OK, "params");
  for (int i = 0; i < nset + 1; i++)
    ds_params_set(ctx, p, all[i]);
  ds_ref_material m;
  int rr = ds_reference_material_from_params(ctx, p, &m);
  char mr[1024];
  first_line(ctx, mr, sizeof mr);
  ds_ctx_clear(ctx);
  ds_params_destroy(&p);
  /* the scene */
  ds_case *c = NULL;
  char sp[256];
  ds_ctx_set_verbosity(ctx, DS_LOG_QUIET);
  int rc = ds_case_load(ctx, scene_path(sp, sizeof sp), nset + 1, all, &c);
  char mc[1024];
  first_line(ctx, mc, sizeof mc);
  ds_ctx_clear(ctx);
  ds_case_destroy(&c);
  /* the same text from the key's origin on (an absent key's message names the scene file first) */
  const char *tr = strstr(mr, "--set ") ? strstr(mr, "--set ") : strstr(mr, "[material]");
  const char *tc = strstr(mc, "--set ") ? strstr(mc, "--set ") : strstr(mc, "[material]");
  TCHECK(rr == rc && (rr == DS_OK || (tr && tc && !strcmp(tr, tc))),
         "%s: reference and scene disagree: %d '%s' vs %d '%s'", law, rr, mr, rc, mc);
  if (rr == DS_OK)
    memcpy(prm, m.prm, sizeof(double) * (size_t)m.desc->nprm);
  snprintf(msg, n, "%s", mr);
  return rr;
}

static void expect(ds_ctx *ctx, const char *law, int nset, const char *const *sets, const char *want, const char *what)
{
  double prm[DS_LAW_MAX_PRM];
  char msg[1024];
  int rc = read_both(ctx, law, nset, sets, prm, msg, sizeof msg);
  if (want) {
    TCHECK(rc == DS_ERR_INPUT && strstr(msg, want), "%s: expected '%s', got %d '%s'", what, want, rc, msg);
    printf("  ok  %-40s %s\n", what, msg);
  } else {
    TCHECK(rc == DS_OK, "%s: refused: %s", what, msg);
    printf("  ok  %-40s accepted\n", what);
  }
}

/* "material.<c>=<v>" for every constant of law (representative values), into buf/sets; returns n */
static int sample_sets(const dsk_law *L, char buf[][96], const char **sets)
{
  for (int j = 0; j < L->nprm; j++) {
    snprintf(buf[j], 96, "material.%s=%.17g", L->prm[j].name, L->prm[j].sample);
    sets[j] = buf[j];
  }
  return L->nprm;
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  char sp[256];
  FILE *f = fopen(scene_path(sp, sizeof sp), "w");
  if (!f || fputs(SCENE_TEXT, f) < 0 || fclose(f)) {
    fprintf(stderr, "cannot write %s\n", sp);
    return 2;
  }
  int nl;
  const dsk_law *laws = ds_laws_all(&nl);
  TCHECK(nl >= 1, "no laws in the registry");
  for (int il = 0; il < nl; il++) {
    const dsk_law *L = &laws[il];
    TCHECK(L->nprm >= 1 && L->nprm <= DS_LAW_MAX_PRM && L->ncond >= 1, "%s: %d constants, %d conditions", L->name,
           L->nprm, L->ncond);
    const dsk_kernel *k = ds_law_kernel(L);
    TCHECK(k && k->nprm == L->nprm, "%s: law kernel", L->name);
    if (!k || k->nprm != L->nprm)
      continue;
    double prm[DS_LAW_MAX_PRM], mu0 = NAN, o[10];
    for (int j = 0; j < L->nprm; j++) {
      prm[j] = L->prm[j].sample;
      TCHECK(!strcmp(k->prm_names[j], L->prm[j].name), "%s: kernel constant %d is %s, law constant %s", L->name, j,
             k->prm_names[j], L->prm[j].name);
    }
    TCHECK(ds_law_check(ctx, L, prm, NULL, &mu0) == DS_OK, "%s: representative constants refused: %s", L->name,
           ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    double mk = NAN;
    if (L->form == DSK_LAW_STRETCHES) {
      TCHECK(k->nin == 3 && ds_law_eval_stretches(k, prm, 1, 1, 1, o) == 0, "%s: kernel at l = 1", L->name);
      mk = 0.5 * (o[4] + o[1]);
    } else {
      TCHECK(k->nin == 2 && ds_law_eval(k, prm, 3, 3, o) == 0, "%s: kernel at I = 3", L->name);
      mk = 2 * (o[1] + o[2]);
    }
    printf("%-13s mu0 = %.17g (check function), %.17g (kernel)\n", L->name, mu0, mk);
    TCHECK(fabs(mu0 - mk) <= 1e-14 * fabs(mk), "%s: mu0 of the check function %.17g vs the kernel %.17g", L->name, mu0,
           mk);
    /* keys, required constants, bounds */
    char buf[DS_LAW_MAX_PRM][96], b2[96];
    const char *sets[DS_LAW_MAX_PRM];
    int ns = sample_sets(L, buf, sets);
    ds_params *p = NULL;
    ds_params_create(ctx, &p);
    for (int j = 0; j < ns; j++)
      ds_params_set(ctx, p, sets[j]);
    int nk;
    const ds_keyspec *keys = ds_reference_sector_keys(&nk);
    TCHECK(ds_law_check_known(ctx, p, keys, nk) == DS_OK, "%s: constants not known keys: %s", L->name,
           ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    ds_params_destroy(&p);
    expect(ctx, L->name, ns, sets, NULL, L->name);
    for (int j = 0; j < L->nprm; j++) {
      const dsk_constant *c = &L->prm[j];
      char what[128], want[256];
      const char *sj[DS_LAW_MAX_PRM];
      int m = 0;
      for (int i = 0; i < ns; i++)
        if (i != j && !(c->group > 0 && L->prm[i].group == c->group))
          sj[m++] = sets[i];
      if (!c->has_default) {
        snprintf(what, sizeof what, "%s without %s", L->name, c->name);
        snprintf(want, sizeof want, "[material] %s: required key not set", c->name);
        expect(ctx, L->name, m, sj, want, what);
      }
      sj[m] = b2;
      if (isfinite(c->lo)) {
        snprintf(b2, sizeof b2, "material.%s=%.17g", c->name, c->lo_open ? c->lo : c->lo - 1e-3 * (1 + fabs(c->lo)));
        for (int i = 0; i < ns; i++)   /* keep the partners of a group */
          if (i != j && c->group > 0 && L->prm[i].group == c->group)
            sj[++m] = sets[i];
        snprintf(what, sizeof what, "%s: %s below its bound", L->name, c->name);
        snprintf(want, sizeof want, "--set %s: must be", b2);
        expect(ctx, L->name, m + 1, sj, want, what);
      }
      snprintf(b2, sizeof b2, "material.%s=nan", c->name);
      snprintf(what, sizeof what, "%s: %s = nan", L->name, c->name);
      snprintf(want, sizeof want, "--set %s: must be a finite number", b2);
      int mm = 0;
      const char *sn[DS_LAW_MAX_PRM + 1];
      for (int i = 0; i < ns; i++)
        sn[mm++] = i == j ? b2 : sets[i];
      expect(ctx, L->name, mm, sn, want, what);
    }
  }

  /* the laws' own conditions, where the law is in the registry */
  if (ds_law_find("mooneyrivlin")) {
    const char *ok[] = {"material.mu1=1.2e5", "material.mu2=-2e4"};
    expect(ctx, "mooneyrivlin", 2, ok, NULL, "mooneyrivlin mu2 < 0, mu1 + mu2 > 0");
    const char *bad[] = {"material.mu1=2e4", "material.mu2=-2e4"};
    expect(ctx, "mooneyrivlin", 2, bad, "--set material.mu1=2e4: law mooneyrivlin: the condition mu0 = mu1 + mu2 > 0",
           "mooneyrivlin mu1 + mu2 = 0");
  }
  if (ds_law_find("arrudaboyce")) {
    const char *bad[] = {"material.mu=1e5", "material.N=1"};
    expect(ctx, "arrudaboyce", 2, bad, "--set material.N=1: must be > 1", "arrudaboyce N = 1");
  }
  if (ds_law_find("ogden")) {
    const char *a0[] = {"material.mu1=1e5", "material.alpha1=0"};
    expect(ctx, "ogden", 2, a0, "--set material.alpha1=0: law ogden: the condition alpha1 != 0", "ogden alpha1 = 0");
    const char *half[] = {"material.mu1=1e5", "material.alpha1=2", "material.mu3=-1e3"};
    expect(ctx, "ogden", 3, half, "--set material.mu3=-1e3: given without material.alpha3", "ogden mu3 without alpha3");
    const char *big[] = {"material.mu1=1e5", "material.alpha1=25"};
    expect(ctx, "ogden", 2, big, "--set material.alpha1=25: must be in [-20, 20]", "ogden alpha1 = 25");
    const char *one[] = {"material.mu1=1e5", "material.alpha1=2"};
    double prm[DS_LAW_MAX_PRM];
    char msg[1024];
    TCHECK(read_both(ctx, "ogden", 2, one, prm, msg, sizeof msg) == DS_OK && prm[0] == 1e5 && prm[1] == 2 &&
               prm[2] == 0 && prm[4] == 0 && prm[3] != 0 && prm[5] != 0,
           "ogden one term: %s", msg);
    const char *fit[] = {"material.mu1=1.5e5", "material.alpha1=1.3", "material.mu2=300",
                         "material.alpha2=5", "material.mu3=-2400", "material.alpha3=-2"};
    expect(ctx, "ogden", 6, fit, NULL, "ogden three terms, mu3 < 0");
  }
  /* a constant of another law: refused by the scene reader (the law and the constant both from
   * --set), a warning in the reference (reference.h) */
  {
    const char *mix[] = {"material.law=neohooke", "material.mu=1e5", "material.Jm=50"};
    ds_case *c = NULL;
    ds_ctx_set_verbosity(ctx, DS_LOG_QUIET);
    int rc = ds_case_load(ctx, sp, 3, mix, &c);
    TCHECK(rc == DS_ERR_INPUT && strstr(ds_ctx_message(ctx), "--set material.Jm=50: not a constant of the law 'neohooke'"),
           "neohooke with Jm: %s", ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    ds_case_destroy(&c);
    ds_params *p = NULL;
    ds_params_create(ctx, &p);
    for (int i = 0; i < 3; i++)
      ds_params_set(ctx, p, mix[i]);
    ds_ref_material m;
    TCHECK(ds_reference_material_from_params(ctx, p, &m) == DS_OK && m.prm[0] == 1e5, "reference: %s",
           ds_ctx_message(ctx));
    ds_ctx_clear(ctx);
    ds_params_destroy(&p);
  }
  remove(sp);
  ds_ctx_destroy(&ctx);
  return tdone();
}
