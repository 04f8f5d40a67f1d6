#!/bin/bash
# tests/t607_xdmf_series.sh: the time series of solution.xdmf plays right, checked from the files alone
# (h5py and the XML, no ParaView; tests/t608 opens the same in ParaView). Two runs whose load factor is no
# time axis: the staged scene tests/viz_staged.ini (lambda runs 0 -> 1 in each of its two stages) and the
# arc-length path of cases/plate_pullin.ini, which turns back at its limit point (lambda 0.859) and ends at
# 0.6185. For each:
#   - one Uniform grid per history row, Time = the row's step, strictly increasing;
#   - every grid non-empty: its topology, geometry and field DataItems name existing datasets of the
#     stated shape, with more than 0 elements and nodes;
#   - the last grid is the last step: its displacement is the dataset of the largest /stepN, and its
#     lambda that of the last history row (not the largest lambda of the path);
#   - per-step values: every history column is a Center="Grid" attribute of every grid (inline, or
#     /nonfinite/<value>) equal to the row, and an attribute of /stepN equal to the row;
#   - units: the root attributes columns (the history header) and column_units, XDMF
#     <Information Name="unit"> and HDF5 "unit" of the geometry (m), the displacement (m), V (V), lambda (1).
# TEST_TIMEOUT: 300
set -u
BIN=${DESHELL_BIN:-build/deshell}
PY=${PYTHON:-/usr/bin/python3}
cd "${DESHELL_SRC:-.}" || exit 1
WORK=$(mktemp -d "${TMPDIR:-/tmp}/t607.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
"$PY" -c 'import h5py' 2> /dev/null || { echo "FAIL $PY has no h5py (Debian package python3-h5py)"; exit 1; }
fails=0
"$BIN" run tests/viz_staged.ini -q --out "$WORK/staged" || { echo "FAIL the staged run"; fails=1; }
"$BIN" run cases/plate_pullin.ini -q --out "$WORK/plate" || { echo "FAIL the plate run"; fails=1; }
"$PY" - "$WORK/staged" "$WORK/plate" << 'EOF' || fails=1
import csv, math, sys, h5py, numpy as np, xml.etree.ElementTree as ET
bad = 0
def check(cond, what):
    global bad
    if not cond:
        bad += 1
        print("FAIL " + what)
    return cond
def text(v):
    return v.decode() if isinstance(v, bytes) else v
def same(a, b):
    return a == b or (math.isnan(a) and math.isnan(b))
for d in sys.argv[1:]:
    name = d.rsplit("/", 1)[1]
    rows = list(csv.reader(open(d + "/history.csv")))
    head, rows = rows[0], [[float(x) for x in r] for r in rows[1:]]
    f = h5py.File(d + "/solution.h5", "r")
    grids = [g for g in ET.parse(d + "/solution.xdmf").getroot().iter("Grid") if g.get("GridType") == "Uniform"]
    check(len(grids) == len(rows) and len(rows) > 0, "%s: %d frames for %d history rows" % (name, len(grids), len(rows)))
    times = [float(g.find("Time").get("Value")) for g in grids]
    check(times == [r[0] for r in rows], "%s: the times are not the steps of the history" % name)
    check(all(b > a for a, b in zip(times, times[1:])), "%s: the times do not increase" % name)
    lam = [r[1] for r in rows]
    print("%s: %d frames, times %g..%g; lambda from %g to %g, largest %g; %d distinct lambdas" % (
        name, len(grids), times[0], times[-1], lam[0], lam[-1], max(lam), len(set(lam))))
    check(list(f.attrs["columns"]) == head, "%s: root attribute columns %s, header %s" % (name, list(f.attrs["columns"]), head))
    units = dict(zip(f.attrs["columns"], f.attrs["column_units"]))
    check(units.get("lambda") == "1" and units.get("V") == "V" and units.get("step") == "1" and units.get("wall_s") == "s",
          "%s: column units %s" % (name, units))
    check(text(f["mesh/geometry"].attrs.get("unit")) == "m", "%s: /mesh/geometry unit" % name)
    def h5ref(it):
        return it.text.strip().split(":", 1)[1]
    for g, r in zip(grids, rows):
        step = int(r[0])
        where = "%s step %d" % (name, step)
        top, geo = g.find("Topology"), g.find("Geometry")
        ne = int(top.get("NumberOfElements"))
        t = f[h5ref(top.find("DataItem"))]
        x = f[h5ref(geo.find("DataItem"))]
        check(ne > 0 and t.shape[0] == ne and x.shape[0] > 0 and x.shape[1] == 3, where + ": empty frame")
        check(geo.find("Information").get("Value") == "m", where + ": geometry unit")
        fields, values = {}, {}
        for a in g.findall("Attribute"):
            it = a.find("DataItem")
            info = a.find("Information")
            unit = info.get("Value") if info is not None and info.get("Name") == "unit" else None
            if a.get("Center") == "Grid":
                if it.get("Format") == "XML":
                    v = float(it.text)
                else:
                    ref = h5ref(it)
                    check(ref.startswith("/nonfinite/"), where + ": value %s refers to %s" % (a.get("Name"), ref))
                    v = float(f[ref][0])
                values[a.get("Name")] = (v, unit)
            else:
                ds = f[h5ref(it)]
                dims = tuple(int(n) for n in it.get("Dimensions").split())
                check(ds.shape == dims and ds.shape[0] > 0, where + ": field %s of shape %s, Dimensions %s" % (a.get("Name"), ds.shape, dims))
                fields[a.get("Name")] = (ds, unit)
        check("displacement" in fields and fields["displacement"][1] == "m", where + ": no displacement in m")
        check(text(fields["displacement"][0].attrs.get("unit")) == "m", where + ": HDF5 unit of the displacement")
        check(fields["displacement"][0].name == "/step%d/displacement" % step, where + ": the displacement is not its step's")
        check(set(values) == set(head), where + ": per-step values %s, history columns %s" % (sorted(values), head))
        grp = f["step%d" % step]
        for c, want in zip(head, r):
            if c in values:
                check(same(values[c][0], want), where + ": value %s = %r, history %r" % (c, values[c][0], want))
                check(values[c][1] == units[c] or (values[c][1] is None and units[c] == ""),
                      where + ": unit of %s %r, root %r" % (c, values[c][1], units[c]))
            check(c in grp.attrs and same(float(grp.attrs[c]), want), where + ": /step%d attribute %s" % (step, c))
    steps = sorted(int(k[4:]) for k in f if k.startswith("step"))
    last = grids[-1]
    disp = [a for a in last.findall("Attribute") if a.get("Name") == "displacement"][0]
    check(h5ref(disp.find("DataItem")) == "/step%d/displacement" % steps[-1], name + ": the last frame is not the last HDF5 step")
    check(np.array_equal(f[h5ref(disp.find("DataItem"))][()], f["step%d/displacement" % steps[-1]][()]), name + ": last displacement")
    lv = [a for a in last.findall("Attribute") if a.get("Name") == "lambda"][0]
    check(float(lv.find("DataItem").text) == lam[-1], name + ": the last frame's lambda is not the last row's")
    if name == "plate":
        check(max(lam) > lam[-1] + 0.1, "plate: the path does not turn back (largest lambda %g, last %g)" % (max(lam), lam[-1]))
    if name == "staged":
        check(len(set(lam)) < len(lam), "staged: lambda does not repeat (the scene no longer tests it)")
print("%d failures" % bad)
sys.exit(1 if bad else 0)
EOF
if [[ $fails -gt 0 ]]; then
  echo "FAIL"
  exit 1
fi
echo "both time series are right"
