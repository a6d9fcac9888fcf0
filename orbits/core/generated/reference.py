"""The numpy reference evaluator of a Taylor program (:func:`~.decomposition.program`): every
instruction on a vector of states, in the program's order, the fused multiply-add emulated
exactly (:func:`fma`), so that its coefficients are bit-identical to the generated code's.
"""

import math
from fractions import Fraction

import numpy as np

from .decomposition import program


def _fma_exact(a, b, c):
    """One correctly rounded a * b + c by exact rational arithmetic (any finite inputs)."""
    if math.isfinite(a) and math.isfinite(b) and math.isfinite(c):
        try:
            return float(Fraction(a) * Fraction(b) + Fraction(c))
        except OverflowError:
            return a * b + c  # overflows either way
    return a * b + c


_SPLIT = 134217729.0  # 2^27 + 1 (Veltkamp)


def fma(a, b, c):
    """``a * b + c`` rounded once (IEEE fused multiply-add), elementwise on arrays.

    Method: the product exactly as ``uh + ul`` (Dekker), ``c + uh = th + tl`` exactly
    (TwoSum), then ``RN(th + RO(tl + ul))`` with RO rounding to odd (Boldo & Melquiond, IEEE
    Trans. Comput. 57, 2008): correctly rounded.  Elements where the error-free steps could
    underflow or overflow (or are not finite) are done in exact rational arithmetic.
    """
    a, b, c = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float),
                                  np.asarray(c, float))
    with np.errstate(all="ignore"):
        uh = a * b
        t = _SPLIT * a
        ah = t - (t - a)
        al = a - ah
        t = _SPLIT * b
        bh = t - (t - b)
        bl = b - bh
        ul = ((ah * bh - uh) + ah * bl + al * bh) + al * bl
        th = c + uh
        z = th - c
        tl = (c - (th - z)) + (uh - z)
        v = tl + ul
        z = v - tl
        e = (tl - (v - z)) + (ul - z)  # tl + ul = v + e exactly
        even = (v.view(np.int64) & 1) == 0
        bump = (e != 0.0) & even
        v = np.where(bump, np.nextafter(v, np.where(e > 0, np.inf, -np.inf)), v)
        out = th + v
        big = np.maximum(np.maximum(np.abs(a), np.abs(b)), np.abs(c))
        tiny = np.minimum(np.abs(uh), np.abs(c))
        bad = ~np.isfinite(out) | (big > 2.0 ** 995) | ((tiny < 2.0 ** -960) & (uh != 0))
    if bad.any():
        out = np.array(out)
        for i in zip(*np.nonzero(bad)):
            out[i] = _fma_exact(float(a[i]), float(b[i]), float(c[i]))
    return out


def run_program(code, X, params):
    """Evaluate a program of :func:`program` with numpy (the reference for the generated code).

    Parameters
    ----------
    code : list of tuple
    X : ndarray, shape (n, p + 1, m)
        Column 0 holds m states; columns 1..p are filled.
    params : ndarray, shape (n_params, m)
    """
    vals = [None] * len(code)
    with np.errstate(all="ignore"):
        for i, ins in enumerate(code):
            kind = ins[0]
            if kind == "mul":
                vals[i] = vals[ins[1]] * vals[ins[2]]
            elif kind == "fma":
                vals[i] = fma(vals[ins[1]], vals[ins[2]], vals[ins[3]])
            elif kind == "add":
                vals[i] = vals[ins[1]] + vals[ins[2]]
            elif kind == "sub":
                vals[i] = vals[ins[1]] - vals[ins[2]]
            elif kind == "div":
                vals[i] = vals[ins[1]] / vals[ins[2]]
            elif kind == "neg":
                vals[i] = -vals[ins[1]]
            elif kind == "const":
                vals[i] = np.full(X.shape[2], ins[1])
            elif kind == "load":
                vals[i] = X[ins[1], 0].copy()
            elif kind == "param":
                vals[i] = params[ins[1]].copy()
            elif kind == "sqrt":
                vals[i] = np.sqrt(vals[ins[1]])
            elif kind == "pow":
                vals[i] = np.power(vals[ins[1]], vals[ins[2]])
            elif kind == "select":
                vals[i] = np.where(vals[ins[1]] <= 0.0, vals[ins[2]], vals[ins[3]])
            elif kind == "store":
                X[ins[1], ins[2]] = vals[ins[3]]
            else:
                raise ValueError(f"unknown instruction {kind!r}")
    return X


def taylor_coefficients(dec, x0, p, params=(), looped=False):
    """Normalised Taylor coefficients ``X[i, k] = x_i^(k) / k!`` to order ``p`` of the solution
    through ``x0``, by the reference evaluator: of the straight-line kernel, or with
    ``looped`` of the looped one (one chain per sum, :func:`~.decomposition.program`).

    Parameters
    ----------
    dec : Decomposition
    x0 : array_like, shape (n,) or (n, m)
    p : int
    params : array_like, shape (n_params,) or (n_params, m)

    Returns
    -------
    ndarray, shape (n, p + 1) or (n, p + 1, m)
    """
    x0 = np.asarray(x0, dtype=float)
    single = x0.ndim == 1
    x0 = x0.reshape(dec.n, -1)
    m = x0.shape[1]
    par = np.asarray(params, dtype=float).reshape(len(dec.params), -1)
    par = np.broadcast_to(par, (len(dec.params), m))
    X = np.zeros((dec.n, p + 1, m))
    X[:, 0] = x0
    run_program(program(dec, p, split=not looped), X, par)
    return X[:, :, 0] if single else X
