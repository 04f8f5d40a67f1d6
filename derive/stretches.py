"""derive/stretches.py: w(l1) + w(l2) of the in-plane principal stretches, smooth through l1 = l2.

The shell's in-plane stretches are the square roots of the eigenvalues c1, c2 of the mixed tensor
Q^{ac} g_cb (derive/shell.py), known through its trace T = c1 + c2 and determinant D = c1 c2. With
g(c) = w(sqrt(c)), m = T/2 and u = 1 - D/m^2 = ((c1 - c2)/(c1 + c2))^2 (0 <= u < 1),

    S(T, D) = g(c1) + g(c2),   c1 = m (1 + sqrt(u)),   c2 = D/c1 = m (1 - u)/(1 + sqrt(u)).

S is an analytic function of (T, D) (a symmetric function of the roots), but this closed form is
not usable near equal stretches: sqrt(u) has unbounded derivatives at u = 0, the first and second
derivatives of S become divided differences of g' and g'' that cancel like eps/sqrt(u) and
eps/u^(3/2), and at u = 0 they are 0/0. Expanding g about m in c - m = +-m sqrt(u), the odd
powers cancel:

    S = 2 sum_k g^(2k)(m) m^(2k) u^k / (2k)!,

a power series in u itself, exact and smooth at u = 0. The emitted density takes the series for
u < U0 and the closed form above it: with U0 = 1e-2 the closed form's derivatives lose at most
eps/U0^(3/2) = 1e3 eps (second derivatives) and NTERMS = 12 terms of the series truncate below
2e-17 relative for Ogden exponents |alpha| <= 20 (for g = c^(alpha/2) the coefficients are binomial
coefficients C(alpha/2, 2k); for integer alpha/2 the series is finite and exact). The branch is a
select (no jump in the point loop). derive/emit.py differentiates both branches and the condition
is the same in every derivative, so value, gradient and Hessian each come from one formula at any
state; tests/t201 checks the tangents at l1 = l2 and 1e-4 and 1e-8 apart.
"""
import sympy as sp

U0 = sp.Rational(1, 100)
NTERMS = 12
_CACHE = {}


def _m_groups(e, m):
    """Split e = sum_j A_j f_j(m) into [(f_j, A_j)] with A_j free of m (order of first appearance)."""
    groups = []
    for t in sp.Add.make_args(sp.expand(e)):
        a, f = t.as_independent(m, as_Add=False)
        for gf in groups:
            if gf[0] == f:
                gf[1] += a
                break
        else:
            groups.append([f, a])
    return groups


def inplane_sum(L, p, m, u):
    """S = w(l1) + w(l2) of stretch law L for the in-plane pair (l1^2, l2^2) with mean m = T/2 and
    u = 1 - D/m^2 (node symbols of the caller). Returns (S, consts): S a select between the series
    and the closed form, consts [(Symbol, Expr in the law's constants)] the series coefficients,
    computed once per kernel call: S_series = sum_j f_j(m) sum_k A_jk u^k (Horner in u)."""
    key = (L.name, str(m), str(u))
    if key not in _CACHE:
        c = sp.Symbol("c_", positive=True)
        g = L.w(sp.sqrt(c), p)
        coef = []                    # e_k(m) = 2 g^(2k)(m) m^(2k) / (2k)!
        d = g
        for k in range(NTERMS):
            coef.append(2 * d.subs(c, m) * m ** (2 * k) / sp.factorial(2 * k))
            d = sp.diff(d, c, 2)
        fs = []                      # the functions f_j(m) in order, with A_jk per k
        for k, e in enumerate(coef):
            for f, a in _m_groups(e, m):
                for row in fs:
                    if row[0] == f:
                        break
                else:
                    row = [f, [sp.Integer(0)] * NTERMS]
                    fs.append(row)
                row[1][k] += a
        consts, series = [], sp.Integer(0)
        for j, (f, A) in enumerate(fs):
            syms = []
            for k in range(NTERMS):
                a = sp.factor(A[k])
                if a == 0 or a.is_Number:
                    syms.append(a)
                else:
                    s = sp.Symbol("ipc%d_%d" % (j, k), real=True)
                    consts.append((s, a))
                    syms.append(s)
            h = syms[-1]
            for k in range(NTERMS - 2, -1, -1):
                h = syms[k] + u * h
            series += f * h
        su = sp.sqrt(u)
        c1 = m * (1 + su)
        c2 = m * (1 - u) / (1 + su)
        closed = g.subs(c, c1) + g.subs(c, c2)
        _CACHE[key] = (sp.Piecewise((series, u < U0), (closed, True)), consts)
    return _CACHE[key]
