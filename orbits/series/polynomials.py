"""Truncated bivariate polynomials on dense coefficient arrays.

A polynomial of total degree at most ``D`` in two variables ``(x, y)`` is a float array ``c`` of
shape ``(D + 1, D + 1)`` with ``c[i, j]`` the coefficient of ``x**i * y**j``; entries with
``i + j > D`` are zero.  Every operation truncates at a total degree and returns a new array of
the same shape.  This is the one place in the package that knows the layout.
"""

import numpy as np

from . import kernels


def zeros(degree):
    """The zero polynomial of maximum total degree ``degree``."""
    return np.zeros((degree + 1, degree + 1))


def total_degree(shape_or_array):
    """Maximum total degree that an array of this shape can hold."""
    shape = getattr(shape_or_array, "shape", shape_or_array)
    return shape[0] - 1



def multiply(a, b, degree=None):
    """Product ``a * b`` truncated at total degree ``degree`` (default: the arrays' capacity)."""
    if degree is None:
        degree = total_degree(a)
    a = np.ascontiguousarray(a, dtype=float)
    b = np.ascontiguousarray(b, dtype=float)
    out = np.zeros_like(a)
    kernels.functions()[3](a.ctypes.data, b.ctypes.data, out.ctypes.data, a.shape[0],
                           b.shape[1], min(degree, total_degree(a)))
    return out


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
