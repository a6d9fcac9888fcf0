"""Truncated trivariate polynomials and composition with bivariate ones.

A polynomial of total degree at most ``D`` in ``(xi, eta, zeta)`` is a dense cube ``c`` of shape
``(D + 1,) * 3`` with ``c[i, j, k]`` the coefficient of ``xi^i eta^j zeta^k`` (terms above total
degree D zero).  :func:`powers` and :func:`compose` evaluate ``N(P1(s, v), P2(s, v), s)`` as a
bivariate polynomial in the layout of :mod:`orbits.series.polynomials`, for ``P1, P2`` starting at
degree 2 (the in-plane relations of the vertical family).  Kept out of :mod:`orbits.series.polynomials`
so that the bivariate layout there stays the only thing that module knows.
"""

import numba
import numpy as np


def derivative(cube, axis, degree):
    """Partial derivative of a cube along ``axis``, returned as a cube of size degree + 1."""
    n = cube.shape[0]
    idx = [slice(None)] * 3
    idx[axis] = slice(1, None)
    out = np.zeros_like(cube)
    dst = [slice(None)] * 3
    dst[axis] = slice(0, -1)
    shape = [1, 1, 1]
    shape[axis] = n - 1
    out[tuple(dst)] = cube[tuple(idx)] * np.arange(1, n, dtype=float).reshape(shape)
    return fit(out, degree)


def truncate(cube, degree):
    """Drop the terms of total degree above ``degree`` of a cube."""
    i, j, k = np.indices(cube.shape)
    return np.where(i + j + k <= degree, cube, 0.0)


def fit(cube, degree):
    """The cube truncated (or cut) to total degree ``degree``, size ``degree + 1``."""
    return truncate(cube[:degree + 1, :degree + 1, :degree + 1], degree)


def evaluate(cube, xi, eta, zeta):
    """Value of a trivariate polynomial at points (arrays broadcast together)."""
    return np.polynomial.polynomial.polyval3d(xi, eta, zeta, cube)



@numba.njit(cache=True)
def powers(p1, p2, degree):
    """``P1^a P2^b`` truncated at ``degree``, for ``2 (a + b) <= degree``.

    P1 and P2 start at degree 2, so higher powers do not reach ``degree``.
    """
    n = p1.shape[0]
    top = degree // 2
    out = np.zeros((top + 1, top + 1, n, n))
    out[0, 0, 0, 0] = 1.0
    for a in range(top + 1):
        for b in range(top + 1 - a):
            if a == 0 and b == 0:
                continue
            src, f = (out[a - 1, b], p1) if b == 0 else (out[a, b - 1], p2)
            for i1 in range(n):
                for j1 in range(n - i1):
                    c = src[i1, j1]
                    if c == 0.0:
                        continue
                    rem = degree - i1 - j1
                    for i2 in range(rem + 1):
                        for j2 in range(rem - i2 + 1):
                            out[a, b, i1 + i2, j1 + j2] += c * f[i2, j2]
    return out


@numba.njit(cache=True)
def compose(cube, powers, degree):
    """``N(P1, P2, s)`` truncated at ``degree`` from the cube of N and the powers of P1, P2."""
    n = powers.shape[2]
    top = powers.shape[0] - 1
    out = np.zeros((n, n))
    m = cube.shape[0]
    for a in range(min(top, m - 1) + 1):
        for b in range(min(top - a, m - 1 - a) + 1):
            for k in range(m - a - b):
                c = cube[a, b, k]
                if c == 0.0 or 2 * (a + b) + k > degree:
                    continue
                q = powers[a, b]
                for i in range(degree - k + 1):
                    for j in range(degree - k - i + 1):
                        out[i + k, j] += c * q[i, j]
    return out
