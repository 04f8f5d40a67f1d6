#!/bin/bash
# tests/t618_console.sh: what `deshell run` tells its user, and its exit policy.
#   unstable   load control past the strip's buckling load (cases/euler_strip.ini with solver.method = load):
#              exit 0, a warning at the step and in the summary naming the bracket of lambda, the history's
#              critical column 4 at that step; solver.on_unstable = stop ends the run there with exit 3
#   console    the summary is not a warning; one progress line per step in a log (percent, lambda, V, Newton
#              iterations, elapsed and remaining time); -q prints nothing on success; no source locations
#              without -v, and with -v they are there
#   critical   the critical point's line in the step log and in the summary give the same voltage and
#              bracket (cases/plate_pullin.ini)
#   regions    a [voltage.NAME] region without load.V: its column V_NAME and V are its voltage
#   --case     a second case file layered over the first
# TEST_TIMEOUT: 300
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
cd "${DESHELL_SRC:-.}" || exit 1
W=$(mktemp -d "${TMPDIR:-/tmp}/t618.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
col() { # history, row (1-based data row), column name
  "$PY" -c 'import csv, sys; r = list(csv.DictReader(open(sys.argv[1]))); print(r[int(sys.argv[2]) - 1][sys.argv[3]])' "$@"
}

# ---- unstable under load control ----
strip=(cases/euler_strip.ini --set solver.method=load --set solver.branch=off)
"$BIN" run "${strip[@]}" --out "$W/strip" > /dev/null 2> "$W/strip.err"
rc=$?
[[ $rc -eq 0 ]] || fail "unstable, warn: exit $rc"
grep -q '^deshell: warning: the path passed an instability between lambda = 0.6[0-9]* and 0.7[0-9]* without locating it (negative eigenvalues 0 -> 1 at step 7)' "$W/strip.err" ||
  fail "unstable, warn: no warning at the step"
grep -q '^deshell: warning: summary: the path passed an instability .* the end state included$' "$W/strip.err" ||
  fail "unstable, warn: the summary does not say so"
grep -q '^deshell: summary: completed at lambda = 1 ' "$W/strip.err" || fail "the summary line is missing or a warning"
[[ "$(col "$W/strip/history.csv" 7 critical)" == 4 && "$(col "$W/strip/history.csv" 6 critical)" == 0 ]] ||
  fail "unstable, warn: the history's critical column is not 4 at step 7 only"
rows=$(($(wc -l < "$W/strip/history.csv") - 1))
prog=$(grep -c '^deshell: step ' "$W/strip.err")
[[ $rows -eq 10 && $prog -eq $rows ]] || fail "progress: $prog progress lines for $rows steps"
grep -Eq '^deshell: step +7 +70\.0%  lambda 0\.7 +V 0 +newton +[0-9]+  neg 1  [0-9.]+ s elapsed, ~[0-9.]+ s left$' "$W/strip.err" ||
  fail "progress: step 7's line is not 'step 7 70.0% lambda 0.7 V 0 newton N neg 1 T elapsed, ~T left'"
"$BIN" run "${strip[@]}" --set solver.on_unstable=stop -q --out "$W/strip2" > /dev/null 2> "$W/strip2.err"
rc=$?
[[ $rc -eq 3 ]] || fail "unstable, stop: exit $rc, expected 3"
grep -q '^deshell: error: the path passed an instability .*; the run stops here (solver.on_unstable = stop)$' "$W/strip2.err" ||
  fail "unstable, stop: message: $(head -c 300 "$W/strip2.err")"
[[ $(wc -l < "$W/strip2.err") -eq 1 && $(($(wc -l < "$W/strip2/history.csv") - 1)) -eq 7 ]] ||
  fail "unstable, stop: expected one stderr line and 7 history rows"

# ---- quiet, source locations ----
"$BIN" run tests/bad_input/ok.ini -q --out "$W/q" > /dev/null 2> "$W/q.err" || fail "-q: exit $?"
[[ -s "$W/q.err" ]] && fail "-q: a successful run printed: $(head -c 200 "$W/q.err")"
plate=(cases/plate_pullin.ini --set solver.stop_value=1.3)
"$BIN" run "${plate[@]}" --out "$W/plate" > /dev/null 2> "$W/plate.err" || fail "plate: exit $?"
grep -Eq ' at [a-z]+/[a-z_]+\.c:[0-9]+' "$W/plate.err" && fail "source locations without -v: $(grep -E ' at [a-z]+/[a-z_]+\.c' "$W/plate.err" | head -1)"
"$BIN" run "${plate[@]}" -v --out "$W/plate_v" > /dev/null 2> "$W/plate_v.err" || fail "plate -v: exit $?"
grep -q '^deshell: debug: step ' "$W/plate_v.err" || fail "-v: no solver step lines"

# ---- the critical voltage, the same everywhere ----
step=$(grep 'critical point 1: limit point at V = ' "$W/plate.err" | sed 's/^.*critical point 1: //; s/; negative eigenvalues.*$//')
summ=$(grep -o 'summary: [0-9]* critical points\? located; the first: .*$' "$W/plate.err" | sed 's/.*the first: //')
[[ -n "$step" && "$step" == "$summ" ]] || fail "critical point: step log '$step', summary '$summ'"
echo "     critical point: $step"

# ---- region voltages ----
cat > "$W/region.ini" <<EOF
[mesh]
generator = file
file = $PWD/tests/bad_input/slit.msh
[geometry]
t = 0.001
[material]
law = neohooke
mu = 1e5
[bc.outer]
type = clamped
label = outer
[voltage.e]
label = shell
V = 2000
[solver]
steps = 2
EOF
if "$BIN" run "$W/region.ini" -q --out "$W/region"; then
  [[ "$(col "$W/region/history.csv" 2 V_e)" == 2000 && "$(col "$W/region/history.csv" 1 V)" == 1000 ]] ||
    fail "region: V_e and V are not the region's voltage: $(cat "$W/region/history.csv")"
else
  fail "region: exit $?"
fi

# ---- --case ----
printf '[solver]\nsteps = 3\n' > "$W/more.ini"
"$BIN" run tests/bad_input/ok.ini --case "$W/more.ini" -q --out "$W/more" || fail "--case: exit $?"
[[ $(($(wc -l < "$W/more/history.csv") - 1)) -eq 3 ]] || fail "--case: the second file's solver.steps = 3 was not used"

echo "$fails failures"
[[ $fails -eq 0 ]]
