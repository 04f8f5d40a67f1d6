#!/usr/bin/python3
"""cases/arc_study.py: the paper's cylindrical-arc study (§5.1, Figs. 7-9) and error against run time.

Usage:  cases/arc_study.py [--bin build/deshell] [--out study/arc] [--quick] [--only fig7|thickness]
        cases/arc_study.py --replot [--out study/arc]     redraw every PNG from the CSVs in --out
(the script runs with /usr/bin/python3, Debian's interpreter with python3-matplotlib)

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
    ap.add_argument("--replot", action="store_true", help="draw the figures from the CSVs in --out, run nothing")
    ap.add_argument("--solid", default=os.path.join(ROOT, "study", "solid", "arc_paths.csv"),
                    help="3D rows of the free-edge arc (cases/solid_study.py), drawn in Fig. 7 if the file exists")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    if args.replot:
        return replot(args.out)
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
        plot_fig7(plt, args.out)

    if args.only == "fig7":
        return 0

    # ---- Fig. 8: error over V for K, K_E ------------------------------------------------------
    combos = [(1, 1), (2, 1), (2, 2), (3, 1), (3, 2), (4, 1), (4, 3)] if not args.quick else [(1, 1), (2, 1), (3, 2)]
    rows8 = []
    for K, KE in combos:
        hist, _ = run(b, PS, ["model.K=%d" % K, "model.KE=%d" % KE, "model.nxi=%d" % (K + 4), "mesh.nx=16",
                              "model.order=3"], tmp)
        for r, rf in zip(hist, refs["coupled"]):
            eu = relerr(r["ux_edge"], rf["ux_edge_material"])
            ev = relerr(r["uy_apex"], rf["uy_apex_material"])
            rows8.append([K, KE, r["V"], eu, ev])
    write_csv(os.path.join(args.out, "fig8_error_K.csv"), ["K", "KE", "V", "err_ux_edge", "err_uy_apex"], rows8)
    if plt:
        plot_fig8(plt, args.out)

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
        plot_fig9(plt, args.out)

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
        plot_error_time(plt, args.out, reps)

    thickness_study(b, args.out, tmp)


def thickness_study(b, outdir, tmp):
    """t/R from 1e-1 to 1e-4 at normalised field 0.5: Newton iterations per step, error vs 3D and the
    inertia of the tangent, for k = 2 on the default 31 cells and on 62, and k = 3 on 62 cells
    (discretisation error below the model's). A run that stops records the load factor it reached
    (a fold of the discrete path: the plane-strain state of the thin arc is crossed by bifurcations,
    which the mesh's imperfections turn into limit points; see docs/studies.md)."""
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


# ---- figures, drawn from the CSVs (so --replot draws exactly what a run draws) ------------------------
MODEL_COLOUR = {"coupled": "C0", "uncoupled": "C1", "constant": "C2", "KL": "C3"}


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def colour(model):
    return MODEL_COLOUR.get(model.split()[0], MODEL_COLOUR.get(model.split()[-1], "k"))


def plot_fig7(plt, out):
    """ux_edge and uy_apex over V: the shell models on the plane-strain arc (solid) and on the paper's arc with
    free curved edges (dashed), the exact 3D plane-strain sector (open markers) and the in-code 3D
    counterpart of the free-edge arc (filled markers); one colour per field model, one legend below."""
    rows = read_rows(os.path.join(out, "fig7_paths.csv"))
    series = {}
    for r in rows:
        series.setdefault((r["case"], r["model"]), []).append(r)
    fig, ax = plt.subplots(1, 2, figsize=(11, 5.4))
    marks = {"coupled": "o", "uncoupled": "s", "constant": "^"}
    for (case, model), rs in series.items():
        V = [float(r["V"]) / 1e3 for r in rs]
        for i, key in enumerate(("ux_edge", "uy_apex")):
            y = [1e3 * float(r[key]) for r in rs]
            if model.startswith("3D "):          # exact plane-strain sector
                ef = model.split()[1]
                ax[i].plot(V, y, marks[ef], mfc="none", color=colour(ef), label="3D %s, plane strain (exact)" % ef)
            elif model.startswith("3d "):        # in-code 3D counterpart of the free-edge arc
                ef = model.split()[-1]
                nx, ny, layers = model.split()[1].split("x")
                ax[i].plot(V, y, marks[ef], ms=7, color=colour(ef),
                           label="3D %s, free edges (%s x %s cells, %s layers)" % (ef, nx, ny, layers))
            else:
                ax[i].plot(V, y, "-" if case == "planestrain" else "--", color=colour(model),
                           label="shell %s, %s" % (model, "plane strain" if case == "planestrain" else "free edges"))
    for i, key in enumerate(("ux_edge: horizontal displacement of the roller edge [mm]",
                             "uy_apex: vertical displacement of the apex [mm]")):
        ax[i].set_xlabel("V [kV]")
        ax[i].set_ylabel(key)
        ax[i].grid(True, alpha=0.3)
    fig.suptitle("Arc under voltage (paper Fig. 7): shell models against 3D, plane strain and free edges")
    handles, labels = ax[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=7.5, frameon=False)
    fig.tight_layout(rect=(0, 0.17, 1, 1))
    save(fig, plt, out, "fig7_paths.png")


def plot_fig8(plt, out):
    """max relative error against the exact 3D sector over V, one line per (K, K_E)."""
    curves = {}
    for r in read_rows(os.path.join(out, "fig8_error_K.csv")):
        curves.setdefault((int(r["K"]), int(r["KE"])), []).append(
            (float(r["V"]) / 1e3, max(float(r["err_ux_edge"]), float(r["err_uy_apex"]))))
    fig, ax = plt.subplots(figsize=(7.6, 4.4))
    for (K, KE), pts in curves.items():
        ax.semilogy([p[0] for p in pts], [p[1] for p in pts], label="K = %d, K_E = %d" % (K, KE))
    ax.set_xlabel("V [kV]")
    ax.set_ylabel("max relative error against 3D\n(ux_edge, uy_apex)")
    ax.set_title("Plane-strain arc, coupled field (paper Fig. 8): terms K of the thickness\n"
                 "stretch and K_E of the field, 16 cells k = 3", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5))
    fig.tight_layout()
    save(fig, plt, out, "fig8_error_K.png")


def plot_fig9(plt, out):
    """ux_edge and uy_apex at V_max over a/R, per model, with the 3D coupled sector."""
    rows = read_rows(os.path.join(out, "fig9_aspect.csv"))
    models = list(dict.fromkeys(r["model"] for r in rows))
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.6))
    for m in models:
        pts = [r for r in rows if r["model"] == m]
        for i, key in enumerate(("ux_edge", "uy_apex")):
            ax[i].plot([float(p["a_over_R"]) for p in pts], [1e3 * float(p[key]) for p in pts], "o-",
                       color=colour(m), label="shell " + m)
    pts = [r for r in rows if r["model"] == models[0]]
    for i, key in enumerate(("ux_edge_3D", "uy_apex_3D")):
        ax[i].plot([float(p["a_over_R"]) for p in pts], [1e3 * float(p[key]) for p in pts], "kx", ms=8,
                   label="3D %s (exact)" % models[0].split()[0])
        ax[i].set_xlabel("a/R (half-width of the arc over its radius)")
        ax[i].set_ylabel(key.replace("_3D", "") + " at 25 kV [mm]")
        ax[i].grid(True, alpha=0.3)
    fig.suptitle("Plane-strain arc at 25 kV over its opening (paper Fig. 9)")
    handles, labels = ax[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    save(fig, plt, out, "fig9_aspect.png")


def plot_error_time(plt, out, reps=3):
    """error at V_max against the solver's wall time of the load path, per order k and (K, K_E)."""
    rows = [r for r in read_rows(os.path.join(out, "error_time.csv")) if r["err_vs_3D"] != "failed"]
    fig, ax = plt.subplots(figsize=(8.2, 4.8))
    for K, KE in ((2, 1), (3, 2)):
        for k in (1, 2, 3, 4):
            pts = [r for r in rows if (int(r["K"]), int(r["KE"]), int(r["k"])) == (K, KE, k)]
            if pts:
                ax.loglog([float(p["solver_wall_s_median"]) for p in pts], [float(p["err_vs_3D"]) for p in pts],
                          "o-" if K == 2 else "s--", color="C%d" % (k - 1),
                          label="k = %d, K = %d, K_E = %d" % (k, K, KE))
    ax.set_xlabel("solver wall time of the 18-step load path [s] (median of %d)" % reps)
    ax.set_ylabel("max relative error against 3D")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5),
              title="order, terms\n(points: 4, 8, 16, 32 cells)", title_fontsize=8)
    ax.set_title("Plane-strain arc at 25 kV: error against run time", fontsize=10)
    fig.tight_layout()
    save(fig, plt, out, "error_time.png")


def save(fig, plt, out, name):
    path = os.path.join(out, name)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    print("wrote", os.path.relpath(path, ROOT))


def replot(out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plot_fig7(plt, out)
    for name, fn in (("fig8_error_K.csv", plot_fig8), ("fig9_aspect.csv", plot_fig9),
                     ("error_time.csv", plot_error_time)):
        if os.path.exists(os.path.join(out, name)):
            fn(plt, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
