#!/bin/sh
# study/wrinkling/negeig_nullshift.sh: the negative eigenvalues of the flat pre-stretched membrane (issue #6,
# README "Wrinkling") come from the null-Lagrangian part of the bending Hessian D (tests/t205). This script
# checks it causally: in a scratch copy of the committed tree (nothing here is changed) the Mooney-Rivlin
# pre-stretch shell kernel gets the extra density C zeta^2 det(kappa) / det(a) (C from the environment,
# DSK_NULLC [Pa]), whose thickness integral C lam3^2 t0^3 / 12 det(kappa) is a null Lagrangian of the
# continuum plate with these supports (int det grad grad w = 0 for w = 0 on straight edges) but not of the
# HHJ element's independent curvature. C = -12 c / (lam3^2 t0^3) with c = D1122 makes D positive definite.
# It then counts neg_eig of the pre-stretch stage with C = 0, C = -C*, C = +C* for the 8 x 8 patch
# (cases/prestretch_patch.ini, t0 = 1 mm), the same patch pre-stretched 2 x 2, and cases/wrinkling.ini
# (VHB 4910, 1,133 triangles, no gravity). Output: negeig_nullshift.csv next to this script.
# Run from the source tree: sh study/wrinkling/negeig_nullshift.sh   (~3 min: one build of deshell)
set -e
src=$(pwd)
out=$src/study/wrinkling/negeig_nullshift.csv
tmp=$(mktemp -d /tmp/deshell_nullshift.XXXXXX)
git archive HEAD | tar -x -C "$tmp"
k=$tmp/generated/dsk_shell_mooneyrivlin_nofield_exact_flat_prestretch.c
/usr/bin/python3 - "$k" <<'EOF'
import sys
p = sys.argv[1]
s = open(p).read()
n = 9  # inputs E11 E12 E22 K11 K12 K22 zeta lam p; packed upper Hessian after value and gradient
idx = lambda i, j: i * n - i * (i - 1) // 2 + (j - i)
a, b = 1 + n + idx(3, 5), 1 + n + idx(4, 4)
end = "    out[54*nq + q] = 0;\n  }"
assert end in s and a == 36 and b == 40
s = s.replace(end, "    out[54*nq + q] = 0;\n    { static double C = -1; if (C == -1) { const char *e = getenv(\"DSK_NULLC\"); "
              "C = e ? atof(e) : 0; }\n      const double dA = a11*a22 - a12*a12;\n"
              "      out[%d*nq + q] += C*zeta*zeta/dA; out[%d*nq + q] -= 2*C*zeta*zeta/dA; }\n  }" % (a, b))
s = s.replace("#include <math.h>", "#include <math.h>\n#include <stdlib.h>")
open(p, "w").write(s)
EOF
(cd "$tmp" && nice cmake -B build -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null &&
 nice cmake --build build -j2 --target deshell >/dev/null)
neg() { C=$1; shift; DSK_NULLC=$C nice "$tmp/build/deshell" run "$@" --set solver.threads=1 --out "$tmp/run" 2>&1 |
        sed -n 's/.* neg \([0-9]*\) .*/\1/p' | tail -1; }
sed -e '/^gravity/d' -e 's/^stages = .*/stages = prestretch/' -e 's/^stage_steps = .*/stage_steps = 1/' -e 's/^V = .*/V = 0/' \
    cases/wrinkling.ini > "$tmp/cases/wrinkling_flat.ini"
# C* = -12 D1122 / (lam3^2 t0^3): D1122 = 9.2348e-7 N m (3 x 0.6, VHB 4910, t0 = 1 mm), 3.7383e-7 (2 x 2)
echo "scene,C_Pa,neg_eig" > "$out"
for C in 0 -3.586e4 3.586e4; do
  echo "patch 8x8 3x0.6 VHB4910,$C,$(neg $C cases/prestretch_patch.ini)" >> "$out"
done
for C in 0 -7.18e4; do
  echo "patch 8x8 2x2 VHB4910,$C,$(neg $C cases/prestretch_patch.ini --set material.prestretch=2,2)" >> "$out"
  echo "patch 8x8 crossed 2x2 VHB4910,$C,$(neg $C cases/prestretch_patch.ini --set material.prestretch=2,2 --set mesh.pattern=crossed)" >> "$out"
done
for C in 0 -3.586e4; do
  echo "wrinkling 1133 el. VHB4910,$C,$(neg $C "$tmp/cases/wrinkling_flat.ini" --set geometry.t=0.001 --set material.mu1=6830 --set material.mu2=19270)" >> "$out"
done
cat "$out"
rm -rf "$tmp"
