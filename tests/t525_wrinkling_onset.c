/* tests/t525_wrinkling_onset.c: onset of wrinkling of the frame-held pre-stretched membrane
 * (cases/wrinkling.ini, coarse test mesh of 129 k = 3 triangles, no gravity) against the exact
 * thin-membrane (tension-field) value
 *     V_w = t0 lam3 sqrt((mu1 + mu2 lp1^2)(lp2^2 - lam3^2) / eps),   lam3 = 1 / (lp1 lp2):
 * the frame holds the in-plane stretches lp1, lp2, so up to the onset the membrane stays flat with the
 * thickness stretch of the pre-stretched state, and the Maxwell stress eps (V / (t0 lam3))^2 cancels
 * the smaller membrane stress sigma_2 = (mu1 + mu2 lp1^2)(lp2^2 - lam3^2) at V_w (wave vector along y).
 * Without gravity the flat state is exact and the onset is a bifurcation: the first inertia change,
 * located by bisection (solver.locate, stop_critical; the membrane must stay exactly flat before it).
 * The shell's bending stiffness D ~ mu h^3 raises it: for wrinkles along y with one half-wave along x
 * (k_x = pi/a) the compression needed is 2 k_x sqrt(D T_x), so r^2 - 1 = (V_c / V_w)^2 - 1 =
 * 2 k_x sqrt(D T_x) / T_y ~ t0 (T = sigma h, h = t0 lam3).
 * Checks: r > 1 for the three membranes of Table 1; for the VHB 4905 material at t0 and t0/4 the ratio
 * decreases and r^2 - 1 falls by 4 within 10 % (the next order (k_x/k_y)^2 ~ t0 is 2-3 % here; the coarse
 * mesh: r = 1.0863 against 1.0817 on 283 triangles at t0; measured 3.87).
 * TEST_TIMEOUT: 900
 */
#include "testwrinkle.h"

int main(void)
{
  double r4905 = NAN;
  for (int im = 0; im < 3; im++) {
    const membrane *M = &TW_MEMBRANES[im];
    const double Vc = onset_flat(M, im), r = Vc / Vw(M);
    printf("%s: t0 = %.5f mm, V_w = %.2f V, first inertia change at V_c = %.2f V, V_c / V_w = %.5f\n", M->name,
           M->t0 * 1e3, Vw(M), Vc, r);
    tinfo(M->name, "V_w [V]", Vw(M));
    tinfo(M->name, "V_c [V]", Vc);
    TFIG(M->name, "V_c / V_w", r, ">", 1);
    if (im == 1)
      r4905 = r;
  }
  /* a thinner synthetic membrane of the VHB 4905 material */
  membrane M = TW_MEMBRANES[1];
  M.name = "VHB4905 t0/4";
  M.t0 /= 4;
  const double Vc = onset_flat(&M, 3), r = Vc / Vw(&M), q = (r4905 * r4905 - 1) / (r * r - 1);
  printf("%s: t0 = %.5f mm, V_w = %.2f V, V_c = %.2f V, V_c / V_w = %.5f; r^2 - 1 falls by %.3f from t0 (theory 4)\n",
         M.name, M.t0 * 1e3, Vw(&M), Vc, r, q);
  tinfo(M.name, "V_w [V]", Vw(&M));
  tinfo(M.name, "V_c [V]", Vc);
  TFIG(M.name, "V_c / V_w", r, ">", 1);
  TFIG(M.name, "V_c / V_w at t0 minus at t0/4", r4905 - r, ">", 0);
  TFIG(M.name, "|(r^2 - 1) ratio t0 : t0/4 - 4|", fabs(q - 4), "<", 0.4);
  return tdone();
}
