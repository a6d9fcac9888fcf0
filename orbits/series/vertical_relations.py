"""Invariant relations of the vertical mode of L4 and its reduced equation, to any degree.

The equations, the homological systems and the symmetry are described in :mod:`orbits.series.vertical`
(the model built on these relations).  Here: the degree-by-degree solution.  Trivariate force
cubes are composed with the bivariate relations by :mod:`orbits.series.trivariate`.
"""

from dataclasses import dataclass, field
import math

import numba
import numpy as np

from ..model import cr3bp
from . import trivariate
from . import polynomials as poly
from ..plumbing.checks import check_integer
from ..plumbing.errors import NumericalFailure
from .relations import RESONANCE_FAILURE, RESONANCE_WARNING
from .spatial_expansion import SpatialForceExpansion


@dataclass(frozen=True)
class VerticalRelations:
    """Invariant relations of the vertical mode and its reduced equation.

    Attributes
    ----------
    degree : int
        Total degree N of P1..P4 and g.
    frequency : float
        Linear vertical frequency w_z = sqrt(k3) (1 to rounding).
    frequency_long, frequency_short : float
        In-plane linear frequencies.
    p : ndarray (4, N + 1, N + 1)
        ``xi, eta, xi', eta'`` as polynomials of ``(s, v) = (zeta, zeta')``
        (layout of :mod:`orbits.series.polynomials`); only even total degrees >= 2 are nonzero.
    g : ndarray (N + 1, N + 1)
        ``zeta'' = g(zeta, zeta')``; only odd total degrees are nonzero.
    small_divisor : float
        Smallest ``|m w_z - w_long|`` or ``|m w_z - w_short|`` over even ``m <= N`` met
        (inf for N < 2); warned about below 1e-2 and refused below 1e-9 relative to w_z.
    small_divisor_harmonic : int
        The ``m`` where it was met (-1 for N < 2).
    warnings : tuple of str
    """

    degree: int
    frequency: float
    frequency_long: float
    frequency_short: float
    p: np.ndarray
    g: np.ndarray
    expansion: SpatialForceExpansion = field(repr=False)
    small_divisor: float
    small_divisor_harmonic: int
    warnings: tuple

    def reduced_coefficients(self):
        """All terms of g as ``{(i, j): c}`` for ``zeta'' = sum c zeta^i zeta'^j``."""
        return {(i, j): float(self.g[i, j]) for d in range(1, self.degree + 1)
                for (i, j) in poly.monomials(d)}


def _flow_derivative(f, g, degree):
    """dF/dt = F_s v + F_v g along s' = v, v' = g, truncated at ``degree``."""
    out = poly.multiply(poly.derivative(f, 1), g, degree)
    ds = poly.derivative(f, 0)
    out[:, 1:] += ds[:, :-1]
    return poly.truncate(out, degree)


def invariance_residual(p, expansion, degree):
    """Residuals ``R1..R4`` (4, D + 1, D + 1) of the invariance conditions and g, to ``degree``.

    ``p`` holds P1..P4 on arrays of size ``D + 1 >= degree + 1``.
    """
    pw = trivariate.powers(p[0], p[1], degree)
    n1, n2, n3 = (trivariate.compose(c, pw, degree)
                  for c in (expansion.n1, expansion.n2, expansion.n3))
    g = n3.copy()
    g[1, 0] -= expansion.k3
    g = poly.truncate(g, degree)
    rhs = np.array([p[2], p[3], 2.0 * p[3] - expansion.k1 * p[0] + n1,
                    -2.0 * p[2] - expansion.k2 * p[1] + n2])
    res = np.array([_flow_derivative(p[i], g, degree) - rhs[i] for i in range(4)])
    return np.array([poly.truncate(r, degree) for r in res]), g


def _flow_matrix(n, w2):
    """Matrix of D P = P_s v - w2 s P_v on degree-n forms, basis s^(n-j) v^j, j = 0..n."""
    d = np.zeros((n + 1, n + 1))
    for j in range(n + 1):
        if n - j > 0:
            d[j + 1, j] += n - j
        if j > 0:
            d[j - 1, j] -= w2 * j
    return d


def homological_matrix(n, k1, k2, k3):
    """Matrix of the degree-n system on (P1_n, P2_n, P3_n, P4_n), each in the basis s^(n-j) v^j."""
    d, eye, zero = _flow_matrix(n, k3), np.eye(n + 1), np.zeros((n + 1, n + 1))
    return np.block([[d, zero, -eye, zero], [zero, d, zero, -eye],
                     [k1 * eye, zero, d, -2.0 * eye], [zero, k2 * eye, 2.0 * eye, d]])


@numba.njit(cache=True)
def _solve(a, b):
    """Gaussian elimination with partial pivoting (a, b copied); nan where a is singular.

    The homological systems are small (4 (n + 1) unknowns); a compiled elimination avoids
    LAPACK's thread start-up, which dominates at this size on a loaded machine.
    """
    a, x = a.copy(), b.copy()
    n = len(x)
    for col in range(n):
        piv = col + np.argmax(np.abs(a[col:, col]))
        if a[piv, col] == 0.0:
            return np.full(n, np.nan)
        if piv != col:
            for k in range(n):
                a[col, k], a[piv, k] = a[piv, k], a[col, k]
            x[col], x[piv] = x[piv], x[col]
        for row in range(col + 1, n):
            f = a[row, col] / a[col, col]
            if f != 0.0:
                a[row, col:] -= f * a[col, col:]
                x[row] -= f * x[col]
    for row in range(n - 1, -1, -1):
        x[row] = (x[row] - a[row, row + 1:] @ x[row + 1:]) / a[row, row]
    return x


def _divisors(degree, w_z, w_long, w_short):
    """Smallest |m w_z - w| over the harmonics m = 0, 2, .. <= degree that the relations meet."""
    small, harmonic = math.inf, -1
    for m in range(0, degree + 1 if degree >= 2 else 0, 2):
        for w in (w_long, w_short):
            if abs(m * w_z - w) < small:
                small, harmonic = abs(m * w_z - w), m
    return small, harmonic


def build_vertical_relations(expansion, degree=None):
    """Solve the vertical invariance conditions degree by degree.

    Parameters
    ----------
    expansion : SpatialForceExpansion
        Force coefficients to at least ``degree``.
    degree : int, optional
        Total degree N (1 <= N <= expansion.degree); default expansion.degree.

    Returns
    -------
    VerticalRelations

    Raises
    ------
    NumericalFailure
        At an internal resonance ``m w_z = w_long`` or ``w_short`` (relative divisor below 1e-9).
    """
    if degree is None:
        degree = expansion.degree
    degree = check_integer("degree", degree, 1, expansion.degree)
    k1, k2, k3 = expansion.k1, expansion.k2, expansion.k3
    w_long, w_short = cr3bp.mode_frequencies(k1, k2)
    w_z = math.sqrt(k3)
    small, harmonic = _divisors(degree, w_z, w_long, w_short)
    if small / w_z < RESONANCE_FAILURE:
        raise NumericalFailure(
            f"small divisor |{harmonic} w_z - w_inplane| = {small:.3e} (w_long = {w_long:.12g}, "
            f"w_short = {w_short:.12g}): an internal resonance; the vertical relations of "
            f"degree {degree} do not exist", small_divisor=small, harmonic=harmonic)
    size = degree + 1
    p = np.zeros((4, size, size))
    for n in range(2, degree + 1, 2):  # odd degrees vanish by the z -> -z symmetry
        res, _ = invariance_residual(p, expansion, n)
        rhs = -np.concatenate([[r[n - j, j] for j in range(n + 1)] for r in res])
        sol = _solve(homological_matrix(n, k1, k2, k3), rhs)
        if not np.all(np.isfinite(sol)):
            raise NumericalFailure(f"the degree-{n} vertical relation system is singular or "
                                   "its solution overflowed", degree=n)
        for c in range(4):
            for j in range(n + 1):
                p[c, n - j, j] = sol[c * (n + 1) + j]
    _, g = invariance_residual(p, expansion, degree)
    g[0, 1] = 0.0  # the linear mode has no zeta' term (N3 has no linear part)
    warnings = []
    if small / w_z < RESONANCE_WARNING:
        warnings.append(
            f"near internal resonance: smallest divisor |m w_z - w_inplane| = {small:.3e} at "
            f"m = {harmonic} (relative {small / w_z:.2e}); high-degree coefficients are amplified")
    return VerticalRelations(degree, w_z, w_long, w_short, p, g, expansion, small, harmonic,
                             tuple(warnings))
