#!/usr/bin/python3
"""cases/hemisphere_report.py: report of a cases/hemisphere.ini run: critical voltage and type,
wrinkle count, load paths, radial-displacement profiles and pictures of the pattern.

Usage: cases/hemisphere_report.py OUTDIR [--png DIR] [--t 0.0005 --mu 15000 --eps 4.144e-11]
Reads OUTDIR/history.csv and OUTDIR/solution.h5 (h5py, matplotlib: runs with /usr/bin/python3 and Debian's
python3-h5py, python3-matplotlib). Prints a summary and writes load_path.png, wrinkle_amplitude.png, profiles.png, pattern.png and
profiles.csv into --png (default OUTDIR).
The wrinkles are counted on the critical mode: sign changes / 2 of its radial component (2-degree
azimuth bins, mean removed) along the circle of polar angle where it varies most (60..88 deg).
"""
import argparse
import csv
import sys
import math
import os

try:
    import h5py
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
    import numpy as np  # noqa: E402
except ImportError as e:  # e.g. a pyenv python3 first on PATH
    sys.exit("%s: %s; run it with /usr/bin/python3 (Debian: python3-numpy, python3-h5py, python3-matplotlib)"
             % (sys.argv[0], e))


def ring(X, polar_deg, tol_deg):
    r = np.linalg.norm(X, axis=1)
    pol = np.degrees(np.arccos(np.clip(X[:, 2] / r, -1, 1)))
    az = np.degrees(np.arctan2(X[:, 1], X[:, 0]))
    sel = np.where(np.abs(pol - polar_deg) < tol_deg)[0]
    return sel[np.argsort(az[sel])], az


def radial(X, u):
    return np.sum(X * u, axis=1) / np.linalg.norm(X, axis=1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--png", default=None)
    ap.add_argument("--t", type=float, default=0.0005)
    ap.add_argument("--mu", type=float, default=15000.0)
    ap.add_argument("--eps", type=float, default=4.144e-11)
    a = ap.parse_args()
    png = a.png or a.out
    os.makedirs(png, exist_ok=True)
    rows = list(csv.DictReader(open(os.path.join(a.out, "history.csv"))))
    f = h5py.File(os.path.join(a.out, "solution.h5"), "r")
    X = f["mesh/geometry"][...]
    steps = sorted(int(k[4:]) for k in f.keys() if k.startswith("step"))
    norm = a.t ** -1 * math.sqrt(a.eps / a.mu)
    crit = [r for r in rows if int(float(r["critical"])) in (1, 2)]
    print("steps: %d, Newton iterations: %d, wall %.1f s" % (
        len(rows), sum(int(float(r["newton_its"])) for r in rows), sum(float(r["wall_s"]) for r in rows)))
    wr = None
    best = None
    if crit:
        c = crit[0]
        V = float(c["V"])
        kind = "limit point" if int(float(c["critical"])) == 1 else "bifurcation"
        g = f["step%d" % int(c["step"])]
        if "critical_mode" in g:
            phi = g["critical_mode"][...]
            # the ring of the strongest wrinkling: polar angle where the mode's radial component
            # varies most along the azimuth; binned by 2 degrees of azimuth, mean removed, waves =
            # sign changes / 2
            best = None
            for pol in np.arange(60.0, 89.0, 1.0):
                sel, az = ring(X, pol, 1.5)
                if len(sel) < 20:
                    continue
                pr = radial(X[sel], phi[sel])
                bins = np.clip((az[sel] / 2.0).astype(int), 0, 44)
                prof = np.array([pr[bins == b].mean() if np.any(bins == b) else np.nan for b in range(45)])
                prof = prof[~np.isnan(prof)]
                prof -= prof.mean()
                if best is None or prof.std() > best[1]:
                    best = (pol, prof.std(), prof)
            if best is not None:
                sg = np.sign(best[2])
                wr = int(np.sum(sg[1:] * sg[:-1] < 0)) / 2.0
                print("wrinkle ring: polar angle %.0f deg" % best[0])
        print("first instability: %s at V = %.1f V (normalised V/t sqrt(eps/mu) = %.4f), neg_eig %s; "
              "wrinkles per quarter (sign changes / 2 of the mode's radial component along the wrinkle ring): %s" % (
                  kind, V, V * norm, c["neg_eig"], "n/a" if wr is None else "%.1f" % wr))
    # load paths
    V = np.array([float(r["V"]) for r in rows])
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    style = {"ur_P1": dict(lw=3.5, alpha=0.5), "ur_P2": dict(ls="--"), "ur_pole": {}}  # P1, P2 coincide until the wrinkles
    for name in ("ur_P1", "ur_P2", "ur_pole"):
        if name in rows[0]:
            ax.plot(np.array([float(r[name]) for r in rows]) * 1e3, V, marker=".", label=name, **style[name])
    for i, c in enumerate(crit):
        ax.axhline(float(c["V"]), color="k", lw=0.6, ls="--", label="located critical point" if i == 0 else None)
    ax.set_xlabel("radial displacement u_r [mm]")
    ax.set_ylabel("V [V]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    ax.set_title("Clamped hemisphere: load paths at P1, P2 and the pole")
    fig.tight_layout()
    fig.savefig(os.path.join(png, "load_path.png"), dpi=120)
    # wrinkles along the ring (the critical mode's, else 84 degrees) at several voltages: the
    # non-axisymmetric part of u_r (u_r minus its quadratic fit in the polar angle over the band,
    # which removes the strong polar variation next to the clamp), binned by 2 degrees of azimuth
    pol0 = best[0] if crit and "critical_mode" in f["step%d" % int(crit[0]["step"])] and best is not None else 84.0
    sel, az = ring(X, pol0, 2.0)
    rr = np.linalg.norm(X[sel], axis=1)
    pols = np.degrees(np.arccos(np.clip(X[sel, 2] / rr, -1, 1)))
    A = np.vstack([np.ones_like(pols), pols - pol0, (pols - pol0) ** 2]).T
    bins = np.clip((az[sel] / 2.0).astype(int), 0, 44)
    centres = 2.0 * np.arange(45) + 1.0

    def wrinkles(u):
        ur = radial(X[sel], u[sel])
        coef, *_ = np.linalg.lstsq(A, ur, rcond=None)
        d = ur - A @ coef
        return np.array([d[bins == b].mean() if np.any(bins == b) else np.nan for b in range(45)]), coef[0]

    amp = []
    for st in steps:
        prof, _ = wrinkles(f["step%d/displacement" % st][...])
        amp.append(np.nanmax(prof) - np.nanmin(prof))
    Vs = np.array([float(rows[st - 1]["V"]) for st in steps])
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.plot(np.array(amp) * 1e3, Vs, ".-", label="saved steps")
    for i, c in enumerate(crit):
        ax.axhline(float(c["V"]), color="k", lw=0.6, ls="--", label="located critical point" if i == 0 else None)
    ax.set_xlabel("wrinkle height [mm]\n(peak to peak of the non-axisymmetric u_r at polar angle %.0f deg)" % pol0)
    ax.set_ylabel("V [V]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    ax.set_title("Clamped hemisphere: wrinkle growth along the path")
    fig.tight_layout()
    fig.savefig(os.path.join(png, "wrinkle_amplitude.png"), dpi=120)
    fig, ax = plt.subplots(figsize=(8.4, 4.4))
    pick = steps[:: max(1, len(steps) // 6)] + [steps[-1]]
    with open(os.path.join(png, "profiles.csv"), "w") as fo:
        fo.write("step,V,polar_deg,azimuth_deg,ur_axisymmetric,ur_wrinkle\n")
        for st in sorted(set(pick)):
            prof, base = wrinkles(f["step%d/displacement" % st][...])
            Vst = float(rows[st - 1]["V"]) if st - 1 < len(rows) else float("nan")
            ax.plot(centres, prof * 1e3, ".-", label="%.0f V (mean u_r %.2f mm)" % (Vst, base * 1e3))
            for q, w in zip(centres, prof):
                fo.write("%d,%.6g,%.6g,%.6g,%.9g,%.9g\n" % (st, Vst, pol0, q, base, w))
    last, _ = wrinkles(f["step%d/displacement" % steps[-1]][...])
    ok = ~np.isnan(last)
    sg = np.sign(last[ok])
    print("last step (V = %.1f V): wrinkle height %.3g mm at polar angle %.0f deg, %.1f waves per quarter; "
          "largest wrinkle height on the path %.3g mm" % (Vs[-1], (np.nanmax(last) - np.nanmin(last)) * 1e3, pol0,
                                                          np.sum(sg[1:] * sg[:-1] < 0) / 2.0, max(amp) * 1e3))
    ax.set_xlabel("azimuth [deg] (along the ring at polar angle %.0f deg)" % pol0)
    ax.set_ylabel("non-axisymmetric u_r [mm]")
    ax.set_title("Clamped hemisphere: wrinkles along the ring next to the clamp")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5), title="voltage", title_fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(png, "profiles.png"), dpi=120)
    # pattern: radial displacement of the last step and the critical mode on the surface
    conn = f["mesh/topology"][...][:, :3]
    fig = plt.figure(figsize=(11, 5))
    fields = [("last step", f["step%d/displacement" % steps[-1]][...])]
    if crit and "critical_mode" in f["step%d" % int(crit[0]["step"])]:
        fields.append(("critical mode", f["step%d/critical_mode" % int(crit[0]["step"])][...]))
    rall = np.linalg.norm(X, axis=1)
    pbin = np.round(np.degrees(np.arccos(np.clip(X[:, 2] / rall, -1, 1))) / 0.5).astype(int)
    for i, (title, u) in enumerate(fields):
        axx = fig.add_subplot(1, len(fields), i + 1, projection="3d")
        xs = X + (u if title == "last step" else 0)
        ur = radial(X, u)
        if title == "last step":
            # the wrinkles: u_r minus its mean over the nodes of the same polar angle (0.5 degree bins)
            mean = np.bincount(pbin, weights=ur) / np.maximum(np.bincount(pbin), 1)
            ur = ur - mean[pbin]
            title = "last step, %.0f V: wrinkles [mm]\n(u_r minus its mean at the same polar angle)" % float(rows[-1]["V"])
        tri = axx.plot_trisurf(xs[:, 0], xs[:, 1], xs[:, 2], triangles=conn, cmap="coolwarm", linewidth=0)
        scale = 1e3 if title.startswith("last step") else 1.0
        tri.set_array(scale * ur[conn].mean(axis=1))
        axx.set_title(title if title.startswith("last step") else "%s at the first instability:\nradial component" % title,
                      fontsize=10)
        axx.view_init(elev=25, azim=45)
        axx.set_xlabel("x [m]")
        axx.set_ylabel("y [m]")
        axx.tick_params(labelsize=7)
        cb = fig.colorbar(tri, ax=axx, shrink=0.6, pad=0.08)
        if scale == 1.0:
            cb.set_label("radial component (mode of arbitrary scale)")
    fig.suptitle("Clamped hemisphere: the wrinkle pattern (quarter model)")
    fig.tight_layout()
    fig.savefig(os.path.join(png, "pattern.png"), dpi=120)


if __name__ == "__main__":
    main()
