/* tests/t205_prestretch_bending.c: the bending Hessian of the pre-stretched membrane (the
 * negative eigenvalues of the flat VHB 4910 state in cases/wrinkling.ini) and its effect on the HHJ
 * discretisation.
 *
 * (1) Pointwise. At the flat pre-stretched state (lp1 = 3 along x, lp2 = 0.6, E = kappa = 0, thickness
 *     unknowns at equilibrium: lam_0 = 1/(lp1 lp2), lam_1 = 0, p from the stationarity) the through-
 *     thickness density w (runtime/shell/thickness.c, Mooney-Rivlin shell kernel, K = 2, exact kinematics)
 *     with its thickness unknowns condensed has the bending Hessian D = d2w/dkappa2 (covariant
 *     kappa_11, kappa_12 once, kappa_22 on a = identity). The 3D-stretch kinematics give it in closed
 *     form (normals normal, F(xi) = (I - zeta kappa) in-plane, lam(xi) from incompressibility,
 *     zeta' = lam; derived with SymPy; L_i = lp_i^2, P = (lp1 lp2)^5):
 *       D11 = t0^3 (mu1 + mu2 L2) / (3 P),   D22 (kappa_22^2) = t0^3 (mu1 + mu2 L1) / (3 P),
 *       D1122 = t0^3 (2 L1^2 L2^2 mu2 - L1^2 L2 mu1 - L1 L2^2 mu1 + (L1 + L2) mu2 + 6 mu1) / (24 P),
 *       Dtw (kappa_12^2) = t0^3 (-2 L1^2 L2^2 mu2 + L1^2 L2 mu1 + L1 L2^2 mu1 + 3 (L1 + L2) mu2 + 2 mu1) / (12 P);
 *     without pre-stretch this is the plate D = (mu1 + mu2) t0^3 / 3 with nu = 1/2. Checked to 1e-9.
 *     The stiffness of cylindrical bending (rank-one kappa = k n n^T, n = (cos th, sin th)),
 *       D(th) = D11 c^4 + (2 D1122 + Dtw) c^2 s^2 + D22 s^4 = t0^3 (mu1 + mu2 (L2 c^2 + L1 s^2)) / (3 P) > 0,
 *     is positive for every law and stretch (for neo-Hooke D(0) = mu h^3 lam3^2 / 3, h = t0 lam3, the 3D
 *     incremental plane-strain bending stiffness of the pre-stressed incompressible plate): the
 *     continuum shell (and the 3D body) is stable in tension at every wavelength. But D itself is
 *     indefinite when nu_b = D1122 / sqrt(D11 D22) is outside (-1, 1): its negative direction is a
 *     saddle kappa_11 ~ -kappa_22, whose energy only the null Lagrangian det kappa separates from a
 *     positive form (D - D1122 N with N the det form is positive definite). For lp = (3, 0.6):
 *     nu_b = 1.0508 for VHB 4910 (D has the eigenvalue -2.3369e-8 N m at t0 = 1 mm), 0.843 for VHB
 *     4905, 0.787 for VHB 9473, -3.04 for neo-Hooke; |nu_b| < 1 exactly for 0.2815 < mu2/mu1 < 2.6256.
 *     The shell density reproduces D, nu_b and the smallest eigenvalue of D to round-off (measured
 *     <= 1.8e-15 relative to |D| or to 1 + |nu_b|; tolerances 1.5e-14 and 1.5e-15 (1 + |nu_b|)), the
 *     rank-one stiffness likewise. With the coupled
 *     field (K_E = 1) at the frame-held flat state the voltage lowers nu_b of VHB 4910 (1.0423 at 875 V,
 *     1.0398 at 1 kV), which stays above 1 (the staged run's negative eigenvalues).
 * (2) Discrete. The HHJ element pairs the moments with an independent, element-local curvature kappa
 *     (FORMULATION §6), which the hybrid rotations alpha can drive into non-Hessian (saddle) fields:
 *     the discrete energy is bounded below only if D is positive definite, not just on rank-one kappa.
 *     cases/prestretch_patch.ini (8 mm square, u = 0 on the boundary, t0 = 1 mm, k = 3): the count of
 *     negative eigenvalues of the flat state (neg_eig) is 0 for mu2/mu1 = 0.30 and 2.60 (D definite),
 *     > 0 for 0.27 and 2.65 (D indefinite: the analytic bounds above, within 1 %); 0 for the VHB 4905
 *     and 9473 materials and > 0 for VHB 4910, growing under refinement (measured 4 on 4 x 4 cells,
 *     36 on 8 x 8): mesh-scale modes, not an instability of the flat membrane.
 */
#include "testcase.h"
#include "testutil.h"
#include "shell/thickness.h"

/* the membranes of the paper's Table 1 (tests/testwrinkle.h) and the scene's pre-stretch */
typedef struct { const char *name; double t0, mu1, mu2; } membrane;
static const membrane TW_MEMBRANES[3] = {{"VHB9473", 0.25e-3, 9000, 17810},
                                        {"VHB4905", 0.50e-3, 8960, 19050},
                                        {"VHB4910", 1.00e-3, 6830, 19270}};
static const double tw_lp1 = 3, tw_lp2 = 0.6, tw_eps = 4.16e-11;

/* closed-form bending Hessian (D11, D1122, Dtw, D22) of the flat pre-stretched state */
static void D_exact(double t0, double mu1, double mu2, double l1, double l2, double D[4])
{
  const double L1 = l1 * l1, L2 = l2 * l2, P = pow(l1 * l2, 5), t3 = t0 * t0 * t0;
  D[0] = t3 * (mu1 + mu2 * L2) / (3 * P);
  D[1] = t3 * (2 * L1 * L1 * L2 * L2 * mu2 - L1 * L1 * L2 * mu1 - L1 * L2 * L2 * mu1 + (L1 + L2) * mu2 + 6 * mu1) / (24 * P);
  D[2] = t3 * (-2 * L1 * L1 * L2 * L2 * mu2 + L1 * L1 * L2 * mu1 + L1 * L2 * L2 * mu1 + 3 * (L1 + L2) * mu2 + 2 * mu1) /
         (12 * P);
  D[3] = t3 * (mu1 + mu2 * L1) / (3 * P);
}

/* D from the shell density: thickness unknowns solved at E = kappa = 0, then condensed. D[3][3] in
 * (kappa_11, kappa_12, kappa_22). Returns 0 or nonzero on failure. */
static int D_kernel(ds_ctx *ctx, double t0, double mu1, double mu2, double l1, double l2, double V, double D[3][3])
{
  const double prm[3] = {mu1, mu2, tw_eps};
  ds_thick_opts o = {DS_MODEL_SHELL, "mooneyrivlin", 2, 1, V != 0 ? DS_EFIELD_COUPLED : DS_EFIELD_NONE, DS_KIN_EXACT, 0, 1, 1,
                     t0, prm, V != 0 ? 3 : 2};
  ds_thick *th;
  if (ds_thick_create(ctx, &o, &th))
    return 1;
  const int n = ds_thick_nunk(th), nl = n - 6;
  const double a[3] = {1, 0, 1}, b[3] = {0, 0, 0}, pre[4] = {l1 * l1, 0, l2 * l2, l1 * l2};
  double y[16], g[16], H[256], w;
  ds_thick_initial(th, pre, y);
  int rc = 0;
  for (int it = 0; it < 6 && !rc; it++) { /* Newton on the thickness unknowns (lam_i, p_i) */
    rc = ds_thick_eval(th, a, b, pre, V, y, &w, g, H, NULL);
    double A[64], r[8], dy[8];
    for (int i = 0; i < nl; i++) {
      r[i] = -g[6 + i];
      for (int j = 0; j < nl; j++)
        A[i * nl + j] = H[(6 + i) * n + 6 + j];
    }
    if (!rc)
      rc = tsolve(nl, A, r, dy);
    for (int i = 0; i < nl && !rc; i++)
      y[6 + i] += dy[i];
  }
  if (!rc)
    rc = ds_thick_eval(th, a, b, pre, V, y, &w, g, H, NULL);
  for (int i = 0; i < nl && !rc; i++)
    if (!(fabs(g[6 + i]) <= 1e-9 * (fabs(y[6 + i]) + 1) * t0 * (mu1 + mu2))) /* NaN is not converged */
      rc = 2;
  /* D = H_kk - H_kl H_ll^-1 H_lk */
  for (int c = 0; c < 3 && !rc; c++) {
    double A[64], r[8], z[8];
    for (int i = 0; i < nl; i++) {
      r[i] = H[(6 + i) * n + 3 + c];
      for (int j = 0; j < nl; j++)
        A[i * nl + j] = H[(6 + i) * n + 6 + j];
    }
    rc = tsolve(nl, A, r, z);
    for (int rr = 0; rr < 3 && !rc; rr++) {
      double s = H[(3 + rr) * n + 3 + c];
      for (int i = 0; i < nl; i++)
        s -= H[(3 + rr) * n + 6 + i] * z[i];
      D[rr][c] = s;
    }
  }
  ds_thick_destroy(&th);
  return rc;
}

/* neg_eig of the pre-stretched patch (cases/prestretch_patch.ini) with the given constants and cells */
static int patch_neg(double mu1, double mu2, int ncell, int id)
{
  char s1[64], s2[64], s3[64], s4[64], out[256], msg[1024];
  snprintf(s1, sizeof s1, "material.mu1=%.17g", mu1);
  snprintf(s2, sizeof s2, "material.mu2=%.17g", mu2);
  snprintf(s3, sizeof s3, "mesh.nx=%d", ncell);
  snprintf(s4, sizeof s4, "mesh.ny=%d", ncell);
  const char *sets[] = {s1, s2, s3, s4};
  snprintf(out, sizeof out, "/tmp/deshell_t205_%d_%d", (int)getpid(), id);
  tc_hist h;
  h.v = NULL;
  int rc = tc_run("cases/prestretch_patch.ini", 4, sets, out, &h, msg, sizeof msg);
  TCHECK(rc == 0 && h.nrow == 1, "patch mu1 %g mu2 %g %d cells: run failed (%d): %s", mu1, mu2, ncell, rc, msg);
  const int neg = (rc == 0 && h.nrow == 1) ? tc_geti(&h, 0, "neg_eig") : -1;
  free(h.v);
  tc_rmdir(out);
  return neg;
}

int main(void)
{
  ds_ctx *ctx;
  TCHECK(ds_ctx_create(&ctx) == 0, "ctx");
  const double l1 = tw_lp1, l2 = tw_lp2, L1 = l1 * l1, L2 = l2 * l2;
  /* (1) pointwise: the three membranes of Table 1, neo-Hooke (mu2 = 0), and no pre-stretch */
  typedef struct { const char *name; double t0, mu1, mu2, l1, l2; } mat;
  const mat ms[5] = {{"VHB9473", TW_MEMBRANES[0].t0, TW_MEMBRANES[0].mu1, TW_MEMBRANES[0].mu2, l1, l2},
                     {"VHB4905", TW_MEMBRANES[1].t0, TW_MEMBRANES[1].mu1, TW_MEMBRANES[1].mu2, l1, l2},
                     {"VHB4910", TW_MEMBRANES[2].t0, TW_MEMBRANES[2].mu1, TW_MEMBRANES[2].mu2, l1, l2},
                     {"neo-Hooke", 1e-3, 6830, 0, l1, l2},
                     {"VHB4910, no pre-stretch", 1e-3, 6830, 19270, 1, 1}};
  for (int im = 0; im < 5; im++) {
    const mat *M = &ms[im];
    double D[3][3], De[4];
    int rc = D_kernel(ctx, M->t0, M->mu1, M->mu2, M->l1, M->l2, 0.0, D);
    TCHECK(rc == 0, "%s: thickness solve / condensation failed (%d): %s", M->name, rc, ds_ctx_message(ctx));
    if (rc)
      continue;
    D_exact(M->t0, M->mu1, M->mu2, M->l1, M->l2, De);
    const double Dk[4] = {D[0][0], D[0][2], D[1][1], D[2][2]}, sc = tmax(fabs(De[0]), fabs(De[3]));
    double err = fabs(D[0][1]) + fabs(D[1][2]) + fabs(D[0][2] - D[2][0]);
    for (int i = 0; i < 4; i++)
      err = tmax(err, fabs(Dk[i] - De[i]));
    err /= sc;
    const double nub = D[0][2] / sqrt(D[0][0] * D[2][2]), nube = De[1] / sqrt(De[0] * De[3]);
    /* smallest eigenvalue of D: of the (11, 22) block or the twist; the same of the closed form */
    const double mid = 0.5 * (D[0][0] + D[2][2]), rad = hypot(0.5 * (D[0][0] - D[2][2]), D[0][2]);
    const double emin = tmin(mid - rad, D[1][1]);
    const double emine = tmin(0.5 * (De[0] + De[3]) - hypot(0.5 * (De[0] - De[3]), De[1]), De[2]);
    /* rank-one stiffness vs closed form; positive */
    double r1err = 0, r1min = INFINITY;
    for (int k = 0; k <= 180; k++) {
      const double th = M_PI * k / 180, c = cos(th), s = sin(th);
      const double q = D[0][0] * c * c * c * c + (2 * D[0][2] + D[1][1]) * c * c * s * s + D[2][2] * s * s * s * s;
      const double qe = pow(M->t0, 3) * (M->mu1 + M->mu2 * (M->l2 * M->l2 * c * c + M->l1 * M->l1 * s * s)) /
                        (3 * pow(M->l1 * M->l2, 5));
      r1err = tmax(r1err, fabs(q - qe) / sc);
      r1min = tmin(r1min, q);
    }
    /* the det-shifted form D - D1122 N: diag(D11, Dtw + 2 D1122, D22) */
    const double sh = tmin(tmin(D[0][0], D[2][2]), D[1][1] + 2 * D[0][2]);
    printf("%-24s t0 = %.2f mm: D11 %.6e D1122 %.6e Dtw %.6e D22 %.6e N m (closed form %.1e); nu_b = %.5f, "
           "min eig %.5e; rank-one min %.4e (closed form %.1e); det-shifted min %.4e\n",
           M->name, M->t0 * 1e3, D[0][0], D[0][2], D[1][1], D[2][2], err, nub, emin, r1min, r1err, sh);
    TFIG(M->name, "D vs closed form", err, "<=", 1.5e-14);
    TFIG(M->name, "rank-one D vs closed form", r1err, "<=", 1.5e-14);
    TFIG(M->name, "min rank-one stiffness [N m]", r1min, ">", 0);
    TFIG(M->name, "min eig of det-shifted D [N m]", sh, ">", 0);
    tinfo(M->name, "nu_b", nub);
    TFIG(M->name, "|nu_b - closed form|", fabs(nub - nube), "<=", 1.5e-15 * (1 + fabs(nube)));
    tinfo(M->name, "min eig of D [N m]", emin);
    TFIG(M->name, "|min eig - closed form| / |D|", fabs(emin - emine) / sc, "<=", 1.5e-14);
    TCHECK((fabs(nub) > 1) == (emin < 0), "%s: nu_b = %.4f but min eig %.3e", M->name, nub, emin);
  }
  /* the mu2/mu1 interval of a definite D: (A r + B)^2 = 64 (1 + L2 r)(1 + L1 r) */
  const double A = 2 * L1 * L1 * L2 * L2 + L1 + L2, B = 6 - L1 * L1 * L2 - L1 * L2 * L2;
  const double qa = A * A - 64 * L1 * L2, qb = 2 * A * B - 64 * (L1 + L2), qc = B * B - 64;
  const double rlo = (-qb - sqrt(qb * qb - 4 * qa * qc)) / (2 * qa), rhi = (-qb + sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
  printf("D definite for %.4f < mu2/mu1 < %.4f (pre-stretch %g, %g)\n", rlo, rhi, l1, l2);
  tinfo("definite D", "lowest mu2/mu1", rlo);
  tinfo("definite D", "highest mu2/mu1", rhi);
  /* the voltage (coupled field, K_E = 1, frame-held flat state) lowers nu_b of VHB 4910, which stays
   * above 1 (D indefinite: the staged run's negative eigenvalues) at 875 V and 1 kV */
  const double Vs[3] = {0, 875, 1000};
  double nubV[3] = {NAN, NAN, NAN};
  for (int i = 0; i < 3; i++) {
    double D[3][3];
    const membrane *M = &TW_MEMBRANES[2];
    int rc = D_kernel(ctx, M->t0, M->mu1, M->mu2, l1, l2, Vs[i], D);
    TCHECK(rc == 0, "VHB4910 at %g V: thickness solve failed (%d): %s", Vs[i], rc, ds_ctx_message(ctx));
    nubV[i] = rc ? NAN : D[0][2] / sqrt(D[0][0] * D[2][2]);
    printf("VHB4910 at %6.0f V: nu_b = %.5f\n", Vs[i], nubV[i]);
    tinfo(tfmt("VHB4910 at %g V", Vs[i]), "nu_b", nubV[i]);
  }
  TFIG("VHB4910 at 875 V", "nu_b(0 V) - nu_b", nubV[0] - nubV[1], ">", 0);
  TFIG("VHB4910 at 1000 V", "nu_b(875 V) - nu_b", nubV[1] - nubV[2], ">", 0);
  TFIG("VHB4910 at 1000 V", "nu_b", nubV[2], ">", 1);
  ds_ctx_destroy(&ctx);

  /* (2) discrete: the patch's negative eigenvalues follow the definiteness of D */
  const double mu1 = TW_MEMBRANES[2].mu1;
  const double rs[4] = {0.27, 0.30, 2.60, 2.65};
  for (int i = 0; i < 4; i++) {
    const int neg = patch_neg(mu1, rs[i] * mu1, 8, i);
    const int indef = rs[i] < rlo || rs[i] > rhi;
    printf("patch 8 x 8, mu2/mu1 = %.2f (D %s): neg_eig %d\n", rs[i], indef ? "indefinite" : "definite", neg);
    TFIG(tfmt("patch 8 x 8, mu2/mu1 = %.2f (D %s)", rs[i], indef ? "indefinite" : "definite"), "neg_eig", neg,
         indef ? ">" : "==", 0);
  }
  for (int im = 0; im < 2; im++) {
    const int neg = patch_neg(TW_MEMBRANES[im].mu1, TW_MEMBRANES[im].mu2, 8, 10 + im);
    printf("patch 8 x 8, %s material: neg_eig %d\n", TW_MEMBRANES[im].name, neg);
    TFIG(tfmt("patch 8 x 8, %s", TW_MEMBRANES[im].name), "neg_eig", neg, "==", 0);
  }
  const int n4 = patch_neg(mu1, TW_MEMBRANES[2].mu2, 4, 20), n8 = patch_neg(mu1, TW_MEMBRANES[2].mu2, 8, 21);
  printf("patch, VHB4910: neg_eig %d (4 x 4 cells), %d (8 x 8)\n", n4, n8);
  TFIG("patch 4 x 4, VHB4910", "neg_eig", n4, ">", 0);
  TFIG("patch 8 x 8, VHB4910", "neg_eig", n8, ">", n4);
  return tdone();
}
