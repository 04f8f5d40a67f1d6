#!/usr/bin/env bash
# tests/t590_arc_study.sh: the arc study (cases/arc_study.py) runs end to end and its error-vs-time
# sweep reaches 1e-2 and 1e-3 against the exact 3D plane-strain solution.
# TEST_LABELS: long
# TEST_TIMEOUT: 3600
set -eu
src=${DESHELL_SRC:-$(cd "$(dirname "$0")/.." && pwd)}
py=${PYTHON:-/usr/bin/python3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$py" "$src/cases/arc_study.py" --bin "$DESHELL_BIN" --out "$out"
for f in fig7_paths fig8_error_K fig9_aspect kinematics error_time error_time_best thickness; do
  test -s "$out/$f.csv" || { echo "FAIL: $f.csv missing"; exit 1; }
done
cat "$out/error_time_best.csv"
# both target errors must have a row naming a setting (not "none in the sweep")
awk -F, 'NR > 1 && ($1 == 0.01 || $1 == 0.001) { n++; if ($2 ~ /none/ || $2 == "") bad = 1 } END { exit bad || n != 2 }' \
  "$out/error_time_best.csv" || { echo "FAIL: 1e-2 or 1e-3 not reached"; exit 1; }
