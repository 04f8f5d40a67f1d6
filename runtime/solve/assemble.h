/* runtime/solve/assemble.h: the element loop of an assembly: every element evaluated in parallel into
 * its own block, then scattered into the global system in a fixed order (colour by colour, element
 * order within a colour: ds_sparse_color_elements), so that every entry receives its contributions
 * in the same order whatever the number of threads and the result is bitwise independent of it. One
 * fork/join per assembly: on a machine whose cores are shared with other jobs, a fork/join per colour
 * stalls every colour on a descheduled thread.
 */
#pragma once
#include "solve/sparse.h"

/* eval(user, e, thread) computes element e into storage of its own (thread in 0..nthreads-1 picks the
 * workspace) and returns 0 or a status; scatter(user, e) adds element e to the global system and returns
 * 0 or a status. After a failed eval no scatter runs; the failure reported is that of the lowest element
 * index among the failed ones (*fail_elem, *fail_thread), whatever the schedule. Returns DS_OK, the
 * failing eval's status, or the first scatter failure's (*fail_elem = its element, *fail_thread = -1). */
typedef int (*ds_element_eval_fn)(void *user, int e, int thread);
typedef int (*ds_element_scatter_fn)(void *user, int e);
int ds_assemble_elements(ds_sparse *S, int nelem, int nthreads, ds_element_eval_fn eval, ds_element_scatter_fn scatter,
                         void *user, int *fail_elem, int *fail_thread);
