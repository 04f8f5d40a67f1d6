#!/bin/bash
# tests/t620_mpi_restart.sh: a distributed run (mpirun -np 2) killed with SIGKILL (both ranks, as a lost node
# would end it) leaves readable output of its completed steps, and `mpirun -np 2 deshell run CASE --restart DIR`
# continues it to the path of the uninterrupted two-process run: the history within 1e-9 (tests/compare_history.py:
# the same rows, neg_eig and critical points), the same solution.h5 objects with every dataset within 1e-9 of its
# largest value (or within 1e-15 in SI units: the flat plate's moments are round-off, ~1e-19 N, on both sides),
# the critical modes within 1e-7 up to their sign (eigenvectors to the eigen-solver's tolerance: measured 1.3e-8). Not bit for bit: MUMPS schedules its parallel factorisation dynamically, so two uninterrupted
# two-process runs already differ in the last bits (measured 2e-15 relative on this scene).
#   The plate through its pull-in limit point by arc-length (cases/plate_pullin.ini: a located critical point
#   and the predictor along its mode after it), killed after 8 steps, restarted to the end.
# Skipped (77) without PETSc or mpirun.
# TEST_SKIP_RETURN_CODE: 77
# TEST_TIMEOUT: 900
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
cd "${DESHELL_SRC:-.}" || exit 1
[[ ${DESHELL_HAVE_PETSC:-0} == 1 ]] || { echo "skipped: deshell is built without PETSc"; exit 77; }
command -v mpirun > /dev/null || { echo "skipped: no mpirun"; exit 77; }
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t620.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
MPI=(mpirun -np 2 --oversubscribe)
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
rows() { [[ -f $1/history.csv ]] && echo $(($(wc -l < "$1/history.csv") - 1)) || echo 0; }
CASE=(cases/plate_pullin.ini)

t0=$SECONDS
timeout 800 "${MPI[@]}" "$BIN" run "${CASE[@]}" -q --out "$WORK/U" 2> "$WORK/U.stderr" || { fail "uninterrupted run: exit $?"; head -c 2000 "$WORK/U.stderr"; }
echo "uninterrupted: $(rows "$WORK/U") rows, $((SECONDS - t0)) s"

# the killed run: both ranks SIGKILLed once history.csv has 8 rows
"${MPI[@]}" "$BIN" run "${CASE[@]}" -q --out "$WORK/K" 2> "$WORK/K.stderr" &
pid=$!
t=0
while [[ $(rows "$WORK/K") -lt 8 ]] && kill -0 $pid 2> /dev/null && [[ $t -lt 6000 ]]; do
  sleep 0.1
  t=$((t + 1))
done
ranks=$(pgrep -P $pid | tr '\n' ' ')
[[ -n $ranks ]] && kill -9 $ranks 2> /dev/null
wait $pid
rc=$?
echo "killed (ranks $ranks) at $(rows "$WORK/K") rows, mpirun exit $rc"
[[ $rc -ne 0 ]] || fail "the run was not killed: it ended by itself"
[[ $(rows "$WORK/K") -ge 8 && $(rows "$WORK/K") -lt $(rows "$WORK/U") ]] || fail "killed run has $(rows "$WORK/K") rows"
[[ -f $WORK/K/restart.bin ]] || fail "no restart.bin after the kill"
"$PY" -c "import h5py,sys; h5py.File(sys.argv[1],'r').close()" "$WORK/K/solution.h5" || fail "solution.h5 after the kill not readable"

timeout 800 "${MPI[@]}" "$BIN" run "${CASE[@]}" --restart "$WORK/K" 2> "$WORK/R.stderr" || { fail "restart: exit $?"; head -c 2000 "$WORK/R.stderr"; }
grep -q "restart: continuing the run in" "$WORK/R.stderr" || fail "the restart did not say it continued the run"

"$PY" tests/compare_history.py "$WORK/U" "$WORK/K" 1e-9 1e-9 || fail "restarted history differs from the uninterrupted one"
"$PY" - "$WORK/U" "$WORK/K" <<'PYEOF' || fail "restarted solution.h5 differs from the uninterrupted one"
import sys, h5py, numpy as np
def items(f):
    out = {}
    f.visititems(lambda n, o: out.__setitem__(n, o))
    return out
bad, n, worst = [], 0, 0.0
with h5py.File(sys.argv[1] + "/solution.h5", "r") as fa, h5py.File(sys.argv[2] + "/solution.h5", "r") as fb:
    ia, ib = items(fa), items(fb)
    if sorted(ia) != sorted(ib):
        bad.append("objects differ: %s" % sorted(set(ia) ^ set(ib))[:5])
    for k in sorted(set(ia) & set(ib)):
        oa, ob = ia[k], ib[k]
        if sorted(oa.attrs.keys()) != sorted(ob.attrs.keys()):
            bad.append("attribute names of %s differ" % k)
        if isinstance(oa, h5py.Dataset):
            n += 1
            a, b = np.asarray(oa[()], dtype=float), np.asarray(ob[()], dtype=float)
            if a.shape != b.shape or not np.all(np.isfinite(a)) or not np.all(np.isfinite(b)):
                bad.append("%s: shape or non-finite values" % k)
                continue
            scale = max(np.max(np.abs(a)) if a.size else 0.0, 1e-300)
            if k.endswith("critical_mode") and a.size and np.max(np.abs(a + b)) < np.max(np.abs(a - b)):
                b = -b  # an eigenvector's sign is arbitrary (the path takes its own from the secant)
            d = np.max(np.abs(a - b)) / scale if a.size else 0.0
            worst = max(worst, d)
            # a field that is zero by symmetry (the flat plate's moments, ~1e-19 N) is round-off on both sides
            # a critical mode is an eigenvector to the eigen-solver's tolerance, not to rounding (measured 1.3e-8)
            tol = 1e-7 if k.endswith("critical_mode") else 1e-9
            if d > tol and np.max(np.abs(a - b)) > 1e-15:
                bad.append("%s: %.2e of its largest value" % (k, d))
print("solution.h5: %d datasets, largest difference %.2e of a dataset's largest value; %d failures" % (n, worst, len(bad)))
for x in bad[:10]:
    print("  " + x)
sys.exit(1 if bad or n == 0 else 0)
PYEOF
echo "$fails failures"
[[ $fails -eq 0 ]]
