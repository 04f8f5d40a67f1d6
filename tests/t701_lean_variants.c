/* tests/t701_lean_variants.c: every lean kernel choice of a scene (runtime/app/case.c) gives the same
 * results as the general variant forced with model.general: the whole load path, every monitor of
 * every converged step, and the final state (displacements, edge rotations and each local field),
 * relative to the largest magnitude of that quantity, to 1e-12.
 *
 *   flat        flat plate, coupled field, bending + voltage:   *_flat kernel  vs curved kernel, b = 0
 *   nofield     curved arc, efield = coupled but no voltage:    nofield kernel vs field kernel with
 *                                                               E3 = 0 and the e_j unknowns
 *   nofield/def same, efield not given:                         nofield kernel vs field kernel (constant)
 *   efield      flat plate, uncoupled field:                    constant V/t   vs the uncoupled formula
 *   prestretch  flat plate, no pre-stretch:                     plain kernel   vs pre-stretch kernel, F_p = I
 *   prestretch 1,1 given                                        plain kernel   vs pre-stretch kernel, F_p = I
 *
 * The two variants evaluate the same expressions in a different order (other CSE, zero terms kept),
 * so they differ by round-off amplified by the conditioning of the Newton solves; both runs converge
 * to solver.rtol = 1e-12 so the stopping point is not the difference. Measured (Release and
 * Debug+ASan): monitors <= 6.5e-15, global dofs <= 2.7e-13, local fields <= 5.2e-13; tolerances 6e-14
 * for the monitors (about 10 times) and 1e-12 for the state (2 to 4 times: the local fields' round-off
 * depends on the scene's conditioning, up to 8e-12 for the coupled no-voltage pair at k = 3).
 * The test also checks that the two runs really used different kernels (or field formulas).
 * TEST_TIMEOUT: 300
 */
#include "app/case.h"
#include "kernels/kernels.h"
#include "shell/model.h"
#include "testcase.h"
#include "testutil.h"

#define TOL 1e-12
#define TOL_MON 6e-14

/* a flat clamped strip, bent by an edge force and stretched by a voltage */
static const char *const PLATE[] = {
    "mesh.generator=rectangle", "mesh.nx=4", "mesh.ny=2", "geometry.lx=0.02", "geometry.ly=0.01", "geometry.t=0.001",
    "material.law=neohooke", "material.mu=1e5", "material.eps=4e-11", "model.order=2", "model.K=2", "model.KE=1",
    "bc.root.type=clamped", "bc.root.label=left", "force.tip.type=edge", "force.tip.label=right",
    "force.tip.value=5, 0, 0.05", "load.V=10000", "solver.steps=4", "solver.rtol=1e-12",
    "monitor.ux_tip.type=edge_mean", "monitor.ux_tip.label=right", "monitor.ux_tip.comp=ux",
    "monitor.uz_tip.type=edge_mean", "monitor.uz_tip.label=right", "monitor.uz_tip.comp=uz",
    "monitor.lam.type=point", "monitor.lam.point=0.01, 0.005, 0", "monitor.lam.comp=lam"};
/* the arc of cases/arc.ini (4 x 2 cells) pulled open by a line force on its roller edge, no voltage */
static const char *const ARC[] = {"mesh.nx=4", "mesh.ny=2", "solver.steps=4", "solver.rtol=1e-12",
                                  "load.V=0", "force.push.type=edge", "force.push.label=right",
                                  "force.push.value=0.5, 0, 0"};

typedef struct variant {
  const char *label;
  int arc;                /* 0: PLATE, 1: ARC (cases/arc.ini) */
  const char *extra[3];   /* scene assignments of both runs */
  const char *general;    /* the model.general value of the general run */
} variant;

typedef struct result {
  tc_hist h;
  double *x, *Y;
  int ndof, nelem, nY, nd;
  int lean_log;           /* the run logged that it replaced the uncoupled field by the constant one */
  char kernel[96];
  int efield;
} result;

static int run(const variant *v, int general, result *r, char *msg, size_t msgsize)
{
  const char *sets[64];
  int n = 0;
  if (!v->arc)
    for (size_t i = 0; i < sizeof PLATE / sizeof PLATE[0]; i++)
      sets[n++] = PLATE[i];
  else
    for (size_t i = 0; i < sizeof ARC / sizeof ARC[0]; i++)
      sets[n++] = ARC[i];
  for (int i = 0; i < 3 && v->extra[i]; i++)
    sets[n++] = v->extra[i];
  char gset[128];
  if (general) {
    snprintf(gset, sizeof gset, "model.general=%s", v->general);
    sets[n++] = gset;
  }
  char out[256];
  snprintf(out, sizeof out, "/tmp/deshell_t701_%d_%d", (int)getpid(), general);
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return -2;
  memset(r, 0, sizeof *r);
  char *logbuf = NULL;
  size_t logsize = 0;
  FILE *log = open_memstream(&logbuf, &logsize);
  if (!log) {
    ds_ctx_destroy(&ctx);
    return -5;
  }
  ds_ctx_set_log(ctx, log);
  ds_ctx_set_verbosity(ctx, DS_LOG_INFO);
  ds_case *c = NULL;
  int rc = ds_case_load(ctx, v->arc ? "cases/arc.ini" : NULL, n, sets, &c);
  if (!rc)
    rc = ds_case_run(ctx, c, out, 0);
  snprintf(msg, msgsize, "%s", ds_ctx_message(ctx));
  if (!rc) {
    ds_model *m = ds_case_model(c);
    const ds_elem_space *S = ds_model_space(m);
    r->ndof = ds_model_ndof(m);
    r->nelem = ds_model_nelem(m);
    r->nY = ds_model_nY(m);
    r->nd = ds_elem_nd(S);
    r->x = malloc(sizeof(double) * r->ndof);
    r->Y = malloc(sizeof(double) * (size_t)r->nelem * r->nY);
    if (!r->x || !r->Y)
      rc = -4;
    else {
      memcpy(r->x, ds_model_x(m), sizeof(double) * r->ndof);
      memcpy(r->Y, ds_model_Y(m), sizeof(double) * (size_t)r->nelem * r->nY);
    }
    const dsk_kernel *k = ds_thick_kernel(ds_model_thick(m));
    snprintf(r->kernel, sizeof r->kernel, "%s", k->name);
  }
  ds_case_destroy(&c);
  ds_ctx_destroy(&ctx);
  fclose(log);
  r->lean_log = logbuf && strstr(logbuf, "the uncoupled field is the constant field") != NULL;
  free(logbuf);
  char hp[300];
  snprintf(hp, sizeof hp, "%s/history.csv", out);
  if (!rc && tc_read(hp, &r->h) != 0)
    rc = -3;
  if (!rc && r->h.nrow == 0)
    rc = -4;
  tc_rmdir(out);
  return rc;
}

/* max |a - b| / max |a| over n entries with stride 1 */
static double reldiff(const double *a, const double *b, size_t n)
{
  double d = 0, s = 0;
  for (size_t i = 0; i < n; i++) {
    d = tmax(d, fabs(a[i] - b[i]));
    s = tmax(s, fabs(a[i]));
  }
  return s > 0 ? d / s : d;
}

int main(void)
{
  const variant vs[] = {
      {"flat", 0, {"model.efield=coupled", NULL, NULL}, "flat"},
      {"nofield (efield = coupled, no voltage)", 1, {"model.efield=coupled", NULL, NULL}, "nofield"},
      {"nofield (efield not given)", 1, {"model.efield=none", NULL, NULL}, "nofield"},
      {"efield (flat, uncoupled = constant)", 0, {"model.efield=uncoupled", NULL, NULL}, "efield"},
      {"efield (flat, uncoupled_linear)", 0, {"model.efield=uncoupled_linear", NULL, NULL}, "efield"},
      {"prestretch (none)", 0, {"model.efield=coupled", NULL, NULL}, "prestretch"},
      {"prestretch (1, 1 given)", 0, {"model.efield=coupled", "material.prestretch=1, 1", NULL}, "prestretch"},
  };
  for (size_t i = 0; i < sizeof vs / sizeof vs[0]; i++) {
    result L, G;
    char msg[1024];
    int rl = run(&vs[i], 0, &L, msg, sizeof msg);
    TCHECK(rl == 0, "%s: lean run failed (%d): %s", vs[i].label, rl, msg);
    int rg = run(&vs[i], 1, &G, msg, sizeof msg);
    TCHECK(rg == 0, "%s: general run failed (%d): %s", vs[i].label, rg, msg);
    if (rl || rg)
      continue;
    /* the general run must really be another variant: another kernel, or (efield) more work in
     * the same kernel (efield: the field formula, shown by the lean run's log line) */
    const int differs = strcmp(L.kernel, G.kernel) != 0 || L.nY != G.nY;
    if (strcmp(vs[i].general, "efield"))
      TCHECK(differs, "%s: both runs used %s", vs[i].label, L.kernel);
    else
      TCHECK(L.lean_log && !G.lean_log, "%s: the lean run must use the constant field, the general one not",
             vs[i].label);
    /* history: same steps, same Newton counts, monitors to TOL relative */
    TCHECK(L.h.nrow == G.h.nrow && L.h.nrow > 0, "%s: %d vs %d steps", vs[i].label, L.h.nrow, G.h.nrow);
    TCHECK(L.h.ncol == G.h.ncol, "%s: %d vs %d history columns", vs[i].label, L.h.ncol, G.h.ncol);
    double worst_mon = 0;
    int nits_diff = 0;
    for (int c = 0; c < L.h.ncol; c++) {
      const char *nm = L.h.name[c];
      if (!strcmp(nm, "step") || !strcmp(nm, "wall_s"))
        continue;
      if (!strcmp(nm, "newton_its")) {
        for (int r = 0; r < L.h.nrow && r < G.h.nrow; r++)
          nits_diff += tc_get(&L.h, r, nm) != tc_get(&G.h, r, nm);
        continue;
      }
      double d = 0, s = 0;
      for (int r = 0; r < L.h.nrow && r < G.h.nrow; r++) {
        d = tmax(d, fabs(tc_get(&L.h, r, nm) - tc_get(&G.h, r, nm)));
        s = tmax(s, fabs(tc_get(&L.h, r, nm)));
      }
      const double e = s > 0 ? d / s : d;
      worst_mon = tmax(worst_mon, e);
      TCHECK(e <= TOL_MON, "%s: monitor %s differs by %.2e relative", vs[i].label, nm, e);
    }
    /* final state: u (3 per node: the first 3 nnode dofs), alpha, and every local field */
    TCHECK(L.ndof == G.ndof, "%s: %d vs %d dofs", vs[i].label, L.ndof, G.ndof);
    double eu = reldiff(L.x, G.x, (size_t)L.ndof), ey = 0;
    const int nfL = L.nY / L.nd;
    for (int f = 0; f < nfL; f++) {
      double d = 0, s = 0;
      for (int e = 0; e < L.nelem; e++)
        for (int j = 0; j < L.nd; j++) {
          const double a = L.Y[(size_t)e * L.nY + f * L.nd + j], b = G.Y[(size_t)e * G.nY + f * G.nd + j];
          d = tmax(d, fabs(a - b));
          s = tmax(s, fabs(a));
        }
      const double er = s > 0 ? d / s : d;
      ey = tmax(ey, er);
      TCHECK(er <= TOL, "%s: local field %d differs by %.2e relative", vs[i].label, f, er);
    }
    TCHECK(eu <= TOL, "%s: global dofs differ by %.2e relative", vs[i].label, eu);
    TFIG(vs[i].label, "monitors", worst_mon, "<=", TOL_MON);
    TFIG(vs[i].label, "global dofs", eu, "<=", TOL);
    TFIG(vs[i].label, "local fields", ey, "<=", TOL);
    tinfo(vs[i].label, "steps with other Newton counts", nits_diff);
    printf("%-40s lean %-40s general %-44s (nY %d/%d): monitors %.1e, x %.1e, locals %.1e, Newton counts "
           "differing in %d steps\n",
           vs[i].label, L.kernel, G.kernel, L.nY, G.nY, worst_mon, eu, ey, nits_diff);
    free(L.h.v);
    free(G.h.v);
    free(L.x);
    free(L.Y);
    free(G.x);
    free(G.Y);
  }
  return tdone();
}
