"""derive/visco.py: incremental potentials of the viscous branches of finite viscoelasticity (docs/time.md).

Model (Hossain, Vu & Steinmann 2012, Comput. Mater. Sci. 59:65-74, for VHB 4910; the same branch form
in the electro-viscoelastic dielectric-elastomer studies since, e.g. Mehnert, Hossain & Steinmann 2016,
Proc. R. Soc. A 472:20160170): per viscous branch b a multiplicative split F = F_e F_v, the free energy

    Psi = Psi_eq(C) + sum_b Psi_b(C C_v,b^-1),

each Psi_b a neo-Hooke or Mooney-Rivlin form of the invariants of C_e = F_e^T F_e (the same invariants
as those of C C_v^-1) with its own moduli, and the evolution law

    dC_v/dt = (1/eta) [ C_v S C - 1/3 tr(S C) C_v ],   S = 2 dPsi_b/dC at fixed C_v,   eta = tau mu_b,

which for the neo-Hooke branch is the form dC_v/dt = (1/tau)[C - 1/3 tr(C C_v^-1) C_v] of that paper
(tau the relaxation time, mu_b the branch's initial shear modulus). It keeps det C_v = 1 exactly
(tr(C_v^-1 dC_v/dt) = 0). In c = C_v^-1 it is the gradient flow of Psi_b on the unimodular symmetric
positive matrices with the affine-invariant metric,

    phi(dc/dt) = eta/4 tr(c^-1 dc/dt c^-1 dc/dt),    dphi/d(dc/dt) = -dPsi_b/dc + q c^-1,

(q the multiplier of det c = 1), which is what the generator uses: the internal variable is c in
coordinates y that satisfy det c = 1 identically (the last diagonal entry is eliminated), and one time
step from the committed y_n is the stationary point in y of the incremental potential

    Pi(x, y) = ws Psi_b(x, y) + cv/2 (y - y_n)^T M(y_s) (y - y_n) + h_n . y,

M(y_s) = the Hessian of phi in dy/dt at the frozen point y_s. With ws = 1: implicit Euler cv = 1/dt,
y_s = y_n, h_n = 0; the trapezoidal rule (second order) cv = 2/dt, h_n = dPsi_b/dy of the committed
state and y_s the explicit half step y_n - dt/2 M(y_n)^-1 h_n (itself the stationary point of Pi with
ws = 0, cv = 2/dt, y_s = y_n). Because the metric is frozen within a step, the algorithmic tangent (the
Schur complement Pi_xx - Pi_xy Pi_yy^-1 Pi_yx that the implicit-function theorem gives for dy/dx) is
symmetric, and the stress is Pi_x = dPsi_b/dx at fixed y. The runtime (runtime/shell/visco.c) solves
Pi_y = 0 by Newton at every point and condenses y; it never differentiates.

Variants (one kernel per branch law and geometry, kind DSK_KIND_VISCO):
  shell   in = (E11,E12,E22, K11,K12,K22, zeta, lam, y1,y2,y3): the same first 8 inputs as the 3D-stretch
          shell density at one thickness point (derive/shell.py) and the convected contravariant in-plane
          components y = (c^11, c^12, c^22) of c (pushed forward by the pre-stretch, so c = Q = F_p G^-1 F_p^T
          is the branch's natural state at the stress-free material), c^33 = det Q / det y (no transverse
          shear: c keeps the shell's block form); geo = the shell kernel's geo, then
          (ws, cv, yn1..3, ys1..3, hn1..3).
  solid   in = (F11..F33 row-major, y1..y5 = c11, c12, c13, c22, c23), c33 from det c = 1;
          geo = (ws, cv, yn1..5, ys1..5, hn1..5).
Values are per unit reference volume (shell: Psi_b and the metric per unit stress-free volume, hence /dfp).
"""
import sympy as sp

from laws import LAWS
from shell import Problem, _sym, _mat, _inv, _gnodes, _common_geo, _strain_inputs

BRANCH_LAWS = ["neohooke", "mooneyrivlin"]


def _branch_law(law):
    L = LAWS[law]
    lsyms, lp = L.symbols()
    tau = sp.Symbol("tau", positive=True)
    prm = [(s, c.unit, c.help) for s, c in zip(lsyms, L.constants)]
    prm.append((tau, "s", "relaxation time of the branch"))
    return L.psi_invariants, lp, L.domain, prm, tau * L.mu0(lp)


def _history_geo(n):
    ws, cv = sp.Symbol("ws", real=True), sp.Symbol("cv", real=True)
    yn = _sym(["yn%d" % (i + 1) for i in range(n)])
    ys = _sym(["ys%d" % (i + 1) for i in range(n)])
    hn = _sym(["hn%d" % (i + 1) for i in range(n)])
    geo = [(ws, "weight of the branch energy (1; 0 for the predictor)"),
           (cv, "coefficient of the dissipation: 1/dt (Euler), 2/dt (trapezoidal) [1/s]")]
    geo += [(s, "committed internal variable y_n,%d" % (i + 1)) for i, s in enumerate(yn)]
    geo += [(s, "frozen point of the metric y_s,%d" % (i + 1)) for i, s in enumerate(ys)]
    geo += [(s, "committed branch force dPsi_b/dy_%d (trapezoidal rule) [Pa]" % (i + 1)) for i, s in enumerate(hn)]
    return geo, ws, cv, yn, ys, hn


def _metric(eta, cfun, ys):
    """Hessian M(y_s) of phi(ydot) = eta/4 tr(c^-1 cdot c^-1 cdot), cdot = dc/dy ydot, at y = y_s."""
    n = len(ys)
    yd = [sp.Symbol("yd%d" % i, real=True) for i in range(n)]
    c = cfun(ys)
    cdot = sp.zeros(*c.shape)
    for i in range(n):
        cdot += c.diff(ys[i]) * yd[i]
    if c[0, 2] == 0 and c[1, 2] == 0:
        # the shell's block form: the in-plane 2x2 block and c33
        ci = sp.zeros(3, 3)
        ci[:2, :2] = _inv(c[:2, :2])[0]
        ci[2, 2] = 1 / c[2, 2]
    else:
        ci = c.adjugate()  # det c = 1 identically in these coordinates
    P = ci * cdot
    phi = eta / 4 * (P * P).trace()
    return sp.Matrix(n, n, lambda i, j: sp.diff(phi, yd[i], yd[j]))


def _incremental(psi_b, eta, cfun, y, geo_h, scale):
    """Pi = [ws Psi_b + cv/2 (y - yn)^T M(ys) (y - yn)] / scale + hn . y, with M as nodes (frozen data)."""
    _, ws, cv, yn, ys, hn = geo_h
    n = len(y)
    M = _metric(eta, cfun, ys)
    msym = {}
    nodes = []
    for i in range(n):
        for j in range(i, n):
            s = sp.Symbol("M%d%d" % (i + 1, j + 1), real=True)
            nodes.append((s, sp.cancel(M[i, j])))
            msym[(i, j)] = msym[(j, i)] = s
    d = [y[i] - yn[i] for i in range(n)]
    quad = sum(msym[(i, j)] * d[i] * d[j] for i in range(n) for j in range(n))
    Pi = (ws * psi_b + cv / 2 * quad) / scale + sum(hn[i] * y[i] for i in range(n))
    return nodes, Pi


def visco_shell_problem(law, kinematics, flat, prestretch):
    """Branch `law` at one thickness point of the 3D-stretch shell (see the module comment)."""
    psi, lp, ldomain, prm, eta = _branch_law(law)
    geo, a, b, Gi, Q, dfp, _ = _common_geo(flat, prestretch, kl=False)
    E, K, inputs = _strain_inputs()
    zeta, lam = _sym(["zeta", "lam"])
    inputs += [(zeta, "normal coordinate zeta(xi) of the deformed point [m]"), (lam, "thickness stretch lambda(xi) [-]")]
    y = _sym(["y1", "y2", "y3"])
    inputs += [(y[0], "branch internal variable c^11 (convected, contravariant) [-]"), (y[1], "c^12 [-]"),
               (y[2], "c^22 [-]")]
    geo_h = _history_geo(3)
    geo = geo + geo_h[0]
    abar = _mat(a) + 2 * _mat(E)
    bbar = _mat(b) + _mat(K)
    g = abar - 2 * zeta * bbar
    if kinematics == "exact":
        ainv, _ = _inv(abar)
        g = g + zeta ** 2 * bbar * ainv * bbar
    gs, nodes = _gnodes(g)
    detQ = Q[0] * Q[2] - Q[1] ** 2

    def cfun(v):
        return sp.Matrix([[v[0], v[1], 0], [v[1], v[2], 0], [0, 0, detQ / (v[0] * v[2] - v[1] ** 2)]])

    ndety, nc33, nI1, nI2, ndetg = _sym(["dety", "c33", "I1", "I2", "detg"])
    A = _mat(gs) * _mat(y)
    nodes += [(ndety, y[0] * y[2] - y[1] ** 2), (nc33, detQ / ndety), (ndetg, gs[0] * gs[2] - gs[1] ** 2)]
    l3 = lam ** 2 * nc33
    I1 = A.trace() + l3
    nodes += [(nI1, I1), (nI2, (nI1 ** 2 - (A * A).trace() - l3 ** 2) / 2)]
    mnodes, Pi = _incremental(psi(nI1, nI2, lp), eta, cfun, y, geo_h, dfp)
    nodes = mnodes + nodes
    domain = [ndetg, lam, y[0], ndety] + ldomain(nI1, nI2, lp)
    doc = ("viscous branch %s at one thickness point of the shell: Pi = [ws Psi_b(I1e, I2e) + cv/2 (y - yn)^T M(ys) (y - yn)]/dfp"
           " + hn.y\n  I1e = g:c + lam^2 c33, I2e = (I1e^2 - tr((g c)^2) - lam^4 c33^2)/2, c = (y1 y2; y2 y3), "
           "c33 = det Q / det c,\n  M(ys) = d2/dydot2 [eta/4 tr(c^-1 cdot c^-1 cdot)] at ys, eta = tau mu_b; "
           "g = abar - 2 zeta bbar" % law + (" + zeta^2 bbar abar^-1 bbar" if kinematics == "exact" else "")
           + (" (b = 0)" if flat else "") + ("; Q = F_p G^-1 F_p^T" if prestretch else "; Q = G^-1"))
    name = "visco_%s_shell_%s%s%s" % (law, kinematics, "_flat" if flat else "", "_prestretch" if prestretch else "")
    return Problem(name, inputs, geo, prm, nodes, Pi, domain, doc)


def visco_solid_problem(law):
    """Branch `law` at one point of the 3D solid (see the module comment)."""
    psi, lp, ldomain, prm, eta = _branch_law(law)
    Fs = [sp.Symbol("F%d%d" % (i + 1, j + 1), real=True) for i in range(3) for j in range(3)]
    F = sp.Matrix(3, 3, Fs)
    inputs = [(Fs[3 * i + j], "deformation gradient F_%d%d [-]" % (i + 1, j + 1)) for i in range(3) for j in range(3)]
    y = _sym(["y1", "y2", "y3", "y4", "y5"])
    names = ["c11", "c12", "c13", "c22", "c23"]
    inputs += [(y[i], "branch internal variable %s of c = C_v^-1 [-]" % names[i]) for i in range(5)]
    geo_h = _history_geo(5)

    def c33_of(v):
        return (1 + v[0] * v[4] ** 2 + v[3] * v[2] ** 2 - 2 * v[1] * v[2] * v[4]) / (v[0] * v[3] - v[1] ** 2)

    def cfun(v):
        return sp.Matrix([[v[0], v[1], v[2]], [v[1], v[3], v[4]], [v[2], v[4], c33_of(v)]])

    Cn = [sp.Symbol("C%d%d" % ij, real=True) for ij in ((1, 1), (1, 2), (1, 3), (2, 2), (2, 3), (3, 3))]
    Cx = F.T * F
    nodes = [(Cn[0], Cx[0, 0]), (Cn[1], Cx[0, 1]), (Cn[2], Cx[0, 2]), (Cn[3], Cx[1, 1]), (Cn[4], Cx[1, 2]),
             (Cn[5], Cx[2, 2])]
    Cm = sp.Matrix([[Cn[0], Cn[1], Cn[2]], [Cn[1], Cn[3], Cn[4]], [Cn[2], Cn[4], Cn[5]]])
    nm33, nc33, nI1, nI2 = _sym(["m33", "c33", "I1", "I2"])
    nodes += [(nm33, y[0] * y[3] - y[1] ** 2),
              (nc33, (1 + y[0] * y[4] ** 2 + y[3] * y[2] ** 2 - 2 * y[1] * y[2] * y[4]) / nm33)]
    cm = sp.Matrix([[y[0], y[1], y[2]], [y[1], y[3], y[4]], [y[2], y[4], nc33]])
    A = Cm * cm
    nodes += [(nI1, A.trace()), (nI2, (nI1 ** 2 - (A * A).trace()) / 2)]
    mnodes, Pi = _incremental(psi(nI1, nI2, lp), eta, cfun, y, geo_h, 1)
    nodes = mnodes + nodes
    domain = [y[0], nm33, nc33] + ldomain(nI1, nI2, lp)
    doc = ("viscous branch %s at one point of the 3D solid: Pi = ws Psi_b(I1e, I2e) + cv/2 (y - yn)^T M(ys) (y - yn) + hn.y\n"
           "  I1e = tr(C c), I2e = (I1e^2 - tr((C c)^2))/2, C = F^T F, c = C_v^-1 = (y1 y2 y3; y2 y4 y5; y3 y5 c33),"
           " det c = 1,\n  M(ys) = d2/dydot2 [eta/4 tr(c^-1 cdot c^-1 cdot)] at ys, eta = tau mu_b" % law)
    return Problem("visco_%s_solid" % law, inputs, geo_h[0], prm, nodes, Pi, domain, doc)


def visco_problem(law, which, kinematics="exact", flat=0, prestretch=0):
    if which == "solid":
        return visco_solid_problem(law)
    return visco_shell_problem(law, kinematics, flat, prestretch)


def visco_variants():
    """(builder, kwargs) of the branch kernels, appended to derive/variants.py's list."""
    out = []
    for law in BRANCH_LAWS:
        for kin in ("exact", "truncated"):
            for flat in (0, 1):
                out.append(("visco", dict(law=law, which="shell", kinematics=kin, flat=flat, prestretch=0)))
        out.append(("visco", dict(law=law, which="shell", kinematics="exact", flat=1, prestretch=1)))
        out.append(("visco", dict(law=law, which="solid")))
    return out
