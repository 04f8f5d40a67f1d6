/* runtime/core/params.h: case keys (section.key = value) from INI files and --set, with typed, validated getters.
 *
 * A ds_params is a list of (section, key, value string, origin) entries. Origins are "file:line"
 * for INI files and the argument text for --set. Keys are always addressed as "section.key";
 * the section is everything before the LAST dot, so "bc.left.type" is key "type" of section
 * "bc.left". Precedence when a key appears more than once: any --set beats any file value;
 * among --set entries, and among entries of different files, the last one wins. Inside a single
 * file a repeated key is an error.
 *
 * INI syntax accepted by ds_params_read_ini:
 *   [section]            section names: letters, digits, '_', '-', '.' (no empty components)
 *   key = value          key names: letters, digits, '_', '-'; the value is trimmed, may be empty
 *   ; comment, # comment full-line; inline when the ';' or '#' starts the value or follows a
 *                        space/tab (so "a#b" is kept as a value)
 *   blank lines, CRLF line ends, a UTF-8 byte-order mark; lines of at most 4096 bytes; the text
 *   must be UTF-8 without control characters other than tab.
 * Every syntax error is DS_ERR_INPUT with a message "path:line: ...".
 *
 * Getters report errors as "<origin>: <problem>", for instance
 *   cases/arc.ini:14: [material] mu = -1: must be > 0
 *   --set material.mu=abc: not a number
 * and return DS_ERR_INPUT. String results are borrowed from the store and stay valid until the
 * store is next modified or destroyed.
 */
#pragma once
#include "core/ctx.h"

typedef struct ds_params ds_params;

/* Most entries a store takes (a scene with more is refused with DS_ERR_INPUT naming this limit). */
#define DS_PARAMS_MAX_ENTRIES 500000

/* Flags of the typed getters (the `flags` argument; passing 1/0 means "has default"/"required"). */
enum ds_params_flag {
  DS_PARAM_DEFAULT = 1,  /* the key may be absent: *out = def */
  DS_PARAM_LO_OPEN = 2,  /* lower bound exclusive: value > lo (default: value >= lo) */
  DS_PARAM_HI_OPEN = 4   /* upper bound exclusive: value < hi */
};

/* Key types of a declared key table (ds_keyspec.type). */
enum ds_key_type {
  DS_KEY_DOUBLE = 0,
  DS_KEY_INT = 1,
  DS_KEY_STRING = 2,
  DS_KEY_CHOICE = 3,
  DS_KEY_DOUBLE_LIST = 4,
  DS_KEY_BOOL = 5
};

/* One declared key. name is "section.key"; the section may end in ".*" for a family of sections
 * ("bc.*.type" accepts bc.left.type, bc.top.type, ...) and the key may be "*" (any key). The first three
 * fields are all a key needs to be known (ds_params_check_known); the others make the declaration the
 * one source of the key's unit, default, range and choices, read by the table-driven getters
 * (core/keys.h) and the generated scene reference (`deshell help run`). */
struct ds_registry;
typedef struct ds_keyspec {
  const char *name;   /* "section.key" */
  int type;           /* enum ds_key_type */
  const char *help;   /* one line: what the key sets (its unit, default and range are the fields below) */
  const char *unit;   /* SI unit of a number or list item ("m", "Pa", "V", "N/m"); NULL: dimensionless or text */
  const char *def;    /* the default as it would be written in a scene ("1e-3", "on", "rectangle"); NULL: none */
  const char *def_doc; /* with def NULL: a default that depends on other keys, in words ("K + 3"), which the
                          parser computes; NULL: required, or optional without a default (help says which) */
  const char *range;  /* numbers and list items: "> 0", ">= 1", "< 0.5", "[0, 1)", "(-1, 0.5]"; NULL: any
                         finite number */
  const struct ds_registry *choices; /* DS_KEY_CHOICE: the valid names (core/registry.h); NULL: listed by
                                        the reader (help says where); DS_KEY_STRING: a list of them, comma-separated */
  int nmin, nmax;     /* DS_KEY_DOUBLE_LIST: number of items, nmin..nmax (0, 0: any) */
} ds_keyspec;

/* Create an empty store. [out] *p owned by the caller (ds_params_destroy). The store keeps ctx
 * (borrowed) for its allocations; ctx must outlive it. Returns DS_OK or DS_ERR_MEMORY. */
int ds_params_create(ds_ctx *ctx, ds_params **p);

/* Destroy a store; accepts NULL or a pointer to NULL, leaves *p = NULL. */
void ds_params_destroy(ds_params **p);

/* Read an INI file and add its entries (origin "path:line"). On error nothing from this file is
 * kept. Returns DS_OK, DS_ERR_INPUT (missing/unreadable-as-text file, syntax error, duplicate key),
 * DS_ERR_IO (read failure), DS_ERR_MEMORY. */
int ds_params_read_ini(ds_ctx *ctx, ds_params *p, const char *path);

/* Add a command-line assignment "section.key=value" (whitespace around name and value is
 * trimmed). Overrides any file value. Returns DS_OK, DS_ERR_INPUT, DS_ERR_MEMORY. */
int ds_params_set(ds_ctx *ctx, ds_params *p, const char *assignment);

/* 1 if "section.key" has a value, else 0. */
int ds_params_has(const ds_params *p, const char *name);

/* Typed getters. [in] name "section.key"; def is used when the key is absent and
 * flags & DS_PARAM_DEFAULT (otherwise an absent key is an error "required key not set").
 * Values are validated: finite numbers, no trailing characters, range [lo, hi] (bounds
 * exclusive with DS_PARAM_LO_OPEN / DS_PARAM_HI_OPEN; pass -INFINITY / INFINITY for none).
 * Return DS_OK or DS_ERR_INPUT (DS_ERR_INTERNAL if name has no dot). */
int ds_params_get_double(ds_ctx *ctx, const ds_params *p, const char *name, double def, double lo, double hi,
                         int flags, double *out);
/* Integers: decimal, range [lo, hi] inclusive (the OPEN flags are honoured too). */
int ds_params_get_int(ds_ctx *ctx, const ds_params *p, const char *name, int def, int lo, int hi, int flags,
                      int *out);
/* Booleans: true/false, yes/no, on/off, 1/0 (case-insensitive); *out = 1 or 0. */
int ds_params_get_bool(ds_ctx *ctx, const ds_params *p, const char *name, int def, int flags, int *out);
/* Strings: *out borrowed (the stored value, or def). */
int ds_params_get_string(ds_ctx *ctx, const ds_params *p, const char *name, const char *def, int flags,
                         const char **out);
/* One of a NULL-terminated list of choices; *index receives its position. def (used when absent
 * with DS_PARAM_DEFAULT) must be one of the choices. The error lists the choices and the closest. */
int ds_params_get_choice(ds_ctx *ctx, const ds_params *p, const char *name, const char *def, int flags,
                         const char *const *choices, int *index);
/* Comma-separated doubles, each validated against [lo, hi]; at most nmax values into vals[nmax],
 * count in *n. An absent key with DS_PARAM_DEFAULT, or an empty value, gives *n = 0. */
int ds_params_get_double_list(ds_ctx *ctx, const ds_params *p, const char *name, double lo, double hi, int flags,
                              int nmax, double *vals, int *n);

/* 1 if the key name "section.key" matches the declared name pattern (exactly, or as a member of a family
 * "bc.*.type", or any key of "sec.*"), else 0. */
int ds_key_matches(const char *pattern, const char *name);

/* Reject the first entry whose name is not in table[n]: the error names its origin and the closest
 * valid key (edit distance). Returns DS_OK or DS_ERR_INPUT. */
int ds_params_check_known(ds_ctx *ctx, const ds_params *p, const ds_keyspec *table, int n);

/* Raise a validation error about key `name` that the getters cannot see (a constraint between
 * keys): message "<origin of name's effective value>: <fmt...>", or "[section] key (default): ..."
 * when the key is absent. Returns code. Use through DS_PARAMS_ERROR. */
int ds_params_error(ds_ctx *ctx, const ds_params *p, const char *name, int code, const char *file, int line,
                    const char *func, const char *fmt, ...) __attribute__((format(printf, 8, 9)));
#define DS_PARAMS_ERROR(ctx, p, name, code, ...) \
  ds_params_error((ctx), (p), (name), (code), __FILE__, __LINE__, __func__, __VA_ARGS__)

/* The distinct NAMEs of the sections "prefix.NAME" that have entries, in order of first appearance:
 * [out] *names[*n] (the array is owned by the caller, ds_free; the strings are borrowed from the store,
 * valid until it is next modified). Linear in the number of entries. Returns DS_OK or DS_ERR_MEMORY. */
int ds_params_sections(ds_ctx *ctx, const ds_params *p, const char *prefix, const char ***names, int *n);

/* Optimal-string-alignment edit distance of a and b (insert, delete, substitute, transpose adjacent;
 * on at most the first 255 bytes of each): the "closest valid" suggestions. */
int ds_edit_distance(const char *a, const char *b);

/* 1 if a typed getter has returned the value of entry i (a key the reader used), else 0. */
int ds_params_entry_read(const ds_params *p, int i);

/* Number of stored entries (all origins, overridden ones included). */
int ds_params_count(const ds_params *p);

/* Entry i (0 <= i < count), in insertion order: borrowed strings; origin is "path:line" or
 * "--set". *effective = 1 if this entry is the value the getters return. Any out pointer may be
 * NULL. Returns DS_OK or DS_ERR_INPUT for a bad index. */
int ds_params_entry(const ds_params *p, int i, const char **section, const char **key, const char **value,
                    const char **origin, int *effective);
