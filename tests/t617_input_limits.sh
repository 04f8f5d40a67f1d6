#!/bin/bash
# tests/t617_input_limits.sh: input that no fixed capacity may drop and no parser may choke on, made here
# (too big for the bad-input corpus):
#   counts     500001 keys, 10001 [monitor.*] and 50001 [bc.*] sections are refused with exit 2 and a
#              message naming the limit; 20000 repeated --set are read (the last wins)
#   no silent  65 edge loads that sum to the load of one give the same tip deflection (to round-off), and a
#   truncation clamp given as the 65th [bc.*] section holds (the run completes)
#   slit       a point constraint at a slit with its side's label acts on that side only
#   messages   a --set value with a newline or an escape character is reported on one line with the byte
#              escaped and the reason; an --out path of 9000 characters keeps the reason at the end
#   geometry   t/R outside the verified range runs with a warning
# Timing-free: the scaling itself is bench/input_scaling.sh's.
# TEST_TIMEOUT: 300
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
cd "${DESHELL_SRC:-.}" || exit 1
W=$(mktemp -d "${TMPDIR:-/tmp}/t606.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
base() { sed 1d tests/bad_input/ok.ini; }

# expect NAME RC PATTERN -- command...: exit status and one stderr line matching PATTERN
expect() {
  local name=$1 want=$2 pat=$3
  shift 4
  "$@" > "$W/stdout" 2> "$W/stderr"
  local rc=$?
  if [[ $rc -ne $want ]]; then fail "$name: exit $rc, expected $want ($(head -c 300 "$W/stderr"))"; return; fi
  if [[ $want -ne 0 && $(wc -l < "$W/stderr") -ne 1 ]]; then fail "$name: $(wc -l < "$W/stderr") stderr lines"; return; fi
  if [[ -n "$pat" ]] && ! grep -Eq -- "$pat" "$W/stderr"; then fail "$name: stderr does not match /$pat/: $(head -c 300 "$W/stderr")"; return; fi
  echo "ok   $name: $(head -c 160 "$W/stderr" | head -1)"
}

# ---- counts ----
(base; echo "[material]"; awk 'BEGIN { for (i = 1; i <= 500001; i++) printf "k%d = 1\n", i }') > "$W/keys.ini"
expect "500001 keys" 2 'more than 500000 case keys \(DS_PARAMS_MAX_ENTRIES\)' -- "$BIN" run "$W/keys.ini" -q --out "$W/o"
(base; awk 'BEGIN { for (i = 1; i <= 10001; i++) printf "[monitor.m%d]\ntype = point\npoint = 0.01, 0.005, 0\ncomp = uz\n", i }') > "$W/mon.ini"
expect "10001 monitors" 2 '\[monitor\.m10001\] type = point: more than 10000 \[monitor\.\*\] sections: a history has at most 10000 monitor columns$' -- "$BIN" run "$W/mon.ini" -q --out "$W/o"
# ok.ini has [bc.left]: b50000 is the 50001st [bc.*] section
(base; awk 'BEGIN { for (i = 1; i <= 50001; i++) printf "[bc.b%d]\ntype = fix\nlabel = right\nuz = 0\n", i }') > "$W/bc.ini"
expect "50001 bc sections" 2 '\[bc\.b50000\] type = fix: more than 50000 \[bc\.\*\] sections: a scene may have at most 50000$' -- "$BIN" run "$W/bc.ini" -q --out "$W/o"
sets=()
for i in $(seq 1 20000); do sets+=(--set "solver.steps=$((i % 3 + 1))"); done
expect "20000 --set" 0 '' -- "$BIN" run tests/bad_input/ok.ini "${sets[@]}" -q --out "$W/sets"
rows=$(($(wc -l < "$W/sets/history.csv") - 1))
[[ $rows -eq 3 ]] || fail "20000 --set: the last (solver.steps = 3) did not win: $rows history rows"

# ---- no silent truncation ----
mon='[monitor.uz_tip]
type = edge_mean
label = right
comp = uz'
(base; echo "$mon") > "$W/one.ini"
(base | sed '/^\[force.tip\]/,$d'; echo "[solver]"; echo "steps = 2"; echo "$mon"
 awk 'BEGIN { for (i = 1; i <= 65; i++) printf "[force.f%d]\ntype = edge\nlabel = right\nvalue = 0, 0, %.17g\n", i, -1.0 / 65 }') > "$W/many.ini"
"$BIN" run "$W/one.ini" -q --out "$W/one" || fail "one load: exit $?"
"$BIN" run "$W/many.ini" -q --out "$W/many" || fail "65 loads: exit $?"
"$PY" - "$W/one/history.csv" "$W/many/history.csv" <<'EOF' || fail "65 loads: the tip deflection differs from one load's"
import csv, math, sys
a = list(csv.DictReader(open(sys.argv[1])))[-1]["uz_tip"]
b = list(csv.DictReader(open(sys.argv[2])))[-1]["uz_tip"]
a, b = float(a), float(b)
# 65 loads summed in floating point: round-off of the load vector only (measured ~1e-15 relative)
ok = math.isfinite(a) and math.isfinite(b) and a < 0 and abs(a - b) <= 1e-12 * abs(a)
print("     tip deflection: one load %.17g, 65 loads %.17g (relative difference %.2e)" % (a, b, abs(a - b) / abs(a)))
sys.exit(0 if ok else 1)
EOF
(base | sed '/^\[bc.left\]/,/^label = left/d'
 awk 'BEGIN { for (i = 1; i <= 64; i++) printf "[bc.r%d]\ntype = fix\nlabel = right\nux = 0\n", i }'
 printf '[bc.zz_clamp]\ntype = clamped\nlabel = left\n') > "$W/bc65.ini"
expect "the 65th bc is the clamp" 0 '' -- "$BIN" run "$W/bc65.ini" -q --out "$W/bc65"

# ---- slit ----
cat > "$W/slit.ini" <<EOF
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
[bc.pin]
type = fix
point = 0.01, 0.005, 0
label = seam_a
ux = 0
uy = 0
uz = 0
[force.push]
type = point
point = 0.01, 0.005, 0
label = seam_b
value = 0, 0, 1e-4
[monitor.uz_a]
type = point
point = 0.01, 0.005, 0
label = seam_a
comp = uz
[monitor.uz_b]
type = point
point = 0.01, 0.005, 0
label = seam_b
comp = uz
[solver]
steps = 1
EOF
if "$BIN" run "$W/slit.ini" -q --out "$W/slit"; then
  "$PY" - "$W/slit/history.csv" <<'EOF' || fail "slit: the labelled points did not act on their sides"
import csv, sys
r = list(csv.DictReader(open(sys.argv[1])))[-1]
a, b = float(r["uz_a"]), float(r["uz_b"])
print("     slit: uz on seam_a %g (pinned), on seam_b %g (pushed)" % (a, b))
sys.exit(0 if a == 0.0 and b > 1e-9 else 1)
EOF
else
  fail "slit: exit $?"
fi

# ---- messages ----
expect "--set with a newline" 2 '^deshell: error: --set material\.mu=1e5\\n2: byte 0x0a at position 4 of the value is not text' -- \
  "$BIN" run tests/bad_input/ok.ini --set "material.mu=1e5
2" -q --out "$W/o"
expect "--set with ESC" 2 '^deshell: error: --set material\.law=neo\\x1b\[31mhooke: byte 0x1b at position 4 of the value is not text' -- \
  "$BIN" run tests/bad_input/ok.ini --set "material.law=neo$(printf '\033')[31mhooke" -q --out "$W/o"
grep -q $'\033' "$W/stderr" && fail "--set with ESC: the escape byte reached stderr"
long="$W/$(printf 'a%.0s' $(seq 1 9000))/x"
expect "9000-character --out" 2 "File name too long\$" -- "$BIN" run tests/bad_input/ok.ini -q --out "$long"

# ---- geometry warning ----
"$BIN" run tests/bad_input/thick_sphere.ini --set geometry.t=0.004 --set solver.steps=1 --out "$W/thick" > /dev/null 2> "$W/stderr"
grep -q "warning: t/R = 0.2 is outside the range the model is verified for" "$W/stderr" || fail "t/R = 0.2: no warning"

echo "$fails failures"
[[ $fails -eq 0 ]]
