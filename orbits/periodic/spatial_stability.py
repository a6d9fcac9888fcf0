"""Stability of spatial CR3BP periodic orbits from their 6x6 monodromy.

Stability from the reciprocal characteristic polynomial
------------------------------------------------------
The monodromy M of a periodic orbit of an autonomous Hamiltonian system with three degrees of
freedom is symplectic, so its characteristic polynomial is reciprocal::

    p(l) = l^6 - a l^5 + b l^4 - c l^3 + b l^2 - a l + 1,

``a = tr M``, ``b = sum of the principal 2x2 minors = (tr(M)^2 - tr(M^2)) / 2``.  The flow
direction and the family (Jacobi) direction give the trivial factor ``(l - 1)^2``, and the two
nontrivial pairs ``l_k, 1/l_k`` the factors ``l^2 - s_k l + 1`` with ``s_k = l_k + 1/l_k``.
Expanding the product and comparing coefficients: the eigenvalues are {1, 1, l1, 1/l1, l2,
1/l2}, grouped in three pairs of product 1 and sums 2, s1, s2, so::

    a = 2 + s1 + s2,
    b = (1 + 1 + 1) + 2 s1 + 2 s2 + s1 s2        (within the pairs, then across them),

hence ``s1 + s2 = a - 2`` and ``s1 s2 = b - 2 a + 1``: s1, s2 are the roots of
``s^2 - (a - 2) s + (b - 2 a + 1) = 0`` and the stability indices are ``nu_k = s_k / 2``
(``|nu| < 1``: the pair ``exp(+-i theta)`` with ``cos theta = nu`` on the unit circle).  Like
the planar ``(tr M - 2) / 2`` this uses traces only, not the eigenvalues of the Jordan block at
1, whose computed values carry errors of order sqrt(machine precision).  A negative
discriminant is a complex quadruplet (Krein collision): the indices are complex conjugates.

Which pair is which
-------------------
For a planar orbit (z = vz = 0) M is block diagonal: the (x, y, vx, vy) block and the (z, vz)
block.  In general the invariant plane of pair k is the null space of ``M^2 - s_k M + I``; its
out-of-plane content is the share of an orthonormal basis of it in the (z, vz) components (1
for the out-of-plane pair of a planar orbit, 0 for the in-plane one).  The pair with content
above 1/2 is called out-of-plane when the other is below 1/2; otherwise (a vertical orbit far
from the plane) the split is not defined and those two fields are NaN.

When the coupling blocks vanish (a planar orbit: below :data:`DECOUPLED_TOLERANCE`, which covers
the rounding noise of order 1e-23 in z that a 6-state continuation leaves on a planar family),
the indices are taken from the blocks themselves: ``(tr M_xy - 2) / 2`` (the 4x4 block holds the
trivial pair and the in-plane pair) and ``tr M_z / 2``.  The quadratic loses both when they are
near the same value: its discriminant ``(s1 - s2)^2 / 4`` is a difference of O(1) numbers, so
``s1 - s2`` carries an error of order sqrt(machine precision) (Sun-Jupiter short family near
its end: 0.9999996662 twice for 0.9999997618 and 0.9999995706).
"""

from dataclasses import dataclass
import math

import numpy as np

from ..plumbing import checks
from ..plumbing.errors import InputError
from ..plumbing.results import Result, array_field

#: Out-of-plane components of a 6-state.
OUT_OF_PLANE = (2, 5)
#: In-plane components of a 6-state.
IN_PLANE = (0, 1, 3, 4)
#: A discriminant of the index quadratic within this (relative to a^2) is rounding: a double pair.
DOUBLE_PAIR_TOLERANCE = 1e-12
#: The coupling blocks of M count as zero below this times 1 / max(1, max |M|): ignoring them
#: then moves an index by at most about this much.
DECOUPLED_TOLERANCE = 1e-14


@dataclass(frozen=True)
class SpatialStability(Result):
    """Stability of a spatial periodic orbit from its 6x6 monodromy.

    Attributes
    ----------
    indices : ndarray (2,)
        The two nontrivial stability indices ``nu_k = (l_k + 1/l_k) / 2``, ascending (real
        parts for a complex quadruplet).
    complex_quadruplet : bool
        The indices are complex conjugates (``indices`` holds the real part, ``imaginary`` the
        imaginary part): four multipliers off the unit circle and off the real axis.
    imaginary : float
        Imaginary part of the indices (0 unless ``complex_quadruplet``).
    multipliers : ndarray (4,) complex
        ``nu_k +- sqrt(nu_k^2 - 1)`` for k = 1, 2.
    out_of_plane_content : ndarray (2,)
        Share of each pair's invariant plane in the (z, vz) components, in [0, 1].
    in_plane_index, out_of_plane_index : float
        The indices of the in-plane and out-of-plane pair when one pair's content is above 1/2
        and the other's below; NaN otherwise.
    trace, second_invariant : float
        ``a = tr M`` and ``b = (tr(M)^2 - tr(M^2)) / 2``.
    stable : bool
        Both indices real with ``|nu| <= 1``.
    """

    indices: np.ndarray
    complex_quadruplet: bool
    imaginary: float
    multipliers: np.ndarray = array_field(complex)
    out_of_plane_content: np.ndarray
    in_plane_index: float
    out_of_plane_index: float
    trace: float
    second_invariant: float
    stable: bool


def index_pair(trace, second_invariant):
    """Roots ``nu_1 <= nu_2`` (complex conjugates if the discriminant is negative) of
    ``4 nu^2 - 2 (a - 2) nu + (b - 2 a + 1) = 0``: the nontrivial stability indices."""
    a, b = trace, second_invariant
    half_sum = 0.5 * (a - 2.0)           # s1 + s2 = a - 2
    product = b - 2.0 * a + 1.0          # s1 s2
    disc = half_sum * half_sum - product  # (s1 - s2)^2 / 4
    if abs(disc) <= DOUBLE_PAIR_TOLERANCE * max(1.0, a * a):
        disc = 0.0
    if disc >= 0.0:
        root = math.sqrt(disc)
        # the larger-magnitude root first, the other from the product (no cancellation)
        big = half_sum + math.copysign(root, half_sum) if half_sum else root
        small = product / big if big else -big
        s = sorted([big, small])
        return np.array([0.5 * s[0], 0.5 * s[1]]), 0.0
    return np.array([0.5 * half_sum] * 2), 0.5 * math.sqrt(-disc)


def _content(monodromy, s):
    """Out-of-plane share of the null space of ``M^2 - s M + I`` (two smallest singular
    directions)."""
    m = monodromy
    q = m @ m - s * m + np.eye(6)
    basis = np.linalg.svd(q)[2][-2:]
    return float(np.sum(np.abs(basis[:, OUT_OF_PLANE]) ** 2) / 2.0)


def decoupled_indices(monodromy):
    """(in-plane, out-of-plane) index from the diagonal blocks of a monodromy whose coupling
    blocks vanish (below :data:`DECOUPLED_TOLERANCE`), else None."""
    m = monodromy
    coupling = max(np.max(np.abs(m[np.ix_(IN_PLANE, OUT_OF_PLANE)])),
                   np.max(np.abs(m[np.ix_(OUT_OF_PLANE, IN_PLANE)])))
    if coupling > DECOUPLED_TOLERANCE / max(1.0, float(np.max(np.abs(m)))):
        return None
    return (0.5 * (float(np.trace(m[np.ix_(IN_PLANE, IN_PLANE)])) - 2.0),
            0.5 * float(np.trace(m[np.ix_(OUT_OF_PLANE, OUT_OF_PLANE)])))


def spatial_stability(monodromy):
    """Both nontrivial stability indices of a 6x6 monodromy, classified and with multipliers.

    Parameters
    ----------
    monodromy : array_like (6, 6)
        State transition matrix over one period (synodic frame).

    Returns
    -------
    SpatialStability
    """
    m = checks.check_finite("monodromy", monodromy)
    if m.shape != (6, 6):
        raise InputError(f"monodromy must be a 6x6 matrix, got shape {m.shape}")
    a = float(np.trace(m))
    b = 0.5 * (a * a - float(np.trace(m @ m)))
    split = decoupled_indices(m)
    if split is not None:  # a planar orbit: each block's own index (see the module docstring)
        nu, imag = np.sort(split), 0.0
    else:
        nu, imag = index_pair(a, b)
    if imag:
        values = np.array([complex(nu[0], imag), complex(nu[0], -imag)])
    else:
        values = nu.astype(complex)
    roots = np.sqrt(values * values - 1.0)
    multipliers = np.concatenate([[v + r, v - r] for v, r in zip(values, roots)])
    if split is not None:
        content = np.array([0.0, 1.0]) if split[1] >= split[0] else np.array([1.0, 0.0])
    elif imag:
        content = np.full(2, math.nan)
    else:
        content = np.array([_content(m, 2.0 * v.real) for v in values])
    in_plane = out_plane = math.nan
    if split is not None:
        in_plane, out_plane = split
    elif not imag and np.ptp(content) > 0.0 and min(content) < 0.5 < max(content):
        k = int(np.argmax(content))
        out_plane, in_plane = float(nu[k]), float(nu[1 - k])
    stable = (not imag) and bool(np.all(np.abs(nu) <= 1.0))
    return SpatialStability(nu, bool(imag), float(imag), multipliers, content, in_plane,
                            out_plane, a, b, stable)
