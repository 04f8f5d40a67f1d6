"""derive/emit.py: differentiate the pointwise densities of derive/shell.py and emit C kernels.

Usage:  python3 derive/emit.py [--out generated] [--jobs 2] [--only NAME]

For every variant in derive/variants.py this writes generated/dsk_<name>.c with one function
following runtime/kernel_abi.h, and generated/registry.h + generated/registry.c with the
descriptor table. Derivatives are chained forward through the problem's nodes (forward-mode
differentiation with symbolic placeholders): for a node q(s) of earlier quantities s,

    grad q = sum_s q_s grad s,      hess q = sum_{s,t} q_st grad s grad t^T + sum_s q_s hess s,

with exact zeros propagated, and each stage is reduced by common-subexpression elimination.
The emitted point loop has no early exit (a point outside the model's domain is found by a
min-reduction), carries DSK_IVDEP (the out rows of one point do not alias) and the function
DSK_CLONES (runtime/kernel_abi.h: an AVX2 clone without FMA next to the baseline one, chosen at
load time; both round identically), so the loop over a batch of points vectorises.
Output is deterministic: every iteration order is explicit (lists, never sets or dicts keyed by
hash), CSE temporaries are numbered in one sequence, and nothing depends on PYTHONHASHSEED.
"""
import argparse
import hashlib
import multiprocessing
import os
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
 * derive/ sha256 {hash}, SymPy {sympy}; variant {variant}
 *
 * {doc}
 *
 * inputs  (differentiated, [nin][nq]):
{inputs}
 * geo     (per point, [ngeo][nq]):
{geo}
 * prm     (constants):
{prm}
 * out [{nout}][nq]: value, gradient [{nin}], packed upper Hessian [{nh}] (runtime/kernel_abi.h)
 */
#include "kernel_abi.h"
#include <math.h>

DSK_CLONES int dsk_{name}(const double *restrict prm, int nq, const double *restrict geo,
{pad}const double *restrict in, double *restrict out)
{{
{unpack_prm}  (void)geo;
{first_bad}  DSK_IVDEP
  for (int q = 0; q < nq; q++) {{
{unpack}{body}
  }}
  return {ret};
}}
"""


def source_hash():
    h = hashlib.sha256()
    for fn in sorted(os.listdir(HERE)):
        if fn.endswith(".py"):
            h.update(fn.encode())
            with open(os.path.join(HERE, fn), "rb") as f:
                h.update(f.read())
    return h.hexdigest()[:16]


def build(item):
    builder, kw = item
    problem = BUILDERS[builder](**kw)
    em = derive(problem)
    return builder, kw, problem, em


def render(builder, kw, problem, em, shash):
    nin = len(problem.inputs)
    name = problem.name
    if not problem.prm:
        unpack_prm = "  (void)prm;\n"
    else:
        unpack_prm = ""
    unpack_prm += "".join("  const double %s = prm[%d]; /* %s [%s] */\n" % (s, i, h, u)
                         for i, (s, u, h) in enumerate(problem.prm))
    unpack = "".join("    const double %s = geo[%d*nq + q]; /* %s */\n" % (s, i, h)
                     for i, (s, h) in enumerate(problem.geo))
    unpack += "".join("    const double %s = in[%d*nq + q]; /* %s */\n" % (s, i, h)
                      for i, (s, h) in enumerate(problem.inputs))
    body = "\n".join("    " + ln for ln in em.lines)
    variant = ", ".join("%s=%s" % (k, kw[k]) for k in sorted(kw)) or "-"
    src = FILE_TEMPLATE.format(
        name=name, hash=shash, sympy=sp.__version__, variant=variant,
        doc=problem.doc.replace("\n", "\n * "),
        inputs="\n".join(" *   %2d %-6s %s" % (i, s, h) for i, (s, h) in enumerate(problem.inputs)),
        geo="\n".join(" *   %2d %-6s %s" % (i, s, h) for i, (s, h) in enumerate(problem.geo)) or " *   (none)",
        prm="\n".join(" *   %2d %-6s %s [%s]" % (i, s, h, u) for i, (s, u, h) in enumerate(problem.prm)) or " *   (none)",
        nout=1 + nin + nin * (nin + 1) // 2, nin=nin, nh=nin * (nin + 1) // 2,
        pad=" " * len("DSK_CLONES int dsk_%s(" % name), unpack_prm=unpack_prm, unpack=unpack, body=body,
        first_bad="  int first_bad = nq;\n" if problem.domain else "",
        ret="first_bad < nq ? first_bad + 1 : 0" if problem.domain else "0")
    return src


def registry(entries, shash):
    h = ["/* generated/registry.h: generated by derive/emit.py, do not edit.",
         " * derive/ sha256 %s, SymPy %s. The table of all generated kernels. */" % (shash, sp.__version__),
         "#pragma once", '#include "kernel_abi.h"', ""]
    c = ["/* generated/registry.c: generated by derive/emit.py, do not edit.",
         " * derive/ sha256 %s, SymPy %s. Descriptors of all generated kernels. */" % (shash, sp.__version__),
         '#include "registry.h"', ""]
    for builder, kw, problem, em, size in entries:
        h.append("int dsk_%s(const double *restrict prm, int nq, const double *restrict geo,"
                 " const double *restrict in, double *restrict out);" % problem.name)
    h += ["", "extern const dsk_kernel dsk_registry[];", "extern const int dsk_registry_count;", ""]
    for builder, kw, problem, em, size in entries:
        nm = problem.name
        for what, lst in (("prm", [str(s) for s, _, _ in problem.prm]),
                          ("geo", [str(s) for s, _ in problem.geo]),
                          ("in", [str(s) for s, _ in problem.inputs])):
            c.append("static const char *const %s_%s[] = {%s};" % (
                nm, what, ", ".join('"%s"' % x for x in lst) if lst else "NULL"))
    c += ["", "const dsk_kernel dsk_registry[] = {"]
    for builder, kw, problem, em, size in entries:
        nm = problem.name
        nin = len(problem.inputs)
        c.append('  {"%s", "%s", %s, %d, %d, %d, %d, %d, %s_prm, %d, %s_geo, %d, %s_in, %d, dsk_%s, %d, %d},' % (
            nm, kw.get("law", ""), KINDS[builder], int(kw.get("field", 0)),
            1 if kw.get("kinematics", "exact") == "truncated" else 0, int(kw.get("prestretch", 0)),
            int(kw.get("flat", 0)), len(problem.prm), nm, len(problem.geo), nm, nin, nm,
            1 + nin + nin * (nin + 1) // 2, nm, em.nops, size))
    c += ["};", "", "const int dsk_registry_count = %d;" % len(entries), ""]
    return "\n".join(h), "\n".join(c)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(os.path.dirname(HERE), "generated"))
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    items = variants()
    shash = source_hash()
    if args.jobs > 1:
        with multiprocessing.get_context("fork").Pool(args.jobs) as pool:
            results = pool.map(build, items, chunksize=1)
    else:
        results = [build(it) for it in items]
    entries = []
    for builder, kw, problem, em in results:
        src = render(builder, kw, problem, em, shash)
        body = "\n".join(em.lines)
        with open(os.path.join(args.out, "dsk_%s.c" % problem.name), "w") as f:
            f.write(src)
        entries.append((builder, kw, problem, em, len(body.encode())))
    hsrc, csrc = registry(entries, shash)
    with open(os.path.join(args.out, "registry.h"), "w") as f:
        f.write(hsrc)
    with open(os.path.join(args.out, "registry.c"), "w") as f:
        f.write(csrc)
    # remove stale kernels of variants no longer listed
    keep = {"dsk_%s.c" % e[2].name for e in entries} | {"registry.h", "registry.c"}
    for fn in sorted(os.listdir(args.out)):
        if fn.endswith((".c", ".h")) and fn not in keep:
            os.remove(os.path.join(args.out, fn))
    print("emitted %d kernels into %s" % (len(entries), args.out))


if __name__ == "__main__":
    main()
