/* runtime/core/registry.c: lookup in registries by name (core/registry.h). */
#include "core/registry.h"
#include "core/params.h"

#include <limits.h>
#include <stdio.h>
#include <string.h>

const ds_named *ds_registry_at(const ds_registry *r, int i)
{
  if (!r || i < 0 || i >= r->n)
    return NULL;
  if (r->stride)
    return (const ds_named *)((const char *)r->rows + (size_t)i * r->stride);
  return ((const ds_named *const *)r->rows)[i];
}

const ds_named *ds_registry_find(const ds_registry *r, const char *name)
{
  for (int i = 0; r && name && i < r->n; i++)
    if (strcmp(ds_registry_at(r, i)->name, name) == 0)
      return ds_registry_at(r, i);
  return NULL;
}

const ds_named *ds_registry_closest(const ds_registry *r, const char *name)
{
  const ds_named *best = NULL;
  int best_d = INT_MAX;
  for (int i = 0; r && i < r->n; i++) {
    const int d = ds_edit_distance(name ? name : "", ds_registry_at(r, i)->name);
    if (d < best_d) {
      best_d = d;
      best = ds_registry_at(r, i);
    }
  }
  return best;
}

void ds_registry_list(const ds_registry *r, const char *sep, char *buf, size_t n)
{
  if (!n)
    return;
  buf[0] = '\0';
  size_t w = 0;
  for (int i = 0; r && i < r->n; i++) {
    const int k = snprintf(buf + w, n - w, "%s%s", i ? sep : "", ds_registry_at(r, i)->name);
    if (k < 0 || (size_t)k >= n - w) {
      if (n >= 4)
        memcpy(buf + n - 4, "...", 4);
      return;
    }
    w += (size_t)k;
  }
}
