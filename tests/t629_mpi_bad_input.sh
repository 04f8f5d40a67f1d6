#!/bin/bash
# tests/t629_mpi_bad_input.sh: what a distributed run (mpirun -np 2) cannot do ends it on every process with one
# line from rank 0 and exit 2, leaving no output; a run whose elements fail on some rank ends as the serial run.
#   - solver.backend = embedded (it runs on one process); model.solid = 3d (the 3D counterpart is serial);
#   - the two processes read different scenes (mpirun's "-np 1 ... : -np 1 ..." with another --set);
#   - a restart on another number of processes than wrote the checkpoint (2 -> 1 and 1 -> 2), naming
#     mpirun.np; the checkpoint is left as it was;
#   - the arc far past pull-in (t602's scene A: elements leave the domain on one rank or the other, the step
#     is cut on both, the cut budget ends the run): exit 3 on both, the same history as on one process (1e-9,
#     tests/compare_history.py), and the same first error line.
# Skipped (77) without PETSc or mpirun.
# TEST_SKIP_RETURN_CODE: 77
# TEST_TIMEOUT: 900
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
cd "${DESHELL_SRC:-.}" || exit 1
[[ ${DESHELL_HAVE_PETSC:-0} == 1 ]] || { echo "skipped: deshell is built without PETSc"; exit 77; }
command -v mpirun > /dev/null || { echo "skipped: no mpirun"; exit 77; }
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t629.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
MPI=(timeout 600 mpirun --oversubscribe)
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }

# refuse WANT PATTERN OUTDIR -- mpirun arguments: exit WANT, exactly one "deshell:" line on stderr matching
# PATTERN (mpirun's own notice of the failed job may follow), no history.csv in OUTDIR
refuse() {
  local want=$1 pattern=$2 out=$3
  shift 4
  "${MPI[@]}" "$@" > "$WORK/stdout" 2> "$WORK/stderr"
  local rc=$? n
  n=$(grep -c "^deshell:" "$WORK/stderr")
  local line
  line=$(grep -m1 "^deshell:" "$WORK/stderr")
  if [[ $rc -eq $want && $n -eq 1 && ! -s "$WORK/stdout" ]] && grep -Eq -- "$pattern" <<< "$line" &&
     [[ ! -e "$out/history.csv" ]]; then
    echo "ok   $line" | cut -c1-220
  else
    fail "mpirun $*: exit $rc (expected $want), $n deshell lines"; head -c 1500 "$WORK/stderr"
  fi
}

refuse 2 "^deshell: error: --set solver\.backend=embedded: the embedded solver runs on one process \(this run has 2\)" \
  "$WORK/o" -- -np 2 "$BIN" run tests/bad_input/ok.ini --set solver.backend=embedded -q --out "$WORK/o"
refuse 2 "^deshell: error: model\.solid = 3d runs on one process" \
  "$WORK/o" -- -np 2 "$BIN" run cases/arc.ini --set model.solid=3d -q --out "$WORK/o"
refuse 2 "^deshell: error: the 2 processes of this run read different scenes \(rank 1's case file, --case/--set options or mesh differ from rank 0's\)" \
  "$WORK/o" -- -np 1 "$BIN" run tests/bad_input/ok.ini -q --out "$WORK/o" : -np 1 "$BIN" run tests/bad_input/ok.ini \
  --set material.mu=2e5 -q --out "$WORK/o"

# restarts on another number of processes
SMALL=(cases/arc.ini --set mesh.nx=4 --set mesh.ny=2 --set solver.steps=3)
"${MPI[@]}" -np 2 "$BIN" run "${SMALL[@]}" -q --out "$WORK/r2" 2> "$WORK/r2.stderr" || { fail "np 2 run: exit $?"; head -c 1500 "$WORK/r2.stderr"; }
"$BIN" run "${SMALL[@]}" -q --out "$WORK/r1" 2> "$WORK/r1.stderr" || fail "np 1 run: exit $?"
cp "$WORK/r2/restart.bin" "$WORK/r2.bin" 2> /dev/null
"$BIN" run "${SMALL[@]}" -q --restart "$WORK/r2" > "$WORK/stdout" 2> "$WORK/stderr"
rc=$?
if [[ $rc -eq 2 ]] && grep -q "^deshell: error: restart: mpirun\.np = (not set) here but '2' in the run of .*restart\.bin: a restart continues the same run (mpirun\.np is the number of processes" "$WORK/stderr" &&
   cmp -s "$WORK/r2/restart.bin" "$WORK/r2.bin"; then
  echo "ok   $(head -n 1 "$WORK/stderr" | cut -c1-200)"
else
  fail "restart of an np 2 run on 1 process: exit $rc"; head -c 800 "$WORK/stderr"
fi
refuse 2 "^deshell: error: restart: mpirun\.np = '2' here but \(not set\) in the run of .*restart\.bin" \
  "$WORK/none" -- -np 2 "$BIN" run "${SMALL[@]}" -q --restart "$WORK/r1"

# elements that fail on one rank cut the step on both
A=(cases/arc.ini --set load.V=100000 --set solver.steps=4 --set solver.max_cuts=2 --set solver.maxit=12 --set mesh.nx=4
   --set mesh.ny=2)
"$BIN" run "${A[@]}" --set solver.backend=embedded -q --out "$WORK/a1" 2> "$WORK/a1.stderr"
rc1=$?
"${MPI[@]}" -np 2 "$BIN" run "${A[@]}" -q --out "$WORK/a2" 2> "$WORK/a2.stderr"
rc2=$?
l1=$(grep -m1 "^deshell: error:" "$WORK/a1.stderr" | sed -E 's/dlambda [0-9.e+-]+/dlambda #/; s/element [0-9]+/element #/g')
l2=$(grep -m1 "^deshell: error:" "$WORK/a2.stderr" | sed -E 's/dlambda [0-9.e+-]+/dlambda #/; s/element [0-9]+/element #/g; s/rank [0-9]+: //')
n2=$(grep -c "^deshell: error:" "$WORK/a2.stderr")
if [[ $rc1 -eq 3 && $rc2 -eq 3 && $n2 -eq 1 && -n $l1 && $l1 == "$l2" ]]; then
  echo "ok   past pull-in: exit 3 on one and on two processes: $(cut -c1-160 <<< "$l2")"
else
  fail "past pull-in: exit $rc1 / $rc2, $n2 error lines on two processes"; echo "  1: $l1"; echo "  2: $l2"
fi
"$PY" tests/compare_history.py "$WORK/a1" "$WORK/a2" 1e-9 1e-9 || fail "past pull-in: histories differ"
echo "$fails failures"
[[ $fails -eq 0 ]]
