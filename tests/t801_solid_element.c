/* tests/t801_solid_element.c: the 3D Taylor-Hood element and the extruded thick-shell body.
 *
 * 1. Body: the arc (R = 20 mm, a = 10 mm, h = 10 mm, t = 1 mm) extruded with exact normals into
 *    2 layers: reference volume against the exact 2 Theta0 R t h (quadratic geometry: the error must
 *    fall by about 2^4 per halving of the cells, asserted > 12; errors measured 9.8e-6 / 16^lev,
 *    asserted below 1e-4 / 16^lev); averaged normals give a body as close (1.1e-5, asserted 1e-4).
 * 2. Element finite differences, for the coupled, uncoupled and constant fields and every law:
 *    residual against central differences of the element energy, tangent against central
 *    differences of the residual, at a random state (displacement ~ 5% of the element size,
 *    potential ~ V, pressure ~ mu) with the pull-in level field. Scaled errors as in t201
 *    (step 1e-6 of each dof's scale; error relative to the largest scaled entry of the block or
 *    row): measured 1.3e-14 (residual) and 1.9e-15 (tangent), tolerances 1e-13 and 2e-14 (the small
 *    displacements keep the energy close to quadratic in them, so truncation is far below the
 *    (1e-6)^2 M bound). The tangent is assembled symmetric: asymmetry exactly 0.
 * 3. Undeformed state (pressure p0 = 2 Psi_1 + 4 Psi_2), no voltage: residual zero to round-off
 *    (measured 6.2e-16 of mu * 1 mm^2, tolerance 6e-15).
 * 4. Each allocation of create + setup failed in turn: DS_ERR_MEMORY and nothing leaked.
 */
#include "mesh/mesh.h"
#include "solid/solid.h"
#include "shell/thickness.h"
#include "testutil.h"
#include <string.h>

#define MAXDE 44

/* field block of element dof i: 0 displacement, 1 potential, 2 pressure */
static int blk(int i, int nde)
{
  return i < 30 ? 0 : i < nde - 4 ? 1 : 2;
}

static void arc_normals(const ds_mesh *m, double (*n)[3])
{
  for (int a = 0; a < m->nnode; a++) {
    double l = hypot(m->x[a][0], m->x[a][1]);
    n[a][0] = m->x[a][0] / l;
    n[a][1] = m->x[a][1] / l;
    n[a][2] = 0;
  }
}

static int make(ds_ctx *ctx, ds_mesh *m, const char *law, const double *prm, int efield, int nl, int exact_normals,
                double V, ds_solid **s)
{
  double (*n)[3] = malloc(sizeof *n * m->nnode);
  arc_normals(m, n);
  ds_solid_opts o = {law, prm, 4e-11, efield, 1e-3, nl, 0, exact_normals ? (const double(*)[3])n : NULL, 1};
  int rc = ds_solid_create(ctx, m, &o, s);
  free(n);
  if (rc)
    return rc;
  ds_solid_set_voltage(*s, V);
  return ds_solid_setup(*s);
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  const double R = 0.02, a = 0.01, h = 0.01, t = 1e-3, th0 = asin(a / R);
  const double vex = 2 * th0 * R * t * h;
  const double nh[1] = {1e5};
  /* 1. volume */
  double prev = 0;
  for (int lev = 0; lev < 3; lev++) {
    ds_mesh *m = NULL;
    ds_solid *s = NULL;
    const int nx = 4 << lev;
    TCHECK(ds_mesh_arc(ctx, 2, R, a, h, nx, 1, &m) == 0, "arc mesh: %s", ds_ctx_message(ctx));
    TCHECK(make(ctx, m, "neohooke", nh, DS_EFIELD_NONE, 2, 1, 0, &s) == 0, "solid: %s", ds_ctx_message(ctx));
    double err = fabs(ds_solid_volume(s) / vex - 1);
    ds_solid *s2 = NULL;
    TCHECK(make(ctx, m, "neohooke", nh, DS_EFIELD_NONE, 2, 0, 0, &s2) == 0, "solid: %s", ds_ctx_message(ctx));
    double err2 = fabs(ds_solid_volume(s2) / vex - 1);
    printf("volume nx = %2d: %d tets, %d nodes, rel. error %.3e (exact normals), %.3e (averaged)%s", nx,
           ds_solid_nelem(s), ds_solid_nnode(s), err, err2, lev ? "" : "\n");
    if (lev)
      printf(", ratio %.2f\n", prev / err);
    TFIG(tfmt("volume nx = %d", nx), "rel. error (exact normals)", err, "<", 1e-4 / pow(16, lev));
    TFIG(tfmt("volume nx = %d", nx), "rel. error (averaged normals)", err2, "<", 1e-4);
    if (lev)
      TFIG(tfmt("volume nx = %d", nx), "error ratio to nx / 2", prev / err, ">", 12);
    prev = err;
    ds_solid_destroy(&s);
    ds_solid_destroy(&s2);
    ds_mesh_destroy(&m);
  }
  /* 2. element finite differences */
  struct { const char *law; double prm[2]; } laws[] = {
      {"neohooke", {1e5, 0}}, {"mooneyrivlin", {4e4, 6e4}}, {"arrudaboyce", {1e5, 8}}, {"gent", {1e5, 50}}};
  const int efs[3] = {DS_EFIELD_COUPLED, DS_EFIELD_UNCOUPLED, DS_EFIELD_CONSTANT};
  const char *efn[3] = {"coupled", "uncoupled", "constant"};
  ds_mesh *m = NULL;
  TCHECK(ds_mesh_arc(ctx, 2, R, a, h, 4, 1, &m) == 0, "arc mesh");
  trng rg = {0x1234567ULL};
  double worst = 0;
  for (int il = 0; il < 4; il++)
    for (int iv = 0; iv < 3; iv++) {
      ds_solid *s = NULL;
      const double V = 0.6 * t * sqrt(1e5 / 4e-11); /* normalised field 0.6 */
      if (make(ctx, m, laws[il].law, laws[il].prm, efs[iv], 2, 1, V, &s)) {
        TCHECK(0, "solid %s %s: %s", laws[il].law, efn[iv], ds_ctx_message(ctx));
        continue;
      }
      ds_solid_set_lambda(s, 1.0);
      double eg = 0, eh = 0, esym = 0;
      for (int e = 0; e < ds_solid_nelem(s); e += 7) {
        double xe[MAXDE], sc[MAXDE], re[MAXDE], Ke[MAXDE * MAXDE], rp[MAXDE], rm[MAXDE], W, Wp, Wm;
        int nde;
        ds_solid_element_state(s, e, xe);
        TCHECK(ds_solid_element(s, e, xe, &W, re, NULL, &nde) == 0, "element %d", e);
        for (int i = 0; i < nde; i++) {
          if (blk(i, nde) == 0) { xe[i] = trng_range(&rg, -1, 1) * 5e-5; sc[i] = 5e-5; }
          else if (blk(i, nde) == 1) { xe[i] = V * trng_range(&rg, 0, 1); sc[i] = V; }
          else { xe[i] = 1e5 * trng_range(&rg, -1, 1); sc[i] = 1e5; }
        }
        TCHECK(ds_solid_element(s, e, xe, &W, re, Ke, &nde) == 0, "element %d: %s", e, ds_ctx_message(ctx));
        TCHECK_FINITE(&W, 1, "element %d energy", e);
        TCHECK_FINITE(re, nde, "element %d residual", e);
        TCHECK_FINITE(Ke, (long)nde * nde, "element %d tangent", e);
        /* normalisers per field block (residual) and per row (tangent), so a small block
         * (displacements next to the pressure) is checked on its own scale */
        double gref[3] = {0, 0, 0}, href[MAXDE];
        for (int i = 0; i < nde; i++) {
          gref[blk(i, nde)] = tmax(gref[blk(i, nde)], fabs(re[i] * sc[i]));
          href[i] = 0;
          for (int j = 0; j < nde; j++)
            href[i] = tmax(href[i], fabs(Ke[i * nde + j] * sc[i] * sc[j]));
        }
        for (int j = 0; j < nde; j++) {
          const double hj = 1e-6 * sc[j], x0 = xe[j];
          xe[j] = x0 + hj;
          int bad = ds_solid_element(s, e, xe, &Wp, rp, NULL, NULL);
          xe[j] = x0 - hj;
          bad |= ds_solid_element(s, e, xe, &Wm, rm, NULL, NULL);
          xe[j] = x0;
          TCHECK(!bad, "element %d: perturbed evaluation %d failed", e, j);
          eg = tmax(eg, fabs(re[j] * hj - 0.5 * (Wp - Wm)) / gref[blk(j, nde)]);
          for (int i = 0; i < nde; i++) {
            eh = tmax(eh, fabs(Ke[i * nde + j] * sc[i] * hj - 0.5 * (rp[i] - rm[i]) * sc[i]) / href[i]);
            esym = tmax(esym, fabs(Ke[i * nde + j] - Ke[j * nde + i]) * sc[i] * sc[j] / href[i]);
          }
        }
      }
      printf("element FD %-12s %-9s: residual %.3e, tangent %.3e, asymmetry %.3e\n", laws[il].law, efn[iv], eg, eh,
             esym);
      const char *row = tfmt("%s %s", laws[il].law, efn[iv]);
      TFIG(row, "err_residual", eg, "<", 1e-13);
      TFIG(row, "err_tangent", eh, "<", 2e-14);
      TFIG(row, "asymmetry", esym, "==", 0);
      worst = tmax(worst, tmax(eg, eh));
      /* 3. the undeformed state without voltage is stress-free */
      ds_solid_set_lambda(s, 0.0);
      double rmax = 0;
      for (int e = 0; e < ds_solid_nelem(s); e++) {
        double xe[MAXDE], re[MAXDE], W;
        int nde;
        ds_solid_element_state(s, e, xe);
        TCHECK(ds_solid_element(s, e, xe, &W, re, NULL, &nde) == 0, "undeformed element %d", e);
        for (int i = 0; i < nde; i++)
          rmax = tmax(rmax, fabs(re[i]));
      }
      TFIG(row, "undeformed residual / (mu mm^2)", rmax / (1e5 * 1e-6), "<", 6e-15);
      ds_solid_destroy(&s);
    }
  /* 4. every allocation failure in create + setup is reported as DS_ERR_MEMORY and frees what was
   *    allocated (the live count returns to its value before the call) */
  {
    const long live0 = ds_ctx_alloc_live(ctx);
    int n, ok = 0;
    for (n = 1; n < 400 && !ok; n++) {
      ds_solid *s = NULL;
      ds_ctx_fail_alloc(ctx, n);
      const int rc = make(ctx, m, "neohooke", nh, DS_EFIELD_UNCOUPLED, 2, 1, 1000.0, &s);
      ds_ctx_fail_alloc(ctx, 0);
      ok = rc == 0;
      TCHECK(rc == 0 || rc == DS_ERR_MEMORY, "allocation failure %d: status %d (%s)", n, rc, ds_ctx_message(ctx));
      ds_ctx_clear(ctx);
      ds_solid_destroy(&s);
      TCHECK(ds_ctx_alloc_live(ctx) == live0, "allocation failure %d: %ld blocks leaked", n,
             ds_ctx_alloc_live(ctx) - live0);
    }
    printf("allocation failures 1..%d in create + setup: reported and freed\n", n - 2);
    TCHECK(ok, "create + setup never succeeded");
  }
  ds_mesh_destroy(&m);
  printf("worst element FD error %.3e\n", worst);
  ds_ctx_destroy(&ctx);
  return tdone();
}
