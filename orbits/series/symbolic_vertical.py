"""Closed-form third-order vertical relations, reduced equation and series with sympy.

An independent route to the vertical relations of :mod:`orbits.series.relations` at degree 3,
written by hand from the potential rather than from the engine's expansion.

Forces.  With ``l`` the synodic position vector of L4 (from the barycentre) and ``d`` the
displacement from L4, the Legendre terms ``T2 = (3 X^2 - rho^2) / 2``,
``T3 = (5 X^3 - 3 X rho^2) / 2``, ``T4 = (35 X^4 - 30 X^2 rho^2 + 3 rho^4) / 8`` (``X = -d0 . d``),
summed over the primaries with
``sum m_i d0_i = l``, give the only terms that reach degree 3 of the vertical problem::

    Omega ⊃ -zeta^2 / 2 + (3/2) zeta^2 (l . d) + (3/8) zeta^4
    N1 ⊃ alpha zeta^2,  N2 ⊃ beta zeta^2,       alpha = (3/2) l . e1,  beta = (3/2) l . e2,
    N3 ⊃ gamma1 xi zeta + gamma2 eta zeta + gamma3 zeta^3,
         gamma1 = 3 l . e1 = 2 alpha,  gamma2 = 2 beta,  gamma3 = 3/2.

(the other degree-2 and -3 terms of N1, N2, N3 carry xi or eta at least twice, or once with no
zeta, and enter the relations at degree >= 4 only.)

Relations at degree 2 (``P_i = a_i s^2 + b_i s v + c_i v^2``, ``(s, v) = (zeta, zeta')``) solve the
invariance conditions of :mod:`orbits.series.relations` (vertical mode) with ``g = -s``; then
``g3 = s (gamma1 P1 + gamma2 P2) + gamma3 s^3``.  Writing ``g3 = sum c_ij s^i v^j``, the
Lindstedt-Poincare series with ``z = eps cos tau + eps^3 z3(tau)`` gives::

    w = 1 + w2 eps^2,  w2 = -(3 c30 + c12) / 8,
    z3 = -[(c30 - c12) cos 3 tau + (c03 - c21) sin 3 tau] / 32,

and the centre condition ``c21 + 3 c03 = 0`` (no sine-secular term); in the closed form
``c21 + 3 c03`` is proportional to ``alpha gamma2 - beta gamma1``, which vanishes because N1,
N2, N3 derive from one potential (:func:`third_order_relations` returns it as
``"sine_secular"``).

Comparison with Qian, Yang, Zhai & Zhang, Astrophys. Space Sci. 362 (2017),
doi:10.1007/s10509-017-3115-y, the paper that applies the substitution method to the vertical
orbits about the triangular points at third order: only its abstract could be recovered (zeta
as the dominant motion; xi and eta as slave motions, polynomial expansions in the zeta position
and velocity; reduction to a one-degree-of-freedom problem in zeta; the relations also used as
constraints of a differential correction), not its coefficients, so no number is compared and
none of its values is used here.  Structurally the package does the same and adds: by the
z -> -z symmetry the odd-degree parts of the relations (linear and cubic terms of a
third-order ansatz such as the seed paper's Eq. 41) vanish exactly, so the third-order
relations are the quadratic ones above; the cubic reduced equation has the terms s^3 and s v^2
only (the s^2 v and v^3 coefficients vanish at this degree, not at degree 5 and above, where
the package keeps them); and the package goes to any order (25 and more tested) instead of 3.
"""

from functools import lru_cache

import sympy as sp

from ..model import cr3bp
from ..plumbing.checks import check_integer

S, V, EPS, TAU = sp.symbols("s v epsilon tau")
K1, K2, ALPHA, BETA, GAMMA1, GAMMA2, GAMMA3 = sp.symbols(
    "k1 k2 alpha beta gamma1 gamma2 gamma3")


def _d(p):
    """Linear flow derivative D P = P_s v - s P_v (vertical frequency 1)."""
    return sp.expand(sp.diff(p, S) * V - S * sp.diff(p, V))


@lru_cache(maxsize=1)
def third_order_relations():
    """Symbolic degree-2 relations, cubic reduced equation and third-order series.

    Returns
    -------
    dict
        ``"P"``: [xi, eta, xi', eta'] as polynomials in s, v; ``"g"``: g to degree 3;
        ``"frequency"``: w to eps^2; ``"z"``: z(tau) to eps^3; ``"sine_secular"``: the
        sin(tau) coefficient left at order eps^3, ``c21 + 3 c03``, proportional to
        ``alpha gamma2 - beta gamma1``: zero because the forces derive from one potential
        (``gamma1 = 2 alpha``, ``gamma2 = 2 beta``).  All in the symbols k1, k2, alpha, beta,
        gamma1, gamma2, gamma3 (kept independent, so the cancellation is visible).
    """
    unknowns = sp.symbols("a1:5 b1:5 c1:5")
    a, b, c = unknowns[:4], unknowns[4:8], unknowns[8:]
    p = [a[i] * S ** 2 + b[i] * S * V + c[i] * V ** 2 for i in range(4)]
    eqs = [_d(p[0]) - p[2], _d(p[1]) - p[3],
           _d(p[2]) - (2 * p[3] - K1 * p[0] + ALPHA * S ** 2),
           _d(p[3]) - (-2 * p[2] - K2 * p[1] + BETA * S ** 2)]
    coeffs = [sp.Poly(e, S, V).coeff_monomial(m) for e in eqs
              for m in (S ** 2, S * V, V ** 2)]
    matrix, rhs = sp.linear_eq_to_matrix(coeffs, unknowns)
    sol = dict(zip(unknowns, (sp.factor(x) for x in matrix.LUsolve(rhs))))
    p = [x.subs(sol) for x in p]
    g = sp.expand(-S + S * (GAMMA1 * p[0] + GAMMA2 * p[1]) + GAMMA3 * S ** 3)
    poly = sp.Poly(g, S, V)
    c30, c21, c12, c03 = (poly.coeff_monomial(m) for m in (S ** 3, S ** 2 * V, S * V ** 2, V ** 3))
    w2 = -(3 * c30 + c12) / 8
    z3 = -((c30 - c12) * sp.cos(3 * TAU) + (c03 - c21) * sp.sin(3 * TAU)) / 32
    return {"P": p, "g": g, "frequency": 1 + w2 * EPS ** 2,
            "z": EPS * sp.cos(TAU) + EPS ** 3 * z3,
            "sine_secular": sp.factor(c21 + 3 * c03)}


def force_coefficients(mass_ratio, digits=30):
    """Values of k1, k2, alpha, beta, gamma1..3 from derivatives of Omega at L4 (sympy).

    Derived here by differentiating ``Omega(x, y, z)`` symbolically and evaluating at L4 in
    ``digits``-digit arithmetic, independently of :mod:`orbits.model.spatial`'s Legendre recursion:
    ``alpha = (1/2) e1 . grad(Omega_zz)``, ``gamma1 = e1 . grad(Omega_zz)``,
    ``gamma3 = Omega_zzzz / 6``, ``k1 = -e1 . H e1`` with e1, e2 the principal axes.
    """
    mu = sp.Float(cr3bp.check_mass_ratio(mass_ratio, l4=True), digits)
    x, y, z = sp.symbols("x y z", real=True)
    omega = ((x ** 2 + y ** 2) / 2 + (1 - mu) / sp.sqrt((x + mu) ** 2 + y ** 2 + z ** 2)
             + mu / sp.sqrt((x - 1 + mu) ** 2 + y ** 2 + z ** 2))
    at = {x: sp.Rational(1, 2) - mu, y: sp.sqrt(3) / 2, z: 0}
    rot, _, _ = cr3bp.principal_frame(float(mass_ratio))
    e1, e2 = ([sp.Float(float(v), digits) for v in rot[:, i]] for i in range(2))
    grad_zz = [sp.diff(omega, z, 2, w).subs(at).evalf(digits) for w in (x, y)]
    hess = [[sp.diff(omega, u, w).subs(at).evalf(digits) for w in (x, y)] for u in (x, y)]

    def dot(u, w):
        return u[0] * w[0] + u[1] * w[1]

    def quad(u):
        return dot(u, [dot(hess[0], u), dot(hess[1], u)])

    return {K1: -quad(e1), K2: -quad(e2), ALPHA: dot(e1, grad_zz) / 2,
            BETA: dot(e2, grad_zz) / 2, GAMMA1: dot(e1, grad_zz), GAMMA2: dot(e2, grad_zz),
            GAMMA3: sp.diff(omega, z, 4).subs(at).evalf(digits) / 6}


def third_order_numeric(mass_ratio, digits=30):
    """The closed forms at a mass ratio.

    Returns
    -------
    dict
        ``"P"``: list of 4 dicts ``{(i, j): float}`` (coefficient of s^i v^j); ``"g"``: dict;
        ``"frequency2"``: w2 (coefficient of eps^2 in w); ``"z3"``: (cos 3 tau, sin 3 tau)
        coefficients of eps^3 in z.
    """
    check_integer("digits", digits, 16)
    values = force_coefficients(mass_ratio, digits)
    sym = third_order_relations()

    def table(expr):
        return {m: float(cf) for m, cf in sp.Poly(expr.subs(values), S, V).terms()}

    z3 = sp.expand(sym["z"].subs(values)).coeff(EPS, 3)
    return {"P": [table(p) for p in sym["P"]], "g": table(sym["g"]),
            "frequency2": float(sym["frequency"].subs(values).coeff(EPS, 2)),
            "z3": (float(z3.coeff(sp.cos(3 * TAU))), float(z3.coeff(sp.sin(3 * TAU))))}
