#!/usr/bin/env bash
# tests/t290_regenerate.sh: generated/ is in sync with derive/ and regeneration is deterministic.
# Regenerates all kernels into two temporary folders with different PYTHONHASHSEED values (SymPy's
# CSE and printing must not depend on set/dict order) and diffs both against the committed files.
# TEST_TIMEOUT: 900
set -eu
src=${DESHELL_SRC:-$(cd "$(dirname "$0")/.." && pwd)}
py=${PYTHON:-/usr/bin/python3}
fails=0
. "$src/tests/testutil.sh"
tres_init
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "interpreter: $py, SymPy $("$py" -c 'import sympy; print(sympy.__version__)')"
start=$(date +%s)
PYTHONHASHSEED=0 "$py" "$src/derive/emit.py" --out "$tmp/a" --jobs 2
PYTHONHASHSEED=4711 "$py" "$src/derive/emit.py" --out "$tmp/b" --jobs 2
echo "regeneration twice: $(( $(date +%s) - start )) s"
if ! diff -r "$tmp/a" "$tmp/b" > "$tmp/seed.diff"; then
  echo "FAIL: output depends on PYTHONHASHSEED"; head -40 "$tmp/seed.diff"; exit 1
fi
if ! diff -r "$src/generated" "$tmp/a" > "$tmp/sync.diff"; then
  echo "FAIL: generated/ is out of date with derive/ (run: $py derive/emit.py)"; head -40 "$tmp/sync.diff"; exit 1
fi
n=$(ls "$src/generated" | wc -l)
echo "generated/ ($n files) is byte-identical to a fresh regeneration"
tfig "generated/" "files identical to a fresh regeneration" "$n" ">" 0
tres_done
[[ $fails -eq 0 ]]
