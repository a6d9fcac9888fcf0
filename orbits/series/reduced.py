"""The reduced 1-DOF equation ``u'' = g(u, u')`` of the master coordinate u (xi in the plane,
zeta for the vertical mode) and the basis it and the slave relations are carried in.

A stage of the method between the invariant relations (:mod:`orbits.series.relations`, which
build g degree by degree alongside the slaves, since the invariance conditions need it) and the
Lindstedt-Poincare series (:mod:`orbits.series.lindstedt`).

Basis.  With ``(u, v) = (u, u')``, ``w`` the linear frequency and ``V = v / w``, put
``z = u - i V``: the linear flow is ``z' = i w z`` and the linear orbit ``z = eps e^(i tau)``.
A real polynomial of total degree N is carried as complex coefficients::

    P(u, v) = sum_n sum_{p=0..n} c[n, p] z^p conj(z)^(n - p),     c[n, n - p] = conj(c[n, p]),

so on the circle ``z = e^(i theta)`` the degree-n part is the trigonometric polynomial
``sum_p c[n, p] e^(i (2p - n) theta)``: ``c[n]`` are its Fourier coefficients, obtained exactly
by an FFT of 2N + 2 samples.  Why not monomials ``u^i v^j``: for the L4 long family at degree
40 the monomial coefficients, summed in absolute value on the orbit's circle, exceed the
polynomial's largest value there by 1e9 (1e13 at degree 60), so every monomial evaluation
along the orbit cancels that many digits away; that cancellation was the sine-secular residual
2.6e-4 of the order-40 series.  The Fourier coefficients of a trigonometric polynomial are
bounded by its largest value, so this basis cancels nothing.  The monomial form is still
produced, for display, the paper's coefficients, and callers of
:func:`orbits.series.lindstedt.lindstedt_poincare`; it is exact in exact arithmetic and well
conditioned at low degree only.
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from . import polynomials as poly


def circle_samples(degree):
    """Number of samples (2 degree + 2) and phases theta on the unit circle z = e^(i theta)."""
    m = 2 * degree + 2
    return m, 2.0 * np.pi * np.arange(m) / m


def forms_to_complex(values, degree):
    """Complex coefficients c[..., n, p] from samples ``values[..., n, :]`` of each degree-n form
    on the circle.

    ``values`` is (..., degree + 1, m) with m = 2 degree + 2 (see :func:`circle_samples`):
    several polynomials at once along the leading axes.
    """
    m = values.shape[-1]
    spec = np.fft.fft(values, axis=-1) / m
    # c[n, p] is the bin of harmonic 2p - n; entries p > n stay zero
    n, p = np.indices((degree + 1, degree + 1))
    out = np.where(p <= n, spec[..., n, (2 * p - n) % m], 0.0)
    return out


def monomials_to_complex(p, frequency, degree=None):
    """Complex coefficients (see module docs) of a monomial polynomial ``p[i, j]`` of u^i v^j.

    Samples each homogeneous part on the circle ``u = cos theta, v = -w sin theta`` and
    transforms: exact, but it inherits the monomial form's cancellation at high degree.
    """
    if degree is None:
        degree = poly.total_degree(p)
    m, theta = circle_samples(degree)
    u, v = np.cos(theta), -frequency * np.sin(theta)
    values = np.zeros((degree + 1, m))
    for n in range(degree + 1):
        for i, j in poly.monomials(n):
            if p[i, j] != 0.0:
                values[n] += p[i, j] * u ** i * v ** j
    return forms_to_complex(values, degree)


@lru_cache(maxsize=8)
def _basis_matrices(degree):
    """B[n][j, p]: coefficient of t^j in (1 - i t)^p (1 + i t)^(n - p), n = 0..degree.

    Built by the recursion: multiplying by (1 + i t) adds a zbar, by (1 - i t) a z.  Cached
    (read-only): one build converts every slave and g at the same degree.
    """
    mats = [np.ones((1, 1), dtype=complex)]
    for n in range(1, degree + 1):
        prev = mats[-1]
        cur = np.zeros((n + 1, n + 1), dtype=complex)
        cur[:n, :n] += prev
        cur[1:, :n] += 1j * prev             # times (1 + i t): one more zbar
        cur[:n, n] += prev[:, n - 1]
        cur[1:, n] += -1j * prev[:, n - 1]   # times (1 - i t): one more z
        mats.append(cur)
    for mat in mats:
        mat.setflags(write=False)
    return tuple(mats)


def complex_to_monomials(c, frequency):
    """Monomial coefficients ``p[..., i, j]`` of u^i v^j of polynomials ``c[..., n, p]`` given in
    the complex basis (several at once along the leading axes).

    ``z^p zbar^(n-p) = u^n (1 - i t)^p (1 + i t)^(n-p)`` with ``t = V / u`` and ``V = v / w``.
    """
    degree = c.shape[-1] - 1
    out = np.zeros(c.shape[:-2] + (degree + 1, degree + 1))
    present = np.any(c != 0.0, axis=-1)   # zero forms (e.g. by a symmetry) stay zero
    for n, mat in enumerate(_basis_matrices(degree)):
        j = np.arange(n + 1)
        scale = frequency ** j
        for k in np.ndindex(c.shape[:-2]):   # one product per polynomial (its own rounding)
            if present[k + (n,)]:
                out[k + (n - j, j)] = (mat @ c[k + (n, slice(0, n + 1))]).real / scale
    return out


def evaluate_complex(c, u, v, frequency):
    """Value of a complex-basis polynomial at points (u, v) (arrays broadcast together)."""
    z = np.asarray(u, dtype=float) - 1j * np.asarray(v, dtype=float) / frequency
    zb = np.conj(z)
    total = np.zeros(np.broadcast(z, zb).shape, dtype=complex)
    for n in range(c.shape[0]):
        for p in range(n + 1):
            if c[n, p] != 0.0:
                total = total + c[n, p] * z ** p * zb ** (n - p)
    return total.real


@dataclass(frozen=True)
class ReducedEquation:
    """The reduced equation ``u'' = g(u, u')`` of one L4 mode (u its master coordinate),
    truncated at total degree N.

    Attributes
    ----------
    frequency : float
        Linear frequency w (synodic time units): ``g = -w^2 u + (degree >= 2)``.
    degree : int
        N.
    coefficients : ndarray (N + 1, N + 1), complex
        ``c[n, p]`` of ``z^p conj(z)^(n - p)``, ``z = u - i u' / w`` (see module docs).
    g : ndarray (N + 1, N + 1)
        The same polynomial in monomials: ``g[i, j]`` of ``u^i u'^j``.
    """

    frequency: float
    degree: int
    coefficients: np.ndarray
    g: np.ndarray

    def evaluate(self, u, v):
        """g(u, v): u'' (synodic units) at master states (u, v) = (u, u'), in the stable basis."""
        return evaluate_complex(self.coefficients, u, v, self.frequency)

    def degree_norms(self):
        """Largest value of each homogeneous part g_n on the unit circle of (u, u'/w), to
        within a factor sqrt(n + 1) (the l2 norm of its Fourier coefficients)."""
        return np.sqrt((np.abs(self.coefficients) ** 2).sum(axis=1))

    @classmethod
    def from_complex(cls, coefficients, frequency):
        """From complex-basis coefficients; the monomial form is derived."""
        c = np.array(coefficients, dtype=complex)
        g = complex_to_monomials(c, frequency)
        return cls(float(frequency), c.shape[0] - 1, c, g)
