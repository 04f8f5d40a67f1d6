#!/bin/bash
# tests/t613_petsc_euler_strip.sh: the Euler strip (cases/euler_strip.ini: riks, located bifurcation, branch
# switch, buckled branch to 1.5 P_cr) with the petsc backend gives the embedded backend's history: columns
# within 1e-9 of their size, the same neg_eig and critical columns, newton_its at most one apart; the
# located bifurcation's lambda within 1e-4 relative. That row is the exception: the strip's critical
# eigenvalue stays within ~1e-12 of zero (equilibrated tangent) over a range of lambda of ~1e-5, so the sign
# that each bisection trial sees is decided by rounding and the two solvers bracket different points of
# that range (measured: 8.6e-6 relative apart, brackets of 5.7e-7 each; the margin is 12x). The buckled
# branch after the switch agrees to 1e-9 again.
# TEST_REQUIRES: petsc
# TEST_TIMEOUT: 300
source "$(dirname "$0")/compare_backends.sh"
compare_backends euler_strip 0 "1e-9 1e-4" cases/euler_strip.ini
