#!/bin/bash
# tests/t902_install.sh: `cmake --install` into a temporary prefix, then everything used from there only:
#   - the installed deshell runs an installed case (cases/arc.ini in 3 steps) with exit 0 and writes the
#     history of `deshell run` from the build tree (every column but wall_s identical);
#   - it runs an installed Gmsh scene (cases/disc.ini, 3 steps) through the Gmsh helper installed in
#     libexec/deshell, found from the installed deshell alone (no DESHELL_GMSH_HELPER), the same history;
#   - deshell.h and deshell.pc: examples/run_case.c compiles with `pkg-config --cflags --libs deshell`
#     against the installed header and library alone and runs the installed case;
#   - libdeshell.so exports exactly the functions the installed deshell.h declares;
#   - the installed Python package, from another folder, finds the installed library and cases
#     (deshell.case_path) and runs the case: the same history;
#   - the documentation (README.md, docs/*.md, the figures they show) is installed in its source layout, so
#     every relative link of a document to another document or a figure resolves.
# TEST_TIMEOUT: 600
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
SRC=${DESHELL_SRC:-$PWD}
BUILD=$(cd "$(dirname "$BIN")" && pwd)
BIN=$BUILD/$(basename "$BIN")
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t902.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
P=$WORK/prefix
cmake --install "$BUILD" --prefix "$P" > "$WORK/install.log" 2>&1 || { cat "$WORK/install.log"; echo "FAIL cmake --install"; exit 1; }
echo "installed $(grep -c Installing "$WORK/install.log") files into $P"
[[ -x $P/bin/deshell ]] || fail "no bin/deshell"
[[ -f $P/include/deshell.h ]] || fail "no include/deshell.h"
PC=$(find "$P" -name deshell.pc | head -n 1)
LIB=$(find "$P" -name 'libdeshell.so' | head -n 1)
[[ -n $PC && -n $LIB ]] || { fail "no deshell.pc or libdeshell.so under $P"; exit 1; }
LIBDIR=$(dirname "$LIB")
CASE=$P/share/deshell/cases/arc.ini
[[ -f $CASE && -f $P/share/deshell/cases/hemisphere.geo ]] || fail "cases not installed in share/deshell/cases"

cd "$WORK" || exit 1
# the installed executable on an installed case, against the build tree's
"$P/bin/deshell" run "$CASE" --set solver.steps=3 -q --out "$WORK/inst" || fail "installed deshell: exit $?"
"$BIN" run "$SRC/cases/arc.ini" --set solver.steps=3 -q --out "$WORK/build" || fail "build deshell: exit $?"
same_history() {
  "$PY" - "$1" "$2" << 'PYEOF'
import csv, sys
a, b = (list(csv.reader(open(d + "/history.csv"))) for d in sys.argv[1:3])
if not a or a[0] != b[0] or len(a) != len(b) or len(a) < 2:
    sys.exit("headers or row counts differ: %s / %s" % (a[:1], b[:1]))
w = a[0].index("wall_s")
for ra, rb in zip(a[1:], b[1:]):
    if [x for i, x in enumerate(ra) if i != w] != [x for i, x in enumerate(rb) if i != w]:
        sys.exit("rows differ: %s / %s" % (ra, rb))
print("  same history: %d rows, %d columns" % (len(a) - 1, len(a[0])))
PYEOF
}
same_history "$WORK/build" "$WORK/inst" || fail "installed deshell: another history than the build's"
[[ -x $P/libexec/deshell/deshell-gmsh ]] || fail "no libexec/deshell/deshell-gmsh"
GEO_SET=(--set "load.stage_steps=1,2")
env -u DESHELL_GMSH_HELPER "$P/bin/deshell" run "$P/share/deshell/cases/disc.ini" "${GEO_SET[@]}" -q --out "$WORK/instgeo" \
  || fail "installed deshell on the installed Gmsh scene disc.ini: exit $?"
env -u DESHELL_GMSH_HELPER "$BIN" run "$SRC/cases/disc.ini" "${GEO_SET[@]}" -q --out "$WORK/buildgeo" \
  || fail "build deshell on disc.ini: exit $?"
same_history "$WORK/buildgeo" "$WORK/instgeo" || fail "installed deshell on disc.ini: another history than the build's"

# under the sanitizers (a Debug+ASan build) the installed library needs the ASan runtime first: the C program
# is compiled with the sanitizers, the Python interpreter gets the runtime preloaded
SAN_CFLAGS=()
PYENV=()
if [[ ${DESHELL_BUILD:-} == *ASan* ]]; then
  SAN_CFLAGS=(-fsanitize=address,undefined)
  PYENV=("LD_PRELOAD=$(cc -print-file-name=libasan.so)" "ASAN_OPTIONS=detect_leaks=0")
fi

# a C program against the installed header and library, through pkg-config
export PKG_CONFIG_PATH=$(dirname "$PC")
flags=$(pkg-config --cflags --libs deshell) || fail "pkg-config deshell"
echo "pkg-config --cflags --libs deshell: $flags"
cc -std=c11 -Wall -Wextra -Werror "${SAN_CFLAGS[@]}" "$SRC/examples/run_case.c" -o run_case $flags -lm || fail "examples/run_case.c does not build against the installed deshell"
LD_LIBRARY_PATH=$LIBDIR ./run_case "$CASE" "$WORK/capi" solver.steps=3 > capi.txt || fail "run_case: exit $?"
head -n 2 capi.txt
grep -q "largest displacement" capi.txt || fail "run_case printed no displacement"
same_history "$WORK/build" "$WORK/capi" || fail "run_case: another history"
LD_LIBRARY_PATH=$LIBDIR ./run_case "$CASE" "$WORK/capibad" solver.nosuch=1 2> capibad.txt
rc=$?
[[ $rc -eq 2 ]] && grep -q "solver.nosuch" capibad.txt || fail "run_case with a bad key: exit $rc, $(cat capibad.txt)"

# the exported symbols are the header's functions
exported=$(nm -D --defined-only "$LIB" | awk '$2 == "T" {sub(/@.*/, "", $3); print $3}' | sort)
declared=$(grep -oE '^[a-z].*[ *](ds_[a-z0-9_]+)\(' "$P/include/deshell.h" | grep -oE 'ds_[a-z0-9_]+\($' | tr -d '(' | sort)
[[ -n $declared && "$exported" == "$declared" ]] || fail "libdeshell.so exports other functions than deshell.h declares: $(diff <(echo "$exported") <(echo "$declared") | tr '\n' ' ')"

# the installed Python package, from a folder without a deshell source tree
PYDIR=$(dirname "$(find "$P" -path '*/deshell/__init__.py' | head -n 1)")
[[ -n $PYDIR && $PYDIR != . ]] || { fail "no Python package installed"; PYDIR=$WORK/none; }
env "${PYENV[@]}" PYTHONPATH="$(dirname "$PYDIR")" "$PY" - "$WORK/py" "$P" << 'PYEOF' || fail "installed Python package"
import os, sys
import deshell
out, prefix = sys.argv[1], os.path.realpath(sys.argv[2])
assert os.path.realpath(deshell.__file__).startswith(prefix), deshell.__file__
case = deshell.case_path("arc")
assert os.path.realpath(case).startswith(prefix), case
r = deshell.run(case, set={"solver.steps": 3}, out=out, verbosity=0)
print("  python:", r)
# a Gmsh scene from Python: the library finds the installed helper through the package
assert "DESHELL_GMSH_HELPER" not in os.environ or os.path.realpath(os.environ["DESHELL_GMSH_HELPER"]).startswith(prefix)
g = deshell.run(deshell.case_path("disc"), set={"load.stage_steps": "1,2"}, out=out + "geo", verbosity=0)
assert os.path.realpath(os.environ["DESHELL_GMSH_HELPER"]).startswith(prefix), os.environ["DESHELL_GMSH_HELPER"]
print("  python, Gmsh scene:", g)
PYEOF
same_history "$WORK/build" "$WORK/py" || fail "installed Python package: another history"
same_history "$WORK/buildgeo" "$WORK/pygeo" || fail "installed Python package on disc.ini: another history"

# the documentation and its links
DOC=$P/share/doc/deshell
[[ -f $DOC/README.md && -d $DOC/docs ]] || fail "no README.md and docs/ in share/doc/deshell"
"$PY" - "$DOC" << 'PYEOF' || fail "installed documentation: broken links"
import os, re, sys
doc = sys.argv[1]
bad = n = 0
for root, _, files in os.walk(doc):
    for f in files:
        if not f.endswith(".md"):
            continue
        path = os.path.join(root, f)
        for link in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", open(path, encoding="utf-8").read()):
            if "://" in link or not link.lower().endswith((".md", ".png", ".svg", ".jpg")):
                continue   # documents and figures must be there; links to source files are for the source tree
            n += 1
            if not os.path.exists(os.path.join(root, link)):
                bad += 1
                print("  %s: %s does not exist" % (os.path.relpath(path, doc), link))
print("  %d relative links checked" % n)
sys.exit(1 if bad else 0)
PYEOF

echo "$fails failures"
[[ $fails -eq 0 ]]
