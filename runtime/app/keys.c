/* runtime/app/keys.c: the table of every scene key (type and one line of help) that `deshell run` reads;
 * the parser checks a scene against it and `deshell help run` prints it. Law constants
 * (material.<name>) are added from the kernel registry by the parser.
 */
#include "app/case_impl.h"

static const ds_keyspec KEYS[] = {
    {"mesh.generator", DS_KEY_CHOICE, "rectangle | arc | sphere | file (default rectangle)"},
    {"mesh.file", DS_KEY_STRING, "Gmsh .msh or .geo file (generator = file), relative to the case file"},
    {"mesh.nx", DS_KEY_INT, "cells along x / theta (rectangle, arc)"},
    {"mesh.ny", DS_KEY_INT, "cells along y / z (rectangle, arc)"},
    {"mesh.n", DS_KEY_INT, "element edges along a quarter circle (sphere)"},
    {"mesh.part", DS_KEY_CHOICE, "quarter | half | full hemisphere (sphere)"},
    {"mesh.pattern", DS_KEY_CHOICE, "right | left | alternate | crossed cell split"},
    {"mesh.size", DS_KEY_DOUBLE, "Gmsh Mesh.MeshSizeMax for .geo files [m]"},
    {"mesh.options", DS_KEY_STRING, "extra reader options (see ds_mesh_read_gmsh)"},
    {"mesh.trust_geo", DS_KEY_BOOL, "let a .geo run commands and write files (SystemCall, Printf > file, Save, ...; "
                                    "default false: such a .geo is refused)"},
    {"mesh.time_limit", DS_KEY_DOUBLE, "wall-clock limit of reading or meshing mesh.file with Gmsh [s] (default 300)"},
    {"mesh.memory_limit", DS_KEY_DOUBLE, "memory (address space) limit of the Gmsh process [MB] (default 8192; 0: "
                                         "none)"},
    {"mesh.file_limit", DS_KEY_DOUBLE, "largest mesh.file (and file it includes) read [MB] (default 1024)"},
    {"geometry.t", DS_KEY_DOUBLE, "reference thickness [m]"},
    {"geometry.R", DS_KEY_DOUBLE, "radius of the arc / sphere midsurface [m]"},
    {"geometry.a", DS_KEY_DOUBLE, "half chord of the arc [m]"},
    {"geometry.h", DS_KEY_DOUBLE, "height of the arc along z [m]"},
    {"geometry.lx", DS_KEY_DOUBLE, "rectangle length along x [m]"},
    {"geometry.ly", DS_KEY_DOUBLE, "rectangle width along y [m]"},
    {"geometry.x0", DS_KEY_DOUBLE, "rectangle origin x [m] (default 0)"},
    {"geometry.y0", DS_KEY_DOUBLE, "rectangle origin y [m] (default 0)"},
    {"material.law", DS_KEY_CHOICE, "a generated law (deshell kernels: law_*) or koiter; its constants are "
                                    "material.<name> (neohooke: mu; mooneyrivlin: mu1, mu2; arrudaboyce: mu, N; "
                                    "gent: mu, Jm)"},
    {"material.E", DS_KEY_DOUBLE, "Young's modulus of the Koiter law [Pa]"},
    {"material.nu", DS_KEY_DOUBLE, "Poisson's ratio of the Koiter law"},
    {"material.eps", DS_KEY_DOUBLE, "permittivity [F/m] (default 4e-11)"},
    {"material.density", DS_KEY_DOUBLE, "mass density [kg/m^3]"},
    {"material.prestretch", DS_KEY_DOUBLE_LIST, "pre-stretch lp1, lp2 along prestretch_dir and its in-plane normal"},
    {"material.prestretch_dir", DS_KEY_DOUBLE_LIST, "pre-stretch direction d1 (default 1,0,0)"},
    {"model.shell", DS_KEY_CHOICE, "hhj (3D-stretch shell or Koiter) | kl (Kirchhoff-Love comparison model)"},
    {"model.K", DS_KEY_INT, "terms of the thickness stretch and pressure expansions (default 2)"},
    {"model.KE", DS_KEY_INT, "terms of the coupled field expansion (default 1)"},
    {"model.efield", DS_KEY_CHOICE, "none | constant | uncoupled | uncoupled_linear | coupled"},
    {"model.kinematics", DS_KEY_CHOICE, "exact | truncated"},
    {"model.membrane", DS_KEY_CHOICE, "regge | plain"},
    {"model.edge_measure", DS_KEY_CHOICE, "weighted | plain"},
    {"model.nxi", DS_KEY_INT, "thickness Gauss points (default K + 3)"},
    {"model.order", DS_KEY_INT, "element order k (1..4, default 2)"},
    {"model.qdeg", DS_KEY_INT, "triangle quadrature degree (default 2k + 2)"},
    {"model.solid", DS_KEY_CHOICE, "shell (default) | 3d: run the 3D counterpart of the scene instead (the body "
                                   "X + xi n, |xi| <= t/2, of the k = 2 shell mesh in Taylor-Hood tetrahedra, "
                                   "runtime/solid/solid.h); supports act on the midsurface line"},
    {"model.layers", DS_KEY_INT, "3d: element layers through the thickness (default 2)"},
    {"model.general", DS_KEY_STRING, "lean specialisations to switch off, comma-separated (default none): flat "
                                     "(curved kernel with b = 0 on a flat mesh), nofield (field kernel with E3 = 0 "
                                     "when no voltage is applied), efield (the uncoupled field formula on a flat "
                                     "mesh instead of the equal constant field), prestretch (pre-stretch kernel "
                                     "with F_p = I, flat meshes); results agree with the lean run to round-off"},
    {"bc.*.type", DS_KEY_CHOICE, "clamped | simple | symmetry | fix | free"},
    {"bc.*.label", DS_KEY_STRING, "edge label the condition acts on"},
    {"bc.*.point", DS_KEY_DOUBLE_LIST, "point constraint at the nearest node: x, y, z [m]"},
    {"bc.*.axis", DS_KEY_CHOICE, "x | y | z: normal of the symmetry plane"},
    {"bc.*.ux", DS_KEY_DOUBLE, "prescribed u_x per unit load factor [m] (fix)"},
    {"bc.*.uy", DS_KEY_DOUBLE, "prescribed u_y [m] (fix)"},
    {"bc.*.uz", DS_KEY_DOUBLE, "prescribed u_z [m] (fix)"},
    {"bc.*.alpha", DS_KEY_CHOICE, "free | fixed: the edge rotation (fix)"},
    {"load.V", DS_KEY_DOUBLE, "voltage at load factor 1 [V] (all elements)"},
    {"load.pressure", DS_KEY_DOUBLE, "follower pressure on the midsurface at load factor 1 [Pa] (all elements; "
                                     "along the element normal)"},
    {"load.gravity", DS_KEY_DOUBLE_LIST, "gravity vector gx, gy, gz [m/s^2] (mass rho t / det F_p)"},
    {"load.stages", DS_KEY_STRING, "load groups applied one after another, comma-separated; each stage ramps its "
                                   "group with lambda 0 -> 1 while the earlier ones stay applied: prestretch (no load: "
                                   "one step to the equilibrium of the pre-stretched reference), gravity, forces "
                                   "([force.*]; prescribed displacements ramp with the first stage), voltage (load.V, "
                                   "[voltage.*]); every load of the scene must be in a stage (default: all at once)"},
    {"load.stage_steps", DS_KEY_DOUBLE_LIST, "solver.steps of each stage (default solver.steps; prestretch: 1)"},
    {"force.*.type", DS_KEY_CHOICE, "point | edge | moment | surface"},
    {"force.*.label", DS_KEY_STRING, "edge label (edge, moment)"},
    {"force.*.point", DS_KEY_DOUBLE_LIST, "point of a point force [m]"},
    {"force.*.value", DS_KEY_DOUBLE_LIST, "force [N], line force [N/m], surface load [N/m^2] (3 comps) or moment [N]"},
    {"voltage.*.label", DS_KEY_STRING, "element region label"},
    {"voltage.*.V", DS_KEY_DOUBLE, "voltage of the region at load factor 1 [V]"},
    {"solver.steps", DS_KEY_INT, "load levels (default 10)"},
    {"solver.lambda", DS_KEY_DOUBLE, "final load factor (default 1)"},
    {"solver.rtol", DS_KEY_DOUBLE, "relative residual tolerance (default 1e-9)"},
    {"solver.atol", DS_KEY_DOUBLE, "absolute residual [N] below which a step is accepted early if the energy of the "
                                 "next correction is below rtol^2 of the step's too, or nothing drives the step (default 1e-13)"},
    {"solver.xtol", DS_KEY_DOUBLE, "relative increment tolerance (default 1e-9)"},
    {"solver.maxit", DS_KEY_INT, "Newton iterations per step (default 25)"},
    {"solver.max_cuts", DS_KEY_INT, "successive step halvings before giving up (default 10)"},
    {"solver.max_total_cuts", DS_KEY_INT, "step halvings in the whole run before giving up (default 200; 0: no limit)"},
    {"solver.method", DS_KEY_CHOICE, "load (load control with step cutting) | crisfield (arc-length, spherical "
                                     "constraint) | riks (arc-length, linearised constraint) | transient (time "
                                     "integration, [time]; docs/time.md)"},
    {"solver.max_steps", DS_KEY_INT, "arc-length: steps before giving up (default 500)"},
    {"solver.psi", DS_KEY_DOUBLE, "arc-length: load weight of the constraint [m] (default: from the first step)"},
    {"solver.rot_scale", DS_KEY_DOUBLE, "arc-length: length that makes edge rotations displacements [m] (default: model size)"},
    {"solver.target_its", DS_KEY_INT, "Newton iterations the step adaptation aims for (default 5; load control: a cut step grows back while a step takes at most this many)"},
    {"solver.ds_max", DS_KEY_DOUBLE, "arc-length: largest arc length as a multiple of the first (default 4)"},
    {"solver.inertia", DS_KEY_BOOL, "negative eigenvalues of the tangent after every step (history neg_eig; default on)"},
    {"solver.locate", DS_KEY_BOOL, "locate critical points where the inertia changes (default on for crisfield and "
                                   "riks, off for load)"},
    {"solver.locate_tol", DS_KEY_DOUBLE, "relative load tolerance of the location (default 1e-6)"},
    {"solver.branch", DS_KEY_CHOICE, "off | plus | minus: switch to the bifurcated branch u_c +- tau phi at the first "
                                     "bifurcation (arc-length; default off)"},
    {"solver.branch_tau", DS_KEY_DOUBLE, "branch perturbation length tau [m] (default: the current arc length)"},
    {"solver.stop_monitor", DS_KEY_STRING, "monitor whose crossing of stop_value completes the path"},
    {"solver.stop_value", DS_KEY_DOUBLE, "value of stop_monitor that completes the path"},
    {"solver.stop_critical", DS_KEY_INT, "N: the N-th located critical point of the path (of the load stage) completes "
                                         "it (on = 1; default off = 0)"},
    {"solver.threads", DS_KEY_INT, "threads of the element loop (default 0: OMP_NUM_THREADS or all cores, at most one per 64 elements); results "
                                   "are bitwise independent of it"},
    {"monitor.*.type", DS_KEY_CHOICE, "point | edge_mean | edge_max"},
    {"monitor.*.label", DS_KEY_STRING, "edge label (edge_mean, edge_max)"},
    {"monitor.*.point", DS_KEY_DOUBLE_LIST, "reference point (point) [m]"},
    {"monitor.*.comp", DS_KEY_CHOICE, "ux | uy | uz | ur (spherical radial) | urho (cylindrical radial) | lam"},
    {"monitor.*.scale", DS_KEY_DOUBLE, "the monitor is offset + scale * value (default 1)"},
    {"monitor.*.offset", DS_KEY_DOUBLE, "see scale (default 0)"},
    /* time (docs/time.md) */
    {"viscous.*.law", DS_KEY_CHOICE, "neohooke | mooneyrivlin: a viscous branch Psi_b(C C_v^-1) of the material "
                                     "(default neohooke)"},
    {"viscous.*.mu", DS_KEY_DOUBLE, "shear modulus of a neo-Hooke branch [Pa]"},
    {"viscous.*.mu1", DS_KEY_DOUBLE, "first modulus of a Mooney-Rivlin branch [Pa]"},
    {"viscous.*.mu2", DS_KEY_DOUBLE, "second modulus of a Mooney-Rivlin branch [Pa]"},
    {"viscous.*.tau", DS_KEY_DOUBLE, "relaxation time of the branch [s] (viscosity tau (mu1 + mu2))"},
    {"time.internal", DS_KEY_CHOICE, "euler | trapezoidal: update of the branches' internal variables (default "
                                     "trapezoidal, second order)"},
    {"time.end", DS_KEY_DOUBLE, "final time [s] (solver.method = transient)"},
    {"time.dt", DS_KEY_DOUBLE, "first time step, every step without time.adapt [s] (default end / 100)"},
    {"time.dt_min", DS_KEY_DOUBLE, "smallest time step [s] (default 1e-9 end)"},
    {"time.dt_max", DS_KEY_DOUBLE, "largest time step [s] (default end)"},
    {"time.adapt", DS_KEY_BOOL, "adaptive steps from the Newton count and a local error estimate (default on)"},
    {"time.tol", DS_KEY_DOUBLE, "local error tolerance of the adaptive steps, relative to the model size (default 1e-4)"},
    {"time.max_steps", DS_KEY_INT, "time steps before giving up (default 100000)"},
    {"time.inertia", DS_KEY_BOOL, "dynamics with the consistent midsurface mass rho t / det F_p (material.density; "
                                  "default off: quasi-static)"},
    {"time.integrator", DS_KEY_CHOICE, "newmark (average acceleration, default) | galpha (generalised-alpha, "
                                       "time.rho_inf)"},
    {"time.rho_inf", DS_KEY_DOUBLE, "generalised-alpha spectral radius at infinite frequency, 0..1 (default 0.8)"},
    {"time.refresh_angle", DS_KEY_DOUBLE, "refresh the averaged edge normals only after one has turned by this "
                                          "[rad] (default 0.1 with inertia: an undamped run conserves its energy "
                                          "between refreshes; 0: at every step, the path solver's rule)"},
    {"time.inertia_check", DS_KEY_BOOL, "negative eigenvalues of the tangent after every time step (default off)"},
    {"time.initial", DS_KEY_CHOICE, "static (the equilibrium at time.initial_level first; default without inertia) | "
                                    "rest (the current state at rest; default with inertia)"},
    {"time.initial_level", DS_KEY_DOUBLE, "load factor of the static initial state (default lambda(0))"},
    {"time.load", DS_KEY_CHOICE, "the load factor lambda(t) of the time-dependent loads: step | ramp | sine | table "
                                 "(default step)"},
    {"time.level", DS_KEY_DOUBLE, "step and ramp: lambda reached (default 1)"},
    {"time.ramp", DS_KEY_DOUBLE, "ramp: lambda = level t / ramp up to t = ramp, then held [s]"},
    {"time.frequency", DS_KEY_DOUBLE, "sine: lambda = offset + amplitude sin(2 pi frequency t) [Hz]"},
    {"time.amplitude", DS_KEY_DOUBLE, "sine: amplitude (default 1)"},
    {"time.offset", DS_KEY_DOUBLE, "sine: offset (default 0)"},
    {"time.table", DS_KEY_STRING, "table: file of rows 't, lambda' (linear between them, constant outside), relative "
                                  "to the case file"},
    {"output.every", DS_KEY_INT, "save fields every n-th load level (default 1; 0: last only); sub-steps after a "
                                 "cut, critical points and the last step are always saved"},
    {"output.verbose", DS_KEY_BOOL, "log every Newton iteration"},
    {"output.checkpoint", DS_KEY_BOOL, "write the solver state to restart.bin after every step, for deshell run --restart "
                                       "(default on)"},
};

const ds_keyspec *ds_case_keys(int *n)
{
  *n = (int)(sizeof KEYS / sizeof KEYS[0]);
  return KEYS;
}