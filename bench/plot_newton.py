#!/usr/bin/python3
"""bench/plot_newton.py: plot of bench/newton_bench's CSV: time per Newton iteration against free
(condensed) dofs, log-log, with the fitted exponent per scene and order, and where the time of the
largest mesh of each series goes.

Usage: /usr/bin/python3 bench/plot_newton.py [CSV=bench/results/newton_bench.csv] [PNG=<CSV>.png]
Needs matplotlib (Debian python3-matplotlib).
"""
import csv
import math
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
except ImportError as e:  # e.g. a pyenv python3 first on PATH
    sys.exit("%s: %s; run it with /usr/bin/python3 (Debian: python3-numpy, python3-h5py, python3-matplotlib)"
             % (sys.argv[0], e))


def fit(xs, ys):
    """least-squares c, p of y = c x^p in log-log"""
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    n = len(lx)
    mx, my = sum(lx) / n, sum(ly) / n
    sxx = sum((a - mx) ** 2 for a in lx)
    p = sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx if sxx > 0 else float("nan")
    return math.exp(my - p * mx), p


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "bench/results/newton_bench.csv"
    png = sys.argv[2] if len(sys.argv) > 2 else path.rsplit(".", 1)[0] + ".png"
    with open(path) as f:
        rows = list(csv.DictReader(f))
    series = {}
    for r in rows:
        series.setdefault((r["scene"], int(r["k"])), []).append(r)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 5.2))
    phases = [("kernel_s", "kernels"), ("element_s", "element (rest)"), ("condense_s", "condensation"),
              ("scatter_s", "global scatter"), ("factor_s", "factorisation"), ("solve_s", "solve"),
              ("backsub_s", "back-substitution")]
    labels, tops = [], []
    for i, ((scene, k), rs) in enumerate(sorted(series.items())):
        n = [float(r["nfree"]) for r in rs]
        t = [float(r["iteration_s"]) for r in rs]
        c, p = fit(n, t)
        line, = ax.loglog(n, t, "o-", label="%s k=%d: N^%.2f" % (scene, k, p))
        xs = [min(n), max(n)]
        ax.loglog(xs, [c * x ** p for x in xs], ":", color=line.get_color())
        # where the time of the largest mesh goes (serial phases; element excludes its kernel part)
        big = max(rs, key=lambda r: float(r["nfree"]))
        vals = {key: float(big[key]) for key, _ in phases}
        vals["element_s"] = max(vals["element_s"] - vals["kernel_s"], 0.0)
        y = 0.0
        for j, (key, name) in enumerate(phases):
            bx.bar(i, vals[key], bottom=y, color="C%d" % j, label=name if i == 0 else None)
            y += vals[key]
        tops.append(max(y, float(big["iteration_s"])))
        bx.plot([i], [float(big["iteration_s"])], "k_", markersize=30,
                label="Newton iteration (threaded)" if i == 0 else None)
        labels.append("%s k=%d\n%d dofs" % (scene, k, int(big["nfree"])))
    ref = sorted(float(r["nfree"]) for r in rows)
    ax.set_xlabel("free (condensed) dofs N")
    ax.set_ylabel("time per Newton iteration [s]")
    ax.set_title("Time per Newton iteration (median)\nassembly + factorisation + solve + recovery", fontsize=11)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", title="series: fitted exponent", title_fontsize=8)
    ax.set_xlim(ref[0] / 1.5, ref[-1] * 1.5)
    bx.set_xticks(range(len(labels)))
    bx.set_xticklabels(labels, fontsize=8)
    bx.set_ylabel("seconds (serial phases, medians)")
    bx.set_title("Largest mesh of each series: where the time goes\n(bars: serial phases; line: threaded iteration)",
                 fontsize=11)
    bx.set_ylim(0, 1.45 * max(tops))
    bx.legend(fontsize=8, ncol=2, loc="upper left")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print("wrote", png)


if __name__ == "__main__":
    main()
