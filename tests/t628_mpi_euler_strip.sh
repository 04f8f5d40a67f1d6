#!/bin/bash
# tests/t628_mpi_euler_strip.sh: the Euler strip (cases/euler_strip.ini: riks, the located bifurcation and the switch
# to the buckled branch) as a distributed run on two processes gives the history of one process with the
# embedded backend: monitors, lambda and V within 1e-9, the same neg_eig and critical rows, the located
# bifurcation and the branch within 1e-9 (tests/compare_mpi.sh). Skipped (77) without PETSc.
# TEST_SKIP_RETURN_CODE: 77
# TEST_TIMEOUT: 600
source "$(dirname "$0")/compare_mpi.sh"
compare_mpi euler_strip 0 "1e-9 1e-9" cases/euler_strip.ini
