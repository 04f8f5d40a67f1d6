#!/bin/bash
# tests/t703_specialise_cli.sh: `deshell specialise CASE.ini` names the scene's specialisation entry.
#   arc        cases/arc.ini (neo-Hooke, coupled field, K = 2, K_E = 1, default n_xi = K + 3) gives
#              law=neohooke,field=coupled,kinematics=exact,flat=0,K=2,KE=1,nxi=5 on stdout, exit 0, and
#              --set applies (K = 3, truncated: nxi=6, kinematics=truncated)
#   generator  the entry is one derive/specialise.py accepts (it writes one density for it)
#   refused    the Kirchhoff-Love model (no specialised form) exits 2 with an error on stderr, nothing on
#              stdout; a missing case file exits 2
#   generic    in a build without the entry, model.specialise = on and off give the same history bits
#              (the generic path either way)
# TEST_TIMEOUT: 300
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
cd "${DESHELL_SRC:-.}" || exit 1
W=$(mktemp -d "${TMPDIR:-/tmp}/t703.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }

out=$("$BIN" specialise cases/arc.ini 2> "$W/err"); rc=$?
[[ $rc -eq 0 ]] || fail "arc: exit $rc: $(cat "$W/err")"
[[ "$out" == "law=neohooke,field=coupled,kinematics=exact,flat=0,K=2,KE=1,nxi=5" ]] || fail "arc: '$out'"
out3=$("$BIN" specialise cases/arc.ini --set model.K=3 --set model.kinematics=truncated 2> /dev/null)
[[ "$out3" == "law=neohooke,field=coupled,kinematics=truncated,flat=0,K=3,KE=1,nxi=6" ]] || fail "arc K=3: '$out3'"

"$PY" derive/specialise.py --out "$W/gen" "$out" > /dev/null || fail "generator refuses '$out'"
[[ -s "$W/gen/dss_0.c" && -s "$W/gen/dss_registry.c" ]] || fail "generator wrote no density"
grep -q '"shell_neohooke_field_exact", 2, 1, 5, 4,' "$W/gen/dss_registry.c" || fail "registry row of the arc entry"

kl=$("$BIN" specialise cases/arc.ini --set model.shell=kl --set model.efield=uncoupled 2> "$W/kl.err"); rc=$?
[[ $rc -eq 2 && -z "$kl" ]] || fail "kl: exit $rc, stdout '$kl'"
grep -q '^deshell: error: .*no specialised form' "$W/kl.err" || fail "kl: no error message"
"$BIN" specialise "$W/none.ini" > /dev/null 2>&1; rc=$?
[[ $rc -eq 2 ]] || fail "missing case file: exit $rc"

if ! "$BIN" specialise cases/arc.ini 2>&1 >/dev/null | grep -q "has it compiled in"; then
  "$BIN" run cases/arc.ini --set solver.steps=3 --set model.specialise=on --out "$W/on" -q || fail "run on"
  "$BIN" run cases/arc.ini --set solver.steps=3 --set model.specialise=off --out "$W/off" -q || fail "run off"
  head -1 "$W/on/history.csv" | grep -q wall_s || fail "history has no wall_s column"
  "$PY" - "$W/on/history.csv" "$W/off/history.csv" <<'PYEOF' || fail "generic build: specialise on/off histories differ"
import csv, sys
a, b = (list(csv.DictReader(open(f))) for f in sys.argv[1:3])
assert len(a) == len(b) > 0
for ra, rb in zip(a, b):
    for k in ra:
        if k != "wall_s":
            assert ra[k] == rb[k], (k, ra[k], rb[k])
PYEOF
fi
echo "$fails failures"
[[ $fails -eq 0 ]]
