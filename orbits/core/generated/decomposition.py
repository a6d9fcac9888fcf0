"""Taylor decomposition of a field: elementary operations and their recurrences to a fixed
order, as a straight-line program of double-precision instructions.

Method (Jorba & Zou, Experiment. Math. 14, 2005; the decomposition of heyoka is the public
model).  A field ``x' = f(x; params)`` given as expression nodes
(:mod:`orbits.model.expressions`, the model layer's description of its equations) is
flattened by :func:`decompose` into a
straight list of *slots* in SSA form: the state variables first, then parameters, constants
and one elementary operation per slot (``add``, ``sub``, ``mul``, ``square``, ``div``, ``neg``,
``sqrt``, ``pow``, ``powm1``, ``select``, ``offset_sum``, ``dot``), each after its operands; common
subexpressions are one slot.  A slot whose operands are all constant in time is *invariant*:
only its zeroth coefficient is nonzero, and products with it cost one multiplication per
order.

:func:`program` expands the recurrences of every slot, order by order, into a straight-line
list of double-precision instructions for the coefficients to a fixed order ``p`` (the layout
of the stepper: ``X[i, k] = x_i^(k)(t) / k!``, ``X[:, 0]`` given)::

    x_{k+1} = f_k / (k + 1)                       (state, as a product with 1 / (k + 1))
    (a b)_k = sum_{j=0..k} a_j b_{k-j}            (square: the middle terms doubled, then
                                                   2 a_0 a_k)
    (a / b)_k = (a_k - sum_{j=1..k} b_j c_{k-j}) / b_0
    sqrt: c_k = (a_k - sum_{j=1..k-1} c_j c_{k-j}) / (2 c_0)
    a^alpha: c_k = sum_{j=0..k-1} (alpha (k - j) - j) a_{k-j} c_j / (k a_0)
    powm1(s, u; alpha) = u^alpha - 1: the power's recurrence on g = 1 + c, with u_k (k >= 1)
        from u, u_0 = 1 + s_0 (or u_0 where s_0 <= -1/2), and the j = 0 term of g_0 = 1 + c_0
        split as alpha k u_k + alpha k u_k c_0 (so 1 + c_0 is never rounded)
    select(t, a, b): a_k where t_0 <= 0, else b_k (one choice for all orders)
    dot(a_i, b_i; s_i) = sum_i s_i a_i b_i: one chain over j, then i (j-major)
    offset_sum(x, A, f_i; c_i) = sum_i f_i (x + c_i): sum_{j<k} A_j x_{k-j} + sum_i f_{i,k}
        (s_i + e_i), with x_0 + c_i = s_i + e_i formed once by TwoSum (double-double)

Every sum runs in increasing j, each term added by one fused multiply-add (one rounding per
term, as the contracted hand-written recurrences kept in the tests).  Within an
order, the slots that do not depend on each other are emitted side by side (their
instructions interleaved), so their chains of dependent additions overlap.  The same
program is evaluated by :func:`orbits.core.generated.reference.run_program` (numpy over a
vector of states, the fused multiply-add emulated exactly) and translated instruction by
instruction to LLVM IR by :mod:`orbits.core.generated.ir`: both do each IEEE operation in the
same order, so their coefficients are bit-identical.
"""

import hashlib
import math
from dataclasses import dataclass
from typing import ClassVar

from ...model.expressions import topological


@dataclass(frozen=True)
class Decomposition:
    """A field flattened into elementary operations.

    Attributes
    ----------
    n : int
        Number of state components (slots 0..n-1 are ``var(0..n-1)``).
    params : tuple of str
        Parameter names, in the order of the parameter array of the generated code.
    ops : tuple
        Per slot ``(op, args, value)``: ``args`` are slot numbers of earlier slots; ``value``
        the constant, variable index, parameter number or exponent.
    invariant : tuple of bool
        Per slot: constant in time.
    outputs : tuple of int
        Slot of the time derivative of each state component.
    """

    n: int
    params: tuple
    ops: tuple
    invariant: tuple
    outputs: tuple

    def key(self):
        """A hex digest identifying the decomposition (for caches)."""
        text = repr((self.n, self.params, [(o, a, float.hex(v) if isinstance(v, float) else v)
                                           for o, a, v in self.ops], self.outputs))
        return hashlib.sha256(text.encode()).hexdigest()


def decompose(field, params=None):
    """Flatten the field ``field`` (one expression per state component, in the variables
    ``var(0..n-1)``, ``n = len(field)``) into a :class:`Decomposition`.

    Parameters
    ----------
    field : sequence of expression nodes
    params : sequence of str, optional
        Parameter order (default: order of first appearance).
    """
    n = len(field)
    nodes = topological(field)
    names = list(params) if params is not None else []
    for node in nodes:
        if node.op == "param" and node.value not in names:
            names.append(node.value)
    ops = [("var", (), i) for i in range(n)]
    invariant = [False] * n
    slot = {}
    for node in nodes:
        if node.op == "var":
            slot[id(node)] = node.value
    for node in nodes:
        if node.op == "var":
            continue
        args = tuple(slot[id(a)] for a in node.args)
        if node.op == "const":
            entry, inv = ("const", (), float(node.value)), True
        elif node.op == "param":
            entry, inv = ("param", (), names.index(node.value)), True
        else:
            op = "square" if node.op == "mul" and args[0] == args[1] else node.op
            entry = (op, args, node.value)
            inv = all(invariant[a] for a in args)
        slot[id(node)] = len(ops)
        ops.append(entry)
        invariant.append(inv)
    return Decomposition(n, tuple(names), tuple(ops), tuple(invariant),
                         tuple(slot[id(e)] for e in field))


class _Builder:
    """Emits instructions ``(kind, operands...)`` into the current buffer, each result named
    by a serial number; zero coefficients are ``None`` and fold away; constants are shared
    and go to a preamble.  :meth:`interleave` merges buffers; :meth:`finish` numbers the
    results by position."""

    # operand positions that name values, per instruction kind
    _REFS: ClassVar[dict] = {
        "add": (1, 2), "sub": (1, 2), "mul": (1, 2), "div": (1, 2), "fma": (1, 2, 3),
        "neg": (1,), "sqrt": (1,), "pow": (1, 2), "select": (1, 2, 3), "store": (3,),
        "load": (), "param": (), "const": ()}

    def __init__(self):
        self.out = []
        self.cur = self.out
        self._pre = []
        self._consts = {}
        self._negs = {}
        self._serial = 0

    def emit(self, *ins, where=None):
        self._serial += 1
        (self.cur if where is None else where).append((self._serial, ins))
        return self._serial

    def const(self, v):
        key = float.hex(float(v))
        if key not in self._consts:
            self._consts[key] = self.emit("const", float(v), where=self._pre)
        return self._consts[key]

    def interleave(self, buffers):
        """Append the buffers' instructions round-robin (independent chains side by side,
        so that their latencies overlap and shared operands are reused at once)."""
        its = [iter(x) for x in buffers if x]
        while its:
            keep = []
            for it in its:
                item = next(it, None)
                if item is not None:
                    self.out.append(item)
                    keep.append(it)
            its = keep

    def finish(self):
        """The program, the result of instruction i being value i, and the map from serial
        numbers to positions."""
        index = {}
        code = []
        for serial, ins in self._pre + self.out:
            refs = self._REFS[ins[0]]
            index[serial] = len(code)
            code.append(tuple(index[x] if i in refs else x for i, x in enumerate(ins)))
        return code, index

    def add(self, a, b):
        if a is None:
            return b
        if b is None:
            return a
        return self.emit("add", a, b)

    def sub(self, a, b):
        if b is None:
            return a
        if a is None:
            return self.emit("neg", b)
        return self.emit("sub", a, b)

    def mul(self, a, b):
        if a is None or b is None:
            return None
        return self.emit("mul", a, b)

    def fma(self, a, b, c):
        """a * b + c with one rounding."""
        if a is None or b is None:
            return c
        if c is None:
            return self.emit("mul", a, b)
        return self.emit("fma", a, b, c)

    def div(self, a, b):
        return None if a is None else self.emit("div", a, b)

    def neg(self, a):
        """-a, each value negated once (the dot products' signed terms reuse it)."""
        if a is None:
            return None
        if a not in self._negs:
            # the operand belongs to an earlier group: the negation goes before the group
            # being built, where every buffer of it may use it
            self._negs[a] = self.emit("neg", a, where=self.out)
        return self._negs[a]

    def zero_if_none(self, a):
        return self.const(0.0) if a is None else a

    def pow0(self, x, alpha):
        """x^alpha (zeroth coefficient): with 2 alpha an integer by products and one sqrt."""
        if (2 * alpha).is_integer():
            m = int(abs(2 * alpha))
            q = None
            for _ in range(m // 2):
                q = x if q is None else self.mul(q, x)
            if m % 2:
                r = self.emit("sqrt", x)
                q = r if q is None else self.mul(q, r)
            return self.div(self.const(1.0), q) if alpha < 0 else q
        return self.emit("pow", x, self.const(alpha))


def _dot(b, terms, acc=None):
    """acc + sum over (x, y) in terms of x * y, one fused multiply-add per term (zeros
    skipped), in order; with the builder's ``split`` and four terms or more, the terms
    alternately into two sums (``acc`` the first's start) added at the end: two chains of
    dependent operations whose latencies overlap (faster on the Taylor kernels' long sums,
    ``python benchmarks/bench_integrate.py``; the rounding changes by a few ulp)."""
    terms = [(x, y) for x, y in terms if x is not None and y is not None]
    if not b.split or len(terms) < 4:
        for x, y in terms:
            acc = b.fma(x, y, acc)
        return acc
    other = None
    for i, (x, y) in enumerate(terms):
        if i % 2:
            other = b.fma(x, y, other)
        else:
            acc = b.fma(x, y, acc)
    return b.add(acc, other)


def program(dec, p, tables=False, split=True):
    """The straight-line program of the Taylor coefficients of ``dec`` to order ``p``.

    With ``tables``, also the value of every slot's coefficients (``c[slot][k]``, None for an
    exact zero) and of the per-slot quantities of order 0 that later orders reuse (``aux``):
    what a program continued to higher orders needs.  ``split``: the sums of the recurrences
    in two chains (:func:`_dot`); without, one chain each, the order of the looped form
    (:mod:`.ir`).

    Returns
    -------
    list of tuple
        Instructions ``(kind, operands...)``, the result of instruction i being value i:
        ``("load", i)`` X[i, 0]; ``("param", j)``; ``("const", v)``; ``("add"|"sub"|"mul"|
        "div", a, b)``; ``("fma", a, b, c)`` a * b + c rounded once; ``("neg"|"sqrt", a)``;
        ``("pow", a, c)`` (c the exponent's constant);
        ``("select", t, a, b)`` (a where t <= 0, else b); ``("store", i, k, v)`` X[i, k] = v.
    """
    b = _Builder()
    b.split = split
    ops, inv = dec.ops, dec.invariant
    ns = len(ops)
    c = [[None] * p for _ in range(ns)]  # c[slot][k]: value of the k-th coefficient
    aux = [None] * ns  # per-slot values of level 0 reused later (2 c_0, u_0, the select test)
    for i in range(dec.n):
        c[i][0] = b.emit("load", i)
    # depth of a slot within a level: its level-k value needs those of its operands
    depth = [0] * ns
    for s in range(dec.n, ns):
        depth[s] = 1 + max((depth[a] for a in ops[s][1]), default=0)
    groups = {}
    for s in range(dec.n, ns):
        groups.setdefault(depth[s], []).append(s)
    order = [groups[d] for d in sorted(groups)]
    for k in range(p):
        for group in order:
            buffers = []
            for s in group:
                if inv[s] and k > 0:
                    continue
                b.cur = []
                buffers.append(b.cur)
                _level(b, ops[s], s, k, c, aux)
            b.cur = b.out
            b.interleave(buffers)
        # the next level of the state
        scale = b.const(1.0 / (k + 1))
        for i, o in enumerate(dec.outputs):
            x = b.mul(c[o][k], scale) if not (inv[o] and k > 0) else None
            x = b.zero_if_none(x)
            if k + 1 < p:
                c[i][k + 1] = x
            b.emit("store", i, k + 1, x)
    code, index = b.finish()
    if not tables:
        return code

    def renumber(v):
        if v is None:
            return None
        if isinstance(v, (list, tuple)):
            return type(v)(renumber(x) for x in v)
        return index[v]

    return code, renumber(c), renumber(aux)


def _level(b, entry, s, k, c, aux):
    """Emit the k-th coefficient of slot ``s`` (operation ``entry``) into ``c[s][k]``."""
    op, a, v = entry
    if op == "const":
        r = b.const(v)
    elif op == "param":
        r = b.emit("param", v)
    elif op == "add":
        r = b.add(c[a[0]][k], c[a[1]][k])
    elif op == "sub":
        r = b.sub(c[a[0]][k], c[a[1]][k])
    elif op == "neg":
        r = b.neg(c[a[0]][k])
    elif op == "mul":
        x, y = c[a[0]], c[a[1]]
        r = _dot(b, ((x[j], y[k - j]) for j in range(k + 1)))
    elif op == "square":
        x = c[a[0]]
        if k == 0:
            r = b.mul(x[0], x[0])
            aux[s] = b.add(x[0], x[0])
        else:
            # the middle terms doubled, then the term 2 a_0 a_k (the largest) last
            r = _dot(b, ((x[j], x[k - j]) for j in range(1, (k + 1) // 2)))
            r = b.add(r, r) if r is not None else None
            if k % 2 == 0:
                r = b.fma(x[k // 2], x[k // 2], r)
            r = b.fma(aux[s], x[k], r)
    elif op == "div":
        x, y = c[a[0]], c[a[1]]
        if k == 0:
            r = b.div(x[0], y[0])
        else:
            acc = _dot(b, [(b.neg(y[j]), c[s][k - j]) for j in range(1, k + 1)], x[k])
            r = b.div(acc, y[0])
    elif op == "sqrt":
        x = c[a[0]]
        if k == 0:
            r = b.emit("sqrt", x[0])
            aux[s] = b.add(r, r)
        else:
            half = _dot(b, ((c[s][j], c[s][k - j]) for j in range(1, (k + 1) // 2)))
            acc = b.add(half, half) if half is not None else None
            if k % 2 == 0:
                acc = b.fma(c[s][k // 2], c[s][k // 2], acc)
            r = b.div(b.sub(x[k], acc), aux[s])
    elif op == "pow":
        x = c[a[0]]
        if k == 0:
            r = b.pow0(x[0], v)
        else:
            acc = _dot(b, [(b.mul(b.const(v * (k - j) - j), x[k - j]), c[s][j])
                           for j in range(k)])
            r = b.div(acc, b.mul(b.const(k), x[0])) if acc is not None else None
    elif op == "powm1":
        sv, uv = c[a[0]], c[a[1]]
        if k == 0:
            r, aux[s] = _powm1_zeroth(b, sv[0], uv[0], v)
        else:
            acc = _dot(b, [(b.mul(b.const(v * (k - j) - j), uv[k - j]), c[s][j])
                           for j in range(k)], b.mul(b.const(v * k), uv[k]))
            r = b.div(acc, b.mul(b.const(k), aux[s])) if acc is not None else None
    elif op == "offset_sum":
        x, tot, fs = c[a[0]], c[a[1]], [c[f] for f in a[2:]]
        if k == 0:
            aux[s] = [_two_sum(b, x[0], b.const(hi), lo) for hi, lo in v]
            acc = None
        else:
            acc = _dot(b, ((tot[j], x[k - j]) for j in range(k)))
        for f, (_, lo) in zip(fs, aux[s]):
            acc = b.fma(f[k], lo, acc)
        for f, (hi, _) in zip(fs, aux[s]):
            acc = b.fma(f[k], hi, acc)
        r = acc
    elif op == "dot":
        # j-major: every pair's term j before any term j + 1 (the looped form's order)
        pairs = [(c[a[2 * i]], c[a[2 * i + 1]], sg) for i, sg in enumerate(v)]
        r = _dot(b, [(x[j] if sg > 0 else b.neg(x[j]), y[k - j]) for j in range(k + 1)
                     for x, y, sg in pairs if x[j] is not None and y[k - j] is not None])
    elif op == "select":
        t, x, y = c[a[0]], c[a[1]], c[a[2]]
        if x[k] is None and y[k] is None:
            r = None
        else:
            r = b.emit("select", t[0], b.zero_if_none(x[k]), b.zero_if_none(y[k]))
    else:
        raise ValueError(f"unknown operation {op!r}")
    c[s][k] = r


def _two_sum(b, x, hi, lo):
    """x + (hi + lo) as a double-double (s, e): TwoSum(x, hi), then its error plus lo."""
    s = b.add(x, hi)
    z = b.sub(s, x)
    e = b.add(b.sub(x, b.sub(s, z)), b.sub(hi, z))
    return s, b.add(e, b.const(lo))


def _powm1_zeroth(b, s, u, alpha):
    """Zeroth coefficient of powm1 (both forms, then the choice) and the u_0 of its recurrence."""
    n = int(abs(2 * alpha))
    coeffs = [math.comb(n, i) for i in range(n, 0, -1)]
    poly = b.const(coeffs[0])
    for cf in coeffs[1:]:
        poly = b.fma(s, poly, b.const(cf))
    one = b.const(1.0)
    w = b.add(one, s)
    q = b.pow0(w, n / 2.0)
    if alpha > 0:
        far = b.div(b.mul(s, poly), b.add(q, one))
    else:
        far = b.div(b.mul(b.neg(s), poly), b.mul(q, b.add(one, q)))
    near = b.sub(b.pow0(u, alpha), one)
    t = b.add(s, b.const(0.5))
    return b.emit("select", t, near, far), b.emit("select", t, u, w)
