"""The adaptive Taylor stepper as generated LLVM code: one function for every model and width.

The method is that of :mod:`orbits.core.taylor` (Jorba & Zou's order and step, the centred
coordinates, compensated sums of state and time, dense output, events, collision guard and
error estimate), written here as LLVM IR with llvmlite's builder and compiled once per host
(object code in the disk cache, :mod:`orbits.core.generated.cache`), where numba would spend
seconds of a first use typing and lowering it.  Each operation is the one numba emits for the
same Python arithmetic, in the same order (IEEE, no contraction: ``a * b + c`` is a product
and a sum, ``max(a, b)`` is ``b if b > a else a``, a float to an integer power is the square
and multiply loop), so both give the same numbers bit for bit.

The state size ``n`` and the orders are arguments: the model's Taylor kernels (one per
order, :mod:`orbits.core.generated.taylor_kernels`) are called through the addresses in
``kernels``, so the same machine code integrates the planar and spatial problems, with or
without the STM.  Signature (C ABI)::

    int64 taylor_stepper(double *frame, int64 *pointers)

returning the status (:mod:`orbits.core.status`).  ``frame`` holds 20 eight-byte slots:
the doubles :data:`FLOATS`, then the int64 :data:`INTS`, then what the run returns, the
doubles ``t`` and the error estimate and the int64 steps, samples written, crossings and
largest order.  ``pointers`` holds the addresses :data:`POINTERS` of C-contiguous arrays:
``y0``, ``y_out``, ``y_move`` ``(n,)``, ``times`` ``(n_times,)``, ``samples`` ``(n_times,
n)``, ``ev_t`` ``(ev_max,)``, ``ev_y`` ``(ev_max, n)``, ``kernels`` int64 ``[address at
p_abs, p_abs, address at p_rel, p_rel, ...]``, ``params``, ``origin`` ``(2, n)``, ``abort``
int64 ``(1,)``, ``X`` ``(n, columns)`` with ``columns = max(p_abs, p_rel) + 1`` (the layout
the kernels were built for) and ``work`` ``(5 n,)`` scratch; ``npos`` is the number of
position components (the collision guard).  The arguments are those of
:func:`orbits.core.single.taylor_run`, which calls it.
"""

import llvmlite
from llvmlite import ir

from ..status import COLLISION, INTERRUPTED, MAX_STEPS, NON_FINITE, STEP_UNDERFLOW, SUCCESS

NAME = "taylor_stepper"

_EPS = 2.220446049250313e-16
_D = ir.DoubleType()
_I64 = ir.IntType(64)
_BOOL = ir.IntType(1)
_PTR = ir.PointerType()

#: The frame's double slots, in order (then the int64 slots :data:`INTS`).
FLOATS = ("t_end", "mu", "rtol", "atol", "min_radius", "ev_value")
#: The frame's int64 slots, after :data:`FLOATS`.
INTS = ("n", "n_times", "max_steps", "ev_comp", "ev_dir", "ev_max", "columns", "npos")
#: The slot of the first result (``t``; then the error estimate, steps, samples written,
#: crossings and largest order).
RESULTS = len(FLOATS) + len(INTS)
#: The arrays whose addresses ``pointers`` holds, in order.
POINTERS = ("y0", "times", "y_out", "y_move", "samples", "ev_t", "ev_y", "kernels", "params",
            "origin", "abort", "X", "work")


def _f(v):
    return ir.Constant(_D, v)


def _i(v):
    return ir.Constant(_I64, v)


class _Code:
    """A builder with Python-like helpers: variables on the stack (promoted to registers by
    the optimiser), element access, loops with ``break``, and numba's float semantics."""

    def __init__(self, fn):
        self.fn = fn
        self.entry = fn.append_basic_block("entry")
        self.b = ir.IRBuilder(self.entry)
        self._exits = []

    # variables and memory
    def var(self, typ, init=None):
        with self.b.goto_block(self.entry):
            if self.entry.instructions:
                self.b.position_before(self.entry.instructions[0])
            slot = self.b.alloca(typ)
        if init is not None:
            self.b.store(init, slot)
        return slot

    def get(self, slot):
        return self.b.load(slot, typ=slot.allocated_type)

    def put(self, slot, value):
        self.b.store(value, slot)

    def at(self, ptr, index, typ=_D):
        return self.b.gep(ptr, [index], inbounds=True, source_etype=typ)

    def load(self, ptr, index, typ=_D):
        return self.b.load(self.at(ptr, index, typ), typ=typ)

    def store(self, value, ptr, index, typ=_D):
        self.b.store(value, self.at(ptr, index, typ))

    # arithmetic
    def add(self, a, c):
        return self.b.fadd(a, c)

    def sub(self, a, c):
        return self.b.fsub(a, c)

    def mul(self, a, c):
        return self.b.fmul(a, c)

    def div(self, a, c):
        return self.b.fdiv(a, c)

    def iadd(self, a, c):
        return self.b.add(a, c)

    def isub(self, a, c):
        return self.b.sub(a, c)

    def imul(self, a, c):
        return self.b.mul(a, c)

    def lt(self, a, c):
        return self.b.fcmp_ordered("<", a, c)

    def le(self, a, c):
        return self.b.fcmp_ordered("<=", a, c)

    def gt(self, a, c):
        return self.b.fcmp_ordered(">", a, c)

    def ge(self, a, c):
        return self.b.fcmp_ordered(">=", a, c)

    def eq(self, a, c):
        return self.b.fcmp_ordered("==", a, c)

    def ne(self, a, c):
        return self.b.fcmp_unordered("!=", a, c)

    def intrinsic(self, name, *args):
        fn = self.fn.module.declare_intrinsic(name, [_D])
        return self.b.call(fn, list(args))

    def fabs(self, a):
        return self.intrinsic("llvm.fabs", a)

    def isfinite(self, a):
        return self.b.fcmp_ordered("!=", self.fabs(a), _f(float("inf")))

    def fmax(self, acc, v):
        """numba's ``max(acc, v)``: ``v if v > acc else acc``."""
        return self.b.select(self.gt(v, acc), v, acc)

    def fmin(self, acc, v):
        """numba's ``min(acc, v)``: ``v if v < acc else acc``."""
        return self.b.select(self.lt(v, acc), v, acc)

    def imax(self, acc, v):
        return self.b.select(self.b.icmp_signed(">", v, acc), v, acc)

    def tofloat(self, a):
        return self.b.sitofp(a, _D)

    def two_sum(self, a, c):
        s = self.add(a, c)
        bb = self.sub(s, a)
        return s, self.add(self.sub(a, self.sub(s, bb)), self.sub(c, bb))

    def int_power(self, a, p):
        """``a ** p`` for an int64 ``p >= 0`` as numba computes it (square and multiply)."""
        r = self.var(_D, _f(1.0))
        base = self.var(_D, a)
        e = self.var(_I64, p)
        with self.loop() as top:
            top.test(self.b.icmp_signed("!=", self.get(e), _i(0)))
            odd = self.b.icmp_signed("!=", self.b.and_(self.get(e), _i(1)), _i(0))
            with self.b.if_then(odd):
                self.put(r, self.mul(self.get(r), self.get(base)))
            self.put(e, self.b.ashr(self.get(e), _i(1)))
            self.put(base, self.mul(self.get(base), self.get(base)))
        return self.get(r)

    # control flow
    def loop(self):
        return _Loop(self)

    def range(self, start, stop, step=1):
        """``for i in range(start, stop, step)`` (step a Python int): a context manager giving
        the index variable's current value."""
        return _Range(self, start, stop, step)

    def brk(self):
        """``break`` out of the innermost loop."""
        self.b.branch(self._exits[-1])
        self.b.position_at_end(self.fn.append_basic_block("after_break"))

    def ret(self, value):
        self.b.ret(value)
        self.b.position_at_end(self.fn.append_basic_block("after_return"))


class _Loop:
    """``while True:`` with :meth:`test` (``if not cond: break``) and ``code.brk()``."""

    def __init__(self, code):
        self.code = code

    def __enter__(self):
        c = self.code
        self.head = c.fn.append_basic_block("loop")
        self.exit = c.fn.append_basic_block("loop_end")
        c.b.branch(self.head)
        c.b.position_at_end(self.head)
        c._exits.append(self.exit)
        return self

    def test(self, cond):
        c = self.code
        body = c.fn.append_basic_block("loop_body")
        c.b.cbranch(cond, body, self.exit)
        c.b.position_at_end(body)

    def __exit__(self, *exc):
        c = self.code
        c._exits.pop()
        if not c.b.block.is_terminated:
            c.b.branch(self.head)
        c.b.position_at_end(self.exit)
        return False


class _Range:
    def __init__(self, code, start, stop, step):
        self.code, self.start, self.stop, self.step = code, start, stop, step

    def __enter__(self):
        c = self.code
        self.i = c.var(_I64, self.start if isinstance(self.start, ir.Value) else _i(self.start))
        self.loop = c.loop().__enter__()
        stop = self.stop if isinstance(self.stop, ir.Value) else _i(self.stop)
        cmp = "<" if self.step > 0 else ">"
        self.loop.test(c.b.icmp_signed(cmp, c.get(self.i), stop))
        self.value = c.get(self.i)
        self.cont = c.fn.append_basic_block("next")
        return self.value

    def __exit__(self, *exc):
        c = self.code
        if not c.b.block.is_terminated:
            c.b.branch(self.cont)
        c.b.position_at_end(self.cont)
        c.put(self.i, c.iadd(c.get(self.i), _i(self.step)))
        self.loop.__exit__(*exc)
        return False


def _function(module, name, ret, params):
    fn = ir.Function(module, ir.FunctionType(ret, [t for _, t in params]), name)
    for arg, (pname, _) in zip(fn.args, params):
        arg.name = pname
    return fn, {p: a for (p, _), a in zip(params, fn.args)}


def _helper(module, name, ret, params):
    fn, args = _function(module, name, ret, params)
    fn.linkage = "internal"
    return fn, args, _Code(fn)


def _increment(module):
    """``sum_{k=1..p} X[row + k] tau^k`` (Horner), ``row`` the offset of the component's row."""
    fn, a, c = _helper(module, "increment", _D,
                       [("X", _PTR), ("row", _I64), ("p", _I64), ("tau", _D)])
    acc = c.var(_D, c.load(a["X"], c.iadd(a["row"], a["p"])))
    with c.range(c.isub(a["p"], _i(1)), 0, -1) as k:
        c.put(acc, c.add(c.mul(c.get(acc), a["tau"]), c.load(a["X"], c.iadd(a["row"], k))))
    c.ret(c.mul(c.get(acc), a["tau"]))
    c.b.unreachable()
    return fn


def _poly_and_slope(module):
    """Value increment and time derivative of a row of the step polynomial at tau (the
    derivative into ``*slope``)."""
    fn, a, c = _helper(module, "poly_and_slope", _D,
                       [("X", _PTR), ("row", _I64), ("p", _I64), ("tau", _D), ("slope", _PTR)])
    v = c.var(_D, c.load(a["X"], c.iadd(a["row"], a["p"])))
    d = c.var(_D, _f(0.0))
    with c.range(c.isub(a["p"], _i(1)), -1, -1) as k:
        c.put(d, c.add(c.mul(c.get(d), a["tau"]), c.get(v)))
        c.put(v, c.add(c.mul(c.get(v), a["tau"]), c.load(a["X"], c.iadd(a["row"], k))))
    c.b.store(c.get(d), a["slope"])
    c.ret(c.sub(c.get(v), c.load(a["X"], a["row"])))
    c.b.unreachable()
    return fn


def _locate(module, poly_and_slope):
    """Root in (0, h] of ``offset + increment(tau)`` between ``g0`` and ``g1`` of opposite
    signs (or ``g1 = 0``): Newton steps in ``s = tau / h`` inside a shrinking bracket."""
    fn, a, c = _helper(module, "locate", _D,
                       [("X", _PTR), ("row", _I64), ("p", _I64), ("h", _D), ("g0", _D),
                        ("g1", _D), ("offset", _D)])
    h = a["h"]
    with c.b.if_then(c.eq(a["g1"], _f(0.0))):
        c.ret(h)
    lo = c.var(_D, _f(0.0))
    hi = c.var(_D, _f(1.0))
    glo = c.var(_D, a["g0"])
    s = c.var(_D, c.div(a["g0"], c.sub(a["g0"], a["g1"])))
    slope = c.var(_D)
    tol = _f(2.0 * _EPS)
    with c.range(0, 100):
        inc = c.b.call(poly_and_slope, [a["X"], a["row"], a["p"], c.mul(c.get(s), h), slope])
        g = c.add(a["offset"], inc)
        with c.b.if_then(c.eq(g, _f(0.0))):
            c.ret(c.mul(c.get(s), h))
        same = c.b.icmp_unsigned("==", c.lt(g, _f(0.0)), c.lt(c.get(glo), _f(0.0)))
        with c.b.if_else(same) as (then, otherwise):
            with then:
                c.put(lo, c.get(s))
                c.put(glo, g)
            with otherwise:
                c.put(hi, c.get(s))
        sl = c.get(slope)
        ds = c.b.select(c.ne(sl, _f(0.0)), c.div(g, c.mul(sl, h)), _f(float("inf")))
        s_new = c.var(_D, c.sub(c.get(s), ds))
        inside = c.b.and_(c.lt(c.get(lo), c.get(s_new)), c.lt(c.get(s_new), c.get(hi)))
        with c.b.if_then(c.b.not_(inside)):
            c.put(s_new, c.mul(_f(0.5), c.add(c.get(lo), c.get(hi))))
        small = c.le(c.fabs(c.sub(c.get(s_new), c.get(s))),
                     c.mul(tol, c.fmax(c.fabs(c.get(s)), _f(1e-300))))
        narrow = c.le(c.sub(c.get(hi), c.get(lo)), c.mul(tol, c.get(hi)))
        with c.b.if_then(c.b.or_(small, narrow)):
            c.put(s, c.get(s_new))
            c.brk()
        c.put(s, c.get(s_new))
    c.ret(c.mul(c.get(s), h))
    c.b.unreachable()
    return fn


def _shift_out(c, hi, lo, origin, n, i):
    """``origin[:, i] + (hi + lo)`` rounded once (the centred coordinate to the caller's)."""
    s, e = c.two_sum(c.load(origin, i), hi)
    return c.add(s, c.add(e, c.add(lo, c.load(origin, c.iadd(n, i)))))


def _distance2(module):
    """Squared distance to the nearer primary of the caller's position ``origin + y + comp``
    (the first ``npos`` components, written into ``pos``)."""
    fn, a, c = _helper(module, "distance2", _D,
                       [("y", _PTR), ("comp", _PTR), ("origin", _PTR), ("pos", _PTR),
                        ("mu", _D), ("n", _I64), ("npos", _I64)])
    with c.range(0, a["npos"]) as i:
        c.store(_shift_out(c, c.load(a["y"], i), c.load(a["comp"], i), a["origin"], a["n"], i),
                a["pos"], i)
    pos = a["pos"]
    y0, y1 = c.load(pos, _i(0)), c.load(pos, _i(1))
    s = c.var(_D, c.mul(y1, y1))
    with c.b.if_then(c.b.icmp_signed("==", a["npos"], _i(3))):
        y2 = c.load(pos, _i(2))
        c.put(s, c.add(c.get(s), c.mul(y2, y2)))
    x1 = c.add(y0, a["mu"])
    x2 = c.add(c.sub(y0, _f(1.0)), a["mu"])
    d1 = c.add(c.mul(x1, x1), c.get(s))
    d2 = c.add(c.mul(x2, x2), c.get(s))
    c.ret(c.fmin(d1, d2))
    c.b.unreachable()
    return fn


def _crossing(module, increment, locate):
    """Record in row k of ``ev_t`` / ``ev_y`` a kept crossing of ``y[c] = value + value_lo``
    inside the step; 1 when there is one, else 0."""
    fn, a, c = _helper(module, "crossing", _I64,
                       [("X", _PTR), ("columns", _I64), ("y", _PTR), ("comp", _PTR),
                        ("n", _I64), ("p", _I64), ("h", _D), ("direction", _D), ("t", _D),
                        ("ct", _D), ("c", _I64), ("value", _D), ("value_lo", _D),
                        ("want", _I64), ("ev_t", _PTR), ("ev_y", _PTR), ("k", _I64)])
    X, cols, y, comp = a["X"], a["columns"], a["y"], a["comp"]
    row = c.imul(a["c"], cols)
    off = c.add(c.sub(c.load(y, a["c"]), a["value"]), c.sub(c.load(comp, a["c"]), a["value_lo"]))
    g1 = c.add(off, c.b.call(increment, [X, row, a["p"], a["h"]]))
    change = c.b.or_(c.eq(g1, _f(0.0)),
                     c.b.icmp_unsigned("!=", c.lt(off, _f(0.0)), c.lt(g1, _f(0.0))))
    with c.b.if_then(c.b.or_(c.eq(off, _f(0.0)), c.b.not_(change))):
        c.ret(_i(0))
    want = a["want"]
    with c.b.if_then(c.b.icmp_signed("!=", want, _i(0))):
        sign = c.mul(c.mul(c.sub(g1, off), a["direction"]), c.tofloat(want))
        with c.b.if_then(c.le(sign, _f(0.0))):
            c.ret(_i(0))
    tau = c.b.call(locate, [X, row, a["p"], a["h"], off, g1, off])
    c.store(c.add(a["t"], c.add(tau, a["ct"])), a["ev_t"], a["k"])
    base = c.imul(a["k"], a["n"])
    with c.range(0, a["n"]) as i:
        inc = c.b.call(increment, [X, c.imul(i, cols), a["p"], tau])
        c.store(c.add(c.load(y, i), c.add(inc, c.load(comp, i))), a["ev_y"], c.iadd(base, i))
    c.ret(_i(1))
    c.b.unreachable()
    return fn


def _stepper(module):
    """The stepper (module notes), transcribed from the numba stepper kept as the tests'
    reference (``tests/reference/taylor_stepper.py``)."""
    fn, args = _function(module, NAME, _I64, [("frame", _PTR), ("pointers", _PTR)])
    c = _Code(fn)
    frame = args["frame"]
    a = {name: c.load(frame, _i(j)) for j, name in enumerate(FLOATS)}
    a.update({name: c.load(frame, _i(len(FLOATS) + j), _I64) for j, name in enumerate(INTS)})
    a.update({name: c.b.inttoptr(c.load(args["pointers"], _i(j), _I64), _PTR)
              for j, name in enumerate(POINTERS)})
    a["out_f"] = c.at(frame, _i(RESULTS))
    a["out_i"] = c.at(frame, _i(RESULTS + 2))
    increment = _increment(module)
    poly_and_slope = _poly_and_slope(module)
    locate = _locate(module, poly_and_slope)
    distance2 = _distance2(module)
    crossing = _crossing(module, increment, locate)
    b = c.b
    n, X, cols, origin = a["n"], a["X"], a["columns"], a["origin"]
    work = a["work"]
    y = work
    comp = c.at(work, n)
    pos = c.at(work, c.imul(_i(2), n))
    start = c.at(work, c.imul(_i(3), n))
    start_lo = c.at(work, c.imul(_i(4), n))
    kernels = a["kernels"]
    k_abs, p_abs = c.load(kernels, _i(0), _I64), c.load(kernels, _i(1), _I64)
    k_rel, p_rel = c.load(kernels, _i(2), _I64), c.load(kernels, _i(3), _I64)
    kernel_type = ir.FunctionType(ir.VoidType(), [_PTR, _PTR])

    def row(i):
        return c.imul(i, cols)

    def xk(i, k):
        return c.iadd(row(i), k)

    with c.range(0, n) as i:
        s, e = c.two_sum(c.load(a["y0"], i), b.fneg(c.load(origin, i)))
        hi, lo = c.two_sum(s, c.sub(e, c.load(origin, c.iadd(n, i))))
        c.store(hi, y, i)
        c.store(lo, comp, i)
        c.store(hi, start, i)
        c.store(lo, start_lo, i)
    ec = a["ev_comp"]
    s, e = c.two_sum(a["ev_value"], b.fneg(c.load(origin, ec)))
    ev_hi, ev_lo = c.two_sum(s, c.sub(e, c.load(origin, c.iadd(n, ec))))

    t = c.var(_D, _f(0.0))
    ct = c.var(_D, _f(0.0))
    steps = c.var(_I64, _i(0))
    err = c.var(_D, _f(0.0))
    isample = c.var(_I64, _i(0))
    n_events = c.var(_I64, _i(0))
    order_used = c.var(_I64, _i(0))
    status = c.var(_I64, _i(SUCCESS))
    t_end = a["t_end"]
    direction = b.select(c.ge(t_end, _f(0.0)), _f(1.0), _f(-1.0))
    r2min = c.mul(a["min_radius"], a["min_radius"])
    p_factor = c.var(_I64, _i(0))
    factor = c.var(_D, _f(0.0))
    done = c.var(_BOOL, c.eq(t_end, _f(0.0)))
    mu, npos = a["mu"], a["npos"]
    with b.if_then(c.lt(b.call(distance2, [y, comp, origin, pos, mu, n, npos]), r2min)):
        c.put(status, _i(COLLISION))
        c.put(done, ir.Constant(_BOOL, 1))
    rtol, atol = a["rtol"], a["atol"]
    times, n_times = a["times"], a["n_times"]
    xnorm_v = c.var(_D)
    p_v = c.var(_I64)
    scale_v = c.var(_D)
    tau_v = c.var(_D)
    with c.loop() as main:
        main.test(b.not_(c.get(done)))
        with b.if_then(b.icmp_signed(">=", c.get(steps), a["max_steps"])):
            c.put(status, _i(MAX_STEPS))
            c.brk()
        with b.if_then(b.icmp_signed("!=", c.load(a["abort"], _i(0), _I64), _i(0))):
            c.put(status, _i(INTERRUPTED))
            c.brk()
        c.put(xnorm_v, _f(0.0))
        with c.range(0, n) as i:
            c.put(xnorm_v, c.fmax(c.get(xnorm_v), c.fabs(c.load(y, i))))
        xnorm = c.get(xnorm_v)
        with b.if_else(c.le(c.mul(rtol, xnorm), atol)) as (absolute, relative):
            with absolute:
                c.put(p_v, p_abs)
                c.put(scale_v, _f(1.0))
            with relative:
                c.put(p_v, p_rel)
                c.put(scale_v, xnorm)
        p, scale = c.get(p_v), c.get(scale_v)
        with b.if_then(b.icmp_signed("!=", p, c.get(p_factor))):
            c.put(p_factor, p)
            c.put(factor, c.intrinsic("llvm.exp", c.sub(_f(-2.0), c.div(
                _f(0.7), c.tofloat(c.isub(p, _i(1)))))))
        c.put(order_used, c.imax(c.get(order_used), p))
        with c.range(0, n) as i:
            c.store(c.load(y, i), X, row(i))
        address = b.select(b.icmp_signed("==", p, p_abs), k_abs, k_rel)
        b.call(b.inttoptr(address, kernel_type.as_pointer()), [X, a["params"]])

        # the Jorba-Zou step from the last two coefficients
        n1 = c.var(_D, _f(0.0))
        n2v = c.var(_D, _f(0.0))
        pm1 = c.isub(p, _i(1))
        with c.range(0, n) as i:
            a1 = c.fabs(c.load(X, xk(i, pm1)))
            a2 = c.fabs(c.load(X, xk(i, p)))
            with b.if_then(b.not_(c.le(a1, c.get(n1)))):
                c.put(n1, a1)
            with b.if_then(b.not_(c.le(a2, c.get(n2v)))):
                c.put(n2v, a2)
        with b.if_then(b.not_(c.isfinite(c.get(n1)))):
            c.put(n2v, c.get(n1))
        log_rho = c.var(_D, _f(float("inf")))
        with b.if_then(c.gt(c.get(n1), _f(0.0))):
            c.put(log_rho, c.div(c.intrinsic("llvm.log", c.div(scale, c.get(n1))),
                                 c.tofloat(pm1)))
        with b.if_then(c.gt(c.get(n2v), _f(0.0))):
            c.put(log_rho, c.fmin(c.get(log_rho), c.div(
                c.intrinsic("llvm.log", c.div(scale, c.get(n2v))), c.tofloat(p))))
        rho = c.intrinsic("llvm.exp", c.get(log_rho))
        h_abs_v = c.var(_D, c.mul(rho, c.get(factor)))
        n2 = c.get(n2v)
        with b.if_then(b.not_(c.isfinite(n2))):
            c.put(status, _i(NON_FINITE))
            c.brk()
        remaining = c.mul(direction, c.sub(c.sub(t_end, c.get(t)), c.get(ct)))
        last = c.ge(c.get(h_abs_v), remaining)
        with b.if_else(last) as (clamp, check):
            with clamp:
                c.put(h_abs_v, remaining)
            with check:
                tv = c.get(t)
                nxt = b.call(_nextafter(module), [tv, c.mul(direction, _f(float("inf")))])
                with b.if_then(c.lt(c.get(h_abs_v), c.mul(_f(10.0), c.fabs(c.sub(nxt, tv))))):
                    c.put(status, _i(STEP_UNDERFLOW))
                    c.brk()
        h_abs = c.get(h_abs_v)
        h = c.mul(direction, h_abs)

        # samples in (t, t + h] (and t = 0 before the first step)
        with c.loop() as sampling:
            more = b.icmp_signed("<", c.get(isample), n_times)
            inside = c.var(_BOOL, ir.Constant(_BOOL, 0))
            with b.if_then(more):
                ts = c.load(times, c.get(isample))
                within = c.le(c.mul(direction, c.sub(c.sub(c.sub(ts, c.get(t)), c.get(ct)), h)),
                              _f(0.0))
                c.put(inside, b.or_(last, within))
            sampling.test(c.get(inside))
            ts = c.load(times, c.get(isample))
            c.put(tau_v, c.sub(c.sub(ts, c.get(t)), c.get(ct)))
            with b.if_then(b.and_(last, c.gt(c.mul(direction, c.sub(c.get(tau_v), h)),
                                             _f(0.0)))):
                c.put(tau_v, h)
            base = c.imul(c.get(isample), n)
            with c.range(0, n) as i:
                inc = b.call(increment, [X, row(i), p, c.get(tau_v)])
                c.store(_shift_out(c, c.load(y, i), c.add(inc, c.load(comp, i)), origin, n, i),
                        a["samples"], c.iadd(base, i))
            c.put(isample, c.iadd(c.get(isample), _i(1)))

        # an event: a sign change of y[c] - value over the step
        step_err = c.mul(c.mul(n2, c.int_power(h_abs, p)),
                         c.fmin(_f(1.0), c.div(h_abs, rho)))
        with b.if_then(b.icmp_signed(">", a["ev_max"], _i(0))):
            found = b.call(crossing, [X, cols, y, comp, n, p, h, direction, c.get(t), c.get(ct),
                                      ec, ev_hi, ev_lo, a["ev_dir"], a["ev_t"], a["ev_y"],
                                      c.get(n_events)])
            with b.if_then(b.icmp_signed("!=", found, _i(0))):
                c.put(n_events, c.iadd(c.get(n_events), _i(1)))
                with b.if_then(b.icmp_signed("==", c.get(n_events), a["ev_max"])):
                    last_event = c.isub(c.get(n_events), _i(1))
                    c.put(t, c.load(a["ev_t"], last_event))
                    c.put(ct, _f(0.0))
                    base = c.imul(last_event, n)
                    with c.range(0, n) as i:
                        c.store(c.load(a["ev_y"], c.iadd(base, i)), y, i)
                        c.store(_f(0.0), comp, i)
                    c.put(steps, c.iadd(c.get(steps), _i(1)))
                    c.put(err, c.add(c.get(err), c.add(step_err, c.mul(_f(6.0 * _EPS), xnorm))))
                    c.brk()

        # compensated update of state and time
        dnorm = c.var(_D, _f(0.0))
        with c.range(0, n) as i:
            d = b.call(increment, [X, row(i), p, h])
            c.put(dnorm, c.fmax(c.get(dnorm), c.fabs(d)))
            hi, lo = c.two_sum(c.load(y, i), c.add(d, c.load(comp, i)))
            c.store(hi, y, i)
            c.store(lo, comp, i)
        with b.if_else(last) as (final, going):
            with final:
                c.put(t, t_end)
                c.put(ct, _f(0.0))
                c.put(done, ir.Constant(_BOOL, 1))
            with going:
                tn, low = c.two_sum(c.get(t), h)
                c.put(t, tn)
                c.put(ct, c.add(c.get(ct), low))
        c.put(steps, c.iadd(c.get(steps), _i(1)))
        rounding = c.mul(_f(_EPS), c.add(c.mul(_f(4.0), c.get(dnorm)), c.mul(_f(2.0), xnorm)))
        c.put(err, c.add(c.get(err), c.add(step_err, rounding)))
        with b.if_then(c.lt(b.call(distance2, [y, comp, origin, pos, mu, n, npos]), r2min)):
            c.put(status, _i(COLLISION))
            c.brk()

    samples = a["samples"]
    with b.if_then(c.eq(t_end, _f(0.0))):
        with c.loop() as rest:
            rest.test(b.icmp_signed("<", c.get(isample), n_times))
            base = c.imul(c.get(isample), n)
            with c.range(0, n) as i:
                c.store(_shift_out(c, c.load(y, i), c.load(comp, i), origin, n, i), samples,
                        c.iadd(base, i))
            c.put(isample, c.iadd(c.get(isample), _i(1)))
    with c.range(0, c.get(n_events)) as k:
        base = c.imul(k, n)
        with c.range(0, n) as i:
            at = c.iadd(base, i)
            c.store(_shift_out(c, c.load(a["ev_y"], at), _f(0.0), origin, n, i), a["ev_y"], at)
    ynorm = c.var(_D, _f(0.0))
    with c.range(0, n) as i:
        out = _shift_out(c, c.load(y, i), c.load(comp, i), origin, n, i)
        c.store(out, a["y_out"], i)
        c.store(c.add(c.sub(c.load(y, i), c.load(start, i)),
                      c.sub(c.load(comp, i), c.load(start_lo, i))), a["y_move"], i)
        c.put(ynorm, c.fmax(c.get(ynorm), c.fabs(out)))
    c.put(err, c.add(c.get(err), c.mul(_f(_EPS), c.get(ynorm))))
    c.store(c.get(t), a["out_f"], _i(0))
    c.store(c.get(err), a["out_f"], _i(1))
    for j, v in enumerate((steps, isample, n_events, order_used)):
        c.store(c.get(v), a["out_i"], _i(j), _I64)
    c.ret(c.get(status))
    b.unreachable()
    return fn


def _nextafter(module):
    name = "nextafter"
    fn = module.globals.get(name)
    if fn is None:
        fn = ir.Function(module, ir.FunctionType(_D, [_D, _D]), name)
    return fn


def emit_ir():
    """The LLVM IR text of the stepper module (one exported function, :data:`NAME`)."""
    module = ir.Module(name="taylor_stepper")
    _stepper(module)
    return str(module)


def version():
    """What the stepper's code depends on besides this file: the llvmlite that prints it."""
    return llvmlite.__version__
