#!/bin/bash
# tests/t622_petsc_plate_pullin.sh: the plate through pull-in (cases/plate_pullin.ini, crisfield arc-length,
# located limit point and the bifurcations past it) with the petsc backend gives the embedded backend's
# history: columns within 1e-9 of their size, the located critical points at the same lambda to 1e-9,
# the same neg_eig and critical columns, newton_its at most one apart.
# TEST_REQUIRES: petsc
# TEST_TIMEOUT: 300
source "$(dirname "$0")/compare_backends.sh"
compare_backends plate_pullin 0 "1e-9 1e-9" cases/plate_pullin.ini
