# tests/testutil.sh: helpers of the shell tests (sourced): the measured-figures record of tests/testutil.h
# (DESHELL_RESULTS, same format) and numeric checks that fail on NaN, on an empty value and on text.
#   tres_init                       start the results file (truncates it); call once at the top
#   tfig ROW COL VALUE CMP LIMIT    record a figure and check VALUE CMP LIMIT (CMP: < <= > >= ==);
#                                   returns 1 (and counts a failure in $fails) if it does not hold
#   tinfo ROW COL VALUE             record a figure without a check (a NaN or a non-number fails)
#   tres_done                       append the #end line with the failure count $fails
# The caller keeps its failure count in $fails (tfig adds to it).
T_PY=${PYTHON:-/usr/bin/python3}
fails=${fails:-0}

tres_init() {
  [[ -n ${DESHELL_RESULTS:-} ]] || return 0
  printf '#test\t%s\n#build\t%s\n' "$(basename "$DESHELL_RESULTS" .tsv)" "${DESHELL_BUILD:-unknown}" > "$DESHELL_RESULTS" ||
    { echo "FAIL cannot write $DESHELL_RESULTS"; fails=$((fails + 1)); }
}

# t_eval VALUE CMP LIMIT: prints "value limit ok" (value and limit as %.9e, ok 1/0); never fails itself
t_eval() {
  "$T_PY" - "$1" "$2" "$3" << 'EOF'
import math, operator, sys
v, c, l = sys.argv[1:4]
ops = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge, "==": operator.eq}
try:
    x = float(v)
except ValueError:
    x = math.nan
try:
    y = float(l) if l else 0.0
except ValueError:
    y = math.nan
ok = (ops[c](x, y) if c in ops else False) if c else not math.isnan(x)
print("%.9e %.9e %d" % (x, y, ok))
EOF
}

tfig() {
  local row=$1 col=$2 val=$3 cmp=$4 lim=$5 r
  r=($(t_eval "$val" "$cmp" "$lim"))
  [[ -n ${DESHELL_RESULTS:-} ]] && printf 'fig\t%s\t%s\t%s\t%s\t%s\t%s\n' "$row" "$col" "${r[0]}" "$cmp" "${r[1]}" "${r[2]}" >> "$DESHELL_RESULTS"
  if [[ ${r[2]} != 1 ]]; then
    echo "FAIL $row: $col = '$val', required $cmp $lim"
    fails=$((fails + 1))
    return 1
  fi
  return 0
}

tinfo() {
  local row=$1 col=$2 val=$3 r
  r=($(t_eval "$val" "" ""))
  [[ -n ${DESHELL_RESULTS:-} ]] && printf 'fig\t%s\t%s\t%s\t\t%s\t%s\n' "$row" "$col" "${r[0]}" "${r[1]}" "${r[2]}" >> "$DESHELL_RESULTS"
  if [[ ${r[2]} != 1 ]]; then
    echo "FAIL $row: $col = '$val' is not a number"
    fails=$((fails + 1))
  fi
}

tres_done() {
  [[ -n ${DESHELL_RESULTS:-} ]] && printf '#end\tfailures\t%d\n' "$fails" >> "$DESHELL_RESULTS"
  return 0
}
