#!/bin/bash
# tests/t602_solver_faults.sh: scenes that fail naturally end with exit status 3, a one-line reason, and every
# converged step kept: history.csv rows (finite, lambda increasing, the last one at the lambda the message
# names), solution.h5 readable by h5dump with one /stepN group per saved level, solution.xdmf well-formed with
# one grid per group and every DataItem pointing at an existing dataset.
#   A: the arc at 4x its pull-in voltage under load control, max_cuts = 2 (the step cuts pile up at pull-in)
#   B: the arc at 60 kV in 3 steps with max_cuts = 0 (the second step jumps past pull-in; no cut allowed)
#   C: scene A with max_cuts = 10 but max_total_cuts = 3: the whole-run budget ends it
# TEST_TIMEOUT: 300
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
cd "${DESHELL_SRC:-.}" || exit 1
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t602.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
fails=0
. tests/testutil.sh
tres_init
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
command -v h5dump > /dev/null || { echo "FAIL h5dump not found (Debian package hdf5-tools)"; exit 1; }

# check NAME MIN_ROWS MIN_GROUPS -- deshell run arguments...
check() {
  local name=$1 min_rows=$2 min_groups=$3
  shift 4
  local out=$WORK/$name
  timeout 120 "$BIN" run "$@" -q --out "$out" > "$WORK/$name.stdout" 2> "$WORK/$name.stderr"
  local rc=$?
  local msg
  msg=$(head -n 1 "$WORK/$name.stderr")
  echo "$name: exit $rc: $msg"
  [[ $rc -eq 3 ]] || fail "$name: exit status $rc, expected 3"
  [[ $(wc -l < "$WORK/$name.stderr") -eq 1 ]] || fail "$name: more than one line on stderr (-q)"
  grep -Eq '^deshell: error: ((load )?step cut [0-9]+ times in a row|[0-9]+ step cuts in this run \(solver.max_total_cuts\)) at lambda = [0-9.e+-]+: giving up \(last failure, (dlambda|ds) [0-9.e+-]+: .+\)$' <<< "$msg" ||
    fail "$name: unexpected message: $msg"
  [[ -f $out/history.csv && -f $out/solution.h5 && -f $out/solution.xdmf ]] || { fail "$name: output files missing"; return; }
  [[ ! -e $out/solution.xdmf.tmp ]] || fail "$name: solution.xdmf.tmp left behind"
  h5dump "$out/solution.h5" > "$WORK/$name.h5dump" 2>&1 || fail "$name: h5dump cannot read solution.h5"
  if grep -Eiq '(^|[ ,])-?(nan|inf)' "$WORK/$name.h5dump"; then fail "$name: non-finite values in solution.h5"; fi
  local lam_msg
  lam_msg=$(sed -nE 's/.*at lambda = ([0-9.e+-]+): giving up.*/\1/p' <<< "$msg")
  "$PY" - "$out" "$min_rows" "$min_groups" "$lam_msg" "$WORK/$name.h5dump" > "$WORK/$name.check" << 'PYEOF' || fail "$name: output check failed"
import csv, math, re, sys, xml.etree.ElementTree as ET
out, min_rows, min_groups, lam_msg, dump = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5]
ok = True
def bad(m):
    global ok
    ok = False
    print("  " + m)
rows = list(csv.reader(open(out + "/history.csv")))
head, rows = rows[0], rows[1:]
print(f"  history.csv: {len(rows)} rows, columns {','.join(head)}")
if len(rows) < min_rows:
    bad(f"{len(rows)} history rows, expected at least {min_rows}")
lams = []
if "lambda" not in head:
    bad("history.csv has no lambda column")
for r in rows:
    if len(r) != len(head):
        bad(f"row {r} has {len(r)} fields, header {len(head)}")
        continue
    try:
        v = [float(x) for x in r]
    except ValueError:
        bad(f"row {r} has a field that is not a number")
        continue
    if not all(math.isfinite(x) for x in v):
        bad(f"non-finite value in row {r}")
    if "lambda" in head:
        lams.append(v[head.index("lambda")])
if any(b <= a for a, b in zip(lams, lams[1:])):
    bad(f"lambda not increasing: {lams}")
if not lams or not lam_msg or not abs(lams[-1] - float(lam_msg)) <= 1e-5 * max(1.0, abs(lams[-1])):
    bad(f"last row at lambda {lams[-1] if lams else None}, the message says {lam_msg!r}")
root = ET.parse(out + "/solution.xdmf").getroot()
grids = [g for g in root.iter("Grid") if g.get("GridType") == "Uniform"]
text = open(dump).read()
groups = sorted(set(re.findall(r'GROUP "(step[0-9]+)"', text)))
datasets = set()
cur = None
for line in text.splitlines():
    m = re.match(r'\s*GROUP "([^"]+)"', line)
    if m:
        cur = m.group(1)
    m = re.match(r'\s*DATASET "([^"]+)"', line)
    if m:
        datasets.add(f"/{cur}/{m.group(1)}")
print(f"  solution.h5: groups {groups}; solution.xdmf: {len(grids)} grids")
print(f"FIGURES {len(rows)} {len(groups)}")
if len(groups) < min_groups:
    bad(f"{len(groups)} step groups, expected at least {min_groups}")
if len(grids) != len(groups):
    bad(f"{len(grids)} XDMF grids for {len(groups)} HDF5 step groups")
for d in root.iter("DataItem"):
    if d.get("Format") == "XML":
        continue  # a per-step value given inline
    path = d.text.strip().split(":", 1)[1]
    if path not in datasets:
        bad(f"XDMF points at {path}, which solution.h5 does not have")
sys.exit(0 if ok else 1)
PYEOF
  grep -v '^FIGURES' "$WORK/$name.check"
  local figs
  figs=($(sed -n 's/^FIGURES //p' "$WORK/$name.check"))
  tfig "$name" "history rows kept" "${figs[0]:-nan}" ">=" "$min_rows"
  tfig "$name" "step groups kept" "${figs[1]:-nan}" ">=" "$min_groups"
}

check A 2 1 -- cases/arc.ini --set load.V=100000 --set solver.steps=4 --set solver.max_cuts=2 --set solver.maxit=12 \
  --set mesh.nx=4 --set mesh.ny=2
check C 2 1 -- cases/arc.ini --set load.V=100000 --set solver.steps=4 --set solver.max_cuts=10 --set solver.maxit=12 \
  --set mesh.nx=4 --set mesh.ny=2 --set solver.max_total_cuts=3
grep -q 'max_total_cuts' "$WORK/C.stderr" || fail "C: the run did not end on its total cut budget"
check B 1 1 -- cases/arc.ini --set load.V=60000 --set solver.steps=3 --set solver.max_cuts=0 --set mesh.nx=4 --set mesh.ny=2
echo "$fails failures"
tres_done
[[ $fails -eq 0 ]]
