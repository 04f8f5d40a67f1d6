"""deshell/_lib.py: libdeshell loaded with ctypes, the prototypes of runtime/deshell.h, and the C status
turned into Python exceptions.

The library is the one CMake built next to this package (deshell/_paths.py), or the file named by the
environment variable DESHELL_LIBRARY; the Gmsh helper deshell-gmsh the one installed with it, unless
DESHELL_GMSH_HELPER names another.
"""
import ctypes
import os

from . import _paths

API_VERSION = 1

# status codes (enum ds_status in deshell.h)
DS_OK = 0
DS_ERR_INPUT = -1


class Error(Exception):
    """A deshell error: `message` is the one line `deshell` prints after "deshell: error:", `status` the C
    status (ds_status), `trace` the whole text with the call trace."""

    def __init__(self, message, status=None, trace=""):
        super().__init__(message)
        self.message = message
        self.status = status
        self.trace = trace or message


class InputError(Error):
    """Bad input: a case file, key or value, a missing file (`deshell run` exits with 2)."""


class SolverError(Error):
    """The solver gave up (`deshell run` exits with 3); `result` holds the converged steps."""

    def __init__(self, message, status=None, trace="", result=None):
        super().__init__(message, status, trace)
        self.result = result


_lib = None


def _proto(lib, name, restype, *argtypes):
    f = getattr(lib, name)
    f.restype = restype
    f.argtypes = list(argtypes)


def lib():
    """The loaded library (loaded on first use)."""
    global _lib
    if _lib is not None:
        return _lib
    path = os.environ.get("DESHELL_LIBRARY") or _paths.LIBRARY
    # the library finds the Gmsh helper next to the running program, which is python here: name it instead
    if not os.environ.get("DESHELL_GMSH_HELPER") and os.access(_paths.GMSH_HELPER, os.X_OK):
        os.environ["DESHELL_GMSH_HELPER"] = _paths.GMSH_HELPER
    try:
        L = ctypes.CDLL(path)
    except OSError as e:
        raise Error("cannot load the deshell library %s: %s (set DESHELL_LIBRARY to libdeshell.so)" % (path, e))
    P, I, D, S, V = ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_char_p, None
    PP = ctypes.POINTER(ctypes.c_void_p)
    SZ = ctypes.POINTER(ctypes.c_size_t)
    DP = ctypes.POINTER(ctypes.c_double)
    _proto(L, "ds_status_name", S, I)
    _proto(L, "ds_ctx_create", I, PP)
    _proto(L, "ds_ctx_destroy", V, PP)
    _proto(L, "ds_ctx_message", S, P)
    _proto(L, "ds_ctx_status", I, P)
    _proto(L, "ds_ctx_clear", V, P)
    _proto(L, "ds_ctx_set_verbosity", V, P, I)
    _proto(L, "ds_case_load", I, P, S, I, ctypes.POINTER(S), PP)
    _proto(L, "ds_case_destroy", V, PP)
    _proto(L, "ds_case_run", I, P, P, S, I)
    _proto(L, "ds_results_open", I, P, S, PP)
    _proto(L, "ds_results_destroy", V, PP)
    _proto(L, "ds_results_rows", I, P)
    _proto(L, "ds_results_columns", I, P)
    _proto(L, "ds_results_column_name", S, P, I)
    _proto(L, "ds_results_column", DP, P, I)
    _proto(L, "ds_results_saved_steps", I, P)
    _proto(L, "ds_results_saved_step", I, P, I)
    _proto(L, "ds_results_field_shape", I, P, P, I, S, SZ, SZ)
    _proto(L, "ds_results_field_read", I, P, P, I, S, DP, ctypes.c_size_t)
    _lib = L
    return L


def _text(b):
    return b.decode("utf-8", "replace") if b else ""


class Context:
    """A ds_ctx for the length of a `with` block."""

    def __init__(self, verbosity=1):
        self.L = lib()
        self.ptr = ctypes.c_void_p()
        if self.L.ds_ctx_create(ctypes.byref(self.ptr)) != DS_OK:
            raise MemoryError("deshell: out of memory creating the context")
        self.L.ds_ctx_set_verbosity(self.ptr, int(verbosity))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.L.ds_ctx_destroy(ctypes.byref(self.ptr))

    def error(self, status, **kw):
        """The exception for a failed call's status, with the context's message."""
        trace = _text(self.L.ds_ctx_message(self.ptr))
        line = trace.split("\n", 1)[0] or _text(self.L.ds_status_name(status))
        if status == DS_ERR_INPUT:
            return InputError(line, status, trace)
        if status > 0:
            return SolverError(line, status, trace, **kw)
        return Error(line, status, trace)

    def check(self, status):
        if status != DS_OK:
            raise self.error(status)


def run_case(path, sets, out, restart, verbosity):
    """Load and run a scene; returns (status, one-line message, trace) with status 0 or > 0 (solver gave
    up); raises InputError / Error for a negative status."""
    with Context(verbosity) as ctx:
        L = ctx.L
        enc = [s.encode() for s in sets]
        arr = (ctypes.c_char_p * max(1, len(enc)))(*enc)
        case = ctypes.c_void_p()
        st = L.ds_case_load(ctx.ptr, path.encode() if path is not None else None, len(enc), arr, ctypes.byref(case))
        if st != DS_OK:
            raise ctx.error(st)
        try:
            st = L.ds_case_run(ctx.ptr, case, out.encode(), 1 if restart else 0)
            if st < 0:
                raise ctx.error(st)
            if st > 0:
                e = ctx.error(st)
                return st, e.message, e.trace
            return 0, "", ""
        finally:
            L.ds_case_destroy(ctypes.byref(case))


def require(name):
    """Import the module name (numpy, h5py, matplotlib); if it is missing, an ImportError that says which
    interpreter this is and what it needs (a pyenv or venv python3 first on PATH often lacks them)."""
    import importlib
    import sys

    try:
        return importlib.import_module(name)
    except ImportError as e:
        raise ImportError("%s: the deshell package needs NumPy, h5py and matplotlib, which %s does not have; run it "
                          "with /usr/bin/python3 (Debian: python3-numpy, python3-h5py, python3-matplotlib)"
                          % (e, sys.executable)) from None


def read_history(out):
    """The history of an output folder through ds_results: (column names, list of float64 arrays, saved steps)."""
    np = require("numpy")

    with Context(0) as ctx:
        L = ctx.L
        r = ctypes.c_void_p()
        ctx.check(L.ds_results_open(ctx.ptr, out.encode(), ctypes.byref(r)))
        try:
            nrow, ncol = L.ds_results_rows(r), L.ds_results_columns(r)
            names, cols = [], []
            for j in range(ncol):
                names.append(_text(L.ds_results_column_name(r, j)))
                p = L.ds_results_column(r, j)
                cols.append(np.ctypeslib.as_array(p, shape=(nrow,)).copy() if nrow else np.zeros(0))
            steps = [L.ds_results_saved_step(r, i) for i in range(L.ds_results_saved_steps(r))]
        finally:
            L.ds_results_destroy(ctypes.byref(r))
    return names, cols, steps
