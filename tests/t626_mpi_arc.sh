#!/bin/bash
# tests/t626_mpi_arc.sh: the arc (cases/arc.ini, load control, 18 levels, inertia after every level) as a
# distributed run on two processes (mpirun -np 2: elements partitioned, MUMPS on the distributed matrix) gives
# the history of one process with the embedded backend: monitors, lambda and V within 1e-9 of each column's
# size, the same neg_eig, newton_its at most one apart; the same solution.h5 layout and solution.xdmf
# (tests/compare_mpi.sh). Skipped (77) without PETSc.
# TEST_SKIP_RETURN_CODE: 77
# TEST_TIMEOUT: 600
source "$(dirname "$0")/compare_mpi.sh"
compare_mpi arc 0 "1e-9 1e-9" cases/arc.ini
