/* tests/t811_solid_sector.c: the 3D counterpart of cases/arc_planestrain.ini (model.solid = 3d) against
 * the semi-analytic plane-strain sector (runtime/app/reference.c) for the three field variants.
 *
 * `deshell run cases/arc_planestrain.ini --set model.solid=3d` extrudes the 31 x 1 arc into P2/P1(/P2)
 * tetrahedra; the supports act on the midsurface line, the curved faces z = 0, h are symmetry planes
 * (plane strain). Measured: ux_edge, uy_apex of the material midsurface (ux_edge_material,
 * uy_apex_material of the reference) at V = 25 kV, on two meshes refined in both directions:
 * (nx, layers) = (8, 1) and (16, 2), 6 load steps. Tolerances from the discretisation: P2 displacements
 * converge at O(h^3) (observed in the long study t813: rates 2.3-4.8 up to (32, 4), errors there
 * 1e-6..5e-5), so the test asserts an observed rate >= 2 between the two meshes for each monitor and
 * variant (a wrong model plateaus: rate ~ 0) and errors on the finer mesh below 7e-4 (ux_edge,
 * measured <= 7.3e-5) and 2e-3 (uy_apex, a small difference of displacements, measured <= 9.5e-4).
 * TEST_TIMEOUT: 600
 */
#include "app/reference.h"
#include "testcase.h"
#include "testutil.h"

int main(void)
{
  const char *vname[3] = {"coupled", "uncoupled", "constant"};
  const int vref[3] = {DS_REF_COUPLED, DS_REF_UNCOUPLED, DS_REF_CONSTANT};
  const int nx[2] = {8, 16}, nl[2] = {1, 2};
  for (int v = 0; v < 3; v++) {
    double rux = NAN, ruy = NAN, err[2][2] = {{NAN, NAN}, {NAN, NAN}};
    TCHECK(tc_arc_sector(vref[v], 1e-3, 25000, &rux, &ruy) == 0, "reference sector %s", vname[v]);
    for (int l = 0; l < 2; l++) {
      char s0[64], s1[64], s2[64], out[256], msg[2048];
      snprintf(s0, sizeof s0, "model.efield=%s", vname[v]);
      snprintf(s1, sizeof s1, "mesh.nx=%d", nx[l]);
      snprintf(s2, sizeof s2, "model.layers=%d", nl[l]);
      const char *sets[6] = {"model.solid=3d", s0, s1, s2, "solver.steps=6", "solver.threads=1"};
      snprintf(out, sizeof out, "/tmp/deshell_t811_%d_%d_%d", (int)getpid(), v, l);
      tc_hist h;
      int rc = tc_run("cases/arc_planestrain.ini", 6, sets, out, &h, msg, sizeof msg);
      TCHECK(rc == 0, "%s (%d, %d): run failed (%d): %s", vname[v], nx[l], nl[l], rc, msg);
      if (rc)
        continue;
      TCHECK(fabs(tc_last(&h, "lambda") - 1) < 1e-12, "%s: did not reach V_max", vname[v]);
      const double ux = tc_last(&h, "ux_edge"), uy = tc_last(&h, "uy_apex");
      err[l][0] = fabs(ux / rux - 1);
      err[l][1] = fabs(uy / ruy - 1);
      printf("%-9s (nx, layers) = (%2d, %d): ux_edge %.9e (exact %.9e, rel. error %.3e), uy_apex %.9e (exact %.9e, "
             "%.3e)\n", vname[v], nx[l], nl[l], ux, rux, err[l][0], uy, ruy, err[l][1]);
      if (l == 0) {
        tinfo(tfmt("%s ux_edge", vname[v]), "rel. error (8, 1)", err[l][0]);
        tinfo(tfmt("%s uy_apex", vname[v]), "rel. error (8, 1)", err[l][1]);
      }
      tc_free(&h);
      tc_rmdir(out);
    }
    for (int m = 0; m < 2; m++) {
      const double rate = log2(err[0][m] / err[1][m]);
      printf("%-9s %s: observed rate %.2f\n", vname[v], m ? "uy_apex" : "ux_edge", rate);
      const char *mn = m ? "uy_apex" : "ux_edge";
      TFIG(tfmt("%s %s", vname[v], mn), "rate (8, 1) -> (16, 2)", rate, ">=", 2.0);
      TFIG(tfmt("%s %s", vname[v], mn), "rel. error (16, 2)", err[1][m], "<", m ? 2e-3 : 7e-4);
    }
  }
  return tdone();
}
