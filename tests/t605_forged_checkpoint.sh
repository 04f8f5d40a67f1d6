#!/bin/bash
# tests/t605_forged_checkpoint.sh: `deshell run --restart` on forged checkpoints. Each forgery is a real
# restart.bin with one field changed and its FNV-1a hash recomputed (the hash is no protection: anyone can
# make it match), so every one reaches the reader's checks; each must end with exit 2 and a one-line
# message naming the file and what is wrong, never a crash or a sanitizer report, never exit 0, and leave
# the output folder unchanged. Two base checkpoints:
#   P: the plate of cases/plate_pullin.ini by arc-length, stopped by its step budget after 6 steps
#      (solver.max_steps = 6: exit 3, checkpoint of step 6);
#   S: tests/viz_staged.ini (forces, then voltage), completed (checkpoint of the end of stage 2 at step 15).
# Forgeries: a parameter text length of -1 (the write before the heap buffer) or past the end, a NUL in it;
# step counts that overflow an int (INT_MAX with done = 1: "completed at step -2147483647"), step_off past
# INT_MAX - step, step 0; model counts that differ or whose product overflows (nelem nY), nfree = -1; stage
# 7, method 5, target 0, level > step, neg_prev -5, done 2, switched 2, ncritical > step, cuts -1; NaN
# lambda, dl = 0, ds = -1, psi = inf, NaN in x, in the locals and in the direction; a truncated file and one
# with bytes appended; a checkpoint of another step than the history's last row (lambda differs), and one
# whose history.csv is gone; restart.bin a symbolic link, a FIFO (must not block) and a 2 GB sparse file
# (refused before it is read). Controls: the unforged P continues to the end (exit 0), P with only its hash
# recomputed too, and S says "completed ... nothing to do" (exit 0).
# TEST_TIMEOUT: 600
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
cd "${DESHELL_SRC:-.}" || exit 1
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t605.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }

P=(cases/plate_pullin.ini)
S=(tests/viz_staged.ini)
"$BIN" run "${P[@]}" -q --out "$WORK/P" --set solver.max_steps=6 2> "$WORK/P.err"
rc=$?
[[ $rc -eq 3 && -f $WORK/P/restart.bin ]] || fail "P: the budget-stopped run: exit $rc, $(cat "$WORK/P.err")"
"$BIN" run "${S[@]}" -q --out "$WORK/S" || fail "S: the staged run failed"
[[ -f $WORK/S/restart.bin ]] || { fail "S: no checkpoint"; exit 1; }
cp "$WORK/P/restart.bin" "$WORK/P.bin"
cp "$WORK/S/restart.bin" "$WORK/S.bin"

# forge SRC DST FIELD=VALUE...: a copy of checkpoint SRC with header fields (names of runtime/io/restart.h) or
# array entries (x0, Y0, tx0: the first entry) set, or truncate=N / append=N bytes / nul (a NUL in the
# parameter text), then the hash recomputed
forge() {
  "$PY" - "$@" << 'EOF'
import struct, sys
src, dst, edits = sys.argv[1], sys.argv[2], sys.argv[3:]
b = bytearray(open(src, "rb").read())
INTS = "method nfree step target neg_prev switched ncritical cuts done level ndof nelem nY params_len stage step_off".split()
DBLS = "dl ds ds1 psi tl lambda stop_start stage_end0 stage_end1 stage_end2 stage_end3".split()
OI, OD = 28, 28 + 4 * len(INTS)
OT = OD + 8 * len(DBLS)
def geti(n): return struct.unpack_from("<i", b, OI + 4 * INTS.index(n))[0]
plen, nfree, ndof = geti("params_len"), geti("nfree"), geti("ndof")
arrays = {"tx0": OT + plen, "x0": OT + plen + 8 * nfree, "Y0": OT + plen + 8 * (nfree + ndof)}
body = b[:-8]
for e in edits:
    k, v = e.split("=")
    if k in INTS:
        struct.pack_into("<i", body, OI + 4 * INTS.index(k), int(v))
    elif k in DBLS:
        struct.pack_into("<d", body, OD + 8 * DBLS.index(k), float(v))
    elif k in arrays:
        struct.pack_into("<d", body, arrays[k], float(v))
    elif k == "truncate":
        del body[len(body) - int(v):]
    elif k == "append":
        body += bytes(int(v))
    elif k == "nul":
        body[OT + int(v)] = 0
    else:
        sys.exit("forge: unknown field " + k)
h = 1469598103934665603
for c in body:
    h = ((h ^ c) * 1099511628211) % (1 << 64)
open(dst, "wb").write(bytes(body) + struct.pack("<Q", h))
EOF
}

sums() { md5sum "$1/history.csv" "$1/solution.h5" "$1/solution.xdmf" 2> /dev/null; }

# refused NAME PATTERN BASE(P|S) restart.bin-file: restart from a copy of the base folder with that checkpoint;
# exit 2, one line, PATTERN in it, no sanitizer report, folder unchanged
refused() {
  local name=$1 pattern=$2 base=$3 bin=$4
  local d=$WORK/run_$name
  rm -rf "$d"
  cp -a "$WORK/$base" "$d"
  [[ -n $bin ]] && cp "$bin" "$d/restart.bin"
  local before
  before=$(sums "$d")
  local args=("${P[@]}")
  [[ $base == S ]] && args=("${S[@]}")
  timeout 60 "$BIN" run "${args[@]}" -q --restart "$d" > "$WORK/out" 2> "$WORK/err"
  local rc=$?
  echo "$name: exit $rc: $(head -c 300 "$WORK/err" | head -n 1)"
  [[ $rc -eq 2 ]] || fail "$name: exit $rc, expected 2"
  [[ $(wc -l < "$WORK/err") -eq 1 ]] || fail "$name: $(wc -l < "$WORK/err") lines on stderr, expected one"
  grep -q -- "$pattern" "$WORK/err" || fail "$name: the message does not say '$pattern'"
  grep -Eq 'runtime error|AddressSanitizer|LeakSanitizer|Segmentation' "$WORK/err" && fail "$name: sanitizer report"
  [[ $(sums "$d") == "$before" ]] || fail "$name: the refused restart changed the output folder"
  rm -rf "$d"
}

# forged NAME PATTERN BASE FIELD=VALUE...
forged() {
  local name=$1 pattern=$2 base=$3
  shift 3
  forge "$WORK/$base.bin" "$WORK/$name.bin" "$@" || { fail "$name: forge failed"; return; }
  refused "$name" "$pattern" "$base" "$WORK/$name.bin"
}

forged plen_minus1 "params_len = -1: outside" P params_len=-1
forged plen_huge "params_len = 2147483647: outside" P params_len=2147483647
forged plen_nul "parameter text contains a NUL" P nul=5
forged step_intmax "step = 2147483647: outside" S step=2147483647
forged step_zero "step = 0: outside" P step=0
forged step_off_overflow "step_off = 2147483640: outside" S step_off=2147483640
forged nfree_minus1 "checkpoint of a model with" P nfree=-1
forged ndof_other "checkpoint of a model with" P ndof=7
forged nelem_nY_overflow "checkpoint of a model with" P nelem=65536 nY=65536
forged stage_7 "load stage 8 of a case with 1" P stage=7
forged method_5 "checkpoint of a path by 5" P method=5
forged target_0 "target = 0: outside" P target=0
forged level "level = 100: outside" P level=100
forged neg_prev "neg_prev = -5: outside" P neg_prev=-5
forged done_2 "done = 2: outside" P done=2
forged switched_2 "switched = 2: outside" P switched=2
forged ncritical "ncritical = 50: outside" P ncritical=50
forged cuts "cuts = -1: outside" P cuts=-1
forged lambda_nan "lambda = nan: must be finite" P lambda=nan
forged dl_zero "dl = 0: must be finite and positive" P dl=0
forged ds_neg "ds = -1: must be finite and positive" P ds=-1
forged psi_inf "psi = inf: must be finite and positive" P psi=inf
forged x_nan "x\[0\] = nan: not finite" P x0=nan
forged Y_inf "Y\[0\] = inf: not finite" P Y0=inf
forged tx_nan "tx\[0\] = nan: not finite" P tx0=nan
forged truncated "size .* does not match its header" P truncate=8
forged appended "size .* does not match its header" P append=16
forged stage_end_nan "stage_end\[0\] = nan: must be finite" S stage_end0=nan
# a valid checkpoint of another state than the history's: the step's row has another lambda
forged other_step "does not belong to this output" S step=9 level=9
forged other_lambda "does not belong to this output" P lambda=0.5
# the completed staged run whose history is gone (a refused writer once deleted it): not "nothing to do"
rm -rf "$WORK/S_nohist" && cp -a "$WORK/S" "$WORK/S_nohist" && rm "$WORK/S_nohist/history.csv"
"$BIN" run "${S[@]}" -q --restart "$WORK/S_nohist" 2> "$WORK/err"
rc=$?
echo "history gone: exit $rc: $(head -n 1 "$WORK/err")"
[[ $rc -eq 2 ]] && grep -q "history.csv" "$WORK/err" || fail "history gone: exit $rc, expected 2 naming history.csv"

# restart.bin that is not a regular file of its own
mkdir -p "$WORK/links"
cp "$WORK/P.bin" "$WORK/links/elsewhere.bin"
rm -rf "$WORK/run_link" && cp -a "$WORK/P" "$WORK/run_link" && rm "$WORK/run_link/restart.bin" &&
  ln -s "$WORK/links/elsewhere.bin" "$WORK/run_link/restart.bin"
"$BIN" run "${P[@]}" -q --restart "$WORK/run_link" 2> "$WORK/err"
rc=$?
echo "symlink: exit $rc: $(head -n 1 "$WORK/err")"
[[ $rc -eq 2 ]] && grep -q "symbolic link" "$WORK/err" || fail "restart.bin a symbolic link: exit $rc"
rm -rf "$WORK/run_fifo" && cp -a "$WORK/P" "$WORK/run_fifo" && rm "$WORK/run_fifo/restart.bin" && mkfifo "$WORK/run_fifo/restart.bin"
timeout 20 "$BIN" run "${P[@]}" -q --restart "$WORK/run_fifo" 2> "$WORK/err"
rc=$?
echo "fifo: exit $rc: $(head -n 1 "$WORK/err")"
[[ $rc -eq 2 ]] && grep -q "not a regular file" "$WORK/err" || fail "restart.bin a FIFO: exit $rc (124: it blocked)"
rm -rf "$WORK/run_big" && cp -a "$WORK/P" "$WORK/run_big" && truncate -s 2G "$WORK/run_big/restart.bin"
timeout 20 "$BIN" run "${P[@]}" -q --restart "$WORK/run_big" 2> "$WORK/err"
rc=$?
echo "2 GB: exit $rc: $(head -n 1 "$WORK/err")"
[[ $rc -eq 2 ]] && grep -q "bytes: a checkpoint of this case has at most" "$WORK/err" || fail "a 2 GB restart.bin: exit $rc"
rm -rf "$WORK/run_fifo" "$WORK/run_big" "$WORK/run_link"

# controls: the genuine checkpoints are accepted
forge "$WORK/P.bin" "$WORK/P_rehash.bin" || fail "forge without edits failed"
cmp -s "$WORK/P.bin" "$WORK/P_rehash.bin" || fail "forge: recomputing the hash changed the file (the forger is wrong)"
"$BIN" run "${S[@]}" -q --restart "$WORK/S" 2> "$WORK/err" > /dev/null
rc=$?
[[ $rc -eq 0 ]] || fail "S: the completed run's restart: exit $rc: $(cat "$WORK/err")"
"$BIN" run "${P[@]}" --restart "$WORK/P" > /dev/null 2> "$WORK/err"
rc=$?
grep -q "restart: continuing the run" "$WORK/err" && [[ $rc -eq 0 ]] ||
  fail "P: the genuine checkpoint did not continue to the end: exit $rc: $(tail -n 2 "$WORK/err")"
echo "controls: S completed (nothing to do), P continued to the end (exit $rc, $(($(wc -l < "$WORK/P/history.csv") - 1)) rows)"

if [[ $fails -gt 0 ]]; then
  echo "$fails failure(s)"
  exit 1
fi
echo "all forged checkpoints refused"
