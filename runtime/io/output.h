/* runtime/io/output.h: run-output writer (history.csv, solution.h5, solution.xdmf) from plain arrays, crash-safe per step, one writer per directory, with restart append.
 *
 * A ds_output writes one run into a directory:
 *
 *   history.csv     one header line, then one row per continuation step:
 *                     step,lambda,V,<monitor names...>,newton_its,wall_s[,<extra names...>]
 *                   step and newton_its as integers, every other number with %.17g (strtod gives back
 *                   the same double; non-finite values print as nan / inf / -inf).
 *   solution.h5     /mesh/geometry   [nnode][3] f64 reference coordinates
 *                   /mesh/topology   [nelem][npe] i32 connectivity (0-based)
 *                   /stepN/<name>    one dataset per field of step N: [n] f64 for ncomp = 1, else
 *                                    [n][ncomp] f64, n = nnode (node fields) or nelem (cell fields);
 *                                    string attribute "center" = "Node" or "Cell", and "unit" if the
 *                                    field has one (so has /mesh/geometry, from the mesh's unit).
 *                   /stepN has one attribute per history column (the row of step N): step (i32),
 *                   lambda, V, each monitor, newton_its (i32), wall_s, each extra (f64).
 *                   The root group has the string-array attributes "columns" (the history header's
 *                   names) and "column_units" (their units, "" where none was given).
 *                   /nonfinite/nan, /nonfinite/inf, /nonfinite/-inf: [1] f64 constants the XDMF refers
 *                   to for a per-step value that is not finite (XML text cannot carry one, see below);
 *                   written with the first step that has such a value.
 *   solution.xdmf   XDMF 3 temporal collection (GridType="Collection" CollectionType="Temporal") with one
 *                   Uniform grid per step that has fields. Time Value = the step number, so the time
 *                   axis is strictly increasing whatever the load path does (lambda repeats across load
 *                   stages and turns back at a limit point); a frame is a history row. Topology and
 *                   geometry from /mesh (or the step's "geometry" field, see ds_output_field); one
 *                   Attribute per field (Center Node or Cell), and one Center="Grid" Attribute per
 *                   history column (step, lambda, V, the monitors, newton_its, wall_s, the extras) with
 *                   the value inline (readers show them as field data of the frame). Every Attribute
 *                   and the Geometry with a unit carry <Information Name="unit" Value="..."/>. DataItems
 *                   reference "solution.h5:/stepN/name" with the relative file name, so the directory
 *                   can be moved or copied as a whole. ParaView's legacy reader parses inline "nan" as
 *                   garbage, so a non-finite per-step value refers to /nonfinite/<value> instead.
 *
 * This module knows nothing of ds_mesh or the FE spaces: the caller passes plain arrays. Elements are
 * "Triangle" (npe = 3) or "Triangle_6" (npe = 6, Gmsh type 9 / VTK_QUADRATIC_TRIANGLE order: corners 0, 1, 2,
 * then the mid-edge nodes of edges 01, 12, 20; a ds_mesh of order 2 can be passed unchanged). Elements of
 * order k = 3, 4 must be split by the caller into Triangle_6 sub-elements (k = 4: the four sub-triangles of
 * its 15 nodes) or Triangle sub-elements (k = 3: the nine sub-triangles of its 10 nodes); cell fields then
 * refer to the sub-elements (repeat the parent element's value).
 *
 * Crash safety. ds_output_step writes the step to solution.h5 and flushes it (H5Fflush, then fsync), then
 * rewrites solution.xdmf atomically (solution.xdmf.tmp, fsync, rename, fsync of the directory), then appends
 * the history row with a single write() and fsync. So after ds_output_step returns, a SIGKILL (or a power
 * loss) leaves three files that are complete and valid up to that step; a history row implies the step's
 * fields are on disk and listed in the XDMF. ds_output_create does not fsync: its files are complete for a
 * SIGKILL at once and durable (power loss) from the first ds_output_step (or checkpoint, or close) on, whose
 * fsyncs cover them. A kill *during* ds_output_step may leave a partial last history
 * line (ds_output_open_append drops it) or an HDF5 step group written only in part (removed by
 * ds_output_open_append if beyond last_step). HDF5 1.10 has no journaling: a kill in the middle of an HDF5
 * write may in rare cases leave solution.h5 unreadable; the flush makes it consistent at step boundaries.
 *
 * One writer per directory. A writer holds an exclusive flock() on dir/.deshell.lock (created if missing,
 * never removed by a writer, never written) from before it changes any file until ds_output_close; the
 * kernel drops it when the process dies, so a killed run can be restarted at once. ds_output_create and
 * ds_output_open_append on a directory that another writer holds fail with DS_ERR_IO having changed
 * nothing: the lock is the first thing they take (only the directory itself and the lock file may be
 * created before it). Filesystems without flock are accepted with a warning.
 *
 * Files of the directory are never followed through a symbolic link nor written through a hard link:
 * ds_output_create writes every file under a temporary name it creates itself (O_CREAT | O_EXCL, which
 * fails on a link) and renames it over the old one, so a history.csv, solution.h5, solution.xdmf or
 * restart.bin that is a link is replaced, not its target; ds_output_open_append and
 * ds_output_read_checkpoint refuse a file that is a symbolic link, not a regular file, or (for the files
 * changed in place: history.csv, solution.h5) has more than one hard link.
 *
 * Test hook: the environment variables DESHELL_TEST_HOLD_BEFORE_LOCK and DESHELL_TEST_HOLD_AFTER_LOCK name
 * a file; while it exists, ds_output_create / ds_output_open_append wait (at most 60 s) just before / just
 * after taking the lock, with a warning naming the directory, so a test can hold a writer inside the window,
 * start a second writer, and then let the first go on by removing the file. They only delay, never change
 * what is written, so they are compiled in everywhere (the tests exercise the binary that ships): setting
 * them needs control of the environment, which can do worse (LD_PRELOAD).
 *
 * Restart. ds_output_open_append reopens an existing directory after step last_step: history rows with
 * step > last_step and /stepN groups with N > last_step are removed (the HDF5 space is not reclaimed; h5repack
 * does that) and the XDMF is rebuilt from solution.h5, then steps continue with step > last_step.
 *
 * Viewing. ParaView: open solution.xdmf (legacy "XDMF Reader", or Xdmf3ReaderS with "./solution.xdmf" or an
 * absolute path), Tessellate for curved Triangle_6, WarpByVector by the displacement; the per-step values
 * are the frame's field data (Spreadsheet view, "Plot Global Variables Over Time"). HDF5 locks files it has
 * open for writing: to read solution.h5 while a run is still writing it, set HDF5_USE_FILE_LOCKING=FALSE
 * in the reader's environment.
 *
 * HDF5 errors: HDF5's automatic error printing is switched off for the duration of each call here and
 * restored afterwards (H5Eset_auto2); failures are reported through ds_error with the file name and the
 * innermost and outermost messages of HDF5's error stack.
 *
 * Not thread-safe per object; distinct objects may be used from distinct threads only if HDF5 is built
 * thread-safe (Debian's serial build is not).
 */
#pragma once
#include "core/ctx.h"

/* Where a field lives. */
enum ds_output_center {
  DS_OUTPUT_NODE = 0,   /* one value (tuple) per node,    XDMF Center="Node" */
  DS_OUTPUT_CELL = 1    /* one value (tuple) per element, XDMF Center="Cell" */
};

/* A unit string (HDF5 attribute "unit", XDMF <Information Name="unit">): 1..63 printable ASCII
 * characters without '"', '&', '<', '>' (UDUNITS style: "m", "V", "Pa", "V/m", "N", "1" for a number,
 * "0.01 m" for a length counted in hundredths of a metre). NULL: no unit recorded. */

/* The mesh written to /mesh (borrowed for the call of ds_output_create / ds_output_open_append; copied
 * into the file, not kept). */
typedef struct ds_output_mesh {
  int nnode;            /* number of nodes, >= 1 */
  const double *x;      /* [nnode][3] row-major node coordinates (reference configuration), finite */
  int nelem;            /* number of elements, >= 1 */
  int npe;              /* nodes per element: 3 (XDMF Triangle) or 6 (Triangle_6, order: corners, then
                           mid-edge 01, 12, 20), or 10 (Tetrahedron_10, VTK_QUADRATIC_TETRA order: vertices,
                           then mid-edge 01, 12, 02, 03, 13, 23; the 3D solid, runtime/solid/solid.h) */
  const int *conn;      /* [nelem][npe] row-major 0-based node indices, each in [0, nnode) */
  const char *unit;     /* unit of the coordinates ("m"), or NULL */
} ds_output_mesh;

/* One field of a step (borrowed for the call of ds_output_step). */
typedef struct ds_output_field {
  const char *name;     /* dataset and XDMF attribute name: 1..63 characters of [A-Za-z0-9_.+-], not
                           starting with '.', unique within the step. The name "geometry" is reserved: a
                           node field with ncomp = 3 that replaces the reference coordinates as this step's
                           XDMF geometry (deformed configuration); it is not listed as an attribute. */
  int center;           /* enum ds_output_center */
  int ncomp;            /* components per node/cell: 1 (XDMF Scalar), 3 (Vector), 6 (Tensor6, symmetric
                           tensor in the order xx, xy, xz, yy, yz, zz) or 9 (Tensor, row-major xx, xy, xz,
                           yx, ..., zz) */
  const double *data;   /* [n][ncomp] row-major, n = nnode (DS_OUTPUT_NODE) or nelem (DS_OUTPUT_CELL) */
  const char *unit;     /* unit of the values, or NULL */
} ds_output_field;

/* The history columns besides the fixed ones (step, lambda, V, newton_its, wall_s; their units are 1, 1,
 * V, 1, s). Borrowed for the call of ds_output_create / ds_output_open_append (copied). */
typedef struct ds_output_columns {
  int nmon;                          /* monitor columns after V, >= 0 */
  const char *const *monitor_names;  /* [nmon] (NULL if 0): 1..63 printable ASCII characters without
                                        space, ',' or '"', distinct, none a fixed column's name */
  const char *const *monitor_units;  /* [nmon] units (entries may be NULL), or NULL for none */
  int nextra;                        /* extra columns after wall_s (e.g. "neg_eig"), >= 0 */
  const char *const *extra_names;    /* [nextra] (NULL if 0), same rules */
  const char *const *extra_units;    /* [nextra] or NULL */
} ds_output_columns;

/* An open run-output directory (opaque). */
typedef struct ds_output ds_output;

/* Start a new run output in dir: creates dir (and missing parents), takes its lock, then writes
 * solution.h5 with /mesh, history.csv with its header line, and solution.xdmf with an empty temporal
 * collection, each under a temporary name renamed over the old file; an old restart.bin is removed first
 * (it belongs to the files being replaced). Existing files of those names are replaced.
 * [in] ctx     context; borrowed, kept by the object (must outlive it).
 * [in] dir     output directory (copied).
 * [in] mesh    mesh to write (borrowed for the call).
 * [in] cols    the monitor and extra columns (borrowed for the call); NULL: none.
 * [out] *out   new writer owned by the caller (ds_output_close); NULL on failure.
 * Nothing is left behind on failure: files created so far are removed (the directory and its lock file
 * stay), and the old files are untouched unless the failure came after they were replaced.
 * Returns DS_OK; DS_ERR_INPUT (bad mesh, counts, names or units, naming the item); DS_ERR_IO (dir cannot
 * be created or is not a writable directory, another writer holds it, or a file cannot be created or
 * written, naming it); DS_ERR_LIBRARY (other HDF5 failure); DS_ERR_MEMORY. */
int ds_output_create(ds_ctx *ctx, const char *dir, const ds_output_mesh *mesh, const ds_output_columns *cols,
                     ds_output **out);

/* Reopen the run output in dir to continue after step last_step (restart of a killed or finished run).
 * history.csv must start with the header built from cols (as ds_output_create); rows with step >
 * last_step and a partial last line (no newline) are cut off. solution.h5 groups /stepN with N >
 * last_step are deleted; solution.xdmf is rebuilt from the remaining groups (their per-step attributes
 * and units; a group without some of them, written by an older writer, gets the ones it has). The lock is
 * taken first; all checks are made before any file is changed.
 * [in] mesh          NULL: take the mesh from solution.h5; otherwise it must equal the stored one exactly
 *                    (counts, coordinates, connectivity).
 * [in] last_step     the last step to keep (>= -1; -1 keeps no step); the next ds_output_step must have
 *                    step > last_step. If history.csv has no row for last_step, a warning is logged.
 * Other parameters as ds_output_create.
 * Returns DS_OK; DS_ERR_INPUT (header or mesh mismatch, malformed history row naming file and line, bad
 * arguments, a step group this writer did not write); DS_ERR_IO (a file is missing, a symbolic link, not a
 * regular file, hard-linked, not an HDF5 file, held by another writer, or cannot be read or written);
 * DS_ERR_LIBRARY (other HDF5 failure); DS_ERR_MEMORY. */
int ds_output_open_append(ds_ctx *ctx, const char *dir, const ds_output_mesh *mesh, const ds_output_columns *cols,
                          int last_step, ds_output **out);

/* Record one continuation step: writes the fields (if nfields > 0) and the row's values as attributes to
 * /stepN of solution.h5 and flushes it, rewrites solution.xdmf with one more grid, then appends and fsyncs
 * the history row (see the head comment for the order and what survives a kill). With nfields = 0 only the
 * history row is written (no group, no grid), so fields may be saved every n-th step while the history has
 * every step.
 * [in] step       step number >= 0, strictly greater than the previous step (or last_step after
 *                 ds_output_open_append); the XDMF Time.
 * [in] lambda, V  load parameter and voltage, finite.
 * [in] monitors   [nmon] monitor values (any double, NaN allowed); NULL if nmon = 0.
 * [in] newton_its Newton iterations of the step.
 * [in] wall_s     wall time of the step or of the run so far [s] (the caller decides; written as given).
 * [in] extra      [nextra] extra column values; NULL if nextra = 0.
 * [in] fields     [nfields] fields (borrowed for the call; data copied to the file).
 * On failure the step is not recorded: a partially written /stepN group is deleted, the XDMF and the
 * history are unchanged, and the writer stays usable (the same step may be retried).
 * Returns DS_OK; DS_ERR_INPUT (step order, non-finite lambda/V, bad field, naming it; also, without a
 * message since there is no context, when out is NULL); DS_ERR_IO (write,
 * fsync or rename failure, naming the file); DS_ERR_LIBRARY (HDF5); DS_ERR_MEMORY. */
int ds_output_step(ds_output *out, int step, double lambda, double V, const double *monitors, int newton_its,
                   double wall_s, const double *extra, int nfields, const ds_output_field *fields);

/* Close all files, release the lock and free the writer; accepts NULL or a pointer to NULL and leaves
 * *out = NULL. The files are complete after every ds_output_step already; close releases the HDF5 file.
 * Returns DS_OK, or DS_ERR_IO / DS_ERR_LIBRARY (recorded in the writer's context) if closing failed; the
 * writer is freed in any case. */
int ds_output_close(ds_output **out);

/* Checkpoint: replace dir/restart.bin with the n bytes of data, atomically (restart.bin.tmp created with
 * O_EXCL, fsync, rename, fsync of the directory), so a kill leaves either the old or the new checkpoint
 * whole. The bytes are the caller's (this module does not interpret them).
 * Returns DS_OK, DS_ERR_IO (naming the file), DS_ERR_MEMORY. */
int ds_output_checkpoint(ds_output *out, const void *data, size_t n);

/* Read dir/restart.bin into *data (n bytes plus a terminating NUL; owned by the caller, ds_free), without
 * following a symbolic link and without blocking on a FIFO or device. max: the largest size accepted (a
 * larger file is refused before it is read; SIZE_MAX: no limit).
 * Returns DS_OK (with *data = NULL when dir has no checkpoint); DS_ERR_INPUT (restart.bin is a symbolic
 * link, not a regular file, or larger than max, naming it and its size); DS_ERR_IO (cannot be read, naming
 * the file); DS_ERR_MEMORY. */
int ds_output_read_checkpoint(ds_ctx *ctx, const char *dir, size_t max, void **data, size_t *n);

/* Check that dir/history.csv (read only, not locked, not followed through a link) has a row for step
 * whose lambda is exactly lambda: the state a checkpoint restores must be a step the history recorded
 * (the writer appends the row before the step's checkpoint is made). where: the checkpoint's name for
 * the message.
 * Returns DS_OK; DS_ERR_INPUT (no such row, another lambda, a malformed row, or history.csv missing, a
 * link or not a regular file, naming it); DS_ERR_IO (cannot be read); DS_ERR_MEMORY. */
int ds_output_check_history(ds_ctx *ctx, const char *dir, const char *where, int step, double lambda);

/* DS_OK if no writer holds dir now (a restart that finds nothing to do checks this after reading the
 * checkpoint, so what it read was not in the middle of another writer's changes); DS_ERR_IO "in use by
 * another writer" otherwise. A shared flock on the lock file, released at once; a missing lock file is
 * no writer. */
int ds_output_check_unlocked(ds_ctx *ctx, const char *dir);

/* Remove the files a run writes in dir (history.csv, solution.h5, solution.xdmf, restart.bin, their
 * temporaries and the lock file), then dir itself if that leaves it empty; what is not there is skipped
 * (scratch runs of tests and benchmarks; not for a directory a writer may still use). */
void ds_output_remove(const char *dir);

/* Directory of the writer (borrowed, valid until close). */
const char *ds_output_dir(const ds_output *out);
