/* tests/t702_specialised.c: scene-specialised thickness densities (derive/specialise.py) against the
 * generic chaining of runtime/shell/thickness.c, and against finite differences.
 *
 * The densities are those this test is built with (CMake: dss_test, four SPECs covering coupled /
 * constant / no field, exact / truncated kinematics, curved / flat, four laws, K = 1..3, K_E = 1, 2,
 * n_xi 3..6).
 * For each: the options of its scene select it (ds_spec_match) and the generic kernel's options do not
 * pick it up unless asked; at random states (stretch 0.7..1.4, bending, t |H| <= 0.2, field near
 * 0.3 t sqrt(mu/eps)) w, gradient, Hessian and d gradient/dV equal the generic path's to round-off:
 * largest difference relative to the largest entry of that output < TOL_RO (the two paths sum the
 * same products in another order; measured worst 2.9e-16, Release; TOL_RO 3e-15); the residual-only call (the _wg function, gradient without
 * Hessian) equals the full call to round-off as well.
 * Finite differences of the specialised path: fourth-order central differences of w (gradient) and
 * of the gradient (Hessian, in y and in V) with steps 6e-4 of each unknown's scale, relative to the
 * largest scaled entry, tolerances as t202's (TOL_G, TOL_H, TOL_V).
 * A state with lam <= 0 at a thickness point is a domain error on both paths. A density that does not
 * match the options is refused by ds_thick_create (DS_ERR_INPUT).
 * Element level: ds_elem_eval of a curved k = 2 and k = 3 element (t301's setup, K = 2, K_E = 1,
 * coupled, n_xi = 5) with the specialised density equals the generic element to round-off (TOL_EL,
 * every output block relative to its largest entry; measured worst 2.8e-16, Release).
 */
#include "testutil.h"
#include "fe/fe.h"
#include "shell/element.h"
#include "shell/thickness.h"
#include <string.h>

#define TOL_RO 3e-15
#define TOL_EL 3e-15
#define TOL_G 4e-9
#define TOL_H 8e-11
#define TOL_V 1e-8

extern const dss_density dss_test[];
extern const int dss_test_count;

static int law_prm(const char *law, int field, double *prm)
{
  int n = 0;
  if (!strcmp(law, "neohooke")) prm[n++] = 1e5;
  else if (!strcmp(law, "mooneyrivlin")) { prm[n++] = 4e4; prm[n++] = 6e4; }
  else if (!strcmp(law, "arrudaboyce")) { prm[n++] = 1e5; prm[n++] = 8.0; }
  else if (!strcmp(law, "gent")) { prm[n++] = 1e5; prm[n++] = 50.0; }
  if (field)
    prm[n++] = 4e-11;
  return n;
}

/* law of a density from its kernel name shell_<law>_... */
static void law_of(const dss_density *d, char *law, size_t n)
{
  const char *s = d->kernel + strlen("shell_"), *e = strchr(s, '_');
  size_t m = (size_t)(e - s) < n - 1 ? (size_t)(e - s) : n - 1;
  memcpy(law, s, m);
  law[m] = 0;
}

static double reldiff(const double *a, const double *b, long n)
{
  double mx = 0, d = 0;
  for (long i = 0; i < n; i++) {
    mx = tmax(mx, fabs(a[i]));
    d = tmax(d, fabs(a[i] - b[i]));
  }
  return mx > 0 ? d / mx : d;
}

/* a random admissible state of the scene with thickness t */
static void state(trng *r, const ds_thick_opts *o, int n, double *a, double *b, double *y, double *sy, double *V)
{
  const double t = o->t, R = t / trng_range(r, 0.01, 0.2);
  a[0] = trng_range(r, 0.8, 1.3);
  a[2] = trng_range(r, 0.8, 1.3);
  a[1] = trng_range(r, -0.2, 0.2);
  for (int c = 0; c < 3; c++)
    b[c] = (c == 1 ? 0.3 : 1.0) * trng_range(r, -1, 1) / R;
  for (int c = 0; c < 3; c++) {
    y[c] = trng_range(r, -0.25, 0.25) * (c == 1 ? 0.5 : 1.0);
    sy[c] = 0.1;
    y[3 + c] = trng_range(r, -1, 1) / R * 0.3;
    sy[3 + c] = 0.3 / R;
  }
  const int K = o->K;
  for (int i = 0; i < K; i++) {
    y[6 + i] = i == 0 ? trng_range(r, 0.7, 1.3) : 0.05 * trng_range(r, -1, 1);
    sy[6 + i] = 0.1;
    y[6 + K + i] = 1e5 * trng_range(r, -1, 1) * (i == 0 ? 1.0 : 0.2);
    sy[6 + K + i] = 1e5;
  }
  for (int j = 6 + 2 * K; j < n; j++) {
    y[j] = 1e7 * trng_range(r, -0.3, 0.3);
    sy[j] = 1e7;
  }
  *V = 0.3 * t * sqrt(1e5 / 4e-11) * trng_range(r, 0.2, 1.0);
}

/* the thickness-level comparison and finite differences of one density */
static void density_case(ds_ctx *ctx, const dss_density *d, trng *r)
{
  char law[32];
  law_of(d, law, sizeof law);
  double prm[4];
  const int field = d->efield != DS_EFIELD_NONE;
  const int nprm = law_prm(law, field, prm);
  ds_thick_opts o = {DS_MODEL_SHELL, law, d->K, d->KE > 0 ? d->KE : 1, d->efield, d->kinematics, d->nxi, d->flat, 0,
                     1e-3, prm, nprm, 0, NULL};
  ds_thick *tg = NULL, *ts = NULL, *tr = NULL;
  TCHECK(ds_spec_match(d, 1, &o) == d, "%s: its own options do not match it", d->name);
  if (ds_thick_create(ctx, &o, &tg)) {
    TCHECK(0, "%s: generic: %s", d->name, ds_ctx_message(ctx));
    return;
  }
  TCHECK(ds_thick_density(tg) == NULL, "%s: the generic path picked up a density", d->name);
  o.density = d;
  if (ds_thick_create(ctx, &o, &ts)) {
    TCHECK(0, "%s: specialised: %s", d->name, ds_ctx_message(ctx));
    ds_thick_destroy(&tg);
    return;
  }
  TCHECK(ds_thick_density(ts) == d, "%s: not selected", d->name);
  /* a density of other options is refused */
  ds_thick_opts o2 = o;
  o2.K = d->K + 1;
  o2.nxi = d->nxi;
  TCHECK(ds_thick_create(ctx, &o2, &tr) == DS_ERR_INPUT && tr == NULL, "%s: mismatched density accepted", d->name);
  const int n = ds_thick_nunk(ts);
  double a[3], b[3], y[64], sy[64], V, wg, ws, gg[64], gs[64], Hg[64 * 64], Hs[64 * 64], vg[64], vs[64];
  double w2, g2[64];
  double ew = 0, eg = 0, eh = 0, ev = 0, e2 = 0, fg = 0, fh = 0, fv = 0;
  for (int it = 0; it < 12; it++) {
    state(r, &o, n, a, b, y, sy, &V);
    int rg = ds_thick_eval(tg, a, b, NULL, V, y, &wg, gg, Hg, vg);
    int rs = ds_thick_eval(ts, a, b, NULL, V, y, &ws, gs, Hs, vs);
    int r2 = ds_thick_eval(ts, a, b, NULL, V, y, &w2, g2, NULL, NULL);
    TCHECK(rg == 0 && rs == 0 && r2 == 0, "%s: state %d: status %d %d %d", d->name, it, rg, rs, r2);
    if (rg || rs || r2)
      continue;
    TCHECK(tnonfinite(&ws, 1) + tnonfinite(gs, n) + tnonfinite(Hs, (long)n * n) + tnonfinite(vs, n) == 0,
           "%s: non-finite output", d->name);
    ew = tmax(ew, fabs(ws - wg) / fabs(wg));
    eg = tmax(eg, reldiff(gg, gs, n));
    eh = tmax(eh, reldiff(Hg, Hs, (long)n * n));
    ev = tmax(ev, reldiff(vg, vs, n));
    e2 = tmax(e2, tmax(fabs(w2 - ws) / fabs(ws), reldiff(gs, g2, n)));
    /* finite differences of the specialised path, scaled unknowns */
    double gref = 0, href = 0, vref = 0;
    for (int i = 0; i < n; i++) {
      gref = tmax(gref, fabs(gs[i] * sy[i]));
      vref = tmax(vref, fabs(vs[i] * sy[i] * V));
      for (int j = 0; j < n; j++)
        href = tmax(href, fabs(Hs[i * n + j] * sy[i] * sy[j]));
    }
    for (int j = 0; j < n; j++) {
      const double h = 6e-4 * sy[j];
      double wv[4], gv[4][64], yp[64];
      const double st[4] = {-2, -1, 1, 2};
      for (int s = 0; s < 4; s++) {
        memcpy(yp, y, sizeof(double) * n);
        yp[j] += st[s] * h;
        TCHECK(ds_thick_eval(ts, a, b, NULL, V, yp, &wv[s], gv[s], NULL, NULL) == 0, "%s: fd eval", d->name);
      }
      const double dw = (wv[0] - 8 * wv[1] + 8 * wv[2] - wv[3]) / (12 * h);
      fg = tmax(fg, fabs(dw - gs[j]) * sy[j] / gref);
      for (int i = 0; i < n; i++) {
        const double dg = (gv[0][i] - 8 * gv[1][i] + 8 * gv[2][i] - gv[3][i]) / (12 * h);
        fh = tmax(fh, fabs(dg - Hs[i * n + j]) * sy[i] * sy[j] / href);
      }
    }
    if (field) {
      const double h = 6e-4 * V;
      double gv[4][64], wv;
      const double st[4] = {-2, -1, 1, 2};
      for (int s = 0; s < 4; s++)
        TCHECK(ds_thick_eval(ts, a, b, NULL, V + st[s] * h, y, &wv, gv[s], NULL, NULL) == 0, "%s: fd V", d->name);
      for (int i = 0; i < n; i++) {
        const double dg = (gv[0][i] - 8 * gv[1][i] + 8 * gv[2][i] - gv[3][i]) / (12 * h);
        fv = tmax(fv, fabs(dg - vs[i]) * sy[i] * V / vref);
      }
    }
  }
  TFIG(d->name, "w rel. diff. to generic", ew, "<", TOL_RO);
  TFIG(d->name, "gradient rel. diff. to generic", eg, "<", TOL_RO);
  TFIG(d->name, "Hessian rel. diff. to generic", eh, "<", TOL_RO);
  TFIG(d->name, "dg/dV rel. diff. to generic", ev, "<", TOL_RO);
  TFIG(d->name, "residual-only call rel. diff.", e2, "<", TOL_RO);
  TFIG(d->name, "gradient vs FD", fg, "<", TOL_G);
  TFIG(d->name, "Hessian vs FD", fh, "<", TOL_H);
  if (field)
    TFIG(d->name, "dg/dV vs FD", fv, "<", TOL_V);
  /* outside the domain: lam <= 0 at every thickness point */
  state(r, &o, n, a, b, y, sy, &V);
  for (int i = 0; i < d->K; i++)
    y[6 + i] = i == 0 ? -0.5 : 0.0;
  TCHECK(ds_thick_eval(tg, a, b, NULL, V, y, &wg, gg, Hg, vg) == DS_DOMAIN, "%s: generic: no domain error", d->name);
  TCHECK(ds_thick_eval(ts, a, b, NULL, V, y, &ws, gs, Hs, vs) == DS_DOMAIN, "%s: specialised: no domain error",
         d->name);
  TCHECK(ds_thick_eval(ts, a, b, NULL, V, y, &ws, gs, NULL, NULL) == DS_DOMAIN,
         "%s: specialised (residual only): no domain error", d->name);
  ds_thick_destroy(&tg);
  ds_thick_destroy(&ts);
}

/* the element with the generic and the specialised density (t301's curved patch) */
static void element_case(ds_ctx *ctx, const dss_density *d, int k, trng *r)
{
  const double mu = 1e5, eps = 4e-11, t = 1e-3, R = 0.02, h = 0.006;
  double prm[2] = {mu, eps};
  ds_thick_opts o = {DS_MODEL_SHELL, "neohooke", 2, 1, DS_EFIELD_COUPLED, DS_KIN_EXACT, 5, 0, 0, t, prm, 2, 0, NULL};
  ds_thick *th[2] = {NULL, NULL};
  TCHECK(ds_thick_create(ctx, &o, &th[0]) == 0, "element: generic density");
  o.density = d;
  TCHECK(ds_thick_create(ctx, &o, &th[1]) == 0, "element: specialised density: %s", ds_ctx_message(ctx));
  ds_elem_space *S = NULL;
  ds_elem_work *w = NULL;
  if (!th[0] || !th[1] || ds_elem_space_create(ctx, k, DS_MEMBRANE_REGGE, DS_EDGE_WEIGHTED, 0, ds_thick_nunk(th[0]) - 6, &S) ||
      ds_elem_work_create(ctx, S, &w)) {
    TCHECK(0, "element k = %d: setup: %s", k, ds_ctx_message(ctx));
    goto done;
  }
  const int nk = ds_elem_nk(S), nU = ds_elem_nU(S), nY = ds_elem_nY(S), ng = ds_elem_ng(S), nd = ds_elem_nd(S);
  double X[64 * 3], th2[64 * 2];
  ds_fe_nodes(ctx, k, th2);
  for (int a = 0; a < nk; a++) {
    double px = h * (th2[2 * a] - 0.3 + 0.2 * th2[2 * a + 1]), py = h * (th2[2 * a + 1] - 0.3);
    X[3 * a] = px;
    X[3 * a + 1] = py;
    X[3 * a + 2] = sqrt(R * R - px * px - py * py) - R;
  }
  double nbar[3 * 16 * 3], nref[3 * 16 * 3], theta0[3 * 16];
  TCHECK(ds_elem_edge_normals(S, X, NULL, nref) == 0, "normals");
  for (int i = 0; i < 3 * ng; i++) {
    double v[3];
    for (int c = 0; c < 3; c++)
      v[c] = nref[3 * i + c] + 0.15 * trng_range(r, -1, 1);
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int c = 0; c < 3; c++)
      nbar[3 * i + c] = v[c] / l;
  }
  TCHECK(ds_elem_reference_angles(S, w, X, nref, theta0) == 0, "reference angles");
  double U[256], Y[512], blift[3 * 16];
  for (int a = 0; a < nk; a++) {
    double x = X[3 * a], y = X[3 * a + 1], z = X[3 * a + 2] + R, ca = cos(0.3), sa = sin(0.3);
    U[3 * a] = 0.05 * x + 1e-4 * trng_range(r, -1, 1);
    U[3 * a + 1] = 1.1 * (ca * y - sa * z) - y + 1e-4 * trng_range(r, -1, 1);
    U[3 * a + 2] = sa * y + ca * z - z + 1e-4 * trng_range(r, -1, 1);
  }
  for (int i = 3 * nk; i < nU; i++)
    U[i] = 0.05 * trng_range(r, -1, 1);
  ds_elem_initial_Y(S, th[0], NULL, Y);
  for (int f = 0; f < nY / nd; f++)
    for (int j = 0; j < nd; j++) {
      double sc = f < 3 ? 1e-3 : f < 6 ? 10.0 * h * h : (f < 8 ? 0.1 : f < 10 ? mu : 1e7);
      Y[f * nd + j] += sc * trng_range(r, -0.3, 0.3) * (j == 0 ? 1.0 : 0.3);
    }
  for (int i = 0; i < 3 * nd; i++)
    blift[i] = 2e-4 * trng_range(r, -1, 1);
  ds_elem_in in = {X, U, Y, nbar, theta0, {1, -1, 1}, blift, 1.5e4, NULL, NULL, NULL};
  const size_t nout = (size_t)nU * nU + (size_t)nU * nY + (size_t)nY * nY + 2 * (size_t)(nU + nY);
  double *buf[2], L[2];
  for (int v = 0; v < 2; v++) {
    buf[v] = calloc(nout, sizeof(double));
    if (!buf[v]) {
      TCHECK(0, "memory");
      goto done;
    }
    double *p = buf[v];
    ds_elem_out out = {0, p, p + nU, p + nU + nY, p + nU + nY + (size_t)nU * nU,
                       p + nU + nY + (size_t)nU * nU + (size_t)nU * nY, NULL, NULL, NULL};
    out.rVU = out.KYY + (size_t)nY * nY;
    out.rVY = out.rVU + nU;
    TCHECK(ds_elem_eval(S, th[v], w, &in, &out) == 0, "element k = %d: eval %d", k, v);
    L[v] = out.L;
  }
  TCHECK(tnonfinite(buf[1], (long)nout) == 0, "element k = %d: non-finite specialised output", k);
  const long len[6] = {nU, nY, (long)nU * nU, (long)nU * nY, (long)nY * nY, nU + nY};
  const char *names[6] = {"rU", "rY", "KUU", "KUY", "KYY", "rV"};
  double worst = fabs(L[1] - L[0]) / fabs(L[0]);
  long off = 0;
  for (int bl = 0; bl < 6; bl++) {
    const double e = reldiff(buf[0] + off, buf[1] + off, len[bl]);
    TCHECK(e < TOL_EL, "element k = %d: %s rel. diff. %.3g", k, names[bl], e);
    worst = tmax(worst, e);
    off += len[bl];
  }
  TFIG(tfmt("element k = %d", k), "worst block rel. diff. to generic", worst, "<", TOL_EL);
  free(buf[0]);
  free(buf[1]);
done:
  ds_elem_work_destroy(&w);
  ds_elem_space_destroy(&S);
  ds_thick_destroy(&th[0]);
  ds_thick_destroy(&th[1]);
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return 1;
  ds_ctx_set_verbosity(ctx, DS_LOG_QUIET);
  trng r = {4711};
  TCHECK(dss_test_count >= 3, "the test is built with %d densities (3 expected)", dss_test_count);
  const dss_density *arc = NULL;
  for (int i = 0; i < dss_test_count; i++) {
    density_case(ctx, &dss_test[i], &r);
    if (!strcmp(dss_test[i].kernel, "shell_neohooke_field_exact") && dss_test[i].K == 2 && dss_test[i].KE == 1 &&
        dss_test[i].nxi == 5 && dss_test[i].efield == DS_EFIELD_COUPLED)
      arc = &dss_test[i];
  }
  TCHECK(arc != NULL, "no density of the arc scene (neohooke, coupled, K = 2, K_E = 1, n_xi = 5)");
  if (arc)
    for (int k = 2; k <= 3; k++)
      element_case(ctx, arc, k, &r);
  ds_ctx_destroy(&ctx);
  return tdone();
}
