/* tests/t524_wrinkling_prestretch.c: the pre-stretch and gravity stages of the wrinkling scene
 * (cases/wrinkling.ini, paper §5.2) on its coarse test mesh (129 k = 3 triangles), for the three
 * membranes of the paper's Table 1.
 * (1) The pre-stretch stage alone (one load-control step with nothing ramped, ds_solve_path on the
 *     loaded scene, whose gravity and voltage wait for their stages): the membrane stays flat
 *     (|u| <= 7e-15 of the window), the thickness stretch is lam_0 = 1/(lp1 lp2) and lam_1 = 0 in every
 *     element to 7e-13, and the frame carries the analytic membrane stress of the pre-stretched
 *     state: the x-reaction on the edge x = a/2 is sigma_1 t0 lam3 b and the y-reaction on y = b/2
 *     is sigma_2 t0 lam3 a/2 with sigma_i = (mu1 + mu2 lp_j^2)(lp_i^2 - lam3^2), lam3 = 1/(lp1 lp2)
 *     (incompressible Mooney-Rivlin under plane stress), to 8e-15 and 4e-14 (the state is uniform and the
 *     Regge membrane strain of u = 0 exact, so only round-off separates them: measured 6.8e-16, 6.6e-14,
 *     7.3e-16, 3.9e-15 for the four figures; tolerances about 10 times these). The reactions are the
 *     uncondensed element residuals at the constrained dofs (ds_model_element_system).
 * (2) The staged run `load.stages = prestretch, gravity` (load.V = 0): history column stage = 1, 2,
 *     V = 0, and the sag at the window centre vs the membrane solution of the pre-stressed rectangle
 *     under the dead weight q = rho g t0 lam3 (double sine series, w = 0 on the frame; 400 x 400 odd
 *     terms): tolerance 3e-3 (the coarse mesh, measured <= 1e-3) plus the bending correction of the
 *     dominant mode D (pi/b)^2 / T_y (1e-4 - 2e-3; D = (mu1 + mu2) h^3 / 3, h = t0 lam3).
 */
#include "shell/element.h"
#include "shell/model.h"
#include "solve/solve.h"
#include "testcase.h"
#include "testutil.h"

typedef struct { const char *name; double t0, rho, mu1, mu2; } membrane;

int main(void)
{
  const membrane mem[3] = {{"VHB9473", 0.25e-3, 1050, 9000, 17810},
                           {"VHB4905", 0.50e-3, 960, 8960, 19050},
                           {"VHB4910", 1.00e-3, 960, 6830, 19270}};
  const double lp1 = 3, lp2 = 0.6, l3 = 1 / (lp1 * lp2), a = 0.06, b = 0.04, g = 9.81;
  for (int im = 0; im < 3; im++) {
    const membrane *M = &mem[im];
    char st[4][96];
    snprintf(st[0], sizeof st[0], "geometry.t=%.17g", M->t0);
    snprintf(st[1], sizeof st[1], "material.density=%.17g", M->rho);
    snprintf(st[2], sizeof st[2], "material.mu1=%.17g", M->mu1);
    snprintf(st[3], sizeof st[3], "material.mu2=%.17g", M->mu2);
    const char *sets[8] = {st[0], st[1], st[2], st[3], "mesh.options=set.h=0.007 set.hf=0.0035", NULL, NULL, NULL};
    const double s1 = (M->mu1 + M->mu2 * lp2 * lp2) * (lp1 * lp1 - l3 * l3);
    const double s2 = (M->mu1 + M->mu2 * lp1 * lp1) * (lp2 * lp2 - l3 * l3);
    const double h = M->t0 * l3;
    /* (1) the pre-stretch step alone */
    {
      ds_ctx *ctx;
      TCHECK(ds_ctx_create(&ctx) == 0, "ctx");
      ds_ctx_set_verbosity(ctx, DS_LOG_QUIET);
      ds_case *c = NULL;
      int rc = ds_case_load(ctx, "cases/wrinkling.ini", 5, sets, &c);
      TCHECK(rc == 0, "%s: load: %s", M->name, ds_ctx_message(ctx));
      if (rc) {
        ds_ctx_destroy(&ctx);
        continue;
      }
      ds_model *m = ds_case_model(c);
      ds_solver_opts o = *ds_case_solver_opts(c);
      o.method = DS_PATH_LOAD;
      o.nsteps = 1;
      o.lambda_end = 1;
      o.locate = 0;
      ds_solve_stats ss;
      rc = ds_solve_path(ctx, ds_case_problem(c), &o, NULL, NULL, &ss);
      TCHECK(rc == 0, "%s: pre-stretch step: %s", M->name, ds_ctx_message(ctx));
      const ds_mesh *me = ds_case_mesh(c);
      const double *x = ds_model_x(m), *Y = ds_model_Y(m);
      double umax = 0, elam = 0;
      for (int i = 0; i < 3 * me->nnode; i++)
        umax = tmax(umax, fabs(x[i]));
      const int nY = ds_model_nY(m);
      const double pts[4][2] = {{0, 0}, {1, 0}, {0, 1}, {1.0 / 3, 1.0 / 3}};
      for (int e = 0; e < me->nelem; e++)
        for (int q = 0; q < 4; q++) {
          double vals[64];
          ds_elem_eval_locals(ds_model_space(m), Y + (size_t)e * nY, pts[q], vals);
          elam = tmax(elam, fabs(vals[6] - l3) / l3); /* lam_0 */
          elam = tmax(elam, fabs(vals[7]));           /* lam_1 */
        }
      /* reactions */
      double Rx = 0, Ry = 0;
      const double tol = 1e-9 * a;
      for (int e = 0; e < me->nelem && !rc; e++) {
        const double *KUU, *KUY, *KYY, *rU, *rY;
        const int *ef;
        rc = ds_model_element_system(m, e, &KUU, &KUY, &KYY, &rU, &rY, &ef);
        TCHECK(rc == 0, "element system %d", e);
        const int *en = me->elem + (size_t)e * me->nloc;
        const int nk = me->nloc;
        for (int k = 0; k < nk && !rc; k++) {
          const double *X = me->x[en[k]];
          if (fabs(X[0] - a / 2) < tol)
            Rx += rU[3 * k];
          if (fabs(X[1] - b / 2) < tol)
            Ry += rU[3 * k + 1];
        }
      }
      const double e1 = fabs(Rx / (h * b) - s1) / s1, e2 = fabs(Ry / (h * a / 2) - s2) / s2;
      printf("%s pre-stretch: %d Newton its, max|u| %.1e m, thickness stretch rel. error %.1e, sigma_1 %.6f kPa "
             "(exact %.6f, %.1e), sigma_2 %.6f kPa (exact %.6f, %.1e)\n",
             M->name, ss.newton_total, umax, elam, Rx / (h * b) / 1e3, s1 / 1e3, e1, Ry / (h * a / 2) / 1e3, s2 / 1e3,
             e2);
      TFIG(M->name, "pre-stretch Newton iterations", ss.newton_total, ">=", 1);
      TFIG(M->name, "max |u| / a (flat)", umax / a, "<=", 7e-15);
      TFIG(M->name, "thickness stretch rel. error", elam, "<=", 7e-13);
      TFIG(M->name, "sigma_1 rel. error (reaction)", e1, "<=", 8e-15);
      TFIG(M->name, "sigma_2 rel. error (reaction)", e2, "<=", 4e-14);
      ds_case_destroy(&c);
      ds_ctx_destroy(&ctx);
    }
    /* (2) pre-stretch then gravity through the staged driver */
    {
      sets[5] = "load.V=0";
      sets[6] = "load.stages=prestretch,gravity";
      sets[7] = "load.stage_steps=1,2";
      tc_hist hi;
      hi.v = NULL;
      char msg[1024], out[256];
      snprintf(out, sizeof out, "/tmp/deshell_t524_%d_%d", (int)getpid(), im);
      int rc = tc_run("cases/wrinkling.ini", 8, sets, out, &hi, msg, sizeof msg);
      TCHECK(rc == 0, "%s: staged run failed (%d): %s", M->name, rc, msg);
      if (rc)
        continue;
      TFIG(M->name, "staged history rows", hi.nrow, "==", 3);
      for (int i = 0; i < hi.nrow; i++) {
        TCHECK(tc_geti(&hi, i, "stage") == (i == 0 ? 1 : 2), "%s: row %d in stage %g", M->name, i,
               tc_get(&hi, i, "stage"));
        TCHECK(tc_get(&hi, i, "V") == 0, "%s: voltage in row %d", M->name, i);
      }
      TCHECK(tc_get(&hi, 0, "uz_center") == 0 || fabs(tc_get(&hi, 0, "uz_center")) < 1e-15,
             "%s: sag after the pre-stretch stage alone", M->name);
      /* membrane solution T_x w,xx + T_y w,yy = -q at the centre, w = 0 on |x| = a/2, |y| = b/2 */
      const double q = M->rho * g * h, Tx = s1 * h, Ty = s2 * h;
      double w = 0;
      for (int mm = 1; mm < 800; mm += 2)
        for (int n = 1; n < 800; n += 2) {
          const double sg = (((mm - 1) / 2 + (n - 1) / 2) % 2) ? -1.0 : 1.0;
          w += sg * 16 * q / (M_PI * M_PI * mm * n) /
               (Tx * (mm * M_PI / a) * (mm * M_PI / a) + Ty * (n * M_PI / b) * (n * M_PI / b));
        }
      const double wfe = -tc_last(&hi, "uz_center"), ew = fabs(wfe - w) / w;
      /* the shell's bending adds D k^2 / T_y relative to the membrane in the dominant mode (k = pi / b, D of
       * the incompressible sheet at small strain, (mu1 + mu2) h^3 / 3); the coarse mesh adds <= 1e-3 (measured
       * 4e-4 - 9e-4), taken with a margin of 3 */
      const double D = (M->mu1 + M->mu2) * h * h * h / 3, bend = D * (M_PI / b) * (M_PI / b) / Ty;
      const double tolw = 3e-3 + bend;
      printf("%s gravity: sag at the centre %.6e m (membrane %.6e m, rel. %.2e, tolerance %.2e with bending %.1e); "
             "mid-stage %.6e m\n", M->name, wfe, w, ew, tolw, bend, -tc_get(&hi, 1, "uz_center"));
      TFIG(M->name, "sag rel. error vs membrane", ew, "<", tolw);
      tinfo(M->name, "bending correction", bend);
      tc_free(&hi);
      tc_rmdir(out);
    }
  }
  return tdone();
}
