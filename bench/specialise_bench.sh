#!/usr/bin/env bash
# bench/specialise_bench.sh: element work with the scene-specialised thickness density against the generic
# path, in one binary and one run (not a test).
#
# Usage: bench/specialise_bench.sh BUILD_DIR [rounds=5] [orders="2 3 4"]
# BUILD_DIR must be configured with the sphere scene's specialisation:
#   cmake -B build-spec -DDESHELL_SPECIALISE="$(build/deshell specialise cases/sphere_uniform.ini)" ...
#   cmake --build build-spec --target element_speed
# For each element order k, `rounds` times alternately model.specialise = off and on, each an
# element_speed run of 5 repetitions on cases/sphere_uniform.ini (mesh.n = 30, one thread); prints the
# median over the rounds of each run's median elements per CPU second, evaluation alone and the whole
# element work (evaluate, condense, scatter), and their ratio; then the largest difference of the
# assembled system and of the middle element's blocks between the two paths (element_speed --compare).
set -eu
bin=${1:?usage: specialise_bench.sh BUILD_DIR [rounds] [orders]}/element_speed
rounds=${2:-5}
orders=${3:-"2 3 4"}
src=$(cd "$(dirname "$0")/.." && pwd)
scene="$src/cases/sphere_uniform.ini"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
med() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
echo "# $(uptime)"
"$bin" "$scene" 1 mesh.n=30 model.order=2 solver.threads=1 model.specialise=on | head -1
printf "# %-3s %-11s %12s %12s %12s %12s %7s %7s\n" k "" "eval off" "eval on" "work off" "work on" "eval x" "work x"
for k in $orders; do
  for r in $(seq "$rounds"); do
    for s in off on; do
      out=$(nice "$bin" "$scene" 5 mesh.n=30 model.order="$k" solver.threads=1 model.specialise=$s)
      echo "$out" | tr -d "()" | awk '/^element evaluation/ {print $(NF-1)}' >> "$tmp/eval_${k}_$s"
      echo "$out" | tr -d "()" | awk '/^element work/ {print $(NF-1)}' >> "$tmp/work_${k}_$s"
    done
  done
  eo=$(med < "$tmp/eval_${k}_off"); en=$(med < "$tmp/eval_${k}_on")
  wo=$(med < "$tmp/work_${k}_off"); wn=$(med < "$tmp/work_${k}_on")
  printf "  %-3s %-11s %12.0f %12.0f %12.0f %12.0f %7.3f %7.3f\n" "$k" "el/CPU-s" "$eo" "$en" "$wo" "$wn" \
    "$(echo "$en / $eo" | bc -l)" "$(echo "$wn / $wo" | bc -l)"
done
for k in $orders; do
  nice "$bin" "$scene" 1 mesh.n=30 model.order="$k" solver.threads=1 model.specialise=off --dump "$tmp/off.bin" > /dev/null
  printf "# k = %s, specialised vs generic: " "$k"
  nice "$bin" "$scene" 1 mesh.n=30 model.order="$k" solver.threads=1 model.specialise=on --compare "$tmp/off.bin" |
    tail -2 | tr -s " " | tr "\n" " "
  echo
done
