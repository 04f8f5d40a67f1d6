/* runtime/core/threads.c: the number of threads of an element loop (see threads.h). */
#include "core/threads.h"
#ifdef _OPENMP
#include <omp.h>
#endif

int ds_threads_for(int nelem, int requested)
{
  int nt = 1;
#ifdef _OPENMP
  nt = omp_get_max_threads();
#endif
  if (nt > 1 + nelem / 64)
    nt = 1 + nelem / 64;
  if (requested > 0)
    nt = requested;
  if (nt > DS_MAX_THREADS)
    nt = DS_MAX_THREADS;
  return nt;
}
