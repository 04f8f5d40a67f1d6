"""derive/hhj.py: pointwise geometric terms of the HHJ shell element (FORMULATION §6).

Vector-valued maps F(x) (membrane strain, element curvature) are emitted as *pairings*
m(x, c) = sum_k c_k F_k(x) with the weights c as extra inputs: the (c, x) block of the Hessian
is then the Jacobian dF/dx, the (x, x) block the c-weighted second derivative, and the c-gradient
F itself -- everything the element needs to chain, from one scalar kernel of the common ABI.

  geom_membrane   F = (E11, E12, E22),  E_ab = (x_a . x_b - a_ab)/2
  geom_curvature  F = (k11, k12, k22),  k_ab = x_ab . N - b_ab,  N = x_1 x x_2 / |x_1 x x_2|
  geom_volume     v = x . (x_1 x x_2) / 3: density of the enclosed volume over the parameter domain
                  (the potential of a follower pressure, -p V; its Hessian is the load stiffness)
  geom_edge_weighted / geom_edge_plain  (edge quadrature point of element T)
      f = snn [ s_T (theta_T - pi/2 + o alpha) - (theta0 - pi/2) ]      (weighted)
      f = snn [ theta_T - theta0 + o alpha ]                             (plain)
      tau = x_a t^a / |.|, mu_T = tau x N, nbar_p = normalised projection of nbar onto tau-perp,
      theta_T = acos(mu_T . nbar_p), s_T = mu_T . (x_a m^a)
  with t^a the parametric components of T's edge direction (counter-clockwise in T), m^a those of
  the reference unit outward co-normal, theta0 the reference angle, o = +-1 the orientation of
  the edge's alpha relative to T.

Weighted measure and the hybrid rotation: the co-normal stretch s_T multiplies alpha too. Only then
is the discrete solution independent of the frozen averaged normal nbar: with nbar off the bisector
by phi, T's share is Theta/2 + phi and its neighbour's Theta/2 - phi, and the edge terms of both
sides depend on phi + o alpha only, which the free alpha absorbs. (With alpha unweighted the sum of
the two sides keeps (s_1 - s_2) phi, a step-size dependent error that grows with the rotation in
the step; FORMULATION §6 writes alpha outside the weight.) Stationarity in alpha then makes
s_T sigma_mm -- the moment per unit reference edge length conjugate to the deformed kink --
continuous across the edge and equal to the applied moment on loaded edges.
"""
import sympy as sp

from shell import Problem


def _vec(prefix):
    return sp.Matrix(sp.symbols("%s_0 %s_1 %s_2" % (prefix, prefix, prefix), real=True))


def _cross(a, b):
    return sp.Matrix([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def _vecnodes(name, v):
    s = sp.Matrix(sp.symbols("%s0 %s1 %s2" % (name, name, name), real=True))
    return s, [(s[i], v[i]) for i in range(3)]


def membrane_problem():
    x1, x2 = _vec("x1"), _vec("x2")
    c = sp.symbols("c11 c12 c22", real=True)
    a = sp.symbols("a11 a12 a22", real=True)
    inputs = [(x1[i], "deformed tangent x_,1 component %d [m/m]" % i) for i in range(3)]
    inputs += [(x2[i], "deformed tangent x_,2 component %d [m/m]" % i) for i in range(3)]
    inputs += [(c[k], "weight of E component %d" % k) for k in range(3)]
    geo = [(a[k], "reference metric component %d [-]" % k) for k in range(3)]
    E = [(_dot(x1, x1) - a[0]) / 2, (_dot(x1, x2) - a[1]) / 2, (_dot(x2, x2) - a[2]) / 2]
    F = sum(c[k] * E[k] for k in range(3))
    return Problem("geom_membrane", inputs, geo, [], [], F, [],
                   "m = c11 E11 + c12 E12 + c22 E22,  E_ab = (x_a.x_b - a_ab)/2")


def volume_problem():
    x, x1, x2 = _vec("x"), _vec("x1"), _vec("x2")
    inputs = [(x[i], "deformed position component %d [m]" % i) for i in range(3)]
    inputs += [(x1[i], "deformed tangent x_,1 component %d [m]" % i) for i in range(3)]
    inputs += [(x2[i], "deformed tangent x_,2 component %d [m]" % i) for i in range(3)]
    F = _dot(x, _cross(x1, x2)) / 3
    return Problem("geom_volume", inputs, [], [], [], F, [],
                   "v = x . (x_,1 x x_,2) / 3  (enclosed volume per unit parameter area)")


def curvature_problem():
    x1, x2 = _vec("x1"), _vec("x2")
    x11, x12, x22 = _vec("x11"), _vec("x12"), _vec("x22")
    c = sp.symbols("c11 c12 c22", real=True)
    b = sp.symbols("b11 b12 b22", real=True)
    inputs = []
    for v, nm in ((x1, "x_,1"), (x2, "x_,2"), (x11, "x_,11"), (x12, "x_,12"), (x22, "x_,22")):
        inputs += [(v[i], "deformed %s component %d" % (nm, i)) for i in range(3)]
    inputs += [(c[k], "weight of kappa component %d" % k) for k in range(3)]
    geo = [(b[k], "reference curvature X_,ab.n component %d [1/m]" % k) for k in range(3)]
    nodes = []
    cr, ns = _vecnodes("cr", _cross(x1, x2))
    nodes += ns
    il = sp.Symbol("il", positive=True)
    nodes.append((il, 1 / sp.sqrt(_dot(cr, cr))))
    N, ns = _vecnodes("N", cr * il)
    nodes += ns
    kap = [_dot(x11, N) - b[0], _dot(x12, N) - b[1], _dot(x22, N) - b[2]]
    F = sum(c[k] * kap[k] for k in range(3))
    return Problem("geom_curvature", inputs, geo, [], nodes, F, [_dot(cr, cr)],
                   "m = sum_k c_k kappa_k,  kappa_ab = x_,ab . N - b_ab,  N = x_,1 x x_,2 / |.|")


def edge_problem(measure):
    x1, x2 = _vec("x1"), _vec("x2")
    snn, alpha = sp.symbols("snn alpha", real=True)
    nb = _vec("nb")
    t1, t2, m1, m2, th0, o = sp.symbols("et1 et2 m1 m2 theta0 o", real=True)
    inputs = [(x1[i], "deformed tangent x_,1 component %d" % i) for i in range(3)]
    inputs += [(x2[i], "deformed tangent x_,2 component %d" % i) for i in range(3)]
    inputs += [(snn, "normal-normal moment sigma_mm at the point [N]"),
               (alpha, "hybrid rotation alpha at the point (global edge orientation) [-]")]
    geo = [(nb[i], "averaged edge normal nbar component %d (frozen in the step)" % i) for i in range(3)]
    geo += [(t1, "edge direction t^1 (ccw in T)"), (t2, "edge direction t^2"),
            (m1, "reference unit co-normal m^1"), (m2, "reference unit co-normal m^2"),
            (th0, "reference angle theta0 [rad]"), (o, "orientation of alpha relative to T (+-1)")]
    # Scalar nodes only (the forward chain then carries a 6x6 Hessian per scalar, not per vector
    # component): with tv = x_a t^a, cr = x_1 x x_2 and the identity (tv x cr) . v =
    # (tv.x_2)(x_1.v) - (tv.x_1)(x_2.v),
    #   mu_T . v = itl il (tv x cr) . v,  |pv|^2 = nb.nb - nt^2 (tau is a unit vector),
    #   mu_T . pv = mu_T . nb (mu_T is normal to tau), so cos theta_T = itl il ipl (tv x cr) . nb.
    nodes = []
    c11, c12, c22 = sp.symbols("c11 c12 c22", real=True)
    nodes += [(c11, _dot(x1, x1)), (c12, _dot(x1, x2)), (c22, _dot(x2, x2))]
    tx1, tx2 = sp.symbols("tx1 tx2", real=True)
    nodes += [(tx1, t1 * c11 + t2 * c12), (tx2, t1 * c12 + t2 * c22)]   # tv . x_1, tv . x_2
    n1, n2 = sp.symbols("n1 n2", real=True)
    nodes += [(n1, _dot(x1, nb)), (n2, _dot(x2, nb))]
    # (one operation per node where possible: the Hessian chain of a node costs per pair of the
    # nodes it depends on)
    tvtv = sp.Symbol("tvtv", positive=True)
    nodes.append((tvtv, t1 * tx1 + t2 * tx2))                           # |tv|^2
    itl = sp.Symbol("itl", positive=True)
    nodes.append((itl, 1 / sp.sqrt(tvtv)))                              # 1/|tv|
    crcr = sp.Symbol("crcr", positive=True)
    nodes.append((crcr, c11 * c22 - c12 ** 2))                          # |x_1 x x_2|^2
    il = sp.Symbol("il", positive=True)
    nodes.append((il, 1 / sp.sqrt(crcr)))
    ntv = sp.Symbol("ntv", real=True)
    nodes.append((ntv, t1 * n1 + t2 * n2))                              # nb . tv
    nt = sp.Symbol("nt", real=True)
    nodes.append((nt, itl * ntv))                                       # nb . tau
    pp = sp.Symbol("pp", positive=True)
    nodes.append((pp, _dot(nb, nb) - nt ** 2))                          # |pv|^2
    ipl = sp.Symbol("ipl", positive=True)
    nodes.append((ipl, 1 / sp.sqrt(pp)))
    trip = sp.Symbol("trip", real=True)
    nodes.append((trip, tx2 * n1 - tx1 * n2))                           # (tv x cr) . nb
    ail = sp.Symbol("ail", positive=True)
    nodes.append((ail, itl * il))
    aip = sp.Symbol("aip", positive=True)
    nodes.append((aip, ail * ipl))
    cth = sp.Symbol("cth", real=True)
    nodes.append((cth, aip * trip))
    theta = sp.Symbol("theta", real=True)
    nodes.append((theta, sp.acos(cth)))
    # |cos theta| -> 1 means the step rotated the edge too far (FORMULATION §6): cut the step
    domain = [crcr, pp, sp.Rational(1) - sp.Rational(1, 10 ** 8) - cth ** 2]
    if measure == "weighted":
        sT = sp.Symbol("sT", real=True)
        xm1, xm2 = sp.symbols("xm1 xm2", real=True)
        nodes += [(xm1, m1 * c11 + m2 * c12), (xm2, m1 * c12 + m2 * c22)]  # x_1 . x_a m^a, x_2 . x_a m^a
        trm = sp.Symbol("trm", real=True)
        nodes.append((trm, tx2 * xm1 - tx1 * xm2))                         # (tv x cr) . x_a m^a
        nodes.append((sT, ail * trm))                                      # mu_T . (x_a m^a)
        F = snn * (sT * (theta - sp.pi / 2 + o * alpha) - (th0 - sp.pi / 2))
        doc = "f = snn [ s_T (theta_T - pi/2 + o alpha) - (theta0 - pi/2) ],  s_T = mu_T . (x_a m^a)"
    else:
        F = snn * (theta - th0 + o * alpha)
        doc = "f = snn [ theta_T - theta0 + o alpha ]"
    doc += ("\n  tau = x_a t^a/|.|, N = x_1 x x_2/|.|, mu_T = tau x N, theta_T = acos(mu_T . P(nbar)),"
            "\n  P(nbar) = (nbar - (nbar.tau) tau)/|.|")
    return Problem("geom_edge_" + measure, inputs, geo, [], nodes, F, domain, doc)
