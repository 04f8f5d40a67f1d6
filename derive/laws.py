"""derive/laws.py: the incompressible material laws (FORMULATION §1) with their constants' metadata, one function each.

A law is one function decorated with @law(...). It has one of two forms:

  invariants   psi(I1, I2, p) -> Psi, the strain energy in the invariants of the (elastic) right
               Cauchy-Green tensor C;
  stretches    w(l, p) -> w, the Valanis-Landel form Psi = w(l1) + w(l2) + w(l3) in the principal
               stretches (the shell evaluates the in-plane pair without an eigen-decomposition,
               derive/stretches.py).

p maps the constants' names to SymPy symbols. The decorator records, per constant (class C), its
unit, one line of help, its bounds (lo/hi, each open or closed, or none), an optional default and
a representative value used by the tests; and per law a title, a literature reference, the
domain (expressions that must be > 0 at an admissible state, e.g. Gent's lock-up) and the
admissibility conditions on the constants (expressions that must be > 0, each with its text; the
initial shear modulus mu0 > 0 is always one of them, mu0 derived here from Psi). derive/emit.py
writes all of it into the kernel registry (generated/registry.c), where runtime/kernels/laws.c
reads, validates and documents the constants (`deshell help run`) without a line of C per law.

Adding a law: write its function below with the decorator; `python3 derive/emit.py` then emits its
kernels (law_, shell_, kl_, solid_ if it has the invariant form) and the registry entry, and leaves
every other generated file untouched (docs/laws.md).
"""
import sympy as sp

LAWS = {}          # name -> Law, in definition order (fixes the registry order)


class C:
    """A constant of a law: name, unit, help, representative value, bounds (None: unbounded; the
    bound is excluded if *_open), default (None: the key is required), group (constants of one
    optional group are given together or not at all; then each takes its default)."""

    def __init__(self, name, unit, help, sample, lo=None, hi=None, lo_open=True, hi_open=True,
                 default=None, group=0):
        self.name, self.unit, self.help, self.sample = name, unit, help, sample
        self.lo, self.hi, self.lo_open, self.hi_open = lo, hi, lo_open, hi_open
        self.default, self.group = default, group

    def key(self):
        """Everything about the constant that reaches generated code (for the banner hashes)."""
        return (self.name, self.unit, self.help, repr(self.sample), repr(self.lo), repr(self.hi),
                self.lo_open, self.hi_open, repr(self.default), self.group)


class Law:
    def __init__(self, name, form, fn, title, reference, constants, domain, admissible):
        self.name, self.form, self.fn, self.title, self.reference = name, form, fn, title, reference
        self.constants = constants
        self.domain_fn = domain
        self.admissible_fn = admissible

    def symbols(self):
        """The constants' symbols in prm[] order: (list, dict name -> symbol). A constant bounded
        below by 0 or more is a positive symbol, any other a real one (its sign is the user's: an
        Ogden mu_p, a Mooney-Rivlin mu2 may be negative)."""
        syms = [sp.Symbol(c.name, **({"positive": True} if c.lo is not None and c.lo >= 0 else {"real": True}))
                for c in self.constants]
        return syms, {c.name: s for c, s in zip(self.constants, syms)}

    def psi_invariants(self, I1, I2, p):
        assert self.form == "invariants"
        return self.fn(I1, I2, p)

    def w(self, l, p):
        assert self.form == "stretches"
        return self.fn(l, p)

    def psi_stretches(self, l1, l2, l3, p):
        """Psi in the principal stretches, for either form."""
        if self.form == "stretches":
            return self.fn(l1, p) + self.fn(l2, p) + self.fn(l3, p)
        c = (l1 ** 2, l2 ** 2, l3 ** 2)
        return self.fn(c[0] + c[1] + c[2], c[0] * c[1] + c[1] * c[2] + c[2] * c[0], p)

    def domain(self, I1, I2, p):
        """Domain conditions (each > 0) of an invariant law at (I1, I2)."""
        return self.domain_fn(I1, I2, p) if self.domain_fn else []

    def mu0(self, p):
        """Initial shear modulus: 2 (Psi_1 + Psi_2) at I1 = I2 = 3, or (w''(1) + w'(1))/2."""
        if self.form == "invariants":
            I1, I2 = sp.symbols("I1 I2", real=True)
            psi = self.fn(I1, I2, p)
            return sp.expand((2 * (sp.diff(psi, I1) + sp.diff(psi, I2))).subs({I1: 3, I2: 3}))
        l = sp.Symbol("l", positive=True)
        w = self.fn(l, p)
        return sp.expand(((sp.diff(w, l, 2) + sp.diff(w, l)) / 2).subs(l, 1))

    def conditions(self, p):
        """[(expr, text)]: admissibility of the constants, each expr > 0; the first is mu0 > 0."""
        mu0 = self.mu0(p)
        out = [(mu0, "mu0 = %s > 0 (initial shear modulus)" % sp.sstr(mu0).replace("**", "^"))]
        if self.admissible_fn:
            out += self.admissible_fn(p)
        return out

    def key(self):
        """The law's mathematics and metadata as text (for the banner hashes of its files)."""
        syms, p = self.symbols()
        if self.form == "invariants":
            I1, I2 = sp.symbols("I1 I2", real=True)
            body = [sp.srepr(self.fn(I1, I2, p))] + [sp.srepr(e) for e in self.domain(I1, I2, p)]
        else:
            l = sp.Symbol("l", positive=True)
            body = [sp.srepr(self.fn(l, p))]
        body += [sp.srepr(e) + t for e, t in (self.admissible_fn(p) if self.admissible_fn else [])]
        return repr((self.name, self.form, self.title, self.reference, [c.key() for c in self.constants], body))


def law(name, form, title, reference, constants, domain=None, admissible=None):
    """Decorator: register the function as law `name` (see the module comment)."""
    assert form in ("invariants", "stretches")

    def reg(fn):
        assert name not in LAWS, name
        LAWS[name] = Law(name, form, fn, title, reference, constants, domain, admissible)
        return fn
    return reg


# ---------------------------------------------------------------------------------------------
# the laws
# ---------------------------------------------------------------------------------------------
@law("neohooke", "invariants", "neo-Hooke: Psi = mu/2 (I1 - 3)",
     "L. R. G. Treloar, The Physics of Rubber Elasticity, 3rd ed., Oxford 1975",
     [C("mu", "Pa", "shear modulus", 1e5, lo=0)])
def neohooke(I1, I2, p):
    return p["mu"] / 2 * (I1 - 3)


@law("mooneyrivlin", "invariants", "Mooney-Rivlin: Psi = mu1/2 (I1 - 3) + mu2/2 (I2 - 3)",
     "M. Mooney, J. Appl. Phys. 11 (1940) 582; R. S. Rivlin, Phil. Trans. R. Soc. A 241 (1948) 379",
     [C("mu1", "Pa", "modulus of the I1 term", 4e4),
      C("mu2", "Pa", "modulus of the I2 term (a negative fit is accepted while mu1 + mu2 > 0)", 6e4)])
def mooneyrivlin(I1, I2, p):
    return p["mu1"] / 2 * (I1 - 3) + p["mu2"] / 2 * (I2 - 3)


# Arruda-Boyce, five-term expansion of the inverse Langevin function
AB_C = (sp.Rational(1, 2), sp.Rational(1, 20), sp.Rational(11, 1050),
        sp.Rational(19, 7000), sp.Rational(519, 673750))


@law("arrudaboyce", "invariants",
     "Arruda-Boyce (eight-chain, five-term series): Psi = mu sum_i c_i N^(1-i) (I1^i - 3^i)",
     "E. M. Arruda, M. C. Boyce, J. Mech. Phys. Solids 41 (1993) 389",
     [C("mu", "Pa", "shear modulus of the chain network", 1e5, lo=0),
      C("N", "-", "segments per chain (locking stretch sqrt(N) above the unstretched chain's 1)", 8.0, lo=1)])
def arrudaboyce(I1, I2, p):
    N = p["N"]
    return p["mu"] * sum(c * N ** (1 - i) * (I1 ** i - 3 ** i)
                         for i, c in enumerate(AB_C, start=1))


@law("gent", "invariants", "Gent: Psi = -mu Jm/2 ln(1 - (I1 - 3)/Jm)",
     "A. N. Gent, Rubber Chem. Technol. 69 (1996) 59",
     [C("mu", "Pa", "shear modulus", 1e5, lo=0),
      C("Jm", "-", "locking parameter: the deformation locks at I1 - 3 = Jm", 50.0, lo=0)],
     domain=lambda I1, I2, p: [1 - (I1 - 3) / p["Jm"]])
def gent(I1, I2, p):
    return -p["mu"] * p["Jm"] / 2 * sp.log(1 - (I1 - 3) / p["Jm"])


def _ogden_term(k, mu, alpha, optional):
    g = k if optional else 0
    return [C("mu%d" % k, "Pa", "modulus of term %d" % k, mu, default=0.0 if optional else None, group=g),
            C("alpha%d" % k, "-", "exponent of term %d (nonzero)" % k, alpha, lo=-20, hi=20,
              lo_open=False, hi_open=False, default=1.0 if optional else None, group=g)]


@law("ogden", "stretches",
     "Ogden (three terms): Psi = sum_p mu_p/alpha_p (l1^alpha_p + l2^alpha_p + l3^alpha_p - 3)",
     "R. W. Ogden, Proc. R. Soc. Lond. A 326 (1972) 565",
     _ogden_term(1, 1.5e5, 1.3, False) + _ogden_term(2, 300.0, 5.0, True) + _ogden_term(3, -2400.0, -2.0, True),
     admissible=lambda p: [(p["alpha%d" % k] ** 2, "alpha%d != 0" % k) for k in (1, 2, 3)])
def ogden(l, p):
    return sum(p["mu%d" % k] / p["alpha%d" % k] * (l ** p["alpha%d" % k] - 1) for k in (1, 2, 3))
