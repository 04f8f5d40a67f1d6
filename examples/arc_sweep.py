#!/usr/bin/python3
"""examples/arc_sweep.py: the arc study's sweep over the opening a/R (docs/studies.md, Fig. 9) through the
Python package: the plane-strain arc (cases/arc_planestrain.ini) at 25 kV for a/R = 1, 0.8, 0.5, 0.25, 0.1
with the coupled, uncoupled and constant field (K = 2) and the Kirchhoff-Love shell, against the exact 3D
solution of the sector (`deshell reference sector`).

    PYTHONPATH=build/python /usr/bin/python3 examples/arc_sweep.py [--out DIR] [--processes 2]
        [--variants coupled uncoupled constant kl] [--aspect 1 0.8 0.5 0.25 0.1] [--check]

Writes DIR/fig9_aspect.csv (the columns of study/arc/fig9_aspect.csv) and DIR/fig9_aspect.png, and prints
how far the shell's displacements are from the committed study/arc/fig9_aspect.csv (cases/arc_study.py
runs the same scenes through the executable). --check runs every point again with `deshell run` and exits
with 1 unless the histories agree bit for bit. 20 runs of 18 load steps: about 1 min on 2 cores.

Written as cells (# %%) to be stepped through in an editor or a notebook.
"""
# %% set-up
import argparse
import csv
import os
import subprocess
import sys

import deshell

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CASE = os.path.join(ROOT, "cases", "arc_planestrain.ini")
R, V = 0.02, 25000.0
VARIANTS = {  # label, keys, the 3D reference's field
    "coupled": ("coupled K=2", {"model.efield": "coupled", "model.K": 2, "model.KE": 1}, "coupled"),
    "uncoupled": ("uncoupled K=2", {"model.efield": "uncoupled", "model.K": 2}, "uncoupled"),
    "constant": ("constant K=2", {"model.efield": "constant", "model.K": 2}, "constant"),
    "kl": ("KL uncoupled", {"model.shell": "kl", "model.efield": "uncoupled"}, "coupled"),
}


def reference(binary, efield, a):
    """Exact 3D plane-strain sector (`deshell reference sector`): the displacements of the material
    midsurface, which is what the shell's midsurface is."""
    cmd = [binary, "reference", "sector", "--set", "model.efield=" + efield, "--set", "load.V=%.17g" % V,
           "--set", "geometry.R=%.17g" % R, "--set", "geometry.t=0.001", "--set", "geometry.a=%.17g" % a]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    vals = dict(line.split(" = ", 1) for line in out.splitlines() if " = " in line)
    return float(vals["ux_edge_material"]), float(vals["uy_apex_material"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/arc_sweep")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--variants", nargs="+", choices=list(VARIANTS), default=list(VARIANTS))
    ap.add_argument("--aspect", nargs="+", type=float, default=[1.0, 0.8, 0.5, 0.25, 0.1])
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "deshell"), help="for the 3D reference")
    ap.add_argument("--check", action="store_true", help="compare every run with `deshell run`, bit for bit")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    # %% the sweeps: one per model, over the half-width a = (a/R) R of the arc, several runs at a time
    a_values = [aR * R for aR in args.aspect]
    runs = {}
    for v in args.variants:
        label, keys, _ = VARIANTS[v]
        runs[v] = deshell.sweep(CASE, {"geometry.a": a_values}, set=keys, processes=args.processes,
                                out=os.path.join(args.out, v))
        for r in runs[v]:
            if not r.ok:
                sys.exit("%s, a = %g: %s" % (label, r.params["geometry.a"], r.message))
        print("%-14s %d runs, %d Newton iterations" % (label, len(runs[v]), sum(r["newton_its"].sum() for r in runs[v])))

    # %% the table: displacements at 25 kV against the exact 3D sector
    rows = []
    for v in args.variants:
        label, _, ef = VARIANTS[v]
        for aR, r in zip(args.aspect, runs[v]):
            ux, uy = r["ux_edge"][-1], r["uy_apex"][-1]
            ux3, uy3 = reference(args.bin, ef, aR * R)
            rows.append([aR, label, ux, uy, ux3, uy3, abs(ux - ux3) / abs(ux3), abs(uy - uy3) / abs(uy3)])
    path = os.path.join(args.out, "fig9_aspect.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["a_over_R", "model", "ux_edge", "uy_apex", "ux_edge_3D", "uy_apex_3D", "err_ux", "err_uy"])
        w.writerows(rows)
    print("wrote", path)
    print("%-6s %-14s %12s %12s %10s %10s" % ("a/R", "model", "ux_edge [mm]", "uy_apex [mm]", "err ux", "err uy"))
    for row in rows:
        print("%-6g %-14s %12.6f %12.6f %10.2e %10.2e" % (row[0], row[1], 1e3 * row[2], 1e3 * row[3], row[6], row[7]))

    # %% the figure (Fig. 9)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.6))
    for v in args.variants:
        label = VARIANTS[v][0]
        pts = [row for row in rows if row[1] == label]
        for i in (0, 1):
            ax[i].plot([p[0] for p in pts], [1e3 * p[2 + i] for p in pts], "o-", label=label)
    ref = [row for row in rows if row[1] == VARIANTS[args.variants[0]][0]]
    for i in (0, 1):
        ax[i].plot([p[0] for p in ref], [1e3 * p[4 + i] for p in ref], "kx", ms=8,
                   label="3D (%s field)" % VARIANTS[args.variants[0]][2])
        ax[i].set_xlabel("a/R (half-width of the arc over its radius)")
        ax[i].set_ylabel(("ux_edge", "uy_apex")[i] + " at 25 kV [mm]")
        ax[i].grid(True, alpha=0.3)
    fig.suptitle("Plane-strain arc at 25 kV over its opening: shell models and exact 3D")
    handles, labels = ax[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    png = os.path.join(args.out, "fig9_aspect.png")
    fig.savefig(png, dpi=130)
    print("wrote", png)

    # %% how far from the committed study (cases/arc_study.py, the same runs through the executable)
    study_csv = os.path.join(ROOT, "study", "arc", "fig9_aspect.csv")
    if os.path.exists(study_csv):
        with open(study_csv) as f:
            study = {(float(r["a_over_R"]), r["model"]): r for r in csv.DictReader(f)}
        diffs = [abs(row[j] - float(study[(row[0], row[1])][key])) / abs(float(study[(row[0], row[1])][key]))
                 for row in rows if (row[0], row[1]) in study for j, key in ((2, "ux_edge"), (3, "uy_apex"))]
        if diffs:
            print("largest relative difference to study/arc/fig9_aspect.csv: %.3g" % max(diffs))

    # %% --check: every run of the package against `deshell run` with the same keys, bit for bit
    if args.check:
        import tempfile

        bad = 0
        with tempfile.TemporaryDirectory() as tmp:
            for v in args.variants:
                for r in runs[v]:
                    keys = dict(VARIANTS[v][1], **r.params)
                    cmd = [args.bin, "run", CASE, "-q", "--out", tmp]
                    for k, x in keys.items():
                        cmd += ["--set", "%s=%s" % (k, x)]
                    subprocess.run(cmd, check=True)
                    exe = deshell.load(tmp)
                    for col in ("lambda", "ux_edge", "uy_apex", "newton_its"):
                        if exe[col].tolist() != r[col].tolist():
                            bad += 1
                            print("differs from deshell run: %s, %s, column %s" % (v, r.params, col))
        print("--check: %s" % ("every run as deshell run's" if not bad else "%d differences" % bad))
        if bad:
            sys.exit(1)


if __name__ == "__main__":
    main()
