#!/usr/bin/python3
"""bench/dolfinx_sector.py: the plane-strain dielectric sector of cases/arc_planestrain.ini as a DOLFINx 0.5 Taylor-Hood 3D solid (for bench/side_bench.c; a benchmark, not a test).

The scene (FORMULATION.md section 1 and 8, the body deshell's own 3D solid builds for model.solid = 3d):
the cylindrical shell R = 20 mm, t = 1 mm, opening half-angle 30 degrees (a = 10 mm), height h = 10 mm as
the body A <= r <= B (A, B = R -/+ t/2), |Theta| <= Theta0, 0 <= z <= h, at x = r sin(Theta), y = r cos(Theta);
incompressible neo-Hooke mu = 1e5 Pa dielectric, eps = 4e-11 F/m, coupled field, potential lambda V on
r = A and 0 on r = B, V = 25 kV reached in --steps equal load steps. The density is deshell's
    Omega(F, E, p) = mu/2 (I1 - 3) - eps/2 J C^-1 : (E (x) E) - p (J - 1),   E = -Grad phi,
stationary in (u, p, phi) with Taylor-Hood P2 displacement, P1 pressure and P2 potential. Supports as in
the shell scene and in deshell's solid: the midsurface line (r = R) of the edge Theta = -Theta0 has
u_x = u_y = 0 (hinge), that of Theta = +Theta0 has u_y = 0 (roller), the faces z = 0, h have u_z = 0
(symmetry planes: plane strain).

Mesh: a structured tetrahedral box in (s, Theta, z), s = (r - A)/t, with --nr x --nt x --nz cells (6
tetrahedra per cell; deshell's solid on nx cells x layers has the same count for nt = nx, nr = layers,
nz = 1), mapped to the body with quadratic (P2) geometry: every P2 node is placed on the exact body, as
deshell's solid places its nodes. Quadrature degree 5 (deshell's solid: a 14-point degree-5 rule).
Newton (dolfinx.nls.petsc.NewtonSolver, residual criterion, rtol 1e-9 as deshell's default) with MUMPS LU.
The problem is solved in units that make every equation O(1): lengths in t, the potential in V, Omega in
mu (so the field term's factor is eps V^2 / (mu t^2) = 0.25). In SI units Gauss's law residual is ~1e-7
of the mechanical one and a relative residual test stops Newton before the potential has converged (the
result then lies between the coupled and the uncoupled solution).

Measured quantities, as deshell's monitors: ux_edge, the mean u_x of the midsurface line of the roller
edge (all its P2 nodes), and uy_apex, u_y at (0, R, h/2). Printed as one JSON line with the times of the
phases: import (Python modules), mesh, jit (form compilation; FFCx caches it in ~/.cache/fenics, so it
is the cached cost after the first run), solve (the load steps: assembly, factorisations, solves; process
CPU time of all threads and wall time).
Usage: dolfinx_sector.py [--nt 16] [--nr 2] [--nz 1] [--steps 1]
"""
import time

T0_WALL, T0_CPU = time.perf_counter(), time.process_time()
import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402

import numpy as np  # noqa: E402
import ufl  # noqa: E402
from mpi4py import MPI  # noqa: E402
from petsc4py import PETSc  # noqa: E402

import dolfinx  # noqa: E402
import dolfinx.fem.petsc  # noqa: E402,F401
import dolfinx.nls.petsc  # noqa: E402,F401
from dolfinx import fem, mesh  # noqa: E402

T_IMPORT = time.perf_counter() - T0_WALL

R_MID, T, A_HALF, H = 0.02, 0.001, 0.01, 0.01
MU, EPS, V0 = 1e5, 4e-11, 25000.0
THETA0 = math.asin(A_HALF / R_MID)
RA, RB = R_MID - T / 2, R_MID + T / 2


# the body and the field in units of t and V
RA_, RB_, RM_, H_ = RA / T, RB / T, R_MID / T, H / T
FIELD2 = EPS * V0 * V0 / (MU * T * T)


def build_mesh(nr, nt, nz):
    """The body (lengths in t) with P2 geometry: the P2 nodes of a parameter box, mapped onto the exact body."""
    box = mesh.create_box(MPI.COMM_SELF, [np.array([0.0, -1.0, 0.0]), np.array([1.0, 1.0, 1.0])], [nr, nt, nz],
                          mesh.CellType.tetrahedron)
    v2 = fem.FunctionSpace(box, ("Lagrange", 2))
    xp = v2.tabulate_dof_coordinates()
    cells = v2.dofmap.list.array.reshape(-1, 10).astype(np.int64)
    r = RA_ + xp[:, 0] * (RB_ - RA_)
    th = xp[:, 1] * THETA0
    x = np.column_stack([r * np.sin(th), r * np.cos(th), xp[:, 2] * H_])
    domain = ufl.Mesh(ufl.VectorElement("Lagrange", "tetrahedron", 2))
    return mesh.create_mesh(MPI.COMM_SELF, cells, x, domain)


def polar(x):
    return np.hypot(x[0], x[1]), np.arctan2(x[0], x[1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--nt", type=int, default=16)
    ap.add_argument("--nr", type=int, default=2)
    ap.add_argument("--nz", type=int, default=1)
    ap.add_argument("--steps", type=int, default=1)
    a = ap.parse_args()

    t = time.perf_counter()
    msh = build_mesh(a.nr, a.nt, a.nz)
    volume = msh.comm.allreduce(fem.assemble_scalar(fem.form(1.0 * ufl.dx(domain=msh))), op=MPI.SUM)
    t_mesh = time.perf_counter() - t

    t = time.perf_counter()
    cell = msh.ufl_cell()
    el = ufl.MixedElement([ufl.VectorElement("Lagrange", cell, 2), ufl.FiniteElement("Lagrange", cell, 1),
                           ufl.FiniteElement("Lagrange", cell, 2)])
    W = fem.FunctionSpace(msh, el)
    w = fem.Function(W)
    u, p, phi = ufl.split(w)
    F = ufl.Identity(3) + ufl.grad(u)
    C = F.T * F
    J = ufl.det(F)
    E = -ufl.grad(phi)
    omega = (ufl.tr(C) - 3) / 2 - FIELD2 / 2 * J * ufl.inner(ufl.inv(C) * E, E) - p * (J - 1)
    dx = ufl.dx(metadata={"quadrature_degree": 5})
    res = ufl.derivative(omega * dx, w, ufl.TestFunction(W))
    jac = ufl.derivative(res, w, ufl.TrialFunction(W))

    tol = 1e-9 * RM_
    fdim = msh.topology.dim - 1

    def sub_dofs(space, marker):
        vs, _ = space.collapse()
        return fem.locate_dofs_geometrical((space, vs), marker), vs

    def on_line(theta):
        def m(x):
            r, th = polar(x)
            return np.logical_and(np.abs(r - RM_) < tol, np.abs(th - theta) < 1e-9)
        return m

    bcs = []
    for comp, theta in ((0, -THETA0), (1, -THETA0), (1, THETA0)):
        sp = W.sub(0).sub(comp)
        dofs, vs = sub_dofs(sp, on_line(theta))
        if len(dofs[0]) == 0:
            sys.exit("dolfinx_sector: no node on a support line")
        f0 = fem.Function(vs)
        bcs.append(fem.dirichletbc(f0, dofs, sp))
    sz = W.sub(0).sub(2)
    dz, vz = sub_dofs(sz, lambda x: np.logical_or(np.abs(x[2]) < tol, np.abs(x[2] - H_) < tol))
    bcs.append(fem.dirichletbc(fem.Function(vz), dz, sz))
    sphi = W.sub(2)
    da, va = sub_dofs(sphi, lambda x: np.abs(polar(x)[0] - RA_) < tol)
    db, vb = sub_dofs(sphi, lambda x: np.abs(polar(x)[0] - RB_) < tol)
    phi_a = fem.Function(va)
    bcs.append(fem.dirichletbc(phi_a, da, sphi))
    bcs.append(fem.dirichletbc(fem.Function(vb), db, sphi))

    problem = dolfinx.fem.petsc.NonlinearProblem(res, w, bcs, J=jac)
    solver = dolfinx.nls.petsc.NewtonSolver(MPI.COMM_SELF, problem)
    solver.convergence_criterion = "residual"
    solver.rtol = 1e-9
    solver.atol = 1e-12
    solver.max_it = 25
    ksp = solver.krylov_solver
    opts = PETSc.Options()
    pre = ksp.getOptionsPrefix()
    opts[f"{pre}ksp_type"] = "preonly"
    opts[f"{pre}pc_type"] = "lu"
    opts[f"{pre}pc_factor_mat_solver_type"] = "mumps"
    ksp.setFromOptions()
    t_jit = time.perf_counter() - t

    # monitors: dofs of u_x on the roller line, u_y at the apex (0, R, h/2)
    ux_sp, ux_map = W.sub(0).sub(0).collapse()
    uy_sp, uy_map = W.sub(0).sub(1).collapse()
    edge = fem.locate_dofs_geometrical(ux_sp, on_line(THETA0))
    apex = fem.locate_dofs_geometrical(uy_sp, lambda x: np.logical_and(on_line(0.0)(x), np.abs(x[2] - H_ / 2) < tol))
    if len(edge) == 0 or len(apex) != 1:
        sys.exit("dolfinx_sector: no monitor node (apex nodes: %d)" % len(apex))

    c0, t = time.process_time(), time.perf_counter()
    newton = 0
    for step in range(1, a.steps + 1):
        phi_a.x.array[:] = step / a.steps
        n, converged = solver.solve(w)
        if not converged:
            sys.exit("dolfinx_sector: Newton did not converge at step %d" % step)
        newton += n
    w.x.scatter_forward()
    t_solve_cpu, t_solve = time.process_time() - c0, time.perf_counter() - t
    ux = T * float(np.mean(w.x.array[np.array(ux_map)[edge]]))
    uy = T * float(w.x.array[np.array(uy_map)[apex]][0])
    exact_volume = (RB_ * RB_ - RA_ * RA_) / 2 * 2 * THETA0 * H_
    print(json.dumps({"dolfinx": dolfinx.__version__, "nt": a.nt, "nr": a.nr, "nz": a.nz, "steps": a.steps,
                      "cells": msh.topology.index_map(3).size_local, "dofs": W.dofmap.index_map.size_local *
                      W.dofmap.index_map_bs, "newton": newton, "ux_edge": ux, "uy_apex": uy,
                      "volume_rel_err": abs(volume - exact_volume) / exact_volume, "import_s": T_IMPORT,
                      "mesh_s": t_mesh, "jit_s": t_jit, "solve_s": t_solve, "solve_cpu_s": t_solve_cpu,
                      "process_cpu_s": time.process_time() - T0_CPU}))


if __name__ == "__main__":
    main()
