"""Invariant polynomial relations of an L4 mode and the reduced 1-DOF equation.

For one linear mode of the L4 equations (see :mod:`orbits.series.expansion`)::

    xi'' - 2 eta' + k1 xi = N1(xi, eta),     eta'' + 2 xi' + k2 eta = N2(xi, eta),

the slave coordinate and its velocity are written as polynomials in the master state
``(u, v) = (xi, xi')`` (the paper's Eq. 41)::

    eta = F1(u, v),     eta' = F2(u, v).

Substituting into the xi equation gives the reduced equation (the paper's Eq. 42, with every
term kept)::

    u'' = g(u, v) = 2 F2 - k1 u + N1(u, F1),

and the relations are invariant under the flow when, along ``u' = v, v' = g``::

    dF1/dt = F1_u v + F1_v g = F2,
    dF2/dt = F2_u v + F2_v g = -2 v - k2 F1 + N2(u, F1).

Degree 1 is the linear mode: ``F1 = a v``, ``F2 = -w^2 a u`` with ``a = (w^2 - k1) / (2 w^2)``
and ``g = -w^2 u``.  At each degree ``n >= 2`` matching coefficients gives the linear system::

    D F1_n + (2 a - 1) F2_n = -R1_n,     k2 F1_n + D F2_n = -R2_n,

where ``D P = P_u v - w^2 u P_v`` is the linear flow's derivative on degree-n forms and
``R_n`` is the degree-n residual of the invariance conditions with the relations known to
degree n - 1.  On the form ``z^p conj(z)^q`` (z = w u + i v) D acts as ``i w (p - q)``, so the
system's determinant vanishes where ``m w = w_other`` for ``m = n, n - 2, ...``: the internal
resonances.  ``|m w - w_other|`` is the small divisor reported.

How it is solved: on the circle ``u = cos theta, v = -w sin theta`` (``z = u - i v / w =
e^(i theta)``, :mod:`orbits.series.reduced`) a degree-n form is a trigonometric polynomial of degree
n, D is ``i w h`` on its harmonic h, and every product of the recursion is a product of
samples.  So each degree costs a few FFTs and sums of sampled products, each harmonic is a
2 x 2 system, and nothing cancels: the monomial system above has condition number 5e17 at
degree 40 on the Earth-Moon long family (from the basis, not from the divisors) and the
monomial coefficients of F1 and g, summed in absolute value on that circle, exceed the forms'
values there by 1e9.  The monomial arrays are derived at the end, for display and callers.

Departures from the paper: Eq. (42) keeps only even powers of ``xi'``; there is no reversing
symmetry about L4, so the odd ones (``u v``, ``u^2 v``, ``v^3``, ...) do not vanish and are kept.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from . import polynomials as poly
from . import reduced
from .reduced import ReducedEquation
from ..plumbing.checks import check_integer
from ..model.cr3bp import check_family, mode_frequencies, slave_ratio
from ..plumbing.errors import NumericalFailure
from .expansion import ForceExpansion

#: Small divisor |m w - w_other| relative to the larger frequency below which the relations are
#: refused (an internal resonance, or a long-period frequency too small to resolve).
RESONANCE_FAILURE = 1e-9
#: Relative small divisor below which a warning is issued.
RESONANCE_WARNING = 1e-2


@dataclass(frozen=True)
class Relations:
    """The invariant relations of one L4 mode and its reduced equation.

    Attributes
    ----------
    family : {'long', 'short'}
    degree : int
        Total degree N of F1, F2 and g.
    frequency : float
        Linear frequency w of the mode (synodic time units).
    other_frequency : float
        Frequency of the other mode.
    f1, f2, g : ndarray (N + 1, N + 1)
        Coefficients in ``(u, v) = (xi, xi')``: ``eta = F1``, ``eta' = F2``, ``xi'' = g``.
    small_divisor : float
        Smallest ``|m w - w_other|`` met over degrees 2..N (inf for N = 1); warned about below
        1e-2 and refused below 1e-9 relative to ``max(w, w_other)``.
    small_divisor_degree : int
        Degree where it was met (0 for N = 1).
    warnings : tuple of str
    f1_complex, f2_complex : ndarray (N + 1, N + 1), complex
        F1, F2 in the complex basis of :mod:`orbits.series.reduced` (the form the model evaluates).
    reduced : ReducedEquation
        g in both bases.
    """

    family: str
    degree: int
    frequency: float
    other_frequency: float
    f1: np.ndarray
    f2: np.ndarray
    g: np.ndarray
    expansion: ForceExpansion = field(repr=False)
    small_divisor: float
    small_divisor_degree: int
    warnings: tuple
    f1_complex: np.ndarray = field(default=None, repr=False)
    f2_complex: np.ndarray = field(default=None, repr=False)
    reduced: ReducedEquation = field(default=None, repr=False)

    def reduced_coefficients(self):
        """All terms of g as ``{(i, j): c}`` for ``xi'' = sum c xi^i xi'^j`` (degree >= 1)."""
        n = self.degree
        return {(i, j): float(self.g[i, j]) for d in range(1, n + 1)
                for (i, j) in poly.monomials(d)}

    def paper_coefficients(self):
        """The paper's Eq. (42) coefficients and the terms it omits, at degree <= 3.

        ``u'' + S1 u = S2 u^2 + S3 v^2 + S4 u v^2 + S5 u^3 + (omitted odd terms)``.
        """
        g = self.g
        get = (lambda i, j: float(g[i, j]) if i + j <= self.degree else 0.0)
        return {
            "S1": -get(1, 0), "S2": get(2, 0), "S3": get(0, 2), "S4": get(1, 2), "S5": get(3, 0),
            "uv": get(1, 1), "u^2 v": get(2, 1), "v^3": get(0, 3),
        }


def invariance_residual(f1, f2, expansion, degree):
    """Residuals (R1, R2) of the invariance conditions and the reduced g, truncated at ``degree``."""
    k1, k2 = expansion.k1, expansion.k2
    n1 = _fit(expansion.n1, f1.shape[0])
    n2 = _fit(expansion.n2, f1.shape[0])
    g = 2.0 * f2 + poly.substitute_second(n1, f1, degree)
    g[1, 0] -= k1
    g = poly.truncate(g, degree)
    eta_dd = -k2 * f1 + poly.substitute_second(n2, f1, degree)
    eta_dd[0, 1] -= 2.0
    r1 = _flow_derivative(f1, g, degree) - f2
    r2 = _flow_derivative(f2, g, degree) - eta_dd
    return poly.truncate(r1, degree), poly.truncate(r2, degree), g


def _flow_derivative(f, g, degree):
    """dF/dt = F_u v + F_v g along u' = v, v' = g."""
    out = poly.multiply(poly.derivative(f, 1), g, degree)
    du = poly.derivative(f, 0)
    out[:, 1:] += du[:, :-1]  # multiply by v
    return out


def _fit(a, size):
    """Copy of polynomial ``a`` in an array of ``size`` x ``size`` (truncating or padding)."""
    out = np.zeros((size, size))
    m = min(size, a.shape[0])
    out[:m, :m] = a[:m, :m]
    return poly.truncate(out, size - 1)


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


def homological_matrix(n, w2, a, k2):
    """Matrix of the degree-n system acting on (F1_n, F2_n) in the basis u^(n-j) v^j."""
    dmat = _linear_flow_matrix(n, w2)
    eye = np.eye(n + 1)
    return np.block([[dmat, (2.0 * a - 1.0) * eye], [k2 * eye, dmat]])


def _solve_circle(expansion, w, a, degree):
    """Samples on the unit circle (module docs) of F1_n, F2_n, g_n, n = 0..degree.

    Degree by degree: the degree-n parts of the invariance residuals need the relations to
    degree n - 1 only; the unknowns F1_n, F2_n enter through ``D`` and the linear couplings,
    and ``D`` is diagonal (``i w h`` on harmonic h) in the circle's Fourier basis, so each
    harmonic is a 2 x 2 system.  Powers ``F1^j`` are kept degree by degree (Cauchy products of
    samples, exact since every product has degree <= N < m / 2).
    """
    m, theta = reduced.circle_samples(degree)
    k2 = expansion.k2
    size = degree + 1
    forces = np.stack([_fit(expansion.n1, size), _fit(expansion.n2, size)])
    cos_pow = np.cos(theta)[None, :] ** np.arange(size)[:, None]   # u^i on the circle
    f1, f2, g = (np.zeros((size, m)) for _ in range(3))
    dv1, dv2 = np.zeros((size, m)), np.zeros((size, m))             # dF/dv of each degree
    powers = np.zeros((size, size, m))                                # [F1^j]_d
    f1[1], f2[1], g[1] = -a * w * np.sin(theta), -w * w * a * np.cos(theta), -w * w * np.cos(theta)
    dv1[1] = a
    powers[0, 0], powers[1, 1] = 1.0, f1[1]
    harm = np.fft.fftfreq(m, 1.0 / m)
    for n in range(2, degree + 1):
        powers[2:n + 1, n] = np.einsum("mk,jmk->jk", f1[1:n], powers[1:n, n - 1:0:-1])
        # N1, N2 (u, F1) at degree n: sum_ij n_ij u^i [F1^j]_(n - i)
        shifted = powers[:, n - np.arange(n + 1)]
        partial = np.einsum("aij,jik->aik", forces[:, :n + 1], shifted, optimize=True)
        k_n, l_n = (partial * cos_pow[:n + 1]).sum(axis=1)
        # F_v g without its linear pieces (those are in D and the 2 x 2 system)
        r1 = np.einsum("mk,mk->k", dv1[2:n], g[n - 1:1:-1]) + a * k_n
        r2 = np.einsum("mk,mk->k", dv2[2:n], g[n - 1:1:-1]) - l_n
        s1, s2 = np.fft.fft(r1), np.fft.fft(r2)
        lam = 1j * w * harm
        det = lam * lam - k2 * (2.0 * a - 1.0)
        x1 = (-lam * s1 + (2.0 * a - 1.0) * s2) / det
        x2 = (k2 * s1 - lam * s2) / det
        keep = _harmonics_of_degree(n, m)
        x1[~keep], x2[~keep] = 0.0, 0.0
        f1[n], f2[n] = np.fft.ifft(x1).real, np.fft.ifft(x2).real
        g[n] = 2.0 * f2[n] + k_n
        dv1[n], dv2[n] = _d_dv(x1, n, m, w), _d_dv(x2, n, m, w)
        powers[1, n] = f1[n]
    return f1, f2, g


def _harmonics_of_degree(n, m):
    """Mask of the FFT bins holding harmonics of a degree-n form: |h| <= n, h = n mod 2."""
    h = np.fft.fftfreq(m, 1.0 / m).astype(int)
    return (np.abs(h) <= n) & ((h - n) % 2 == 0)


def _d_dv(spec, n, m, w):
    """Samples of dP/dv = (1/w) dP/dV of the degree-n form with m-point spectrum ``spec``.

    On z = u - iV: d/dV = -i d/dz + i d/dzbar, which sends harmonic h (p = (n + h)/2 factors
    of z, q = (n - h)/2 of zbar) to h - 1 with weight -i p and to h + 1 with weight i q.
    """
    h = np.fft.fftfreq(m, 1.0 / m)
    out = (-0.5j * (n + h + 1.0) * np.roll(spec, -1) + 0.5j * (n - h + 1.0) * np.roll(spec, 1))
    out[~_harmonics_of_degree(n - 1, m)] = 0.0
    return np.fft.ifft(out).real / w


def _check_divisors(family, w, w_other, degree):
    """Smallest |m w - w_other| over degrees 2..degree; raises at an internal resonance."""
    # divisors are measured against the larger frequency: for the short family m = 0 meets
    # w_long itself, which vanishes with the mass ratio
    scale = max(w, w_other)
    small, small_deg = math.inf, 0
    for n in range(2, degree + 1):
        for m in range(n, -1, -2):
            div = abs(m * w - w_other)
            if div < small:
                small, small_deg = div, n
        if small / scale < RESONANCE_FAILURE:
            raise NumericalFailure(
                f"small divisor at degree {n}: |m w - w_other| = {small:.3e} (w = {w:.12g}, "
                f"w_other = {w_other:.12g}): an internal resonance m w = w_other, or a long-period "
                f"frequency too small to resolve; the {family}-period relations do not exist",
                degree=n, small_divisor=small)
    return small, small_deg, scale


def build_relations(expansion, family, degree=None):
    """Solve the invariance conditions degree by degree.

    Parameters
    ----------
    expansion : ForceExpansion
        Force coefficients to at least ``degree``.
    family : {'long', 'short'}
        The L4 mode followed.
    degree : int, optional
        Total degree N of the relations (1 <= N <= expansion.degree); default expansion.degree.

    Returns
    -------
    Relations

    Raises
    ------
    NumericalFailure
        At an internal resonance ``m w = w_other`` (relative divisor below 1e-9), or when the
        coefficients overflow.

    Notes
    -----
    The systems are solved in the circle's Fourier basis of :mod:`orbits.series.reduced` (diagonal
    ``D``, no cancellation); the monomial arrays ``f1``, ``f2``, ``g`` are derived from it.
    :func:`homological_matrix` and :func:`invariance_residual` state the same conditions in
    monomials, as an independent check.
    """
    check_family(family)
    if degree is None:
        degree = expansion.degree
    degree = check_integer("degree", degree, 1, expansion.degree)
    k1 = expansion.k1
    w_long, w_short = mode_frequencies(k1, expansion.k2)
    w, w_other = (w_long, w_short) if family == "long" else (w_short, w_long)
    a = slave_ratio(w, k1)
    small, small_deg, scale = _check_divisors(family, w, w_other, degree)
    with np.errstate(over="ignore", invalid="ignore"):
        f1s, f2s, gs = _solve_circle(expansion, w, a, degree)
    if not (np.all(np.isfinite(f1s)) and np.all(np.isfinite(f2s)) and np.all(np.isfinite(gs))):
        raise NumericalFailure("the relation coefficients overflowed", degree=degree)
    c1, c2, cg = (reduced.forms_to_complex(s, degree) for s in (f1s, f2s, gs))
    c1[0], c2[0], cg[0] = 0.0, 0.0, 0.0
    reduced_eq = reduced.ReducedEquation.from_complex(cg, w)
    f1 = reduced.complex_to_monomials(c1, w)
    f2 = reduced.complex_to_monomials(c2, w)
    g = reduced_eq.g.copy()
    # degree 1 exactly: eta = a xi', eta' = -w^2 a xi, g = -w^2 xi (the mode chosen)
    f1[1, 0], f1[0, 1], f2[1, 0], f2[0, 1] = 0.0, a, -w * w * a, 0.0
    g[1, 0], g[0, 1] = -w * w, 0.0
    warnings = []
    if small / scale < RESONANCE_WARNING:
        warnings.append(
            f"near internal resonance: smallest divisor |m w - w_other| = {small:.3e} at degree "
            f"{small_deg} (relative {small / scale:.2e}); high-degree coefficients are amplified")
    return Relations(family, degree, w, w_other, f1, f2, g, expansion, small, small_deg,
                     tuple(warnings), c1, c2, reduced_eq)


def _form(p, n):
    """Coefficients of the degree-n part of ``p`` in the basis u^(n-j) v^j, j = 0..n."""
    return np.array([p[n - j, j] for j in range(n + 1)])
