"""Invariant polynomial relations of one L4 mode and its reduced 1-DOF equation: one engine
for every master mode (the long- and short-period planar modes, the vertical mode).

Equations.  In the principal-axis frame at L4 (:mod:`orbits.series.expansion` in the plane,
:mod:`orbits.series.spatial_expansion` in space), with ``q = (xi, eta)`` or ``(xi, eta, zeta)``::

    xi'' - 2 eta' + k1 xi = N1(q),   eta'' + 2 xi' + k2 eta = N2(q),   zeta'' + k3 zeta = N3(q),

with ``N`` of degree >= 2 (the paper's Eq. 40).  As a first-order system in ``X = (q, q')``::

    X' = A X + (0, N(q)),

``A`` holding the stiffnesses and the Coriolis terms (:func:`linear_matrix`).

Master and slaves.  The master is one coordinate ``q_c`` of one linear mode of frequency ``w``
(a row of :data:`MODES`: xi for the long and short modes, zeta for the vertical one); write its
state ``(u, v) = (q_c, q_c')``.  The slaves are all the other components ``X_S`` of the state
(the other coordinates, then their velocities: ``(eta, eta')`` in the plane, ``(xi, eta, xi',
eta')`` for the vertical mode), written as polynomials of the master state (the paper's
Eq. 41)::

    X_S = F(u, v).

Substituting them into the master's equation gives the reduced equation (the paper's Eq. 42,
every term kept)::

    u'' = g(u, v) = A_c X + N_c(q),

and the relations are invariant under the flow when, along ``u' = v, v' = g``::

    F_u v + F_v g = A_S X + N_S(q)           (N_S: the force on the coordinate of each
                                               velocity slave, zero on the position slaves).

Degree by degree.  Degree 1 is the linear mode: ``F_1 = E u + G v`` (:func:`linear_slaves`),
``g_1 = -w^2 u``.  At degree ``n >= 2``, with ``D P = P_u v - w^2 u P_v`` the linear flow's
derivative on degree-n forms, ``b`` the row of ``A_c`` on the slaves (the Coriolis coupling
``2 eta'`` of the xi equation; zero for zeta) and ``g_n = b . F_n + N_c,n``, the unknown
homogeneous part ``F_n`` solves::

    D F_n - M F_n = -R_n,     M = A_SS - G b^T,
    R_n = sum_{k=2}^{n-1} (F_k)_v g_{n+1-k} + G N_c,n - N_S,n,

where ``N_c,n``, ``N_S,n`` are the degree-n parts of the forces with the slaves known to degree
n - 1.  ``M`` is the linear flow on the slaves once the master is fixed on its mode; its
eigenvalues are ``+-i w_j``, the other modes' frequencies (in the plane ``M = [[0, 1 - 2a],
[-k2, 0]]``, ``(1 - 2a) k2 = k1 k2 / w^2 = w_other^2``).  On the form ``z^p conj(z)^q``
(``z = u - i v / w``) D acts as ``i w (p - q)``, so the degree-n system is singular where
``h w = w_j`` for a harmonic ``h = n, n - 2, ...``: the internal resonances, whose smallest
``|h w - w_j|`` is the small divisor reported.

How it is solved: on the circle ``u = cos theta, v = -w sin theta`` (``z = e^(i theta)``,
:mod:`orbits.series.reduced`) a degree-n form is a trigonometric polynomial of degree n, D is
``i w h`` on its harmonic h, and every product of the recursion is a product of samples.  So
each degree costs a few FFTs and sums of sampled products, and each harmonic is one linear
system ``(i w h - M) x = -r`` over the slave dimension (2 x 2 in the plane, 4 x 4 for the
vertical mode), solved by its adjugate and determinant, formed once per build.  Nothing
cancels: the same system in monomials has condition number 5e17 at degree 40 on the Earth-Moon
long family (from the basis, not from the divisors), and the monomial coefficients of the
planar F1 and g, summed in absolute value on that circle, exceed the forms' values there by
1e9.  The monomial arrays are derived at the end, for display and callers;
:func:`invariance_residual` states the conditions in monomials, as an independent check.

Symmetry.  The vertical mode's equations are invariant under ``z -> -z`` (N1, N2 even and N3
odd in zeta), so its slaves are even and its g odd in (u, v); only even degrees of the slaves
and odd degrees of g are formed (the others are zero exactly), and the small divisors are those
of the even harmonics that occur.  The planar modes have no such symmetry.

The forces ``N(q)`` at degree n are ``sum_(i, alpha) c[i, alpha] u^i [y^alpha]_(n - i)`` over
the monomials ``y^alpha`` of the slave coordinates, whose graded parts ``[y^alpha]_k`` are kept
on the circle degree by degree (Cauchy products of samples, exact since every product has
degree <= N < m / 2 for the m = 2N + 2 samples).

Departures from the paper: Eq. (42) keeps only even powers of ``xi'``; there is no reversing
symmetry about L4, so the odd ones (``u v``, ``u^2 v``, ``v^3``, ...) do not vanish and are kept.
The paper treats one planar mode; the vertical mode is the same construction with four slaves.

Several masters (invariant tori) would make the harmonics vectors ``h`` and ``D`` the sum
``i sum_j h_j w_j``; the per-harmonic system stays one linear solve over the slave dimension.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from . import polynomials as poly
from . import reduced
from .reduced import ReducedEquation
from ..model.cr3bp import mode_frequencies, slave_ratio
from ..plumbing.checks import check_integer
from ..plumbing.errors import InputError, NumericalFailure

#: Small divisor |h w - w_other| relative to the largest frequency below which the relations are
#: refused (an internal resonance, or a long-period frequency too small to resolve).
RESONANCE_FAILURE = 1e-9
#: Relative small divisor below which a warning is issued.
RESONANCE_WARNING = 1e-2

#: Names of the principal-axis coordinates, in their order.
COORDINATES = ("xi", "eta", "zeta")


@dataclass(frozen=True)
class MasterMode:
    """One linear mode of L4 taken as the master: a row of :data:`MODES`.

    Attributes
    ----------
    family : str
        The mode's name, also the key of its linear frequency (:func:`linear_frequencies`).
    dimension : int
        Coordinates of the force expansion it needs: 2 (xi, eta) or 3 (xi, eta, zeta).
    coordinate : int
        Index of the master coordinate in (xi, eta, zeta).
    symmetric : bool
        The z -> -z symmetry applies: the slaves are even and g odd in (u, v).
    """

    family: str
    dimension: int
    coordinate: int
    symmetric: bool

    @property
    def slave_coordinates(self):
        """Indices of the coordinates that are slaves (the slaves are these, then their
        velocities)."""
        return tuple(k for k in range(self.dimension) if k != self.coordinate)

    @property
    def slave_names(self):
        """Names of the slaves, e.g. ``("eta", "eta'")``."""
        names = [COORDINATES[k] for k in self.slave_coordinates]
        return tuple(names + [n + "'" for n in names])


#: The master modes: the long- and short-period planar modes with master xi, and the vertical
#: mode with master zeta.
MODES = {
    "long": MasterMode("long", 2, 0, False),
    "short": MasterMode("short", 2, 0, False),
    "vertical": MasterMode("vertical", 3, 2, True),
}


def check_mode(family):
    """The :class:`MasterMode` of ``family``, or InputError."""
    if family not in MODES:
        raise InputError(f"family must be 'long', 'short' or 'vertical', got {family!r}")
    return MODES[family]


def linear_frequencies(expansion):
    """Linear frequencies of the modes of ``expansion``'s problem: ``{"long": w_long,
    "short": w_short}``, and ``"vertical": sqrt(k3)`` in space."""
    k = expansion.stiffnesses
    w_long, w_short = mode_frequencies(k[0], k[1])
    out = {"long": w_long, "short": w_short}
    if expansion.dimension == 3:
        out["vertical"] = math.sqrt(k[2])
    return out


def linear_matrix(stiffnesses):
    """``A`` of ``X' = A X + ...`` in the principal-axis frame, ``X = (q, q')``: the
    stiffnesses ``-k_i`` and the Coriolis terms ``+2 eta'`` (xi equation), ``-2 xi'`` (eta)."""
    d = len(stiffnesses)
    a = np.zeros((2 * d, 2 * d))
    a[:d, d:] = np.eye(d)
    for i, k in enumerate(stiffnesses):
        a[d + i, i] = -k
    a[d, d + 1], a[d + 1, d] = 2.0, -2.0
    return a


def linear_slaves(mode, stiffnesses, w):
    """``(E, G)``: the degree-1 slaves ``F_1 = E u + G v`` of the linear mode at frequency w.

    Master xi: ``eta = a xi'`` with ``a = (w^2 - k1) / (2 w^2)`` (the xi equation with
    ``xi = cos wt``), so ``eta' = -w^2 a xi``; zeta, when present, is not excited.  Master zeta:
    the in-plane motion is not excited at linear order (the vertical equation decouples).
    """
    npos = mode.dimension - 1
    e, g = np.zeros(2 * npos), np.zeros(2 * npos)
    if mode.coordinate == 0:
        a = slave_ratio(w, stiffnesses[0])
        eta = mode.slave_coordinates.index(1)
        g[eta], e[npos + eta] = a, -w * w * a
    return e, g


def slave_matrix(mode, stiffnesses, w):
    """``(M, b)``: the slaves' linear flow ``M = A_SS - G b^T`` with the master on its mode,
    and the row ``b`` of the master's acceleration on the slaves (module docs)."""
    d = mode.dimension
    a = linear_matrix(stiffnesses)
    s = [*mode.slave_coordinates, *(d + k for k in mode.slave_coordinates)]
    b = a[d + mode.coordinate, s]
    _, g = linear_slaves(mode, stiffnesses, w)
    return a[np.ix_(s, s)] - np.outer(g, b), b


def homological_matrix(n, w2, a, k2):
    """Matrix of the planar degree-n system on (F1_n, F2_n), each in the basis u^(n-j) v^j:
    ``D - M`` with ``M = [[0, 1 - 2a], [-k2, 0]]`` (module docs); the monomial statement of the
    system the circle solves, kept for its condition number."""
    dmat = _linear_flow_matrix(n, w2)
    eye = np.eye(n + 1)
    return np.block([[dmat, (2.0 * a - 1.0) * eye], [k2 * eye, dmat]])


def _linear_flow_matrix(n, w2):
    """Matrix of D P = P_u v - w^2 u P_v on degree-n forms, basis u^(n-j) v^j, j = 0..n."""
    d = np.zeros((n + 1, n + 1))
    for j in range(n + 1):
        i = n - j
        if i > 0:      # i u^(i-1) v^(j+1)
            d[j + 1, j] += i
        if j > 0:      # -w^2 j u^(i+1) v^(j-1)
            d[j - 1, j] -= w2 * j
    return d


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
    expansion : ForceExpansion or SpatialForceExpansion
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


def _graded_indices(count, top):
    """Exponent tuples of ``count`` variables with total degree <= top, by degree (then
    descending lexicographically): ``(0,), (1,), ...`` for one variable."""
    out = [()]
    for _ in range(count):
        out = [t + (k,) for t in out for k in range(top + 1)]
    out = [t for t in out if sum(t) <= top]
    return sorted(out, key=lambda t: (sum(t), tuple(-k for k in t)))


class _ForceTable:
    """The forces as ``c[a, i, alpha]``: coefficient of ``u^i y^alpha`` in ``N_a``, for the
    master coordinate ``u`` and the monomials ``y^alpha`` of the slave coordinates, and the
    bookkeeping of the graded powers ``[y^alpha]_n`` (module docs).

    ``lowest`` is the lowest degree of the slave coordinates (1 when the linear mode moves
    them, else 2), so ``[y^alpha]_n`` vanishes for ``lowest |alpha| > n``.
    """

    def __init__(self, expansion, mode, degree, lowest):
        size = degree + 1
        self.lowest = lowest
        self.alphas = _graded_indices(mode.dimension - 1, max(1, degree // lowest))
        self.norders = np.array([sum(a) for a in self.alphas])
        index = {a: k for k, a in enumerate(self.alphas)}
        self.units = [index[tuple(int(k == p) for k in range(mode.dimension - 1))]
                      for p in range(mode.dimension - 1)]
        # the table, master power first; terms above total degree N dropped
        i = np.arange(size)[:, None]
        exps = np.array(self.alphas, dtype=int).reshape(len(self.alphas), -1)
        keep = i + self.norders[None, :] <= degree
        self.c = np.zeros((mode.dimension, size, len(self.alphas)))
        for a, n in enumerate(expansion.forces):
            n = np.moveaxis(n, mode.coordinate, 0)
            self.c[a] = np.where(keep, n[(i, *(exps[None, :, p] for p in range(exps.shape[1])))],
                                 0.0)
        # the powers of u each force has (by the symmetry, only even or only odd ones)
        self.rows = self.c.any(axis=2)
        self.counts = np.searchsorted(self.norders, np.arange(size) // lowest, side="right")
        # y^alpha = y_f y^parent with f its first nonzero exponent: grouped by f, by degree
        self.groups = []
        for f in range(mode.dimension - 1):
            members = [k for k, a in enumerate(self.alphas)
                       if sum(a) >= 2 and next(i for i, x in enumerate(a) if x) == f]
            parents = [index[tuple(x - (i == f) for i, x in enumerate(self.alphas[k]))]
                       for k in members]
            self.groups.append((f, np.array(members, dtype=int), np.array(parents, dtype=int),
                                self.norders[members]))


def _as_slice(idx):
    """A contiguous index array as a slice (a view, not a copy), else the array."""
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return idx


def _det(a):
    """Determinants of the stacked square matrices ``a[..., i, j, bins]`` (Laplace expansion
    along the first row; at most 3 x 3 here, the minors of a 4 x 4 system)."""
    k = a.shape[-2]
    if k == 1:
        return a[..., 0, 0, :]
    total = None
    for j in range(k):
        term = a[..., 0, j, :] * _det(a[..., 1:, [c for c in range(k) if c != j], :])
        total = term if total is None else (total - term if j % 2 else total + term)
    return total


def _resolvent(mat, lam):
    """Adjugate ``(k, k, bins)`` and determinant ``(bins,)`` of ``lam I - mat`` at each bin:
    the per-harmonic systems are solved as ``x = adj r / det`` (at most 4 x 4)."""
    k = mat.shape[0]
    a = lam * np.eye(k)[:, :, None] - mat[:, :, None]
    # adj[i, j] = (-1)^(i + j) det(a without row j and column i)
    others = np.array([[c for c in range(k) if c != i] for i in range(k)])
    sign = (-1.0) ** np.add.outer(np.arange(k), np.arange(k))
    adj = _det(a[others[None, :, :, None], others[:, None, None, :]]) * sign[:, :, None]
    # Laplace along the first row, with the cofactors above
    return adj, (a[0] * adj[:, 0]).sum(axis=0)


def _solve_circle(table, mode, w, e, g_lin, mat, b, degree):
    """Samples on the unit circle (module docs) of the slaves and g at degrees 0..degree.

    Returns ``(slaves (n_slaves, N + 1, m), g (N + 1, m))``.  Degree by degree: the degree-n
    parts of the residuals need the relations to degree n - 1 only; the unknowns enter through
    ``D`` and ``M``, and ``D`` is diagonal (``i w h`` on harmonic h) in the circle's Fourier
    basis, so each harmonic is one small system.
    """
    m, theta = reduced.circle_samples(degree)
    size = degree + 1
    npos = mode.dimension - 1
    ns, master = 2 * npos, mode.coordinate
    harm = np.fft.fftfreq(m, 1.0 / m)
    keep = _harmonic_masks(degree, harm)
    cos_t, sin_t = np.cos(theta), np.sin(theta)
    cos_pow = cos_t[None, :] ** np.arange(size)[:, None]   # u^i on the circle
    slaves, dv = np.zeros((ns, size, m)), np.zeros((ns, size, m))   # F and dF/dv by degree
    g = np.zeros((size, m))
    for s in range(ns):   # degree 1: E u + G v with u = cos, v = -w sin
        val = e[s] * cos_t if e[s] else 0.0
        if g_lin[s]:
            val = val + -g_lin[s] * w * sin_t
        slaves[s, 1], dv[s, 1] = val, g_lin[s]
    g[1] = -w * w * cos_t
    powers = np.zeros((len(table.alphas), size, m))                 # [y^alpha]_d
    powers[0, 0] = 1.0
    for p in range(npos):
        powers[table.units[p], 1] = slaves[p, 1]
    coupled = [s for s in range(ns) if b[s]]
    moved = [s for s in range(ns) if g_lin[s]]
    adj, det = _resolvent(mat, 1j * w * harm)
    # by the symmetry, only the slaves' forces at even n and the master's at odd n are nonzero,
    # and the slaves have even degrees only
    comps_all = np.arange(mode.dimension)
    slave_comps = np.array(mode.slave_coordinates)
    step = 2 if mode.symmetric else 1
    low = table.lowest
    for n in range(2, degree + 1):
        solve = not mode.symmetric or n % 2 == 0
        if solve:
            top = n // low
            for f, members, parents, orders in table.groups:
                count = int(np.searchsorted(orders, top, side="right"))
                if count:
                    # [y^alpha]_n = sum_k [y_f]_k [y^parent]_(n - k), k = low, low + step, ...
                    tgt, par = _as_slice(members[:count]), _as_slice(parents[:count])
                    powers[tgt, n] = np.einsum(
                        "mk,jmk->jk", slaves[f, low:n - low + 1:step],
                        powers[par, n - low:low - step:-step])
        # forces at degree n: N_a = sum_i u^i sum_alpha c[a, i, alpha] [y^alpha]_(n - i)
        comps = (comps_all if not mode.symmetric else
                 slave_comps if solve else np.array([master]))
        table_n = table.c[_as_slice(comps)]
        rows = table.rows[comps].any(axis=0)
        total = None
        for i in range(n + 1):
            count = table.counts[n - i]
            if rows[i] and count:
                term = np.matmul(table_n[:, i, :count], powers[:count, n - i]) * cos_pow[i]
                total = term if total is None else total + term
        forces = dict(zip(comps.tolist(), np.zeros((len(comps), m)) if total is None else total))
        if not solve:
            g[n] = forces[master]
            continue
        # the cross terms F_v g without their linear pieces (those are in D and M)
        r = np.einsum("smk,mk->sk", dv[:, 2:n], g[n - 1:1:-1])
        for s in moved:
            r[s] = r[s] + g_lin[s] * forces[master]
        for s in range(npos, ns):
            r[s] = r[s] - forces[mode.slave_coordinates[s - npos]]
        x = (adj * -np.fft.fft(r, axis=-1)[None]).sum(axis=1) / det
        x[:, ~keep[n]] = 0.0
        slaves[:, n] = np.fft.ifft(x, axis=-1).real
        # dF/dv = (1/w) dF/dV on z = u - iV: d/dV = -i d/dz + i d/dzbar sends harmonic h
        # (p = (n + h)/2 factors of z, q = (n - h)/2 of zbar) to h - 1 with weight -i p and to
        # h + 1 with weight i q
        out = (-0.5j * (n + harm + 1.0) * np.roll(x, -1, axis=-1)
               + 0.5j * (n - harm + 1.0) * np.roll(x, 1, axis=-1))
        out[:, ~keep[n - 1]] = 0.0
        dv[:, n] = np.fft.ifft(out, axis=-1).real / w
        for p in range(npos):
            powers[table.units[p], n] = slaves[p, n]
        if not mode.symmetric:
            total = None
            for s in coupled:
                term = b[s] * slaves[s, n]
                total = term if total is None else total + term
            g[n] = forces[master] if total is None else total + forces[master]
    return slaves, g


def _harmonic_masks(degree, harm):
    """Masks ``(degree + 1, m)`` of the FFT bins (harmonics ``harm``) holding the harmonics of a
    degree-n form: |h| <= n, h = n mod 2."""
    h = harm.astype(int)
    n = np.arange(degree + 1)[:, None]
    return (np.abs(h) <= n) & ((h - n) % 2 == 0)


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
    expansion : ForceExpansion or SpatialForceExpansion
        Force coefficients to at least ``degree``: planar (:mod:`orbits.series.expansion`) for
        the long and short modes, spatial (:mod:`orbits.series.spatial_expansion`) for the
        vertical one.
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
        Unknown family, or an expansion of the wrong dimension for it.
    NumericalFailure
        At an internal resonance ``h w = w_other`` (relative divisor below 1e-9), or when the
        coefficients overflow.

    Notes
    -----
    The systems are solved in the circle's Fourier basis of :mod:`orbits.series.reduced`
    (diagonal ``D``, no cancellation); the monomial arrays are derived from it.
    """
    mode = check_mode(family)
    if expansion.dimension != mode.dimension:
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
    table = _ForceTable(expansion, mode, degree, 1 if g_lin.any() or e.any() else 2)
    with np.errstate(over="ignore", invalid="ignore"):
        samples, gs = _solve_circle(table, mode, w, e, g_lin, mat, b, degree)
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
    table = _ForceTable(ex, mode, size - 1, 1)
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
