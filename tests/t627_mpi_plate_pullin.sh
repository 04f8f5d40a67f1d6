#!/bin/bash
# tests/t627_mpi_plate_pullin.sh: the plate through pull-in (cases/plate_pullin.ini, crisfield arc-length, the
# located limit point) as a distributed run on two processes gives the history of one process with the
# embedded backend: monitors, lambda and V within 1e-9, the same neg_eig and critical rows, the located limit
# point's lambda within 1e-9 (tests/compare_mpi.sh). Skipped (77) without PETSc.
# TEST_SKIP_RETURN_CODE: 77
# TEST_TIMEOUT: 600
source "$(dirname "$0")/compare_mpi.sh"
compare_mpi plate_pullin 0 "1e-9 1e-9" cases/plate_pullin.ini
