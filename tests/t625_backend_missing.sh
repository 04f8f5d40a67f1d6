#!/bin/bash
# tests/t625_backend_missing.sh: selecting the petsc backend where it cannot work ends the run with one
# line that says why and what to do, and leaves no output behind.
#   Built without PETSc (DESHELL_HAVE_PETSC=0): solver.backend = petsc is bad input, exit 2, the line names
#   the key and says how to get it (petsc-dev, DESHELL_PETSC=ON).
#   Built with PETSc: the module named by DESHELL_PETSC_MODULE cannot be loaded: exit 1 (a library error),
#   the first line names the module file and gives the loader's reason (the call trace follows); a
#   -mat_type PETSc cannot factorise with MUMPS's Cholesky is bad input (exit 2, naming
#   solver.petsc_options). (Distributed runs' bad input: t629.)
# TEST_TIMEOUT: 120
set -u
BIN=${DESHELL_BIN:-build/deshell}
cd "${DESHELL_SRC:-.}" || exit 1
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t625.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
fails=0
# expect WANT_EXIT PATTERN [env ...] -- ARGS: one stderr line matching PATTERN, exit WANT_EXIT, no output files
expect() {
  local want=$1 pattern=$2
  shift 2
  local envs=()
  while [[ $1 != -- ]]; do envs+=("$1"); shift; done
  shift
  rm -rf "$WORK/out"
  env "${envs[@]}" "$BIN" run "$@" -q --out "$WORK/out" > "$WORK/stdout" 2> "$WORK/stderr"
  local rc=$? nl
  nl=$(wc -l < "$WORK/stderr")
  local line
  line=$(head -n 1 "$WORK/stderr")
  local ok=1
  [[ $rc -eq $want ]] || { echo "FAIL $*: exit $rc, expected $want"; ok=0; }
  # bad input is one line; a fatal error (exit 1) is its line and the call trace
  [[ $nl -eq 1 || ($want -eq 1 && $nl -ge 1) ]] || { echo "FAIL $*: $nl lines on stderr, expected 1"; ok=0; }
  grep -Eq -- "$pattern" <<< "$line" || { echo "FAIL $*: message does not match /$pattern/"; ok=0; }
  [[ -s "$WORK/stdout" ]] && { echo "FAIL $*: output on stdout"; ok=0; }
  for f in history.csv solution.h5 solution.xdmf; do
    [[ -e "$WORK/out/$f" ]] && { echo "FAIL $*: left $f behind"; ok=0; }
  done
  if [[ $ok -eq 1 ]]; then echo "ok   $line" | cut -c1-240; else echo "     got: $(head -c 800 "$WORK/stderr")"; fails=$((fails + 1)); fi
}
if [[ ${DESHELL_HAVE_PETSC:-0} == 1 ]]; then
  expect 1 "^deshell: error: solver backend petsc: cannot load the PETSc module $WORK/none\.so: .*No such file" \
    DESHELL_PETSC_MODULE="$WORK/none.so" -- tests/bad_input/ok.ini --set solver.backend=petsc
  echo "not an ELF file" > "$WORK/bad.so"
  expect 1 "^deshell: error: solver backend petsc: cannot load the PETSc module $WORK/bad\.so: " \
    DESHELL_PETSC_MODULE="$WORK/bad.so" -- tests/bad_input/ok.ini --set solver.backend=petsc
  expect 2 "^deshell: error: --set solver\.petsc_options=-mat_type dense: PETSc option -mat_type [a-z]*dense: not supported \(sbaij or aij\)$" \
    X=1 -- tests/bad_input/ok.ini --set solver.backend=petsc --set "solver.petsc_options=-mat_type dense"
else
  expect 2 "^deshell: error: --set solver\.backend=petsc: this deshell is built without PETSc: install it \(apt-get install petsc-dev\) and rebuild \(cmake .*-DDESHELL_PETSC=ON" \
    X=1 -- tests/bad_input/ok.ini --set solver.backend=petsc
fi
echo "$fails failures"
[[ $fails -eq 0 ]]
