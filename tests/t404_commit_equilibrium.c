/* tests/t404_commit_equilibrium.c: a committed step stays in equilibrium across the refresh of the
 * averaged edge normals (runtime/shell/model.c, follow_refresh).
 *
 * After every converged step ds_model_commit re-averages the edge normals nbar at the new state; the
 * edge shares s_T (theta_T - pi/2) of both sides then change by about -+ the angle nbar turned, and
 * the hybrid rotations alpha must follow, or the next step starts from a residual of the order of
 * the bending moments times that angle. Scenes: the cantilever rolled up by an end moment (edge
 * normals turn by up to 2 pi / 20 per step, cases/cantilever_moment.ini) and the paper's arc
 * (cases/arc.ini). After each committed step the condensed residual is assembled again (the step
 * callback runs after the commit) and compared with the load's residual |r_lambda| (per unit load
 * factor). With the weighted edge measure the shift is exact for the sigma equations (both shares
 * carry s_T, alpha too); what is left comes from the u equations, whose edge terms depend on nbar
 * through the projection onto the plane normal to the deformed edge. Measured with the shift of
 * alpha: cantilever 3.1e-4, arc 8.0e-10 (Release and Debug+ASan); the limits 3e-3 and 8e-9 are about
 * 10 times these (without the shift, the refresh alone leaves 229 and 4.0e-3; shares fitted without
 * their s_T weight leave 0.034 and 2.2e-4). The shift also saves Newton iterations where the normals
 * turn a lot: cantilever 180 in 20 steps (259 without it; limit 200), arc 75 (limit 80).
 * TEST_TIMEOUT: 120
 */
#include "shell/model.h"
#include "solve/solve.h"
#include "testcase.h"
#include "testutil.h"

typedef struct {
  ds_model *m;
  double *r, *rl, worst;
  int n, steps;
} probe;

/* after the commit: residual at the committed state relative to the load's residual */
static int after_commit(void *user, const ds_problem *pb, const ds_step_info *info)
{
  probe *p = user;
  (void)info;
  (void)pb;
  int rc = ds_model_assemble(p->m, p->r, p->rl, 0);
  if (rc)
    return rc;
  double rn = 0, rl = 0;
  for (int i = 0; i < p->n; i++) {
    rn += p->r[i] * p->r[i];
    rl += p->rl[i] * p->rl[i];
  }
  const double rel = sqrt(rn) / (sqrt(rl) + 1e-300);
  p->worst = tmax(p->worst, rel);
  p->steps++;
  return 0;
}

int main(void)
{
  const char *cases[2] = {"cases/cantilever_moment.ini", "cases/arc.ini"};
  const int max_its[2] = {200, 80};
  const double max_rel[2] = {3e-3, 8e-9};
  for (int ci = 0; ci < 2; ci++) {
    ds_ctx *ctx;
    TCHECK(ds_ctx_create(&ctx) == 0, "ctx");
    ds_ctx_set_verbosity(ctx, DS_LOG_QUIET);
    ds_case *c = NULL;
    int rc = ds_case_load(ctx, cases[ci], 0, NULL, &c);
    TCHECK(rc == 0, "%s: load: %s", cases[ci], ds_ctx_message(ctx));
    if (rc) {
      ds_ctx_destroy(&ctx);
      continue;
    }
    ds_model *m = ds_case_model(c);
    probe p = {0};
    p.m = m;
    p.n = ds_model_nfree(m);
    p.r = calloc((size_t)p.n, sizeof(double));
    p.rl = calloc((size_t)p.n, sizeof(double));
    TCHECK(p.r && p.rl, "alloc");
    ds_solve_stats ss;
    rc = ds_solve_path(ctx, ds_case_problem(c), ds_case_solver_opts(c), after_commit, &p, &ss);
    TCHECK(rc == 0, "%s: path: %s", cases[ci], ds_ctx_message(ctx));
    printf("%s: %d steps, %d Newton iterations; largest residual after a commit %.3e of the load's\n", cases[ci],
           p.steps, ss.newton_total, p.worst);
    TFIG(cases[ci], "committed steps probed", p.steps, "==", ss.steps);
    TFIG(cases[ci], "steps", ss.steps, ">", 0);
    TFIG(cases[ci], "lambda reached", ss.lambda_reached, "==", 1);
    TFIG(cases[ci], "residual after a commit / load residual", p.worst, "<", max_rel[ci]);
    TFIG(cases[ci], "Newton iterations", ss.newton_total, "<=", max_its[ci]);
    free(p.r);
    free(p.rl);
    ds_case_destroy(&c);
    ds_ctx_destroy(&ctx);
  }
  return tdone();
}
