"""Invariant polynomial relations of one L4 mode and its reduced 1-DOF equation: one engine
for every master mode (the long- and short-period planar modes, the vertical mode).

The master is one coordinate ``u`` of one linear mode (:data:`orbits.series.modes.MODES`); the
slaves, the other coordinates and the velocities, are polynomials ``X_S = F(u, u')`` of the
master state (the paper's Eq. 41), and the master obeys the reduced equation
``u'' = g(u, u')`` (the paper's Eq. 42, every term kept).  :func:`build_relations` solves the
invariance conditions for F and g degree by degree on the circle
(:mod:`orbits.series.homological`), refusing an internal resonance, and returns them as
:class:`Relations`, in monomials and in the complex basis of :mod:`orbits.series.reduced`;
:func:`invariance_residual` states the same conditions in monomials, as an independent check.

Departures from the paper: Eq. (42) keeps only even powers of ``xi'``; there is no reversing
symmetry about L4, so the odd ones (``u v``, ``u^2 v``, ``v^3``, ...) do not vanish and are kept.
The paper treats one planar mode; the vertical mode is the same construction with four slaves.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from . import polynomials as poly
from . import reduced
from .homological import ForceTable, solve_circle
from .modes import (MODES, check_mode, linear_frequencies, linear_matrix, linear_slaves,
                    slave_matrix)
from .reduced import ReducedEquation
from ..plumbing.checks import check_integer
from ..plumbing.errors import InputError, NumericalFailure

#: Small divisor |h w - w_other| relative to the largest frequency below which the relations are
#: refused (an internal resonance, or a long-period frequency too small to resolve).
RESONANCE_FAILURE = 1e-9
#: Relative small divisor below which a warning is issued.
RESONANCE_WARNING = 1e-2


@dataclass(frozen=True)
class Relations:
    """The invariant relations of one L4 mode and its reduced equation.

    Attributes
    ----------
    family : {'long', 'short', 'vertical'}
    degree : int
        Total degree N of the slaves and g.
    frequency : float
        Linear frequency w of the master mode (synodic time units).
    other_frequencies : tuple of float
        Linear frequencies of the other modes (``w_short`` or ``w_long`` in the plane;
        ``(w_long, w_short)`` for the vertical mode).
    slave_names : tuple of str
        The slaves, in the order of ``slaves``: ``("eta", "eta'")`` in the plane,
        ``("xi", "eta", "xi'", "eta'")`` for the vertical mode.
    slaves : ndarray (n_slaves, N + 1, N + 1)
        Monomial coefficients in ``(u, v)`` (master coordinate and velocity; layout of
        :mod:`orbits.series.polynomials`) of each slave.
    g : ndarray (N + 1, N + 1)
        ``u'' = g(u, v)`` in monomials.
    expansion : ForceExpansion
        In the plane z = 0 for a planar mode, in space for the vertical one.
    small_divisor : float
        Smallest ``|h w - w_other|`` met over the harmonics h of the degrees solved (inf for
        N = 1); warned about below 1e-2 and refused below 1e-9 relative to the largest
        frequency.
    small_divisor_degree, small_divisor_harmonic : int
        Degree and harmonic h where it was met (0 and -1 for N = 1).
    warnings : tuple of str
    slaves_complex : ndarray (n_slaves, N + 1, N + 1), complex
        The slaves in the complex basis of :mod:`orbits.series.reduced` (the form the model
        evaluates).
    reduced : ReducedEquation
        g in both bases.
    """

    family: str
    degree: int
    frequency: float
    other_frequencies: tuple
    slave_names: tuple
    slaves: np.ndarray
    g: np.ndarray
    expansion: object = field(repr=False)
    small_divisor: float
    small_divisor_degree: int
    small_divisor_harmonic: int
    warnings: tuple
    slaves_complex: np.ndarray = field(repr=False)
    reduced: ReducedEquation = field(repr=False)

    @property
    def mode(self):
        """The :class:`MasterMode`."""
        return MODES[self.family]

    @property
    def f1(self):
        """The first slave relation: the paper's ``eta = F1(xi, xi')`` in the plane."""
        return self.slaves[0]

    @property
    def f2(self):
        """The second slave relation: the paper's ``eta' = F2(xi, xi')`` in the plane."""
        return self.slaves[1]

    @property
    def p(self):
        """All slave relations: ``P1..P4`` (xi, eta, xi', eta') of the vertical mode."""
        return self.slaves

    def reduced_coefficients(self):
        """All terms of g as ``{(i, j): c}`` for ``u'' = sum c u^i u'^j`` (degree >= 1)."""
        n = self.degree
        return {(i, j): float(self.g[i, j]) for d in range(1, n + 1)
                for (i, j) in poly.monomials(d)}

    def paper_coefficients(self):
        """The paper's Eq. (42) coefficients and the terms it omits, at degree <= 3.

        ``u'' + S1 u = S2 u^2 + S3 v^2 + S4 u v^2 + S5 u^3 + (omitted odd terms)``: the planar
        modes' reduced equation in the paper's names.
        """
        g = self.g
        get = (lambda i, j: float(g[i, j]) if i + j <= self.degree else 0.0)
        return {
            "S1": -get(1, 0), "S2": get(2, 0), "S3": get(0, 2), "S4": get(1, 2), "S5": get(3, 0),
            "uv": get(1, 1), "u^2 v": get(2, 1), "v^3": get(0, 3),
        }


def _check_divisors(mode, w, others, degree):
    """Smallest |h w - w_other| over the harmonics of the degrees solved; raises at an internal
    resonance.  Returns (small, degree met, harmonic met, scale)."""
    # measured against the largest frequency: for the short family h = 0 meets w_long
    # itself, which vanishes with the mass ratio
    scale = max(w, *others)
    small, small_deg, small_h = math.inf, 0, -1
    for n in range(2, degree + 1):
        if mode.symmetric and n % 2:
            continue
        for h in range(n, -1, -2):
            for w_other in others:
                div = abs(h * w - w_other)
                if div < small:
                    small, small_deg, small_h = div, n, h
        if small / scale < RESONANCE_FAILURE:
            raise NumericalFailure(
                f"small divisor at degree {n}: |{small_h} w - w_other| = {small:.3e} (w = "
                f"{w:.12g}, other modes {', '.join(f'{x:.12g}' for x in others)}): an internal "
                f"resonance, or a long-period frequency too small to resolve; the "
                f"{mode.family} relations do not exist", degree=n, small_divisor=small,
                harmonic=small_h)
    return small, small_deg, small_h, scale


def build_relations(expansion, family, degree=None):
    """Solve the invariance conditions of one master mode degree by degree.

    Parameters
    ----------
    expansion : ForceExpansion
        Force coefficients to at least ``degree`` (:mod:`orbits.series.expansion`): spatial for
        the vertical mode; planar or spatial for the long and short modes, which live in the
        invariant plane z = 0 (a spatial expansion is restricted to it).
    family : {'long', 'short', 'vertical'}
        The master mode (:data:`MODES`).
    degree : int, optional
        Total degree N of the relations (1 <= N <= expansion.degree); default expansion.degree.

    Returns
    -------
    Relations

    Raises
    ------
    InputError
        Unknown family, or a planar expansion for the vertical mode.
    NumericalFailure
        At an internal resonance ``h w = w_other`` (relative divisor below 1e-9), or when the
        coefficients overflow.

    Notes
    -----
    The systems are solved in the circle's Fourier basis of :mod:`orbits.series.reduced`
    (diagonal ``D``, no cancellation); the monomial arrays are derived from it.
    """
    mode = check_mode(family)
    if expansion.dimension > mode.dimension:
        expansion = expansion.planar()
    if expansion.dimension < mode.dimension:
        raise InputError(f"the {family} relations need a {mode.dimension}-D force expansion, "
                         f"got a {expansion.dimension}-D one")
    if degree is None:
        degree = expansion.degree
    degree = check_integer("degree", degree, 1, expansion.degree)
    k = expansion.stiffnesses
    freqs = linear_frequencies(expansion)
    w = freqs[family]
    others = tuple(v for name, v in freqs.items() if name != family)
    small, small_deg, small_h, scale = _check_divisors(mode, w, others, degree)
    e, g_lin = linear_slaves(mode, k, w)
    mat, b = slave_matrix(mode, k, w)
    table = ForceTable(expansion, mode, degree, 1 if g_lin.any() or e.any() else 2)
    with np.errstate(over="ignore", invalid="ignore"):
        samples, gs = solve_circle(table, mode, w, e, g_lin, mat, b, degree)
    if not (np.all(np.isfinite(samples)) and np.all(np.isfinite(gs))):
        raise NumericalFailure("the relation coefficients overflowed", degree=degree)
    both = reduced.forms_to_complex(np.concatenate([samples, gs[None]]), degree)
    cs, cg = both[:-1], both[-1]
    cs[:, 0], cg[0] = 0.0, 0.0
    reduced_eq = ReducedEquation.from_complex(cg, w)
    slaves = reduced.complex_to_monomials(cs, w)
    g = reduced_eq.g.copy()
    # degree 1 exactly: the linear mode chosen
    slaves[:, 1, 0], slaves[:, 0, 1] = e, g_lin
    g[1, 0], g[0, 1] = -w * w, 0.0
    warnings = []
    if small / scale < RESONANCE_WARNING:
        warnings.append(
            f"near internal resonance: smallest divisor |m w - w_other| = {small:.3e} at degree "
            f"{small_deg}, m = {small_h} (relative {small / scale:.2e}); high-degree "
            "coefficients are amplified")
    return Relations(family, degree, w, others, mode.slave_names, slaves, g, expansion, small,
                     small_deg, small_h, tuple(warnings), cs, reduced_eq)


def invariance_residual(relations, degree=None):
    """Residuals of the invariance conditions and g, formed in monomials: an independent
    statement of what :func:`build_relations` solves on the circle.

    Returns ``(residuals (n_slaves, N + 1, N + 1), g (N + 1, N + 1))``, truncated at
    ``degree`` (default ``relations.degree``): ``F_u v + F_v g - (A_S X + N_S(q))`` per slave
    and ``g = A_c X + N_c(q)``, with X and q the state and coordinates as polynomials of (u, v).
    """
    mode, ex = relations.mode, relations.expansion
    degree = relations.degree if degree is None else degree
    size, d, npos = relations.slaves.shape[1], mode.dimension, mode.dimension - 1
    table = ForceTable(ex, mode, size - 1, 1)
    slaves = np.array([poly.truncate(s, degree) for s in relations.slaves])
    u, v = poly.zeros(size - 1), poly.zeros(size - 1)
    u[1, 0], v[0, 1] = 1.0, 1.0
    state = [None] * (2 * d)
    state[mode.coordinate], state[d + mode.coordinate] = u, v
    for s, k in enumerate(mode.slave_coordinates):
        state[k], state[d + k] = slaves[s], slaves[npos + s]
    # y^alpha as polynomials, then N_a = sum c[a, i, alpha] u^i y^alpha
    pw = [None] * len(table.alphas)
    pw[0] = poly.zeros(size - 1)
    pw[0][0, 0] = 1.0
    for k, alpha in enumerate(table.alphas[1:], 1):
        f = next(i for i, x in enumerate(alpha) if x)
        parent = table.alphas.index(tuple(x - (i == f) for i, x in enumerate(alpha)))
        pw[k] = poly.multiply(pw[parent], slaves[f], degree)
    forces = np.zeros((d, size, size))
    for k, q in enumerate(pw):
        for i in range(size):
            shifted = np.zeros((size, size))
            shifted[i:] = q[:size - i]
            forces[:, :, :] += table.c[:, i, k][:, None, None] * shifted
    forces = np.array([poly.truncate(f, degree) for f in forces])
    a = linear_matrix(ex.stiffnesses)

    def linear(row):
        return sum(a[row, j] * state[j] for j in range(2 * d) if a[row, j])

    g = poly.truncate(linear(d + mode.coordinate) + forces[mode.coordinate], degree)
    res = []
    for s in range(2 * npos):
        f = slaves[s]
        row = (mode.slave_coordinates[s] if s < npos else d + mode.slave_coordinates[s - npos])
        rhs = linear(row) + (forces[mode.slave_coordinates[s - npos]] if s >= npos else 0.0)
        flow = poly.multiply(poly.derivative(f, 1), g, degree)
        flow[:, 1:] += poly.derivative(f, 0)[:, :-1]
        res.append(poly.truncate(flow - rhs, degree))
    return np.array(res), g
