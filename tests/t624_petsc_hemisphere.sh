#!/bin/bash
# tests/t624_petsc_hemisphere.sh: the first 6 arc-length steps of the clamped hemisphere under voltage
# (cases/hemisphere.ini, 9,909 free dofs, riks; solver.max_steps = 6 ends the path there with exit 3) with
# the petsc backend give the embedded backend's history: monitors, lambda, V within 1e-9 of each column's
# size, the same neg_eig, newton_its at most one apart.
# TEST_REQUIRES: petsc
# TEST_TIMEOUT: 600
source "$(dirname "$0")/compare_backends.sh"
compare_backends hemisphere 3 "1e-9 1e-9" cases/hemisphere.ini --set solver.max_steps=6
