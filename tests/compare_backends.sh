# tests/compare_backends.sh: runs a scene with the embedded and the petsc backend and compares the histories (sourced by tests/t61*_petsc_*.sh).
# compare_backends NAME EXPECTED_EXIT "RTOL CRIT_RTOL" CASE [--set ...]: both runs must end with
# EXPECTED_EXIT, print nothing on stdout, and agree by tests/compare_history.py.
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
cd "${DESHELL_SRC:-.}" || exit 1
WORK=$(mktemp -d "${TMPDIR:-/tmp}/petsc_cmp.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT

compare_backends() {
  local name=$1 want=$2 tols=$3
  shift 3
  local fails=0
  for b in embedded petsc; do
    local t0=$SECONDS
    "$BIN" run "$@" --set solver.backend=$b -q --out "$WORK/$b" > "$WORK/$b.stdout" 2> "$WORK/$b.stderr"
    local rc=$?
    echo "$name: $b run, exit $rc, $((SECONDS - t0)) s"
    if [[ $rc -ne $want ]]; then
      echo "FAIL $name: $b: exit status $rc, expected $want"; head -c 2000 "$WORK/$b.stderr"; fails=$((fails + 1))
    fi
    if [[ -s "$WORK/$b.stdout" ]]; then
      echo "FAIL $name: $b: output on stdout"; head -c 500 "$WORK/$b.stdout"; fails=$((fails + 1))
    fi
  done
  # shellcheck disable=SC2086  # two tolerances
  "$PY" tests/compare_history.py "$WORK/embedded" "$WORK/petsc" $tols || fails=$((fails + 1))
  return $fails
}
