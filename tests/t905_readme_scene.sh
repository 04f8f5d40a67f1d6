#!/bin/bash
# tests/t905_readme_scene.sh: the README's first scene, as a reader would type it, runs and says what the README says.
#
# 1. The code blocks after "Save as `disc.geo`" and "Save as `disc.ini`" in README.md are written to a fresh
#    folder; they must equal cases/disc.geo and cases/disc.ini without those files' leading comment lines.
# 2. `deshell run disc.ini --out out/disc` there exits with 0, and every "deshell:" line of the README's
#    transcript of that command is in the run's log (times in seconds and the mesh file's path aside).
# 3. The figures the README quotes from the run (the centre's rise after the push and at 8 kV, the
#    electrode's thickness stretch) are those of history.csv, to the digits the README gives.
# TEST_TIMEOUT: 300
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
SRC=${DESHELL_SRC:-$PWD}
BIN=$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t905.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
cd "$WORK" || exit 1
"$PY" - "$SRC" "$WORK" extract << 'PYEOF' || { echo "FAIL the README's scene files"; exit 1; }
import re, sys
src, work = sys.argv[1], sys.argv[2]
readme = open(src + "/README.md", encoding="utf-8").read()
bad = 0
for name in ("disc.geo", "disc.ini"):
    i = readme.find("Save as `%s`" % name)
    m = re.compile(r"```[a-z]*\n(.*?)```", re.S).search(readme, i) if i >= 0 else None
    if not m:
        print("README.md has no code block after 'Save as `%s`'" % name)
        bad += 1
        continue
    open("%s/%s" % (work, name), "w").write(m.group(1))
    lines = open("%s/cases/%s" % (src, name)).read().splitlines(keepends=True)
    while lines and lines[0].lstrip().startswith(("//", ";")):
        lines.pop(0)
    if "".join(lines) != m.group(1):
        print("README.md's %s differs from cases/%s (without its leading comments)" % (name, name))
        bad += 1
    else:
        print("  %s: %d lines, as cases/%s" % (name, m.group(1).count("\n"), name))
sys.exit(1 if bad else 0)
PYEOF
"$BIN" run disc.ini --out out/disc > log.txt 2>&1
rc=$?
[[ $rc -eq 0 ]] || { cat log.txt; echo "FAIL deshell run disc.ini: exit $rc"; exit 1; }
"$PY" - "$SRC" "$WORK" << 'PYEOF'
import csv, re, sys
src, work = sys.argv[1], sys.argv[2]
readme = open(src + "/README.md", encoding="utf-8").read()
fails = 0
def norm(line):
    line = re.sub(r"\d+\.\d+ s\b", "T s", line)
    return re.sub(r"mesh \S*disc\.geo", "mesh disc.geo", line).rstrip()
i = readme.find("$ ./build/deshell run disc.ini")
block = readme[i:readme.find("```", i)] if i >= 0 else ""
shown = [norm(l) for l in block.splitlines() if l.startswith("deshell:")]
log = {norm(l) for l in open(work + "/log.txt").read().splitlines()}
if len(shown) < 5:
    print("FAIL the README has no transcript of `./build/deshell run disc.ini` (%d log lines)" % len(shown))
    fails += 1
for l in shown:
    if l not in log:
        print("FAIL README line not in the run's log: %s" % l)
        fails += 1
print("  %d transcript lines of the README found in the log" % len(shown))
rows = list(csv.DictReader(open(work + "/out/disc/history.csv")))
push = [r for r in rows if r["stage"] == "1"][-1]
last = rows[-1]
figs = {"rise after the push [mm]": (float(push["uz_centre"]) * 1e3, r"rises ([\d.]+) mm under the push"),
        "rise at 8 kV [mm]": (float(last["uz_centre"]) * 1e3, r"and ([\d.]+) mm at 8 kV"),
        "thickness stretch at 8 kV": (float(last["lam_centre"]), r"thinned to ([\d.]+) of its thickness")}
for what, (value, pat) in figs.items():
    m = re.search(pat, readme)
    if not m:
        print("FAIL the README quotes no %s (pattern %r)" % (what, pat))
        fails += 1
        continue
    quoted = m.group(1)
    digits = len(quoted.split(".")[1]) if "." in quoted else 0
    ok = abs(value - float(quoted)) <= 0.5 * 10 ** -digits + 1e-12
    print("  %s: README %s, run %.6g %s" % (what, quoted, value, "" if ok else "FAIL"))
    fails += 0 if ok else 1
print("%d failures" % fails)
sys.exit(1 if fails else 0)
PYEOF
