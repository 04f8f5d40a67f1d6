"""python/tests/test_deshell.py: the Python package deshell against the deshell executable (ctest t903_python).

Checks:
- deshell.run runs a scene in this process and its history is that of `deshell run` with the same keys:
  every column but wall_s equal bit for bit, the fields of the last step too; the columns are float64
  NumPy arrays, the history a dict without pandas and a DataFrame with it (a stand-in module);
- fields are read on access: shapes, the step's attributes are its history row, units, errors for a
  missing field or step;
- errors of the C side arrive with the one-line message `deshell run` prints (bad key, missing case file:
  InputError, exit 2; the arc beyond pull-in without cuts: SolverError with the converged steps, exit 3);
- deshell.sweep over two thicknesses in two processes gives the results of single runs, in grid order,
  with their parameters; bad input in a sweep raises InputError;
- deshell.plot and `python3 -m deshell plot` write a figure with the columns' units on the axes; a
  missing column is an error (exit 2);
- a module the package needs that the interpreter lacks is named together with the interpreter to use
  (/usr/bin/python3), and `python3 -m deshell` then exits with 1 and that line, without a traceback.
"""
import csv
import os
import subprocess
import sys
import tempfile
import types
import unittest

import numpy as np

import deshell

SRC = os.environ.get("DESHELL_SRC", os.getcwd())
BIN = os.environ.get("DESHELL_BIN", os.path.join(SRC, "build", "deshell"))
ARC = os.path.join(SRC, "cases", "arc.ini")
SETS = {"solver.steps": 3, "load.V": 20000}
PULLIN = {"load.V": 60000, "solver.steps": 3, "solver.max_cuts": 0, "mesh.nx": 4, "mesh.ny": 2}


def cli(*args):
    return subprocess.run([BIN, "run", *args], capture_output=True, text=True)


def cli_sets(d):
    out = []
    for k, v in d.items():
        out += ["--set", "%s=%s" % (k, v)]
    return out


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


class Deshell(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="t903.")
        cls.dir = cls.tmp.name
        cls.r = deshell.run(ARC, set=SETS, out=os.path.join(cls.dir, "py"), verbosity=0)
        cls.cli_out = os.path.join(cls.dir, "cli")
        p = cli(ARC, *cli_sets(SETS), "-q", "--out", cls.cli_out)
        assert p.returncode == 0, p.stderr

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_history_as_cli(self):
        head, rows = read_csv(os.path.join(self.cli_out, "history.csv"))
        r = self.r
        self.assertEqual(r.columns, head)
        self.assertEqual(len(r), 3)
        self.assertTrue(r.ok)
        for j, name in enumerate(head):
            col = r[name]
            self.assertIsInstance(col, np.ndarray)
            self.assertEqual(col.dtype, np.float64)
            if name != "wall_s":
                self.assertEqual(col.tolist(), [row[j] for row in rows], name)
        self.assertEqual(r["V"][-1], 20000.0)
        self.assertEqual(r.steps, [1, 2, 3])
        import h5py

        with h5py.File(os.path.join(self.cli_out, "solution.h5"), "r") as f:
            u = f["step3/displacement"][()]
        self.assertTrue(np.array_equal(r.fields[-1]["displacement"], u))
        self.assertTrue(np.array_equal(deshell.load(self.cli_out)["ux_edge"], r["ux_edge"]))

    def test_fields_lazy(self):
        r = self.r
        f = r.fields[-1]
        self.assertEqual(f.step, 3)
        self.assertIn("displacement", f.keys())
        self.assertEqual(f["displacement"].shape, (153, 3))
        self.assertEqual(f["thickness_stretch"].shape, (64,))
        self.assertEqual(r.fields[1].attrs["lambda"], r["lambda"][0])
        self.assertEqual(f.units["displacement"], "m")
        self.assertEqual(r.mesh["geometry"].shape, (153, 3))
        self.assertEqual(r.mesh["topology"].shape, (64, 6))
        self.assertEqual(len(r.fields), 3)
        self.assertEqual(r.units["V"], "V")
        self.assertEqual(r.units["ux_edge"], "m")
        with self.assertRaises(KeyError):
            f["nosuchfield"]
        with self.assertRaises(KeyError):
            r.fields[7]
        with self.assertRaises(KeyError):
            r["nosuchcolumn"]

    def test_history_pandas(self):
        saved = sys.modules.get("pandas", "absent")
        try:
            sys.modules["pandas"] = None  # import pandas raises ImportError
            h = self.r.history
            self.assertIsInstance(h, dict)
            self.assertEqual(list(h), self.r.columns)
            fake = types.ModuleType("pandas")
            fake.DataFrame = lambda d: ("DataFrame", list(d), d)
            sys.modules["pandas"] = fake
            kind, cols, d = self.r.history
            self.assertEqual((kind, cols), ("DataFrame", self.r.columns))
            self.assertTrue(np.array_equal(d["V"], self.r["V"]))
        finally:
            if saved == "absent":
                del sys.modules["pandas"]
            else:
                sys.modules["pandas"] = saved

    def test_input_error(self):
        bad = {"solver.stepz": 3}
        with self.assertRaises(deshell.InputError) as e:
            deshell.run(ARC, set=bad, out=os.path.join(self.dir, "bad"), verbosity=0)
        p = cli(ARC, *cli_sets(bad), "-q", "--out", os.path.join(self.dir, "badcli"))
        self.assertEqual(p.returncode, 2)
        self.assertEqual("deshell: error: " + e.exception.message, p.stderr.strip())
        self.assertIn("solver.stepz", e.exception.message)
        self.assertEqual(str(e.exception), e.exception.message)
        missing = os.path.join(self.dir, "nosuch.ini")
        with self.assertRaises(deshell.InputError) as e:
            deshell.run(missing, out=os.path.join(self.dir, "bad2"), verbosity=0)
        p = cli(missing, "-q", "--out", os.path.join(self.dir, "bad2cli"))
        self.assertEqual(p.returncode, 2)
        self.assertEqual("deshell: error: " + e.exception.message, p.stderr.strip())

    def test_solver_error(self):
        with self.assertRaises(deshell.SolverError) as e:
            deshell.run(ARC, set=PULLIN, out=os.path.join(self.dir, "pullin"), verbosity=0)
        p = cli(ARC, *cli_sets(PULLIN), "-q", "--out", os.path.join(self.dir, "pullincli"))
        self.assertEqual(p.returncode, 3)
        self.assertEqual("deshell: error: " + e.exception.message, p.stderr.strip())
        res = e.exception.result
        self.assertFalse(res.ok)
        self.assertGreater(e.exception.status, 0)
        self.assertGreaterEqual(len(res), 1)
        head, rows = read_csv(os.path.join(self.dir, "pullincli", "history.csv"))
        self.assertEqual(res["lambda"].tolist(), [row[1] for row in rows])

    def test_sweep(self):
        grid = {"geometry.t": [8e-4, 1e-3]}
        runs = deshell.sweep(ARC, grid, processes=2, set={"solver.steps": 2}, out=os.path.join(self.dir, "sweep"))
        self.assertEqual([r.params for r in runs], [{"geometry.t": 8e-4}, {"geometry.t": 1e-3}])
        for r in runs:
            self.assertTrue(r.ok)
            one = deshell.run(ARC, set={"solver.steps": 2, **r.params}, out=r.out + "_single", verbosity=0)
            self.assertEqual(r["ux_edge"].tolist(), one["ux_edge"].tolist())
        self.assertNotEqual(runs[0]["ux_edge"][-1], runs[1]["ux_edge"][-1])
        with self.assertRaises(deshell.InputError):
            deshell.sweep(ARC, {"geometry.tt": [1, 2]}, processes=2, out=os.path.join(self.dir, "sweepbad"))

    def test_plot(self):
        import matplotlib

        matplotlib.use("Agg")
        png = os.path.join(self.dir, "p.png")
        ax = deshell.plot(self.r, "V", "ux_edge", file=png)
        self.assertGreater(os.path.getsize(png), 1000)
        self.assertEqual(ax.get_xlabel(), "V [V]")
        self.assertEqual(ax.get_ylabel(), "ux_edge [m]")
        png2 = os.path.join(self.dir, "q.png")
        env = dict(os.environ, MPLBACKEND="Agg")
        env.pop("DISPLAY", None)
        p = subprocess.run([sys.executable, "-m", "deshell", "plot", self.r.out, "V", "ux_edge", "-o", png2],
                           capture_output=True, text=True, env=env)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertGreater(os.path.getsize(png2), 1000)
        p = subprocess.run([sys.executable, "-m", "deshell", "plot", self.r.out, "V", "nosuch"],
                           capture_output=True, text=True, env=env)
        self.assertEqual(p.returncode, 2)
        self.assertIn("no column 'nosuch'", p.stderr)


if __name__ == "__main__":
    unittest.main()


class MissingModules(unittest.TestCase):
    """A module the package needs that this interpreter lacks is named with the interpreter to use."""

    def test_require_names_the_interpreter(self):
        with self.assertRaises(ImportError) as cm:
            deshell._lib.require("deshell_no_such_module")
        msg = str(cm.exception)
        self.assertIn("deshell_no_such_module", msg)
        self.assertIn(sys.executable, msg)
        self.assertIn("/usr/bin/python3", msg)

    def test_cli_without_matplotlib(self):
        # an interpreter whose matplotlib import fails: a one-line message and exit 1, no traceback
        with tempfile.TemporaryDirectory(prefix="t903.nompl.") as d:
            os.mkdir(os.path.join(d, "matplotlib"))
            with open(os.path.join(d, "matplotlib", "__init__.py"), "w") as f:
                f.write("raise ImportError('No module named matplotlib (stand-in)')\n")
            env = dict(os.environ, PYTHONPATH=os.pathsep.join([d] + sys.path))
            p = subprocess.run([sys.executable, "-m", "deshell", "plot", d, "V", "ux_edge", "-o",
                                os.path.join(d, "x.png")], capture_output=True, text=True, env=env)
            self.assertEqual(p.returncode, 1, p.stderr)
            self.assertIn("run it with /usr/bin/python3", p.stderr)
            self.assertNotIn("Traceback", p.stderr)
