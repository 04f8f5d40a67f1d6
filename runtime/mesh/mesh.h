/* runtime/mesh/mesh.h: curved triangular surface meshes of order k (nodes, elements, vertices, oriented edges, labels), generators, Gmsh reader, checks.
 *
 * A ds_mesh describes the reference midsurface of a shell (FORMULATION.md §2) as a conforming mesh of
 * curved triangles of order k = 1..4. Conventions (fixed; element, assembly and BC code rely on them):
 *
 *   reference triangle   v0 = (0,0), v1 = (1,0), v2 = (0,1) (Gmsh's); parametric coordinates θ = (θ¹, θ²)
 *                        are the reference coordinates.
 *   local edge e         joins local vertices e and (e+1)%3 and runs from v_e to v_{(e+1)%3}.
 *   local nodes          the (k+1)(k+2)/2 Lagrange nodes in Gmsh's high-order triangle order (types 2, 9, 21, 23):
 *                        the 3 corners, then the k-1 nodes of edge 0 from v0 to v1, of edge 1 from v1 to v2, of
 *                        edge 2 from v2 to v0, then the interior nodes recursively (a triangle of order k-3 in
 *                        the same order). Node a sits at θ_a = (p_a, q_a)/k (ds_mesh_ref_nodes).
 *   element map          X(θ) = Σ_a X_a N_a(θ) (isoparametric, N_a the P^k Lagrange basis at those nodes).
 *   normal               n = X_{,1} × X_{,2} / |X_{,1} × X_{,2}|; all elements are oriented consistently
 *                        (neighbours traverse their common edge in opposite directions), closed components
 *                        outward, generators as documented at each generator.
 *   global edge          runs from its smaller to its larger global vertex index; o_{T,e} = +1 when local
 *                        edge e of element T runs the same way, -1 otherwise.
 *
 * Ownership: every array of a ds_mesh is allocated through the ds_ctx the mesh was created with (the mesh
 * keeps that pointer, borrowed: the context must outlive the mesh) and is owned by the mesh; getters return
 * borrowed pointers, valid until the mesh is rebuilt or destroyed. Code that edits nodes or elements in place
 * must call ds_mesh_build() afterwards (edge labels survive a rebuild, see there).
 *
 * All indices are 0-based. Coordinates are in the length unit of the input (SI: m).
 */
#pragma once
#include "core/ctx.h"

/* Highest supported element order. */
#define DS_MESH_MAX_ORDER 4
/* Nodes per element of order k: (k+1)(k+2)/2. */
#define DS_MESH_NLOC(k) (((k) + 1) * ((k) + 2) / 2)

/* Kind of a label: a set of edges (boundary conditions, edge loads) or of elements (regions: voltage, material). */
enum ds_mesh_label_dim {
  DS_MESH_EDGES = 1,
  DS_MESH_ELEMENTS = 2
};

/* A named set of edges or elements. */
typedef struct ds_mesh_label {
  char *name;   /* label name, NUL-terminated, unique within the mesh; owned */
  int dim;      /* DS_MESH_EDGES (items are edge ids) or DS_MESH_ELEMENTS (items are element ids) */
  int n;        /* number of items */
  int *items;   /* [n] edge or element ids, ascending and distinct; owned */
} ds_mesh_label;

/* The exact surface a generator meshed (deal.II's manifold): what the mesh knows of its geometry beyond
 * the nodes. The 3D counterpart takes the exact normals from it, the thickness checks the radius. */
typedef struct ds_manifold {
  const char *name;     /* "plane", "cylinder", "sphere"; NULL: none (a mesh file: only its nodes are known) */
  /* the exact unit normal at a point X of the surface, on the side of the mesh's normals */
  void (*normal)(const struct ds_manifold *mf, const double X[3], double n[3]);
  double c[3];          /* plane: the unit normal; cylinder: a point of the axis (axis along z); sphere: the centre */
  double radius;        /* smallest radius of curvature [m], 0 for a plane */
  int outward;          /* cylinder, sphere: +1 normals point away from the axis / centre, -1 towards it */
} ds_manifold;

/* A conforming mesh of curved triangles of order k. Fields marked "topology" are derived from x and elem
 * by ds_mesh_build(). */
typedef struct ds_mesh {
  ds_ctx *ctx;          /* context the arrays were allocated with; borrowed, must outlive the mesh */
  char *source;         /* where the mesh came from ("cases/square.geo", "rectangle 4x2 k=2"), used in
                           messages; owned */
  int order;            /* element order k, 1..DS_MESH_MAX_ORDER */
  int nloc;             /* nodes per element, (k+1)(k+2)/2 */

  int nnode;            /* number of nodes */
  double (*x)[3];       /* [nnode][3] node coordinates (length unit of the input, SI: m); owned */

  int nelem;            /* number of elements (triangles) */
  int *elem;            /* [nelem * nloc] node indices, element e's nodes at elem[e*nloc .. e*nloc+nloc-1]
                           in the local order above; owned */

  /* topology (ds_mesh_build) */
  int nvert;            /* number of vertices (element corner nodes) */
  int *vert_node;       /* [nvert] node index of each vertex; vertices are numbered in ascending node index */
  int *node_vert;       /* [nnode] vertex index of each node, -1 for edge and interior nodes */
  int (*elem_vert)[3];  /* [nelem][3] vertex index of each element corner */

  int nedge;            /* number of distinct edges */
  int (*edge_vert)[2];  /* [nedge][2] end vertices, edge_vert[E][0] < edge_vert[E][1] (global orientation);
                           edges are numbered in lexicographic order of (edge_vert[E][0], edge_vert[E][1]) */
  int *edge_node;       /* [nedge * (k+1)] nodes along edge E from edge_vert[E][0] to edge_vert[E][1]
                           (both end nodes included), at edge_node[E*(k+1) .. E*(k+1)+k] */
  int (*elem_edge)[3];  /* [nelem][3] edge id of local edge e of each element */
  int (*elem_sign)[3];  /* [nelem][3] o_{T,e} = +1 if local edge e runs along the global edge, else -1 */
  int *edge_nelem;      /* [nedge] number of elements containing the edge: 1 boundary, 2 interior,
                           > 2 non-manifold (rejected by ds_mesh_check) */
  int (*edge_elem)[2];  /* [nedge][2] the (first) two elements containing the edge, in ascending element
                           order; [1] = -1 on a boundary edge */
  int (*edge_ledge)[2]; /* [nedge][2] local edge index (0..2) of the edge in edge_elem[E][i], -1 if none */
  int nbedge;           /* number of boundary edges (edge_nelem == 1) */

  int nlabel;           /* number of labels */
  ds_mesh_label *label; /* [nlabel] named edge sets and element regions; owned */

  ds_manifold manifold; /* the generator's exact surface (manifold.name NULL: none) */
} ds_mesh;

/* The exact normal of m's surface at X into n: 1 if m has a manifold, else 0 (n untouched). */
int ds_mesh_exact_normal(const ds_mesh *m, const double X[3], double n[3]);

/* ---- construction -------------------------------------------------------------------------- */

/* Allocate a mesh of order k with nnode zeroed nodes and nelem zeroed elements and no topology or labels.
 * The caller fills m->x and m->elem, then calls ds_mesh_build (and usually ds_mesh_orient, ds_mesh_check).
 * [in] k 1..4, nnode >= 1, nelem >= 1; source: description for messages (copied; NULL = "mesh").
 * [out] *m new mesh owned by the caller (ds_mesh_destroy), NULL on failure.
 * Returns DS_OK, DS_ERR_INPUT (bad k or counts), DS_ERR_MEMORY. */
int ds_mesh_create(ds_ctx *ctx, int k, int nnode, int nelem, const char *source, ds_mesh **m);

/* Free a mesh and everything it owns; accepts NULL or a pointer to NULL, leaves *m = NULL. */
void ds_mesh_destroy(ds_mesh **m);

/* (Re)build the topology (vertices, edges, orientation signs, adjacency) from m->x and m->elem.
 * Edge labels are carried over by their end nodes, so nodes and elements may be edited between builds as
 * long as the labelled edges still exist (element labels keep their element ids). Duplicated elements and
 * non-manifold edges are accepted here (ds_mesh_check rejects them).
 * Returns DS_OK; DS_ERR_INPUT naming the element when a node index is out of range, an element repeats a
 * corner node, a node is a corner of one element and an edge/interior node of another, or two elements share
 * an edge but not its edge nodes; also when a labelled edge no longer exists; DS_ERR_MEMORY. On failure the
 * topology and labels are left as they were. */
int ds_mesh_build(ds_ctx *ctx, ds_mesh *m);

/* How ds_mesh_orient chooses the side of components that are not closed surfaces. */
enum ds_mesh_orient_mode {
  DS_MESH_ORIENT_KEEP = 0,   /* keep the orientation of the (area-weighted) majority of the elements */
  DS_MESH_ORIENT_AWAY = 1,   /* normals point away from the point v on average: Σ (X_c - v)·n A >= 0 */
  DS_MESH_ORIENT_ALONG = 2   /* normals point along the direction v on average: Σ v·n A >= 0 */
};

/* Orient all elements consistently: within each connected component (elements connected through manifold
 * edges), neighbours traverse their common edge in opposite directions. A closed component (no boundary
 * edge) is made outward (positive enclosed volume); an open one is oriented by mode (v: the point or
 * direction for AWAY / ALONG, ignored for KEEP, may be NULL then). Flipping an element swaps θ¹ and θ²
 * (local vertices 1 and 2 and the node order accordingly). Rebuilds the topology.
 * [out] nflip (may be NULL): number of elements flipped.
 * Returns DS_OK; DS_ERR_INPUT if a component is not orientable (naming the edge and elements) or mode is
 * unknown; DS_ERR_MEMORY. */
int ds_mesh_orient(ds_ctx *ctx, ds_mesh *m, int mode, const double v[3], int *nflip);

/* Add a label (copied; items are sorted and duplicates removed).
 * [in] name unique within the mesh; dim DS_MESH_EDGES or DS_MESH_ELEMENTS; items[n] edge or element ids.
 * Returns DS_OK, DS_ERR_INPUT (name already used, bad dim, id out of range), DS_ERR_MEMORY. */
int ds_mesh_label_add(ds_ctx *ctx, ds_mesh *m, const char *name, int dim, int n, const int *items);

/* ---- queries ------------------------------------------------------------------------------- */

/* The label called name, or NULL if there is none. Borrowed. */
const ds_mesh_label *ds_mesh_label_find(const ds_mesh *m, const char *name);

/* All nodes of a label's edges (DS_MESH_EDGES: the k+1 nodes of each edge) or elements (DS_MESH_ELEMENTS:
 * all nloc nodes of each element), ascending and distinct.
 * [out] *nodes new array (ds_free(ctx, ...) by the caller), *n its length.
 * Returns DS_OK, DS_ERR_INPUT (NULL label), DS_ERR_MEMORY. */
int ds_mesh_label_nodes(ds_ctx *ctx, const ds_mesh *m, const ds_mesh_label *label, int *n, int **nodes);

/* Index of the node nearest to x[3] (Euclidean; the lowest index on ties), -1 if the mesh has no nodes. */
int ds_mesh_nearest_node(const ds_mesh *m, const double x[3]);

/* Edge id joining vertices v0 and v1 (either order), -1 if there is none. Needs the topology. */
int ds_mesh_edge_find(const ds_mesh *m, int v0, int v1);

/* Local node indices (into an element's nloc nodes) along local edge e (0..2), from v_e to v_{(e+1)%3},
 * both corners included: idx[k+1]. Returns 0, or -1 for bad k or e. */
int ds_mesh_edge_local_nodes(int k, int e, int *idx);

/* Reference coordinates of the nloc nodes of order k in the local (Gmsh) order: theta[2*a], theta[2*a+1].
 * Returns nloc, or -1 if k is not 1..4. theta may be NULL (only the count is returned). */
int ds_mesh_ref_nodes(int k, double *theta);

/* Element map and its first derivatives at θ: X[3] = X(θ), dX[0..2] = X_{,1}, dX[3..5] = X_{,2}
 * (dX may be NULL). Returns 0, or -1 for a bad element index. */
int ds_mesh_eval(const ds_mesh *m, int e, const double theta[2], double X[3], double dX[6]);

/* Write a one-line summary and the labels to the log at level DS_LOG_INFO. */
void ds_mesh_log_summary(ds_ctx *ctx, const ds_mesh *m);

/* ---- checks ------------------------------------------------------------------------------- */

/* Flags of ds_mesh_check_ex: one of the DS_MESH_CHECK_LABELS_* policies, optionally | DS_MESH_CHECK_TOPOLOGY. */
enum ds_mesh_check_flags {
  DS_MESH_CHECK_LABELS_WARN = 0,    /* unlabelled boundary edges: one warning with their count (default) */
  DS_MESH_CHECK_LABELS_ERROR = 1,   /* unlabelled boundary edges: DS_ERR_INPUT naming the first one */
  DS_MESH_CHECK_LABELS_IGNORE = 2,  /* unlabelled boundary edges: only counted */
  DS_MESH_CHECK_TOPOLOGY = 4        /* only duplicated elements and non-manifold edges (before ds_mesh_orient) */
};

/* Check a built mesh, in this order: duplicated elements (same corner vertices); non-manifold edges (more than
 * two elements); inconsistent orientation (neighbours traversing their common edge the same way); elements
 * whose Jacobian X_{,1}×X_{,2} is degenerate (below 1e-6 of the straight triangle's somewhere) or inverted
 * (its component along the corner triangle's normal is <= 0), evaluated at the nodes and at 4 interior points;
 * labels with ids out of range; boundary edges in no edge label (per flags).
 * The first problem found is reported as DS_ERR_INPUT, its message starting with m->source and naming the
 * element or edge index and its vertices' or the offending point's coordinates.
 * [out] n_unlabelled (may be NULL): number of boundary edges in no edge label.
 * Returns DS_OK, DS_ERR_INPUT, or DS_ERR_MEMORY (work arrays). */
int ds_mesh_check_ex(ds_ctx *ctx, const ds_mesh *m, int flags, int *n_unlabelled);

/* ds_mesh_check_ex with DS_MESH_CHECK_LABELS_WARN. */
int ds_mesh_check(ds_ctx *ctx, const ds_mesh *m);

/* ---- thickness offset (runtime/mesh/mesh_offset.c) ----------------------------------------------- */

/* Unit normals at the nodes, n[nnode][3]: the exact ones of the mesh's manifold when exact = 1 and it has
 * one, else the normalised sum of the unit element normals at the node (each element evaluated at its own
 * nodes, elements in order). Returns DS_OK or DS_ERR_INPUT (a node whose normal vanishes). */
int ds_mesh_node_normals(ds_ctx *ctx, const ds_mesh *m, int exact, double (*n)[3]);

/* The body X + xi n, |xi| <= t/2, of the midsurface with the node normals above (exact when known) must not
 * fold: its area factor mu(xi) (the shifter det(I - xi b) of the interpolated geometry) stays > 0 at the
 * nodes and 4 interior points of every element. [out] *mu_min (may be NULL): the smallest area factor found
 * (1 for a plane; a measure of how thick the shell is for its curvature). Returns DS_OK or DS_ERR_INPUT
 * naming the element, the point and the limit on t. */
int ds_mesh_check_offset(ds_ctx *ctx, const ds_mesh *m, double t, double *mu_min);

/* ---- generators (runtime/mesh/mesh_gen.c) -------------------------------------------------------- *
 * Nodes are placed on the exact surface at the images of each element's Lagrange points under the exact
 * parametrisation, so the isoparametric map interpolates the exact surface. Every boundary edge is labelled.
 * Node numbering is row-major on the parametric lattice (first index fastest). The result has passed
 * ds_mesh_check with DS_MESH_CHECK_LABELS_ERROR. */

/* How a structured cell (i, j) with corners SW, SE, NE, NW is split. */
enum ds_mesh_pattern {
  DS_MESH_DIAG_RIGHT = 0,      /* one diagonal SW-NE ("/"): triangles (SW,SE,NE), (SW,NE,NW) (default) */
  DS_MESH_DIAG_LEFT = 1,       /* one diagonal SE-NW ("\"): triangles (SW,SE,NW), (SE,NE,NW) */
  DS_MESH_DIAG_ALTERNATE = 2,  /* "/" where i+j is even, "\" where it is odd (union-jack pattern) */
  DS_MESH_DIAG_CROSSED = 3     /* both diagonals: 4 triangles around an extra vertex at the cell centre */
};

/* Flat rectangle [x0,x1]×[y0,y1] in the plane z = 0, nx × ny cells, each split by pattern, normal +z.
 * Labels "left" (x = x0), "right" (x = x1), "bottom" (y = y0), "top" (y = y1).
 * Returns DS_OK, DS_ERR_INPUT (k not 1..4, x1 <= x0, y1 <= y0, nx or ny < 1, bad pattern), DS_ERR_MEMORY. */
int ds_mesh_rectangle_ex(ds_ctx *ctx, int k, double x0, double x1, double y0, double y1, int nx, int ny,
                         int pattern, ds_mesh **m);
/* ds_mesh_rectangle_ex with DS_MESH_DIAG_RIGHT. */
int ds_mesh_rectangle(ds_ctx *ctx, int k, double x0, double x1, double y0, double y1, int nx, int ny,
                      ds_mesh **m);

/* Cylindrical arc: axis along z, midsurface radius R, straight edges at x = ±a (opening half-angle
 * Θ0 = asin(a/R), 0 < a <= R), apex line at (0, R, z), z in [0, h]. Nodes at (R sin Θ, R cos Θ, z) with Θ
 * uniform in [-Θ0, Θ0] (ntheta cells) and z uniform in [0, h] (nz cells); normal outward (away from the axis).
 * Labels "left" (x = -a, Θ = -Θ0), "right" (x = +a), "bottom" (z = 0), "top" (z = h).
 * Returns DS_OK, DS_ERR_INPUT (bad k, R <= 0, a not in (0, R], h <= 0, counts < 1, bad pattern), DS_ERR_MEMORY. */
int ds_mesh_arc_ex(ds_ctx *ctx, int k, double R, double a, double h, int ntheta, int nz, int pattern,
                   ds_mesh **m);
/* ds_mesh_arc_ex with DS_MESH_DIAG_RIGHT. */
int ds_mesh_arc(ds_ctx *ctx, int k, double R, double a, double h, int ntheta, int nz, ds_mesh **m);

/* Which part of the hemisphere z >= 0 (polar angle 0..π/2 from +z) ds_mesh_sphere makes; the value is the
 * number of octants. */
enum ds_mesh_sphere_part {
  DS_MESH_SPHERE_QUARTER = 1,  /* x >= 0, y >= 0: labels "symx" (x = 0), "symy" (y = 0), "base" (z = 0) */
  DS_MESH_SPHERE_HALF = 2,     /* y >= 0: labels "symy" (y = 0), "base" */
  DS_MESH_SPHERE_FULL = 4      /* the whole hemisphere: label "base" */
};

/* Part of the hemisphere of radius R centred at the origin, pole (0, 0, R), outward normal. Each octant is
 * the face of the octahedron with vertices R e_x, R e_y, R e_z (signs per octant) subdivided into n²
 * triangles (n element edges along each octant edge: a quarter of the base circle has n edges), mapped to
 * the sphere by P = Σ_i sin(π b_i / 2) v_i, X = R P / |P| (b_i the barycentric coordinates on the face,
 * v_i its unit vertices): smooth, symmetric, uniform in angle along the octant edges, exact on the planes
 * x = 0, y = 0, z = 0, no degenerate element at the pole.
 * Returns DS_OK, DS_ERR_INPUT (bad k, R <= 0, n < 1, bad part), DS_ERR_MEMORY. */
int ds_mesh_sphere(ds_ctx *ctx, int k, double R, int part, int n, ds_mesh **m);

/* ---- Gmsh reader (runtime/mesh/mesh_gmsh.c) ----------------------------------------------------- */

/* Trust and limits of one Gmsh read (the case keys mesh.trust_geo, mesh.time_limit, mesh.memory_limit,
 * mesh.file_limit). */
typedef struct ds_mesh_gmsh_limits {
  int trust_geo;     /* 1: a .geo may run commands and write files (SystemCall, Printf > file, Save, ...);
                        0: such a .geo is refused, and the Gmsh process cannot do it */
  double time_s;     /* wall-clock limit of the Gmsh process [s], > 0 */
  double memory_mb;  /* address-space limit of the Gmsh process [MB], 0 = none */
  double file_mb;    /* largest mesh file (and .geo include) read [MB], > 0 */
} ds_mesh_gmsh_limits;

#define DS_MESH_GMSH_TIME_S 300.0
#define DS_MESH_GMSH_MEMORY_MB 8192.0
#define DS_MESH_GMSH_FILE_MB 1024.0

/* The defaults: no trust, DS_MESH_GMSH_TIME_S, DS_MESH_GMSH_MEMORY_MB, DS_MESH_GMSH_FILE_MB. */
void ds_mesh_gmsh_limits_default(ds_mesh_gmsh_limits *lim);

/* Read a triangle mesh of order k with Gmsh 4.8: a ".msh" file (any version Gmsh reads) is loaded as is;
 * any other file (".geo", or CAD Gmsh can open) is meshed with Mesh.ElementOrder = k (nodes of curved
 * elements placed by Gmsh on the CAD). deshell does not link Gmsh: the read runs in the helper program
 * deshell-gmsh (next to the deshell binary, or $DESHELL_GMSH_HELPER), a separate process with a time and a
 * memory limit that dies with deshell and, unless lim->trust_geo, cannot start programs, write or delete
 * files or open network connections; its mesh comes back through a pipe and is validated here. A file that
 * crashes Gmsh, hangs it or exceeds a limit is reported as bad input naming the file and the limit's key.
 * Refused before Gmsh starts: a file that is not a regular file (a FIFO, a device such as /dev/zero, a
 * directory), one larger than lim->file_mb, and (unless lim->trust_geo) a .geo, or a .geo it Includes, that
 * uses SystemCall, System, NonBlockingSystemCall, OnelabRun, CreateDir, Print, Save, SendToServer or
 * Printf(...) > file, naming the file, line and command.
 * Node tags become contiguous indices (ascending tag order, only nodes used by triangles); element order is
 * Gmsh's; a node id or triangle id that appears twice in the file is refused. Physical groups of dimension 1
 * become edge labels, of dimension 2 element labels (regions), by their physical names (an unnamed group is
 * named by its tag number). Line elements of physical curves are matched to mesh edges by their end nodes.
 * Orientation is made consistent (ds_mesh_orient) and the mesh is checked (ds_mesh_check_ex); an unlabelled
 * boundary edge is reported with the Gmsh curves that have no physical name and how to give them one.
 * A .msh whose triangles are of lower order than k is raised by Gmsh when the mesh is flat (exact) or with
 * raise=linear; a curved one is refused with the ways to get order k (gmsh_session.c).
 * [in] path: the file; k: element order 1..4, or 0 = the order found in a .msh file (order 1 for others
 *      unless the file sets Mesh.ElementOrder);
 *      opts: NULL or "" or a list of key=value separated by ',' ';' or blanks:
 *        size=H             Mesh.MeshSizeMax = H (meshed files only)
 *        orient=keep|origin|+x|-x|+y|-y|+z|-z
 *                           side of open components (default keep: Gmsh's, by majority); closed
 *                           components are always outward
 *        unlabelled=error|warn|ignore
 *                           a boundary edge in no physical curve (default error)
 *        raise=flat|linear  a .msh of lower order than k: raised only when flat (default), or also when
 *                           curved, with straight-sided elements (linear)
 *        gmsh.NAME=VALUE    any Gmsh option (number if VALUE parses as one, else string), set after the
 *                           file is opened and before meshing, e.g. gmsh.Mesh.MeshSizeFactor=0.5
 *        set.NAME=VALUE     define the .geo number NAME = VALUE before the file is parsed (through a
 *                           temporary wrapper file that Includes it), e.g. set.R=10
 *      lim: trust and limits, NULL = ds_mesh_gmsh_limits_default.
 * [out] *m new mesh owned by the caller, NULL on failure; m->source = path.
 * Returns DS_OK; DS_ERR_INPUT with the file name and the entity for a missing, unreadable, refused or too
 * large file, a Gmsh crash, time or memory limit, a meshing failure, no triangles, an element of another
 * order or type, a physical curve that is not made of mesh edges, a boundary edge without a label, or any
 * ds_mesh_check failure; DS_ERR_LIBRARY if the helper cannot be found or started or Gmsh cannot be
 * initialised; DS_ERR_MEMORY. */
int ds_mesh_read_gmsh_ex(ds_ctx *ctx, const char *path, int k, const char *opts, const ds_mesh_gmsh_limits *lim,
                         ds_mesh **m);
/* ds_mesh_read_gmsh_ex with the default limits. */
int ds_mesh_read_gmsh(ds_ctx *ctx, const char *path, int k, const char *opts, ds_mesh **m);

/* Monitor quantities of a nodal displacement field (mesh_monitor.c): comp a displacement component of
 * enum ds_component (deshell.h, through core/ctx.h): DS_COMP_UX, _UY, _UZ, DS_COMP_UR (spherical radial
 * about the origin, u . X/|X|), DS_COMP_URHO (cylindrical radial about the z axis). */
/* comp of a displacement u[3] at the reference point X[3]. */
double ds_mesh_comp_value(const double X[3], const double u[3], int comp);
/* Mean (length-weighted, 4-point Gauss per edge on the P^k interpolation) and nodal maximum of comp of a
 * nodal displacement field u[3 nnode] of mesh over the edges of label (mean, vmax may be NULL). Returns
 * DS_OK or DS_ERR_INPUT (not an edge label, or an empty one). */
int ds_mesh_edge_integrals(ds_ctx *ctx, const ds_mesh *mesh, const double *u, const ds_mesh_label *label, int comp,
                           double *mean, double *vmax);
