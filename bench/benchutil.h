/* bench/benchutil.h: clocks and medians shared by the benchmark programs (header only). */
#pragma once
#include <stdlib.h>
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
