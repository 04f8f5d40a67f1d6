#!/bin/bash
# bench/input_scaling.sh: how reading a scene scales with its size: N distinct keys in one section, N
# [monitor.*] sections, N repeated --set, for a deshell binary (and, with a second one, both alternately).
# Prints one line per (binary, input, N): wall seconds of `deshell run` until it stops (the keys are
# unknown, the monitors' kind is unknown; the --set run solves its small scene), median of 3; the start of
# the process (shared libraries) is in every figure (`deshell --version` alone: ~0.6 s on a loaded machine).
#   bash bench/input_scaling.sh build/deshell [/work/baseline/deshell] [N...]
set -u
NEW=${1:-build/deshell}
OLD=${2:-}
shift $(( $# > 2 ? 2 : $# ))
SIZES=${*:-"10000 20000 40000 200000"}
W=$(mktemp -d "${TMPDIR:-/tmp}/scaling.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT
base() { sed 1d tests/bad_input/ok.ini; }
median3() { printf '%s\n' "$@" | sort -g | sed -n 2p; }
run_time() { # binary, then the run's arguments
  local b=$1; shift
  local s e
  s=$(date +%s.%N); "$b" run "$@" -q --out "$W/o" > /dev/null 2>&1; e=$(date +%s.%N)
  echo "$e - $s" | bc -l
}
echo "# $(uptime)"
echo "# binary input N seconds"
for n in $SIZES; do
  (base; echo "[extra]"; awk -v n="$n" 'BEGIN { for (i = 1; i <= n; i++) printf "k%d = 1\n", i }') > "$W/keys.ini"
  (base; awk -v n="$n" 'BEGIN { for (i = 1; i <= n; i++) printf "[monitor.m%d]\ntype = pointz\n", i }') > "$W/mon.ini"
  # the system's argument list holds about 100k short arguments: --set at most 50000 times
  ns=$((n < 50000 ? n : 50000))
  sets=()
  for i in $(seq 1 "$ns"); do sets+=(--set "solver.steps=1"); done
  for b in "$NEW" ${OLD:+"$OLD"}; do
    # the old parser is quadratic: its large sizes take minutes
    if [[ "$b" == "$OLD" && $n -gt 40000 ]]; then continue; fi
    t=(); for r in 1 2 3; do t+=("$(run_time "$b" "$W/keys.ini")"); done
    printf '%s keys %d %.3f\n' "$b" "$n" "$(median3 "${t[@]}")"
    t=(); for r in 1 2 3; do t+=("$(run_time "$b" "$W/mon.ini")"); done
    printf '%s monitor_sections %d %.3f\n' "$b" "$n" "$(median3 "${t[@]}")"
    t=(); for r in 1 2 3; do t+=("$(run_time "$b" tests/bad_input/ok.ini "${sets[@]}")"); done
    printf '%s repeated_set %d %.3f\n' "$b" "$ns" "$(median3 "${t[@]}")"
  done
done
