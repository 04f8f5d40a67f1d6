/* tests/t512_cantilever_shear.c: cases/cantilever_shear.ini against the table of Sze, Liu & Lo (2004)
 * §3.1 (-u_tip, w_tip at lambda = 0.05 .. 1): within 1 % at every level. The table has three
 * decimals, so its own rounding (5e-4) is added to the 1 % band (it matters only for -u_tip = 0.026
 * at lambda = 0.05).
 * TEST_TIMEOUT: 600
 */
#include "testcase.h"
#include "testutil.h"

static const double REF[20][2] = {{0.026, 0.663}, {0.103, 1.309}, {0.224, 1.922}, {0.381, 2.493}, {0.563, 3.015},
                                  {0.763, 3.488}, {0.971, 3.912}, {1.184, 4.292}, {1.396, 4.631}, {1.604, 4.933},
                                  {1.807, 5.202}, {2.002, 5.444}, {2.190, 5.660}, {2.370, 5.855}, {2.541, 6.031},
                                  {2.705, 6.190}, {2.861, 6.335}, {3.010, 6.467}, {3.151, 6.588}, {3.286, 6.698}};

int main(void)
{
  tc_hist h;
  char msg[1024], out[256];
  snprintf(out, sizeof out, "/tmp/deshell_t512_%d", (int)getpid());
  int rc = tc_run("cases/cantilever_shear.ini", 0, NULL, out, &h, msg, sizeof msg);
  TCHECK(rc == 0, "run failed (%d): %s", rc, msg);
  if (rc == 0) {
    int lev = 0;
    double worst = 0;
    printf("lambda   -u_tip (ref)      w_tip (ref)     rel. errors\n");
    for (int r = 0; r < h.nrow; r++) {
      double lam = tc_get(&h, r, "lambda");
      if (!(fabs(lam * 20 - round(lam * 20)) <= 1e-9)) /* off-level rows (and NaN) */
        continue;
      int i = (int)round(lam * 20) - 1;
      if (i < 0 || i >= 20) {
        TCHECK(0, "lambda %g outside the table", lam);
        continue;
      }
      double u = -tc_get(&h, r, "ux_tip"), w = tc_get(&h, r, "uz_tip");
      double eu = fabs(u - REF[i][0]), ew = fabs(w - REF[i][1]);
      printf("%5.2f  %7.4f (%5.3f)  %7.4f (%5.3f)  %+.2f%% %+.2f%%\n", lam, u, REF[i][0], w, REF[i][1],
             100 * (u - REF[i][0]) / REF[i][0], 100 * (w - REF[i][1]) / REF[i][1]);
      worst = tmax(worst, tmax(eu / REF[i][0], ew / REF[i][1]));
      tinfo(tfmt("lambda = %.2f", lam), "-u_tip", u);
      tinfo(tfmt("lambda = %.2f", lam), "w_tip", w);
      TFIG(tfmt("lambda = %.2f", lam), "|-u_tip - table| / (1 % table + 5e-4)", eu / (0.01 * REF[i][0] + 5e-4), "<=", 1);
      TFIG(tfmt("lambda = %.2f", lam), "|w_tip - table| / (1 % table + 5e-4)", ew / (0.01 * REF[i][1] + 5e-4), "<=", 1);
      lev++;
    }
    TFIG("all levels", "levels compared", lev, "==", 20);
    tinfo("all levels", "worst relative deviation", worst);
    printf("worst relative deviation %.3e\n", worst);
    tc_free(&h);
  }
  tc_rmdir(out);
  return tdone();
}
