/* runtime/kernels/laws.h: the material laws of the registry (generated/registry.c): lookup, and the one parser of their constants.
 *
 * Every law of derive/laws.py is a dsk_law with its constants' metadata (unit, help, bounds,
 * default, optional group, representative value) and an admissibility check generated from the
 * law itself (initial shear modulus mu0 > 0 and the law's own conditions). `deshell run` (scene
 * files) and `deshell reference` read the constants through ds_law_read, so both accept
 * material.<constant> for every law of the registry, apply the same bounds and report errors with
 * file, line and key. Nothing here names a particular law.
 */
#pragma once
#include "core/ctx.h"
#include "core/params.h"
#include "kernels/kernel_abi.h"

#define DS_LAW_MAX_PRM 16      /* constants of one law, at most */

/* All laws: borrowed pointer to the generated const table, *n receives its length. */
const dsk_law *ds_laws_all(int *n);

/* The law named `name`, or NULL. */
const dsk_law *ds_law_find(const char *name);

/* The law's own kernel "law_<name>" (kind DSK_KIND_LAW), or NULL if it was not generated. */
const dsk_kernel *ds_law_kernel(const dsk_law *law);

/* Index of constant `name` in law->prm, or -1. */
int ds_law_prm_index(const dsk_law *law, const char *name);

/* Flags of ds_law_read. */
enum ds_law_flag {
  DS_LAW_SAMPLE_DEFAULTS = 1   /* an absent constant takes its representative value (dsk_constant.sample) */
};

/* Read the constants of `law` from p: material.<name> in law->prm order into prm[law->nprm].
 * A constant is required unless it has a default (or flags has DS_LAW_SAMPLE_DEFAULTS); the
 * constants of an optional group are given together or not at all; each value must be finite
 * and within its bounds; then the law's admissibility conditions must hold (ds_law_check).
 * Errors are DS_ERR_INPUT with the key's origin, e.g.
 *     case.ini:14: [material] N = 1: must be > 1
 *     case.ini:12: [material] mu2 = 300: given without material.alpha2 (optional pair: both or neither)
 * [out] *mu0 (may be NULL): the initial shear modulus [Pa]. Returns DS_OK or DS_ERR_INPUT. */
int ds_law_read(ds_ctx *ctx, const ds_params *p, const dsk_law *law, int flags, double *prm, double *mu0);

/* Validate constants prm[law->nprm] that do not come from case keys: finite, within bounds,
 * admissible. With p non-NULL a violated admissibility condition is reported at the origin of
 * material.<constant> in p. [out] *mu0 (may be NULL). Returns DS_OK or DS_ERR_INPUT. */
int ds_law_check(ds_ctx *ctx, const dsk_law *law, const double *prm, const ds_params *p, double *mu0);

/* Keys material.<key> set in p that are neither constants of `law` (NULL: no law constants,
 * e.g. a law outside the registry) nor listed in also[] (a NULL-terminated list of key names
 * without the section, e.g. {"law", "eps", NULL}; a name ending in '*' matches as a prefix).
 * warn_only = 0: the first one is an error "not a constant of the law '<lawname>'", except keys of a
 * case file when material.law itself comes from --set (the file's constants of its own law: a
 * warning, so a scene runs with another law from the command line);
 * warn_only = 1: each is logged as a warning and ignored. Returns DS_OK or DS_ERR_INPUT. */
int ds_law_check_foreign(ds_ctx *ctx, const ds_params *p, const char *lawname, const dsk_law *law,
                         const char *const *also, int warn_only);

/* ds_params_check_known over table[n] plus material.<constant> of every law of the registry.
 * Returns DS_OK or DS_ERR_INPUT (the unknown key with the closest valid one). */
int ds_law_check_known(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n);

/* One line describing constant i of law for help texts: "[Pa] shear modulus; > 0; required (e.g.
 * 100000)", written into buf[n] (truncated if needed). */
void ds_law_describe_constant(const dsk_law *law, int i, char *buf, size_t n);
