/* runtime/core/registry.h: registries by name: const tables that map a name (a scene key's value) to an
 * implementation (PETSc's XxxRegister / XxxSetType): mesh generators, boundary-condition, load and
 * monitor kinds, path methods, and the small fixed choice lists of the scene keys.
 *
 * A registry lists rows; every row type starts with a ds_named (name and one line of help), so the
 * lookup, the list of valid names in messages, the closest name to a misspelt one and the help text are
 * the same code for every registry. Two layouts:
 *   rows      an array of rows of one type (DS_REGISTRY_ROWS): fixed choices (ds_choice: name -> enum value)
 *   pointers  an array of pointers to rows (DS_REGISTRY_PTRS): implementations defined one per file, each
 *             file exporting its row, the registry file listing them
 * The order of a registry is the order of its rows (help and messages list them so); nothing may depend
 * on a row's position: a row is found by name and carries what its user needs (a value, functions).
 */
#pragma once
#include <stddef.h>

/* The head of every row: the name a scene selects it by, and one line of help. */
typedef struct ds_named {
  const char *name;
  const char *help;
} ds_named;

/* A choice of a fixed list: a name and the value (usually an enum constant) it selects. */
typedef struct ds_choice {
  ds_named id;
  int value;
} ds_choice;

typedef struct ds_registry {
  const char *what;     /* what a row is, for messages ("mesh generator") */
  const void *rows;     /* the rows (stride > 0) or an array of pointers to rows (stride 0) */
  size_t stride;        /* bytes per row, 0: pointer layout */
  int n;                /* number of rows */
} ds_registry;

#define DS_REGISTRY_ROWS(what, arr) {(what), (arr), sizeof (arr)[0], (int)(sizeof (arr) / sizeof (arr)[0])}
#define DS_REGISTRY_PTRS(what, arr) {(what), (arr), 0, (int)(sizeof (arr) / sizeof (arr)[0])}

/* Row i (0 <= i < r->n) as its head; NULL out of range. */
const ds_named *ds_registry_at(const ds_registry *r, int i);
/* The row called name, NULL if none. */
const ds_named *ds_registry_find(const ds_registry *r, const char *name);
/* The row whose name is closest to name (edit distance), NULL for an empty registry. */
const ds_named *ds_registry_closest(const ds_registry *r, const char *name);
/* "a, b, c" (sep ", ") or "a | b | c" (sep " | ") into buf[n] (truncated with "..." if needed). */
void ds_registry_list(const ds_registry *r, const char *sep, char *buf, size_t n);
/* The value of a ds_choice row (a registry made with DS_REGISTRY_ROWS over ds_choice). */
static inline int ds_choice_value(const ds_named *row) { return ((const ds_choice *)row)->value; }
