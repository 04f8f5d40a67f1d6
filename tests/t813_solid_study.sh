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
# every rate after the first mesh of each variant (rate_ux = column 10, rate_uy = 14; the sphere's rate_ur_pole,
# rate_ur_base, rate_lam = 10, 12, 16) must be a number >= 2; a "nan" or empty field fails
awk -F, 'function num(x) { return x ~ /^-?[0-9.]+([eE][-+]?[0-9]+)?$/ }
         NR == 1 { next }
         $2 == 32 { fine++; if (!(num($9) && $9 + 0 <= 1e-4 && num($13) && $13 + 0 <= 1e-3)) { print "FAIL: sector error", $0; bad = 1 } }
         $1 != prev { prev = $1; next }
         !(num($10) && $10 + 0 >= 2 && num($14) && $14 + 0 >= 2) { print "FAIL: sector rate", $0; bad = 1 }
         END { if (fine < 3) { print "FAIL: no finest (nx = 32) row for every variant"; bad = 1 } exit bad }' \
  "$out/sector_refinement.csv"
awk -F, 'function num(x) { return x ~ /^-?[0-9.]+([eE][-+]?[0-9]+)?$/ }
         NR <= 2 { next }
         !(num($10) && $10 + 0 >= 2 && num($12) && $12 + 0 >= 2 && num($16) && $16 + 0 >= 2) { print "FAIL: sphere rate", $0; bad = 1 }
         END { if (NR < 3) { print "FAIL: fewer than two sphere meshes"; bad = 1 } exit bad }' "$out/sphere_refinement.csv"
