"""derive/emit.py: differentiate the pointwise densities of derive/shell.py and emit C kernels.

Usage:  python3 derive/emit.py [--out generated] [--jobs 2] [--force]

For every variant in derive/variants.py this writes generated/dsk_<name>.c with one function
following runtime/kernels/kernel_abi.h, and generated/registry.h + generated/registry.c with the
kernel and law descriptor tables (the laws' constants with units, help, bounds, defaults and
representative values, derive/laws.py).

Each kernel file's banner carries the sha256 of what it is generated from and nothing else: the
kernel's problem as built by derive/ (its law, its variant, the shared kinematics, in SymPy's
exact srepr form, so a comment or an unrelated law in derive/ does not enter), this file's own
source and the SymPy version. A file whose banner already has the hash it would get is kept as it
is without differentiating (--force: re-derive everything); so adding a law derives, writes and
rebuilds only that law's kernels and the registry, a change of the shared shell kinematics
changes every shell kernel, and a change of this file changes every file.

Derivatives are chained forward through the problem's nodes (forward-mode differentiation with
symbolic placeholders): for a node q(s) of earlier quantities s,

    grad q = sum_s q_s grad s,      hess q = sum_{s,t} q_st grad s grad t^T + sum_s q_s hess s,

with exact zeros propagated, and each stage is reduced by common-subexpression elimination.
The emitted point loop has no early exit (a point outside the model's domain is found by a
min-reduction), carries DSK_IVDEP (the out rows of one point do not alias) and the function
DSK_CLONES (runtime/kernels/kernel_abi.h: an AVX2 clone without FMA next to the baseline one,
chosen at load time; both round identically), so the loop over a batch of points vectorises. A
two-branch Piecewise (derive/stretches.py) is printed as a select, both branches evaluated.
Output is deterministic: every iteration order is explicit (lists, never sets or dicts keyed by
hash), CSE temporaries are numbered in one sequence, and nothing depends on PYTHONHASHSEED.
"""
import argparse
import hashlib
import multiprocessing
import os
import re
import sys

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.precedence import precedence, PRECEDENCE

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from shell import shell_problem, kl_problem, koiter_problem, law_problem  # noqa: E402
from hhj import membrane_problem, curvature_problem, volume_problem, edge_problem  # noqa: E402
from variants import variants  # noqa: E402
from solid import solid_problem  # noqa: E402
from visco import visco_problem  # noqa: E402
from laws import LAWS  # noqa: E402


def geom_problem(which):
    if which == "membrane":
        return membrane_problem()
    if which == "curvature":
        return curvature_problem()
    if which == "volume":
        return volume_problem()
    return edge_problem(which.split("_", 1)[1])


BUILDERS = {"shell": shell_problem, "kl": kl_problem, "koiter": koiter_problem, "law": law_problem,
            "geom": geom_problem, "solid": solid_problem, "visco": visco_problem}
KINDS = {"law": "DSK_KIND_LAW", "shell": "DSK_KIND_SHELL", "kl": "DSK_KIND_KL",
         "koiter": "DSK_KIND_KOITER", "geom": "DSK_KIND_GEOM", "solid": "DSK_KIND_SOLID", "visco": "DSK_KIND_VISCO"}


# ---------------------------------------------------------------------------------------------
# C printing: no pow() for small integer and half-integer powers, decimal literals
# ---------------------------------------------------------------------------------------------
class Printer(C99CodePrinter):
    def _mulrep(self, b, n):
        s = self.parenthesize(b, PRECEDENCE["Mul"])
        return "*".join([s] * n)

    def _print_Pow(self, e):
        b, x = e.base, e.exp
        if x.is_Integer:
            n = int(x)
            if n == 1:
                return self._print(b)
            if 2 <= n <= 6:
                return "(" + self._mulrep(b, n) + ")"
            if -6 <= n <= -1:
                return "(1.0/(" + self._mulrep(b, -n) + "))"
        if x.is_Rational and x.q == 2 and abs(x.p) <= 5:
            s = "sqrt(" + self._print(b) + ")"
            m = (abs(x.p) - 1) // 2
            body = s if m == 0 else "(" + self._mulrep(b, m) + ")*" + s
            return "(" + body + ")" if x.p > 0 else "(1.0/(" + body + "))"
        return "pow(%s, %s)" % (self._print(b), self._print(x))

    def _print_Rational(self, e):
        v = repr(float(e))
        return "(" + v + ")" if v.startswith("-") else v

    def _print_Integer(self, e):
        v = "%d.0" % int(e)
        return "(" + v + ")" if v.startswith("-") else v

    def _print_Float(self, e):
        return repr(float(e))

    def _print_Piecewise(self, e):
        # a select on one line: both branches are evaluated, so the point loop has no jump
        if len(e.args) != 2 or e.args[1][1] != sp.true:
            raise ValueError("only two-branch Piecewise (cond, else) is emitted")
        (a, cond), (b, _) = e.args
        return "((%s) ? (%s) : (%s))" % (self._print(cond), self._print(a), self._print(b))


PRINTER = Printer()


def cprint(expr):
    return PRINTER.doprint(expr)


def ops(expr):
    return int(sp.count_ops(expr, visual=False))


# ---------------------------------------------------------------------------------------------
# forward chain of first and second derivatives
# ---------------------------------------------------------------------------------------------
def is_trivial(e):
    return e.is_Number or e.is_Symbol


class Emitter:
    """Collects assignment lines of one kernel body, stage by stage."""

    def __init__(self):
        self.lines = []          # C lines of the point loop body
        self.ntemp = 0           # CSE temporaries t0, t1, ... numbered across stages
        self.nops = 0

    def stage(self, title, named):
        """named: list of (lhs C string or Symbol, expr). Reduce by CSE and append assignments.
        Returns the list of reduced right-hand sides (for outputs)."""
        if not named:
            return []
        exprs = [e for _, e in named]
        temps = sp.numbered_symbols("t", start=self.ntemp)
        repl, red = sp.cse(exprs, symbols=temps, order="canonical")
        self.ntemp += len(repl)
        self.lines.append("/* %s */" % title)
        for s, e in repl:
            self.lines.append("const double %s = %s;" % (s, cprint(e)))
            self.nops += ops(e)
        for (lhs, _), e in zip(named, red):
            if isinstance(lhs, sp.Symbol):
                self.lines.append("const double %s = %s;" % (lhs, cprint(e)))
            else:
                self.lines.append("%s = %s;" % (lhs, cprint(e)))
            self.nops += ops(e)
        return red


def derive(problem):
    names = [str(s) for s, _ in problem.inputs] + [str(s) for s, _ in problem.geo]
    names += [str(s) for s, _, _ in problem.prm] + [str(s) for s, _ in problem.nodes]
    names += [str(s) for s, _ in problem.consts]
    for nm in names:
        if nm[0] == "t" and nm[1:].isdigit() or nm in ("q", "nq", "in", "out", "geo", "prm", "first_bad", "bad_q"):
            raise ValueError("%s: symbol name %s clashes with the generated code's names" % (problem.name, nm))
    if len(set(names)) != len(names):
        raise ValueError("%s: duplicate symbol names" % problem.name)
    xs = [s for s, _ in problem.inputs]
    n = len(xs)
    grad = {}                   # symbol -> list of n exprs
    hess = {}                   # symbol -> dict (j,k) j<=k -> expr
    for i, x in enumerate(xs):
        grad[x] = [sp.Integer(1) if j == i else sp.Integer(0) for j in range(n)]
        hess[x] = {}
    active = list(xs)           # ordered: inputs then nodes
    em = Emitter()

    def chained(expr):
        dep = [s for s in active if expr.has(s)]
        d1 = [sp.diff(expr, s) for s in dep]
        d2 = [[sp.diff(d1[a], dep[b]) if b >= a else None for b in range(len(dep))]
              for a in range(len(dep))]
        for a in range(len(dep)):
            for b in range(a):
                d2[a][b] = d2[b][a]
        g = []
        for j in range(n):
            g.append(sp.Add(*[d1[a] * grad[s][j] for a, s in enumerate(dep) if grad[s][j] != 0]))
        H = {}
        for j in range(n):
            for k in range(j, n):
                terms = []
                for a, s in enumerate(dep):
                    if grad[s][j] == 0:
                        continue
                    for b, t in enumerate(dep):
                        if grad[t][k] == 0 or d2[a][b] == 0:
                            continue
                        terms.append(d2[a][b] * grad[s][j] * grad[t][k])
                for a, s in enumerate(dep):
                    h = hess[s].get((j, k), 0)
                    if h != 0 and d1[a] != 0:
                        terms.append(d1[a] * h)
                H[(j, k)] = sp.Add(*terms)
        return g, H

    for sym, expr in problem.nodes:
        g, H = chained(expr)
        named = [(sym, expr)]
        gs, hs = [], {}
        for j in range(n):
            if g[j] == 0 or is_trivial(g[j]):
                gs.append(g[j])
            else:
                ph = sp.Symbol("d_%s_%d" % (sym, j), real=True)
                named.append((ph, g[j]))
                gs.append(ph)
        for j in range(n):
            for k in range(j, n):
                h = H[(j, k)]
                if h == 0 or is_trivial(h):
                    if h != 0:
                        hs[(j, k)] = h
                else:
                    ph = sp.Symbol("h_%s_%d_%d" % (sym, j, k), real=True)
                    named.append((ph, h))
                    hs[(j, k)] = ph
        em.stage("node %s and its derivatives" % sym, named)
        grad[sym], hess[sym] = gs, hs
        active.append(sym)

    if problem.domain:
        # no early exit (it would keep the point loop from vectorising): the first point outside
        # the domain is kept by a min-reduction, the others are evaluated on (NaN/inf, no traps)
        conds = " | ".join("!(%s > 0.0)" % cprint(c) for c in problem.domain)
        em.lines.append("/* domain of the model: remember the first point outside it */")
        em.lines.append("const int bad_q = (%s) ? q : nq;" % conds)
        em.lines.append("first_bad = bad_q < first_bad ? bad_q : first_bad;")

    g, H = chained(problem.F)
    outs = [("out[0*nq + q]", problem.F)]
    for j in range(n):
        outs.append(("out[%d*nq + q]" % (1 + j), g[j]))
    idx = 1 + n
    for j in range(n):
        for k in range(j, n):
            outs.append(("out[%d*nq + q]" % idx, H[(j, k)]))
            idx += 1
    em.stage("density, gradient, packed upper Hessian", outs)
    return em


# ---------------------------------------------------------------------------------------------
# C templates
# ---------------------------------------------------------------------------------------------
FILE_TEMPLATE = """/* generated/dsk_{name}.c: generated by derive/emit.py, do not edit.
 * inputs sha256 {hash} (this kernel's problem from derive/ and derive/emit.py), SymPy {sympy}
 * variant {variant}; {ops} flops per point, body {size} bytes
 *
 * {doc}
 *
 * inputs  (differentiated, [nin][nq]):
{inputs}
 * geo     (per point, [ngeo][nq]):
{geo}
 * prm     (constants):
{prm}
 * out [{nout}][nq]: value, gradient [{nin}], packed upper Hessian [{nh}] (runtime/kernels/kernel_abi.h)
 */
#include "kernel_abi.h"
#include <math.h>

DSK_CLONES int dsk_{name}(const double *restrict prm, int nq, const double *restrict geo,
{pad}const double *restrict in, double *restrict out)
{{
{unpack_prm}{consts}  (void)geo;
{first_bad}  DSK_IVDEP
  for (int q = 0; q < nq; q++) {{
{unpack}{body}
  }}
  return {ret};
}}
"""


with open(os.path.abspath(__file__), "rb") as _f:
    EMIT_SOURCE = _f.read()     # every generated file depends on this file (printer, chain, templates)


def problem_hash(builder, kw, problem):
    """sha256 (16 hex digits) of everything kernel file dsk_<name>.c is generated from: the problem
    (inputs, data, constants, nodes, density, domain, documentation; exact srepr forms), for a law
    kernel the law's metadata (its check function), this file's source and the SymPy version."""
    h = hashlib.sha256()

    def put(x):
        b = x.encode() if isinstance(x, str) else x
        h.update(b"%d:" % len(b))
        h.update(b)
    put(EMIT_SOURCE)
    put(sp.__version__)
    put(builder)
    put(repr([(k, kw[k]) for k in sorted(kw)]))
    put(problem.name)
    put(problem.doc)
    for s_, hp in problem.inputs + problem.geo:
        put(sp.srepr(s_) + hp)
    for s_, u, hp in problem.prm:
        put(sp.srepr(s_) + u + hp)
    for s_, e in problem.consts + problem.nodes:
        put(sp.srepr(s_) + "=" + sp.srepr(e))
    put(sp.srepr(problem.F))
    for e in problem.domain:
        put(sp.srepr(e))
    if builder == "law":
        put(LAWS[kw["law"]].key())
    return h.hexdigest()[:16]


LAW_CHECK_TEMPLATE = """
/* Admissibility of the law's constants (dsk_law.check, derive/laws.py): condition i holds iff
 * out[i] > 0; out[0] is the initial shear modulus mu0 [Pa].
{conds}
 */
void dsk_law_{law}_check(const double *restrict prm, double *restrict out)
{{
{unpack}{body}
}}
"""


def law_check_source(law):
    L = LAWS[law]
    syms, p = L.symbols()
    conds = L.conditions(p)
    unpack = "".join("  const double %s = prm[%d];\n" % (s_, i) for i, s_ in enumerate(syms)
                     if any(e.has(s_) for e, _ in conds))
    body = "\n".join("  out[%d] = %s;" % (i, cprint(e)) for i, (e, _) in enumerate(conds))
    return LAW_CHECK_TEMPLATE.format(
        law=law, conds="\n".join(" *   out[%d]: %s" % (i, t) for i, (e, t) in enumerate(conds)),
        unpack=unpack, body=body)


def render(builder, kw, problem, em, phash, size):
    nin = len(problem.inputs)
    name = problem.name
    if not problem.prm:
        unpack_prm = "  (void)prm;\n"
    else:
        unpack_prm = ""
    unpack_prm += "".join("  const double %s = prm[%d]; /* %s [%s] */\n" % (s, i, h, u)
                         for i, (s, u, h) in enumerate(problem.prm))
    consts = ""
    if problem.consts:
        consts = "  /* constants of the point loop (series coefficients, derive/stretches.py) */\n"
        consts += "".join("  const double %s = %s;\n" % (s, cprint(e)) for s, e in problem.consts)
    unpack = "".join("    const double %s = geo[%d*nq + q]; /* %s */\n" % (s, i, h)
                     for i, (s, h) in enumerate(problem.geo))
    unpack += "".join("    const double %s = in[%d*nq + q]; /* %s */\n" % (s, i, h)
                      for i, (s, h) in enumerate(problem.inputs))
    body = "\n".join("    " + ln for ln in em.lines)
    variant = ", ".join("%s=%s" % (k, kw[k]) for k in sorted(kw)) or "-"
    src = FILE_TEMPLATE.format(
        name=name, hash=phash, sympy=sp.__version__, variant=variant, ops=em.nops, size=size,
        doc=problem.doc.replace("\n", "\n * "),
        inputs="\n".join(" *   %2d %-6s %s" % (i, s, h) for i, (s, h) in enumerate(problem.inputs)),
        geo="\n".join(" *   %2d %-6s %s" % (i, s, h) for i, (s, h) in enumerate(problem.geo)) or " *   (none)",
        prm="\n".join(" *   %2d %-6s %s [%s]" % (i, s, h, u) for i, (s, u, h) in enumerate(problem.prm)) or " *   (none)",
        nout=1 + nin + nin * (nin + 1) // 2, nin=nin, nh=nin * (nin + 1) // 2,
        pad=" " * len("DSK_CLONES int dsk_%s(" % name), unpack_prm=unpack_prm, consts=consts, unpack=unpack,
        body=body, first_bad="  int first_bad = nq;\n" if problem.domain else "",
        ret="first_bad < nq ? first_bad + 1 : 0" if problem.domain else "0")
    if builder == "law":
        src += law_check_source(kw["law"])
    return src


BANNER_RE = re.compile(r"^ \* inputs sha256 ([0-9a-f]{16}) .*\n \* variant .*; (\d+) flops per point, body (\d+) bytes$",
                       re.M)


def existing(path):
    """(hash, ops, size) from the banner of an existing kernel file, or None."""
    try:
        with open(path) as f:
            head = f.read(2048)
    except OSError:
        return None
    m = BANNER_RE.search(head)
    return (m.group(1), int(m.group(2)), int(m.group(3))) if m else None


def c_double(x):
    if x is None:
        return "0.0"
    if x == float("inf"):
        return "HUGE_VAL"
    if x == float("-inf"):
        return "(-HUGE_VAL)"
    v = repr(float(x))
    return "(" + v + ")" if v.startswith("-") else v


def c_string(t):
    return '"' + t.replace("\\", "\\\\").replace('"', '\\"') + '"'


def law_descriptors(c):
    """Append the law table (dsk_laws) to the registry source lines c."""
    for name, L in LAWS.items():
        syms, p = L.symbols()
        conds = L.conditions(p)
        c.append("static const dsk_constant law_%s_constants[] = {" % name)
        for k in L.constants:
            c.append("  {%s, %s, %s, %s, %s, %d, %d, %d, %s, %d, %s}," % (
                c_string(k.name), c_string(k.unit), c_string(k.help),
                c_double(-float("inf") if k.lo is None else k.lo), c_double(float("inf") if k.hi is None else k.hi),
                int(bool(k.lo_open) and k.lo is not None), int(bool(k.hi_open) and k.hi is not None),
                int(k.default is not None), c_double(k.default), k.group, c_double(k.sample)))
        c.append("};")
        c.append("static const char *const law_%s_conditions[] = {%s};" % (
            name, ", ".join(c_string(t) for e, t in conds)))
        # the constant a violated condition is reported at: the first one it involves
        c.append("static const int law_%s_cond_prm[] = {%s};" % (
            name, ", ".join(str(next((i for i, s_ in enumerate(syms) if e.has(s_)), 0)) for e, _ in conds)))
    c += ["", "const dsk_law dsk_laws[] = {"]
    for name, L in LAWS.items():
        has_domain = L.form == "invariants" and bool(L.domain(*sp.symbols("I1 I2", real=True), L.symbols()[1]))
        c.append("  {%s, %s, %s, %s, %d, %d, law_%s_constants, %d, law_%s_conditions, law_%s_cond_prm, "
                 "dsk_law_%s_check}," % (
                     c_string(name), c_string(L.title), c_string(L.reference),
                     "DSK_LAW_INVARIANTS" if L.form == "invariants" else "DSK_LAW_STRETCHES", int(has_domain),
                     len(L.constants), name, len(L.conditions(L.symbols()[1])), name, name, name))
    c += ["};", "", "const int dsk_law_count = %d;" % len(LAWS), ""]


def registry(entries):
    """registry.h and registry.c: the kernel table (dsk_registry) and the law table (dsk_laws). The
    banner hash covers every kernel's hash, the laws' metadata and this file."""
    hh = hashlib.sha256(EMIT_SOURCE)
    for e in entries:
        hh.update(e[3].encode())
    for L in LAWS.values():
        hh.update(L.key().encode())
    shash = hh.hexdigest()[:16]
    h = ["/* generated/registry.h: generated by derive/emit.py, do not edit.",
         " * inputs sha256 %s (every kernel, the laws of derive/laws.py, derive/emit.py), SymPy %s." % (
             shash, sp.__version__),
         " * The tables of all generated kernels and laws. */",
         "#pragma once", '#include "kernel_abi.h"', ""]
    c = ["/* generated/registry.c: generated by derive/emit.py, do not edit.",
         " * inputs sha256 %s (every kernel, the laws of derive/laws.py, derive/emit.py), SymPy %s." % (
             shash, sp.__version__),
         " * Descriptors of all generated kernels and laws. */",
         '#include "registry.h"', "#include <math.h>", ""]
    for builder, kw, problem, phash, ops, size in entries:
        h.append("int dsk_%s(const double *restrict prm, int nq, const double *restrict geo,"
                 " const double *restrict in, double *restrict out);" % problem.name)
    for name in LAWS:
        h.append("void dsk_law_%s_check(const double *restrict prm, double *restrict out);" % name)
    h += ["", "extern const dsk_kernel dsk_registry[];", "extern const int dsk_registry_count;",
          "extern const dsk_law dsk_laws[];", "extern const int dsk_law_count;", ""]
    for builder, kw, problem, phash, ops, size in entries:
        nm = problem.name
        for what, lst in (("prm", [str(s) for s, _, _ in problem.prm]),
                          ("geo", [str(s) for s, _ in problem.geo]),
                          ("in", [str(s) for s, _ in problem.inputs])):
            c.append("static const char *const %s_%s[] = {%s};" % (
                nm, what, ", ".join('"%s"' % x for x in lst) if lst else "NULL"))
    c += ["", "const dsk_kernel dsk_registry[] = {"]
    for builder, kw, problem, phash, ops, size in entries:
        nm = problem.name
        nin = len(problem.inputs)
        c.append('  {"%s", "%s", %s, %d, %d, %d, %d, %d, %s_prm, %d, %s_geo, %d, %s_in, %d, dsk_%s, %d, %d},' % (
            nm, kw.get("law", ""), KINDS[builder], int(kw.get("field", 0)),
            1 if kw.get("kinematics", "exact") == "truncated" else 0, int(kw.get("prestretch", 0)),
            int(kw.get("flat", 0)), len(problem.prm), nm, len(problem.geo), nm, nin, nm,
            1 + nin + nin * (nin + 1) // 2, nm, ops, size))
    c += ["};", "", "const int dsk_registry_count = %d;" % len(entries), ""]
    law_descriptors(c)
    return "\n".join(h), "\n".join(c)


def derive_item(item):
    """Worker: build and differentiate one variant; returns (name, ops, size, source)."""
    builder, kw, phash = item
    problem = BUILDERS[builder](**kw)
    em = derive(problem)
    size = len("\n".join(em.lines).encode())
    return problem.name, em.nops, size, render(builder, kw, problem, em, phash, size)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(os.path.dirname(HERE), "generated"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--force", action="store_true", help="re-derive every kernel, also those whose file is current")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    entries, todo = [], []
    for builder, kw in variants():
        problem = BUILDERS[builder](**kw)
        phash = problem_hash(builder, kw, problem)
        old = None if args.force else existing(os.path.join(args.out, "dsk_%s.c" % problem.name))
        if old and old[0] == phash:
            entries.append([builder, kw, problem, phash, old[1], old[2]])
        else:
            entries.append([builder, kw, problem, phash, None, None])
            todo.append((builder, kw, phash))
    if args.jobs > 1 and len(todo) > 1:
        with multiprocessing.get_context("fork").Pool(args.jobs) as pool:
            results = pool.map(derive_item, todo, chunksize=1)
    else:
        results = [derive_item(it) for it in todo]
    done = {}
    for name, ops, size, src in results:
        with open(os.path.join(args.out, "dsk_%s.c" % name), "w") as f:
            f.write(src)
        done[name] = (ops, size)
    for e in entries:
        if e[2].name in done:
            e[4], e[5] = done[e[2].name]
    hsrc, csrc = registry(entries)
    for fn, src in (("registry.h", hsrc), ("registry.c", csrc)):
        path = os.path.join(args.out, fn)
        old = None
        if os.path.exists(path):
            with open(path) as f:
                old = f.read()
        if old != src:                   # unchanged: keep the file (and its time stamp)
            with open(path, "w") as f:
                f.write(src)
    # remove stale kernels of variants no longer listed
    keep = {"dsk_%s.c" % e[2].name for e in entries} | {"registry.h", "registry.c"}
    for fn in sorted(os.listdir(args.out)):
        if fn.endswith((".c", ".h")) and fn not in keep:
            os.remove(os.path.join(args.out, fn))
    print("%d kernels in %s: %d derived, %d current" % (len(entries), args.out, len(todo), len(entries) - len(todo)))


if __name__ == "__main__":
    main()
