/* tests/t515_neohooke_koiter.c: the incompressible neo-Hooke 3D-stretch shell without field reduces to
 * the Koiter shell at small strain. Cantilever of cases/cantilever_moment.ini at 5 % of the moment
 * (curvature strain t/(2R) = 1.3e-3): neo-Hooke mu = E/3 (K = 2, exact kinematics) against Koiter
 * E = 1.2e6 with nu = 1/2 (incompressible plane stress). The difference is O(strain) = 1e-3 at most
 * from nonlinear material terms: measured 1.4e-4 (ux_tip, the shortening, second order in the
 * rotation) and 2.3e-6 (uz_tip); asserted below 1e-3 and 2e-5.
 * TEST_TIMEOUT: 300
 */
#include "testcase.h"
#include "testutil.h"

/* copy the cantilever scene with its [material] section replaced by neo-Hooke mu = E/3 */
static int write_nh_case(const char *dst)
{
  FILE *in = fopen("cases/cantilever_moment.ini", "r"), *out = fopen(dst, "w");
  if (!in || !out) {
    if (in) fclose(in);
    if (out) fclose(out);
    return -1;
  }
  char line[1024];
  while (fgets(line, sizeof line, in)) {
    if (!strncmp(line, "law = koiter", 12))
      fputs("law = neohooke\nmu = 4e5\n", out);
    else if (strncmp(line, "E = ", 4) && strncmp(line, "nu = ", 5))
      fputs(line, out);
  }
  fclose(in);
  return fclose(out);
}

int main(void)
{
  char nhcase[128];
  snprintf(nhcase, sizeof nhcase, "/tmp/deshell_t515_%d.ini", (int)getpid());
  TCHECK(write_nh_case(nhcase) == 0, "cannot write %s", nhcase);
  const char *nh[2] = {"solver.lambda=0.05", "solver.steps=2"};
  const char *ko[3] = {"material.nu=0.5", "solver.lambda=0.05", "solver.steps=2"};
  tc_hist a, b;
  char msg[512];
  int ra = tc_run(nhcase, 2, nh, "/tmp/deshell_t515_nh", &a, msg, sizeof msg);
  remove(nhcase);
  TCHECK(ra == 0, "neo-Hooke run: %s", msg);
  int rb = tc_run("cases/cantilever_moment.ini", 3, ko, "/tmp/deshell_t515_ko", &b, msg, sizeof msg);
  TCHECK(rb == 0, "Koiter run: %s", msg);
  if (!ra && !rb) {
    TCHECK(fabs(tc_last(&a, "lambda") - 0.05) < 1e-12 && fabs(tc_last(&b, "lambda") - 0.05) < 1e-12,
           "the runs did not reach lambda = 0.05");
    double ux1 = tc_last(&a, "ux_tip"), uz1 = tc_last(&a, "uz_tip");
    double ux2 = tc_last(&b, "ux_tip"), uz2 = tc_last(&b, "uz_tip");
    double ex = fabs(ux1 - ux2) / fabs(ux2), ez = fabs(uz1 - uz2) / fabs(uz2);
    printf("neo-Hooke tip (%.8f, %.8f), Koiter nu=1/2 (%.8f, %.8f): relative differences %.2e, %.2e\n", ux1, uz1,
           ux2, uz2, ex, ez);
    TFIG("neo-Hooke vs Koiter nu = 1/2", "ux_tip rel. difference", ex, "<", 1e-3);
    TFIG("neo-Hooke vs Koiter nu = 1/2", "uz_tip rel. difference", ez, "<", 2e-5);
  }
  tc_free(&a);
  tc_free(&b);
  tc_rmdir("/tmp/deshell_t515_nh");
  tc_rmdir("/tmp/deshell_t515_ko");
  return tdone();
}
