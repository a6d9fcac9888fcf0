"""Lindstedt-Poincare solution of a 1-DOF equation ``u'' = g(u, u')`` to any order.

The equation is ``u'' + w0^2 u = h(u, u')`` with ``h`` a polynomial of degrees 2..N (every
term, odd powers of ``u'`` included).  With ``tau = w t``::

    w^2 x'' + w0^2 x = h(x, w x'),     x = sum_{k=1}^N eps^k x_k(tau),   w = sum_k eps^k w_k,

and ``x_1 = cos tau``.  Collecting ``eps^K``::

    w0^2 (x_K'' + x_K) = h_K - sum_{j=1}^{K-1} W_j x_{K-j}'',     W = w^2 = sum_k eps^k W_k.

The ``cos tau`` part of the right side must vanish, which fixes ``W_{K-1}`` and so
``w_{K-1}``.  The ``sin tau`` part must vanish too, but there is no unknown left for it: it does
so by itself when the origin of the reduced equation is a centre, which the invariant
relations guarantee up to their degree.  Its value (``sine_residual``) therefore measures how
consistent the truncation is.  ``x_K`` (K >= 2) carries no first harmonic, so ``eps`` is exactly
the first-harmonic amplitude of ``x`` and the phase is fixed by ``x`` being pure cosine there.

Composition.  ``h`` is taken in the complex basis of :mod:`orbits.series.reduced`: with
``z = x - i (w x') / w0`` (so ``z_1 = e^(i tau)``), ``h_K`` is the eps^K coefficient of
``sum c[n, p] z^p conj(z)^(n-p)``, and the powers ``[z^p]_k`` are Cauchy products of the eps
series of z, all on ``2N + 2`` equally spaced samples of tau (every term of order K has
harmonics up to K only, so sampled products transformed back are exact).  One compiled
kernel does the recursion (generated LLVM code, :mod:`orbits.series.kernels`); it costs
O(N^4 m) with m = 2N + 2.

Conditioning (measured on the Earth-Moon long family).  In monomials ``x^i (w x')^j`` the
order-40 right side was the sum of terms 3e12 times larger than itself; in the complex basis
the cancellation left is that of composing two power series, ``g`` and ``z(eps)``, whose radii
(0.22 in |z|, 0.25 in eps) are close: the per-order relative sine residual is 1e-5 at K = 40,
and a random relative 1e-16 perturbation of g alone changes it by the same amount, so it is
the float64 rounding of g, amplified, and no rearrangement of this stage removes it.  It
reaches the orbit weighted by eps^K: see :meth:`LindstedtSeries.sine_defect`.
"""

from dataclasses import dataclass

import numpy as np

from . import kernels, reduced
from ..plumbing.checks import check_integer
from ..plumbing.errors import InputError


@dataclass(frozen=True)
class LindstedtSeries:
    """A Lindstedt-Poincare series ``x(tau; eps)``, ``w(eps)``.

    Attributes
    ----------
    order : int
        N: ``x`` is known to eps^N, ``w`` to eps^(N - 1) (``w_N`` needs g at degree N + 1).
    frequencies : ndarray (N + 1,)
        ``w_0 .. w_N`` with ``w_N = 0`` (unknown at this order); odd ones vanish to rounding.
    cos, sin : ndarray (N + 1, N + 1)
        ``x_k(tau) = sum_n cos[k, n] cos(n tau) + sin[k, n] sin(n tau)``; row 0 is zero.
    sine_residual : ndarray (N + 1,)
        The ``sin tau`` coefficient left in the order-K equation (entries 0 and 1 are zero).
    rhs_norms : ndarray (N + 1,)
        Norm of the Fourier coefficients of the order-K right-hand side, the scale against
        which ``sine_residual`` is measured.
    """

    order: int
    frequencies: np.ndarray
    cos: np.ndarray
    sin: np.ndarray
    sine_residual: np.ndarray
    rhs_norms: np.ndarray

    def relative_sine_residual(self):
        """max_K |sine_residual[K]| / rhs_norms[K]: zero on a true centre, up to rounding."""
        keep = self.rhs_norms > 0.0
        if not keep.any():
            return 0.0
        return float(np.max(np.abs(self.sine_residual[keep]) / self.rhs_norms[keep]))

    def sine_defect(self, amplitude):
        """Share of the amplitude that the sine-secular residual leaves in the orbit at eps.

        ``sum_K |sine_residual[K]| eps^(K - 1) / w0^2``: the unbalanced ``sin tau`` forcing of
        every order against the linear restoring force ``w0^2 eps``.  Unlike
        :meth:`relative_sine_residual` it weighs each order by eps^K as the orbit does: the
        per-order residual of a float64 g grows with K (rounding of g amplified by the
        composition, see the module docs) but reaches the orbit only near the radius.
        """
        eps = float(amplitude)
        k = np.arange(self.order + 1)
        with np.errstate(over="ignore", invalid="ignore"):
            total = np.sum(np.abs(self.sine_residual[2:]) * eps ** (k[2:] - 1.0))
        return float(total / self.frequencies[0] ** 2)

    def frequency(self, amplitude):
        """w(eps) = sum_k w_k eps^k (synodic angular frequency)."""
        return float(np.polynomial.polynomial.polyval(amplitude, self.frequencies))

    def coefficients_at(self, amplitude):
        """Fourier coefficients (cos, sin), each (N + 1,), of x(tau) at amplitude eps."""
        powers = float(amplitude) ** np.arange(self.order + 1)
        return powers @ self.cos, powers @ self.sin

    def evaluate(self, amplitude, tau):
        """x(tau) and dx/dtau at amplitude eps, for an array of phases tau (radians)."""
        c, s = self.coefficients_at(amplitude)
        n = np.arange(self.order + 1)
        arg = np.multiply.outer(np.asarray(tau, dtype=float), n)
        x = np.cos(arg) @ c + np.sin(arg) @ s
        dx = (np.cos(arg) @ (n * s)) - (np.sin(arg) @ (n * c))
        return x, dx

    def coefficient_norms(self):
        """sqrt(sum of squared Fourier coefficients) of each x_k, k = 0..N."""
        return np.sqrt((self.cos ** 2).sum(axis=1) + (self.sin ** 2).sum(axis=1))


def lindstedt_poincare(g, order):
    """Solve ``u'' = g(u, u')`` by Lindstedt-Poincare to ``order``.

    Parameters
    ----------
    g : ndarray (D + 1, D + 1)
        Polynomial coefficients, ``g[i, j]`` of ``u^i u'^j`` (layout of :mod:`orbits.series.polynomials`);
        ``g[1, 0] = -w0^2 < 0``, ``g[0, 1] = 0`` (no linear damping) and no constant term.
    order : int
        N >= 1, at most D.

    Returns
    -------
    LindstedtSeries

    Notes
    -----
    g is carried over to the complex basis of :mod:`orbits.series.reduced` first; a g built there
    already (the L4 relations) goes to :func:`lindstedt_series` directly and keeps its accuracy
    at high degree, where a monomial g has lost it.
    """
    n_ord = check_integer("order", order, 1, g.shape[0] - 1)
    if not g[1, 0] < 0.0:
        raise InputError(f"g[1, 0] = -w0^2 must be negative (a centre), got {g[1, 0]!r}")
    if g[0, 0] != 0.0 or abs(g[0, 1]) > 1e-12 * abs(g[1, 0]):
        raise InputError("g must have no constant term and no linear u' term")
    w0 = float(np.sqrt(-g[1, 0]))
    return lindstedt_series(reduced.monomials_to_complex(g, w0, n_ord), w0, n_ord)[0]


def lindstedt_series(coefficients, frequency, order, compose=()):
    """Lindstedt-Poincare series of a reduced equation given in the complex basis.

    Parameters
    ----------
    coefficients : ndarray (D + 1, D + 1), complex
        ``c[n, p]`` of ``z^p conj(z)^(n - p)``, ``z = u - i u' / w0`` (:mod:`orbits.series.reduced`);
        the degree-1 part is taken to be ``-w0^2 u`` whatever is stored there.
    frequency : float
        w0 > 0.
    order : int
        1 <= N <= D.
    compose : sequence of ndarray (D + 1, D + 1), complex
        Further polynomials P(u, u') in the same basis (e.g. the relations F1, F2) to expand
        along the solution: ``P(x(tau), w x'(tau)) = sum_k eps^k P_k(tau)`` to eps^N.

    Returns
    -------
    series : LindstedtSeries
    composed : list of (cos, sin)
        Per entry of ``compose``, (N + 1, N + 1) Fourier coefficients of ``P_k`` as in
        ``LindstedtSeries.cos/sin``.
    """
    n_ord = check_integer("order", order, 1, coefficients.shape[0] - 1)
    c = np.zeros((n_ord + 1, n_ord + 1), dtype=complex)
    c[:, :] = np.asarray(coefficients)[:n_ord + 1, :n_ord + 1]
    extra = np.zeros((len(compose), n_ord + 1, n_ord + 1), dtype=complex)
    for e, p in enumerate(compose):
        extra[e] = np.asarray(p)[:n_ord + 1, :n_ord + 1]
    # an overflow (a near-resonant or extreme case) is caught by the caller's finiteness check
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        w, cos_c, sin_c, sine_res, rhs_norms, ecos, esin = _kernel(c, float(frequency), n_ord,
                                                                   extra)
    series = LindstedtSeries(n_ord, w, cos_c, sin_c, sine_res, rhs_norms)
    return series, [(ecos[e], esin[e]) for e in range(len(compose))]


def _workspace(w0, n_ord, n_extra):
    """The arrays of the recursion to order ``n_ord``, order 1 set (numpy): ``(ct, st, x, dx,
    ddx, zp, w, wsq, cos_c, sin_c, sine_res, rhs_norms, real_work, acc)`` in the order the
    recursion takes them, and ``(ecos, esin)`` for ``n_extra`` compositions."""
    m, n1 = 2 * n_ord + 2, n_ord + 1
    arg = np.outer(2.0 * np.pi * np.arange(m) / m, np.arange(n1))
    ct, st = np.cos(arg), np.sin(arg)
    x, dx, ddx = np.zeros((n1, m)), np.zeros((n1, m)), np.zeros((n1, m))
    zp = np.zeros((n1, n1, m), dtype=complex)          # zp[p, k] = [z^p]_k on the samples
    zp[0, 0] = 1.0
    x[1], dx[1], ddx[1] = ct[:, 1], -st[:, 1], -ct[:, 1]
    zp[1, 1] = ct[:, 1] + 1j * st[:, 1]                # z_1 = x_1 - i y_1 / w0 = e^(i tau)
    w, wsq = np.zeros(n1), np.zeros(n1)
    w[0], wsq[0] = w0, w0 * w0
    cos_c, sin_c = np.zeros((n1, n1)), np.zeros((n1, n1))
    cos_c[1, 1] = 1.0
    sine_res, rhs_norms = np.zeros(n1), np.zeros(n1)
    real_work, acc = np.zeros((3, m)), np.zeros(m, dtype=complex)
    arrays = (ct, st, x, dx, ddx, zp, w, wsq, cos_c, sin_c, sine_res, rhs_norms, real_work, acc)
    return arrays, (np.zeros((n_extra, n1, n1)), np.zeros((n_extra, n1, n1)))


def _kernel(c, w0, n_ord, extra):
    """The recursion and the compositions (generated code, :mod:`orbits.series.kernels`) on
    the arrays of :func:`_workspace`."""
    arrays, (ecos, esin) = _workspace(w0, n_ord, extra.shape[0])
    ct, st, _, _, _, zp, w, _, cos_c, sin_c, sine_res, rhs_norms, real_work, acc = arrays
    n1, m = n_ord + 1, 2 * n_ord + 2
    recursion, expand = kernels.functions()[:2]
    recursion(c.ctypes.data, n1, w0, *(a.ctypes.data for a in arrays), n1, m)
    w[n_ord] = 0.0
    for e in range(extra.shape[0]):
        expand(extra[e].ctypes.data, n1, zp.ctypes.data, ct.ctypes.data, st.ctypes.data,
               ecos[e].ctypes.data, esin[e].ctypes.data, real_work.ctypes.data,
               acc.ctypes.data, n1, m)
    return w, cos_c, sin_c, sine_res, rhs_norms, ecos, esin

