#!/usr/bin/env bash
# tests/t813_solid_study.sh: the 3D refinement studies and the arc comparison (cases/solid_study.py) run end
# to end; the plane-strain sector (3 field variants) and the thick sphere converge at an observed rate
# >= 2 on every refinement (P2 displacements: 3 asymptotically), and the finest sector errors are
# below 1e-4 (ux_edge) and 1e-3 (uy_apex, a small difference of displacements).
# TEST_LABELS: long
# TEST_TIMEOUT: 3600
set -eu
src=${DESHELL_SRC:-$(cd "$(dirname "$0")/.." && pwd)}
py=${PYTHON:-/usr/bin/python3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$py" "$src/cases/solid_study.py" --bin "$DESHELL_BIN" --out "$out"
for f in sector_refinement sphere_refinement arc_3d; do
  test -s "$out/$f.csv" || { echo "FAIL: $f.csv missing"; exit 1; }
  cat "$out/$f.csv"
done
# rates (columns rate_ux = 10, rate_uy = 14) on every row after the first of each variant
awk -F, 'NR > 1 && $10 != "nan" && ($10 < 2 || $14 < 2) { print "FAIL: sector rate", $0; bad = 1 }
         NR > 1 && $2 == 32 && ($9 > 1e-4 || $13 > 1e-3) { print "FAIL: sector error", $0; bad = 1 }
         END { exit bad }' "$out/sector_refinement.csv"
awk -F, 'NR > 1 && $10 != "nan" && ($10 < 2 || $12 < 2 || $16 < 2) { print "FAIL: sphere rate", $0; bad = 1 }
         END { exit bad }' "$out/sphere_refinement.csv"
