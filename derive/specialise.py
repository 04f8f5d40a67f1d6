"""derive/specialise.py: scene-specialised through-thickness densities (one fused C function per scene).

Usage:  python3 derive/specialise.py --out DIR [--registry NAME] [SPEC ...]

SPEC fixes what the generic path (runtime/shell/thickness.c) leaves to run time:
    law=neohooke,field=coupled,kinematics=exact,flat=0,K=2,KE=1,nxi=5
(field: none | constant | coupled; KE only for coupled; `deshell specialise CASE.ini` prints the
SPEC of a scene). For the i-th distinct SPEC this writes DIR/dss_<i>.c with two functions, and DIR/dss_registry.c
with the table the runtime searches (an empty table for no SPEC; C name NAME, default dss_registry).

A fused density evaluates, for a batch of midsurface points, w = sum_q W_q f(x_q) and its gradient,
packed upper Hessian and load derivative with respect to the point's unknowns y (FORMULATION §4-5,
§7): the n_xi Gauss points, their weights and the Legendre values P_i(eta_q), int_0^eta_q P_i are
literals; the body metric G(xi_q), the volume factor mu(xi_q) and the linear maps x_q = L_q y + x0_q
are written out per thickness point; the pointwise kernel of derive/shell.py (the same derivation
emit.py prints into generated/) is inlined once per thickness point; and the chaining
sum_q W_q L_q^T f_x, sum_q W_q L_q^T f_xx L_q keeps only the structurally non-zero products, merged
per (Hessian entry, kernel output, power of t). Nothing is stored between the thickness points:
every sum stays in registers of one midsurface point, and the point loop vectorises like a kernel's.
The second function (suffix _wg) returns w and the gradient only; the compiler drops the Hessian
work from its copy of the kernel body.

Results equal the generic path to round-off (other summation order; tests/t702).
"""
import argparse
import os
import re
import sys

import sympy as sp
import mpmath

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import emit  # noqa: E402

FIELDS = ("none", "constant", "coupled")
ABI_FIELD = {"none": 0, "constant": 1, "coupled": 4}  # enum ds_efield of runtime/shell/thickness.h


def parse_spec(s):
    kv = {}
    for part in s.replace(":", ",").split(","):
        part = part.strip()
        if not part:
            continue
        if "=" not in part:
            raise ValueError("specialisation '%s': '%s' is not key=value" % (s, part))
        k, v = part.split("=", 1)
        kv[k.strip()] = v.strip()
    known = {"law", "field", "kinematics", "flat", "K", "KE", "nxi"}
    for k in kv:
        if k not in known:
            raise ValueError("specialisation '%s': unknown key '%s' (keys: %s)" % (s, k, ", ".join(sorted(known))))
    spec = dict(law=kv.get("law", "neohooke"), field=kv.get("field", "coupled"),
                kinematics=kv.get("kinematics", "exact"), flat=int(kv.get("flat", "0")),
                K=int(kv.get("K", "2")), KE=int(kv.get("KE", "1")))
    spec["nxi"] = int(kv.get("nxi", str(spec["K"] + 3)))
    if spec["field"] not in FIELDS:
        raise ValueError("specialisation '%s': field must be one of %s" % (s, ", ".join(FIELDS)))
    if spec["kinematics"] not in ("exact", "truncated"):
        raise ValueError("specialisation '%s': kinematics must be exact or truncated" % s)
    if not (1 <= spec["K"] <= 8 and 1 <= spec["KE"] <= 8 and 1 <= spec["nxi"] <= 32 and spec["flat"] in (0, 1)):
        raise ValueError("specialisation '%s': K, KE in 1..8, nxi in 1..32, flat 0 or 1" % s)
    if spec["field"] != "coupled":
        spec["KE"] = 0
    return spec


def kernel_name(spec):
    return "shell_%s_%s_%s%s" % (spec["law"], "nofield" if spec["field"] == "none" else "field",
                                 spec["kinematics"], "_flat" if spec["flat"] else "")


def tag(spec):
    return "%s_K%d_KE%d_nxi%d_%s" % (kernel_name(spec), spec["K"], spec["KE"], spec["nxi"], spec["field"])


def lit(x):
    return repr(float(x))


def thickness_rule(n):
    """Gauss-Legendre points and weights on [-1, 1], P_i and int_0^eta P_i at them (i <= 9), rounded
    once from 40 digits."""
    mpmath.mp.dps = 40
    eta_ = sp.Symbol("eta")
    pts = []
    for r in sp.Poly(sp.legendre(n, eta_), eta_).nroots(n=40):
        pts.append(sp.Float(r, 40))
    pts.sort()
    out = []
    for e in pts:
        dP = sp.diff(sp.legendre(n, eta_), eta_).subs(eta_, e)
        w = 2 / ((1 - e * e) * dP * dP)
        P = [sp.legendre(i, eta_).subs(eta_, e) for i in range(10)]
        I = [sp.integrate(sp.legendre(i, eta_), (eta_, 0, e)) for i in range(10)]
        out.append((float(e), float(w), [float(v) for v in P], [float(sp.N(v, 40)) for v in I]))
    return out


def body_lines(em, q):
    """The kernel body for thickness point q: outputs into locals o<q>_<c>, domain flag into bad."""
    lines = []
    for ln in em.lines:
        m = re.match(r"out\[(\d+)\*nq \+ q\] = (.*);$", ln)
        if m:
            lines.append("const double o%d_%s = %s;" % (q, m.group(1), m.group(2)))
            continue
        m = re.match(r"const int bad_q = \((.*)\) \? q : nq;$", ln)
        if m:
            lines.append("s_bad |= (%s);" % m.group(1))
            continue
        if ln.startswith("first_bad = "):
            continue
        if not ln.startswith("/*") and ("out[" in ln or re.search(r"\bn?q\b", ln)):
            raise ValueError("unexpected kernel line: %s" % ln)
        lines.append(ln)
    return lines


def maps(spec, rule_q):
    """Rows r of L_q: list of (column, numeric value, power of t/2) for the kernel inputs."""
    K, KE = spec["K"], spec["KE"]
    eta, w, P, I = rule_q
    rows = [[(c, 1.0, 0)] for c in range(6)]
    rows.append([(6 + i, I[i], 1) for i in range(K)])          # zeta = sum lam_i (t/2) I_i
    rows.append([(6 + i, P[i], 0) for i in range(K)])          # lam
    rows.append([(6 + K + i, P[i], 0) for i in range(K)])      # p
    if spec["field"] != "none":
        rows.append([(6 + 2 * K + j - 1, P[j], 0) for j in range(1, KE + 1)])  # E3 - V/t
    return rows


def render(spec, em, problem, rule):
    name = kernel_name(spec)
    nin = len(problem.inputs)
    K, KE = spec["K"], spec["KE"]
    n = 6 + 2 * K + KE
    nh = n * (n + 1) // 2
    exact = spec["kinematics"] == "exact"
    flat = spec["flat"]
    field = spec["field"] != "none"
    geo_names = [str(s) for s, _ in problem.geo]
    in_names = [str(s) for s, _ in problem.inputs]
    prm_names = [str(s) for s, _, _ in problem.prm]
    t = tag(spec)
    ngeo_s = 3 if flat else 6

    def fn(full):
        L = []
        suffix = "" if full else "_wg"
        L.append("DSK_CLONES int dss_%s%s(const double *restrict prm, double s_t, double s_V, int np," % (t, suffix))
        L.append("    const double *restrict geo, const double *restrict y, double *restrict out)")
        L.append("{")
        for i, s in enumerate(prm_names):
            L.append("  const double %s = prm[%d];" % (s, i))
        L.append("  const double s_ht = 0.5 * s_t, s_ht2 = s_ht * s_ht, s_it = 1.0 / s_t;")
        L.append("  (void)s_ht2; (void)s_it; (void)s_V;")
        L.append("  int first_bad = np;")
        L.append("  DSK_IVDEP")
        L.append("  for (int ip = 0; ip < np; ip++) {")
        B = []
        B.append("const double s_a11 = geo[0*np + ip], s_a12 = geo[1*np + ip], s_a22 = geo[2*np + ip];")
        if flat:
            B.append("const double s_b11 = 0.0, s_b12 = 0.0, s_b22 = 0.0;")
        else:
            B.append("const double s_b11 = geo[3*np + ip], s_b12 = geo[4*np + ip], s_b22 = geo[5*np + ip];")
        for j in range(n):
            B.append("const double s_y%d = y[%d*np + ip];" % (j, j))
        B += ["const double s_det = s_a11 * s_a22 - s_a12 * s_a12;",
              "const double s_ai11 = s_a22 / s_det, s_ai12 = -s_a12 / s_det, s_ai22 = s_a11 / s_det;",
              "const double s_H = 0.5 * (s_ai11 * s_b11 + 2.0 * s_ai12 * s_b12 + s_ai22 * s_b22);",
              "const double s_KG = (s_b11 * s_b22 - s_b12 * s_b12) / s_det;"]
        if exact:
            B += ["const double s_m11 = s_ai11 * s_b11 + s_ai12 * s_b12, s_m12 = s_ai11 * s_b12 + s_ai12 * s_b22;",
                  "const double s_m21 = s_ai12 * s_b11 + s_ai22 * s_b12, s_m22 = s_ai12 * s_b12 + s_ai22 * s_b22;",
                  "const double s_bab11 = s_b11 * s_m11 + s_b12 * s_m21;",
                  "const double s_bab12 = s_b11 * s_m12 + s_b12 * s_m22;",
                  "const double s_bab22 = s_b12 * s_m12 + s_b22 * s_m22;"]
        B.append("int s_bad = 0;")
        B.append("double s_w = 0.0;")
        for j in range(n):
            B.append("double s_g%d = 0.0;" % j)
        # Hessian terms: (i, j) -> {(kernel output, tpow): coefficient} per thickness point
        for q, rq in enumerate(rule):
            eta, wq, P, I = rq
            rows = maps(spec, rq)
            B.append("{ /* thickness point %d: eta = %s */" % (q, lit(eta)))
            B.append("const double s_xi = s_ht * %s;" % lit(eta))
            g = ["s_a%s - 2.0 * s_xi * s_b%s%s" % (c, c, (" + s_xi * s_xi * s_bab%s" % c) if exact else "")
                 for c in ("11", "12", "22")]
            B.append("const double s_G11 = %s, s_G12 = %s, s_G22 = %s;" % tuple(g))
            B.append("const double s_Gd = s_G11 * s_G22 - s_G12 * s_G12;")
            B.append("const double s_W = s_ht * %s * (1.0 - 2.0 * s_H * s_xi + s_KG * s_xi * s_xi);" % lit(wq))
            vals = {"a11": "s_a11", "a12": "s_a12", "a22": "s_a22", "b11": "s_b11", "b12": "s_b12", "b22": "s_b22",
                    "Gi11": "s_G22 / s_Gd", "Gi12": "-s_G12 / s_Gd", "Gi22": "s_G11 / s_Gd"}
            for s in geo_names:
                B.append("const double %s = %s;" % (s, vals[s]))
            for r, s in enumerate(in_names):
                terms = []
                for (c, v, tp) in rows[r]:
                    if v == 0.0:
                        continue
                    f = "s_y%d" % c if (v == 1.0 and tp == 0) else "%s%s * s_y%d" % ("s_ht * " if tp else "", lit(v), c)
                    terms.append(f)
                if field and r == nin - 1:
                    terms.insert(0, "s_V * s_it")
                B.append("const double %s = %s;" % (s, " + ".join(terms) if terms else "0.0"))
            B += body_lines(em, q)
            B.append("s_w += s_W * o%d_0;" % q)
            # gradient: g_c += W sum_r L[r][c] f_r
            gterms = {}
            for r in range(nin):
                for (c, v, tp) in rows[r]:
                    if v != 0.0:
                        gterms.setdefault(c, []).append((v, tp, 1 + r))
            for c in sorted(gterms):
                B.append("s_g%d += s_W * (%s);" % (c, " + ".join(
                    "%s%s * o%d_%d" % ("s_ht * " if tp else "", lit(v), q, o) if not (v == 1.0 and tp == 0)
                    else "o%d_%d" % (q, o) for (v, tp, o) in gterms[c])))
            if full:
                hterms = {}
                for r in range(nin):
                    for s2 in range(nin):
                        for (i, vi, ti) in rows[r]:
                            for (j, vj, tj) in rows[s2]:
                                if i > j or vi == 0.0 or vj == 0.0:
                                    continue
                                o = 1 + nin + emit_sym(nin, r, s2)
                                key = (o, ti + tj)
                                d = hterms.setdefault((i, j), {})
                                d[key] = d.get(key, 0.0) + vi * vj
                for (i, j) in sorted(hterms):
                    parts = []
                    for (o, tp) in sorted(hterms[(i, j)]):
                        v = hterms[(i, j)][(o, tp)]
                        pre = ["", "s_ht * ", "s_ht2 * "][tp]
                        parts.append("o%d_%d" % (q, o) if (v == 1.0 and tp == 0) else "%s%s * o%d_%d" % (pre, lit(v), q, o))
                    B.append("s_h%d_%d += s_W * (%s);" % (i, j, " + ".join(parts)))
                if field:
                    vterms = {}
                    for r in range(nin):
                        for (c, v, tp) in rows[r]:
                            if v != 0.0:
                                vterms.setdefault(c, []).append((v, tp, 1 + nin + emit_sym(nin, r, nin - 1)))
                    for c in sorted(vterms):
                        B.append("s_v%d += s_W * s_it * (%s);" % (c, " + ".join(
                            "%s%s * o%d_%d" % ("s_ht * " if tp else "", lit(v), q, o) if not (v == 1.0 and tp == 0)
                            else "o%d_%d" % (q, o) for (v, tp, o) in vterms[c])))
            B.append("}")
        if full:
            # declarations of the Hessian and load-derivative sums (before the thickness blocks)
            decl = ["double s_h%d_%d = 0.0;" % (i, j) for i in range(n) for j in range(i, n)]
            decl += ["double s_v%d = 0.0;" % j for j in range(n)]
            at = B.index("double s_w = 0.0;")
            B[at:at] = decl
        B.append("out[0*np + ip] = s_w;")
        for j in range(n):
            B.append("out[%d*np + ip] = s_g%d;" % (1 + j, j))
        if full:
            c = 1 + n
            for i in range(n):
                for j in range(i, n):
                    B.append("out[%d*np + ip] = s_h%d_%d;" % (c, i, j))
                    c += 1
            for j in range(n):
                B.append("out[%d*np + ip] = s_v%d;" % (c + j, j))
        B.append("const int s_badp = s_bad ? ip : np;")
        B.append("first_bad = s_badp < first_bad ? s_badp : first_bad;")
        L += ["    " + b for b in B]
        L.append("  }")
        L.append("  return first_bad < np ? first_bad + 1 : 0;")
        L.append("}")
        return L

    head = ["/* %s: generated by derive/specialise.py, do not edit." % t,
            " * SymPy %s; kernel %s, K = %d, K_E = %d, n_xi = %d, field %s." % (
                sp.__version__, name, K, KE, spec["nxi"], spec["field"]),
            " *",
            " * The through-thickness density of one scene configuration as one function per batch of",
            " * midsurface points (runtime/kernels/kernel_abi.h, dss_fn): geo [%d][np] (a11 a12 a22%s)," % (
                ngeo_s, "" if flat else " b11 b12 b22"),
            " * y [%d][np], out [1 + %d + %d + %d][np]: w, gradient, packed upper Hessian, d gradient / dV" % (
                n, n, nh, n),
            " * (the _wg function: w and the gradient only).",
            " */",
            '#include "kernel_abi.h"',
            "#include <math.h>",
            ""]
    src = head + fn(True) + [""] + fn(False) + [""]
    return "\n".join(src), dict(tag=t, kernel=name, K=K, KE=KE, nxi=spec["nxi"], efield=ABI_FIELD[spec["field"]],
                                kinematics=0 if exact else 1, flat=flat, nunk=n, ngeo=ngeo_s)


def emit_sym(n, i, j):
    if i > j:
        i, j = j, i
    return i * n - i * (i - 1) // 2 + (j - i)


def registry(entries, symbol):
    c = ["/* dss_registry.c: generated by derive/specialise.py, do not edit.",
         " * The scene-specialised densities compiled into this build (DESHELL_SPECIALISE). */",
         '#include "kernel_abi.h"', ""]
    for e in entries:
        for sfx in ("", "_wg"):
            c.append("int dss_%s%s(const double *restrict prm, double s_t, double s_V, int np, const double *restrict geo,"
                     " const double *restrict y, double *restrict out);" % (e["tag"], sfx))
    c.append("")
    c.append("extern const dss_density %s[];" % symbol)
    c.append("extern const int %s_count;" % symbol)
    c.append("const dss_density %s[] = {" % symbol)
    for e in entries:
        c.append('  {"%s", "%s", %d, %d, %d, %d, %d, %d, %d, %d, dss_%s, dss_%s_wg},' % (
            e["tag"], e["kernel"], e["K"], e["KE"], e["nxi"], e["efield"], e["kinematics"], e["flat"], e["nunk"],
            e["ngeo"], e["tag"], e["tag"]))
    if not entries:
        c.append("  {NULL, NULL, 0, 0, 0, 0, 0, 0, 0, 0, NULL, NULL},")
    c.append("};")
    c.append("const int %s_count = %d;" % (symbol, len(entries)))
    c.append("")
    return "\n".join(c)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--registry", default="dss_registry", help="C name of the table")
    ap.add_argument("spec", nargs="*")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    specs = []
    for s in args.spec:
        for part in s.split(";"):
            if part.strip():
                specs.append(parse_spec(part))
    entries, files = [], []
    for spec in specs:
        if any(tag(spec) == e["tag"] for e in entries):
            sys.exit("specialise.py: '%s' is listed twice (as %s)" % (tag(spec), kernel_name(spec)))
        kw = dict(law=spec["law"], field=0 if spec["field"] == "none" else 1, kinematics=spec["kinematics"],
                  flat=spec["flat"], prestretch=0)
        problem = emit.BUILDERS["shell"](**kw)
        em = emit.derive(problem)
        src, ent = render(spec, em, problem, thickness_rule(spec["nxi"]))
        fn = "dss_%d.c" % len(entries)
        path = os.path.join(args.out, fn)
        old = open(path).read() if os.path.exists(path) else None
        if old != src:
            with open(path, "w") as f:
                f.write(src)
        entries.append(ent)
        files.append(fn)
    reg = registry(entries, args.registry)
    path = os.path.join(args.out, "dss_registry.c")
    if not os.path.exists(path) or open(path).read() != reg:
        with open(path, "w") as f:
            f.write(reg)
    print("specialised %d scene densit%s into %s" % (len(entries), "y" if len(entries) == 1 else "ies", args.out))


if __name__ == "__main__":
    main()
