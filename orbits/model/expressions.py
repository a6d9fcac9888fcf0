"""Equations of motion as data: a small expression graph (its values and derivatives are
:mod:`orbits.model.expression_calculus`).

An expression is an :class:`Expr` node: a constant (a double), a state variable (by index), a
parameter (by name), or an operation on other nodes.  Nodes are hash-consed: building the
same operation on the same arguments twice returns the same object, so a field written out
naturally (``E * dx + 0.5 * (E1 - E2)``) shares its common subexpressions, and equality of
nodes is identity.  The arithmetic operators build nodes; a few rules simplify while building
(constants folded in double precision, ``x + 0``, ``x * 1``, ``x * 0``, ``--x``, ``x + x``
-> ``2 x``), none of which changes the double-precision value of a finite result.

Operations (``op`` of a node) and their meaning:

* ``const`` (``value`` a float), ``var`` (``value`` the index in the state vector), ``param``
  (``value`` the name);
* ``add``, ``sub``, ``mul``, ``div``, ``neg``;
* ``pow`` (``value`` the constant exponent alpha), ``sqrt``;
* ``powm1(s, u; alpha)`` = ``u^alpha - 1`` where ``u = 1 + s`` (both are given; see below);
* ``select(t, a, b)`` = ``a`` where ``t <= 0``, else ``b``, for ``a`` and ``b`` two
  evaluations of one function that round well on either side of ``t = 0``;
* ``offset_sum(x, A, f_1..f_m; c_1..c_m)`` = ``sum_i f_i (x + c_i)`` with ``A = sum_i f_i``
  and double-double constants ``c_i`` (see :func:`offset_sum`);
* ``dot(a_1, b_1, ..., a_m, b_m; s_1..s_m)`` = ``sum_i s_i a_i b_i``, signs ``s_i = +-1``
  (see :func:`dot`).

Why ``powm1`` is elementary.  Centred on a point at unit distance from a mass, the inverse
cube ``r^-3`` of the distance is ``1 + O(|d|)``; the field needs ``r^-3 - 1``, which computed
as ``1 / (u sqrt(u)) - 1`` from ``u = r^2`` rounded to ulp(1) carries an absolute error of
~2e-16 whatever |d|.  Given ``s = r^2 - 1`` (accurate relative to |d|), ``powm1`` evaluates
``(1 + s)^alpha - 1`` by an exact rational rearrangement without cancellation (see
:func:`powm1`); close to the mass (``s <= -1/2``) ``1 + s`` cancels instead and the value
comes from ``u``, an evaluation of ``r^2`` accurate there.  Its Taylor coefficients are those
of ``u^alpha`` (past the zeroth), so it is an elementary operation of the Taylor
decomposition (:mod:`orbits.core.generated.decomposition`) with the power's recurrence.

Why ``offset_sum`` is elementary.  A force ``sum_i f_i D_i`` with offsets ``D_i = x + c_i``
(body minus primary ``i``) is evaluated at a point where ``x + c_i`` is O(1) and rounds to an
absolute error ~5e-17 (a bias, the same at every evaluation), or where ``x + c_i`` nearly
cancels (close to primary ``i``, where the split form ``A x + sum_i c_i f_i`` cancels
instead).  Here ``x_0 + c_i`` is kept as a double-double, so one form is accurate in both
places: past the zeroth coefficient ``D_i`` is ``x`` for every ``i``, so the Taylor
coefficients are ``sum_{j<k} A_j x_{k-j} + sum_i f_{i,k} (x_0 + c_i)``, one Cauchy product
for all the ``f_i``.

Why ``dot``: the rows of the variational equations are sums of products; as one node their
Taylor coefficients are one chain of fused multiply-adds instead of a Cauchy product per term
and the additions between them (fewer operations and roundings).

Why ``select``: the same function may need two forms, each accurate on one side of a
threshold; the decomposition chooses the form once per Taylor step, from the zeroth
coefficient of ``t``.
"""

import itertools
import math
import weakref
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np


_TABLE = weakref.WeakValueDictionary()
_SERIAL = itertools.count()


@dataclass(frozen=True, eq=False)
class Expr:
    """A node of the expression graph (build it with the functions of this module or the
    arithmetic operators; equal nodes are the same object).

    Attributes
    ----------
    op : str
        The operation (module notes).
    args : tuple of Expr
        Its operands.
    value : float, int, str or None
        The constant, the variable index, the parameter name or the exponent.
    serial : int
        Creation order (a canonical order of the operands of ``add`` and ``mul``).
    """

    op: str
    args: tuple = ()
    value: object = None
    serial: int = field(default=0, compare=False, repr=False)

    def __add__(self, other):
        return add(self, other)

    def __radd__(self, other):
        return add(other, self)

    def __sub__(self, other):
        return sub(self, other)

    def __rsub__(self, other):
        return sub(other, self)

    def __mul__(self, other):
        return mul(self, other)

    def __rmul__(self, other):
        return mul(other, self)

    def __truediv__(self, other):
        return div(self, other)

    def __rtruediv__(self, other):
        return div(other, self)

    def __neg__(self):
        return neg(self)

    def __pos__(self):
        return self

    def __pow__(self, exponent):
        return power(self, exponent)

    def __repr__(self):
        return to_string(self)


def _key(value):
    """A hashable key that tells -0.0 from 0.0."""
    if isinstance(value, float):
        return float.hex(value)
    if isinstance(value, tuple):
        return tuple(_key(v) for v in value)
    return value


def _node(op, args=(), value=None):
    key = (op, args, _key(value))
    node = _TABLE.get(key)
    if node is None:
        node = Expr(op, args, value, next(_SERIAL))
        _TABLE[key] = node
    return node


def as_expr(x):
    """``x`` itself if it is an :class:`Expr`, else the constant ``float(x)``."""
    return x if isinstance(x, Expr) else const(x)


def const(value):
    """The constant ``value`` (a double)."""
    return _node("const", (), float(value))


def var(index):
    """State variable number ``index``."""
    return _node("var", (), int(index))


def param(name):
    """The parameter ``name`` (constant in time, given at evaluation)."""
    return _node("param", (), str(name))


def is_constant(x, v):
    return x.op == "const" and x.value == v


def _ordered(a, b):
    return (a, b) if a.serial <= b.serial else (b, a)


def add(a, b):
    """``a + b``."""
    a, b = as_expr(a), as_expr(b)
    if a.op == "const" and b.op == "const":
        return const(a.value + b.value)
    if is_constant(a, 0.0):
        return b
    if is_constant(b, 0.0):
        return a
    if a is b:
        return mul(2.0, a)
    if b.op == "neg":
        return sub(a, b.args[0])
    if a.op == "neg":
        return sub(b, a.args[0])
    return _node("add", _ordered(a, b))


def sub(a, b):
    """``a - b``."""
    a, b = as_expr(a), as_expr(b)
    if a.op == "const" and b.op == "const":
        return const(a.value - b.value)
    if is_constant(b, 0.0):
        return a
    if is_constant(a, 0.0):
        return neg(b)
    if a is b:
        return const(0.0)
    if b.op == "neg":
        return add(a, b.args[0])
    return _node("sub", (a, b))


def mul(a, b):
    """``a * b`` (``x * 0`` is 0: the graph describes finite fields)."""
    a, b = as_expr(a), as_expr(b)
    if a.op == "const" and b.op == "const":
        return const(a.value * b.value)
    if b.op == "const":
        a, b = b, a
    if a.op == "const":
        if a.value == 0.0:
            return const(0.0)
        if a.value == 1.0:
            return b
        if a.value == -1.0:
            return neg(b)
        if b.op == "neg":
            return mul(-a.value, b.args[0])
        return _node("mul", (a, b))
    if a.op == "neg" and b.op == "neg":
        return mul(a.args[0], b.args[0])
    if a.op == "neg":
        return neg(mul(a.args[0], b))
    if b.op == "neg":
        return neg(mul(a, b.args[0]))
    return _node("mul", _ordered(a, b))


def div(a, b):
    """``a / b``."""
    a, b = as_expr(a), as_expr(b)
    if a.op == "const" and b.op == "const":
        return const(a.value / b.value)
    if is_constant(b, 1.0):
        return a
    if is_constant(a, 0.0):
        return const(0.0)
    return _node("div", (a, b))


def neg(a):
    """``-a``."""
    a = as_expr(a)
    if a.op == "const":
        return const(-a.value)
    if a.op == "neg":
        return a.args[0]
    return _node("neg", (a,))


def sqrt(a):
    """``sqrt(a)``."""
    a = as_expr(a)
    if a.op == "const":
        return const(math.sqrt(a.value))
    return _node("sqrt", (a,))


def power(a, exponent):
    """``a ** exponent`` for a constant exponent (a number or a Fraction; rational exponents
    with a denominator 2 evaluate through sqrt, others through ``pow``)."""
    a = as_expr(a)
    alpha = float(Fraction(exponent)) if isinstance(exponent, Fraction) else float(exponent)
    if alpha == 1.0:
        return a
    if alpha == 0.0:
        return const(1.0)
    if alpha == 0.5:
        return sqrt(a)
    if a.op == "const":
        return const(power_value(a.value, alpha))
    return _node("pow", (a,), alpha)


def powm1(s, u, alpha):
    """``(1 + s)^alpha - 1``, with ``u`` an evaluation of ``1 + s`` that is accurate where
    ``s <= -1/2`` (module notes).  ``2 alpha`` must be a nonzero integer.

    Method: with ``n = |2 alpha|``, ``u^n - 1 = s P(s)``, ``P(s) = sum_{i=1..n} C(n, i)
    s^(i-1)`` (Horner), ``q = u^(n/2)`` from ``u = 1 + s``; then ``u^alpha - 1 = s P / (q +
    1)`` for alpha > 0 and ``-s P / (q (1 + q))`` for alpha < 0: relative accuracy a few ulp
    for every ``s > -1/2``.  For ``s <= -1/2``: ``u^alpha - 1`` directly from the given ``u``.
    """
    s, u = as_expr(s), as_expr(u)
    alpha = float(alpha)
    if not (2 * alpha).is_integer() or alpha == 0.0:
        raise ValueError("powm1 needs 2 alpha a nonzero integer")
    return _node("powm1", (s, u), alpha)


def select(t, a, b):
    """``a`` where ``t <= 0``, else ``b`` (``a`` and ``b`` two forms of one function)."""
    t, a, b = as_expr(t), as_expr(a), as_expr(b)
    if a is b:
        return a
    return _node("select", (t, a, b))


def _dd(c):
    """A constant as a double-double (hi, lo): a float or a pair."""
    if isinstance(c, tuple):
        return float(c[0]), float(c[1])
    return float(c), 0.0


def offset_sum(x, factors, offsets):
    """``sum_i factors[i] * (x + offsets[i])``, ``x + offsets[i]`` formed exactly at the
    zeroth Taylor coefficient (module notes).

    Parameters
    ----------
    x : Expr
    factors : sequence of Expr
    offsets : sequence of float or (hi, lo)
        Double-double constants, one per factor.
    """
    x = as_expr(x)
    factors = tuple(as_expr(f) for f in factors)
    total = factors[0]
    for f in factors[1:]:
        total = total + f
    return _node("offset_sum", (x, total) + factors, tuple(_dd(c) for c in offsets))


def dot(pairs):
    """``sum_i s_i a_i b_i`` for ``pairs = [(a_i, b_i, s_i)]`` (``s_i = +-1``): one node, so
    that its Taylor coefficients are one chain of fused multiply-adds (the rows of the
    variational equations, ``sum_m J_im Phi_mj``).  Zero factors are dropped, a negated
    factor's sign moves into ``s_i``, and a single ``(1, b, +1)`` is ``b``."""
    terms = []
    for a, b, sign in pairs:
        a, b = as_expr(a), as_expr(b)
        for x in (a, b):
            if x.op == "neg":
                sign = -sign
        a = a.args[0] if a.op == "neg" else a
        b = b.args[0] if b.op == "neg" else b
        if is_constant(a, 0.0) or is_constant(b, 0.0):
            continue
        if b.op == "const":
            a, b = b, a
        terms.append((a, b, 1 if sign > 0 else -1))
    if not terms:
        return const(0.0)
    if len(terms) == 1:
        a, b, sign = terms[0]
        r = mul(a, b)
        return r if sign > 0 else neg(r)
    args = tuple(x for a, b, _ in terms for x in (a, b))
    return _node("dot", args, tuple(sg for _, _, sg in terms))


def power_value(x, alpha):
    """``x ** alpha``; exponents with 2 alpha an integer by products and one sqrt (what the
    generated code does, so both round alike)."""
    if (2 * alpha).is_integer():
        n = int(abs(2 * alpha))
        q = integer_power(x, n // 2)
        if n % 2:
            q = np.sqrt(x) if q is None else q * np.sqrt(x)
        return 1.0 / q if alpha < 0 else q
    return np.power(x, alpha)


def integer_power(x, m):
    """x^m (m >= 0) by left-to-right products; None for m = 0 (the caller's empty product)."""
    q = None
    for _ in range(m):
        q = x if q is None else q * x
    return q


def topological(exprs):
    """The nodes reachable from ``exprs``, each after its operands (depth-first order)."""
    order, seen = [], set()
    for root in exprs:
        stack = [(root, False)]
        while stack:
            node, done = stack.pop()
            if done:
                if id(node) not in seen:
                    seen.add(id(node))
                    order.append(node)
                continue
            if id(node) in seen:
                continue
            stack.append((node, True))
            for a in reversed(node.args):
                if id(a) not in seen:
                    stack.append((a, False))
    return order


def to_string(expr):
    """A readable infix form of ``expr`` (shared nodes written out again)."""
    op, a = expr.op, expr.args
    if op == "const":
        return repr(expr.value)
    if op == "var":
        return f"x{expr.value}"
    if op == "param":
        return expr.value
    if op in ("add", "sub", "mul", "div"):
        sym = {"add": "+", "sub": "-", "mul": "*", "div": "/"}[op]
        return f"({to_string(a[0])} {sym} {to_string(a[1])})"
    if op == "neg":
        return f"-{to_string(a[0])}"
    if op == "pow":
        return f"{to_string(a[0])}**{expr.value!r}"
    if op == "powm1":
        return f"powm1({to_string(a[0])}, {to_string(a[1])}; {expr.value!r})"
    if op == "dot":
        return "(" + " + ".join(f"{'-' if sg < 0 else ''}{to_string(a[2 * i])} * "
                                f"{to_string(a[2 * i + 1])}"
                                for i, sg in enumerate(expr.value)) + ")"
    if op == "offset_sum":
        terms = ", ".join(f"{to_string(f)} * (x + {c!r})" for f, c in zip(a[2:], expr.value))
        return f"offset_sum(x={to_string(a[0])}: {terms})"
    return f"{op}({', '.join(to_string(x) for x in a)})"
