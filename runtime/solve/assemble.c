/* runtime/solve/assemble.c: the element loop of an assembly, parallel evaluation then ordered scatter
 * (see assemble.h). */
#include "solve/assemble.h"
#ifdef _OPENMP
#include <omp.h>
#endif

int ds_assemble_elements(ds_sparse *S, int nelem, int nthreads, ds_element_eval_fn eval, ds_element_scatter_fn scatter,
                         void *user, int *fail_elem, int *fail_thread)
{
  int nc;
  const int *cptr, *celem;
  *fail_elem = -1;
  *fail_thread = 0;
  int rc = ds_sparse_color_elements(S, &nc, &cptr, &celem);
  if (rc)
    return rc;
  int fail = DS_OK, fe = -1, ft = 0;
#pragma omp parallel for schedule(dynamic, 4) num_threads(nthreads)
  for (int e = 0; e < nelem; e++) {
    int t = 0;
#ifdef _OPENMP
    t = omp_get_thread_num();
#endif
    int bad;
#pragma omp atomic read
    bad = fail;
    if (bad)
      continue;
    const int erc = eval(user, e, t);
    if (erc) {
#pragma omp critical(ds_assemble_fail)
      if (fail == DS_OK || e < fe) {
        fail = erc;
        fe = e;
        ft = t;
      }
    }
  }
  if (fail) {
    *fail_elem = fe;
    *fail_thread = ft;
    return fail;
  }
  for (int c = 0; c < nc; c++)
    for (int i = cptr[c]; i < cptr[c + 1]; i++) {
      const int e = celem[i];
      const int src = scatter(user, e);
      if (src) {
        *fail_elem = e;
        *fail_thread = -1;
        return src;
      }
    }
  return DS_OK;
}
