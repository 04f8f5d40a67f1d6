/* tests/testcase.h: run a scene file through the library (as `deshell run` does) and read its history. */
#pragma once
#include "app/case.h"
#include "io/output.h"
#include "app/reference.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <limits.h>
#include <math.h>
#include "testutil.h"

#define TC_MAXCOL 64

/* A run's history.csv: column names and the values, row-major. */
typedef struct {
  int ncol, nrow;
  char name[TC_MAXCOL][64];
  double *v; /* [nrow][ncol] */
} tc_hist;

static inline int tc_col(const tc_hist *h, const char *name)
{
  for (int i = 0; i < h->ncol; i++)
    if (!strcmp(h->name[i], name))
      return i;
  return -1;
}

/* Value of column `name` in row `row`. A missing column or a row outside the history is a test
 * failure (and NaN is returned, which fails every later comparison). */
static inline double tc_get_(const char *file, int line, const tc_hist *h, int row, const char *name)
{
  const int c = tc_col(h, name);
  if (c < 0 || row < 0 || row >= h->nrow || !h->v) {
    t_failures++;
    if (c < 0)
      fprintf(stderr, "FAIL %s:%d: the history has no column '%s'\n", file, line, name);
    else
      fprintf(stderr, "FAIL %s:%d: row %d of a history of %d rows (column '%s')\n", file, line, row, h->nrow, name);
    return NAN;
  }
  return h->v[(size_t)row * h->ncol + c];
}
#define tc_get(h, row, name) tc_get_(__FILE__, __LINE__, (h), (row), (name))
/* the same in the last row */
#define tc_last(h, name) tc_get_(__FILE__, __LINE__, (h), (h)->nrow - 1, (name))

/* An integer column (step, newton_its, neg_eig, critical, stage): a missing column, a value that is
 * not finite or not an integer is a failure and gives INT_MIN (never a plausible count or flag). */
static inline int tc_geti_(const char *file, int line, const tc_hist *h, int row, const char *name)
{
  const double v = tc_get_(file, line, h, row, name);
  if (!isfinite(v) || v != floor(v) || fabs(v) > 1e9) {
    if (!isnan(v) || tc_col(h, name) >= 0) {
      t_failures++;
      fprintf(stderr, "FAIL %s:%d: column '%s' row %d is %g, not an integer\n", file, line, name, row, v);
    }
    return INT_MIN;
  }
  return (int)v;
}
#define tc_geti(h, row, name) tc_geti_(__FILE__, __LINE__, (h), (row), (name))

static inline void tc_free(tc_hist *h)
{
  free(h->v);
  h->v = NULL;
  h->nrow = h->ncol = 0;
}

/* Read history.csv into h (h->v is NULL on failure). Fails (-1) on a missing or empty file, more than
 * TC_MAXCOL columns, a row with more or fewer fields than the header, or a field that is not a number
 * (the history writes "nan" for an undefined monitor, which strtod reads as NaN). */
static inline int tc_read(const char *path, tc_hist *h)
{
  h->ncol = h->nrow = 0;
  h->v = NULL;
  FILE *f = fopen(path, "r");
  if (!f)
    return -1;
  char line[16384];
  if (!fgets(line, sizeof line, f)) {
    fclose(f);
    return -1;
  }
  for (char *tok = strtok(line, ",\r\n"); tok; tok = strtok(NULL, ",\r\n")) {
    if (h->ncol == TC_MAXCOL) {
      fprintf(stderr, "%s: more than %d columns\n", path, TC_MAXCOL);
      fclose(f);
      return -1;
    }
    snprintf(h->name[h->ncol++], 64, "%s", tok);
  }
  size_t cap = 0;
  int bad = 0;
  while (!bad && fgets(line, sizeof line, f)) {
    if ((size_t)h->nrow == cap) {
      cap = cap ? 2 * cap : 256;
      double *nv = realloc(h->v, sizeof(double) * cap * (size_t)h->ncol);
      if (!nv) {
        bad = 1;
        break;
      }
      h->v = nv;
    }
    char *p = line;
    for (int c = 0; c < h->ncol && !bad; c++) {
      char *end;
      h->v[(size_t)h->nrow * h->ncol + c] = strtod(p, &end);
      if (end == p)
        bad = 1;
      p = end;
      if (c < h->ncol - 1) {
        if (*p != ',')
          bad = 1;
        p++;
      }
    }
    if (!bad && *p != '\n' && *p != '\r' && *p != 0)
      bad = 1; /* more fields than the header */
    if (bad)
      fprintf(stderr, "%s: row %d does not have %d numbers\n", path, h->nrow + 1, h->ncol);
    h->nrow++;
  }
  fclose(f);
  if (bad) {
    tc_free(h);
    return -1;
  }
  return 0;
}

/* Remove a run's output folder (history.csv, solution.h5, solution.xdmf and the folder). */
static inline void tc_rmdir(const char *dir) { ds_output_remove(dir); }

/* Run `path` with assignments sets[nset] into outdir; returns the run status and fills h (h->v is NULL
 * unless the history was read). A run that reports success but leaves no readable history, or one
 * without a single row, returns -3 / -4. */
static inline int tc_run(const char *path, int nset, const char *const *sets, const char *outdir, tc_hist *h,
                         char *msg, size_t msgsize)
{
  if (h) {
    h->v = NULL;
    h->nrow = h->ncol = 0;
  }
  if (msg && msgsize)
    msg[0] = 0;
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return -2;
  ds_ctx_set_verbosity(ctx, DS_LOG_QUIET);
  ds_case *c = NULL;
  int rc = ds_case_load(ctx, path, nset, sets, &c);
  if (!rc)
    rc = ds_case_run(ctx, c, outdir, 0);
  if (msg)
    snprintf(msg, msgsize, "%s", ds_ctx_message(ctx));
  ds_case_destroy(&c);
  ds_ctx_destroy(&ctx);
  char hp[4096];
  snprintf(hp, sizeof hp, "%s/history.csv", outdir);
  if (h && rc == 0) {
    if (tc_read(hp, h) != 0)
      rc = -3;
    else if (h->nrow == 0)
      rc = -4;
    if (rc && msg)
      snprintf(msg, msgsize, "%.200s: %s", hp, rc == -3 ? "history missing or malformed" : "history without rows");
  }
  return rc;
}

/* The exact 3D sector of the arc scenes (cases/arc*.ini: R = 0.02, a = 0.01, neo-Hooke mu = 1e5,
 * eps = 4e-11) at thickness t and voltage V with field variant efield (DS_REF_*): the displacements
 * of the material midsurface, which is what the shell's midsurface is. Returns 0 or the error. */
static inline int tc_arc_sector(int efield, double t, double V, double *ux, double *uy)
{
  ds_ctx *ctx;
  if (ds_ctx_create(&ctx))
    return -1;
  ds_sector_in in;
  memset(&in, 0, sizeof in);
  double prm[1] = {1e5};
  int rc = ds_reference_material_init(ctx, &in.mat, "neohooke", prm, 4e-11);
  in.R = 0.02;
  in.t = t;
  in.a_half = 0.01;
  in.V = V;
  in.efield = efield;
  ds_sector_out o;
  if (!rc)
    rc = ds_reference_sector(ctx, &in, &o);
  *ux = rc ? NAN : o.ux_edge_material;
  *uy = rc ? NAN : o.uy_apex_material;
  ds_ctx_destroy(&ctx);
  return rc;
}
