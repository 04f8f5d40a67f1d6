/* runtime/core/threads.h: the number of threads of an element loop. */
#pragma once

#define DS_MAX_THREADS 64

/* Threads for a loop over nelem elements: requested (> 0) as asked, else the OpenMP default
 * (OMP_NUM_THREADS or all cores) but at most 1 + one per 64 elements (below that, waiting for a
 * thread costs more than the work it shares, and on a busy machine a spinning thread stalls the
 * loop); never more than DS_MAX_THREADS. */
int ds_threads_for(int nelem, int requested);
