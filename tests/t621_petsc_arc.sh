#!/bin/bash
# tests/t621_petsc_arc.sh: the arc (cases/arc.ini, load control, 18 levels, inertia after every level) with the
# petsc backend (MUMPS LDLᵀ through PETSc) gives the embedded backend's history: monitors, lambda and V within
# 1e-9 of each column's size, the same neg_eig, newton_its at most one apart (tests/compare_history.py).
# TEST_REQUIRES: petsc
# TEST_TIMEOUT: 300
source "$(dirname "$0")/compare_backends.sh"
compare_backends arc 0 "1e-9 1e-9" cases/arc.ini
