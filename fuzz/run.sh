#!/bin/bash
# fuzz/run.sh: build the libFuzzer targets (clang) and run each for SECONDS (default 300), reporting executions and crashes.
#   bash fuzz/run.sh [SECONDS] [WORKDIR] [TARGET...]   (Debian: apt-get install clang libclang-rt-14-dev)
# TARGET: params, msh, stream, restart (default: all four). CI runs e.g. `bash fuzz/run.sh 60 /tmp/fuzz restart`; the
# exit status is non-zero if a target stopped on a finding (its input is in WORKDIR/crash_TARGET/).
# New corpus units and crash artifacts go to WORKDIR (default /tmp/deshell-fuzz); the seed corpora
# (fuzz/corpus/*, tests/bad_input) are read, never written. A crash artifact of fuzz_mesh_gmsh written by a
# *child* process (the Gmsh session runs in a fork, as in the deshell-gmsh helper, see
# runtime/mesh/gmsh_proto.h) is a Gmsh crash that deshell survived and reported as bad input; the target
# itself stopping with a crash is a deshell bug. stream (fuzz_gmsh_stream) feeds arbitrary bytes to deshell
# as the Gmsh helper's stream.
set -eu
SECS=${1:-300}
WORK=${2:-/tmp/deshell-fuzz}
shift $(($# < 2 ? $# : 2))
TARGETS=("$@")
[[ ${#TARGETS[@]} -gt 0 ]] || TARGETS=(params msh stream restart)
SRC=$(cd "$(dirname "$0")/.." && pwd)
declare -A BIN=([params]=fuzz_params [msh]=fuzz_mesh_gmsh [stream]=fuzz_gmsh_stream [restart]=fuzz_restart)
builds=()
for t in "${TARGETS[@]}"; do
  [[ -n ${BIN[$t]:-} ]] || { echo "fuzz/run.sh: unknown target '$t' (params, msh, stream, restart)" >&2; exit 2; }
  builds+=("${BIN[$t]}")
done
cmake -S "$SRC" -B "$SRC/build-fuzz" -DDESHELL_FUZZ=ON -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPython3_EXECUTABLE=/usr/bin/python3 > /dev/null
cmake --build "$SRC/build-fuzz" -j2 --target "${builds[@]}" > /dev/null
status=0
for t in "${TARGETS[@]}"; do
  mkdir -p "$WORK/$t" "$WORK/crash_$t"
  case $t in
  params) opts=(-max_len=9000 -len_control=0); seeds=("$SRC/fuzz/corpus/params" "$SRC/tests/bad_input") ;;
  msh) opts=(); seeds=("$SRC/fuzz/corpus/msh") ;;
  stream) opts=(); seeds=("$SRC/fuzz/corpus/stream") ;;
  restart) opts=(-max_len=65536); seeds=("$SRC/fuzz/corpus/restart") ;;
  esac
  ASAN_OPTIONS=detect_leaks=1 "$SRC/build-fuzz/${BIN[$t]}" -max_total_time="$SECS" "${opts[@]}" \
    -artifact_prefix="$WORK/crash_$t/" -print_final_stats=1 "$WORK/$t" "${seeds[@]}" > "$WORK/$t.log" 2>&1 ||
    status=1
  echo "$t: $(grep -E '^Done [0-9]+ runs' "$WORK/$t.log" | tail -n 1), artifacts: $(ls "$WORK/crash_$t" | wc -l)"
done
exit $status
