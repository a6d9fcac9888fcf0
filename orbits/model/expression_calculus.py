"""Values and derivatives of expression graphs (:mod:`orbits.model.expressions`): the numpy
evaluation of a vector of expressions, and the symbolic derivative, the Jacobian and the
variational equations built from the same nodes.
"""

import math

import numpy as np

from .expressions import (Expr, const, dot, is_constant, offset_sum, power, power_value, select,
                          topological, var)


def two_sum(a, b):
    """``(s, e)`` with ``s = fl(a + b)`` and ``s + e = a + b`` exactly (Knuth)."""
    s = a + b
    z = s - a
    return s, (a - (s - z)) + (b - z)


def offset_sum_value(x, total, factors, offsets):
    """Value of :func:`~orbits.model.expressions.offset_sum` (numbers or arrays)."""
    acc = 0.0
    for f, (hi, lo) in zip(factors, offsets):
        s, e = two_sum(x, hi)
        acc = acc + (f * s + f * (e + lo))
    return acc


# --- evaluation ----------------------------------------------------------------------------

def powm1_value(s, u, alpha):
    """Value of :func:`~orbits.model.expressions.powm1` on numbers or arrays (its documented
    method)."""
    n = int(abs(2 * alpha))
    with np.errstate(all="ignore"):
        s = np.asarray(s, dtype=float)
        u = np.asarray(u, dtype=float)
        w = 1.0 + s
        coeffs = [math.comb(n, i) for i in range(n, 0, -1)]  # C(n, n) ... C(n, 1)
        poly = np.full_like(s, float(coeffs[0]))
        for c in coeffs[1:]:
            poly = c + s * poly
        q = power_value(w, n / 2.0)
        far = s * poly / (q + 1.0) if alpha > 0 else -s * poly / (q * (1.0 + q))
        near = power_value(u, alpha) - 1.0
        return np.where(s + 0.5 <= 0.0, near, far)


def evaluate(exprs, state, params=None):
    """Values of the expressions ``exprs`` at ``state`` (numpy, double precision).

    Parameters
    ----------
    exprs : sequence of Expr
    state : array_like, shape (n,) or (n, ...)
        ``state[i]`` is the value of ``var(i)`` (trailing axes evaluate many states at once).
    params : dict, optional
        Parameter values by name.

    Returns
    -------
    ndarray, shape (len(exprs),) + state.shape[1:]
    """
    state = np.asarray(state, dtype=float)
    params = params or {}
    shape = state.shape[1:]
    values = {}
    with np.errstate(all="ignore"):
        for node in topological(exprs):
            a = [values[id(x)] for x in node.args]
            op = node.op
            if op == "const":
                v = np.full(shape, node.value)
            elif op == "var":
                v = state[node.value]
            elif op == "param":
                v = np.full(shape, float(params[node.value]))
            elif op == "add":
                v = a[0] + a[1]
            elif op == "sub":
                v = a[0] - a[1]
            elif op == "mul":
                v = a[0] * a[1]
            elif op == "div":
                v = a[0] / a[1]
            elif op == "neg":
                v = -a[0]
            elif op == "sqrt":
                v = np.sqrt(a[0])
            elif op == "pow":
                v = power_value(a[0], node.value)
            elif op == "powm1":
                v = powm1_value(a[0], a[1], node.value)
            elif op == "select":
                v = np.where(a[0] <= 0.0, a[1], a[2])
            elif op == "offset_sum":
                v = offset_sum_value(a[0], a[1], a[2:], node.value)
            elif op == "dot":
                v = sum(sg * a[2 * i] * a[2 * i + 1] for i, sg in enumerate(node.value))
            else:
                raise ValueError(f"unknown operation {op!r}")
            values[id(node)] = np.asarray(v, dtype=float)
    return np.array([values[id(e)] for e in exprs])


# --- derivatives ---------------------------------------------------------------------------

def diff(expr, variable, _memo=None):
    """The derivative of ``expr`` with respect to ``variable`` (a ``var`` node or an index).

    Rules: the usual ones; ``d powm1(s, u; alpha) = alpha u^(alpha - 1) du`` (``u`` is
    ``1 + s``, so ``du = ds``; ``u`` is the O(1) form); ``d select(t, a, b) = select(t, da,
    db)`` (the two forms are one function).
    """
    v = variable if isinstance(variable, Expr) else var(variable)
    memo = {} if _memo is None else _memo
    for node in topological([expr]):
        if id(node) in memo:
            continue
        d = [memo[id(x)] for x in node.args]
        a = node.args
        op = node.op
        if op in ("const", "param"):
            r = const(0.0)
        elif op == "var":
            r = const(1.0 if node is v else 0.0)
        elif op == "add":
            r = d[0] + d[1]
        elif op == "sub":
            r = d[0] - d[1]
        elif op == "neg":
            r = -d[0]
        elif op == "mul":
            r = d[0] * a[1] + a[0] * d[1]
        elif op == "div":
            r = (d[0] - node * d[1]) / a[1] if not is_constant(d[1], 0.0) else d[0] / a[1]
        elif op == "sqrt":
            r = d[0] / (2.0 * node) if not is_constant(d[0], 0.0) else const(0.0)
        elif op == "pow":
            r = (node.value * power(a[0], node.value - 1.0)) * d[0] if not is_constant(d[0], 0.0) \
                else const(0.0)
        elif op == "powm1":
            r = (node.value * power(a[1], node.value - 1.0)) * d[1] if not is_constant(d[1], 0.0) \
                else const(0.0)
        elif op == "select":
            r = select(a[0], d[1], d[2])
        elif op == "dot":
            r = const(0.0)
            for i, sg in enumerate(node.value):
                term = d[2 * i] * a[2 * i + 1] + a[2 * i] * d[2 * i + 1]
                r = r + term if sg > 0 else r - term
        elif op == "offset_sum":
            # d sum_i f_i (x + c_i) = sum_i df_i (x + c_i) + A dx
            keep = [i for i, di in enumerate(d[2:]) if not is_constant(di, 0.0)]
            r = a[1] * d[0]
            if keep:
                r = offset_sum(a[0], [d[2 + i] for i in keep],
                               [node.value[i] for i in keep]) + r
        else:
            raise ValueError(f"unknown operation {op!r}")
        memo[id(node)] = r
    return memo[id(expr)]


def jacobian(exprs, n):
    """``J[i][j] = d exprs[i] / d var(j)`` for j < n (nested tuples of Expr)."""
    memos = [{} for _ in range(n)]
    return tuple(tuple(diff(e, j, memos[j]) for j in range(n)) for e in exprs)


def variational(exprs):
    """The field ``exprs`` (of the state ``var(0..n-1)``) followed by its variational
    equations ``Phi' = J Phi``, with ``Phi`` row-major in ``var(n .. n + n^2 - 1)``; ``J``
    from :func:`jacobian` (the same graph), each entry of ``J Phi`` one :func:`~orbits.model.expressions.dot`.

    Returns
    -------
    tuple of Expr, length n + n^2
    """
    n = len(exprs)
    jac = jacobian(exprs, n)
    phi = [[var(n + n * i + j) for j in range(n)] for i in range(n)]
    out = list(exprs)
    for i in range(n):
        for j in range(n):
            out.append(dot([(jac[i][m], phi[m][j], 1) for m in range(n)]))
    return tuple(out)
