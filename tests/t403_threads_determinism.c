/* tests/t403_threads_determinism.c: the OpenMP element loop gives the same bits with 1 and 2 threads
 * (elements are assembled colour by colour, so every matrix and residual entry receives its
 * contributions in a fixed order): the whole load path of cases/arc_planestrain.ini, every monitor
 * and Newton count of every step (every history column but wall_s), compared with ==.
 * TEST_TIMEOUT: 300
 */
#include "testcase.h"
#include "testutil.h"

int main(void)
{
  tc_hist h[2];
  const char *s1[1] = {"solver.threads=1"}, *s2[1] = {"solver.threads=2"};
  char msg[512];
  int r1 = tc_run("cases/arc_planestrain.ini", 1, s1, "/tmp/deshell_t403_1", &h[0], msg, sizeof msg);
  TCHECK(r1 == 0, "1 thread: %s", msg);
  int r2 = tc_run("cases/arc_planestrain.ini", 1, s2, "/tmp/deshell_t403_2", &h[1], msg, sizeof msg);
  TCHECK(r2 == 0, "2 threads: %s", msg);
  if (!r1 && !r2) {
    TCHECK(h[0].nrow == h[1].nrow, "different step counts %d / %d", h[0].nrow, h[1].nrow);
    TCHECK(h[0].ncol == h[1].ncol, "different column counts %d / %d", h[0].ncol, h[1].ncol);
    /* every column but the wall time, compared with == (NaN != NaN counts as a difference) */
    int diff = 0, ncmp = 0;
    for (int c = 0; c < h[0].ncol; c++) {
      const char *nm = h[0].name[c];
      if (!strcmp(nm, "wall_s"))
        continue;
      for (int r = 0; r < h[0].nrow && r < h[1].nrow; r++) {
        const double a = tc_get(&h[0], r, nm), b = tc_get(&h[1], r, nm);
        ncmp++;
        if (!(a == b)) {
          diff++;
          printf("step %d %s: %.17g vs %.17g\n", r + 1, nm, a, b);
        }
      }
    }
    printf("%d steps, %d columns, %d differing values between 1 and 2 threads\n", h[0].nrow, h[0].ncol, diff);
    TFIG("arc_planestrain, 1 vs 2 threads", "values compared", ncmp, ">=", 5 * h[0].nrow);
    TFIG("arc_planestrain, 1 vs 2 threads", "differing values", diff, "==", 0);
    tc_free(&h[0]);
    tc_free(&h[1]);
  }
  tc_rmdir("/tmp/deshell_t403_1");
  tc_rmdir("/tmp/deshell_t403_2");
  return tdone();
}
