#!/usr/bin/env python3
"""cases/arc_study.py: the paper's cylindrical-arc study (§5.1, Figs. 7-9) and error against run time.

Usage:  python3 cases/arc_study.py [--bin build/deshell] [--out study/arc] [--quick]

Runs `deshell run` on cases/arc_planestrain.ini (plane strain: exact 3D from `deshell reference
sector`) and cases/arc.ini (the paper's free curved edges: its 3D rows come from the in-code 3D
counterpart, model.solid = 3d, computed by cases/solid_study.py into study/solid/arc_paths.csv), writes one
CSV per study into --out and, if matplotlib is installed (Debian: python3-matplotlib), a PNG next
to each CSV:
  fig7_paths.csv/png        ux_edge, uy_apex over V: shell coupled/uncoupled/constant (K=2), KL, 3D
  fig8_error_K.csv/png      relative error against exact 3D over V, K = 1..4, K_E = 1..3 (coupled)
  fig9_aspect.csv/png       displacements at V_max over a/R in {1, 0.8, 0.5, 0.25, 0.1}
  kinematics.csv            exact vs truncated kinematics at V_max
  error_time.csv/png        mesh size x order k x (K, K_E): DOFs, Newton iterations, solver wall time
                            (median of 3), error against 3D; cheapest settings per error level
  thickness.csv             t/R from 1e-1 to 1e-4 at normalised field 0.5: Newton iterations, error
                            (k = 2 on 31 and 62 cells, k = 3 on 62 cells)

The 3D reference values are those of the material midsurface R = R_mid (ux_edge_material,
uy_apex_material of `deshell reference sector`), which is what the shell's midsurface is; the
sector's geometric mid-thickness (a + b)/2 differs from it by O(t^2/R) and would put a floor of
about 5e-4 under every error.
"""
import argparse
import csv
import math
import os
import re
import shutil
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PS = os.path.join(HERE, "arc_planestrain.ini")
ARC = os.path.join(HERE, "arc.ini")


def run(binary, case, sets, tmp):
    """Run a scene; return (history rows, info dict from the log)."""
    cmd = [binary, "run", case, "--out", tmp]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("%s failed: %s" % (" ".join(cmd), p.stderr.strip().splitlines()[-1:]))
    with open(os.path.join(tmp, "history.csv")) as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    info = {}
    m = re.search(r"(\d+) global dofs \((\d+) free\), (\d+) local per element", p.stderr)
    if m:
        info["dofs"], info["free"], info["local_per_elem"] = (int(x) for x in m.groups())
    m = re.search(r": (\d+) elements of order", p.stderr)
    if m:
        info["elements"] = int(m.group(1))
    m = re.search(r"kernel: (\S+)", p.stderr)
    if m:
        info["kernel"] = m.group(1)
    info["wall"] = sum(r["wall_s"] for r in rows)
    info["newton"] = sum(r["newton_its"] for r in rows)
    return rows, info


def reference(binary, efield, V, R=0.02, t=0.001, a=0.01):
    cmd = [binary, "reference", "sector", "--set", "model.efield=" + efield, "--set", "load.V=%.17g" % V,
           "--set", "geometry.R=%.17g" % R, "--set", "geometry.t=%.17g" % t, "--set", "geometry.a=%.17g" % a]
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    out = {}
    for line in p.stdout.splitlines():
        if " = " in line:
            k, v = line.split(" = ", 1)
            try:
                out[k.strip()] = float(v)
            except ValueError:
                out[k.strip()] = v.strip()
    return out


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow(r)
    print("wrote", os.path.relpath(path, ROOT))


def relerr(x, ref):
    return abs(x - ref) / abs(ref) if ref != 0 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "deshell"))
    ap.add_argument("--out", default=os.path.join(ROOT, "study", "arc"))
    ap.add_argument("--quick", action="store_true", help="fewer meshes and repeats (smoke test)")
    ap.add_argument("--only", choices=["thickness", "fig7"], help="run only this study (needs nothing else)")
    ap.add_argument("--solid", default=os.path.join(ROOT, "study", "solid", "arc_paths.csv"),
                    help="3D rows of the free-edge arc (cases/solid_study.py), drawn in Fig. 7 if the file exists")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    tmp = os.path.join(args.out, "tmp_run")
    try:
        return studies(args, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def studies(args, tmp):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        plt = None
        print("matplotlib not installed (apt-get install python3-matplotlib): CSV only")
    b = args.bin
    if args.only == "thickness":
        return thickness_study(b, args.out, tmp)

    # ---- Fig. 7: load paths -------------------------------------------------------------------
    variants = [("coupled K=2", ["model.efield=coupled", "model.K=2", "model.KE=1"], "coupled"),
                ("uncoupled K=2", ["model.efield=uncoupled", "model.K=2"], "uncoupled"),
                ("constant K=2", ["model.efield=constant", "model.K=2"], "constant"),
                ("KL uncoupled", ["model.shell=kl", "model.efield=uncoupled"], None)]
    rows7 = []
    paths = {}
    for case_name, case in (("planestrain", PS), ("arc", ARC)):
        for label, sets, _ in variants:
            hist, _ = run(b, case, sets, tmp)
            paths[(case_name, label)] = hist
            for r in hist:
                rows7.append([case_name, label, r["V"], r["ux_edge"], r["uy_apex"]])
    Vs = [r["V"] for r in paths[("planestrain", "coupled K=2")]]
    refs = {}
    for ef in ("coupled", "uncoupled", "constant"):
        refs[ef] = [reference(b, ef, V) for V in Vs]
        for V, rf in zip(Vs, refs[ef]):
            rows7.append(["planestrain", "3D " + ef, V, rf["ux_edge_material"], rf["uy_apex_material"]])
    # the in-code 3D counterpart of the free-edge arc (model.solid = 3d), computed by cases/solid_study.py
    solid = {}
    if os.path.exists(args.solid):
        with open(args.solid) as f:
            for r in csv.DictReader(f):
                if r["model"].startswith("3d"):
                    solid.setdefault((r["efield"], r["model"]), []).append(r)
        for (ef, model), rs in sorted(solid.items()):
            for r in rs:
                rows7.append(["arc", "%s %s" % (model, ef), float(r["V"]), float(r["ux_edge"]), float(r["uy_apex"])])
    write_csv(os.path.join(args.out, "fig7_paths.csv"), ["case", "model", "V", "ux_edge", "uy_apex"], rows7)
    if plt:
        fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
        for (case_name, label), hist in paths.items():
            ls = "-" if case_name == "planestrain" else "--"
            for i, key in enumerate(("ux_edge", "uy_apex")):
                ax[i].plot([r["V"] / 1e3 for r in hist], [1e3 * r[key] for r in hist], ls,
                           label="%s (%s)" % (label, case_name))
        for ef, mk in (("coupled", "o"), ("uncoupled", "s"), ("constant", "^")):
            for i, key in enumerate(("ux_edge_material", "uy_apex_material")):
                ax[i].plot([V / 1e3 for V in Vs], [1e3 * r[key] for r in refs[ef]], mk, mfc="none",
                           label="3D %s (plane strain)" % ef)
        for (ef, model), rs in sorted(solid.items()):
            mk = {"coupled": "o", "uncoupled": "s", "constant": "^"}.get(ef, "x")
            for i, key in enumerate(("ux_edge", "uy_apex")):
                ax[i].plot([float(r["V"]) / 1e3 for r in rs], [1e3 * float(r[key]) for r in rs], mk, ms=7,
                           label="%s %s (arc, free edges)" % (model.replace("3d", "3D"), ef))
        for i, key in enumerate(("ux_edge [mm]", "uy_apex [mm]")):
            ax[i].set_xlabel("V [kV]")
            ax[i].set_ylabel(key)
            ax[i].grid(True, alpha=0.3)
        ax[1].legend(fontsize=6)
        fig.suptitle("Arc, Fig. 7 analogue (solid lines: plane strain with its exact 3D; dashed: the paper's "
                     "supports, free edges, with the in-code 3D counterpart%s)" % ("" if solid else " - not found"),
                     fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "fig7_paths.png"), dpi=130)
        plt.close(fig)

    if args.only == "fig7":
        return 0

    # ---- Fig. 8: error over V for K, K_E ------------------------------------------------------
    combos = [(1, 1), (2, 1), (2, 2), (3, 1), (3, 2), (4, 1), (4, 3)] if not args.quick else [(1, 1), (2, 1), (3, 2)]
    rows8 = []
    curves = {}
    for K, KE in combos:
        hist, _ = run(b, PS, ["model.K=%d" % K, "model.KE=%d" % KE, "model.nxi=%d" % (K + 4), "mesh.nx=16",
                              "model.order=3"], tmp)
        e = []
        for r, rf in zip(hist, refs["coupled"]):
            eu = relerr(r["ux_edge"], rf["ux_edge_material"])
            ev = relerr(r["uy_apex"], rf["uy_apex_material"])
            rows8.append([K, KE, r["V"], eu, ev])
            e.append(max(eu, ev))
        curves[(K, KE)] = e
    write_csv(os.path.join(args.out, "fig8_error_K.csv"), ["K", "KE", "V", "err_ux_edge", "err_uy_apex"], rows8)
    if plt:
        fig, ax = plt.subplots(figsize=(6, 4.2))
        for (K, KE), e in curves.items():
            ax.semilogy([V / 1e3 for V in Vs], e, label="K=%d, K_E=%d" % (K, KE))
        ax.set_xlabel("V [kV]")
        ax.set_ylabel("max rel. error vs exact 3D (ux_edge, uy_apex)")
        ax.set_title("Fig. 8 analogue: plane-strain arc, coupled field, 16 cells k=3", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "fig8_error_K.png"), dpi=130)
        plt.close(fig)

    # ---- Fig. 9: aspect ratio a/R -------------------------------------------------------------
    rows9 = []
    for aR in (1.0, 0.8, 0.5, 0.25, 0.1):
        a = aR * 0.02
        for label, sets, ef in variants:
            hist, _ = run(b, PS, sets + ["geometry.a=%.17g" % a], tmp)
            r = hist[-1]
            rf = reference(b, ef or "coupled", 25000.0, a=a)
            rows9.append([aR, label, r["ux_edge"], r["uy_apex"], rf["ux_edge_material"], rf["uy_apex_material"],
                          relerr(r["ux_edge"], rf["ux_edge_material"]), relerr(r["uy_apex"], rf["uy_apex_material"])])
    write_csv(os.path.join(args.out, "fig9_aspect.csv"),
              ["a_over_R", "model", "ux_edge", "uy_apex", "ux_edge_3D", "uy_apex_3D", "err_ux", "err_uy"], rows9)
    if plt:
        fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
        for label, _, _ in variants:
            pts = [r for r in rows9 if r[1] == label]
            ax[0].plot([p[0] for p in pts], [1e3 * p[2] for p in pts], "o-", label=label)
            ax[1].plot([p[0] for p in pts], [1e3 * p[3] for p in pts], "o-", label=label)
        pts = [r for r in rows9 if r[1] == "coupled K=2"]
        ax[0].plot([p[0] for p in pts], [1e3 * p[4] for p in pts], "kx", label="3D coupled")
        ax[1].plot([p[0] for p in pts], [1e3 * p[5] for p in pts], "kx", label="3D coupled")
        for i, key in enumerate(("ux_edge [mm] at 25 kV", "uy_apex [mm] at 25 kV")):
            ax[i].set_xlabel("a/R")
            ax[i].set_ylabel(key)
            ax[i].grid(True, alpha=0.3)
        ax[1].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "fig9_aspect.png"), dpi=130)
        plt.close(fig)

    # ---- exact vs truncated kinematics ---------------------------------------------------------
    rowsk = []
    for kin in ("exact", "truncated"):
        for label, sets, ef in variants[:3]:
            hist, _ = run(b, PS, sets + ["model.kinematics=" + kin], tmp)
            rf = refs[ef][-1]
            r = hist[-1]
            rowsk.append([kin, label, r["ux_edge"], r["uy_apex"], relerr(r["ux_edge"], rf["ux_edge_material"]),
                          relerr(r["uy_apex"], rf["uy_apex_material"])])
    write_csv(os.path.join(args.out, "kinematics.csv"),
              ["kinematics", "model", "ux_edge", "uy_apex", "err_ux", "err_uy"], rowsk)

    # ---- error against run time ---------------------------------------------------------------
    rowst = []
    meshes = (4, 8, 16, 32) if not args.quick else (4, 8)
    reps = 3 if not args.quick else 1
    rf = refs["coupled"][-1]
    for K, KE in ((2, 1), (3, 2)):
        for k in (1, 2, 3, 4):
            for nx in meshes:
                walls = []
                try:
                    for _ in range(reps):
                        hist, info = run(b, PS, ["model.K=%d" % K, "model.KE=%d" % KE, "model.order=%d" % k,
                                                 "mesh.nx=%d" % nx, "model.nxi=%d" % (K + 4)], tmp)
                        walls.append(info["wall"])
                except RuntimeError as e:
                    print("  k=%d cells=%d K=%d: %s" % (k, nx, K, e))
                    rowst.append([K, KE, k, nx, "", "", "", "", "", "failed"])
                    continue
                r = hist[-1]
                err = max(relerr(r["ux_edge"], rf["ux_edge_material"]), relerr(r["uy_apex"], rf["uy_apex_material"]))
                rowst.append([K, KE, k, nx, info["elements"], info["free"], info["elements"] * info["local_per_elem"],
                              int(info["newton"]), statistics.median(walls), err])
    write_csv(os.path.join(args.out, "error_time.csv"),
              ["K", "KE", "k", "cells", "elements", "global_dofs", "condensed_dofs", "newton_its",
               "solver_wall_s_median", "err_vs_3D"], rowst)
    best = []
    done = [r for r in rowst if r[9] != "failed"]
    for level in (1e-2, 1e-3, 1e-4):
        ok = [r for r in done if r[9] <= level]
        if ok:
            r = min(ok, key=lambda r: r[8])
            best.append([level, "K=%d KE=%d k=%d cells=%d" % (r[0], r[1], r[2], r[3]), r[5], r[8], r[9]])
        else:
            best.append([level, "none in the sweep", "", "", ""])
    write_csv(os.path.join(args.out, "error_time_best.csv"),
              ["target_error", "cheapest_setting", "global_dofs", "solver_wall_s", "error"], best)
    if plt:
        fig, ax = plt.subplots(figsize=(6.5, 4.5))
        for K, KE in ((2, 1), (3, 2)):
            for k in (1, 2, 3, 4):
                pts = [r for r in done if r[0] == K and r[1] == KE and r[2] == k]
                ax.loglog([p[8] for p in pts], [p[9] for p in pts], "o-" if K == 2 else "s--",
                          label="k=%d, K=%d, K_E=%d" % (k, K, KE))
        ax.set_xlabel("solver wall time of the load path [s] (median of %d)" % reps)
        ax.set_ylabel("max rel. error vs exact 3D")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
        ax.set_title("plane-strain arc at 25 kV: error against run time", fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "error_time.png"), dpi=130)
        plt.close(fig)

    thickness_study(b, args.out, tmp)


def thickness_study(b, outdir, tmp):
    """t/R from 1e-1 to 1e-4 at normalised field 0.5: Newton iterations per step, error vs 3D and the
    inertia of the tangent, for k = 2 on the default 31 cells and on 62, and k = 3 on 62 cells
    (discretisation error below the model's). A run that stops records the load factor it reached
    (a fold of the discrete path: the plane-strain state of the thin arc is crossed by bifurcations,
    which the mesh's imperfections turn into limit points; see the README)."""
    rowsth = []
    for order, nx in ((2, 31), (2, 62), (3, 62)):
        for tR in (1e-1, 1e-2, 1e-3, 1e-4):
            t = tR * 0.02
            V = 0.5 * t * math.sqrt(1e5 / 4e-11)
            rr = reference(b, "coupled", V, t=t)
            sets = ["geometry.t=%.17g" % t, "load.V=%.17g" % V, "model.order=%d" % order, "mesh.nx=%d" % nx]
            try:
                hist, info = run(b, PS, sets, tmp)
                status = "completed"
            except RuntimeError as e:
                print("  t/R = %g, k = %d, %d cells: %s" % (tR, order, nx, e))
                with open(os.path.join(tmp, "history.csv")) as f:
                    hist = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
                status = "stopped"
            r = hist[-1]
            its = [h["newton_its"] for h in hist]
            ok = status == "completed"
            rowsth.append([tR, order, nx, V, status, r["lambda"], min(its), max(its), statistics.mean(its),
                           max(h["neg_eig"] for h in hist),
                           relerr(r["ux_edge"], rr["ux_edge_material"]) if ok else "",
                           relerr(r["uy_apex"], rr["uy_apex_material"]) if ok else "", rr["omega"] - 1])
    write_csv(os.path.join(outdir, "thickness.csv"),
              ["t_over_R", "order", "nx", "V", "status", "lambda_reached", "newton_min", "newton_max", "newton_mean",
               "neg_eig_max", "err_ux", "err_uy", "omega_minus_1_3D"], rowsth)


if __name__ == "__main__":
    sys.exit(main())
