/* runtime/kernels/kernels.c: lookup of generated kernels in the registry (generated/registry.h). */
#include "kernels/kernels.h"
#include "registry.h"
#include <string.h>

const dsk_kernel *ds_kernels_all(int *n)
{
  *n = dsk_registry_count;
  return dsk_registry;
}

const dsk_kernel *ds_kernel_find(const char *name)
{
  for (int i = 0; i < dsk_registry_count; i++)
    if (strcmp(dsk_registry[i].name, name) == 0)
      return &dsk_registry[i];
  return NULL;
}

int ds_kernel_prm_index(const dsk_kernel *k, const char *pname)
{
  for (int i = 0; i < k->nprm; i++)
    if (strcmp(k->prm_names[i], pname) == 0)
      return i;
  return -1;
}

int ds_law_eval(const dsk_kernel *k, const double *prm, double I1, double I2, double out[6])
{
  const double in[2] = {I1, I2};
  return k->fn(prm, 1, NULL, in, out);
}

int ds_law_eval_stretches(const dsk_kernel *k, const double *prm, double l1, double l2, double l3, double out[10])
{
  const double in[3] = {l1, l2, l3};
  return k->fn(prm, 1, NULL, in, out);
}
