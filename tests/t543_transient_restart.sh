#!/bin/bash
# tests/t543_transient_restart.sh: a transient run (solver.method = transient) stopped in the middle and
# continued with `deshell run CASE --restart DIR` reproduces the uninterrupted run bit for bit: every history
# column but wall_s and every field of every saved step (the checkpoint holds the committed dofs, the viscous
# history of every quadrature point and the time integrator's state: velocity, acceleration, the last residual,
# the last increments and steps of the error estimate).
#   C: creep of the viscous plate (cases/creep_uniform.ini with its static ramp in 40 load steps, then the
#      quasi-static time integration with adaptive steps and the trapezoidal rule): killed with SIGKILL in the
#      ramp (a checkpoint of the load path with internal variables), stopped by its budget in the time
#      integration (time.max_steps = 6), then continued to the end.
#   G: dynamics with a viscous branch (cases/plate_vibration.ini with generalised-alpha rho_inf = 0.6,
#      adaptive steps and a branch of tau = 10 ms; the averaged edge normals refreshed lazily, so they are
#      part of the checkpoint): stopped by time.max_steps = 5, killed with SIGKILL in the continued run,
#      continued to the end.
# Then forged phase-1 checkpoints (the hash recomputed, as in t605) are refused with exit 2 and one line that
# names what is wrong, the output folder unchanged: phase 2, target 1 (the path fields of a time step are 0), a
# NaN internal variable, a NaN velocity, a time step dt = 0, the integrator's step count off by one, and a
# changed key of the time integration (time.internal): the key is named.
# TEST_TIMEOUT: 600
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
cd "${DESHELL_SRC:-.}" || exit 1
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t543.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
fails=0
. tests/testutil.sh
tres_init
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
"$PY" -c 'import h5py' 2> /dev/null || { echo "FAIL $PY has no h5py (Debian package python3-h5py)"; exit 1; }

rows() { if [[ -f $1/history.csv ]]; then echo $(($(wc -l < "$1/history.csv") - 1)); else echo 0; fi; }

# same NAME REF RUN: RUN's history (all columns but wall_s) and fields equal REF's bit for bit
same() {
  local name=$1
  "$PY" - "$2" "$3" > "$WORK/cmp.out" << 'EOF'
import csv, sys, h5py, numpy as np
A, B = sys.argv[1], sys.argv[2]
a = list(csv.reader(open(A + "/history.csv")))
b = list(csv.reader(open(B + "/history.csv")))
if a[0] != b[0] or len(a) != len(b) or len(a) < 3:
    print("history: %d vs %d rows, headers equal: %s" % (len(a), len(b), a[0] == b[0]))
    print("FIGURES %d 0 nan nan" % (len(b) - 1))
    sys.exit(1)
wi = a[0].index("wall_s")
rows = sum(1 for ra, rb in zip(a[1:], b[1:]) if [x for i, x in enumerate(ra) if i != wi] != [x for i, x in enumerate(rb) if i != wi])
fa, fb = h5py.File(A + "/solution.h5", "r"), h5py.File(B + "/solution.h5", "r")
ga = sorted(k for k in fa if k.startswith("step"))
gb = sorted(k for k in fb if k.startswith("step"))
diff = 0 if ga == gb else 1
for g in ga if ga == gb else []:
    if sorted(fa[g]) != sorted(fb[g]):
        diff += 1
        continue
    for n in fa[g]:
        x, y = fa[g][n][...], fb[g][n][...]
        if x.shape != y.shape or x.tobytes() != y.tobytes():
            diff += 1
print("%d rows (%d differ), %d step groups (%d fields or groups differ)" % (len(a) - 1, rows, len(ga), diff))
print("FIGURES %d %d %d %d" % (len(a) - 1, len(ga), rows, diff))
EOF
  local rc=$? figs
  grep -v '^FIGURES' "$WORK/cmp.out"
  figs=($(sed -n 's/^FIGURES //p' "$WORK/cmp.out"))
  tinfo "$name" "history rows" "${figs[0]:-nan}"
  tinfo "$name" "step groups" "${figs[1]:-nan}"
  tfig "$name" "rows that differ" "${figs[2]:-nan}" "==" 0 && tfig "$name" "fields that differ" "${figs[3]:-nan}" "==" 0 &&
    [[ $rc -eq 0 ]]
}

# budget RC NAME DIR ARGS...: a run (new, or --restart DIR) that must end with exit RC
budget() {
  local want=$1 name=$2
  shift 2
  "$BIN" run "$@" -q 2> "$WORK/err"
  local rc=$?
  [[ $rc -eq $want ]] || fail "$name: exit $rc, expected $want: $(head -n 2 "$WORK/err")"
}

# kill_after N DIR ARGS...: deshell run ARGS in the background, SIGKILL once DIR/history.csv has N rows; fails if
# the run ended by itself
kill_after() {
  local n=$1 out=$2
  shift 2
  "$BIN" run "$@" -q > /dev/null 2>&1 &
  local pid=$! t=0
  while [[ $(rows "$out") -lt $n ]] && kill -0 $pid 2> /dev/null && [[ $t -lt 120000 ]]; do
    sleep 0.005
    t=$((t + 5))
  done
  kill -9 $pid 2> /dev/null
  { wait $pid; } 2> /dev/null
  local rc=$?
  echo "$out: killed at $(rows "$out") rows (exit $rc)"
  [[ $rc -eq 137 ]] || fail "$out: the run was not killed (exit $rc): it ended before $n rows"
}

# ---- C: creep, killed in the static ramp, stopped in the time integration ----
C=(cases/creep_uniform.ini --set solver.steps=40)
"$BIN" run "${C[@]}" -q --out "$WORK/C_ref" || fail "C: uninterrupted run failed"
kill_after 10 "$WORK/C" "${C[@]}" --out "$WORK/C"
r=$(rows "$WORK/C")
[[ $r -lt 40 ]] || fail "C: killed after the ramp ($r rows): the phase-0 checkpoint is not tested"
budget 3 "C: stop in the time integration" "${C[@]}" --restart "$WORK/C" --set time.max_steps=6
[[ $(rows "$WORK/C") -eq 46 ]] || fail "C: $(rows "$WORK/C") rows after the time budget, expected 40 + 6"
cp "$WORK/C/restart.bin" "$WORK/C.bin"
cp -a "$WORK/C" "$WORK/C_mid"
budget 0 "C: to the end" "${C[@]}" --restart "$WORK/C"
same C "$WORK/C_ref" "$WORK/C" || fail "C: the continued creep differs from the uninterrupted one"

# ---- G: generalised-alpha with a viscous branch, stopped by its budget and killed ----
G=(cases/plate_vibration.ini --set time.end=0.03 --set time.integrator=galpha --set time.rho_inf=0.6
   --set time.adapt=on --set time.tol=1e-7 --set output.every=3 --set viscous.b1.law=neohooke
   --set viscous.b1.mu=3e4 --set viscous.b1.tau=0.01)
"$BIN" run "${G[@]}" -q --out "$WORK/G_ref" || fail "G: uninterrupted run failed"
nref=$(rows "$WORK/G_ref")
echo "G: $nref rows uninterrupted"
[[ $nref -ge 20 ]] || fail "G: only $nref time steps: too few to stop in the middle"
budget 3 "G: time budget" "${G[@]}" --out "$WORK/G" --set time.max_steps=5
kill_after 12 "$WORK/G" "${G[@]}" --restart "$WORK/G"
budget 0 "G: to the end" "${G[@]}" --restart "$WORK/G"
same G "$WORK/G_ref" "$WORK/G" || fail "G: the continued dynamics differs from the uninterrupted one"

# ---- forged phase-1 checkpoints of C (stopped after time step 6) ----
# forge SRC DST EDIT...: header fields by name (phase, target), zint0, the time state's entries z<i> (0
# integrator, 1 nfree, 2 step, ..., 7 dt) and v0 (the first velocity), then the hash recomputed
forge() {
  "$PY" - "$@" << 'EOF'
import struct, sys
src, dst, edits = sys.argv[1], sys.argv[2], sys.argv[3:]
b = bytearray(open(src, "rb").read())
assert struct.unpack_from("<I", b, 16)[0] == 2, "not a version 2 checkpoint"
INTS = "method nfree step target neg_prev switched ncritical cuts done level ndof nelem nY params_len stage step_off".split()
OI = 28
OT = OI + 4 * 16 + 8 * 11
def geti(n): return struct.unpack_from("<i", b, OI + 4 * INTS.index(n))[0]
plen, nfree, ndof, nelem, nY = (geti(k) for k in ("params_len", "nfree", "ndof", "nelem", "nY"))
OX = OT + plen + 8 * (nfree + ndof + nelem * nY)
ni, nt = struct.unpack_from("<QQ", b, OX + 4)
OZ = OX + 20
OS = OZ + 8 * ni
body = b[:-8]
for e in edits:
    k, v = e.split("=")
    if k in INTS:
        struct.pack_into("<i", body, OI + 4 * INTS.index(k), int(v))
    elif k == "phase":
        struct.pack_into("<i", body, OX, int(v))
    elif k == "zint0":
        struct.pack_into("<d", body, OZ, float(v))
    elif k == "v0":
        struct.pack_into("<d", body, OS + 8 * 11, float(v))
    elif k.startswith("z"):
        struct.pack_into("<d", body, OS + 8 * int(k[1:]), float(v))
    else:
        sys.exit("forge: unknown field " + k)
h = 1469598103934665603
for c in body:
    h = ((h ^ c) * 1099511628211) % (1 << 64)
open(dst, "wb").write(bytes(body) + struct.pack("<Q", h))
EOF
}
sums() { md5sum "$1/history.csv" "$1/solution.h5" "$1/solution.xdmf" 2> /dev/null; }
# refused NAME PATTERN EDIT...: C_mid with the forged checkpoint: exit 2, one line with PATTERN, folder unchanged
refused() {
  local name=$1 pattern=$2
  shift 2
  local d=$WORK/F_$name
  rm -rf "$d"
  cp -a "$WORK/C_mid" "$d"
  if [[ $# -gt 0 && $1 != --set ]]; then
    forge "$WORK/C.bin" "$d/restart.bin" "$@" || { fail "$name: forge failed"; return; }
    set --
  fi
  local before
  before=$(sums "$d")
  timeout 60 "$BIN" run "${C[@]}" "$@" -q --restart "$d" > /dev/null 2> "$WORK/err"
  local rc=$?
  echo "$name: exit $rc: $(head -n 1 "$WORK/err")"
  [[ $rc -eq 2 ]] || fail "$name: exit $rc, expected 2"
  [[ $(wc -l < "$WORK/err") -eq 1 ]] || fail "$name: $(wc -l < "$WORK/err") lines on stderr, expected one"
  grep -q -- "$pattern" "$WORK/err" || fail "$name: the message does not say '$pattern'"
  [[ $(sums "$d") == "$before" ]] || fail "$name: the refused restart changed the output folder"
}
refused phase_2 "phase = 2: outside" phase=2
refused target_1 "target = 1: outside \[0, 0\]" target=1
refused zint_nan "zint\[0\] = nan: not finite" zint0=nan
refused velocity_nan "ztime\[11\] = nan: not finite" v0=nan
refused dt_zero "restart.bin: time state: t = .*dt = 0" z7=0
refused step_off_by_one "at step 7; .*the checkpoint's step is 6" z2=7
refused internal "time.internal" --set time.internal=euler

tres_done
if [[ $fails -gt 0 ]]; then
  echo "$fails failure(s)"
  exit 1
fi
echo "all transient restart checks passed"
