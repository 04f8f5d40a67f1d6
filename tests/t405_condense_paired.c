/* tests/t405_condense_paired.c: the paired solve of the static condensation (two small LU factors,
 * runtime/shell/condense.c) against the pivoted LDL^T of the whole local block, on the element blocks of
 * real scenes at deformed, non-equilibrium states: the sphere (k = 2 and 3, coupled field K = 2,
 * K_E = 1: 33 and 66 local unknowns), the clamped cantilever (moments and curvatures only: no
 * thickness block) and the arc near its thin limit (t/R = 1e-3: local unknowns spanning many
 * orders of magnitude). Both solve the same equilibrated block with backward-stable methods, so
 * they differ by round-off of order eps cond(D KYY D), relative to the largest entry of each output:
 * measured (Release and Debug+ASan) at most 1.5e-15 (S), 5.5e-15 (rc, rcV), 1.1e-13 (Z), 2.1e-13 (z),
 * 7.3e-14 (zV); tolerances about 10 times these (1.5e-14, 5e-14, 1.2e-12, 2e-12, 8e-13). That the paired solve ran at all shows in results that are
 * not bitwise those of the LDL^T.
 * Also: a block without the pairing (a sigma-sigma entry set) falls back to the LDL^T and gives
 * the unpaired results bit for bit; asking for the inertia (neg) takes the LDL^T too.
 */
#include "shell/condense.h"
#include "shell/element.h"
#include "shell/model.h"
#include "solve/sparse.h"
#include "testcase.h"
#include "testutil.h"

static double reldiff(int n, const double *a, const double *b)
{
  double d = 0, s = 0;
  for (int i = 0; i < n; i++) {
    d = tmax(d, fabs(a[i] - b[i]));
    s = tmax(s, fabs(b[i]));
  }
  return s > 0 ? d / s : d;
}

typedef struct {
  double *KYY, *S, *rc, *rcV, *Z, *z, *zV;
} outs;

static void alloc_outs(outs *o, int nU, int nY)
{
  o->KYY = malloc(sizeof(double) * nY * nY);
  o->S = malloc(sizeof(double) * nU * nU);
  o->rc = malloc(sizeof(double) * nU);
  o->rcV = malloc(sizeof(double) * nU);
  o->Z = malloc(sizeof(double) * nU * nY);
  o->z = malloc(sizeof(double) * nY);
  o->zV = malloc(sizeof(double) * nY);
}

static void free_outs(outs *o)
{
  free(o->KYY);
  free(o->S);
  free(o->rc);
  free(o->rcV);
  free(o->Z);
  free(o->z);
  free(o->zV);
}

/* condense one block; every output (S, rc, rcV, Z, z, zV) is finite when the status is 0 */
static int condense(ds_condense *cd, int nU, int nY, const double *KUU, const double *KUY, const double *KYY,
                    const double *rU, const double *rY, const double *rVU, const double *rVY, outs *o, int *neg)
{
  memcpy(o->KYY, KYY, sizeof(double) * nY * nY);
  const int rc =
      ds_condense_element(cd, KUU, KUY, o->KYY, rU, rY, rVU, rVY, o->S, o->rc, o->rcV, o->Z, o->z, o->zV, neg);
  if (rc == 0) {
    TCHECK_FINITE(o->S, (long)nU * nU, "condensed S");
    TCHECK_FINITE(o->rc, nU, "condensed rc");
    TCHECK_FINITE(o->rcV, nU, "condensed rcV");
    TCHECK_FINITE(o->Z, (long)nU * nY, "recovery Z");
    TCHECK_FINITE(o->z, nY, "recovery z");
    TCHECK_FINITE(o->zV, nY, "recovery zV");
  }
  return rc;
}

static int bitwise_equal(int nU, int nY, const outs *a, const outs *b)
{
  return !memcmp(a->S, b->S, sizeof(double) * nU * nU) && !memcmp(a->rc, b->rc, sizeof(double) * nU) &&
         !memcmp(a->rcV, b->rcV, sizeof(double) * nU) && !memcmp(a->Z, b->Z, sizeof(double) * nU * nY) &&
         !memcmp(a->z, b->z, sizeof(double) * nY) && !memcmp(a->zV, b->zV, sizeof(double) * nY);
}

static void check_case(const char *label, const char *path, int nset, const char *const *sets, double lam)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return;
  ds_case *c = NULL;
  if (ds_case_load(ctx, path, nset, sets, &c)) {
    TCHECK(0, "%s: %s", path, ds_ctx_message(ctx));
    ds_ctx_destroy(&ctx);
    return;
  }
  ds_model *m = ds_case_model(c);
  const ds_elem_space *S = ds_model_space(m);
  const int nf = ds_model_nfree(m), ne = ds_model_nelem(m), nU = ds_model_nU(m), nY = ds_model_nY(m);
  const int npair = ds_elem_npair(S);
  /* a deformed, non-equilibrium state: 70 % of a Newton step at lambda = lam from the reference */
  ds_model_set_lambda(m, lam);
  double *r = calloc(nf, sizeof(double)), *dx = calloc(nf, sizeof(double));
  TCHECK(ds_model_assemble(m, r, NULL, 1) == 0, "%s: assemble", label);
  ds_sparse *A = ds_model_matrix(m);
  int frc = ds_sparse_factor(A);
  if (frc == DS_NOT_POSDEF) {
    ds_ctx_clear(ctx);
    frc = ds_sparse_factor_lu(A);
  }
  TCHECK(frc == 0, "%s: factor: %s", label, ds_ctx_message(ctx));
  TCHECK(ds_sparse_solve(A, r, dx) == 0, "%s: solve", label);
  for (int i = 0; i < nf; i++)
    dx[i] = -0.7 * dx[i];
  ds_model_update(m, dx, 0.0);

  ds_condense *cp = NULL, *cl = NULL;
  TCHECK(ds_condense_create(ctx, nU, nY, &cp) == 0 && ds_condense_create(ctx, nU, nY, &cl) == 0, "create");
  TCHECK(ds_condense_set_pairing(cp, npair) == 0, "pairing");
  TCHECK(ds_condense_set_pairing(cp, nY) != 0, "a pairing larger than nY/2 is refused");
  ds_ctx_clear(ctx);
  outs p, l;
  alloc_outs(&p, nU, nY);
  alloc_outs(&l, nU, nY);
  double *rVU = malloc(sizeof(double) * nU), *rVY = malloc(sizeof(double) * nY);
  double *KYYb = malloc(sizeof(double) * nY * nY);
  trng g = {0x9e3779b97f4a7c15ULL};
  double worst[6] = {0, 0, 0, 0, 0, 0};
  int differs = 0;
  const int nsample = ne < 24 ? ne : 24;
  for (int s = 0; s < nsample; s++) {
    const int e = (int)((long)s * ne / nsample);
    const double *KUU, *KUY, *KYY, *rU, *rY;
    const int *ef;
    TCHECK(ds_model_element_system(m, e, &KUU, &KUY, &KYY, &rU, &rY, &ef) == 0, "%s: element %d", label, e);
    /* load derivatives: any vectors (the condensation is linear in them) */
    for (int i = 0; i < nU; i++)
      rVU[i] = trng_range(&g, -1, 1) * fabs(rU[i]) + 1e-3;
    for (int j = 0; j < nY; j++)
      rVY[j] = trng_range(&g, -1, 1) * fabs(rY[j]) + 1e-3 * fabs(rY[j]);
    TCHECK(condense(cp, nU, nY, KUU, KUY, KYY, rU, rY, rVU, rVY, &p, NULL) == 0, "%s: paired %d", label, e);
    TCHECK(condense(cl, nU, nY, KUU, KUY, KYY, rU, rY, rVU, rVY, &l, NULL) == 0, "%s: ldlt %d", label, e);
    const double d[6] = {reldiff(nU * nU, p.S, l.S), reldiff(nU, p.rc, l.rc), reldiff(nU, p.rcV, l.rcV),
                         reldiff(nU * nY, p.Z, l.Z), reldiff(nY, p.z, l.z), reldiff(nY, p.zV, l.zV)};
    for (int i = 0; i < 6; i++)
      worst[i] = tmax(worst[i], d[i]);
    differs += !bitwise_equal(nU, nY, &p, &l);
    if (s == 0) {
      /* a block without the pairing: the paired condensation falls back to the LDL^T, bit for bit */
      memcpy(KYYb, KYY, sizeof(double) * nY * nY);
      const double v = 1e-3 * fabs(KYY[npair]); /* KYY[0][npair] = the first sigma-kappa entry */
      KYYb[1] = KYYb[nY] = v;                    /* sigma_0 - sigma_1 */
      outs p2, l2;
      alloc_outs(&p2, nU, nY);
      alloc_outs(&l2, nU, nY);
      TCHECK(condense(cp, nU, nY, KUU, KUY, KYYb, rU, rY, rVU, rVY, &p2, NULL) == 0, "%s: fallback", label);
      TCHECK(condense(cl, nU, nY, KUU, KUY, KYYb, rU, rY, rVU, rVY, &l2, NULL) == 0, "%s: fallback ldlt", label);
      TCHECK(bitwise_equal(nU, nY, &p2, &l2), "%s: without the pairing, the paired condensation is not the LDL^T",
             label);
      /* the inertia of KYY is asked for: the LDL^T, bit for bit */
      int n1 = -1, n2 = -2;
      TCHECK(condense(cp, nU, nY, KUU, KUY, KYY, rU, rY, rVU, rVY, &p2, &n1) == 0, "%s: neg", label);
      TCHECK(condense(cl, nU, nY, KUU, KUY, KYY, rU, rY, rVU, rVY, &l2, &n2) == 0, "%s: neg ldlt", label);
      TCHECK(n1 == n2 && bitwise_equal(nU, nY, &p2, &l2), "%s: with neg, not the LDL^T (%d, %d)", label, n1, n2);
      /* the block is a saddle: inertia (npair, npair) from sigma-kappa, the rest from the thickness block */
      TCHECK(n1 >= npair, "%s: %d negative eigenvalues of KYY, at least %d expected", label, n1, npair);
      free_outs(&p2);
      free_outs(&l2);
    }
  }
  printf("%-28s nU %2d nY %2d pair %2d: paired vs LDL^T, max relative difference over %d elements:\n"
         "    S %.2e  rc %.2e  rcV %.2e  Z %.2e  z %.2e  zV %.2e\n",
         label, nU, nY, npair, nsample, worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]);
  TFIG(label, "elements not bitwise the LDL^T's", differs, ">", 0);
  const char *oname[6] = {"S", "rc", "rcV", "Z", "z", "zV"};
  const double tol[6] = {1.5e-14, 5e-14, 5e-14, 1.2e-12, 2e-12, 8e-13};
  for (int i = 0; i < 6; i++)
    TFIG(label, oname[i], worst[i], "<", tol[i]);
  free_outs(&p);
  free_outs(&l);
  free(rVU);
  free(rVY);
  free(KYYb);
  free(r);
  free(dx);
  ds_condense_destroy(&cp);
  ds_condense_destroy(&cl);
  ds_case_destroy(&c);
  ds_ctx_destroy(&ctx);
}

int main(void)
{
  const char *sph2[] = {"mesh.n=6", "model.order=2"};
  const char *sph3[] = {"mesh.n=4", "model.order=3"};
  const char *cant[] = {"mesh.nx=4", "model.order=2"};
  const char *thin[] = {"geometry.t=2e-5", "mesh.nx=31", "model.order=2"};
  check_case("sphere k=2", "cases/sphere_uniform.ini", 2, sph2, 0.3);
  check_case("sphere k=3", "cases/sphere_uniform.ini", 2, sph3, 0.3);
  check_case("cantilever k=2 (no thickness)", "cases/cantilever_moment.ini", 2, cant, 1.0);
  check_case("arc t=1e-3 k=2", "cases/arc.ini", 3, thin, 0.5);
  return tdone();
}
