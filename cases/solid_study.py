#!/usr/bin/python3
"""cases/solid_study.py: the in-code 3D counterpart (model.solid = 3d) under refinement and next to the shell.

Usage:  python3 cases/solid_study.py [--bin build/deshell] [--out study/solid] [--quick]

Writes into --out:
  sector_refinement.csv  cases/arc_planestrain.ini in 3D, field variants coupled / uncoupled / constant,
                         (nx, layers) refined together; errors of ux_edge, uy_apex against the exact
                         plane-strain sector (`deshell reference sector`, material midsurface) and the
                         observed rates between successive meshes; DOFs, Newton iterations, wall time
  sphere_refinement.csv  cases/sphere_uniform.ini in 3D (free thick sphere, coupled) against the exact
                         thick sphere (r_mid from ds_reference_sphere_voltage via `deshell reference`
                         is not exposed on the CLI: the exact values are computed here from the same
                         closed form, see sphere_exact)
  arc_3d.csv             cases/arc.ini (the paper's supports, free curved edges) at V_max for the three
                         field variants: the 3D counterpart on refined meshes next to the shell (K = 2; the
                         constant field with K = 1), with DOFs and wall time
  arc_paths.csv/png      ux_edge, uy_apex over V on cases/arc.ini: shell and 3D (finest 3D mesh), the
                         in-code 3D rows of the paper's Fig. 7 comparison
--quick drops the finest meshes. Run time on 2 shared cores: about 15 min (--quick: 3 min).
"""
import argparse
import csv
import math
import os
import re
import shutil
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PS = os.path.join(HERE, "arc_planestrain.ini")
ARC = os.path.join(HERE, "arc.ini")
SPH = os.path.join(HERE, "sphere_uniform.ini")


def run(binary, case, sets, tmp, verbose=False):
    """Run a scene; return (last history row, dofs, wall time of the path from the summary line)."""
    cmd = [binary, "run", case, "--out", tmp] + (["-v"] if verbose else [])
    for s in sets:
        cmd += ["--set", s]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        raise RuntimeError("%s failed: %s" % (" ".join(cmd), p.stderr.strip().splitlines()[-1:]))
    with open(os.path.join(tmp, "history.csv")) as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    m = re.search(r"(\d+) dofs \((\d+) free\)", p.stderr) or re.search(r"(\d+) global dofs \((\d+) free\)", p.stderr)
    dofs = int(m.group(1)) if m else -1
    m = re.search(r"(\d+) local per element", p.stderr)
    nloc = int(m.group(1)) if m else 0
    m = re.search(r"mesh .*: (\d+) elements", p.stderr)
    nel = int(m.group(1)) if m else 0
    m = re.search(r"total ([0-9.]+) s", p.stderr)
    wall = float(m.group(1)) if m else float("nan")
    its = int(sum(r["newton_its"] for r in rows))
    run.rows = rows
    return rows[-1], dofs, nloc * nel, its, wall


def reference_sector(binary, efield):
    cmd = [binary, "reference", "sector", "--set", "model.efield=" + efield, "--set", "geometry.R=0.02",
           "--set", "geometry.t=0.001", "--set", "geometry.a=0.01", "--set", "load.V=25000",
           "--set", "material.mu=1e5", "--set", "material.eps=4e-11"]
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    vals = dict(re.findall(r"^(\w+) = (\S+)$", p.stdout, re.M))
    return float(vals["ux_edge_material"]), float(vals["uy_apex_material"])


def sphere_exact(R=0.02, t=0.001, V=15000.0, mu=1e5, eps=4e-11):
    """Free incompressible neo-Hookean thick sphere, electrodes on both faces (runtime/app/reference.h,
    ds_reference_sphere_voltage): V(r_mid) in closed form up to a quadrature, inverted by bisection."""
    A, B = R - t / 2, R + t / 2

    def volt(rm):
        a = (rm ** 3 - R ** 3 + A ** 3) ** (1 / 3)
        b = (B ** 3 + a ** 3 - A ** 3) ** (1 / 3)
        n = 400  # Gauss-Legendre would do; composite Simpson on a smooth integrand, 400 panels
        h = (b - a) / n
        s = 0.0
        for i in range(n + 1):
            r = a + i * h
            Rr = (r ** 3 - a ** 3 + A ** 3) ** (1 / 3)
            l = r / Rr
            f = 4 * (l ** 2 - l ** -4) * (mu / 2) / r
            s += f * (1 if i in (0, n) else 4 if i % 2 else 2)
        integral = s * h / 3
        den = eps * (a * b / (b - a)) ** 2 * (a ** -4 - b ** -4) / 2
        return math.sqrt(integral / den), a, b

    lo, hi = R, R * 1.001
    while volt(hi)[0] < V:
        lo, hi = hi, hi * 1.001
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if volt(mid)[0] < V else (lo, mid)
    rm = 0.5 * (lo + hi)
    _, a, b = volt(rm)
    return rm - R, (b - a) / t


def write(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([("%.6g" % x) if isinstance(x, float) else x for x in r])
    print("wrote", path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "deshell"))
    ap.add_argument("--out", default=os.path.join(ROOT, "study", "solid"))
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--only", choices=["sector", "sphere", "arc"], help="run only this part")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="solid_study_")
    out = os.path.join(tmp, "run")

    if args.only in (None, "sector"):
        sector_study(args, out)
    if args.only in (None, "sphere"):
        sphere_study(args, out)
    if args.only in (None, "arc"):
        arc_study(args, out)
    shutil.rmtree(tmp, ignore_errors=True)


def sector_study(args, out):
    levels = [(8, 1), (16, 2)] + ([] if args.quick else [(32, 4)])
    rows = []
    for ef in ("coupled", "uncoupled", "constant"):
        rux, ruy = reference_sector(args.bin, ef)
        prev = None
        for nx, nl in levels:
            last, dofs, _, its, wall = run(args.bin, PS, ["model.solid=3d", "model.efield=" + ef, "mesh.nx=%d" % nx,
                                                          "model.layers=%d" % nl, "solver.steps=6"], out)
            eux, euy = abs(last["ux_edge"] / rux - 1), abs(last["uy_apex"] / ruy - 1)
            rx = math.log2(prev[0] / eux) if prev else float("nan")
            ry = math.log2(prev[1] / euy) if prev else float("nan")
            rows.append([ef, nx, nl, dofs, its, wall, last["ux_edge"], rux, eux, rx, last["uy_apex"], ruy, euy, ry])
            print(ef, nx, nl, dofs, "err %.3e %.3e rates %.2f %.2f" % (eux, euy, rx, ry))
            prev = (eux, euy)
    write(os.path.join(args.out, "sector_refinement.csv"),
          ["efield", "nx", "layers", "dofs", "newton_its", "wall_s", "ux_edge", "ux_exact", "err_ux", "rate_ux",
           "uy_apex", "uy_exact", "err_uy", "rate_uy"], rows)



def sphere_study(args, out):
    ur, lam = sphere_exact()
    rows, prev = [], None
    for n, nl in [(3, 1), (6, 2)] + ([] if args.quick else [(12, 4)]):
        last, dofs, _, its, wall = run(args.bin, SPH, ["model.solid=3d", "mesh.n=%d" % n, "model.layers=%d" % nl], out)
        e = [abs(last["ur_pole"] / ur - 1), abs(last["ur_base"] / ur - 1), abs(last["lam_pole"] / lam - 1)]
        r = [math.log2(p / x) for p, x in zip(prev, e)] if prev else [float("nan")] * 3
        rows.append([n, nl, dofs, its, wall, last["ur_pole"], last["ur_base"], ur, e[0], r[0], e[1], r[1],
                     last["lam_pole"], lam, e[2], r[2]])
        print("sphere", n, nl, dofs, "err %.3e %.3e %.3e" % tuple(e))
        prev = e
    write(os.path.join(args.out, "sphere_refinement.csv"),
          ["n", "layers", "dofs", "newton_its", "wall_s", "ur_pole", "ur_base", "ur_exact", "err_ur_pole",
           "rate_ur_pole", "err_ur_base", "rate_ur_base", "lam_pole", "lam_exact", "err_lam", "rate_lam"], rows)



def arc_study(args, out):
    """The paper's arc (free curved edges): 3D next to the shell. The 3D paths use 6 load steps (the
    shell the case's 18): the values at V_max do not depend on the steps."""
    rows, paths = [], []
    meshes3d = [(8, 4, 2)] + ([] if args.quick else [(16, 8, 2)])
    for ef, K in (("coupled", 2), ("uncoupled", 2), ("constant", 1)):
        last, dofs, nloc, its, wall = run(args.bin, ARC, ["model.efield=" + ef, "model.K=%d" % K], out, verbose=True)
        rows.append([ef, "shell K=%d" % K, 8, 4, 0, dofs, nloc, its, wall, last["ux_edge"], last["uy_apex"],
                     last["lam_apex"]])
        paths += [[ef, "shell K=%d" % K, r["V"], r["ux_edge"], r["uy_apex"]] for r in run.rows]
        for nx, ny, nl in meshes3d:
            last, dofs, _, its, wall = run(args.bin, ARC, ["model.solid=3d", "model.efield=" + ef, "mesh.nx=%d" % nx,
                                                           "mesh.ny=%d" % ny, "model.layers=%d" % nl,
                                                           "solver.steps=6"], out)
            rows.append([ef, "3d", nx, ny, nl, dofs, 0, its, wall, last["ux_edge"], last["uy_apex"], last["lam_apex"]])
            if (nx, ny, nl) == meshes3d[-1]:
                paths += [[ef, "3d %dx%dx%d" % (nx, ny, nl), r["V"], r["ux_edge"], r["uy_apex"]] for r in run.rows]
        for r in rows[-1 - len(meshes3d):]:
            print("arc", r)
    write(os.path.join(args.out, "arc_3d.csv"),
          ["efield", "model", "nx", "ny", "layers", "dofs", "local_dofs", "newton_its", "wall_s", "ux_edge", "uy_apex",
           "lam_apex"], rows)
    write(os.path.join(args.out, "arc_paths.csv"), ["efield", "model", "V", "ux_edge", "uy_apex"], paths)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed (apt-get install python3-matplotlib): CSV only")
        return
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    colors = {"coupled": "C0", "uncoupled": "C1", "constant": "C2"}
    for ef in colors:
        for model in sorted({p[1] for p in paths if p[0] == ef}):
            pr = [p for p in paths if p[0] == ef and p[1] == model]
            ls = "o" if model.startswith("3d") else "-"
            for i in range(2):
                ax[i].plot([p[2] / 1e3 for p in pr], [1e3 * p[3 + i] for p in pr], ls, color=colors[ef],
                           mfc="none", label="%s, %s" % (ef, model))
    for i, key in enumerate(("ux_edge [mm]", "uy_apex [mm]")):
        ax[i].set_xlabel("V [kV]")
        ax[i].set_ylabel(key)
        ax[i].grid(True, alpha=0.3)
    ax[1].legend(fontsize=7)
    fig.suptitle("cases/arc.ini (paper supports, free curved edges): shell (lines) and in-code 3D (markers)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "arc_paths.png"), dpi=130)
    plt.close(fig)
    print("wrote", os.path.join(args.out, "arc_paths.png"))


if __name__ == "__main__":
    main()
