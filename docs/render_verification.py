#!/usr/bin/python3
"""docs/render_verification.py: render the measured-figure tables of docs/verification.md from the
results files the tests write (build/results/<test>.tsv, format in tests/testutil.h).

    ctest --test-dir build                       # every test writes build/results/<test>.tsv
    /usr/bin/python3 docs/render_verification.py build/results [build-asan/results]

The first results folder gives the tables; every further folder (another build, e.g. Debug+ASan) is
checked too, and the summary lists each build's worst margin per test. The tables go between the
markers <!-- results: TEST --> and <!-- end results --> of docs/verification.md (the summary between
<!-- results: summary --> and its end marker); the prose around them is left as it is. The script
fails (exit 1) when a results file is incomplete (the test did not finish) or records a failure, when
a test has results but no section in the document or a section has no results, or, with --check,
when the document would change.

    --margins   print, for every test and figure column, the smallest margin over all builds
                (limit / value for upper bounds, value / limit for lower bounds)
    --check     do not write; exit 1 if docs/verification.md is not what the results give
    --out PATH  write the rendered page to PATH (docs/verification.md stays as it is): checks a build's
                results (complete, within their limits, every test documented) without changing the page
"""
import argparse
import collections
import math
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DOC = os.path.join(HERE, "verification.md")


class Results:
    def __init__(self, path):
        self.path = path
        self.test = os.path.splitext(os.path.basename(path))[0]
        self.build = "unknown"
        self.figs = []  # (row, col, value, cmp, limit, ok)
        self.failures = None
        self.mtime = os.path.getmtime(path)
        with open(path) as f:
            for line in f:
                p = line.rstrip("\n").split("\t")
                if p[0] == "#test":
                    self.test = p[1]
                elif p[0] == "#build":
                    self.build = p[1]
                elif p[0] == "#end":
                    self.failures = int(p[2])
                elif p[0] == "fig" and len(p) == 7:
                    self.figs.append((p[1], p[2], float(p[3]), p[4], float(p[5]), p[6] == "1"))
                else:
                    raise SystemExit(f"{path}: malformed line: {line!r}")

    def problems(self):
        out = []
        if self.failures is None:
            out.append("incomplete (the test did not finish)")
        elif self.failures:
            out.append(f"{self.failures} failure(s)")
        bad = [f for f in self.figs if not f[5]]
        if bad:
            out.append(f"{len(bad)} figure(s) outside their limits, e.g. {bad[0][0]}: {bad[0][1]} = {bad[0][2]:.3e}")
        return out


def load(folder):
    res = {}
    for name in sorted(os.listdir(folder)):
        if name.endswith(".tsv"):
            r = Results(os.path.join(folder, name))
            res[r.test] = r
    return res


def margin(value, cmp, limit):
    """how far the value is inside its limit (>= 1 inside); None when undefined"""
    if cmp in ("<", "<="):
        if value == 0:
            return math.inf
        return limit / value if value > 0 and limit > 0 else None
    if cmp in (">", ">="):
        return value / limit if limit > 0 and value > 0 else None
    return None


def fmt(v):
    if isinstance(v, float) and v.is_integer() and abs(v) < 1e6:
        return "%d" % v
    if v == 0:
        return "0"
    if math.isinf(v) or math.isnan(v):
        return str(v)
    if 1e-3 <= abs(v) < 1e4:
        return "%.4g" % v
    m, e = ("%.2e" % v).split("e")
    return "%se%d" % (m, int(e))


def cmp_sym(c):
    return {"<": "<", "<=": "≤", ">": ">", ">=": "≥", "==": "="}.get(c, c)


def table(r):
    """the figures of one test as Markdown tables: one line per row, one column per figure; rows with the
    same set of figure columns share a table (in the order the test recorded them)"""
    rows = list(collections.OrderedDict.fromkeys(f[0] for f in r.figs))
    cell = {(f[0], f[1]): f for f in r.figs}
    colsof = collections.OrderedDict()
    for f in r.figs:
        colsof.setdefault(f[0], [])
        if f[1] not in colsof[f[0]]:
            colsof[f[0]].append(f[1])
    groups = collections.OrderedDict()
    for rw in rows:
        groups.setdefault(tuple(colsof[rw]), []).append(rw)
    out = []
    for cols, grows in groups.items():
        # a column whose figures all share one limit shows it in the header
        head, uniform = [], {}
        for c in cols:
            lims = {(cell[(rw, c)][3], cell[(rw, c)][4]) for rw in grows}
            uniform[c] = len(lims) == 1
            cmp, lim = next(iter(lims))
            head.append(c + (f" ({cmp_sym(cmp)} {fmt(lim)})" if uniform[c] and cmp else ""))
        lines = ["| | " + " | ".join(h.replace("|", "\\|") for h in head) + " |", "|---|" + "---|" * len(cols)]
        for rw in grows:
            cells = []
            for c in cols:
                f = cell[(rw, c)]
                s = fmt(f[2])
                if f[3] and not uniform[c]:
                    s += f" ({cmp_sym(f[3])} {fmt(f[4])})"
                if not f[5]:
                    s = f"**{s} FAILS**"
                cells.append(s)
            lines.append("| " + rw.replace("|", "\\|") + " | " + " | ".join(cells) + " |")
        out.append("\n".join(lines))
    return "\n\n".join(out)


def margins(r, upper_only=False):
    m = [margin(f[2], f[3], f[4]) for f in r.figs
         if f[3] and f[3] != "==" and (not upper_only or f[3] in ("<", "<="))]
    return [x for x in m if x is not None]


def loosest(rs):
    """the largest limit / (largest value) over the groups of upper-bound figures that share a column and a
    limit, the values of all results rs of one test (one per build) together: how far the loosest error
    tolerance is above the worst error it is measured against"""
    groups = collections.defaultdict(list)
    for r in rs:
        for f in r.figs:
            if f[3] in ("<", "<=") and f[4] > 0:
                groups[(f[1], f[3], f[4])].append(f[2])
    m = [(lim / max(v) if max(v) > 0 else math.inf) for (c, cmp, lim), v in groups.items()]
    return max(m) if m else None


def mfmt(m):
    return "-" if m is None else ("∞" if math.isinf(m) else "%.3g" % m)


def summary(builds):
    first = builds[0]
    try:
        rev = subprocess.run(["git", "-C", HERE, "describe", "--always", "--dirty"], capture_output=True,
                             text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        rev = "unknown"
    names = [b[next(iter(b))].build if b else "?" for b in builds]
    lines = [f"Source {rev}; builds: " + ", ".join(f"{n} ({len(b)} tests)" for n, b in zip(names, builds)) + ".",
             "Over the builds in which the test ran: the smallest margin (limit / value for an upper bound,",
             "value / limit for a lower bound; exact checks and bounds at zero have none) shows how close the",
             "test is to failing; the loosest tolerance is, over the groups of upper bounds that share a",
             "column and a limit, the largest limit / (largest value of the group), i.e. how far the loosest",
             "tolerance is above the worst error it is measured against (∞: the errors are exactly 0).", "",
             "| test | checked figures | builds | smallest margin | loosest tolerance |", "|---|---|---|---|---|"]
    for t in sorted(first):
        rs = [b[t] for b in builds if t in b]
        lo = [m for r in rs for m in margins(r)]
        nchk = sum(1 for f in first[t].figs if f[3])
        ran = ", ".join(n for n, b in zip(names, builds) if t in b)
        lines.append(f"| {t} | {nchk} | {ran} | {mfmt(min(lo) if lo else None)} | {mfmt(loosest(rs))} |")
    return "\n".join(lines)


def render(doc, builds):
    first = builds[0]
    seen = set()
    errors = []

    def repl(m):
        name = m.group(1)
        seen.add(name)
        if name == "summary":
            body = summary(builds)
        elif name not in first:
            errors.append(f"docs/verification.md has a section for {name}, which has no results")
            return m.group(0)
        elif not first[name].figs:
            body = "(this test records no figures)"
        else:
            body = table(first[name])
        return f"<!-- results: {name} -->\n{body}\n<!-- end results -->"

    out = re.sub(r"<!-- results: ([A-Za-z0-9_]+) -->\n.*?<!-- end results -->", repl, doc, flags=re.S)
    for t in first:
        if t not in seen and first[t].figs:
            errors.append(f"{t} records figures but docs/verification.md has no section <!-- results: {t} -->")
    return out, errors


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("folders", nargs="*", default=["build/results"])
    ap.add_argument("--doc", default=DOC)
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--out", default=None, help="write the rendered page here instead of --doc")
    ap.add_argument("--margins", action="store_true")
    a = ap.parse_args()
    builds = []
    errors = []
    for d in a.folders:
        if not os.path.isdir(d):
            raise SystemExit(f"{d}: no such folder (run ctest first)")
        b = load(d)
        if not b:
            raise SystemExit(f"{d}: no results files (run ctest first)")
        for t, r in b.items():
            for p in r.problems():
                errors.append(f"{d}/{t}.tsv ({r.build}): {p}")
        builds.append(b)
    for d, b in zip(a.folders[1:], builds[1:]):
        missing = [t for t in builds[0] if t not in b]
        if missing:
            print(f"note: {d} has no results of {', '.join(missing)}", file=sys.stderr)
    if a.margins:
        for t in sorted(builds[0]):
            cols = collections.OrderedDict()
            for b in builds:
                if t not in b:
                    continue
                for f in b[t].figs:
                    if not f[3] or f[3] == "==":
                        continue
                    m = margin(f[2], f[3], f[4])
                    key = f[1]
                    if m is not None and (key not in cols or m < cols[key][0]):
                        cols[key] = (m, f[0], f[2], f[3], f[4], b[t].build)
            for c, (m, row, v, cmp, lim, bld) in cols.items():
                print(f"{t:28s} {c[:44]:44s} margin {m:9.3g}  ({row[:40]}: {v:.3e} {cmp} {lim:.3e}, {bld})")
    with open(a.doc) as f:
        doc = f.read()
    out, e2 = render(doc, builds)
    errors += e2
    if a.check:
        if out != doc:
            errors.append(f"{a.doc} is not up to date: run {sys.argv[0]} " + " ".join(a.folders))
    elif a.out or out != doc:
        dst = a.out or a.doc
        with open(dst, "w") as f:
            f.write(out)
        print(f"{dst}: tables rendered from " + ", ".join(a.folders))
    for e in errors:
        print("error: " + e, file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
