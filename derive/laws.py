"""derive/laws.py: strain-energy functions Psi(I1, I2) of the incompressible material laws (FORMULATION §1).

Adding a law is one function here plus one line in LAWS (and, if it should be emitted for the
shell models, its name in derive/variants.py). A law function takes the invariants I1, I2 of the
(elastic) right Cauchy-Green tensor and a dict of SymPy parameter symbols, and returns Psi.
LAWS maps the law's name to (function, [(parameter, unit, help)], shear modulus expression
used for normalisation) -- the parameter list fixes the order of prm[] in the generated kernels.
"""
import sympy as sp


def neohooke(I1, I2, p):
    return p["mu"] / 2 * (I1 - 3)


def mooneyrivlin(I1, I2, p):
    return p["mu1"] / 2 * (I1 - 3) + p["mu2"] / 2 * (I2 - 3)


# Arruda-Boyce, five-term expansion of the inverse Langevin function
AB_C = (sp.Rational(1, 2), sp.Rational(1, 20), sp.Rational(11, 1050),
        sp.Rational(19, 7000), sp.Rational(519, 673750))


def arrudaboyce(I1, I2, p):
    N = p["N"]
    return p["mu"] * sum(c * N ** (1 - i) * (I1 ** i - 3 ** i)
                         for i, c in enumerate(AB_C, start=1))


def gent(I1, I2, p):
    return -p["mu"] * p["Jm"] / 2 * sp.log(1 - (I1 - 3) / p["Jm"])


# name -> (Psi, parameters [(name, unit, help)], domain conditions (each must be > 0))
LAWS = {
    "neohooke": (neohooke, [("mu", "Pa", "shear modulus")], lambda I1, I2, p: []),
    "mooneyrivlin": (mooneyrivlin, [("mu1", "Pa", "first Mooney-Rivlin modulus"),
                                    ("mu2", "Pa", "second Mooney-Rivlin modulus")],
                     lambda I1, I2, p: []),
    "arrudaboyce": (arrudaboyce, [("mu", "Pa", "shear modulus"),
                                  ("N", "-", "number of chain segments")],
                    lambda I1, I2, p: []),
    "gent": (gent, [("mu", "Pa", "shear modulus"), ("Jm", "-", "locking parameter")],
             lambda I1, I2, p: [1 - (I1 - 3) / p["Jm"]]),
}


def law_symbols(name):
    """The parameter symbols of law `name`, in prm[] order: (list of symbols, dict name->symbol)."""
    params = LAWS[name][1]
    syms = [sp.Symbol(n, positive=True) for n, _, _ in params]
    return syms, {n: s for (n, _, _), s in zip(params, syms)}
