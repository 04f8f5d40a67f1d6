/* runtime/solve/backend_module.c: finds and loads the optional linear-solver backends (the PETSc module) by name.
 *
 * The PETSc backend is built as a shared module (libdeshell_petsc.so, CMake option DESHELL_PETSC), so
 * that PETSc, MPI, MUMPS and their ~100 libraries are loaded only by a run that selects it: linking
 * them into the executable costs every run ~0.1 s of start-up. The module lies next to the executable
 * (the build directory, or an installation's bin/); DESHELL_PETSC_MODULE in the environment overrides
 * the path. It is opened RTLD_GLOBAL (Open MPI loads its own components with dlopen, and they need
 * MPI's symbols in the global scope) and never closed (MPI cannot be initialised twice in a process).
 * It resolves the deshell context functions (ds_error, ds_malloc, ...) against the executable, which
 * exports them (CMake: the dynamic list runtime/solve/backend_exports.list).
 *
 * One HDF5 per process: PETSc links the Open MPI build of HDF5, so a PETSc-enabled deshell links that
 * one too (CMake); after loading, the loader checks that the process does not hold two libhdf5.
 */
#define _GNU_SOURCE /* dl_iterate_phdr, readlink */
#include "solve/backend.h"
#include "solve/comm.h"

#include <stdlib.h>
#include <string.h>

#ifdef DESHELL_HAVE_PETSC
#include <dlfcn.h>
#include <limits.h>
#include <link.h>
#include <stdlib.h>
#include <unistd.h>

/* the loaded libhdf5 images: the first two distinct paths */
typedef struct hdf5_seen {
  char path[2][PATH_MAX];
  int n;
} hdf5_seen;

static int hdf5_visit(struct dl_phdr_info *info, size_t size, void *data)
{
  (void)size;
  hdf5_seen *h = data;
  const char *name = info->dlpi_name, *base = name ? strrchr(name, '/') : NULL;
  base = base ? base + 1 : name;
  if (!base || strncmp(base, "libhdf5", 7) != 0 || (base[7] != '.' && base[7] != '_'))
    return 0;
  if (strncmp(base, "libhdf5_hl", 10) == 0 || strncmp(base, "libhdf5_openmpi_hl", 18) == 0 ||
      strncmp(base, "libhdf5_serial_hl", 17) == 0)
    return 0; /* the high-level library sits on top of one of them */
  char real[PATH_MAX];
  const char *p = realpath(name, real) ? real : name;
  for (int i = 0; i < h->n; i++)
    if (!strcmp(h->path[i], p))
      return 0;
  if (h->n < 2)
    snprintf(h->path[h->n++], PATH_MAX, "%s", p);
  return 0;
}

/* Path of the module: $DESHELL_PETSC_MODULE, else next to the executable, else the build tree. */
static int module_path(char *buf, size_t size, int which)
{
  if (which == 0) {
    const char *env = getenv("DESHELL_PETSC_MODULE");
    if (!env || !env[0])
      return 0;
    snprintf(buf, size, "%s", env);
    return 1;
  }
  if (which == 1) {
    char exe[PATH_MAX];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len <= 0)
      return 0;
    exe[len] = '\0';
    char *slash = strrchr(exe, '/');
    if (!slash)
      return 0;
    *slash = '\0';
    snprintf(buf, size, "%s/%s", exe, DESHELL_PETSC_MODULE);
    return 1;
  }
  snprintf(buf, size, "%s/%s", DESHELL_PETSC_MODULE_DIR, DESHELL_PETSC_MODULE);
  return 1;
}

/* dlopen the module (once: dlopen of an open library returns the same handle); path[PATH_MAX + 64] */
static int open_module(ds_ctx *ctx, void **hp, char *path)
{
  *hp = NULL;
  char tried[3 * (PATH_MAX + 64)] = "";
  const char *first_error = NULL;
  char errbuf[512] = "";
  void *h = NULL;
  for (int which = 0; which < 3 && !h; which++) {
    if (!module_path(path, PATH_MAX + 64, which))
      continue;
    if (which > 0 && access(path, F_OK) != 0) {
      size_t l = strlen(tried);
      snprintf(tried + l, sizeof tried - l, "%s%s", l ? ", " : "", path);
      continue;
    }
    h = dlopen(path, RTLD_NOW | RTLD_GLOBAL);
    if (!h) {
      const char *e = dlerror();
      snprintf(errbuf, sizeof errbuf, "%s", e ? e : "unknown dlopen error");
      first_error = errbuf;
      break; /* the file is there but does not load: report that, not a later candidate */
    }
  }
  if (!h) {
    if (first_error)
      return DS_ERROR(ctx, DS_ERR_LIBRARY, "solver backend petsc: cannot load the PETSc module %s: %s", path,
                      first_error);
    return DS_ERROR(ctx, DS_ERR_LIBRARY,
                    "solver backend petsc: the PETSc module %s is missing (looked for %s; set DESHELL_PETSC_MODULE "
                    "to its path, or rebuild deshell)",
                    DESHELL_PETSC_MODULE, tried);
  }
  *hp = h;
  return DS_OK;
}

static int load_petsc(ds_ctx *ctx, const ds_sparse_backend **be)
{
  char path[PATH_MAX + 64];
  void *h = NULL;
  DS_CALL(ctx, open_module(ctx, &h, path));
  void *sym = dlsym(h, DS_SPARSE_PETSC_ENTRY);
  DS_CHECK(ctx, sym != NULL, DS_ERR_LIBRARY, "solver backend petsc: %s has no symbol %s", path,
           DS_SPARSE_PETSC_ENTRY);
  const ds_sparse_backend *(*entry)(void);
  memcpy(&entry, &sym, sizeof sym);
  const ds_sparse_backend *b = entry();
  DS_CHECK(ctx, b && b->abi == DS_SPARSE_BACKEND_ABI && b->stats_size == sizeof(ds_sparse_stats), DS_ERR_LIBRARY,
           "solver backend petsc: %s was built from other deshell sources (interface %d, expected %d): rebuild it",
           path, b ? b->abi : -1, DS_SPARSE_BACKEND_ABI);
  hdf5_seen hs = {.n = 0};
  dl_iterate_phdr(hdf5_visit, &hs);
  DS_CHECK(ctx, hs.n <= 1, DS_ERR_LIBRARY,
           "solver backend petsc: this process holds two HDF5 libraries, %s and %s (PETSc's and deshell's): build "
           "deshell against the HDF5 that PETSc uses (CMake does so with DESHELL_PETSC=ON)",
           hs.path[0], hs.path[1]);
  *be = b;
  return DS_OK;
}

static int load_comm(ds_ctx *ctx, ds_comm *c)
{
  const ds_sparse_backend *be = NULL;
  DS_CALL(ctx, load_petsc(ctx, &be)); /* the module's interface version is checked there */
  char path[PATH_MAX + 64];
  void *h = NULL;
  DS_CALL(ctx, open_module(ctx, &h, path));
  void *sym = dlsym(h, DS_COMM_PETSC_ENTRY);
  DS_CHECK(ctx, sym != NULL, DS_ERR_LIBRARY, "distributed run: %s has no symbol %s (rebuild it)", path,
           DS_COMM_PETSC_ENTRY);
  int (*entry)(ds_ctx *, ds_comm *);
  memcpy(&entry, &sym, sizeof sym);
  DS_CALL(ctx, entry(ctx, c));
  return DS_OK;
}
#endif /* DESHELL_HAVE_PETSC */

/* the number of processes a launcher started, from its environment (1: none) */
static int launched_size(void)
{
  static const char *const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS", NULL};
  for (int i = 0; vars[i]; i++) {
    const char *v = getenv(vars[i]);
    if (v && v[0]) {
      char *end = NULL;
      const long n = strtol(v, &end, 10);
      if (end && !*end && n >= 1 && n < 1 << 24)
        return (int)n;
    }
  }
  return 1;
}

int ds_comm_world(ds_ctx *ctx, ds_comm *c)
{
  memset(c, 0, sizeof *c);
  c->size = 1;
  const int n = launched_size();
  if (n <= 1)
    return DS_OK;
#ifdef DESHELL_HAVE_PETSC
  DS_CALL(ctx, load_comm(ctx, c));
  return DS_OK;
#else
  return DS_ERROR(ctx, DS_ERR_INPUT,
                  "started by mpirun with %d processes, but this deshell is built without PETSc, which distributed runs "
                  "need: install it (apt-get install petsc-dev) and rebuild (cmake -B build -DDESHELL_PETSC=ON && "
                  "cmake --build build), or run deshell without mpirun", n);
#endif /* DESHELL_HAVE_PETSC */
}

int ds_sparse_backend_load(ds_ctx *ctx, const char *name, const ds_sparse_backend **be)
{
  *be = NULL;
  if (!strcmp(name, "embedded")) {
    *be = ds_sparse_backend_embedded();
    return DS_OK;
  }
  if (!strcmp(name, "petsc")) {
#ifdef DESHELL_HAVE_PETSC
    DS_CALL(ctx, load_petsc(ctx, be));
    return DS_OK;
#else
    return DS_ERROR(ctx, DS_ERR_INPUT,
                    "this deshell is built without PETSc: install it (apt-get install petsc-dev) and rebuild "
                    "(cmake -B build -DDESHELL_PETSC=ON && cmake --build build)");
#endif /* DESHELL_HAVE_PETSC */
  }
  return DS_ERROR(ctx, DS_ERR_INPUT, "unknown solver backend '%s' (embedded | petsc)", name);
}
