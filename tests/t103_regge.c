/* tests/t103_regge.c: element-local Regge interpolation I_R of order k-1 (runtime/fe/regge.c), k = 1..DS_FE_MAXK.
 *
 * Checks (tolerances relative to the field's largest sampled component; with the Dubiner basis the
 * dof matrices are well conditioned (cond_1 printed), so roundoff in Pi stays ~1e-15: the tolerances
 * are about 10 times the largest errors measured over k in the Release and Debug+ASan builds, between
 * 4e-15 and 3e-14, given in the code):
 *   0. the Dubiner polynomials are orthonormal on T (Gram matrix, degree <= 12: 2.5e-15, 3e-14);
 *   1. dim = 3k(k+1)/2, nsample = 3 n_edge + n_int, default eps_degree = 2(k-1);
 *   2. I_R reproduces every eps in P^{k-1}(T; sym) at random target points;
 *   3. projection: for random polynomial eps of degree eps_degree (> k-1 for k >= 2), the dofs of
 *      I_R eps equal the dofs of eps, both computed with independent high-order rules (edge Gauss with
 *      40 points, triangle degree 31), and equal ds_regge_dofs of the samples, and
 *      I_R(I_R eps) = I_R eps; for degree
 *      eps_degree + 3 (not integrated exactly) the discrete identities l_h(I_R eps) = l_h(eps) and
 *      I_R I_R = I_R still hold; and the tt-trace of I_R eps on each edge is the L2(0,1)
 *      projection of t^T eps t onto P^{k-1}, sum_j (2j+1) l_{e,j} P_j(2s-1) (basis-free closed form);
 *   4. k = 1 closed form: I_R eps = sum_e c_e psi_e, c_e = int_0^1 t_e^T eps t_e ds, with
 *      psi_0 = [[1,1/2],[1/2,0]], psi_1 = [[0,-1/2],[-1/2,0]], psi_2 = [[0,1/2],[1/2,1]]
 *      (t_f^T psi_e t_f = delta_ef); a constant eps is reproduced and its dofs are t_e^T eps t_e;
 *   5. commuting diagram on edges: for random v in P^k(T; R^2) and in P^{2k-1} (eps = sym grad v of
 *      degree k-1 and 2k-2 = eps_degree), int_e t^T (I_R eps) t P_j(2s-1) ds
 *      = [v.t P_j]_0^1 - int_0^1 (v.t) d/ds P_j(2s-1) ds (integration by parts; j = 0: v.t|_ends);
 *   6. nonlinear Green strain eps = (x_a.x_b - X_a.X_b)/2 of random P^k maps X, x into R^3 (degree 2k-2):
 *      dofs of I_R eps equal the exact dofs: the element's interpolant has no quadrature error;
 *   7. options: eps_degree = k-1 (minimum) and a supplied interior rule (element rule of degree 2k)
 *      still reproduce P^{k-1}; ds_regge_coeffs + ds_regge_eval agree with Pi;
 *   8. bad input -> DS_ERR_INPUT; allocation-failure sweep over ds_regge_create leaves no leak.
 */
#include "core/ctx.h"
#include "fe/fe.h"
#include "fe/gauss.h"
#include "fe/quadrature.h"
#include "fe/regge.h"
#include "testutil.h"

#define MAXDEG 16
#define NMONO(d) (((d) + 1) * ((d) + 2) / 2)

/* a random polynomial tensor field: eps_c = sum_m coef[c][m] theta^m, degree deg */
typedef struct {
  int deg;
  double coef[3][NMONO(MAXDEG)];
} tfield;

static double ipow(double x, int n)
{
  double r = 1.0;
  for (int i = 0; i < n; i++)
    r *= x;
  return r;
}

static double poly_eval(int deg, const double *c, const double x[2])
{
  double s = 0.0;
  int m = 0;
  for (int tot = 0; tot <= deg; tot++)
    for (int a = tot; a >= 0; a--)
      s += c[m++] * ipow(x[0], a) * ipow(x[1], tot - a);
  return s;
}

/* derivative of the polynomial in direction dir (0: theta1, 1: theta2) */
static double poly_deriv(int deg, const double *c, const double x[2], int dir)
{
  double s = 0.0;
  int m = 0;
  for (int tot = 0; tot <= deg; tot++)
    for (int a = tot; a >= 0; a--) {
      int b = tot - a;
      if (dir == 0 && a > 0)
        s += c[m] * a * ipow(x[0], a - 1) * ipow(x[1], b);
      if (dir == 1 && b > 0)
        s += c[m] * b * ipow(x[0], a) * ipow(x[1], b - 1);
      m++;
    }
  return s;
}

static void tfield_random(trng *rng, int deg, tfield *f)
{
  f->deg = deg;
  for (int c = 0; c < 3; c++)
    for (int m = 0; m < NMONO(deg); m++)
      f->coef[c][m] = trng_range(rng, -1.0, 1.0);
}

/* generic pointwise field */
typedef void (*field_fn)(const void *data, const double x[2], double eps[3]);

static void tfield_fn(const void *data, const double x[2], double eps[3])
{
  const tfield *f = data;
  for (int c = 0; c < 3; c++)
    eps[c] = poly_eval(f->deg, f->coef[c], x);
}

/* sym grad of a vector field v = (v1, v2) given as two polynomials */
typedef struct {
  int deg;
  double c[2][NMONO(MAXDEG)];
} vfield;

static void vfield_fn(const void *data, const double x[2], double eps[3])
{
  const vfield *v = data;
  eps[0] = poly_deriv(v->deg, v->c[0], x, 0);
  eps[2] = poly_deriv(v->deg, v->c[1], x, 1);
  eps[1] = 0.5 * (poly_deriv(v->deg, v->c[0], x, 1) + poly_deriv(v->deg, v->c[1], x, 0));
}

/* Green strain of maps X, x: R^2 -> R^3 given as P^k nodal values in Lagrange basis */
typedef struct {
  int k;
  double X[DS_FE_MAXNK][3], x[DS_FE_MAXNK][3];
} gfield;

static void gfield_fn(const void *data, const double th[2], double eps[3])
{
  const gfield *g = data;
  double d1[2 * DS_FE_MAXNK];
  ds_fe_eval(NULL, g->k, th, NULL, d1, NULL);
  int nk = ds_fe_nk(g->k);
  double A[2][3] = {{0}}, a[2][3] = {{0}};
  for (int i = 0; i < nk; i++)
    for (int al = 0; al < 2; al++)
      for (int j = 0; j < 3; j++) {
        A[al][j] += d1[2 * i + al] * g->X[i][j];
        a[al][j] += d1[2 * i + al] * g->x[i][j];
      }
  const int ab[3][2] = {{0, 0}, {0, 1}, {1, 1}};
  for (int c = 0; c < 3; c++) {
    double s = 0.0;
    for (int j = 0; j < 3; j++)
      s += a[ab[c][0]][j] * a[ab[c][1]][j] - A[ab[c][0]][j] * A[ab[c][1]][j];
    eps[c] = 0.5 * s;
  }
}

/* sample a field at the Regge sample points: s[3 nsample] */
static void sample(const ds_regge *R, field_fn f, const void *data, double *s)
{
  for (int p = 0; p < R->nsample; p++)
    f(data, R->xs + 2 * p, s + 3 * p);
}

/* independent high-order rules for exact dofs */
typedef struct {
  int ne;
  double se[40], we[40];
  ds_quad q;
} hirules;

/* exact dofs of a pointwise field, in the ds_regge dof order */
static void exact_dofs(const ds_regge *R, const hirules *h, field_fn f, const void *data, double *dofs)
{
  int r = R->r;
  for (int i = 0; i < R->dim; i++)
    dofs[i] = 0.0;
  for (int e = 0; e < 3; e++) {
    double t[2];
    ds_fe_ref_edge_tangent(e, t);
    for (int q = 0; q < h->ne; q++) {
      double x[2], eps[3], P[MAXDEG + 1];
      ds_fe_ref_edge_point(e, h->se[q], x);
      f(data, x, eps);
      double tt = t[0] * t[0] * eps[0] + 2.0 * t[0] * t[1] * eps[1] + t[1] * t[1] * eps[2];
      ds_legendre(r + 1, 2.0 * h->se[q] - 1.0, P);
      for (int j = 0; j <= r; j++)
        dofs[e * (r + 1) + j] += h->we[q] * tt * P[j];
    }
  }
  for (int q = 0; q < h->q.n; q++) {
    double eps[3];
    f(data, h->q.x[q], eps);
    double D[NMONO(MAXDEG)];
    ds_regge_dubiner(r - 1, h->q.x[q], D);
    for (int m = 0; m < NMONO(r - 1); m++)
      for (int c = 0; c < 3; c++)
        dofs[3 * (r + 1) + 3 * m + c] += h->q.w[q] * eps[c] * D[m];
  }
}

/* the interpolant as a pointwise field (through Pi at one target point) */
typedef struct {
  const ds_regge *R;
  const double *s;
  double *Pi; /* [3][3 nsample] workspace */
} ifield;

static void ifield_fn(const void *data, const double x[2], double eps[3])
{
  const ifield *I = data;
  ds_regge_operator(NULL, I->R, 1, x, I->Pi);
  size_t ncol = 3 * (size_t)I->R->nsample;
  for (int c = 0; c < 3; c++) {
    double v = 0.0;
    for (size_t j = 0; j < ncol; j++)
      v += I->Pi[(size_t)c * ncol + j] * I->s[j];
    eps[c] = v;
  }
}

static double maxabs(int n, const double *a)
{
  double m = 0.0;
  for (int i = 0; i < n; i++)
    m = tmax(m, fabs(a[i]));
  return m;
}

static void random_point(trng *rng, double x[2])
{
  do {
    x[0] = trng_uniform(rng);
    x[1] = trng_uniform(rng);
  } while (x[0] + x[1] > 1.0);
}

/* max over NT random targets of |Pi s - f| / scale */
static double target_error(ds_ctx *ctx, const ds_regge *R, trng *rng, const double *s, field_fn f,
                           const void *data, double scale)
{
  enum { NT = 20 };
  double xt[2 * NT];
  for (int t = 0; t < NT; t++)
    random_point(rng, xt + 2 * t);
  size_t ncol = 3 * (size_t)R->nsample;
  double *Pi = ds_malloc(ctx, 3 * NT * ncol, sizeof(double));
  if (!Pi)
    return INFINITY;
  double err = INFINITY;
  if (ds_regge_operator(ctx, R, NT, xt, Pi) == DS_OK) {
    err = 0.0;
    for (int t = 0; t < NT; t++) {
      double ex[3];
      f(data, xt + 2 * t, ex);
      for (int c = 0; c < 3; c++) {
        double v = 0.0;
        for (size_t j = 0; j < ncol; j++)
          v += Pi[(size_t)(3 * t + c) * ncol + j] * s[j];
        err = tmax(err, fabs(v - ex[c]) / scale);
      }
    }
  }
  ds_free(ctx, Pi);
  return err;
}

int main(void)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx) != DS_OK)
    return 1;
  trng rng = {0x9e3779b97f4a7c15ULL};
  static hirules H;
  H.ne = 40;
  TCHECK(ds_quad_edge(ctx, H.ne, H.se, H.we) == DS_OK, "edge rule");
  TCHECK(ds_quad_triangle(ctx, DS_QUAD_MAXDEG, &H.q) == DS_OK, "triangle rule");

  /* Dubiner polynomials: orthonormal on T up to degree 12 (degree-31 rule exact for products) and
   * spanning P^n (the interpolation tests below reproduce P^r through them) */
  {
    enum { DD = 12, ND = NMONO(DD) };
    static double G[ND][ND];
    for (int q = 0; q < H.q.n; q++) {
      double D[ND];
      ds_regge_dubiner(DD, H.q.x[q], D);
      for (int i = 0; i < ND; i++)
        for (int j = 0; j < ND; j++)
          G[i][j] += H.q.w[q] * D[i] * D[j];
    }
    double e = 0.0;
    for (int i = 0; i < ND; i++)
      for (int j = 0; j < ND; j++)
        e = tmax(e, fabs(G[i][j] - (i == j ? 1.0 : 0.0)));
    TFIG("Dubiner basis", "Gram matrix - I", e, "<", 3e-14);
    printf("Dubiner polynomials of degree <= %d: |Gram - I| = %.1e\n", DD, e);
  }

  for (int k = 1; k <= DS_FE_MAXK; k++) {
    int r = k - 1;
    ds_regge *R = NULL;
    int rc = ds_regge_create(ctx, k, -1, NULL, &R);
    TCHECK(rc == DS_OK && R, "k=%d: create rc %d: %s", k, rc, ds_ctx_message(ctx));
    if (!R) {
      ds_ctx_clear(ctx);
      continue;
    }
    /* 1. sizes */
    TCHECK(R->dim == 3 * k * (k + 1) / 2 && ds_regge_dim(k) == R->dim, "k=%d: dim %d", k, R->dim);
    TCHECK(R->dim == 3 * (r + 1) + 3 * r * (r + 1) / 2, "k=%d: dof count", k);
    TCHECK(R->eps_degree >= 2 * r, "k=%d: eps_degree %d", k, R->eps_degree);
    TCHECK(R->nsample == 3 * R->n_edge + R->n_int && (r > 0 || R->n_int == 0), "k=%d: nsample", k);
    size_t ncol = 3 * (size_t)R->nsample;
    double *s = ds_malloc(ctx, ncol, sizeof(double)), *s2 = ds_malloc(ctx, ncol, sizeof(double));
    double *Pi = ds_malloc(ctx, 3 * ncol, sizeof(double));
    double *Ps = ds_malloc(ctx, 3 * ncol * ncol, sizeof(double));
    if (!s || !s2 || !Pi || !Ps) {
      TCHECK(0, "allocation");
      return 1;
    }
    double dofs[3 * DS_FE_MAXNK], dofs2[3 * DS_FE_MAXNK];

    /* 2. reproduction of P^r(sym) */
    double e_rep = 0.0;
    for (int trial = 0; trial < 5; trial++) {
      tfield f;
      tfield_random(&rng, r, &f);
      sample(R, tfield_fn, &f, s);
      e_rep = tmax(e_rep, target_error(ctx, R, &rng, s, tfield_fn, &f, maxabs((int)ncol, s)));
    }

    /* 3. projection: exact dofs for degree eps_degree, discrete identities for eps_degree + 3 */
    double e_dof = 0.0, e_idem = 0.0, e_ddof = 0.0, e_tt = 0.0;
    ds_regge_operator(ctx, R, R->nsample, R->xs, Ps); /* samples -> I_R at the sample points */
    for (int trial = 0; trial < 5; trial++) {
      for (int hi = 0; hi < 2; hi++) {
        tfield f;
        int deg = R->eps_degree + (hi ? 3 : 0);
        if (deg > MAXDEG)
          deg = MAXDEG;
        tfield_random(&rng, deg, &f);
        sample(R, tfield_fn, &f, s);
        double sc = maxabs((int)ncol, s);
        for (size_t i = 0; i < ncol; i++) { /* s2 = I_R eps sampled */
          double v = 0.0;
          for (size_t j = 0; j < ncol; j++)
            v += Ps[i * ncol + j] * s[j];
          s2[i] = v;
        }
        ifield I = {R, s, Pi};
        if (!hi) {
          exact_dofs(R, &H, tfield_fn, &f, dofs);
          exact_dofs(R, &H, ifield_fn, &I, dofs2);
          for (int i = 0; i < R->dim; i++)
            e_dof = tmax(e_dof, fabs(dofs[i] - dofs2[i]) / sc);
          /* the discrete dofs from samples are the documented functionals, exactly for this degree */
          ds_regge_dofs(R, s, dofs2);
          for (int i = 0; i < R->dim; i++)
            e_dof = tmax(e_dof, fabs(dofs[i] - dofs2[i]) / sc);
          /* tt-trace of I_R eps on edge e = L2(0,1) projection of t^T eps t onto P^r:
           * sum_j (2j + 1) l_{e,j} P_j(2s - 1) */
          for (int e = 0; e < 3; e++) {
            double t[2], x[2], ie[3], P[MAXDEG + 1];
            ds_fe_ref_edge_tangent(e, t);
            for (int rep = 0; rep < 3; rep++) {
              double sp = trng_uniform(&rng), proj = 0.0;
              ds_fe_ref_edge_point(e, sp, x);
              ifield_fn(&I, x, ie);
              ds_legendre(r + 1, 2.0 * sp - 1.0, P);
              for (int j = 0; j <= r; j++)
                proj += (2.0 * j + 1.0) * dofs[e * (r + 1) + j] * P[j];
              double tt = t[0] * t[0] * ie[0] + 2.0 * t[0] * t[1] * ie[1] + t[1] * t[1] * ie[2];
              e_tt = tmax(e_tt, fabs(tt - proj) / sc);
            }
          }
        } else {
          ds_regge_dofs(R, s, dofs);
          ds_regge_dofs(R, s2, dofs2);
          for (int i = 0; i < R->dim; i++)
            e_ddof = tmax(e_ddof, fabs(dofs[i] - dofs2[i]) / sc);
        }
        /* I_R(I_R eps) = I_R eps at random targets */
        e_idem = tmax(e_idem, target_error(ctx, R, &rng, s2, ifield_fn, &I, sc));
      }
    }

    /* 5. commuting diagram on edges for v in P^k and P^{2k-1} */
    double e_comm = 0.0;
    for (int trial = 0; trial < 4; trial++) {
      vfield v;
      v.deg = (trial % 2 == 0) ? k : 2 * k - 1;
      for (int a = 0; a < 2; a++)
        for (int m = 0; m < NMONO(v.deg); m++)
          v.c[a][m] = trng_range(&rng, -1.0, 1.0);
      sample(R, vfield_fn, &v, s);
      double sc = maxabs((int)ncol, s);
      ifield I = {R, s, Pi};
      for (int e = 0; e < 3; e++) {
        double t[2], x0[2], x1[2];
        ds_fe_ref_edge_tangent(e, t);
        ds_fe_ref_edge_point(e, 0.0, x0);
        ds_fe_ref_edge_point(e, 1.0, x1);
        double vt0 = t[0] * poly_eval(v.deg, v.c[0], x0) + t[1] * poly_eval(v.deg, v.c[1], x0);
        double vt1 = t[0] * poly_eval(v.deg, v.c[0], x1) + t[1] * poly_eval(v.deg, v.c[1], x1);
        for (int j = 0; j <= r; j++) {
          /* lhs: int t^T I_R eps t P_j; rhs: [v.t P_j] - int v.t (d/ds) P_j(2s-1) */
          double lhs = 0.0, rhs = vt1 * 1.0 - vt0 * ((j % 2) ? -1.0 : 1.0);
          for (int q = 0; q < H.ne; q++) {
            double x[2], eps[3], P[MAXDEG + 2], dP;
            ds_fe_ref_edge_point(e, H.se[q], x);
            ifield_fn(&I, x, eps);
            double tt = t[0] * t[0] * eps[0] + 2.0 * t[0] * t[1] * eps[1] + t[1] * t[1] * eps[2];
            double z = 2.0 * H.se[q] - 1.0;
            ds_legendre(j + 2, z, P);
            /* P_j'(z) = j (z P_j - P_{j-1}) / (z^2 - 1) is singular at +-1; use the sum form instead:
             * P_j' = sum_{i = j-1, j-3, ...} (2i + 1) P_i */
            dP = 0.0;
            for (int i = j - 1; i >= 0; i -= 2)
              dP += (2.0 * i + 1.0) * P[i];
            double vt = t[0] * poly_eval(v.deg, v.c[0], x) + t[1] * poly_eval(v.deg, v.c[1], x);
            lhs += H.we[q] * tt * P[j];
            rhs -= H.we[q] * vt * 2.0 * dP;
          }
          e_comm = tmax(e_comm, fabs(lhs - rhs) / sc);
        }
      }
    }

    /* 6. Green strain of P^k maps into R^3 */
    double e_green = 0.0;
    for (int trial = 0; trial < 3; trial++) {
      gfield g;
      g.k = k;
      double xn[2 * DS_FE_MAXNK];
      ds_fe_nodes(ctx, k, xn);
      for (int i = 0; i < ds_fe_nk(k); i++) {
        double Xn[3] = {xn[2 * i], xn[2 * i + 1], 0.0};
        for (int j = 0; j < 3; j++) {
          g.X[i][j] = Xn[j] + 0.1 * trng_range(&rng, -1.0, 1.0);
          g.x[i][j] = g.X[i][j] + 0.3 * trng_range(&rng, -1.0, 1.0);
        }
      }
      sample(R, gfield_fn, &g, s);
      double sc = maxabs((int)ncol, s);
      ifield I = {R, s, Pi};
      exact_dofs(R, &H, gfield_fn, &g, dofs);
      exact_dofs(R, &H, ifield_fn, &I, dofs2);
      for (int i = 0; i < R->dim; i++)
        e_green = tmax(e_green, fabs(dofs[i] - dofs2[i]) / sc);
    }

    /* 7. coefficient path = Pi path */
    double e_coef = 0.0;
    {
      tfield f;
      tfield_random(&rng, R->eps_degree, &f);
      sample(R, tfield_fn, &f, s);
      double coef[3 * DS_FE_MAXNK], x[2], a[3], b[3];
      ds_regge_coeffs(R, s, coef);
      ifield I = {R, s, Pi};
      for (int t = 0; t < 10; t++) {
        random_point(&rng, x);
        ds_regge_eval(R, coef, x, a);
        ifield_fn(&I, x, b);
        for (int c = 0; c < 3; c++)
          e_coef = tmax(e_coef, fabs(a[c] - b[c]));
      }
    }

    /* about 10 times the largest errors over k (Release and Debug+ASan): 1.8e-15, 1.3e-15, 1.1e-15,
     * 1.6e-15, 2.7e-15, 7.7e-16, 3.3e-16, 1.8e-15 */
    const double tol = 2e-14;
    const char *row = tfmt("k=%d", k);
    TFIG(row, "reproduction of P^r(sym)", e_rep, "<", tol);
    TFIG(row, "dofs of I_R eps vs eps", e_dof, "<", 1.5e-14);
    TFIG(row, "discrete dofs", e_ddof, "<", 1e-14);
    TFIG(row, "I_R I_R - I_R", e_idem, "<", 2e-14);
    TFIG(row, "tt-trace vs edge L2 projection", e_tt, "<", 3e-14);
    TFIG(row, "commuting edge moments", e_comm, "<", 8e-15);
    TFIG(row, "Green strain dofs", e_green, "<", 4e-15);
    TFIG(row, "coefficient path vs Pi", e_coef, "<", 2e-14);
    printf("k=%d r=%d: dim %2d, eps_degree %2d, samples %3d (edge %d x 3, interior %3d), cond(M) %.1e\n"
           "        reproduce P^r %.1e, dofs exact %.1e, dofs discrete %.1e, idempotent %.1e, commuting %.1e, "
           "Green %.1e, coef %.1e, tt-trace %.1e\n",
           k, r, R->dim, R->eps_degree, R->nsample, R->n_edge, R->n_int, R->cond, e_rep, e_dof, e_ddof, e_idem,
           e_comm, e_green, e_coef, e_tt);

    /* 7. options: minimum eps_degree, supplied interior rule */
    ds_regge *R2 = NULL;
    for (int opt = 0; opt < 2; opt++) {
      ds_quad qe;
      ds_quad_triangle(ctx, 2 * k, &qe);
      rc = opt == 0 ? ds_regge_create(ctx, k, r, NULL, &R2) : ds_regge_create(ctx, k, -1, &qe, &R2);
      TCHECK(rc == DS_OK, "k=%d opt %d: rc %d %s", k, opt, rc, ds_ctx_message(ctx));
      if (rc != DS_OK) {
        ds_ctx_clear(ctx);
        continue;
      }
      TCHECK(R2->eps_degree >= r, "k=%d opt %d: eps_degree %d", k, opt, R2->eps_degree);
      if (opt == 1 && r > 0) {
        int ee = 2 * R2->n_edge - 1 - r, ei = qe.degree - r + 1;
        TCHECK(R2->n_int == qe.n && R2->eps_degree == (ei < ee ? ei : ee), "k=%d: supplied rule: n_int %d eps_degree %d",
               k, R2->n_int, R2->eps_degree);
      }
      double *s3 = ds_malloc(ctx, 3 * (size_t)R2->nsample, sizeof(double));
      tfield f;
      tfield_random(&rng, r, &f);
      sample(R2, tfield_fn, &f, s3);
      double e = target_error(ctx, R2, &rng, s3, tfield_fn, &f, maxabs(3 * R2->nsample, s3));
      TFIG(tfmt("k=%d option %d", k, opt), "reproduction of P^r(sym)", e, "<", tol);
      ds_free(ctx, s3);
      ds_regge_destroy(&R2);
    }

    ds_free(ctx, s);
    ds_free(ctx, s2);
    ds_free(ctx, Pi);
    ds_free(ctx, Ps);
    ds_regge_destroy(&R);
    TCHECK(R == NULL, "destroy leaves NULL");
  }

  /* 4. k = 1 closed form */
  {
    const double psi[3][3] = {{1.0, 0.5, 0.0}, {0.0, -0.5, 0.0}, {0.0, 0.5, 1.0}}; /* (e11, e12, e22) */
    for (int e = 0; e < 3; e++)
      for (int f = 0; f < 3; f++) {
        double t[2];
        ds_fe_ref_edge_tangent(f, t);
        double tt = t[0] * t[0] * psi[e][0] + 2 * t[0] * t[1] * psi[e][1] + t[1] * t[1] * psi[e][2];
        TCHECK(fabs(tt - (e == f)) < 1e-15, "psi_%d on edge %d: %g", e, f, tt);
      }
    for (int deg = 0; deg <= 2; deg++) {
      ds_regge *R = NULL;
      int rc = ds_regge_create(ctx, 1, deg == 2 ? 2 : -1, NULL, &R); /* default: midpoint, exact deg <= 1 */
      TCHECK(rc == DS_OK, "k=1 create");
      if (rc != DS_OK)
        break;
      TCHECK(R->eps_degree >= deg, "k=1: eps_degree %d", R->eps_degree);
      tfield f;
      tfield_random(&rng, deg, &f);
      double s[3 * DS_QUAD_EDGE_MAXPTS], dofs[3], coef[3], c[3];
      sample(R, tfield_fn, &f, s);
      ds_regge_dofs(R, s, dofs);
      ds_regge_coeffs(R, s, coef);
      exact_dofs(R, &H, tfield_fn, &f, c); /* c_e = int t^T eps t ds */
      double err = 0.0;
      for (int e = 0; e < 3; e++) {
        err = tmax(err, fabs(dofs[e] - c[e]));
        if (deg == 0) { /* constant: dof = t^T eps t */
          double t[2];
          ds_fe_ref_edge_tangent(e, t);
          double tt = t[0] * t[0] * f.coef[0][0] + 2 * t[0] * t[1] * f.coef[1][0] + t[1] * t[1] * f.coef[2][0];
          err = tmax(err, fabs(dofs[e] - tt));
        }
      }
      double x[2], ie[3];
      random_point(&rng, x);
      ds_regge_eval(R, coef, x, ie); /* I_R eps is constant for k = 1 */
      for (int comp = 0; comp < 3; comp++) {
        double v = c[0] * psi[0][comp] + c[1] * psi[1][comp] + c[2] * psi[2][comp];
        err = tmax(err, fabs(ie[comp] - v));
        if (deg == 0)
          err = tmax(err, fabs(ie[comp] - f.coef[comp][0])); /* I_R of a constant is itself */
      }
      TFIG(tfmt("k=1 closed form, eps degree %d", deg), "error", err, "<", 1e-15);
      printf("k=1 closed form (eps of degree %d, %d edge point%s): I_R eps = sum_e c_e psi_e, error %.1e\n", deg,
             R->n_edge, R->n_edge > 1 ? "s" : "", err);
      ds_regge_destroy(&R);
    }
  }

  /* 8. bad input and allocation-failure sweep */
  {
    ds_regge *R = (ds_regge *)&R;
    TCHECK(ds_regge_create(ctx, 0, -1, NULL, &R) == DS_ERR_INPUT && R == NULL, "k=0 accepted");
    ds_ctx_clear(ctx);
    TCHECK(ds_regge_create(ctx, 3, 1, NULL, &R) == DS_ERR_INPUT, "eps_degree < k-1 accepted");
    ds_ctx_clear(ctx);
    ds_quad q1;
    ds_quad_triangle(ctx, 1, &q1);
    TCHECK(ds_regge_create(ctx, 3, -1, &q1, &R) == DS_ERR_INPUT, "too weak interior rule accepted");
    ds_ctx_clear(ctx);
    TCHECK(ds_regge_dim(0) == -1 && ds_regge_dim(DS_FE_MAXK + 1) == -1, "dim range");
    R = NULL;
    ds_regge_destroy(NULL);
    ds_regge_destroy(&R);
    long live0 = ds_ctx_alloc_live(ctx);
    int ok_seen = 0;
    for (long n = 1; n <= 10 && !ok_seen; n++) {
      ds_ctx_fail_alloc(ctx, n);
      int rc = ds_regge_create(ctx, 3, -1, NULL, &R);
      ds_ctx_fail_alloc(ctx, 0);
      TCHECK(rc == DS_OK || (rc == DS_ERR_MEMORY && R == NULL), "fail_alloc %ld: rc %d", n, rc);
      ok_seen = rc == DS_OK;
      ds_regge_destroy(&R);
      ds_ctx_clear(ctx);
      TCHECK(ds_ctx_alloc_live(ctx) == live0, "fail_alloc %ld: %ld allocations leaked", n,
             ds_ctx_alloc_live(ctx) - live0);
    }
    TCHECK(ok_seen, "allocation sweep never succeeded");
  }

  ds_ctx_destroy(&ctx);
  return tdone();
}
