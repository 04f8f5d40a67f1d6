/* tests/testwrinkle.h: the wrinkling scene's membranes (paper Table 1), the tension-field onset V_w and
 * the flat (gravity-free) onset run shared by t525 and t526 (see t525 for the formulas). */
#pragma once
#include "testcase.h"
#include "testutil.h"

typedef struct { const char *name; double t0, rho, mu1, mu2; } membrane;

static const double tw_lp1 = 3, tw_lp2 = 0.6, tw_eps = 4.16e-11;

static double Vw(const membrane *M)
{
  const double l3 = 1 / (tw_lp1 * tw_lp2);
  return M->t0 * l3 * sqrt((M->mu1 + M->mu2 * tw_lp1 * tw_lp1) * (tw_lp2 * tw_lp2 - l3 * l3) / tw_eps);
}

static void material_sets(const membrane *M, char st[4][96])
{
  snprintf(st[0], 96, "geometry.t=%.17g", M->t0);
  snprintf(st[1], 96, "material.density=%.17g", M->rho);
  snprintf(st[2], 96, "material.mu1=%.17g", M->mu1);
  snprintf(st[3], 96, "material.mu2=%.17g", M->mu2);
}

/* no gravity: the first located critical point of the voltage stage to 1.3 V_w; returns V_c or NaN */
static double onset_flat(const membrane *M, int id)
{
  char st[4][96], vs[96], out[256], msg[1024];
  material_sets(M, st);
  snprintf(vs, sizeof vs, "load.V=%.17g", 1.3 * Vw(M));
  const char *sets[] = {st[0], st[1], st[2], st[3], vs, "mesh.options=set.h=0.007 set.hf=0.0035",
                        "load.gravity=0,0,0", "load.stage_steps=1,1,13", "solver.locate=on", "solver.stop_critical=on",
                        "solver.threads=1",
                        "solver.locate_tol=1e-5", "output.every=0"};
  snprintf(out, sizeof out, "/tmp/deshell_tw_%d_%d", (int)getpid(), id);
  tc_hist h;
  h.v = NULL;
  int rc = tc_run("cases/wrinkling.ini", (int)(sizeof sets / sizeof sets[0]), sets, out, &h, msg, sizeof msg);
  TCHECK(rc == 0, "%s (t0 = %g): run failed (%d): %s", M->name, M->t0, rc, msg);
  double Vc = NAN;
  for (int i = 0; !rc && i < h.nrow; i++) {
    const int crit = tc_geti(&h, i, "critical");
    if ((crit == 1 || crit == 2) && isnan(Vc))
      Vc = tc_get(&h, i, "V");
    if (isnan(Vc))
      TCHECK(fabs(tc_get(&h, i, "uzmax_symx")) < 1e-14 && fabs(tc_get(&h, i, "uz_center")) < 1e-14,
             "%s: the membrane leaves the plane before the onset (row %d)", M->name, i);
  }
  TCHECK(!isnan(Vc), "%s (t0 = %g): no critical point up to 1.3 V_w", M->name, M->t0);
  tc_free(&h);
  tc_rmdir(out);
  return Vc;
}

static const membrane TW_MEMBRANES[3] = {{"VHB9473", 0.25e-3, 1050, 9000, 17810},
                                        {"VHB4905", 0.50e-3, 960, 8960, 19050},
                                        {"VHB4910", 1.00e-3, 960, 6830, 19270}};
