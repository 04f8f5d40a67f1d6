"""derive/solid.py: pointwise density of the 3D incompressible dielectric (FORMULATION §1) for the solid element.

    Omega(F, E, p) = Psi(I1, I2) - (eps/2) J C^-1 : (E (x) E) - p (J - 1),   C = F^T F, J = det F

written without inverses: J C^-1 : (E (x) E) = |cof(F) E|^2 / J with cof(F) = J F^-T (the cofactor
matrix, quadratic in F), so the only division is by J. Two variants per law:

  coupled     inputs (F_iJ, G_J = Grad phi, p): the material field is E = -Grad phi (only E (x) E
              enters, so the sign drops out of the density; the runtime keeps E = -Grad phi for output)
  prescribed  inputs (F_iJ, p), the material field E_J is per-point data (geo): the uncoupled field
              (Grad of the potential solved once in the undeformed body) and the constant field (V/t) n

F is stored row-major, F_iJ = dx_i/dX_J at in[3i + J]. The value is per unit reference volume; the
runtime multiplies by the quadrature weight and the reference Jacobian. Domain: J > 0 (and the
law's own, e.g. Gent lock-up).
"""
import sympy as sp

from laws import LAWS
from shell import Problem


def solid_problem(law, field):
    L = LAWS[law]
    lsyms, lp = L.symbols()
    Fs = [sp.Symbol("F%d%d" % (i + 1, j + 1), real=True) for i in range(3) for j in range(3)]
    F = sp.Matrix(3, 3, Fs)
    inputs = [(Fs[3 * i + j], "deformation gradient F_%d%d [-]" % (i + 1, j + 1)) for i in range(3) for j in range(3)]
    geo = []
    if field:
        G = [sp.Symbol("G%d" % (j + 1), real=True) for j in range(3)]
        inputs += [(G[j], "potential gradient Grad phi_%d [V/m] (E = -Grad phi)" % (j + 1)) for j in range(3)]
        Evec = G
    else:
        Evec = [sp.Symbol("E%d" % (j + 1), real=True) for j in range(3)]
        geo = [(Evec[j], "prescribed material field E_%d [V/m]" % (j + 1)) for j in range(3)]
    p = sp.Symbol("p", real=True)
    inputs.append((p, "pressure p [Pa]"))
    Cn = [sp.Symbol("C%d%d" % ij, real=True) for ij in ((1, 1), (1, 2), (1, 3), (2, 2), (2, 3), (3, 3))]
    Cx = F.T * F
    nodes = [(Cn[0], Cx[0, 0]), (Cn[1], Cx[0, 1]), (Cn[2], Cx[0, 2]), (Cn[3], Cx[1, 1]), (Cn[4], Cx[1, 2]),
             (Cn[5], Cx[2, 2])]
    Cm = sp.Matrix([[Cn[0], Cn[1], Cn[2]], [Cn[1], Cn[3], Cn[4]], [Cn[2], Cn[4], Cn[5]]])
    nI1, nI2, nJ = sp.symbols("I1 I2 J", real=True)
    I1 = Cm.trace()
    I2 = (I1 ** 2 - (Cm * Cm).trace()) / 2
    nodes += [(nI1, I1), (nI2, sp.expand(I2)), (nJ, F.det())]
    prm = [(sym, c.unit, c.help) for sym, c in zip(lsyms, L.constants)]
    W = L.psi_invariants(nI1, nI2, lp) - p * (nJ - 1)
    eps = sp.Symbol("eps", positive=True)
    prm.append((eps, "F/m", "permittivity"))
    cof = F.adjugate().T          # cof(F) = J F^-T
    vn = sp.symbols("v1 v2 v3", real=True)
    v = cof * sp.Matrix(Evec)
    nodes += [(vn[i], sp.expand(v[i])) for i in range(3)]
    W = W - eps / 2 * (vn[0] ** 2 + vn[1] ** 2 + vn[2] ** 2) / nJ
    domain = [nJ] + L.domain(nI1, nI2, lp)
    doc = ("Omega = Psi(I1,I2) - eps/2 |cof(F) E|^2 / J - p (J - 1)  (FORMULATION §1; |cof F E|^2/J = J C^-1:E(x)E)\n"
           "  C = F^T F, I1 = tr C, I2 = (I1^2 - tr C^2)/2, J = det F, "
           + ("E = -Grad phi (input G)" if field else "E prescribed (geo)"))
    name = "solid_%s_%s" % (law, "coupled" if field else "prescribed")
    return Problem(name, inputs, geo, prm, nodes, W, domain, doc)
