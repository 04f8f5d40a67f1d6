#!/usr/bin/env python3
"""cases/wrinkling_report.py: report of cases/wrinkling.ini runs (paper §5.2, Figs. 10-12): wrinkle
amplitude along the symmetry line x = 0 against voltage, out-of-plane profiles along that line, pictures
of the pattern, onset against the exact tension-field value, and the cost of each run.

Usage: /usr/bin/python3 cases/wrinkling_report.py --run NAME=OUTDIR[:T0,MU1,MU2] ... [--png DIR]
           [--profiles NAME] [--pattern NAME]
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
import math
import os
import re

import h5py
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.tri as mtri  # noqa: E402
import numpy as np  # noqa: E402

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
    ap.add_argument("--run", action="append", required=True)
    ap.add_argument("--png", default="study/wrinkling")
    ap.add_argument("--profiles", default="VHB4905")
    ap.add_argument("--pattern", default="VHB4905")
    a = ap.parse_args()
    os.makedirs(a.png, exist_ok=True)
    runs = [Run(s) for s in a.run]
    # amplitude against voltage (Fig. 10)
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    with open(os.path.join(a.png, "amplitude.csv"), "w") as fo:
        fo.write("membrane,step,V,max_abs_uz_symx,crest_uz_symx,trough_uz_symx\n")
        for r in runs:
            V, A = [], []
            for row in r.volt:
                st = int(row["step"])
                if st not in r.saved:
                    continue
                w = r.uz(st)[r.line]
                V.append(float(row["V"]))
                A.append(np.max(np.abs(w)))
                fo.write("%s,%d,%.6g,%.9g,%.9g,%.9g\n" % (r.name, st, V[-1], A[-1], w.max(), w.min()))
            ln, = ax.plot(np.array(V) / 1e3, np.array(A) * 1e3, ".-", ms=3, label=r.name)
            ax.axvline(r.Vw / 1e3, color=ln.get_color(), ls=":", lw=1)
    ax.set_xlabel("V [kV]  (dotted: tension-field onset V_w)")
    ax.set_ylabel("max |u_z| along x = 0 [mm]")
    ax.set_title("wrinkle amplitude on the symmetry line (paper Fig. 10)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(a.png, "amplitude.png"), dpi=130)
    # profiles (Fig. 11)
    rp = next((r for r in runs if r.name == a.profiles), None)
    if rp is not None:
        fig, ax = plt.subplots(figsize=(6.5, 4.2))
        with open(os.path.join(a.png, "profiles.csv"), "w") as fo:
            fo.write("membrane,V,y_mm,uz_mm\n")
            levels = []
            for kV in (2, 4, 6, 8, 10):
                st = rp.step_at(1000.0 * kV)
                if st is None:
                    st, V = rp.last_saved()
                    print("%s: no converged step at %d kV; the last converged one is at %.0f V" % (rp.name, kV, V))
                    if st is not None and V > 1000.0 * (kV - 2):
                        levels.append((st, V, "%.0f V (last converged; %d kV not reached)" % (V, kV)))
                    break
                levels.append((st, 1000.0 * kV, "%d kV" % kV))
            for st, V, lab in levels:
                w = rp.uz(st)[rp.line]
                y = rp.X[rp.line, 1]
                ax.plot(y * 1e3, w * 1e3, label=lab)
                for q, v in zip(y, w):
                    fo.write("%s,%.6g,%.6g,%.9g\n" % (rp.name, V, q * 1e3, v * 1e3))
        ax.set_xlabel("y [mm] (x = 0)")
        ax.set_ylabel("u_z [mm]")
        ax.set_title("%s: out-of-plane displacement on the symmetry line (Fig. 11)" % rp.name)
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(a.png, "profiles.png"), dpi=130)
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
            fig, axs = plt.subplots(len(pick), 1, figsize=(7, 3.2 * len(pick)), squeeze=False)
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
                ax.set_title("%s at %s: u_z [mm]" % (rq.name, lab))
                ax.set_xlabel("x [mm]")
                ax.set_ylabel("y [mm]")
                fig.colorbar(pc, ax=ax)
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


if __name__ == "__main__":
    main()
