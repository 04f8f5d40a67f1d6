#!/bin/bash
# tests/t601_bad_input.sh: the bad-input corpus (tests/bad_input/expect.tsv): every malformed or hostile input
# ends `deshell run` with exit status 2, exactly one stderr line that matches its expected pattern (file,
# line and key, or the mesh entity), and leaves no history.csv / solution.* in the --out folder; no corpus
# .geo may have run the command it contains (the files it would create must not exist afterwards).
# TEST_TIMEOUT: 900
set -u
BIN=${DESHELL_BIN:-build/deshell}
cd "${DESHELL_SRC:-.}" || exit 1
TABLE=tests/bad_input/expect.tsv
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t601.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
fails=0 n=0
. tests/testutil.sh
tres_init
while IFS= read -r line; do
  [[ -z "$line" || "$line" == \#* ]] && continue
  # split at the first two tabs by hand: read with IFS=tab would merge an empty argument field
  case=${line%%$'\t'*}
  rest=${line#*$'\t'}
  args=${rest%%$'\t'*}
  pattern=${rest#*$'\t'}
  if [[ "$rest" == "$line" || "$pattern" == "$rest" || -z "$pattern" ]]; then
    echo "FAIL malformed table line (need CASE<TAB>ARGS<TAB>PATTERN): $line"; fails=$((fails + 1)); continue
  fi
  n=$((n + 1))
  out="$WORK/out$n"
  : > "$WORK/afile"
  args=${args//@FILE@/$WORK/afile}
  if [[ "$args" == *@FIFO@* ]]; then rm -f "$WORK/fifo.msh"; mkfifo "$WORK/fifo.msh"; args=${args//@FIFO@/$WORK/fifo.msh}; fi
  if [[ "$args" == *@BIG@* ]]; then truncate -s 2G "$WORK/big.msh"; args=${args//@BIG@/$WORK/big.msh}; fi
  what="$case${args:+ $args}"
  if [[ ! -f tests/bad_input/$case ]]; then
    echo "FAIL $what: no such corpus file"; fails=$((fails + 1)); continue
  fi
  # shellcheck disable=SC2086  # args are words
  outarg=(--out "$out")
  [[ "$args" == *"--out "* ]] && outarg=()
  timeout 60 "$BIN" run "tests/bad_input/$case" $args -q "${outarg[@]}" > "$WORK/stdout" 2> "$WORK/stderr"
  rc=$?
  nl=$(wc -l < "$WORK/stderr")
  line=$(head -n 1 "$WORK/stderr")
  msg=${line#deshell: error: }
  ok=1
  if [[ $rc -ne 2 ]]; then echo "FAIL $what: exit status $rc, expected 2"; ok=0; fi
  if [[ $nl -ne 1 ]]; then echo "FAIL $what: $nl lines on stderr, expected 1"; ok=0; fi
  if [[ "$line" != "deshell: error: "* ]]; then echo "FAIL $what: stderr does not start with 'deshell: error: '"; ok=0; fi
  if ! grep -Eq -- "$pattern" <<< "$msg"; then echo "FAIL $what: message does not match /$pattern/"; ok=0; fi
  if [[ -s "$WORK/stdout" ]]; then echo "FAIL $what: output on stdout"; ok=0; fi
  dir=$out
  [[ "$args" == *"--out "* ]] && dir=$(sed -E 's/.*--out ([^ ]*).*/\1/' <<< "$args")
  for f in history.csv solution.h5 solution.xdmf solution.xdmf.tmp; do
    if [[ -e "$dir/$f" || -e "$out/$f" ]]; then echo "FAIL $what: left $f behind"; ok=0; fi
  done
  if [[ $ok -eq 1 ]]; then
    echo "ok   $what: $msg" | cut -c1-200
  else
    echo "     got: $(head -c 600 "$WORK/stderr" | tr -c '[:print:]\n' '?')"
    fails=$((fails + 1))
  fi
done < "$TABLE"
# the commands of the hostile .geo files did not run
for f in /tmp/deshell_geo_systemcall_ran /tmp/deshell_geo_printf_ran /tmp/deshell_geo_sandbox_ran \
         /tmp/deshell_geo_sandbox_write_ran; do
  if [[ -e "$f" ]]; then echo "FAIL $f exists: a corpus .geo ran its command"; rm -f "$f"; fails=$((fails + 1)); fi
done
# every corpus case file is in the table
for f in tests/bad_input/*.ini; do
  b=$(basename "$f")
  if ! grep -q "^$b"$'\t' "$TABLE"; then echo "FAIL $b is not in $TABLE"; fails=$((fails + 1)); fi
done
echo "$n bad inputs, $fails failures"
nfiles=$(ls tests/bad_input/*.ini | wc -l)
tfig "corpus" "inputs run" "$n" ">=" "$nfiles"
tfig "corpus" "inputs not refused as expected" "$fails" "==" 0
tres_done
[[ $fails -eq 0 ]]
