#!/bin/bash
# tests/t616_scene_reference.sh: the documentation generated from the runtime cannot drift: docs/scene-reference.md
# is `deshell help run --markdown` byte for byte (regenerate it with that command after changing a key, a
# registry row or a law), every declared key appears in it, `deshell --version` names the version and the
# kernels' SymPy version, and the man page (deshell help --man) is well-formed roff with every key.
# TEST_TIMEOUT: 60
set -u
BIN=${DESHELL_BIN:-build/deshell}
cd "${DESHELL_SRC:-.}" || exit 1
fails=0
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t605.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
"$BIN" help run --markdown > "$WORK/ref.md" || { echo "FAIL deshell help run --markdown: exit $?"; fails=$((fails + 1)); }
if ! cmp -s "$WORK/ref.md" docs/scene-reference.md; then
  echo "FAIL docs/scene-reference.md is stale: regenerate it with: $BIN help run --markdown > docs/scene-reference.md"
  diff "$WORK/ref.md" docs/scene-reference.md | head -20
  fails=$((fails + 1))
fi
# every key of the text help is in the reference and in the man page
"$BIN" help run > "$WORK/help.txt"
"$BIN" help --man > "$WORK/deshell.1"
keys=$(grep -Eo '^  [a-z]+\.[a-z*_.0-9A-Z]+ ' "$WORK/help.txt" | sort -u)
nk=0
for k in $keys; do
  nk=$((nk + 1))
  grep -qF "\`$k\`" docs/scene-reference.md || { echo "FAIL $k is not in docs/scene-reference.md"; fails=$((fails + 1)); }
  grep -qF "$(sed 's/-/\\-/g' <<< "$k")" "$WORK/deshell.1" || { echo "FAIL $k is not in the man page"; fails=$((fails + 1)); }
done
[[ $nk -ge 80 ]] || { echo "FAIL only $nk keys in deshell help run"; fails=$((fails + 1)); }
head -1 "$WORK/deshell.1" | grep -q '^\.TH DESHELL 1' || { echo "FAIL the man page has no .TH line"; fails=$((fails + 1)); }
if command -v groff > /dev/null; then
  warn=$(groff -man -Tutf8 -ww -z "$WORK/deshell.1" 2>&1)
  [[ -z "$warn" ]] || { echo "FAIL groff warns about the man page: $warn" | head -5; fails=$((fails + 1)); }
fi
v=$("$BIN" --version)
grep -Eq '^deshell [0-9]+\.[0-9]+\.[0-9]+ ' <<< "$v" || { echo "FAIL --version: no version line: $v"; fails=$((fails + 1)); }
grep -Eq 'SymPy [0-9]+\.[0-9]+' <<< "$v" || { echo "FAIL --version: no SymPy version: $v"; fails=$((fails + 1)); }
grep -q 'clones' <<< "$v" || { echo "FAIL --version: no clones line"; fails=$((fails + 1)); }
echo "$nk keys; $fails failures"
[[ $fails -eq 0 ]]
