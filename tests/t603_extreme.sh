#!/bin/bash
# tests/t603_extreme.sh: extreme scenes converge (or fail with exit 3 and a reason) and never write NaN:
#   thin     the arc at t/R = 1e-4 (t = 2 um, V scaled to the same normalised field 0.5)
#   strip    a strip pulled to stretch 3: thickness stretch 1/sqrt(3), lateral contraction exact
#   pullin99 a free plate at 99 % of its pull-in voltage: the stretch of `deshell reference plate` (lower branch)
#   coarse   the arc on 2 elements
#   fine     the plate on 288 elements at 25 kV vs the reference
#   k4       the arc with elements of order k = 4
# Every run's history.csv and solution.h5 (h5dump) must be free of NaN/inf.
# TEST_TIMEOUT: 600
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
cd "${DESHELL_SRC:-.}" || exit 1
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t603.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
command -v h5dump > /dev/null || { echo "FAIL h5dump not found (Debian package hdf5-tools)"; exit 1; }

# run NAME ALLOWED_EXIT_CODES -- args...: runs, checks the exit code and finiteness; prints the last history row
run() {
  local name=$1 allowed=$2
  shift 3
  local out=$WORK/$name t0=$SECONDS
  timeout 300 "$BIN" run "$@" -q --out "$out" > /dev/null 2> "$WORK/$name.stderr"
  local rc=$?
  echo "$name: exit $rc in $((SECONDS - t0)) s $(head -n 1 "$WORK/$name.stderr")"
  [[ " $allowed " == *" $rc "* ]] || { fail "$name: exit status $rc, allowed: $allowed"; return 1; }
  if [[ $rc -eq 3 ]] && ! grep -q '^deshell: error: .*giving up' "$WORK/$name.stderr"; then
    fail "$name: exit 3 without a reason"
  fi
  [[ -s $out/history.csv ]] || { fail "$name: no history.csv"; return 1; }
  if grep -Eiq '(^|,)-?(nan|inf)' "$out/history.csv"; then fail "$name: NaN/inf in history.csv"; fi
  if ! h5dump "$out/solution.h5" > "$WORK/$name.dump" 2>&1; then fail "$name: h5dump cannot read solution.h5"; fi
  if grep -Eiq '(^|[ ,(])-?(nan|inf)([ ,]|$)' "$WORK/$name.dump"; then fail "$name: NaN/inf in solution.h5"; fi
  echo "  last row: $(tail -n 1 "$out/history.csv")"
  return 0
}
# col NAME COLUMN: value of the column in the last history row
col() {
  "$PY" -c 'import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); print(r[-1][sys.argv[2]] if r else "nan")' \
    "$WORK/$1/history.csv" "$2"
}
# near A B RELTOL WHAT
near() {
  "$PY" -c 'import sys; a,b,t=map(float,sys.argv[1:4]); print(f"  {sys.argv[4]}: {a!r} vs {b!r}, rel. diff {abs(a-b)/abs(b):.2e} (tol {t:g})"); sys.exit(0 if abs(a-b)<=t*abs(b) else 1)' "$@" ||
    fail "$4"
}

if run thin "0" -- cases/arc.ini --set geometry.t=2e-6 --set load.V=50 --set mesh.nx=8 --set mesh.ny=1; then
  lam=$(col thin lam_apex)
  "$PY" -c "import sys; sys.exit(0 if 0.85 < $lam < 0.95 else 1)" || fail "thin: thickness stretch at the apex $lam outside (0.85, 0.95)"
fi

if run strip "0" -- tests/extreme/strip.ini; then
  near "$(col strip lam)" 0.57735026918962576 1e-9 "strip: thickness stretch vs 1/sqrt(3)"
  near "$(col strip uy_end)" -0.0021132486540518712 1e-9 "strip: lateral displacement vs ly (1/sqrt(3) - 1)"
  near "$(col strip ux_end)" 0.02 1e-12 "strip: end displacement"
fi

# 99 % of the pull-in voltage of the plate reference
Vp=$("$BIN" reference plate | sed -n 's/^V_peak = //p')
V99=$("$PY" -c "print(repr(0.99 * $Vp))")
s99=$("$BIN" reference plate --set load.V="$V99" | sed -n 's/^s_lower = //p')
echo "plate reference: V_peak = $Vp, V = $V99, s_lower = $s99"
if run pullin99 "0 3" -- tests/extreme/plate.ini --set load.V="$V99" --set solver.steps=10; then
  if [[ $(col pullin99 V) == "$V99" || $("$PY" -c "print(abs($(col pullin99 V) - $V99) < 1e-6 * $V99)") == True ]]; then
    near "$("$PY" -c "print(1 + $(col pullin99 ux_corner) / 0.01)")" "$s99" 1e-8 "pullin99: stretch vs reference plate"
  else
    echo "  pullin99 stopped before 99 % (exit 3 above): accepted as a diagnosed failure"
  fi
fi

if run coarse "0 3" -- cases/arc.ini --set mesh.nx=1 --set mesh.ny=1; then
  grep -q '^[0-9]' "$WORK/coarse/history.csv" || echo "  coarse: no converged step"
fi

s25=$("$BIN" reference plate --set load.V=25000 | sed -n 's/^s_lower = //p')
if run fine "0" -- tests/extreme/plate.ini --set mesh.nx=12 --set mesh.ny=12 --set solver.steps=3; then
  near "$("$PY" -c "print(1 + $(col fine ux_corner) / 0.01)")" "$s25" 1e-8 "fine: stretch vs reference plate"
fi

if run k4 "0" -- cases/arc.ini --set model.order=4 --set mesh.nx=2 --set mesh.ny=1 --set solver.steps=3; then
  lam=$(col k4 lam_apex)
  "$PY" -c "import sys; sys.exit(0 if 0.85 < $lam < 0.95 else 1)" || fail "k4: thickness stretch at the apex $lam outside (0.85, 0.95)"
fi
echo "$fails failures"
[[ $fails -eq 0 ]]
