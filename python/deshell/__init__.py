"""deshell: run deshell scenes from Python, in-process through the C library (libdeshell, runtime/deshell.h).

    import deshell
    r = deshell.run("cases/arc.ini", set={"load.V": 20000}, out="out/arc20")
    r["V"], r["ux_edge"]                  # history columns as NumPy arrays
    r.history                             # all of them: a pandas DataFrame if pandas is installed, else a dict
    u = r.fields[-1]["displacement"]      # a field of the last saved step, read from solution.h5 on access
    runs = deshell.sweep("cases/arc.ini", {"geometry.t": [5e-4, 1e-3]}, processes=2)
    deshell.plot(r, "V", "ux_edge")       # matplotlib

Errors of the C side arrive as exceptions with the one-line message `deshell` prints: InputError (bad
case file, key or value; `deshell run` exits with 2), SolverError (the solver gave up, exit 3; its
`result` holds the converged steps), Error (anything else). The output folder is the same as that of
`deshell run` (docs/output.md).
"""
import itertools
import os
import tempfile

from . import _paths
from ._lib import Error, InputError, SolverError  # noqa: F401  (the package's exceptions)
from . import _lib

__all__ = ["run", "sweep", "plot", "load", "Result", "case_path", "Error", "InputError", "SolverError"]
__version__ = _paths.VERSION


def case_path(name):
    """The path of an example scene shipped with deshell ("arc.ini" or "arc"): the source tree's cases/
    folder for a build, <prefix>/share/deshell/cases for an installed copy."""
    p = os.path.join(_paths.CASES, name)
    if not os.path.exists(p) and not name.endswith(".ini"):
        p += ".ini"
    if not os.path.exists(p):
        raise InputError("no example scene '%s' in %s" % (name, _paths.CASES))
    return p


def _set_list(set):
    """--set assignments from a dict {"section.key": value} or a list of "section.key=value" strings."""
    if set is None:
        return []
    if isinstance(set, dict):
        out = []
        for k, v in set.items():
            if isinstance(v, bool):
                v = "on" if v else "off"
            elif isinstance(v, (list, tuple)):
                v = ", ".join(str(x) for x in v)
            out.append("%s=%s" % (k, v))
        return out
    if isinstance(set, str):
        return [set]
    return [str(s) for s in set]


class StepFields:
    """The fields of one saved step, read from solution.h5 on access: `f["displacement"]` is a NumPy array
    ([nnode][3] for node vectors, [nelem] for cell scalars; docs/output.md lists them); `f.attrs` the
    history row of the step, `f.units` the unit of each field."""

    def __init__(self, h5path, step):
        self.h5path, self.step = h5path, step

    def _group(self, fn):
        h5py = _lib.require("h5py")

        with h5py.File(self.h5path, "r") as f:
            return fn(f["step%d" % self.step] if self.step else f["mesh"])

    def keys(self):
        return self._group(lambda g: list(g.keys()))

    def __iter__(self):
        return iter(self.keys())

    def __contains__(self, name):
        return name in self.keys()

    def __getitem__(self, name):
        def read(g):
            if name not in g:
                raise KeyError("%s: no field '%s' in step %d (fields: %s)" % (self.h5path, name, self.step,
                                                                           ", ".join(g.keys())))
            return g[name][()]

        return self._group(read)

    @property
    def attrs(self):
        return self._group(lambda g: {k: v.item() if hasattr(v, "item") else v for k, v in g.attrs.items()})

    @property
    def units(self):
        def u(g):
            return {k: _str(g[k].attrs.get("unit", "")) for k in g.keys()}

        return self._group(u)

    def __repr__(self):
        return "<deshell fields of step %d: %s>" % (self.step, ", ".join(self.keys()))


def _str(v):
    return v.decode() if isinstance(v, bytes) else str(v)


class _Steps:
    """r.fields[step]: the saved steps by number; a negative index counts from the last saved step."""

    def __init__(self, result):
        self._r = result

    def __getitem__(self, step):
        steps = self._r.steps
        if step < 0:
            if -step > len(steps):
                raise IndexError("%d saved steps" % len(steps))
            step = steps[step]
        if step not in steps:
            raise KeyError("step %d has no saved fields (saved: %s)" % (step, steps))
        return StepFields(self._r.h5, step)

    def __iter__(self):
        return (StepFields(self._r.h5, s) for s in self._r.steps)

    def __len__(self):
        return len(self._r.steps)


class Result:
    """A run's output folder: `columns`, `history` (DataFrame or dict of arrays), `r[name]` (one column as a
    NumPy array), `units` (column -> unit), `steps` (saved step numbers), `fields[step][name]` (lazy),
    `mesh` (geometry and topology, lazy), `status` (0 completed, > 0 the solver gave up), `message`."""

    def __init__(self, out, status=0, message="", params=None):
        self.out = os.path.abspath(out)
        self.h5 = os.path.join(self.out, "solution.h5")
        self.status, self.message = status, message
        self.params = dict(params or {})
        names, cols, steps = _lib.read_history(self.out)
        self.columns = names
        self._cols = dict(zip(names, cols))
        self.steps = steps
        self.fields = _Steps(self)
        self.mesh = StepFields(self.h5, 0)
        self._units = None

    @property
    def ok(self):
        """True when the load path completed."""
        return self.status == 0

    def __getitem__(self, name):
        try:
            return self._cols[name]
        except KeyError:
            raise KeyError("no column '%s' in %s/history.csv (columns: %s)" % (name, self.out,
                                                                              ", ".join(self.columns))) from None

    def __contains__(self, name):
        return name in self._cols

    def __len__(self):
        return len(self._cols[self.columns[0]]) if self.columns else 0

    @property
    def history(self):
        """The history: a pandas DataFrame when pandas is installed, else a dict column -> NumPy array."""
        try:
            import pandas
        except ImportError:
            return dict(self._cols)
        return pandas.DataFrame({k: self._cols[k] for k in self.columns})

    @property
    def units(self):
        """Unit of each history column (from solution.h5; "" where it has none)."""
        if self._units is None:
            h5py = _lib.require("h5py")

            with h5py.File(self.h5, "r") as f:
                self._units = dict(zip((_str(c) for c in f.attrs["columns"]), (_str(u) for u in f.attrs["column_units"])))
        return self._units

    def __repr__(self):
        state = "completed" if self.ok else "stopped: " + self.message
        return "<deshell.Result %s: %d steps, %s; columns %s>" % (self.out, len(self), state, ", ".join(self.columns))


def load(out):
    """The Result of an existing output folder (of `deshell run` or of deshell.run)."""
    return Result(out)


def run(case, set=None, out=None, restart=False, verbosity=1, params=None):
    """Run a scene in this process and return its Result.

    case       the scene file (str or path)
    set        keys to set, {"section.key": value} or ["section.key=value", ...] (as `deshell run --set`)
    out        the output folder (default: a new temporary folder, r.out)
    restart    continue the run in `out` from its checkpoint (as `deshell run --restart`)
    verbosity  the log on stderr: 0 nothing, 1 warnings (default), 2 the step log of `deshell run`

    Raises InputError for bad input, SolverError (with .result) when the solver gives up, Error otherwise.
    """
    sets = _set_list(set)
    if out is None:
        out = tempfile.mkdtemp(prefix="deshell-")
    out = os.fspath(out)
    st, msg, trace = _lib.run_case(os.fspath(case), sets, out, restart, verbosity)
    res = Result(out, st, msg, params)
    if st:
        raise SolverError(msg, st, trace, result=res)
    return res


def _point(args):
    """One point of a sweep, in a worker process: (status, message, out) or the exception's (kind, message)."""
    case, sets, out, verbosity = args
    try:
        st, msg, _ = _lib.run_case(case, sets, out, False, verbosity)
        return ("ok", st, msg, out)
    except Error as e:
        return (type(e).__name__, e.status, e.message, e.trace)


def sweep(case, grid, processes=2, set=None, out=None, verbosity=0):
    """Run a scene over every combination of the values in grid, several runs at a time.

    grid       {"section.key": [values...], ...}: the runs are the Cartesian product, in order
    processes  runs at the same time, each in its own process (HDF5 and Gmsh are not thread-safe); the
               solver uses one thread per run unless set gives solver.threads
    set        keys set in every run (as for run)
    out        a folder for the runs (one sub-folder per point, named by its values; default: temporary)

    Returns a list of Result in the order of the grid, each with .params (its grid values). A run whose
    solver gave up is kept (r.ok False, r.message); bad input raises InputError. Scripts that call sweep
    need the `if __name__ == "__main__":` guard (worker processes import the calling script).
    """
    import multiprocessing

    base = _set_list(set)
    if not any(s.split("=", 1)[0].strip() == "solver.threads" for s in base):
        base.append("solver.threads=1")
    keys = list(grid)
    points = [dict(zip(keys, vals)) for vals in itertools.product(*(list(grid[k]) for k in keys))]
    if out is None:
        out = tempfile.mkdtemp(prefix="deshell-sweep-")
    os.makedirs(out, exist_ok=True)
    jobs = []
    for i, p in enumerate(points):
        name = "%03d_" % i + "_".join("%s=%s" % (k.split(".")[-1], v) for k, v in p.items())
        name = "".join(c if c.isalnum() or c in "._=-+" else "_" for c in name)
        jobs.append((os.fspath(case), base + _set_list(p), os.path.join(os.fspath(out), name), verbosity))
    if processes and processes > 1 and len(jobs) > 1:
        # spawn: fresh interpreters, no state (OpenMP, HDF5, BLAS threads) inherited from this process
        with multiprocessing.get_context("spawn").Pool(min(processes, len(jobs))) as pool:
            done = pool.map(_point, jobs, chunksize=1)
    else:
        done = [_point(j) for j in jobs]
    results = []
    for p, res in zip(points, done):
        if res[0] != "ok":
            kind, status, msg, trace = res
            cls = {"InputError": InputError, "SolverError": SolverError}.get(kind, Error)
            raise cls("%s (run %s)" % (msg, ", ".join("%s=%s" % kv for kv in p.items())), status, trace)
        _, st, msg, o = res
        results.append(Result(o, st, msg, p))
    return results


def plot(results, x, y, ax=None, file=None, label=None, title=None, **kw):
    """Plot history columns: y (a name or a list of names) over x, for one Result, an output folder or a
    list of them (a sweep: one line per run, labelled by its parameters). Axis labels carry the units.
    Draws into ax (default: a new figure); file: also save the figure there. Returns the Axes."""
    matplotlib = _lib.require("matplotlib")

    if ax is None and file is not None and not os.environ.get("DISPLAY"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if isinstance(results, (Result, str, os.PathLike)):
        results = [results]
    results = [r if isinstance(r, Result) else load(r) for r in results]
    ys = [y] if isinstance(y, str) else list(y)
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
    many = len(results) > 1
    for r in results:
        for name in ys:
            parts = []
            if len(ys) > 1:
                parts.append(name)
            if many:
                parts.append(", ".join("%s = %s" % (k, v) for k, v in r.params.items()) or os.path.basename(r.out))
            lab = label if label is not None else (" ".join(parts) or None)
            ax.plot(r[x], r[name], marker=".", label=lab, **kw)
    units = results[0].units

    def axis(names):
        u = [units.get(n, "") for n in names]
        text = ", ".join(names)
        return text + (" [%s]" % u[0] if u[0] and all(v == u[0] for v in u) else "")

    ax.set_xlabel(axis([x]))
    ax.set_ylabel(axis(ys))
    ax.set_title(title if title is not None else
                 "%s over %s: %s" % (", ".join(ys), x, os.path.basename(results[0].out) if not many else
                                     "%d runs" % len(results)))
    ax.grid(True, alpha=0.3)
    if any(line.get_label() and not line.get_label().startswith("_") for line in ax.get_lines()):
        ax.legend(loc="best", fontsize=8)
    if file is not None:
        ax.figure.savefig(file, dpi=130, bbox_inches="tight")
    return ax
