/* runtime/solid/solid.c: thick-shell tetrahedral body from a shell mesh, Taylor-Hood electromechanical element
 * (P2 u / P1 p / P2 phi), assembly of the monolithic system, load stages and state (see solid.h for the
 * conventions; solid/problem_solid.c makes it a ds_problem for the path solver and the run driver). */
#include "solid/solid.h"
#include "kernels/kernels.h"
#include "fe/quadrature.h"
#include "solve/sparse.h"
#include "core/threads.h"
#include "solve/assemble.h"
#include "shell/thickness.h"
#include "shell/visco.h"
#include <math.h>
#include <string.h>
#include <time.h>

#define NV 10            /* P2 tetrahedron nodes */
#define MAXQ 216         /* up to 6 points per direction */
#define MAXDE (3 * NV + NV + 4)
#define MAXIN 13

/* VTK_QUADRATIC_TETRA edges: node 4 + k is the midpoint of edge k */
static const int TET_EDGE[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};

struct ds_solid {
  ds_ctx *ctx;
  const ds_mesh *sh;
  ds_solid_opts o;
  double prm[12];
  int nprm;
  double mu0;
  double p0;             /* pressure of the stress-free reference, 2 Psi_1 + 4 Psi_2 at I1 = I2 = 3 */
  const dsk_kernel *k;
  int coupled;
  int efield;
  int nl, nlev, nsh, nnode;
  double (*x)[3];
  double (*nrm)[3];      /* [nsh] unit normals */
  int nelem;
  int (*tet)[NV];
  int *node_pv;          /* [nnode] pressure vertex index or -1 */
  int npv;
  int ndu, nphi, ndof, nde;
  /* quadrature on the reference tetrahedron */
  int nq;
  double qw[MAXQ];
  double N[MAXQ][NV], dN[MAXQ][NV][3], L[MAXQ][4];
  double *Eq;            /* [nelem][nq][3] prescribed material field per volt, NULL if none */
  double *phi0;          /* [nnode] undeformed-body potential for bottom 1, top 0 (coupled, uncoupled) */
  /* constraints and numbering */
  int *fixed;            /* [ndof] */
  double *val;           /* [ndof] prescribed value per unit lambda */
  double *hold;          /* [ndof] prescribed value held from earlier load stages */
  const char **who;      /* [ndof] condition that prescribed it */
  int *free_of;          /* [ndof] free index or -1 */
  int nfree;
  int *edof;             /* [nelem][nde] global dofs */
  int *efree;            /* [nelem][nde] free dofs (-1 prescribed) */
  ds_sparse *A;
  double *xs, *xs0;      /* [ndof] state, last committed state */
  double *re_all;        /* [nelem][nde] element residuals of the last assembly */
  double lambda, lambda0;
  double V;              /* voltage per unit lambda [V] */
  double Vhold;          /* voltage held from earlier load stages [V] */
  double xscale;         /* body size [m] (increment scale of the potential and pressure dofs) */
  int is_setup;
  int nthreads;          /* threads of the element loop */
  double *Kall, *rlall;  /* [nelem][nde][nde], [nelem][nde]: element blocks and load derivatives of the last assembly */
  /* viscous branches (runtime/shell/visco.h): one branch object per thread, the committed history of every
   * quadrature point [nelem][nq][nhist], the time step from the committed state */
  ds_visco_opts visco;
  ds_visco **vis;
  int nvis, nhist;
  double *hist;
  double vdt;
};

static int visco_pass(ds_solid *s, int init);

/* ---- geometry helpers --------------------------------------------------------------------- */

static void p2_tet(const double z[3], double N[NV], double dN[NV][3])
{
  const double L[4] = {1 - z[0] - z[1] - z[2], z[0], z[1], z[2]};
  static const double dL[4][3] = {{-1, -1, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int i = 0; i < 4; i++) {
    N[i] = L[i] * (2 * L[i] - 1);
    for (int c = 0; c < 3; c++)
      dN[i][c] = (4 * L[i] - 1) * dL[i][c];
  }
  for (int k = 0; k < 6; k++) {
    const int i = TET_EDGE[k][0], j = TET_EDGE[k][1];
    N[4 + k] = 4 * L[i] * L[j];
    for (int c = 0; c < 3; c++)
      dN[4 + k][c] = 4 * (L[i] * dL[j][c] + L[j] * dL[i][c]);
  }
}

static double inv3(const double A[3][3], double B[3][3])
{
  const double d = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                   A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  B[0][0] = (A[1][1] * A[2][2] - A[1][2] * A[2][1]) / d;
  B[0][1] = (A[0][2] * A[2][1] - A[0][1] * A[2][2]) / d;
  B[0][2] = (A[0][1] * A[1][2] - A[0][2] * A[1][1]) / d;
  B[1][0] = (A[1][2] * A[2][0] - A[1][0] * A[2][2]) / d;
  B[1][1] = (A[0][0] * A[2][2] - A[0][2] * A[2][0]) / d;
  B[1][2] = (A[0][2] * A[1][0] - A[0][0] * A[1][2]) / d;
  B[2][0] = (A[1][0] * A[2][1] - A[1][1] * A[2][0]) / d;
  B[2][1] = (A[0][1] * A[2][0] - A[0][0] * A[2][1]) / d;
  B[2][2] = (A[0][0] * A[1][1] - A[0][1] * A[1][0]) / d;
  return d;
}

/* material gradients of the shape functions at point q of element e: gN[NV][3]; returns det dX/dz */
static double elem_grad(const ds_solid *s, int e, int q, double gN[NV][3])
{
  double J[3][3] = {{0}}, Ji[3][3];
  const int *tn = s->tet[e];
  for (int a = 0; a < NV; a++)
    for (int i = 0; i < 3; i++)
      for (int c = 0; c < 3; c++)
        J[i][c] += s->x[tn[a]][i] * s->dN[q][a][c];
  const double det = inv3(J, Ji);
  for (int a = 0; a < NV; a++)
    for (int j = 0; j < 3; j++)
      gN[a][j] = s->dN[q][a][0] * Ji[0][j] + s->dN[q][a][1] * Ji[1][j] + s->dN[q][a][2] * Ji[2][j];
  return det;
}

/* shell mid-edge node of the edge joining local corners la, lb of shell element en (order 2) */
static int shell_mid(const int *en, int la, int lb)
{
  for (int e = 0; e < 3; e++)
    if ((e == la && (e + 1) % 3 == lb) || (e == lb && (e + 1) % 3 == la))
      return en[3 + e];
  return -1;
}

/* ---- construction ------------------------------------------------------------------------- */

/* The unit normals at the shell's nodes: the given ones (normalised), or the average of the elements'
 * normals at each node. */
static int solid_normals(ds_ctx *ctx, ds_solid *s, const ds_mesh *sh, const ds_solid_opts *o)
{
  s->nrm = ds_calloc(ctx, (size_t)s->nsh, sizeof *s->nrm);
  DS_CHECK_ALLOC(ctx, s->nrm);
  if (o->normal) {
    for (int a = 0; a < s->nsh; a++) {
      double l = sqrt(o->normal[a][0] * o->normal[a][0] + o->normal[a][1] * o->normal[a][1] +
                      o->normal[a][2] * o->normal[a][2]);
      DS_CHECK(ctx, l > 0.5 && l < 2, DS_ERR_INPUT, "solid: normal of shell node %d is not unit", a);
      for (int i = 0; i < 3; i++)
        s->nrm[a][i] = o->normal[a][i] / l;
    }
  } else {
    double th[12];
    ds_mesh_ref_nodes(2, th);
    for (int e = 0; e < sh->nelem; e++) {
      const int *en = sh->elem + (size_t)e * sh->nloc;
      for (int a = 0; a < 6; a++) {
        double X[3], d[6];
        ds_mesh_eval(sh, e, th + 2 * a, X, d);
        double n[3] = {d[1] * d[5] - d[2] * d[4], d[2] * d[3] - d[0] * d[5], d[0] * d[4] - d[1] * d[3]};
        double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int i = 0; i < 3; i++)
          s->nrm[en[a]][i] += n[i] / l;
      }
    }
    for (int a = 0; a < s->nsh; a++) {
      double l = sqrt(s->nrm[a][0] * s->nrm[a][0] + s->nrm[a][1] * s->nrm[a][1] + s->nrm[a][2] * s->nrm[a][2]);
      DS_CHECK(ctx, l > 0, DS_ERR_INPUT, "solid: shell node %d has no normal (unused node?)", a);
      for (int i = 0; i < 3; i++)
        s->nrm[a][i] /= l;
    }
  }
  return DS_OK;
}

/* The tetrahedra: 3 per prism, diagonals from the lower-numbered vertex on the lower level, each
 * positively oriented, with its 6 edge nodes. */
static void solid_tets(ds_solid *s, const ds_mesh *sh)
{
  int ne = 0;
  for (int e = 0; e < sh->nelem; e++) {
    const int *en = sh->elem + (size_t)e * sh->nloc;
    int c[3] = {0, 1, 2};
    for (int i = 0; i < 3; i++) /* sort local corners by node index */
      for (int j = i + 1; j < 3; j++)
        if (en[c[j]] < en[c[i]]) {
          int tt = c[i];
          c[i] = c[j];
          c[j] = tt;
        }
    for (int l = 0; l < s->nl; l++) {
      const int lb = 2 * l, lt = 2 * l + 2;
      const int tv[3][4][2] = {{{c[0], lb}, {c[1], lb}, {c[2], lb}, {c[2], lt}},
                               {{c[0], lb}, {c[1], lb}, {c[1], lt}, {c[2], lt}},
                               {{c[0], lb}, {c[0], lt}, {c[1], lt}, {c[2], lt}}};
      for (int t = 0; t < 3; t++) {
        int v[4][2];
        memcpy(v, tv[t], sizeof v);
        /* positive orientation of the straight vertex tetrahedron */
        double X[4][3];
        for (int m = 0; m < 4; m++)
          memcpy(X[m], s->x[v[m][1] * s->nsh + en[v[m][0]]], sizeof X[m]);
        double a1[3], a2[3], a3[3];
        for (int i = 0; i < 3; i++) {
          a1[i] = X[1][i] - X[0][i];
          a2[i] = X[2][i] - X[0][i];
          a3[i] = X[3][i] - X[0][i];
        }
        double vol = a1[0] * (a2[1] * a3[2] - a2[2] * a3[1]) - a1[1] * (a2[0] * a3[2] - a2[2] * a3[0]) +
                     a1[2] * (a2[0] * a3[1] - a2[1] * a3[0]);
        if (vol < 0) {
          int tt[2] = {v[1][0], v[1][1]};
          v[1][0] = v[2][0];
          v[1][1] = v[2][1];
          v[2][0] = tt[0];
          v[2][1] = tt[1];
        }
        int *tn = s->tet[ne];
        for (int m = 0; m < 4; m++)
          tn[m] = v[m][1] * s->nsh + en[v[m][0]];
        for (int kk = 0; kk < 6; kk++) {
          const int *p = v[TET_EDGE[kk][0]], *q = v[TET_EDGE[kk][1]];
          const int nd = p[0] == q[0] ? en[p[0]] : shell_mid(en, p[0], q[0]);
          tn[4 + kk] = ((p[1] + q[1]) / 2) * s->nsh + nd;
        }
        ne++;
      }
    }
  }
}

/* The quadrature. Default (qm = 0): the symmetric 14-point rule of degree 5 with positive weights
 * (Walkington; Keast's no. 6), checked here against the exact monomial integrals a! b! c! / (a + b + c + 3)!.
 * qm = m >= 1: collapsed Gauss, z = (u (1 - v)(1 - w), v (1 - w), w), Legendre x Jacobi(1,0) x Jacobi(2,0),
 * m^3 points exact for degree 2m - 1 (for checks of the quadrature error). */
static int solid_quadrature(ds_ctx *ctx, ds_solid *s, int qm)
{
  if (qm == 0) {
    static const double a1 = 0.0927352503108912, w1 = 0.01224884051939366;
    static const double a2 = 0.3108859192633006, w2 = 0.01878132095300264;
    static const double c3 = 0.4544962958743504, d3 = 0.0455037041256496, w3 = 0.007091003462846911;
    double pts[14][4];
    double wts[14];
    int n = 0;
    const double aa[2] = {a1, a2}, ww[2] = {w1, w2};
    for (int g = 0; g < 2; g++)
      for (int v = 0; v < 4; v++, n++) {
        for (int i = 0; i < 4; i++)
          pts[n][i] = i == v ? 1 - 3 * aa[g] : aa[g];
        wts[n] = ww[g];
      }
    for (int kk = 0; kk < 6; kk++, n++) {
      for (int i = 0; i < 4; i++)
        pts[n][i] = (i == TET_EDGE[kk][0] || i == TET_EDGE[kk][1]) ? c3 : d3;
      wts[n] = w3;
    }
    s->nq = 14;
    for (int q = 0; q < 14; q++) {
      const double z[3] = {pts[q][1], pts[q][2], pts[q][3]};
      s->qw[q] = wts[q];
      p2_tet(z, s->N[q], s->dN[q]);
      for (int i = 0; i < 4; i++)
        s->L[q][i] = pts[q][i];
    }
    static const double fact[9] = {1, 1, 2, 6, 24, 120, 720, 5040, 40320};
    for (int a = 0; a <= 5; a++)
      for (int b = 0; a + b <= 5; b++)
        for (int c = 0; a + b + c <= 5; c++) {
          double sum = 0;
          for (int q = 0; q < 14; q++)
            sum += s->qw[q] * pow(s->L[q][1], a) * pow(s->L[q][2], b) * pow(s->L[q][3], c);
          const double ex = fact[a] * fact[b] * fact[c] / fact[a + b + c + 3];
          DS_CHECK(ctx, fabs(sum - ex) <= 1e-13 * ex, DS_ERR_INTERNAL,
                        "solid: 14-point tetrahedron rule not exact for x^%d y^%d z^%d (%.17g vs %.17g)", a, b, c,
                        sum, ex);
        }
  } else {
    const int m = qm;
    double ga[8], wa[8], gb[8], wb[8], gc[8], wc[8];
    DS_CALL(ctx, ds_quad_gauss_jacobi(ctx, m, 0, 0, ga, wa));
    DS_CALL(ctx, ds_quad_gauss_jacobi(ctx, m, 1, 0, gb, wb));
    DS_CALL(ctx, ds_quad_gauss_jacobi(ctx, m, 2, 0, gc, wc));
    s->nq = 0;
    for (int i = 0; i < m; i++)
      for (int j = 0; j < m; j++)
        for (int l = 0; l < m; l++) {
          const double u = 0.5 * (1 + ga[i]), v = 0.5 * (1 + gb[j]), w = 0.5 * (1 + gc[l]);
          const double z[3] = {u * (1 - v) * (1 - w), v * (1 - w), w};
          const int q = s->nq++;
          s->qw[q] = wa[i] * wb[j] * wc[l] / 64.0;
          p2_tet(z, s->N[q], s->dN[q]);
          s->L[q][0] = 1 - z[0] - z[1] - z[2];
          s->L[q][1] = z[0];
          s->L[q][2] = z[1];
          s->L[q][3] = z[2];
        }
  }
  return DS_OK;
}

/* Every quadrature point of every element must have a positive Jacobian. */
static int solid_check_jacobians(ds_ctx *ctx, const ds_solid *s, const ds_mesh *sh, double t)
{
  for (int e = 0; e < s->nelem; e++)
    for (int q = 0; q < s->nq; q++) {
      double gN[NV][3];
      const double det = elem_grad(s, e, q, gN);
      const double *X0 = s->x[s->tet[e][0]];
      DS_CHECK(ctx, det > 0 && isfinite(det), DS_ERR_INPUT,
                    "%s: solid body: tetrahedron %d (near (%.6g, %.6g, %.6g)) is inverted or degenerate (det %g): "
                    "is the thickness t = %g larger than a radius of curvature?",
                    sh->source ? sh->source : "mesh", e, X0[0], X0[1], X0[2], det, t);
    }
  return DS_OK;
}

int ds_solid_create(ds_ctx *ctx, const ds_mesh *sh, const ds_solid_opts *o, ds_solid **out)
{
  *out = NULL;
  DS_CHECK(ctx, sh && o && o->law, DS_ERR_INPUT, "solid: NULL mesh or options");
  DS_CHECK(ctx, sh->order == 2, DS_ERR_INPUT,
           "solid: the 3D body is extruded from a shell mesh of order 2 (6-node triangles), got order %d", sh->order);
  DS_CHECK(ctx, o->nlayer >= 1 && o->nlayer <= 1000, DS_ERR_INPUT, "solid: layers = %d must be 1..1000", o->nlayer);
  DS_CHECK(ctx, o->t > 0 && isfinite(o->t), DS_ERR_INPUT, "solid: thickness %g must be > 0", o->t);
  DS_CHECK(ctx, o->qm >= 0 && o->qm <= 6, DS_ERR_INPUT, "solid: quadrature points per direction %d must be 1..6", o->qm);
  DS_CHECK(ctx, o->efield != DS_EFIELD_UNCOUPLED_LINEAR, DS_ERR_INPUT,
           "solid: efield = uncoupled_linear is the shell's linearisation of the uncoupled field; its 3D "
           "counterpart is efield = uncoupled");
  char kn[96];
  const int coupled = o->efield == DS_EFIELD_COUPLED;
  snprintf(kn, sizeof kn, "solid_%s_%s", o->law, coupled ? "coupled" : "prescribed");
  const dsk_kernel *k = ds_kernel_find(kn);
  DS_CHECK(ctx, k != NULL, DS_ERR_INPUT, "solid: no generated kernel %s (law '%s')", kn, o->law);
  snprintf(kn, sizeof kn, "law_%s", o->law);
  const dsk_kernel *lk = ds_kernel_find(kn);
  DS_CHECK(ctx, lk != NULL && lk->nprm + 1 == k->nprm && k->nprm <= 12, DS_ERR_INPUT, "solid: law kernel %s", kn);

  ds_solid *s = ds_calloc(ctx, 1, sizeof *s);
  DS_CHECK_ALLOC(ctx, s);
  int rc = DS_OK;
  s->ctx = ctx;
  s->sh = sh;
  s->o = *o;
  s->o.normal = NULL;
  s->k = k;
  s->coupled = coupled;
  s->efield = o->efield;
  for (int i = 0; i < lk->nprm; i++)
    s->prm[i] = o->prm[i];
  s->prm[lk->nprm] = o->eps;
  s->nprm = k->nprm;
  {
    double lo[6];
    int lrc = ds_law_eval(lk, s->prm, 3.0, 3.0, lo);
    s->mu0 = 2 * (lo[1] + lo[2]);
    s->p0 = 2 * lo[1] + 4 * lo[2];
    DS_CHECK_GOTO(ctx, rc, fail, lrc == 0 && s->mu0 > 0 && isfinite(s->mu0), DS_ERR_INPUT,
                  "solid: law %s: initial shear modulus %g must be > 0", o->law, s->mu0);
  }
  s->nl = o->nlayer;
  s->nlev = 2 * s->nl + 1;
  s->nsh = sh->nnode;
  s->nnode = s->nsh * s->nlev;
  s->nelem = 3 * s->nl * sh->nelem;
  /* normals */
  DS_CALL_GOTO(ctx, rc, fail, solid_normals(ctx, s, sh, o));
  /* nodes */
  s->x = ds_malloc(ctx, (size_t)s->nnode, sizeof *s->x);
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, s->x);
  for (int j = 0; j < s->nlev; j++) {
    const double xi = -0.5 * o->t + j * o->t / (2.0 * s->nl);
    for (int a = 0; a < s->nsh; a++)
      for (int i = 0; i < 3; i++)
        s->x[j * s->nsh + a][i] = sh->x[a][i] + xi * s->nrm[a][i];
  }
  /* tetrahedra */
  s->tet = ds_malloc(ctx, (size_t)s->nelem, sizeof *s->tet);
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, s->tet);
  solid_tets(s, sh);
  /* pressure vertices */
  s->node_pv = ds_malloc(ctx, (size_t)s->nnode, sizeof(int));
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, s->node_pv);
  for (int i = 0; i < s->nnode; i++)
    s->node_pv[i] = -1;
  for (int e = 0; e < s->nelem; e++)
    for (int m = 0; m < 4; m++)
      s->node_pv[s->tet[e][m]] = 1;
  for (int i = 0; i < s->nnode; i++)
    if (s->node_pv[i] > 0)
      s->node_pv[i] = s->npv++;
  s->ndu = 3 * s->nnode;
  s->nphi = coupled ? s->nnode : 0;
  s->ndof = s->ndu + s->nphi + s->npv;
  s->nde = 3 * NV + (coupled ? NV : 0) + 4;
  DS_CALL_GOTO(ctx, rc, fail, solid_quadrature(ctx, s, o->qm));
  DS_CALL_GOTO(ctx, rc, fail, solid_check_jacobians(ctx, s, sh, o->t));
  s->fixed = ds_calloc(ctx, (size_t)s->ndof, sizeof(int));
  s->val = ds_calloc(ctx, (size_t)s->ndof, sizeof(double));
  s->who = ds_calloc(ctx, (size_t)s->ndof, sizeof(char *));
  s->xs = ds_calloc(ctx, (size_t)s->ndof, sizeof(double));
  s->xs0 = ds_calloc(ctx, (size_t)s->ndof, sizeof(double));
  s->hold = ds_calloc(ctx, (size_t)s->ndof, sizeof(double));
  DS_CHECK_ALLOC_GOTO(ctx, rc, fail, s->fixed && s->val && s->who && s->xs && s->xs0 && s->hold ? s : NULL);
  *out = s;
  return DS_OK;
fail:
  ds_solid_destroy(&s);
  return rc;
}

void ds_solid_destroy(ds_solid **sp)
{
  if (!sp || !*sp)
    return;
  ds_solid *s = *sp;
  ds_ctx *ctx = s->ctx;
  ds_sparse_destroy(&s->A);
  ds_free(ctx, s->nrm);
  ds_free(ctx, s->x);
  ds_free(ctx, s->tet);
  ds_free(ctx, s->node_pv);
  ds_free(ctx, s->Eq);
  ds_free(ctx, s->phi0);
  ds_free(ctx, s->fixed);
  ds_free(ctx, s->val);
  ds_free(ctx, s->who);
  ds_free(ctx, s->free_of);
  ds_free(ctx, s->edof);
  ds_free(ctx, s->efree);
  ds_free(ctx, s->xs);
  ds_free(ctx, s->xs0);
  ds_free(ctx, s->hold);
  ds_free(ctx, s->re_all);
  ds_free(ctx, s->rlall);
  ds_free(ctx, s->Kall);
  for (int t = 0; t < s->nvis; t++)
    ds_visco_destroy(&s->vis[t]);
  ds_free(ctx, s->vis);
  ds_free(ctx, s->hist);
  ds_free(ctx, s);
  *sp = NULL;
}

/* ---- constraints -------------------------------------------------------------------------- */

static int prescribe(ds_solid *s, int dof, double v, const char *who)
{
  if (s->fixed[dof]) {
    DS_CHECK(s->ctx, s->val[dof] == v, DS_ERR_INPUT,
             "solid: conflicting boundary conditions '%s' and '%s' on dof %d (node %d): values %g and %g",
             s->who[dof], who, dof, dof < s->ndu ? dof / 3 : -1, s->val[dof], v);
    return DS_OK;
  }
  s->fixed[dof] = 1;
  s->val[dof] = v;
  s->who[dof] = who;
  return DS_OK;
}

/* constrain components (mask bits) of u at shell node a, levels j0..j1 */
static int fix_node(ds_solid *s, int a, int j0, int j1, int mask, const double *value, const char *who)
{
  for (int j = j0; j <= j1; j++)
    for (int i = 0; i < 3; i++)
      if (mask & (1 << i))
        DS_CALL(s->ctx, prescribe(s, 3 * (j * s->nsh + a) + i, value ? value[i] : 0.0, who));
  return DS_OK;
}

int ds_solid_add_bc(ds_solid *s, const ds_bc *bc)
{
  ds_ctx *ctx = s->ctx;
  DS_CHECK(ctx, !s->is_setup, DS_ERR_INPUT, "solid: boundary condition '%s' after setup", bc->name);
  const char *who = bc->name ? bc->name : "bc";
  if (bc->type == DS_BC_FREE)
    return DS_OK;
  DS_CHECK(ctx, !(bc->type == DS_BC_FIX && bc->fix_alpha), DS_ERR_INPUT,
           "bc '%s': alpha = fixed (an edge rotation of the shell) has no 3D counterpart; use clamped or symmetry",
           who);
  int mask = 7, j0 = s->nl, j1 = s->nl;
  const double *value = NULL;
  if (bc->type == DS_BC_FIX) {
    mask = bc->mask;
    value = bc->value;
  } else if (bc->type == DS_BC_SYMMETRY) {
    DS_CHECK(ctx, bc->mask >= 0 && bc->mask < 3, DS_ERR_INPUT, "bc '%s': symmetry axis %d", who, bc->mask);
    mask = 1 << bc->mask;
    j0 = 0;
    j1 = s->nlev - 1;
  } else if (bc->type == DS_BC_CLAMPED) {
    j0 = 0;
    j1 = s->nlev - 1;
  }
  if (bc->has_point) {
    const int a = bc->node;
    DS_CHECK(ctx, a >= 0 && a < s->sh->nnode, DS_ERR_INPUT, "bc '%s': node %d is not a node of the mesh", who, a);
    return fix_node(s, a, j0, j1, mask, value, who);
  }
  DS_CHECK(ctx, bc->label && bc->label->dim == DS_MESH_EDGES, DS_ERR_INPUT, "bc '%s' needs an edge label", who);
  for (int it = 0; it < bc->label->n; it++) {
    const int *en = s->sh->edge_node + (size_t)bc->label->items[it] * 3;
    for (int m = 0; m < 3; m++)
      DS_CALL(ctx, fix_node(s, en[m], j0, j1, mask, value, who));
  }
  return DS_OK;
}

void ds_solid_set_voltage(ds_solid *s, double V)
{
  s->V = V;
  /* after setup (the next load stage): the bottom electrode ramps to it */
  if (s->is_setup && s->coupled)
    for (int a = 0; a < s->nsh; a++)
      s->val[s->ndu + a] = V;
}

int ds_solid_nnode(const ds_solid *s) { return s->nnode; }
int ds_solid_nelem(const ds_solid *s) { return s->nelem; }
int ds_solid_ndof(const ds_solid *s) { return s->ndof; }
int ds_solid_nfree(const ds_solid *s) { return s->nfree; }
const double *ds_solid_x(const ds_solid *s) { return &s->x[0][0]; }
const int *ds_solid_conn(const ds_solid *s) { return &s->tet[0][0]; }
const double *ds_solid_state(const ds_solid *s) { return s->xs; }
double ds_solid_lambda(const ds_solid *s) { return s->lambda; }
int ds_solid_has_potential(const ds_solid *s) { return s->coupled; }

/* global dofs of element e in element order */
static void elem_dofs(const ds_solid *s, int e, int *d)
{
  const int *tn = s->tet[e];
  int n = 0;
  for (int a = 0; a < NV; a++)
    for (int i = 0; i < 3; i++)
      d[n++] = 3 * tn[a] + i;
  if (s->coupled)
    for (int a = 0; a < NV; a++)
      d[n++] = s->ndu + tn[a];
  for (int v = 0; v < 4; v++)
    d[n++] = s->ndu + s->nphi + s->node_pv[tn[v]];
}

/* Undeformed-body potential s->phi0 (bottom 1, top 0): Laplace with the electrodes as Dirichlet data,
 * SPD after elimination (CHOLMOD LLᵀ). Fills s->Eq = -V Grad phi0 per unit lambda if s->Eq exists
 * (uncoupled field); the coupled field uses phi0 as the predictor of its first step. */
static int undeformed_potential(ds_solid *s)
{
  ds_ctx *ctx = s->ctx;
  int rc = DS_OK;
  const int top = s->nlev - 1;
  int *fi = ds_malloc(ctx, (size_t)s->nnode, sizeof(int));
  int *ed = ds_malloc(ctx, (size_t)s->nelem * NV, sizeof(int));
  int *nd = ds_malloc(ctx, (size_t)s->nelem, sizeof(int));
  const int **ptr = ds_malloc(ctx, (size_t)s->nelem, sizeof(int *));
  double *phi = s->phi0 = ds_calloc(ctx, (size_t)s->nnode, sizeof(double));
  double *b = NULL;
  ds_sparse *A = NULL;
  DS_CHECK_ALLOC_GOTO(ctx, rc, done, fi && ed && nd && ptr && phi ? fi : NULL);
  int nf = 0;
  for (int i = 0; i < s->nnode; i++) {
    const int j = i / s->nsh;
    fi[i] = (j == 0 || j == top) ? -1 : nf++;
    phi[i] = j == 0 ? 1.0 : 0.0;
  }
  for (int e = 0; e < s->nelem; e++) {
    for (int a = 0; a < NV; a++)
      ed[e * NV + a] = fi[s->tet[e][a]];
    nd[e] = NV;
    ptr[e] = ed + e * NV;
  }
  if (nf > 0) {
    DS_CALL_GOTO(ctx, rc, done, ds_sparse_create(ctx, nf, s->nelem, nd, ptr, &A));
    b = ds_calloc(ctx, (size_t)nf, sizeof(double));
    DS_CHECK_ALLOC_GOTO(ctx, rc, done, b);
    for (int e = 0; e < s->nelem; e++) {
      double Ke[NV * NV] = {0};
      for (int q = 0; q < s->nq; q++) {
        double gN[NV][3];
        const double w = s->qw[q] * elem_grad(s, e, q, gN);
        for (int a = 0; a < NV; a++)
          for (int c = 0; c < NV; c++)
            Ke[a * NV + c] += w * (gN[a][0] * gN[c][0] + gN[a][1] * gN[c][1] + gN[a][2] * gN[c][2]);
      }
      DS_CALL_GOTO(ctx, rc, done, ds_sparse_add_element(A, e, Ke));
      for (int a = 0; a < NV; a++) {
        const int ia = fi[s->tet[e][a]];
        if (ia < 0)
          continue;
        for (int c = 0; c < NV; c++)
          if (fi[s->tet[e][c]] < 0)
            b[ia] -= Ke[a * NV + c] * phi[s->tet[e][c]];
      }
    }
    DS_CALL_GOTO(ctx, rc, done, ds_sparse_factor(A));
    DS_CALL_GOTO(ctx, rc, done, ds_sparse_solve(A, b, b));
    for (int i = 0; i < s->nnode; i++)
      if (fi[i] >= 0)
        phi[i] = b[fi[i]];
  }
  for (int e = 0; s->Eq && e < s->nelem; e++)
    for (int q = 0; q < s->nq; q++) {
      double gN[NV][3];
      elem_grad(s, e, q, gN);
      double *E = s->Eq + ((size_t)e * s->nq + q) * 3;
      for (int j = 0; j < 3; j++) {
        E[j] = 0;
        for (int a = 0; a < NV; a++)
          E[j] -= phi[s->tet[e][a]] * gN[a][j];
      }
    }
done:
  ds_sparse_destroy(&A);
  ds_free(ctx, fi);
  ds_free(ctx, ed);
  ds_free(ctx, nd);
  ds_free(ctx, ptr);
  ds_free(ctx, b);
  return rc;
}

int ds_solid_setup(ds_solid *s)
{
  ds_ctx *ctx = s->ctx;
  DS_CHECK(ctx, !s->is_setup, DS_ERR_INPUT, "solid: setup called twice");
  int rc = DS_OK;
  const int top = s->nlev - 1;
  /* electrodes: phi = lambda V on the bottom face, 0 on the top face */
  if (s->coupled)
    for (int a = 0; a < s->nsh; a++) {
      DS_CALL(ctx, prescribe(s, s->ndu + a, s->V, "electrode bottom"));
      DS_CALL(ctx, prescribe(s, s->ndu + top * s->nsh + a, 0.0, "electrode top"));
    }
  s->free_of = ds_malloc(ctx, (size_t)s->ndof, sizeof(int));
  DS_CHECK_ALLOC(ctx, s->free_of);
  s->nfree = 0;
  for (int d = 0; d < s->ndof; d++)
    s->free_of[d] = s->fixed[d] ? -1 : s->nfree++;
  DS_CHECK(ctx, s->nfree > 0, DS_ERR_INPUT, "solid: every dof is prescribed");
  s->edof = ds_malloc(ctx, (size_t)s->nelem * s->nde, sizeof(int));
  s->efree = ds_malloc(ctx, (size_t)s->nelem * s->nde, sizeof(int));
  s->re_all = ds_malloc(ctx, (size_t)s->nelem * s->nde, sizeof(double));
  s->rlall = ds_malloc(ctx, (size_t)s->nelem * s->nde, sizeof(double));
  s->Kall = ds_malloc(ctx, (size_t)s->nelem * s->nde, (size_t)s->nde * sizeof(double));
  int *nd = ds_malloc(ctx, (size_t)s->nelem, sizeof(int));
  const int **ptr = ds_malloc(ctx, (size_t)s->nelem, sizeof(int *));
  DS_CHECK_ALLOC_GOTO(ctx, rc, done, s->edof && s->efree && s->re_all && s->rlall && s->Kall && nd && ptr ? nd : NULL);
  s->nthreads = ds_threads_for(s->nelem, s->o.nthreads);
  for (int e = 0; e < s->nelem; e++) {
    int *d = s->edof + (size_t)e * s->nde, *f = s->efree + (size_t)e * s->nde;
    elem_dofs(s, e, d);
    for (int i = 0; i < s->nde; i++)
      f[i] = s->free_of[d[i]];
    nd[e] = s->nde;
    ptr[e] = f;
  }
  DS_CALL_GOTO(ctx, rc, done, ds_sparse_create(ctx, s->nfree, s->nelem, nd, ptr, &s->A));
  /* prescribed material fields (per unit lambda) */
  if (s->efield == DS_EFIELD_UNCOUPLED || s->efield == DS_EFIELD_CONSTANT) {
    s->Eq = ds_calloc(ctx, (size_t)s->nelem * s->nq * 3, sizeof(double));
    DS_CHECK_ALLOC_GOTO(ctx, rc, done, s->Eq);
    if (s->efield == DS_EFIELD_UNCOUPLED)
      DS_CALL_GOTO(ctx, rc, done, undeformed_potential(s));
    else
      for (int e = 0; e < s->nelem; e++)
        for (int q = 0; q < s->nq; q++) {
          double n[3] = {0, 0, 0};
          for (int a = 0; a < NV; a++)
            for (int i = 0; i < 3; i++)
              n[i] += s->N[q][a] * s->nrm[s->tet[e][a] % s->nsh][i];
          const double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
          for (int i = 0; i < 3; i++)
            s->Eq[((size_t)e * s->nq + q) * 3 + i] = n[i] / (l * s->o.t);
        }
  }
  if (s->coupled)
    DS_CALL_GOTO(ctx, rc, done, undeformed_potential(s));
  s->is_setup = 1;
  /* the undeformed state is stress-free with p = p0 (dPsi/dF = (2 Psi_1 + 4 Psi_2) I at F = I) */
  for (int i = 0; i < s->npv; i++)
    s->xs[s->ndu + s->nphi + i] = s->p0;
  ds_solid_set_lambda(s, 0.0);
  memcpy(s->xs0, s->xs, sizeof(double) * (size_t)s->ndof);
  if (s->visco.nbranch > 0) {
    s->nvis = s->nthreads;
    s->vis = ds_calloc(ctx, (size_t)s->nvis, sizeof(ds_visco *));
    DS_CHECK_ALLOC_GOTO(ctx, rc, done, s->vis);
    for (int t = 0; t < s->nvis; t++)
      DS_CALL_GOTO(ctx, rc, done, ds_visco_create(ctx, s->k, s->visco.nbranch, s->visco.branch, s->visco.scheme, 1,
                                                  &s->vis[t]));
    s->nhist = ds_visco_nhist(s->vis[0]);
    s->hist = ds_calloc(ctx, (size_t)s->nelem * s->nq * s->nhist, sizeof(double));
    DS_CHECK_ALLOC_GOTO(ctx, rc, done, s->hist);
    DS_CALL_GOTO(ctx, rc, done, visco_pass(s, 1));
  }
done:
  ds_free(ctx, nd);
  ds_free(ctx, ptr);
  return rc;
}

/* the voltage between the electrodes at the current load factor [V] */
static double field_voltage(const ds_solid *s) { return s->Vhold + s->lambda * s->V; }

void ds_solid_set_lambda(ds_solid *s, double lambda)
{
  /* the free potential follows the electrodes' by the undeformed body's potential (a lifting of the
   * Dirichlet data): the jump of the electrode values alone would put the whole increment across the
   * first element layer */
  if (s->coupled && s->phi0 && s->is_setup) {
    const double dV = (lambda - s->lambda) * s->V;
    for (int i = 0; i < s->nnode; i++)
      if (!s->fixed[s->ndu + i])
        s->xs[s->ndu + i] += dV * s->phi0[i];
  }
  s->lambda = lambda;
  for (int d = 0; d < s->ndof; d++)
    if (s->fixed[d])
      s->xs[d] = s->hold[d] + lambda * s->val[d];
}

/* ---- element -------------------------------------------------------------------------------- */

/* Energy, residual and tangent of element e at state xe (element order) and field voltage fv [V] (the
 * prescribed field is fv times the field per volt).
 * Thread-safe (writes only its outputs). Returns 0 or DS_DOMAIN. */
static int elem_eval(const ds_solid *s, int e, const double *xe, double fv, ds_visco *vis, const ds_visco_step *vs,
                     double *energy, double *re, double *Ke)
{
  const dsk_kernel *k = s->k;
  const int nin = k->nin, nde = s->nde, np = nin - 1;
  const int off_phi = 3 * NV, off_p = 3 * NV + (s->coupled ? NV : 0);
  double in[MAXIN], geo[3] = {0, 0, 0}, out[1 + MAXIN + MAXIN * (MAXIN + 1) / 2];
  double H[MAXIN][MAXIN], HB[MAXIN][MAXDE];
  int idx[MAXDE][3], nidx[MAXDE];
  double cf[MAXDE][3];
  double W = 0;
  if (re)
    memset(re, 0, sizeof(double) * nde);
  if (Ke)
    memset(Ke, 0, sizeof(double) * nde * nde);
  for (int q = 0; q < s->nq; q++) {
    double gN[NV][3];
    const double w = s->qw[q] * elem_grad(s, e, q, gN);
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) {
        double f = i == j ? 1.0 : 0.0;
        for (int a = 0; a < NV; a++)
          f += xe[3 * a + i] * gN[a][j];
        in[3 * i + j] = f;
      }
    if (s->coupled)
      for (int j = 0; j < 3; j++) {
        double g = 0;
        for (int a = 0; a < NV; a++)
          g += xe[off_phi + a] * gN[a][j];
        in[9 + j] = g;
      }
    double p = 0;
    for (int v = 0; v < 4; v++)
      p += xe[off_p + v] * s->L[q][v];
    in[np] = p;
    if (s->Eq)
      for (int j = 0; j < 3; j++)
        geo[j] = fv * s->Eq[((size_t)e * s->nq + q) * 3 + j];
    if (k->fn(s->prm, 1, geo, in, out) != 0)
      return DS_DOMAIN;
    if (vis) {
      /* the viscous branches at this point, condensed into the kernel outputs */
      ds_visco_step pv = *vs;
      pv.hist = vs->hist + ((size_t)e * s->nq + q) * s->nhist;
      const int st = ds_visco_eval(vis, 1, geo, in, &pv, NULL, Ke ? 2 : (re ? 1 : 0), out);
      if (st)
        return st;
    }
    W += w * out[0];
    /* the linear map dof -> kernel inputs */
    int d = 0;
    for (int a = 0; a < NV; a++)
      for (int i = 0; i < 3; i++, d++) {
        nidx[d] = 3;
        for (int j = 0; j < 3; j++) {
          idx[d][j] = 3 * i + j;
          cf[d][j] = gN[a][j];
        }
      }
    if (s->coupled)
      for (int a = 0; a < NV; a++, d++) {
        nidx[d] = 3;
        for (int j = 0; j < 3; j++) {
          idx[d][j] = 9 + j;
          cf[d][j] = gN[a][j];
        }
      }
    for (int v = 0; v < 4; v++, d++) {
      nidx[d] = 1;
      idx[d][0] = np;
      cf[d][0] = s->L[q][v];
    }
    if (re)
      for (int dd = 0; dd < nde; dd++) {
        double r = 0;
        for (int m = 0; m < nidx[dd]; m++)
          r += cf[dd][m] * out[1 + idx[dd][m]];
        re[dd] += w * r;
      }
    if (Ke) {
      for (int i = 0; i < nin; i++)
        for (int j = i; j < nin; j++)
          H[i][j] = H[j][i] = out[1 + nin + dsk_sym_index(nin, i, j)];
      for (int i = 0; i < nin; i++)
        for (int dd = 0; dd < nde; dd++) {
          double h = 0;
          for (int m = 0; m < nidx[dd]; m++)
            h += H[i][idx[dd][m]] * cf[dd][m];
          HB[i][dd] = h;
        }
      for (int d1 = 0; d1 < nde; d1++)   /* upper triangle; mirrored below */
        for (int d2 = d1; d2 < nde; d2++) {
          double kk = 0;
          for (int m = 0; m < nidx[d1]; m++)
            kk += cf[d1][m] * HB[idx[d1][m]][d2];
          Ke[d1 * nde + d2] += w * kk;
        }
    }
  }
  if (Ke)
    for (int d1 = 0; d1 < nde; d1++)
      for (int d2 = 0; d2 < d1; d2++)
        Ke[d1 * nde + d2] = Ke[d2 * nde + d1];
  if (energy)
    *energy = W;
  return 0;
}

int ds_solid_element_state(ds_solid *s, int e, double *xe)
{
  DS_CHECK(s->ctx, s->is_setup && e >= 0 && e < s->nelem, DS_ERR_INPUT, "solid: element %d (setup %d)", e,
           s->is_setup);
  const int *d = s->edof + (size_t)e * s->nde;
  for (int i = 0; i < s->nde; i++)
    xe[i] = s->xs[d[i]];
  return DS_OK;
}

int ds_solid_element(ds_solid *s, int e, const double *xe, double *energy, double *re, double *Ke, int *nde)
{
  DS_CHECK(s->ctx, e >= 0 && e < s->nelem, DS_ERR_INPUT, "solid: element %d out of range", e);
  if (nde)
    *nde = s->nde;
  ds_visco_step vs = {s->vdt, 0, 0, s->hist};
  const int rc = elem_eval(s, e, xe, field_voltage(s), s->vis ? s->vis[0] : NULL, &vs, energy, re, Ke);
  if (rc)
    return DS_ERROR(s->ctx, rc, "solid: element %d left the model's domain (J <= 0 or the law's limit)", e);
  return DS_OK;
}

/* ---- assembly ------------------------------------------------------------------------------ */

/* Element e at the current state into its block Ke (may be NULL) and residual s->re_all[e]; with rle
 * (may be NULL) also its load derivative: the prescribed dofs' part Ke[:, p] (hold + lambda val)' =
 * Ke[:, p] val_p, and for a prescribed field, whose density is quadratic in E (derive/solid.py), the
 * field's part 2 fv V (r(E_1) - r(0)) from two more evaluations at 1 V and at no field. */
static int element_block(ds_solid *s, int e, int t, double *Ke, double *rle)
{
  double xe[MAXDE] = {0};
  const int nde = s->nde, *d = s->edof + (size_t)e * nde;
  for (int i = 0; i < nde; i++)
    xe[i] = s->xs[d[i]];
  ds_visco *vis = s->vis ? s->vis[t] : NULL;
  const ds_visco_step vs = {s->vdt, 0, 0, s->hist};
  int rc = elem_eval(s, e, xe, field_voltage(s), vis, &vs, NULL, s->re_all + (size_t)e * nde, Ke);
  if (rc || !rle)
    return rc;
  for (int i = 0; i < nde; i++) {
    double v = 0;
    for (int j = 0; j < nde; j++)
      if (s->fixed[d[j]])
        v += Ke[i * nde + j] * s->val[d[j]];
    rle[i] = v;
  }
  if (s->Eq && s->V != 0.0) {
    double r1[MAXDE], r0[MAXDE];
    if ((rc = elem_eval(s, e, xe, 1.0, vis, &vs, NULL, r1, NULL)) || (rc = elem_eval(s, e, xe, 0.0, vis, &vs, NULL, r0, NULL)))
      return rc;
    const double f = 2.0 * field_voltage(s) * s->V;
    for (int i = 0; i < nde; i++)
      rle[i] += f * (r1[i] - r0[i]);
  }
  return DS_OK;
}

/* the element loop of ds_solid_assemble (solve/assemble.h) */
typedef struct asm_ctx {
  ds_solid *s;
  double *r, *rl;
  int wantK;
} asm_ctx;

static int asm_eval(void *user, int e, int t)
{
  asm_ctx *a = user;
  ds_solid *s = a->s;
  const size_t nde = (size_t)s->nde;
  return element_block(s, e, t, a->wantK || a->rl ? s->Kall + e * nde * nde : NULL, a->rl ? s->rlall + e * nde : NULL);
}

static int asm_scatter(void *user, int e)
{
  asm_ctx *a = user;
  ds_solid *s = a->s;
  const int nde = s->nde;
  const int *f = s->efree + (size_t)e * nde;
  const double *re = s->re_all + (size_t)e * nde, *rle = s->rlall + (size_t)e * nde;
  for (int j = 0; j < nde; j++)
    if (f[j] >= 0) {
      a->r[f[j]] += re[j];
      if (a->rl)
        a->rl[f[j]] += rle[j];
    }
  return a->wantK ? ds_sparse_add_element(s->A, e, s->Kall + (size_t)e * nde * nde) : DS_OK;
}

int ds_solid_assemble(ds_solid *s, double *r, double *rl, int wantK)
{
  ds_ctx *ctx = s->ctx;
  DS_CHECK(ctx, s->is_setup, DS_ERR_INPUT, "solid: assemble before setup");
  memset(r, 0, sizeof(double) * (size_t)s->nfree);
  if (rl)
    memset(rl, 0, sizeof(double) * (size_t)s->nfree);
  if (wantK)
    ds_sparse_zero(s->A);
  asm_ctx a = {s, r, rl, wantK};
  int fail_elem, fail_thread;
  const int rc = ds_assemble_elements(s->A, s->nelem, s->nthreads, asm_eval, asm_scatter, &a, &fail_elem, &fail_thread);
  if (rc && fail_thread >= 0)
    return DS_ERROR(ctx, DS_DOMAIN, "solid: tetrahedron %d left the model's domain (J <= 0 or the law's limit)",
                    fail_elem);
  return rc;
}

ds_sparse *ds_solid_matrix(ds_solid *s) { return s->A; }

void ds_solid_update(ds_solid *s, const double *dx, double dlam)
{
  for (int d = 0; d < s->ndof; d++)
    if (s->free_of[d] >= 0)
      s->xs[d] += dx[s->free_of[d]];
  s->lambda += dlam;
  for (int d = 0; d < s->ndof; d++)
    if (s->fixed[d])
      s->xs[d] = s->hold[d] + s->lambda * s->val[d];
}

/* every element's viscous history at the current state: init writes the natural state, else the committed state
 * after a step of vdt */
static int visco_pass(ds_solid *s, int init)
{
  const ds_visco_step vs = {s->vdt, init, !init, s->hist};
  for (int e = 0; e < s->nelem; e++) {
    double xe[MAXDE] = {0}, W;
    const int *d = s->edof + (size_t)e * s->nde;
    for (int i = 0; i < s->nde; i++)
      xe[i] = s->xs[d[i]];
    const int rc = elem_eval(s, e, xe, field_voltage(s), s->vis[0], &vs, &W, NULL, NULL);
    if (rc > 0)
      return DS_ERROR(s->ctx, DS_DOMAIN, "solid: tetrahedron %d: the local update of the viscous branches failed", e);
    if (rc)
      return rc;
  }
  return DS_OK;
}

int ds_solid_commit(ds_solid *s)
{
  if (s->hist)
    DS_CALL(s->ctx, visco_pass(s, 0));
  memcpy(s->xs0, s->xs, sizeof(double) * (size_t)s->ndof);
  s->lambda0 = s->lambda;
  return DS_OK;
}

int ds_solid_set_visco(ds_solid *s, const ds_visco_opts *vo)
{
  DS_CHECK(s->ctx, !s->is_setup, DS_ERR_INPUT, "solid: viscous branches after setup");
  DS_CHECK(s->ctx, vo && vo->nbranch >= 0 && vo->nbranch <= DS_VISCO_MAXBRANCH, DS_ERR_INPUT,
           "solid: viscous branches");
  s->visco = *vo;
  return DS_OK;
}

int ds_solid_set_time_step(ds_solid *s, double dt)
{
  DS_CHECK(s->ctx, isfinite(dt) && dt >= 0, DS_ERR_INPUT, "time step %g: must be >= 0", dt);
  s->vdt = dt;
  return DS_OK;
}

size_t ds_solid_nhist(const ds_solid *s) { return s->hist ? (size_t)s->nelem * s->nq * s->nhist : 0; }
const double *ds_solid_hist(const ds_solid *s) { return s->hist; }

int ds_solid_set_hist(ds_solid *s, const double *h, size_t n)
{
  DS_CHECK(s->ctx, n == ds_solid_nhist(s), DS_ERR_INPUT, "solid: viscous history of %zu values, the body has %zu", n,
           ds_solid_nhist(s));
  for (size_t i = 0; i < n; i++)
    DS_CHECK(s->ctx, isfinite(h[i]), DS_ERR_INPUT, "solid: viscous history value %zu is not finite", i);
  if (n)
    memcpy(s->hist, h, sizeof(double) * n);
  return DS_OK;
}

void ds_solid_restore(ds_solid *s)
{
  memcpy(s->xs, s->xs0, sizeof(double) * (size_t)s->ndof);
  s->lambda = s->lambda0;
}

int ds_solid_set_state(ds_solid *s, const double *x, double lambda)
{
  DS_CHECK(s->ctx, isfinite(lambda), DS_ERR_INPUT, "state: load factor is not finite");
  for (int d = 0; d < s->ndof; d++)
    DS_CHECK(s->ctx, isfinite(x[d]), DS_ERR_INPUT, "state: dof %d is not finite", d);
  memcpy(s->xs, x, sizeof(double) * (size_t)s->ndof);
  s->lambda = lambda;
  memcpy(s->xs0, s->xs, sizeof(double) * (size_t)s->ndof);
  s->lambda0 = s->lambda;
  return DS_OK;
}

void ds_solid_hold_loads(ds_solid *s)
{
  for (int d = 0; d < s->ndof; d++)
    if (s->fixed[d]) {
      s->hold[d] += s->lambda * s->val[d];
      s->val[d] = 0.0;
    }
  s->Vhold += s->lambda * s->V;
  s->V = 0.0;
  s->lambda = s->lambda0 = 0.0;
}

void ds_solid_free_kinds(const ds_solid *s, int *kind, double *scale)
{
  const double Vs = fabs(s->Vhold) + fabs(s->V) > 0 ? fabs(s->Vhold) + fabs(s->V) : 1.0;
  for (int d = 0; d < s->ndof; d++) {
    const int f = s->free_of[d];
    if (f < 0)
      continue;
    kind[f] = d < s->ndu ? DS_DOF_LENGTH : DS_DOF_OTHER;
    /* the potential per body size and voltage, the pressure per body size and shear modulus */
    scale[f] = d < s->ndu ? 1.0 : d < s->ndu + s->nphi ? s->xscale / Vs : s->xscale / s->mu0;
  }
}

double ds_solid_xmax(const ds_solid *s)
{
  double m = 0;
  for (int d = 0; d < s->ndu; d++)
    m = fmax(m, fabs(s->xs[d]));
  return m;
}

int ds_solid_stable_negatives(const ds_solid *s)
{
  int n = 0;
  for (int d = s->ndu; d < s->ndof; d++)
    n += s->free_of[d] >= 0;
  return n;
}

/* ---- fields and monitors ------------------------------------------------------------------ */

void ds_solid_nodal_fields(const ds_solid *s, double *u, double *p, double *phi)
{
  if (u)
    memcpy(u, s->xs, sizeof(double) * (size_t)s->ndu);
  if (phi)
    for (int i = 0; i < s->nnode; i++)
      phi[i] = s->coupled ? s->xs[s->ndu + i] : 0.0;
  if (p)
    for (int e = 0; e < s->nelem; e++) {
      const int *tn = s->tet[e];
      double pv[4];
      for (int v = 0; v < 4; v++)
        pv[v] = s->xs[s->ndu + s->nphi + s->node_pv[tn[v]]];
      for (int v = 0; v < 4; v++)
        p[tn[v]] = pv[v];
      for (int kk = 0; kk < 6; kk++)
        p[tn[4 + kk]] = 0.5 * (pv[TET_EDGE[kk][0]] + pv[TET_EDGE[kk][1]]);
    }
}

const double *ds_solid_midsurface_u(const ds_solid *s) { return s->xs + 3 * (size_t)s->nl * s->nsh; }
const ds_mesh *ds_solid_shell_mesh(const ds_solid *s) { return s->sh; }

double ds_solid_normal_stretch(const ds_solid *s, int a)
{
  const int b = a, t = (s->nlev - 1) * s->nsh + a;
  double d = 0;
  for (int i = 0; i < 3; i++) {
    const double di = s->x[t][i] + s->xs[3 * t + i] - s->x[b][i] - s->xs[3 * b + i];
    d += di * di;
  }
  return sqrt(d) / s->o.t;
}

double ds_solid_volume(const ds_solid *s)
{
  double vol = 0;
  for (int e = 0; e < s->nelem; e++)
    for (int q = 0; q < s->nq; q++) {
      double gN[NV][3];
      vol += s->qw[q] * elem_grad(s, e, q, gN);
    }
  return vol;
}
