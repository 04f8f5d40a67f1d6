/* runtime/core/keys.h: table-driven key reading: the declared key (ds_keyspec, core/params.h) gives the
 * default, the range and the choices, so a reader never writes them again.
 *
 * A reader names a key and the table that declares it; the getter finds the declaration (exactly, or
 * by the family pattern "bc.*.type" for "bc.left.type"), reads the value with the typed getters of
 * core/params.h and returns the default of the declaration when the key is absent. A key whose
 * default depends on other keys is declared with def = NULL and def_doc (the rule in words) and read
 * with the _or getters, which take the computed default; a key with neither is required. Reading an
 * undeclared key, or a literal default through an _or getter, is DS_ERR_INTERNAL: declarations and
 * readers cannot drift apart. ds_keytable_check validates a table itself (every range parses, every
 * literal default is a valid value in range, choices exist), run by the tests on every table.
 */
#pragma once
#include "core/ctx.h"
#include "core/params.h"
#include "core/registry.h"

/* The declaration of name in table[n] (exact name first, then a family pattern), NULL if none. */
const ds_keyspec *ds_keyspec_find(const ds_keyspec *table, int n, const char *name);

/* Parse a range text of a declaration ("> 0", ">= 1", "< 2", "<= 0.5", "[0, 1)", "(0, inf)"; NULL or ""
 * is any finite number) into bounds and DS_PARAM_LO_OPEN / DS_PARAM_HI_OPEN flags. Returns 0, or -1
 * for a malformed text. */
int ds_range_parse(const char *range, double *lo, double *hi, int *flags);

/* Typed reads of key name declared in table[n] (see the head comment). Return DS_OK, DS_ERR_INPUT (bad
 * or missing value, naming its origin), DS_ERR_INTERNAL (undeclared key, default misuse). */
int ds_key_double(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, double *out);
int ds_key_double_or(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, double def,
                     double *out);
int ds_key_int(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, int *out);
int ds_key_int_or(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, int def,
                  int *out);
int ds_key_bool(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, int *out);
int ds_key_bool_or(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, int def,
                   int *out);
/* *out borrowed from the store (or the declaration's default). */
int ds_key_string(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name,
                  const char **out);
/* The row of the declaration's registry named by the value: *row (the head of the row; ds_choice_value
 * for fixed lists). The error lists the valid names and the closest one. */
int ds_key_choice(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name,
                  const ds_named **row);
int ds_key_choice_or(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name,
                     const char *def, const ds_named **row);
/* A list of numbers, each in the declared range, nmin..nmax of them: vals[nmax] (nmax of the
 * declaration, at most cap), count in *cnt. Absent: *cnt = 0 (or the error of a required key). */
int ds_key_list(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n, const char *name, double *vals,
                int cap, int *cnt);

/* Validate the declarations table[n]: names, types, ranges, literal defaults (parse, in range, one of the
 * choices), list counts. Returns DS_OK or DS_ERR_INTERNAL naming the declaration. */
int ds_keytable_check(ds_ctx *ctx, const ds_keyspec *table, int n);
