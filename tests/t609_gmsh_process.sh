#!/bin/bash
# tests/t609_gmsh_process.sh: the Gmsh helper process dies with deshell, and mesh.trust_geo lets a trusted .geo do what the sandbox stops.
#
# 1. For SIGTERM, SIGINT and SIGKILL: `deshell run` on a .geo that loops (mesh.time_limit = 120 s) is signalled
#    once its deshell-gmsh child is running; deshell must end by that signal, and the child must be gone
#    within 5 s (it dies with its parent: PR_SET_PDEATHSIG). Before, a SIGTERM left it at 100 % CPU with
#    PPID 1.
# 2. A .geo whose SystemCall creates a file: refused without mesh.trust_geo (the file is not created), read
#    and run with mesh.trust_geo = true (exit 0, the file is created).
# 3. A .geo meshed too finely for mesh.memory_limit: a message naming the key.
# 4. deshell does not link libgmsh (start-up: only .msh/.geo scenes run the helper).
# TEST_TIMEOUT: 300
set -u
BIN=${DESHELL_BIN:-build/deshell}
cd "${DESHELL_SRC:-.}" || exit 1
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t609.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }

cat > "$WORK/loop.geo" <<'EOF'
s = 0;
For i In {1:1e12}
  s = s + i;
EndFor
EOF
cat > "$WORK/loop.ini" <<'EOF'
[mesh]
generator = file
file = loop.geo
time_limit = 120
[material]
mu = 1e5
[bc.left]
type = clamped
label = left
EOF

# pid of the deshell-gmsh child of $1, waiting up to 30 s for it to start
helper_of() {
  local i c
  for ((i = 0; i < 300; i++)); do
    c=$(pgrep -P "$1" -f deshell-gmsh | head -n 1)
    if [[ -n "$c" ]]; then echo "$c"; return 0; fi
    kill -0 "$1" 2> /dev/null || return 1
    sleep 0.1
  done
  return 1
}

# job control: background jobs keep SIGINT (a script's background jobs otherwise ignore it)
set -m
for sig in TERM INT KILL; do
  "$BIN" run "$WORK/loop.ini" -q --out "$WORK/out_$sig" > /dev/null 2>&1 &
  dpid=$!
  hpid=$(helper_of "$dpid")
  if [[ -z "$hpid" ]]; then
    fail "SIG$sig: no deshell-gmsh child of deshell ($dpid) appeared"
    kill -KILL "$dpid" 2> /dev/null
    wait "$dpid" 2> /dev/null
    continue
  fi
  sleep 0.3
  kill -"$sig" "$dpid"
  wait "$dpid" 2> /dev/null
  rc=$?
  want=$((128 + $(kill -l "$sig")))
  [[ $rc -eq $want ]] || fail "SIG$sig: deshell exit status $rc, expected $want (killed by the signal)"
  gone=0
  for ((i = 0; i < 50; i++)); do
    if ! kill -0 "$hpid" 2> /dev/null; then gone=1; break; fi
    # a zombie waiting for init to reap it is gone too
    st=$(awk '{print $3}' "/proc/$hpid/stat" 2> /dev/null)
    if [[ "$st" == "Z" || -z "$st" ]]; then gone=1; break; fi
    sleep 0.1
  done
  if [[ $gone -eq 1 ]]; then
    echo "ok   SIG$sig to deshell: its Gmsh child $hpid is gone"
  else
    fail "SIG$sig to deshell: its Gmsh child $hpid survives (PPID $(awk '{print $4}' /proc/$hpid/stat 2> /dev/null))"
    kill -KILL "$hpid" 2> /dev/null
  fi
done

set +m

# 2. trust
cat > "$WORK/cmd.geo" <<EOF
Point(1) = {0, 0, 0, 0.5}; Point(2) = {1, 0, 0, 0.5}; Point(3) = {1, 1, 0, 0.5}; Point(4) = {0, 1, 0, 0.5};
SystemCall "touch $WORK/ran";
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Physical Curve("left") = {4}; Physical Curve("other") = {1, 2, 3}; Physical Surface("plate") = {1};
EOF
cat > "$WORK/cmd.ini" <<'EOF'
[mesh]
generator = file
file = cmd.geo
[model]
order = 1
[material]
mu = 1e5
[bc.left]
type = clamped
label = left
[solver]
steps = 1
EOF
"$BIN" run "$WORK/cmd.ini" -q --out "$WORK/out_cmd" > /dev/null 2> "$WORK/err"
rc=$?
[[ $rc -eq 2 ]] || fail "SystemCall .geo without mesh.trust_geo: exit status $rc, expected 2"
grep -q "mesh.trust_geo" "$WORK/err" || fail "SystemCall .geo: the message does not name mesh.trust_geo: $(cat "$WORK/err")"
[[ -e "$WORK/ran" ]] && fail "SystemCall .geo without mesh.trust_geo: the command ran"
"$BIN" run "$WORK/cmd.ini" --set mesh.trust_geo=true -q --out "$WORK/out_cmd" > /dev/null 2> "$WORK/err"
rc=$?
[[ $rc -eq 0 ]] || fail "SystemCall .geo with mesh.trust_geo = true: exit status $rc: $(cat "$WORK/err")"
[[ -e "$WORK/ran" ]] || fail "SystemCall .geo with mesh.trust_geo = true: the command did not run"
[[ -e "$WORK/out_cmd/history.csv" ]] || fail "SystemCall .geo with mesh.trust_geo = true: no history.csv"
[[ $fails -eq 0 ]] && echo "ok   mesh.trust_geo: refused without, runs with"

# 3. memory: a .geo meshed far too finely for mesh.memory_limit = 150 MB (the helper alone maps ~120 MB)
#    ends with a message naming the key (not in sanitizer builds: no address-space limit there)
if ldd "$BIN" 2> /dev/null | grep -q libasan; then
  echo "ok   memory limit not checked: sanitizer build (no RLIMIT_AS)"
else
  cat > "$WORK/fine.ini" <<EOF
[mesh]
generator = file
file = $PWD/cases/square.geo
options = set.h=0.001
memory_limit = 150
[model]
order = 1
[material]
mu = 1e5
[bc.left]
type = clamped
label = left
EOF
  "$BIN" run "$WORK/fine.ini" -q --out "$WORK/out_fine" > /dev/null 2> "$WORK/err"
  rc=$?
  if [[ $rc -eq 2 ]] && grep -q "Gmsh ran out of memory .*mesh.memory_limit = 150 MB" "$WORK/err"; then
    echo "ok   mesh.memory_limit: $(head -c 200 "$WORK/err")"
  else
    fail "mesh.memory_limit = 150 on a 2-million-triangle mesh: exit status $rc: $(head -c 400 "$WORK/err")"
  fi
fi

# 4. start-up: no libgmsh in deshell
if command -v ldd > /dev/null; then
  if ldd "$BIN" | grep -q libgmsh; then fail "deshell links libgmsh"; else echo "ok   deshell does not link libgmsh"; fi
fi

echo "t609_gmsh_process: $fails failures"
[[ $fails -eq 0 ]]
