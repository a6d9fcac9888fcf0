"""Truncated bivariate polynomials on dense coefficient arrays.

A polynomial of total degree at most ``D`` in two variables ``(x, y)`` is a float array ``c`` of
shape ``(D + 1, D + 1)`` with ``c[i, j]`` the coefficient of ``x**i * y**j``; entries with
``i + j > D`` are zero.  Every operation truncates at a total degree and returns a new array of
the same shape.  This is the one place in the package that knows the layout.
"""

import numba
import numpy as np


def zeros(degree):
    """The zero polynomial of maximum total degree ``degree``."""
    return np.zeros((degree + 1, degree + 1))


def total_degree(shape_or_array):
    """Maximum total degree that an array of this shape can hold."""
    shape = getattr(shape_or_array, "shape", shape_or_array)
    return shape[0] - 1


@numba.njit(cache=True)
def _multiply(a, b, degree):
    out = np.zeros_like(a)
    n = a.shape[0]
    for i1 in range(n):
        for j1 in range(n - i1):
            c = a[i1, j1]
            if c == 0.0:
                continue
            rem = degree - i1 - j1
            if rem < 0:
                continue
            for i2 in range(rem + 1):
                for j2 in range(rem - i2 + 1):
                    out[i1 + i2, j1 + j2] += c * b[i2, j2]
    return out


def multiply(a, b, degree=None):
    """Product ``a * b`` truncated at total degree ``degree`` (default: the arrays' capacity)."""
    if degree is None:
        degree = total_degree(a)
    return _multiply(a, b, min(degree, total_degree(a)))


def truncate(a, degree):
    """Drop the terms of total degree above ``degree``."""
    i, j = np.indices(a.shape)
    return np.where(i + j <= degree, a, 0.0)


def derivative(a, variable):
    """Partial derivative with respect to ``x`` (variable 0) or ``y`` (variable 1)."""
    out = np.zeros_like(a)
    n = a.shape[0]
    k = np.arange(1, n, dtype=float)
    if variable == 0:
        out[:-1, :] = a[1:, :] * k[:, None]
    else:
        out[:, :-1] = a[:, 1:] * k[None, :]
    return out


def evaluate(a, x, y):
    """Value of the polynomial at points ``(x, y)`` (arrays broadcast together)."""
    return np.polynomial.polynomial.polyval2d(x, y, a)


def monomials(degree):
    """The exponent pairs ``(i, j)`` with ``i + j == degree``, ``i`` descending."""
    return [(degree - j, j) for j in range(degree + 1)]
