#!/bin/bash
# tests/t603_extreme.sh: extreme scenes converge (exit 0) and never write NaN:
#   k4       the arc with elements of order k = 4 (2 x 1 cells, 3 load steps)
#   thin     the arc at t/R = 1e-4 (t = 2 um, V scaled to the same normalised field 0.5) vs k4
#   strip    a strip pulled to stretch 3: thickness stretch 1/sqrt(3), lateral contraction exact
#   pullin99 a free plate at 99 % of its pull-in voltage: the stretch of `deshell reference plate` (lower branch)
#   coarse   the arc on 2 elements vs k4
#   fine     the plate on 288 elements at 25 kV vs the reference
# Every run's history.csv and solution.h5 (h5dump) must be free of NaN/inf.
# TEST_TIMEOUT: 600
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
cd "${DESHELL_SRC:-.}" || exit 1
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t603.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
fails=0
. tests/testutil.sh
tres_init
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
command -v h5dump > /dev/null || { echo "FAIL h5dump not found (Debian package hdf5-tools)"; exit 1; }

# run NAME -- args...: runs (exit 0 required), checks finiteness; prints the last history row
run() {
  local name=$1
  shift 2
  local out=$WORK/$name t0=$SECONDS
  timeout 300 "$BIN" run "$@" -q --out "$out" > /dev/null 2> "$WORK/$name.stderr"
  local rc=$?
  echo "$name: exit $rc in $((SECONDS - t0)) s $(head -n 1 "$WORK/$name.stderr")"
  [[ $rc -eq 0 ]] || { fail "$name: exit status $rc"; return 1; }
  [[ $(wc -l < "$out/history.csv") -ge 2 ]] || { fail "$name: no history rows"; return 1; }
  if grep -Eiq '(^|,)-?(nan|inf)' "$out/history.csv"; then fail "$name: NaN/inf in history.csv"; fi
  if ! h5dump "$out/solution.h5" > "$WORK/$name.dump" 2>&1; then fail "$name: h5dump cannot read solution.h5"; fi
  if grep -Eiq '(^|[ ,(])-?(nan|inf)([ ,]|$)' "$WORK/$name.dump"; then fail "$name: NaN/inf in solution.h5"; fi
  echo "  last row: $(tail -n 1 "$out/history.csv")"
  return 0
}
# col NAME COLUMN: value of the column in the last history row ("nan" and a failure if it is missing)
col() {
  "$PY" -c 'import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); print(r[-1][sys.argv[2]] if r and sys.argv[2] in r[-1] else "nan")' \
    "$WORK/$1/history.csv" "$2"
}
# rel A B: |A - B| / |B| (nan if either is not a number)
rel() {
  "$PY" -c 'import sys
try: a, b = float(sys.argv[1]), float(sys.argv[2]); print(repr(abs(a - b) / abs(b)))
except (ValueError, ZeroDivisionError): print("nan")' "$1" "$2"
}
# near ROW A B RELTOL WHAT: |A - B| <= RELTOL |B|, recorded as the figure WHAT of ROW
near() {
  local d
  d=$(rel "$2" "$3")
  echo "  $1: $5: $2 vs $3, rel. diff $d (tol $4)"
  tfig "$1" "$5" "$d" "<=" "$4"
}

# the arc of cases/arc.ini at its own thickness (t/R = 5e-2) and order k = 4: the thickness stretch at the
# apex to which the thin and the coarse arcs are compared (same normalised field 0.5)
if run k4 -- cases/arc.ini --set model.order=4 --set mesh.nx=2 --set mesh.ny=1 --set solver.steps=3; then
  lam4=$(col k4 lam_apex)
  tinfo k4 "lam_apex" "$lam4"
fi

# t/R = 1e-4: the normalised thickness stretch differs from the t/R = 5e-2 arc's by the model's O(t/R)
# dependence on the thickness (measured 4.1e-4; bound 2e-3, a margin of 5) and the meshes' errors
if run thin -- cases/arc.ini --set geometry.t=2e-6 --set load.V=50 --set mesh.nx=8 --set mesh.ny=1; then
  near thin "$(col thin lam_apex)" "${lam4:-nan}" 2e-3 "lam_apex vs the t/R = 5e-2 arc"
fi

# the uniformly stretched strip: a homogeneous state, exact in every element; only the Newton tolerance
# and round-off are left (measured <= 3.1e-15; bound 3e-14, 2e-14 for the displacement)
if run strip -- tests/extreme/strip.ini; then
  near strip "$(col strip lam)" 0.57735026918962576 3e-14 "thickness stretch vs 1/sqrt(3)"
  near strip "$(col strip uy_end)" -0.0021132486540518712 2e-14 "lateral displacement vs ly (1/sqrt(3) - 1)"
  near strip "$(col strip ux_end)" 0.02 1e-15 "end displacement (prescribed)"
fi

# 99 % of the pull-in voltage of the plate reference: homogeneous too (measured 1.9e-16; bound 2e-15)
Vp=$("$BIN" reference plate | sed -n 's/^V_peak = //p')
V99=$("$PY" -c "print(repr(0.99 * $Vp))")
s99=$("$BIN" reference plate --set load.V="$V99" | sed -n 's/^s_lower = //p')
echo "plate reference: V_peak = $Vp, V = $V99, s_lower = $s99"
if run pullin99 -- tests/extreme/plate.ini --set load.V="$V99" --set solver.steps=10; then
  near pullin99 "$(col pullin99 V)" "$V99" 1e-15 "V reached"
  near pullin99 "$("$PY" -c "print(1 + $(col pullin99 ux_corner) / 0.01)")" "$s99" 2e-15 "stretch vs reference plate"
fi

# one element: converges; its thickness stretch is that of the k = 4 arc to the coarse mesh's error
# (measured 3.8e-4; bound 2e-3)
if run coarse -- cases/arc.ini --set mesh.nx=1 --set mesh.ny=1; then
  near coarse "$(col coarse lam_apex)" "${lam4:-nan}" 2e-3 "lam_apex vs the k = 4 arc"
fi

s25=$("$BIN" reference plate --set load.V=25000 | sed -n 's/^s_lower = //p')
if run fine -- tests/extreme/plate.ini --set mesh.nx=12 --set mesh.ny=12 --set solver.steps=3; then
  near fine "$("$PY" -c "print(1 + $(col fine ux_corner) / 0.01)")" "$s25" 2e-15 "stretch vs reference plate"
fi
echo "$fails failures"
tres_done
[[ $fails -eq 0 ]]
