#!/bin/bash
# tests/t606_two_writers.sh: a second writer into the same --out is refused and changes nothing, and the
# files of an output folder are never followed through a symbolic link. The windows are forced with the
# writer's test hooks (runtime/io/output.h): DESHELL_TEST_HOLD_BEFORE_LOCK / _AFTER_LOCK name a file while
# which exists a run waits just before / after it takes the folder's lock; the test removes it to let the
# run go on, so the order of events does not depend on the machine's speed.
#   1. A new run A into a finished run's folder is held with the lock taken, before it has replaced
#      anything; meanwhile a second run and a --restart into that folder exit 2 ("in use by another
#      writer"), and the folder is byte for byte the finished run's; then A completes (exit 0, all its rows).
#   2. The race of a first run into an empty folder: the second writer B has made the folder and is held
#      before its lock; the first writer A starts, creates its files and writes rows; B is let go, is
#      refused (exit 2) and must not have removed A's history.csv (or any file); A completes with every
#      row, and a --restart of it says "completed" (not on a destroyed history).
#   3. history.csv, solution.h5, solution.xdmf and restart.bin of a folder are symbolic links to files
#      elsewhere: a new run replaces the links by its own files and leaves the targets alone; a --restart
#      refuses a linked history.csv (exit 2).
# TEST_TIMEOUT: 300
set -u
BIN=${DESHELL_BIN:-build/deshell}
cd "${DESHELL_SRC:-.}" || exit 1
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t606.XXXXXX") || exit 1
pids=()
trap 'for p in "${pids[@]}"; do kill -9 "$p" 2> /dev/null; done; rm -rf "$WORK"' EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
S=(tests/viz_staged.ini)
rows() { if [[ -f $1/history.csv ]]; then echo $(($(wc -l < "$1/history.csv") - 1)); else echo 0; fi; }
sums() { (cd "$1" && md5sum history.csv solution.h5 solution.xdmf restart.bin 2> /dev/null); }
# wait_for FILE PATTERN: until FILE has a line matching PATTERN (at most 60 s)
wait_for() {
  local t=0
  until grep -q -- "$2" "$1" 2> /dev/null; do
    sleep 0.02
    t=$((t + 1))
    [[ $t -lt 3000 ]] || return 1
  done
}
# expect_busy NAME ARGS...: deshell ARGS exits 2 saying the folder is in use
expect_busy() {
  local name=$1
  shift
  timeout 60 "$BIN" "$@" -q > /dev/null 2> "$WORK/$name.err"
  local rc=$?
  echo "$name: exit $rc: $(head -n 1 "$WORK/$name.err")"
  [[ $rc -eq 2 ]] || fail "$name: exit $rc, expected 2"
  grep -q "in use by another writer" "$WORK/$name.err" || fail "$name: the message does not say 'in use by another writer'"
}

# ---- 1: the second writer inside the first one's window (lock taken, nothing replaced yet) ----
D=$WORK/D
"$BIN" run "${S[@]}" -q --out "$D" || fail "1: the first run failed"
ref=$(sums "$D")
touch "$WORK/gate1"
DESHELL_TEST_HOLD_AFTER_LOCK=$WORK/gate1 "$BIN" run "${S[@]}" --out "$D" > /dev/null 2> "$WORK/A1.err" &
a=$!
pids+=("$a")
wait_for "$WORK/A1.err" "test hook DESHELL_TEST_HOLD_AFTER_LOCK" || fail "1: A never reported its hold"
expect_busy "1: second run" run "${S[@]}" --out "$D"
[[ $(sums "$D") == "$ref" ]] || fail "1: the refused second run changed the folder"
expect_busy "1: --restart" run "${S[@]}" --restart "$D"
[[ $(sums "$D") == "$ref" ]] || fail "1: the refused restart changed the folder"
kill -0 "$a" 2> /dev/null || fail "1: A ended while it was held"
rm "$WORK/gate1"
wait "$a"
rc=$?
[[ $rc -eq 0 ]] || fail "1: A: exit $rc: $(grep error "$WORK/A1.err")"
[[ $(rows "$D") -eq 15 ]] || fail "1: A wrote $(rows "$D") rows, expected 15"
[[ -f $D/restart.bin ]] || fail "1: A left no checkpoint"
echo "1: A completed with $(rows "$D") rows after refusing two writers"

# ---- 2: the race of the first run into an empty folder ----
E=$WORK/E
LONG=(--set load.stage_steps=100,200 --set output.every=0)
touch "$WORK/gate2"
DESHELL_TEST_HOLD_BEFORE_LOCK=$WORK/gate2 "$BIN" run "${S[@]}" "${LONG[@]}" --out "$E" > /dev/null 2> "$WORK/B2.err" &
b=$!
pids+=("$b")
wait_for "$WORK/B2.err" "test hook DESHELL_TEST_HOLD_BEFORE_LOCK" || fail "2: B never reported its hold"
"$BIN" run "${S[@]}" "${LONG[@]}" -q --out "$E" 2> "$WORK/A2.err" &
a=$!
pids+=("$a")
t=0
while [[ $(rows "$E") -lt 3 ]] && kill -0 "$a" 2> /dev/null && [[ $t -lt 3000 ]]; do
  sleep 0.01
  t=$((t + 1))
done
[[ $(rows "$E") -ge 3 ]] || fail "2: A did not start writing rows"
rm "$WORK/gate2"
wait "$b"
rc=$?
echo "2: B: exit $rc: $(grep error "$WORK/B2.err")"
kill -0 "$a" 2> /dev/null || fail "2: A ended before B was refused (300 steps in less time than B took to fail)"
[[ -f $E/history.csv && -f $E/solution.h5 && -f $E/solution.xdmf ]] || fail "2: B removed files of A"
[[ $rc -eq 2 ]] && grep -q "in use by another writer" "$WORK/B2.err" || fail "2: B: exit $rc, expected 2 (in use)"
wait "$a"
rc=$?
[[ $rc -eq 0 ]] || fail "2: A: exit $rc: $(cat "$WORK/A2.err")"
[[ $(rows "$E") -eq 300 ]] || fail "2: A's history has $(rows "$E") rows, expected 300"
before=$(sums "$E")
"$BIN" run "${S[@]}" "${LONG[@]}" --restart "$E" > /dev/null 2> "$WORK/R2.err"
rc=$?
[[ $rc -eq 0 ]] && grep -q "completed at step 300" "$WORK/R2.err" || fail "2: restart of A: exit $rc: $(cat "$WORK/R2.err")"
[[ $(sums "$E") == "$before" ]] || fail "2: the restart of a completed run changed it"
echo "2: B refused, A completed with $(rows "$E") rows; its restart: $(grep -o 'completed at step [0-9]*' "$WORK/R2.err")"

# ---- 3: symbolic links in the folder ----
L=$WORK/L
V=$WORK/victims
mkdir -p "$V"
cp -a "$D" "$L"
for f in history.csv solution.h5 solution.xdmf restart.bin; do
  echo "not deshell's: $f" > "$V/$f"
  rm "$L/$f"
  ln -s "$V/$f" "$L/$f"
done
"$BIN" run "${S[@]}" -q --out "$L" || fail "3: the run over links failed"
for f in history.csv solution.h5 solution.xdmf restart.bin; do
  [[ $(cat "$V/$f") == "not deshell's: $f" ]] || fail "3: the target of the linked $f was written"
  [[ -f $L/$f && ! -L $L/$f ]] || fail "3: $f is not a regular file of the run"
done
[[ $(rows "$L") -eq 15 ]] || fail "3: $(rows "$L") rows"
mv "$L/history.csv" "$V/real_history.csv"
ln -s "$V/real_history.csv" "$L/history.csv"
"$BIN" run "${S[@]}" -q --restart "$L" 2> "$WORK/L.err"
rc=$?
echo "3: --restart with a linked history.csv: exit $rc: $(head -n 1 "$WORK/L.err")"
[[ $rc -eq 2 ]] && grep -q "symbolic link" "$WORK/L.err" || fail "3: restart with a linked history.csv: exit $rc"

if [[ $fails -gt 0 ]]; then
  echo "$fails failure(s)"
  exit 1
fi
echo "all two-writer and link checks passed"
