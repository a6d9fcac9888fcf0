"""Taylor coefficients of the CR3BP forces about L4, by sympy from the potential.

The effective potential (Szebehely, *Theory of Orbits*, 1967, ch. 1)::

    Omega(x, y, z) = (x^2 + y^2) / 2 + (1 - mu) / r1 + mu / r2,
    r1 = |(x + mu, y, z)|,  r2 = |(x - 1 + mu, y, z)|,

is written out here, differentiated symbolically and evaluated at L4 = (1/2 - mu, sqrt(3)/2, 0)
in ``digits``-digit arithmetic.  Nothing is taken from the package: the principal axes are the
eigenvectors of the planar Hessian of Omega at L4, computed here, with the sign rule of the
README ("Principal-axis frame"): the *radial* axis (eigenvector of the larger eigenvalue)
points away from the larger primary, the *tangential* axis is it turned +90 degrees; the master
axis is ``e1`` and ``e2`` is ``e1`` turned +90 degrees, ``e3 = z``.  In those coordinates
(xi, eta, zeta) the equations of motion are::

    xi''   - 2 eta' + k1 xi   = N1,   eta'' + 2 xi' + k2 eta = N2,   zeta'' + zeta = N3,

with ``N = grad Omega - (linear part)`` starting at degree 2 (the seed paper's Eq. 40).
"""

import math
import types
from functools import lru_cache

import numpy as np
import sympy as sp

XI, ETA, ZETA = sp.symbols("xi eta zeta", real=True)


def _turn(v):
    """A planar vector turned by +90 degrees."""
    return [-v[1], v[0]]


@lru_cache(maxsize=None)
def principal_axes(mu, digits=30):
    """(tangential, radial, lambda_tangential, lambda_radial) of the Hessian of Omega at L4,
    as sympy Floats of ``digits`` digits (the lambdas are the Hessian's eigenvalues)."""
    m = sp.Float(mu, digits)
    x, y = sp.symbols("x y", real=True)
    omega = (x ** 2 + y ** 2) / 2 + (1 - m) / sp.sqrt((x + m) ** 2 + y ** 2) \
        + m / sp.sqrt((x - 1 + m) ** 2 + y ** 2)
    at = {x: sp.Rational(1, 2) - m, y: sp.sqrt(3) / 2}
    h = [[sp.diff(omega, u, w).subs(at).evalf(digits) for w in (x, y)] for u in (x, y)]
    trace, det = h[0][0] + h[1][1], h[0][0] * h[1][1] - h[0][1] ** 2
    lam_r = (trace + sp.sqrt(trace ** 2 - 4 * det)) / 2
    lam_t = det / lam_r
    # (H - lam_t I) maps onto the radial eigenvector: take its second column
    col = [h[0][1], h[1][1] - lam_t]
    norm = sp.sqrt(col[0] ** 2 + col[1] ** 2)
    radial = [(c / norm).evalf(digits) for c in col]
    # away from the larger primary, at (-mu, 0): dot with L4 - primary = (1/2, sqrt(3)/2) > 0
    if radial[0] / 2 + radial[1] * sp.sqrt(3) / 2 < 0:
        radial = [-c for c in radial]
    return _turn(radial), radial, lam_t.evalf(digits), lam_r.evalf(digits)


@lru_cache(maxsize=None)
def potential_coefficients(mu, master="tangential", degree=4, spatial=False, digits=30):
    """``{(i, j, k): c}``: the coefficient of xi^i eta^j zeta^k in Omega about L4, for
    2 <= i + j + k <= ``degree`` (k = 0 only unless ``spatial``), as sympy Floats.

    Each is the partial derivative of order (i, j, k) at L4 divided by i! j! k!, found by
    differentiating the written-out Omega symbolically in the principal-axis coordinates.
    """
    if master not in ("tangential", "radial"):
        raise ValueError(f"master must be 'tangential' or 'radial', got {master!r}")
    tangential, radial, _, _ = principal_axes(mu, digits)
    e1 = tangential if master == "tangential" else radial
    e2 = _turn(e1)
    m = sp.Float(mu, digits)
    x = sp.Rational(1, 2) - m + XI * e1[0] + ETA * e2[0]
    y = sp.sqrt(3) / 2 + XI * e1[1] + ETA * e2[1]
    z = ZETA if spatial else 0
    omega = (x ** 2 + y ** 2) / 2 + (1 - m) / sp.sqrt((x + m) ** 2 + y ** 2 + z ** 2) \
        + m / sp.sqrt((x - 1 + m) ** 2 + y ** 2 + z ** 2)
    zero = {XI: 0, ETA: 0, ZETA: 0}
    # derivatives built one order at a time: d[(i, j, k)] from a lower one
    derivs = {(0, 0, 0): omega}
    out = {}
    for total in range(1, degree + 1):
        for i in range(total + 1):
            for j in range(total - i + 1):
                k = total - i - j
                if k and not spatial:
                    continue
                if i:
                    expr = sp.diff(derivs[(i - 1, j, k)], XI)
                elif j:
                    expr = sp.diff(derivs[(i, j - 1, k)], ETA)
                else:
                    expr = sp.diff(derivs[(i, j, k - 1)], ZETA)
                derivs[(i, j, k)] = expr
                if total >= 2:
                    scale = math.factorial(i) * math.factorial(j) * math.factorial(k)
                    out[(i, j, k)] = (expr.subs(zero) / scale).evalf(digits)
    return out


def force_coefficients(mu, master="tangential", degree=3, spatial=False, digits=30):
    """Stiffnesses and nonlinear force coefficients to total ``degree``.

    Returns
    -------
    dict
        ``"k1"``, ``"k2"``: minus the Hessian eigenvalues along e1 and e2 (from the quadratic
        terms of Omega); ``"n1"``, ``"n2"`` (and ``"n3"`` with ``spatial``): ``{(i, j, k): c}``,
        the coefficient of xi^i eta^j zeta^k in N1, N2 (N3), 2 <= i + j + k <= ``degree``.
        ``N1 = dOmega/dxi``, so its (i, j, k) coefficient is (i + 1) times Omega's
        (i + 1, j, k) one (likewise eta, zeta).  All sympy Floats of ``digits`` digits.
    """
    omega = potential_coefficients(mu, master, degree + 1, spatial, digits)
    out = {"k1": -2 * omega[(2, 0, 0)], "k2": -2 * omega[(0, 2, 0)]}
    names = ("n1", "n2", "n3") if spatial else ("n1", "n2")
    for axis, name in enumerate(names):
        table = {}
        for (i, j, k), c in omega.items():
            power = (i, j, k)[axis]
            if power and sum((i, j, k)) >= 3:
                low = list((i, j, k))
                low[axis] -= 1
                table[tuple(low)] = power * c
        out[name] = table
    return out


def planar_arrays(mu, master="tangential", degree=3, digits=30):
    """:func:`force_coefficients` of the plane (zeta = 0) rounded to double, as arrays:
    ``k1``, ``k2``, ``degree`` and ``n1``, ``n2`` of shape (degree + 1, degree + 1) with
    ``n1[i, j]`` the coefficient of xi^i eta^j in N1 (zero below degree 2)."""
    f = force_coefficients(mu, master, degree, False, digits)
    n1, n2 = np.zeros((degree + 1, degree + 1)), np.zeros((degree + 1, degree + 1))
    for table, arr in ((f["n1"], n1), (f["n2"], n2)):
        for (i, j, _), c in table.items():
            arr[i, j] = float(c)
    return types.SimpleNamespace(degree=degree, k1=float(f["k1"]), k2=float(f["k2"]),
                                 n1=n1, n2=n2)
