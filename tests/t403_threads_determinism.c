/* tests/t403_threads_determinism.c: the OpenMP element loop gives the same bits with 1 and 2 threads
 * (elements are assembled colour by colour, so every matrix and residual entry receives its
 * contributions in a fixed order): the whole load path of cases/arc_planestrain.ini, every monitor
 * and Newton count of every step, compared with ==.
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
    const char *cols[] = {"lambda", "V", "ux_edge", "uy_apex", "newton_its"};
    int diff = 0;
    for (int r = 0; r < h[0].nrow && r < h[1].nrow; r++)
      for (int c = 0; c < 5; c++)
        if (tc_get(&h[0], r, cols[c]) != tc_get(&h[1], r, cols[c])) {
          diff++;
          printf("step %d %s: %.17g vs %.17g\n", r + 1, cols[c], tc_get(&h[0], r, cols[c]), tc_get(&h[1], r, cols[c]));
        }
    printf("%d steps, %d differing values between 1 and 2 threads\n", h[0].nrow, diff);
    TCHECK(diff == 0, "results depend on the thread count");
    free(h[0].v);
    free(h[1].v);
  }
  tc_rmdir("/tmp/deshell_t403_1");
  tc_rmdir("/tmp/deshell_t403_2");
  printf("%d failures\n", t_failures);
  return t_failures ? 1 : 0;
}
