/* runtime/kernels/kernels.h: lookup of generated kernels in the registry (generated/registry.h) by name or by variant. */
#pragma once
#include "kernels/kernel_abi.h"

/* All registered kernels: borrowed pointer to the generated const table, *n receives its length. */
const dsk_kernel *ds_kernels_all(int *n);

/* The kernel named `name`, or NULL if no such kernel was generated. */
const dsk_kernel *ds_kernel_find(const char *name);

/* Index of parameter `pname` in k->prm_names, or -1. */
int ds_kernel_prm_index(const dsk_kernel *k, const char *pname);

/* Evaluate the kernel of an invariant law (kind DSK_KIND_LAW, in = (I1, I2)) at one point.
 * [in]  k, prm[k->nprm], I1, I2   [out] out[6] = (Psi, Psi_1, Psi_2, Psi_11, Psi_12, Psi_22)
 * Returns 0, or > 0 if (I1, I2) is outside the law's domain (e.g. Gent lock-up). */
int ds_law_eval(const dsk_kernel *k, const double *prm, double I1, double I2, double out[6]);

/* Evaluate the kernel of a law in principal stretches (kind DSK_KIND_LAW, in = (l1, l2, l3)).
 * [out] out[10] = (Psi, W_1, W_2, W_3, W_11, W_12, W_13, W_22, W_23, W_33), W_i = dPsi/dl_i.
 * Returns 0, or > 0 if a stretch is not positive. */
int ds_law_eval_stretches(const dsk_kernel *k, const double *prm, double l1, double l2, double l3, double out[10]);
