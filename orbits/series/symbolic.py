"""Closed-form third-order relations and reduced equation with sympy.

The same invariance conditions as :mod:`orbits.series.relations`, solved symbolically to degree 3 in
terms of the stiffnesses ``k1, k2``, the mode frequency ``w`` (a root of
``(w^2 - k1)(w^2 - k2) = 4 w^2``) and the force coefficients of the paper's Eq. (40):
``N1 = sum alpha_ij xi^i eta^j``, ``N2 = sum beta_ij xi^i eta^j`` (i + j = 2, 3).  This is an
independent route to the numbers of the numeric engine; it is slow (seconds), so it is used for
checks and for printing formulas, not in the pipeline.
"""

from functools import lru_cache

import sympy as sp

from ..model.cr3bp import check_family, mode_frequencies, slave_ratio
from ..plumbing.errors import InputError

U, V = sp.symbols("u v")
K1, K2, W, A = sp.symbols("k1 k2 omega a")
ALPHA = {(i, d - i): sp.Symbol(f"alpha_{i}{d - i}") for d in (2, 3) for i in range(d + 1)}
BETA = {(i, d - i): sp.Symbol(f"beta_{i}{d - i}") for d in (2, 3) for i in range(d + 1)}


def _graded_part(expr, degree, t=sp.Symbol("t")):
    """Homogeneous part of total degree ``degree`` in (u, v)."""
    scaled = sp.expand(expr.subs({U: t * U, V: t * V}, simultaneous=True))
    return sp.expand(scaled.coeff(t, degree))


def _form(prefix, degree):
    coeffs = [sp.Symbol(f"{prefix}{degree}_{j}") for j in range(degree + 1)]
    return coeffs, sum(c * U ** (degree - j) * V ** j for j, c in enumerate(coeffs))


@lru_cache(maxsize=1)
def third_order_relations():
    """Symbolic F1, F2 and g to degree 3.

    ``F1 = a v + sum_{n=2,3} sum_j p{n}_j u^(n-j) v^j`` and ``F2 = -omega^2 a u + sum q{n}_j ...``
    with ``a = (omega^2 - k1) / (2 omega^2)`` (the linear ratio eta = a xi').

    Returns
    -------
    dict
        ``"F1"``, ``"F2"``, ``"g"``: polynomials in ``u = xi``, ``v = xi'`` with the symbols
        p{n}_j, q{n}_j as coefficients; ``"coefficients"``: ``{symbol: expr}`` giving each p, q in
        closed form, degree 2 in k1, k2, omega, a, alpha_ij, beta_ij, degree 3 in those and
        the degree-2 p, q (nesting keeps the formulas short enough to read).
    """
    f1, f2 = A * V, -W ** 2 * A * U
    closed = {}
    for degree in (2, 3):
        p, form_p = _form("p", degree)
        q, form_q = _form("q", degree)
        # N1, N2 start at degree 2, so at degree n they see F1 only below degree n
        n1 = sum(c * U ** i * f1 ** j for (i, j), c in ALPHA.items())
        n2 = sum(c * U ** i * f1 ** j for (i, j), c in BETA.items())
        trial1, trial2 = f1 + form_p, f2 + form_q
        g = sum(_graded_part(2 * trial2 - K1 * U + n1, d) for d in range(1, degree + 1))
        r1 = sp.diff(trial1, U) * V + sp.diff(trial1, V) * g - trial2
        r2 = sp.diff(trial2, U) * V + sp.diff(trial2, V) * g - (-2 * V - K2 * trial1 + n2)
        equations = []
        for r in (r1, r2):
            part = sp.Poly(_graded_part(r, degree), U, V)
            equations += [part.coeff_monomial(U ** (degree - j) * V ** j) for j in range(degree + 1)]
        matrix, rhs = sp.linear_eq_to_matrix(equations, p + q)
        closed.update(zip(p + q, matrix.LUsolve(rhs)))
        f1, f2 = trial1, trial2
    n1 = sum(c * U ** i * f1 ** j for (i, j), c in ALPHA.items())
    g = sum(_graded_part(2 * f2 - K1 * U + n1, d) for d in (1, 2, 3))
    return {"F1": f1, "F2": f2, "g": g, "coefficients": closed}


def substitute(expansion, family):
    """Numeric values for the symbols of :func:`third_order_relations` from a ForceExpansion."""
    check_family(family)
    if expansion.degree < 3:
        raise InputError(f"expansion.degree must be >= 3 for the third-order relations, "
                         f"got {expansion.degree}")
    w_long, w_short = mode_frequencies(expansion.k1, expansion.k2)
    w = w_long if family == "long" else w_short
    values = {K1: expansion.k1, K2: expansion.k2, W: w, A: slave_ratio(w, expansion.k1)}
    for (i, j), sym in ALPHA.items():
        values[sym] = expansion.n1[i, j]
    for (i, j), sym in BETA.items():
        values[sym] = expansion.n2[i, j]
    return values


def coefficient_table(expr):
    """``{(i, j): coefficient}`` of a polynomial in u, v."""
    return {m: c for m, c in sp.Poly(expr, U, V).terms()}


def third_order_numeric(expansion, family, digits=30):
    """F1, F2, g coefficients at degree <= 3 evaluated from the closed forms.

    The closed forms are evaluated in ``digits``-digit arithmetic (at the float64 inputs), so
    that on ill-conditioned cases (the radial master on the long family) they are a reference
    for the numeric engine rather than another float64 computation.

    Returns
    -------
    dict of dict
        ``{"F1": {(i, j): float}, "F2": ..., "g": ...}``.
    """
    values = {k: sp.Float(v, digits) for k, v in substitute(expansion, family).items()}
    sym = third_order_relations()
    for degree in (2, 3):  # degree-3 closed forms contain the degree-2 coefficients
        for name, expr in sym["coefficients"].items():
            if name.name[1] == str(degree):
                values[name] = expr.xreplace(values).evalf(digits)
    return {name: {m: float(c.xreplace(values).evalf(digits))
                   for m, c in coefficient_table(sym[name]).items()}
            for name in ("F1", "F2", "g")}
