/* runtime/app/mesh_file.c: mesh generator "file": a Gmsh .msh file, or a .geo (or CAD) file Gmsh meshes at
 * run time (mesh/mesh.h ds_mesh_read_gmsh); edge labels and element regions are the file's physical
 * curves and surfaces, by their physical names. The mesh knows only its nodes (no exact surface). */
#include "app/case_impl.h"
#include <stdio.h>
#include <string.h>

static const ds_keyspec KEYS[] = {
    {"mesh.file", DS_KEY_STRING, .help = "Gmsh .msh or .geo file, relative to the case file; boundary labels are its physical "
                                 "curves, regions its physical surfaces (Physical Curve(\"name\") = {...})"},
    {"mesh.size", DS_KEY_DOUBLE, .help = "Gmsh Mesh.MeshSizeMax for .geo files (0: the file's)", .unit = "m", .def = "0",
     .range = ">= 0"},
    {"mesh.options", DS_KEY_STRING, .help = "more reader options, e.g. orient=+z, unlabelled=warn, gmsh.Mesh.MeshSizeFactor=0.5, "
                                    "set.R=0.01 (runtime/mesh/mesh.h ds_mesh_read_gmsh)", .def = ""},
    {"mesh.trust_geo", DS_KEY_BOOL, .help = "let a .geo run commands and write files (SystemCall, Printf > file, Save, ...); "
                                    "off: such a .geo is refused", .def = "off"},
    {"mesh.time_limit", DS_KEY_DOUBLE, .help = "wall-clock limit of reading or meshing mesh.file with Gmsh", .unit = "s",
     .def = "300", .range = "(0, 1e7]"},
    {"mesh.memory_limit", DS_KEY_DOUBLE, .help = "memory (address space) limit of the Gmsh process (0: none)", .unit = "MB",
     .def = "8192", .range = "[0, 1e9]"},
    {"mesh.file_limit", DS_KEY_DOUBLE, .help = "largest mesh.file (and file it includes) read", .unit = "MB",
     .def = "1024", .range = "(0, 1e9]"},
};
#define NKEYS ((int)(sizeof KEYS / sizeof KEYS[0]))

static int build_file(ds_case *c, int k, ds_mesh **m)
{
  ds_ctx *ctx = c->ctx;
  const char *file, *opts;
  double size;
  DS_CALL(ctx, ds_case_row_string(c, KEYS, NKEYS, "mesh.file", &file));
  if (!file[0])
    return DS_PARAMS_ERROR(ctx, c->p, "mesh.file", DS_ERR_INPUT, "empty file name");
  DS_CALL(ctx, ds_case_row_string(c, KEYS, NKEYS, "mesh.options", &opts));
  DS_CALL(ctx, ds_case_row_double(c, KEYS, NKEYS, "mesh.size", &size));
  /* the file relative to the case file's folder; the options with the size first */
  const size_t dl = file[0] != '/' && c->path && strchr(c->path, '/') ? (size_t)(strrchr(c->path, '/') - c->path) : 0;
  char *full = ds_malloc(ctx, dl + strlen(file) + 2, 1), *optbuf = ds_malloc(ctx, strlen(opts) + 40, 1);
  int rc = full && optbuf ? DS_OK : ds_ctx_trace(ctx, DS_ERR_MEMORY, __FILE__, __LINE__, __func__);
  if (rc == DS_OK) {
    if (dl)
      sprintf(full, "%.*s/%s", (int)dl, c->path, file);
    else
      strcpy(full, file);
    if (size > 0)
      sprintf(optbuf, "size=%.17g %s", size, opts);
    else
      strcpy(optbuf, opts);
    ds_mesh_gmsh_limits lim;
    ds_mesh_gmsh_limits_default(&lim);
    rc = ds_case_row_bool(c, KEYS, NKEYS, "mesh.trust_geo", &lim.trust_geo);
    if (rc == DS_OK)
      rc = ds_case_row_double(c, KEYS, NKEYS, "mesh.time_limit", &lim.time_s);
    if (rc == DS_OK)
      rc = ds_case_row_double(c, KEYS, NKEYS, "mesh.memory_limit", &lim.memory_mb);
    if (rc == DS_OK)
      rc = ds_case_row_double(c, KEYS, NKEYS, "mesh.file_limit", &lim.file_mb);
    if (rc == DS_OK) {
      rc = ds_mesh_read_gmsh_ex(ctx, full, k, optbuf, &lim, m);
      if (rc) /* the reader's message names the mesh file and entity; name the key that caused it */
        rc = ds_case_reraise(c, strstr(ds_ctx_message(ctx), ": mesh option ") ? "mesh.options" : "mesh.file", rc);
    }
  }
  ds_free(ctx, full);
  ds_free(ctx, optbuf);
  return rc;
}

const ds_meshgen ds_meshgen_file = {{"file", "a Gmsh mesh (.msh) or geometry (.geo) file, mesh.file"}, KEYS, NKEYS,
                                    build_file};
