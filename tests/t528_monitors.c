/* tests/t528_monitors.c: the monitor kinds of the resultants against exact values.
 *  - reaction, by the equilibrium of the whole shell (exact for any discretisation, to the Newton tolerance):
 *    the cantilever under a tip line load (cases/cantilever_shear.ini, 4 N over the 1 m tip): the root's force
 *    is -4 N in z, 0 in x (in y the root's corner nodes carry the side supports' reactions too); its moment about the origin balances the load's, M_y = 4 (10 + ux_tip) with
 *    ux_tip the mean tip displacement (the load is uniform along the deformed tip); the cantilever under a
 *    tip moment (cases/cantilever_moment.ini): the root's couple, which is the clamped edge's rotation
 *    reaction, is the applied 52.36 lambda N m; tolerance 1e-8 of the load (the residual is 1e-9 of it);
 *  - reaction of the frame-held pre-stretched membrane (cases/prestretch_patch.ini: lp1 = 3, lp2 = 0.6,
 *    Mooney-Rivlin mu1 = 6830, mu2 = 19270 Pa, t0 = 1 mm, 8 mm edges): the flat state is exact, so the frame
 *    force on the right edge is the analytic pre-stress times the edge, sigma_1 t0 l3 L with
 *    sigma_1 = mu1 (l1^2 - l3^2) - mu2 (l1^-2 - l3^-2), l3 = 1/(l1 l2) (plane stress), and on the top edge the
 *    same with l2; the membrane monitor at an interior node gives the pre-stress resultants sigma_i t0 l3 and
 *    no shear; tolerance 1e-10;
 *  - charge, capacitance and volume on the free plate stretched by voltage (cases/plate_pullin.ini, a quarter
 *    10 mm x 10 mm, t = 1 mm, load control to 30 kV, below its pull-in), its lifting point prescribed to rise
 *    by 1 mm: the state is uniform and exact,
 *    in-plane stretch s = 1 + 100 ux (the stretch monitor), so Q = eps V A s^4 / t, C = Q / V and the volume
 *    enclosed with the origin is (1/3) z A s^2 with z = lambda 1 mm; tolerance 1e-12 for the charges (measured
 *    1.5e-14), 1e-9 for the volume (the flat state's u_z is exact to the Newton increment tolerance xtol = 1e-9;
 *    measured 8.6e-12).
 * A missing column or a NaN fails (tc_get gives NaN, every comparison is written to fail on NaN).
 */
#include "testcase.h"
#include "testutil.h"

/* |a - b| <= tol |b|, false for NaN */
static int near(double a, double b, double tol) { return fabs(a - b) <= tol * fabs(b); }

static void reaction_keys(const char **sets, int *n, const char *label)
{
  static char buf[32][96];
  static const char *comp[5] = {"fx", "fy", "fz", "mx", "my"};
  for (int i = 0; i < 5; i++) {
    snprintf(buf[3 * i], 96, "monitor.r%s.type=reaction", comp[i]);
    snprintf(buf[3 * i + 1], 96, "monitor.r%s.label=%s", comp[i], label);
    snprintf(buf[3 * i + 2], 96, "monitor.r%s.comp=%s", comp[i], comp[i]);
    sets[(*n)++] = buf[3 * i];
    sets[(*n)++] = buf[3 * i + 1];
    sets[(*n)++] = buf[3 * i + 2];
  }
}

int main(void)
{
  char msg[1024], out[256];
  snprintf(out, sizeof out, "/tmp/deshell_t528_%d", (int)getpid());
  tc_hist h;
  h.v = NULL;
  /* ---- cantilever, tip line load ---- */
  {
    const char *sets[32];
    int n = 0;
    sets[n++] = "solver.steps=5";
    reaction_keys(sets, &n, "left");
    int rc = tc_run("cases/cantilever_shear.ini", n, sets, out, &h, msg, sizeof msg);
    TCHECK(rc == 0, "cantilever shear: %s", msg);
    double ef = 0, em = 0;
    for (int i = 0; !rc && i < h.nrow; i++) {
      const double lam = tc_get(&h, i, "lambda"), F = 4 * lam, ux = tc_get(&h, i, "ux_tip");
      const double fx = tc_get(&h, i, "rfx"), fy = tc_get(&h, i, "rfy"), fz = tc_get(&h, i, "rfz");
      const double my = tc_get(&h, i, "rmy");
      /* (fy is not 0: the root's corner nodes carry the side supports' u_y reactions too) */
      (void)fy;
      TCHECK(near(fz, -F, 1e-8) && fabs(fx) <= 1e-8 * F, "shear step %d: root force (%g, %g, %g), the load -(0, 0, %g)",
             i + 1, fx, fy, fz, F);
      TCHECK(near(my, F * (10 + ux), 1e-8), "shear step %d: root moment M_y %.12g, the load's %.12g", i + 1, my,
             F * (10 + ux));
      ef = fmax(ef, fabs(fz + F) / F);
      em = fmax(em, fabs(my - F * (10 + ux)) / fabs(F * (10 + ux)));
    }
    printf("cantilever shear: root force error %.2e, moment error %.2e of the load's (%d steps)\n", ef, em, h.nrow);
    tc_rmdir(out);
    tc_free(&h);
  }
  /* ---- cantilever, tip moment ---- */
  {
    const char *sets[32];
    int n = 0;
    sets[n++] = "solver.steps=5";
    reaction_keys(sets, &n, "left");
    int rc = tc_run("cases/cantilever_moment.ini", n, sets, out, &h, msg, sizeof msg);
    TCHECK(rc == 0, "cantilever moment: %s", msg);
    double em = 0;
    for (int i = 0; !rc && i < h.nrow; i++) {
      const double M = 52.35987755982988 * tc_get(&h, i, "lambda"), my = tc_get(&h, i, "rmy");
      TCHECK(near(my, M, 1e-8), "moment step %d: root couple %.12g, the applied %.12g", i + 1, my, M);
      TCHECK(fabs(tc_get(&h, i, "rfx")) <= 1e-8 * M && fabs(tc_get(&h, i, "rfz")) <= 1e-8 * M,
             "moment step %d: a root force under a pure moment", i + 1);
      em = fmax(em, fabs(my - M) / M);
    }
    printf("cantilever moment: root couple error %.2e of the applied moment (%d steps)\n", em, h.nrow);
    tc_rmdir(out);
    tc_free(&h);
  }
  /* ---- the frame-held pre-stretched membrane ---- */
  {
    const char *sets[] = {"monitor.fx.type=reaction",    "monitor.fx.label=right",     "monitor.fx.comp=fx",
                          "monitor.fy.type=reaction",    "monitor.fy.label=top",       "monitor.fy.comp=fy",
                          "monitor.nxx.type=membrane",   "monitor.nxx.point=0.001,0.002,0", "monitor.nxx.comp=nxx",
                          "monitor.nyy.type=membrane",   "monitor.nyy.point=0.001,0.002,0", "monitor.nyy.comp=nyy",
                          "monitor.nxy.type=membrane",   "monitor.nxy.point=0.001,0.002,0", "monitor.nxy.comp=nxy"};
    int rc = tc_run("cases/prestretch_patch.ini", 15, sets, out, &h, msg, sizeof msg);
    TCHECK(rc == 0 && h.nrow == 1, "prestretch patch: %s", msg);
    const double l1 = 3, l2 = 0.6, l3 = 1 / (l1 * l2), mu1 = 6830, mu2 = 19270, t3 = 0.001 * l3, L = 0.008;
    const double s1 = mu1 * (l1 * l1 - l3 * l3) - mu2 * (1 / (l1 * l1) - 1 / (l3 * l3));
    const double s2 = mu1 * (l2 * l2 - l3 * l3) - mu2 * (1 / (l2 * l2) - 1 / (l3 * l3));
    const double fx = h.nrow ? tc_get(&h, 0, "fx") : NAN, fy = h.nrow ? tc_get(&h, 0, "fy") : NAN;
    printf("pre-stretched frame: right edge %.15g N (analytic %.15g), top edge %.15g N (analytic %.15g)\n", fx,
           s1 * t3 * L, fy, s2 * t3 * L);
    TCHECK(near(fx, s1 * t3 * L, 1e-10), "frame force on the right edge %.15g, analytic %.15g", fx, s1 * t3 * L);
    TCHECK(near(fy, s2 * t3 * L, 1e-10), "frame force on the top edge %.15g, analytic %.15g", fy, s2 * t3 * L);
    const double nxx = h.nrow ? tc_get(&h, 0, "nxx") : NAN, nyy = h.nrow ? tc_get(&h, 0, "nyy") : NAN;
    const double nxy = h.nrow ? tc_get(&h, 0, "nxy") : NAN;
    printf("pre-stretched membrane resultant: N_xx %.15g N/m (analytic %.15g), N_yy %.15g (%.15g), N_xy %.3g\n", nxx,
           s1 * t3, nyy, s2 * t3, nxy);
    TCHECK(near(nxx, s1 * t3, 1e-10) && near(nyy, s2 * t3, 1e-10) && fabs(nxy) <= 1e-10 * s1 * t3,
           "membrane resultant (%.15g, %.15g, %.3g), analytic (%.15g, %.15g, 0)", nxx, nyy, nxy, s1 * t3, s2 * t3);
    tc_rmdir(out);
    tc_free(&h);
  }
  /* ---- charge, capacitance, volume of the uniform plate ---- */
  {
    const char *sets[] = {"monitor.q.type=charge", "monitor.c.type=capacitance", "monitor.v.type=volume",
                          "bc.lift.uz=1e-3", "solver.method=load", "solver.steps=6", "load.V=30000",
                          "solver.stop_monitor="};
    int rc = tc_run("cases/plate_pullin.ini", 8, sets, out, &h, msg, sizeof msg);
    TCHECK(rc == 0, "plate: %s", msg);
    const double A = 1e-4, t = 1e-3, eps = 4e-11;
    double eq = 0, ec = 0, ev = 0;
    for (int i = 0; !rc && i < h.nrow; i++) {
      const double s = tc_get(&h, i, "stretch"), V = tc_get(&h, i, "V"), lam = tc_get(&h, i, "lambda");
      const double Q = tc_get(&h, i, "q"), C = tc_get(&h, i, "c"), vol = tc_get(&h, i, "v");
      const double Qex = eps * V * A * pow(s, 4) / t, vex = lam * 1e-3 * A * s * s / 3;
      TCHECK(near(Q, Qex, 1e-12), "plate step %d: charge %.15g, exact %.15g", i + 1, Q, Qex);
      TCHECK(near(C, Qex / V, 1e-12), "plate step %d: capacitance %.15g, exact %.15g", i + 1, C, Qex / V);
      TCHECK(near(vol, vex, 1e-9), "plate step %d: volume %.15g, exact %.15g", i + 1, vol, vex);
      eq = fmax(eq, fabs(Q - Qex) / Qex);
      ec = fmax(ec, fabs(C - Qex / V) / (Qex / V));
      ev = fmax(ev, fabs(vol - vex) / vex);
    }
    TCHECK(h.nrow >= 5, "plate: %d steps", h.nrow);
    printf("uniform plate (%d steps): charge error %.2e, capacitance error %.2e, volume error %.2e\n", h.nrow, eq, ec,
           ev);
    tc_rmdir(out);
    tc_free(&h);
  }
  free(h.v);
  return tdone();
}
