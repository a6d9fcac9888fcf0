"""Truncated trivariate polynomials: the layout of the force expansion about L4.

A polynomial of total degree at most ``D`` in ``(xi, eta, zeta)`` is a dense cube ``c`` of shape
``(D + 1,) * 3`` with ``c[i, j, k]`` the coefficient of ``xi^i eta^j zeta^k`` (terms above total
degree D zero); on the plane z = 0 the zeta axis holds zeta^0 only, shape
``(D + 1, D + 1, 1)``.  Kept out of :mod:`orbits.series.polynomials` so that the bivariate
layout there stays the only thing that module knows.
"""

import numpy as np


def derivative(cube, axis, degree):
    """Partial derivative of a cube along ``axis``, returned as a cube of size degree + 1 (a
    shorter zeta axis, as on the plane z = 0, is kept as it is)."""
    n = cube.shape[axis]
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
