#!/usr/bin/python3
"""cases/wrinkling_report.py: report of cases/wrinkling.ini runs (paper §5.2, Figs. 10-12): wrinkle
amplitude along the symmetry line x = 0 against voltage, out-of-plane profiles along that line, pictures
of the pattern, onset against the exact tension-field value, and the cost of each run.

Usage: cases/wrinkling_report.py --run NAME=OUTDIR[:T0,MU1,MU2] ... [--png DIR]
           [--profiles NAME] [--pattern NAME]
       cases/wrinkling_report.py --replot [--png DIR]   redraw amplitude.png and profiles.png from the CSVs
(runs with /usr/bin/python3 and Debian's python3-h5py, python3-matplotlib)
NAME is a membrane of the paper's Table 1 (VHB9473, VHB4905, VHB4910: their t0, mu1, mu2 are known) or
any name with :T0,MU1,MU2 [m, Pa, Pa]. Reads OUTDIR/history.csv, OUTDIR/solution.h5 and, if present, the
run's log OUTDIR.log (for the dof count). Writes into --png (default study/wrinkling):
  amplitude.png/.csv  max |u_z| along x = 0 against V for every run (Fig. 10), with V_w marked
  profiles.png/.csv   u_z along x = 0 at 2, 4, 6, 8, 10 kV for --profiles (default VHB4905; Fig. 11)
  pattern.png         u_z over the whole window (mirrored at x = 0) at 4 and 10 kV for --pattern (Fig. 12)
  summary.csv         per run: V_w, onset, last converged V, steps, cuts, Newton iterations, wall time, dofs
Onset: the first voltage level at which the crest along x = 0 (max u_z there; gravity alone pulls the
membrane down, so it is <= 0) rises above the plane by the gravity sag |u_z(0, 0)| at the end of the
gravity stage. V_w = t0 l3 sqrt((mu1 + mu2 lp1^2)(lp2^2 - l3^2)/eps), l3 = 1/(lp1 lp2).
"""
import argparse
import csv
import sys
import math
import os
import re

try:
    import h5py
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
    import matplotlib.tri as mtri  # noqa: E402
    import numpy as np  # noqa: E402
except ImportError as e:  # e.g. a pyenv python3 first on PATH
    sys.exit("%s: %s; run it with /usr/bin/python3 (Debian: python3-numpy, python3-h5py, python3-matplotlib)"
             % (sys.argv[0], e))

TABLE1 = {"VHB9473": (0.25e-3, 9000.0, 17810.0), "VHB4905": (0.50e-3, 8960.0, 19050.0),
          "VHB4910": (1.00e-3, 6830.0, 19270.0)}
LP1, LP2, EPS = 3.0, 0.6, 4.16e-11


def v_w(t0, mu1, mu2):
    l3 = 1.0 / (LP1 * LP2)
    return t0 * l3 * math.sqrt((mu1 + mu2 * LP1 ** 2) * (LP2 ** 2 - l3 ** 2) / EPS)


class Run:
    def __init__(self, spec):
        name, rest = spec.split("=", 1)
        self.name = name
        if ":" in rest:
            self.out, consts = rest.rsplit(":", 1)
            self.t0, self.mu1, self.mu2 = (float(v) for v in consts.split(","))
        else:
            self.out = rest
            self.t0, self.mu1, self.mu2 = TABLE1[name]
        self.Vw = v_w(self.t0, self.mu1, self.mu2)
        self.rows = list(csv.DictReader(open(os.path.join(self.out, "history.csv"))))
        self.h5 = h5py.File(os.path.join(self.out, "solution.h5"), "r")
        self.X = self.h5["mesh/geometry"][...]
        self.tri = self.h5["mesh/topology"][...][:, :3]
        self.line = np.where(np.abs(self.X[:, 0]) < 1e-9)[0]
        self.line = self.line[np.argsort(self.X[self.line, 1])]
        self.saved = {int(k[4:]) for k in self.h5.keys() if k.startswith("step")}
        self.dofs = None
        log = self.out.rstrip("/") + ".log"
        if os.path.exists(log):
            m = re.search(r"(\d+) global dofs \((\d+) free\)", open(log).read())
            if m:
                self.dofs = int(m.group(2))
        self.volt = [r for r in self.rows if int(float(r.get("stage", 3))) == 3]
        grav = [r for r in self.rows if int(float(r.get("stage", 0))) == 2]
        self.sag = abs(float(grav[-1]["uz_center"])) if grav else float("nan")

    def uz(self, step):
        return self.h5["step%d/displacement" % step][...][:, 2]

    def last_saved(self):
        """the last saved voltage-stage step and its voltage"""
        for r in reversed(self.volt):
            if int(r["step"]) in self.saved:
                return int(r["step"]), float(r["V"])
        return None, None

    def step_at(self, V):
        """the saved voltage-stage step at voltage V (1 V), or None"""
        for r in self.volt:
            if abs(float(r["V"]) - V) < 1.0 and int(r["step"]) in self.saved:
                return int(r["step"])
        return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--run", action="append", default=[])
    ap.add_argument("--replot", action="store_true", help="draw amplitude.png and profiles.png from the CSVs in --png")
    ap.add_argument("--png", default="study/wrinkling")
    ap.add_argument("--profiles", default="VHB4905")
    ap.add_argument("--pattern", default="VHB4905")
    a = ap.parse_args()
    os.makedirs(a.png, exist_ok=True)
    if a.replot:
        plot_amplitude(a.png, {name: v_w(*c) for name, c in TABLE1.items()})
        plot_profiles(a.png)
        return
    if not a.run:
        ap.error("--run NAME=OUTDIR is needed (or --replot)")
    runs = [Run(s) for s in a.run]
    # amplitude against voltage (Fig. 10)
    with open(os.path.join(a.png, "amplitude.csv"), "w") as fo:
        fo.write("membrane,step,V,max_abs_uz_symx,crest_uz_symx,trough_uz_symx\n")
        for r in runs:
            for row in r.volt:
                st = int(row["step"])
                if st not in r.saved:
                    continue
                w = r.uz(st)[r.line]
                fo.write("%s,%d,%.6g,%.9g,%.9g,%.9g\n" % (r.name, st, float(row["V"]), np.max(np.abs(w)), w.max(),
                                                          w.min()))
    plot_amplitude(a.png, {r.name: r.Vw for r in runs})
    # profiles (Fig. 11)
    rp = next((r for r in runs if r.name == a.profiles), None)
    if rp is not None:
        with open(os.path.join(a.png, "profiles.csv"), "w") as fo:
            fo.write("membrane,V,y_mm,uz_mm\n")
            levels = []
            for kV in (2, 4, 6, 8, 10):
                st = rp.step_at(1000.0 * kV)
                if st is None:
                    st, V = rp.last_saved()
                    print("%s: no converged step at %d kV; the last converged one is at %.0f V" % (rp.name, kV, V))
                    if st is not None and V > 1000.0 * (kV - 2):
                        levels.append((st, V))
                    break
                levels.append((st, 1000.0 * kV))
            for st, V in levels:
                w = rp.uz(st)[rp.line]
                y = rp.X[rp.line, 1]
                for q, v in zip(y, w):
                    fo.write("%s,%.6g,%.6g,%.9g\n" % (rp.name, V, q * 1e3, v * 1e3))
        plot_profiles(a.png)
    # pattern (Fig. 12)
    rq = next((r for r in runs if r.name == a.pattern), None)
    if rq is not None:
        pick = []
        for kV in (4, 10):
            st = rq.step_at(1000.0 * kV)
            if st is not None:
                pick.append(("%d kV" % kV, st))
            else:
                st, V = rq.last_saved()
                if st is not None and V > 1000.0 * kV / 2:
                    pick.append(("%.0f V (last converged; %d kV not reached)" % (V, kV), st))
        if pick:
            fig, axs = plt.subplots(len(pick), 1, figsize=(7.4, 3.3 * len(pick)), squeeze=False)
            X, T = rq.X, rq.tri
            xx = np.concatenate([X[:, 0], -X[:, 0]])
            yy = np.concatenate([X[:, 1], X[:, 1]])
            TT = np.vstack([T, T[:, ::-1] + len(X)])
            tr = mtri.Triangulation(xx * 1e3, yy * 1e3, TT)
            for (lab, st), ax in zip(pick, axs[:, 0]):
                w = rq.uz(st)
                ww = np.concatenate([w, w]) * 1e3
                lim = np.max(np.abs(ww))
                pc = ax.tripcolor(tr, ww, shading="gouraud", cmap="RdBu_r", vmin=-lim, vmax=lim)
                ax.set_aspect("equal")
                ax.set_title("%s at %s" % (rq.name, lab), fontsize=10)
                ax.set_xlabel("x [mm]")
                ax.set_ylabel("y [mm]")
                fig.colorbar(pc, ax=ax).set_label("u_z [mm]")
            fig.suptitle("Wrinkle pattern of the framed membrane (paper Fig. 12; mirrored at x = 0)")
            fig.tight_layout()
            fig.savefig(os.path.join(a.png, "pattern.png"), dpi=130)
    # summary
    with open(os.path.join(a.png, "summary.csv"), "w") as fo:
        fo.write("membrane,t0_mm,V_w,onset_V,onset_over_V_w,last_V,steps,voltage_steps,newton_its,wall_s,dofs_free\n")
        for r in runs:
            on = next((float(row["V"]) for row in r.volt if float(row["uzmax_symx"]) > r.sag), float("nan"))
            last = float(r.volt[-1]["V"]) if r.volt else float("nan")
            its = sum(int(float(row["newton_its"])) for row in r.rows)
            wall = sum(float(row["wall_s"]) for row in r.rows)
            fo.write("%s,%.4g,%.1f,%.0f,%.4f,%.1f,%d,%d,%d,%.0f,%s\n" % (
                r.name, r.t0 * 1e3, r.Vw, on, on / r.Vw, last, len(r.rows), len(r.volt), its, wall,
                r.dofs if r.dofs else ""))
            print("%s: V_w = %.0f V, onset (crest > sag %.3g mm) at %.0f V (%.4f V_w), last converged %.0f V, "
                  "%d steps (%d in the voltage stage), %d Newton iterations, %.0f s, %s free dofs" % (
                      r.name, r.Vw, r.sag * 1e3, on, on / r.Vw, last, len(r.rows), len(r.volt), its, wall,
                      r.dofs if r.dofs else "?"))


def plot_amplitude(png, vw):
    """amplitude.png from amplitude.csv: max |u_z| on x = 0 over V per membrane; vw: its V_w by name."""
    series = {}
    with open(os.path.join(png, "amplitude.csv")) as f:
        for r in csv.DictReader(f):
            series.setdefault(r["membrane"], []).append((float(r["V"]), float(r["max_abs_uz_symx"])))
    fig, ax = plt.subplots(figsize=(7, 4.4))
    for name, pts in series.items():
        ln, = ax.plot([p[0] / 1e3 for p in pts], [1e3 * p[1] for p in pts], ".-", ms=3, label=name)
        if name in vw:
            ax.axvline(vw[name] / 1e3, color=ln.get_color(), ls=":", lw=1, label="%s: V_w" % name)
    ax.set_xlabel("V [kV]")
    ax.set_ylabel("max |u_z| along x = 0 [mm]")
    ax.set_title("Wrinkle amplitude on the symmetry line (paper Fig. 10)\n"
                 "dotted: the tension-field onset V_w of each membrane", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(os.path.join(png, "amplitude.png"), dpi=130)
    plt.close(fig)
    print("wrote", os.path.join(png, "amplitude.png"))


def plot_profiles(png):
    """profiles.png from profiles.csv: u_z along x = 0 at each saved voltage level."""
    series = {}
    with open(os.path.join(png, "profiles.csv")) as f:
        for r in csv.DictReader(f):
            series.setdefault((r["membrane"], float(r["V"])), []).append((float(r["y_mm"]), float(r["uz_mm"])))
    if not series:
        return
    fig, ax = plt.subplots(figsize=(8.6, 4.4))
    levels = sorted(series)
    for i, (name, V) in enumerate(levels):
        last = i == len(levels) - 1 and abs(V / 1000.0 - round(V / 1000.0)) > 1e-9
        lab = "%.0f V (last converged)" % V if last else "%g kV" % (V / 1000.0)
        pts = series[(name, V)]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], label=lab)
    ax.set_xlabel("y [mm] (along the symmetry line x = 0)")
    ax.set_ylabel("u_z [mm]")
    ax.set_title("%s: out-of-plane displacement on the symmetry line (paper Fig. 11)" % levels[0][0], fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5), title="voltage", title_fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(png, "profiles.png"), dpi=130)
    plt.close(fig)
    print("wrote", os.path.join(png, "profiles.png"))


if __name__ == "__main__":
    main()
