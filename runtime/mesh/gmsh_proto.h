/* runtime/mesh/gmsh_proto.h: the contract between deshell's Gmsh reader (mesh_gmsh.c) and the deshell-gmsh helper (gmsh_helper.c, gmsh_session.c).
 *
 * deshell itself does not link Gmsh. A scene that reads a .msh or .geo file runs the small helper program
 * deshell-gmsh, which links libgmsh, runs one Gmsh session in a sandbox and writes the mesh to file
 * descriptor DS_GMSH_FD (a pipe to deshell). Everything on the stream is native-endian int32 / double
 * (both ends are the same build on the same machine):
 *
 *   record   [int type][int len][payload: len bytes]      (types LOG and ERROR, len <= DS_GMSH_MAX_TEXT)
 *   LOG      payload [int level (enum ds_log_level)][text]  a Gmsh message, re-logged by deshell
 *   ERROR    payload [int status (ds_status)][text]          the read failed: the message, then nothing more
 *   MESH     [int type = MESH][int len = 0], then
 *            [int order, nnode, nelem, nlabel, ncurve]
 *            [x: nnode * 3 doubles][elem: nelem * nloc ints]
 *            per label: [int dim, n, name length][name][items: n ints]
 *            per curve: [int tag, n][edge ids: n ints]   the Gmsh curves in no physical curve (for messages)
 *            and nothing after it.
 * Labels carry edge ids of the mesh as ds_mesh_build numbers them (deterministic: the receiver rebuilds the
 * same topology from x and elem); the receiver validates every count and id before it uses it.
 *
 * The helper's command line (built by mesh_gmsh.c; the parsing is in gmsh_helper.c):
 *   deshell-gmsh --name PATH --order K [--size H] [--raise linear] [--option NAME=VALUE]... [--trust]
 *                [--verbose] FILE
 *   PATH names the user's file in messages (and decides .msh or not); FILE is what Gmsh opens (PATH
 *   itself, or a temporary wrapper .geo that defines set.* numbers and Includes PATH).
 */
#pragma once
#include "core/ctx.h"
#include "mesh/mesh.h"

#include <sys/types.h>

/* The helper writes its records to this descriptor (its stdin, stdout and stderr are /dev/null). */
#define DS_GMSH_FD 3
/* Longest LOG or ERROR text. */
#define DS_GMSH_MAX_TEXT (1 << 16)
/* Most gmsh.NAME=VALUE options of one read. */
#define DS_GMSH_MAX_OPTS 32

enum ds_gmsh_record { DS_GMSH_REC_LOG = 1, DS_GMSH_REC_ERROR = 2, DS_GMSH_REC_MESH = 3 };

/* Exit status of a helper stopped by its sandbox (see gmsh_helper.c); it writes an ERROR record first. */
#define DS_GMSH_EXIT_BLOCKED 5

/* One read, as the helper gets it from its command line. */
typedef struct ds_gmsh_request {
  const char *name;        /* the user's file, for messages; ".msh" (any case) = load as is */
  const char *file;        /* what Gmsh opens (name, or a wrapper .geo) */
  int order;               /* 1..DS_MESH_MAX_ORDER, or 0 = the file's */
  double size;             /* Mesh.MeshSizeMax (> 0) or 0 = the file's */
  int raise_linear;        /* 1: a curved .msh of lower order may be raised with straight-sided elements */
  int verbose;             /* 1: also forward Gmsh's info messages (as DS_LOG_DEBUG) */
  int nopt;                /* gmsh.NAME=VALUE options, set after opening and before meshing */
  const char *opt_name[DS_GMSH_MAX_OPTS], *opt_val[DS_GMSH_MAX_OPTS];
  /* NULL, or called after gmshInitialize and before the file is opened (the helper installs its sandbox
   * there: Gmsh's initialisation itself writes FLTK's preference files); a status other than DS_OK (with
   * the error recorded in ctx) ends the session */
  int (*confine)(ds_ctx *ctx, const struct ds_gmsh_request *rq);
} ds_gmsh_request;

/* What a call the sandbox denies would have done (for the message). */
enum ds_gmsh_denied {
  DS_GMSH_DENIED_PROGRAM = 1, /* start a program */
  DS_GMSH_DENIED_FILE = 2,    /* write, create, change or delete a file */
  DS_GMSH_DENIED_NETWORK = 3, /* open a network connection */
  DS_GMSH_DENIED_PROCESS = 4, /* touch another process or a terminal */
  DS_GMSH_DENIED_SYSTEM = 5   /* change the system */
};

/* Helper side (gmsh_sandbox.c): install the system-call filter in the calling process (with no_new_privs);
 * denied calls raise SIGSYS, whose si_syscall ds_gmsh_denied_lookup names (async-signal-safe). Returns 0,
 * or -1 with errno (ENOSYS: no filter for this architecture). */
int ds_gmsh_sandbox_install(void);
int ds_gmsh_denied_lookup(int nr, const char **name);

/* Helper side (gmsh_session.c, linked only into deshell-gmsh and the fuzz target): one Gmsh session for rq;
 * its messages, then the mesh or the error are written to fd as records. Returns DS_OK if the mesh was
 * written, else the error's status (also written, unless writing itself failed: DS_ERR_IO). */
int ds_gmsh_session_run(ds_ctx *ctx, const ds_gmsh_request *rq, int fd);

/* Reader side (mesh_gmsh.c): read the records of a helper process pid from fd (the read end of its pipe)
 * until the end of the stream, at most lim->time_s seconds from now (then pid is killed); reap pid; turn
 * its result into a checked, oriented mesh for the options opts (orient=, unlabelled=, as for
 * ds_mesh_read_gmsh). Closes fd. Used by ds_mesh_read_gmsh_ex after it has started the helper, and by the
 * fuzz target, which runs ds_gmsh_session_run in a forked child instead. */
int ds_mesh_gmsh_collect(ds_ctx *ctx, const char *path, const char *opts, const ds_mesh_gmsh_limits *lim, int fd,
                         pid_t pid, ds_mesh **out);
