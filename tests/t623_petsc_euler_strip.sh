#!/bin/bash
# tests/t623_petsc_euler_strip.sh: the Euler strip (cases/euler_strip.ini: riks, located bifurcation after 20
# bisections, branch switch, buckled branch to 1.5 P_cr) with the petsc backend gives the embedded backend's
# history: columns within 1e-9 of their size, the located bifurcation at the same lambda to 1e-9, the same
# neg_eig and critical columns, newton_its at most one apart. The strip's critical eigenvalue is ~1e-14
# (equilibrated tangent) at the located point, so this checks that both backends count the sign of a
# tiny eigenvalue the same way at every bisection trial.
# TEST_REQUIRES: petsc
# TEST_TIMEOUT: 300
source "$(dirname "$0")/compare_backends.sh"
compare_backends euler_strip 0 "1e-9 1e-9" cases/euler_strip.ini
