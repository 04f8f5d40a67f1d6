#!/bin/bash
# tests/t608_paraview_series.sh: the two time series of tests/t607 (the staged scene tests/viz_staged.ini and
# the arc-length path of cases/plate_pullin.ini that turns back) opened in ParaView's own readers, the
# legacy XDMFReader and Xdmf3ReaderS, with pvpython under xvfb-run. For each reader and run:
#   - the frame count is the number of history rows, the time values are the steps;
#   - every frame is one non-empty vtkUnstructuredGrid (the mesh's nodes and elements; a frame made of
#     several grids at one time comes out as a vtkMultiBlockDataSet, which the legacy reader reports
#     with "Data type generated (vtkMultiBlockDataSet) does not match data type expected" and an empty
#     frame: that warning must not appear either);
#   - the frame's field data has every history column, equal to the step's row (lambda, V, stage, ...);
#   - the last frame's displacement equals the last HDF5 step's dataset;
#   - "Plot Global Variables Over Time" gives one row per step with the history's lambda.
# Skipped (exit 77, ctest SKIP_RETURN_CODE) when pvpython or xvfb-run is not installed (Debian:
# paraview python3-paraview xvfb xauth).
# TEST_LABELS: viz
# TEST_SKIP_RETURN_CODE: 77
# TEST_TIMEOUT: 600
set -u
BIN=${DESHELL_BIN:-build/deshell}
cd "${DESHELL_SRC:-.}" || exit 1
for p in pvpython xvfb-run; do
  command -v "$p" > /dev/null || { echo "SKIP: $p not found (Debian: paraview python3-paraview xvfb xauth)"; exit 77; }
done
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t608.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
"$BIN" run tests/viz_staged.ini -q --out "$WORK/staged" || { echo "FAIL the staged run"; exit 1; }
"$BIN" run cases/plate_pullin.ini -q --out "$WORK/plate" || { echo "FAIL the plate run"; exit 1; }
cat > "$WORK/check.py" << 'EOF'
import csv, math, sys
import numpy as np, h5py
from paraview.simple import XDMFReader, Xdmf3ReaderS, PlotGlobalVariablesOverTime
from paraview import servermanager
from vtk.util.numpy_support import vtk_to_numpy
bad = 0
def check(cond, what):
    global bad
    if not cond:
        bad += 1
        print("FAIL " + what, flush=True)
    return cond
def same(a, b):
    return a == b or (math.isnan(a) and math.isnan(b))
for d in sys.argv[1:]:
    name = d.rsplit("/", 1)[1]
    rows = list(csv.reader(open(d + "/history.csv")))
    head, rows = rows[0], [[float(x) for x in r] for r in rows[1:]]
    f = h5py.File(d + "/solution.h5", "r")
    nnode, nelem = f["mesh/geometry"].shape[0], f["mesh/topology"].shape[0]
    last = max(int(k[4:]) for k in f if k.startswith("step"))
    ulast = f["step%d/displacement" % last][()]
    for rname in ("XDMFReader", "Xdmf3ReaderS"):
        path = d + "/solution.xdmf"  # absolute: Xdmf3ReaderS needs a directory in the name
        r = XDMFReader(FileNames=[path]) if rname == "XDMFReader" else Xdmf3ReaderS(FileName=[path])
        r.UpdatePipelineInformation()
        t = list(r.TimestepValues)
        where = "%s %s" % (name, rname)
        check(len(t) == len(rows), "%s: %d frames for %d history rows" % (where, len(t), len(rows)))
        check(t == [row[0] for row in rows], "%s: the time values are not the steps" % where)
        nfd = 0
        for tv, row in zip(t, rows):
            r.UpdatePipeline(tv)
            o = servermanager.Fetch(r)
            w = "%s t = %g" % (where, tv)
            if not check(o.IsA("vtkUnstructuredGrid"), "%s: a %s, not one grid" % (w, o.GetClassName())):
                continue
            check(o.GetNumberOfPoints() == nnode and o.GetNumberOfCells() == nelem,
                  "%s: %d points, %d cells (mesh %d, %d)" % (w, o.GetNumberOfPoints(), o.GetNumberOfCells(), nnode, nelem))
            fd = o.GetFieldData()
            for c, want in zip(head, row):
                a = fd.GetArray(c)
                if check(a is not None and a.GetNumberOfTuples() == 1, "%s: no field data %s" % (w, c)):
                    check(same(a.GetValue(0), want), "%s: field data %s = %r, history %r" % (w, c, a.GetValue(0), want))
                    nfd += 1
            if tv == t[-1]:
                u = vtk_to_numpy(o.GetPointData().GetArray("displacement"))
                check(np.array_equal(u, ulast), "%s: the last frame's displacement is not /step%d's" % (w, last))
        print("%s: %d frames (times %g..%g), %d field data values checked" % (where, len(t), t[0], t[-1], nfd), flush=True)
        p = PlotGlobalVariablesOverTime(Input=r)
        p.UpdatePipeline()
        tab = servermanager.Fetch(p)
        lam = tab.GetRowData().GetArray("lambda")
        check(tab.GetNumberOfRows() == len(rows) and lam is not None and
              [lam.GetValue(i) for i in range(len(rows))] == [row[1] for row in rows],
              "%s: Plot Global Variables Over Time: %d rows, lambda %s" % (where, tab.GetNumberOfRows(), lam is not None))
print("%d failures" % bad, flush=True)
sys.exit(1 if bad else 0)
EOF
xvfb-run -a -s "-screen 0 640x480x24" pvpython "$WORK/check.py" "$WORK/staged" "$WORK/plate" > "$WORK/pv.log" 2>&1
rc=$?
cat "$WORK/pv.log"
if grep -q "does not match data type expected" "$WORK/pv.log"; then
  echo "FAIL the legacy reader generated a data set of another type than it announced"
  rc=1
fi
if grep -Eq "(WARN|ERR)\||^ERROR|^Warning|vtkOutputWindow" "$WORK/pv.log"; then
  echo "FAIL ParaView printed errors or warnings"
  rc=1
fi
[[ $rc -eq 0 ]] && echo "ParaView plays both series right"
exit $rc
