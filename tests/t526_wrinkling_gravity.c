/* tests/t526_wrinkling_gravity.c: the wrinkling scene as it is (cases/wrinkling.ini, VHB 4905, coarse
 * test mesh of 129 k = 3 triangles): pre-stretch, gravity, then the voltage to 1.25 V_w in levels of
 * 125 V (the paper's largest step). The gravity sag is an imperfection of the flat bifurcation (the
 * flat onset V_c of t525, recomputed here): the inertia need not change, and the onset is where the
 * crest along the symmetry line x = 0 (monitor uzmax_symx; gravity alone pulls the membrane down, so it
 * is 0 there) first rises above the plane by the gravity sag |uz_center| at the end of the gravity stage
 * (factor 1). Checks: the onset lies above the tension-field value V_w (t525), within
 * [V_c - 125 V, V_c + 500 V] (an imperfect bifurcation grows past V_c within a few levels), and the
 * crest is more than 10 sags 500 V later (the amplitude criterion does not depend on the factor).
 * TEST_TIMEOUT: 900
 */
#include "testwrinkle.h"

int main(void)
{
  const membrane *M = &TW_MEMBRANES[1];
  const double Vc = onset_flat(M, 10);
  char st[4][96], out[256], msg[1024], vs[96], ns[96];
  material_sets(M, st);
  const int nv = (int)ceil(1.25 * Vw(M) / 125);
  snprintf(vs, sizeof vs, "load.V=%.17g", 125.0 * nv);
  snprintf(ns, sizeof ns, "load.stage_steps=1,2,%d", nv);
  const char *sets[] = {st[0], st[1], st[2], st[3], vs, ns, "mesh.options=set.h=0.007 set.hf=0.0035",
                        "output.every=0", "solver.threads=1"};
  snprintf(out, sizeof out, "/tmp/deshell_t526_%d", (int)getpid());
  tc_hist h;
  h.v = NULL;
  int rc = tc_run("cases/wrinkling.ini", (int)(sizeof sets / sizeof sets[0]), sets, out, &h, msg, sizeof msg);
  TCHECK(rc == 0, "run failed (%d): %s", rc, msg);
  double sag = NAN, Von = NAN, a500 = NAN;
  int negc = 0, n3 = 0;
  for (int i = 0; !rc && i < h.nrow; i++) {
    const int stage = tc_geti(&h, i, "stage");
    if (stage == 2)
      sag = fabs(tc_get(&h, i, "uz_center"));
    if (stage == 3) {
      n3++;
      negc += tc_geti(&h, i, "neg_eig") != 0;
      if (isnan(Von) && tc_get(&h, i, "uzmax_symx") > sag)
        Von = tc_get(&h, i, "V");
      if (!isnan(Von) && isnan(a500) && tc_get(&h, i, "V") >= Von + 500 - 1e-6)
        a500 = tc_get(&h, i, "uzmax_symx");
    }
  }
  printf("VHB4905 with gravity: sag %.4e m; crest above the sag from V = %.0f V (V / V_w = %.4f, flat V_c = %.2f V, "
         "V / V_c = %.4f); crest 500 V later %.3e m (%.0f sags); %d voltage levels, %d with negative eigenvalues\n",
         sag, Von, Von / Vw(M), Vc, Von / Vc, a500, a500 / sag, n3, negc);
  TFIG("VHB4905 with gravity", "sag [m]", sag, ">", 0);
  TFIG("VHB4905 with gravity", "onset V - V_w [V]", Von - Vw(M), ">", 0);
  TFIG("VHB4905 with gravity", "onset V - flat V_c [V]", Von - Vc, ">=", -125);
  TFIG("VHB4905 with gravity", "flat V_c + 500 V - onset V [V]", Vc + 500 - Von, ">=", 0);
  TFIG("VHB4905 with gravity", "crest 500 V past the onset / sag", a500 / sag, ">", 10);
  tinfo("VHB4905 with gravity", "voltage levels", n3);
  tc_free(&h);
  tc_rmdir(out);
  return tdone();
}
