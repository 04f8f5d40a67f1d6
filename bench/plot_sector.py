#!/usr/bin/python3
"""bench/plot_sector.py: plot of bench/sector_bench's CSV: relative error of the opening-angle change
of the plane-strain sector against the in-process run time (setup + load path, no output) of every
swept setting, coloured by (K, K_E), with the 1e-3 target and the reference costs of other models of the
same sector (a general-purpose 3D solid code 1.3-2 s, a 2D plane-strain model 0.1 s; the shell's target
0.01 s).

Usage: /usr/bin/python3 bench/plot_sector.py [CSV=bench/results/sector_bench.csv] [PNG=<CSV>.png]
"""
import csv
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
except ImportError as e:  # e.g. a pyenv python3 first on PATH
    sys.exit("%s: %s; run it with /usr/bin/python3 (Debian: python3-numpy, python3-h5py, python3-matplotlib)"
             % (sys.argv[0], e))


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "bench/results/sector_bench.csv"
    png = sys.argv[2] if len(sys.argv) > 2 else path.rsplit(".", 1)[0] + ".png"
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "0" and r["err_angle"] not in ("nan", "")]
    fig, ax = plt.subplots(figsize=(9.5, 5.5))
    groups = {}
    for r in rows:
        groups.setdefault((int(r["K"]), int(r["KE"])), []).append(r)
    marks = {1: "^", 2: "o", 3: "s"}
    for i, ((K, KE), rs) in enumerate(sorted(groups.items())):
        for k in (1, 2, 3):
            sel = [r for r in rs if int(r["k"]) == k]
            if not sel:
                continue
            t = [float(r["setup_s"]) + float(r["solve_s"]) for r in sel]
            e = [max(float(r["err_angle"]), 1e-12) for r in sel]
            ax.loglog(t, e, marks[k], color="C%d" % i, alpha=0.7, markersize=5,
                      label="K=%d K_E=%d k=%d" % (K, KE, k))
    ax.axhline(1e-3, color="k", lw=0.8, ls="--")
    for x, name in ((0.01, "target 0.01 s"), (0.1, "2D plane strain 0.1 s"), (1.3, "3D solid 1.3-2 s")):
        ax.axvline(x, color="grey", lw=0.8, ls=":")
        ax.text(x * 1.05, 2e-7, name, rotation=90, fontsize=8, color="grey")
    ax.set_xlabel("setup + load path [s] (in process, no output, 1 thread)")
    ax.set_ylabel("relative error of the opening-angle change")
    ax.set_title("Plane-strain sector at 25 kV: error of the shell against its run time")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7.5, loc="center left", bbox_to_anchor=(1.02, 0.5), title="terms, order", title_fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print("wrote", png)


if __name__ == "__main__":
    main()
