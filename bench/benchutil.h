/* bench/benchutil.h: clocks, medians and kernel input values shared by the benchmark programs (header only). */
#pragma once
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* wall clock [s] */
static inline double bench_wall(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* CPU time of the calling thread [s]: time another process holds the core does not count */
static inline double bench_cpu_thread(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* CPU time of all threads of the process [s] (work per CPU second = per core) */
static inline double bench_cpu_process(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static inline int bench_cmp_double(const void *a, const void *b)
{
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* median of v[n]; sorts v in place (v[0] is the minimum afterwards) */
static inline double bench_median(double *v, int n)
{
  qsort(v, (size_t)n, sizeof v[0], bench_cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* admissible pointwise inputs of the generated kernels by input name (a slightly sheared frame,
 * unit weights, a moderate stretch and field) and geometric data by name (a pre-stretch 3 x 0.6) */
static inline double bench_in_value(const char *n)
{
  /* geometric kernels: a slightly sheared deformed frame, unit weights */
  if (!strcmp(n, "x1_0") || !strcmp(n, "x2_1")) return 1.05;
  if (!strcmp(n, "x1_1") || !strcmp(n, "x2_0")) return 0.02;
  if (!strncmp(n, "x1", 2) && n[2] != '_') return 0.3;
  if (!strncmp(n, "x2", 2) && n[2] != '_') return -0.2;
  if (n[0] == 'c' && n[1] >= '1' && n[1] <= '2') return 1.0;
  if (!strcmp(n, "snn")) return 1.0;
  if (!strcmp(n, "alpha")) return 0.01;
  if (!strcmp(n, "E11") || !strcmp(n, "E22")) return 0.1;
  if (!strcmp(n, "E12")) return 0.02;
  if (n[0] == 'K') return 5.0;
  if (!strcmp(n, "zeta")) return 2e-4;
  if (!strcmp(n, "lam")) return 0.9;
  if (!strcmp(n, "p")) return 5e4;
  if (!strcmp(n, "E3")) return 2e7;
  if (!strcmp(n, "I1")) return 3.5;
  if (!strcmp(n, "I2")) return 3.6;
  /* 3D solid kernels: a stretched, slightly sheared deformation gradient with det F = 1 */
  if (!strcmp(n, "F11")) return 1.1;
  if (!strcmp(n, "F22")) return 1.0;
  if (!strcmp(n, "F33")) return 1.0 / 1.1;
  if (!strcmp(n, "F12")) return 0.05;
  return 0.0;
}

static inline double bench_geo_value(const char *n)
{
  if (!strcmp(n, "nb_2") || !strcmp(n, "et1") || !strcmp(n, "o")) return 1.0;
  if (!strcmp(n, "nb_1")) return 0.1;
  if (!strcmp(n, "m2")) return -1.0;
  if (!strcmp(n, "theta0")) return 1.5707963267948966;
  if (!strcmp(n, "a11") || !strcmp(n, "a22") || !strcmp(n, "Gi11") || !strcmp(n, "Gi22")) return 1.0;
  if (!strcmp(n, "b11")) return -50.0;
  if (!strcmp(n, "Q11")) return 9.0;
  if (!strcmp(n, "Q22")) return 0.36;
  if (!strcmp(n, "dfp")) return 1.8;
  if (!strcmp(n, "xi")) return 2e-4;
  return 0.0;
}
