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
the arguments :data:`CALL` that change from run to run, then the :data:`SETTINGS` of a model,
tolerances and guards (each a double ``"d"`` or an int64 ``"q"``), then what the run returns,
the doubles ``t`` and the error estimate and the int64 steps, samples written, crossings and
largest order.  ``pointers`` holds the addresses :data:`POINTERS` of C-contiguous arrays:
``y0``, ``y_out``, ``y_move`` ``(n,)``, ``times`` ``(n_times,)``, ``samples`` ``(n_times,
n)``, ``ev_t`` ``(ev_max,)``, ``ev_y`` ``(ev_max, n)``, ``kernels`` int64 ``[address at
p_abs, p_abs, address at p_rel, p_rel, ...]``, ``params``, ``origin`` ``(2, n)``, ``abort``
int64 ``(1,)``, ``X`` ``(n, columns)`` with ``columns = max(p_abs, p_rel) + 1`` (the layout
the kernels were built for) and ``work`` ``(5 n,)`` scratch; ``npos`` is the number of
position components (the collision guard).  The arguments are those of
:func:`orbits.core.single.taylor_run`, which calls it.
"""

from llvmlite import ir

from ..status import COLLISION, INTERRUPTED, MAX_STEPS, NON_FINITE, STEP_UNDERFLOW, SUCCESS
from .builder import BOOL, F64, I64, PTR, Code, f64, function, helper, i64

NAME = "taylor_stepper"

_EPS = 2.220446049250313e-16

#: The frame's first slots, (name, struct code): the arguments of one run.
CALL = (("t_end", "d"), ("ev_value", "d"), ("n_times", "q"), ("ev_comp", "q"), ("ev_dir", "q"),
        ("ev_max", "q"))
#: The slots after :data:`CALL`: the settings that many runs share.
SETTINGS = (("mu", "d"), ("rtol", "d"), ("atol", "d"), ("min_radius", "d"), ("max_steps", "q"),
            ("n", "q"), ("columns", "q"), ("npos", "q"))
#: The slot of the first result (``t``; then the error estimate, steps, samples written,
#: crossings and largest order).
RESULTS = len(CALL) + len(SETTINGS)
#: The arrays whose addresses ``pointers`` holds, in order.
POINTERS = ("y0", "times", "y_out", "y_move", "samples", "ev_t", "ev_y", "kernels", "params",
            "origin", "abort", "X", "work")


def _increment(module):
    """``sum_{k=1..p} X[row + k] tau^k`` (Horner), ``row`` the offset of the component's row."""
    fn, a, c = helper(module, "increment", F64,
                       [("X", PTR), ("row", I64), ("p", I64), ("tau", F64)])
    acc = c.var(F64, c.load(a["X"], c.iadd(a["row"], a["p"])))
    with c.range(c.isub(a["p"], i64(1)), 0, -1) as k:
        c.put(acc, c.add(c.mul(c.get(acc), a["tau"]), c.load(a["X"], c.iadd(a["row"], k))))
    c.ret(c.mul(c.get(acc), a["tau"]))
    c.b.unreachable()
    return fn


def _poly_and_slope(module):
    """Value increment and time derivative of a row of the step polynomial at tau (the
    derivative into ``*slope``)."""
    fn, a, c = helper(module, "poly_and_slope", F64,
                       [("X", PTR), ("row", I64), ("p", I64), ("tau", F64), ("slope", PTR)])
    v = c.var(F64, c.load(a["X"], c.iadd(a["row"], a["p"])))
    d = c.var(F64, f64(0.0))
    with c.range(c.isub(a["p"], i64(1)), -1, -1) as k:
        c.put(d, c.add(c.mul(c.get(d), a["tau"]), c.get(v)))
        c.put(v, c.add(c.mul(c.get(v), a["tau"]), c.load(a["X"], c.iadd(a["row"], k))))
    c.b.store(c.get(d), a["slope"])
    c.ret(c.sub(c.get(v), c.load(a["X"], a["row"])))
    c.b.unreachable()
    return fn


def _locate(module, poly_and_slope):
    """Root in (0, h] of ``offset + increment(tau)`` between ``g0`` and ``g1`` of opposite
    signs (or ``g1 = 0``): Newton steps in ``s = tau / h`` inside a shrinking bracket."""
    fn, a, c = helper(module, "locate", F64,
                       [("X", PTR), ("row", I64), ("p", I64), ("h", F64), ("g0", F64),
                        ("g1", F64), ("offset", F64)])
    h = a["h"]
    with c.b.if_then(c.eq(a["g1"], f64(0.0))):
        c.ret(h)
    lo = c.var(F64, f64(0.0))
    hi = c.var(F64, f64(1.0))
    glo = c.var(F64, a["g0"])
    s = c.var(F64, c.div(a["g0"], c.sub(a["g0"], a["g1"])))
    slope = c.var(F64)
    tol = f64(2.0 * _EPS)
    with c.range(0, 100):
        inc = c.b.call(poly_and_slope, [a["X"], a["row"], a["p"], c.mul(c.get(s), h), slope])
        g = c.add(a["offset"], inc)
        with c.b.if_then(c.eq(g, f64(0.0))):
            c.ret(c.mul(c.get(s), h))
        same = c.b.icmp_unsigned("==", c.lt(g, f64(0.0)), c.lt(c.get(glo), f64(0.0)))
        with c.b.if_else(same) as (then, otherwise):
            with then:
                c.put(lo, c.get(s))
                c.put(glo, g)
            with otherwise:
                c.put(hi, c.get(s))
        sl = c.get(slope)
        ds = c.b.select(c.ne(sl, f64(0.0)), c.div(g, c.mul(sl, h)), f64(float("inf")))
        s_new = c.var(F64, c.sub(c.get(s), ds))
        inside = c.b.and_(c.lt(c.get(lo), c.get(s_new)), c.lt(c.get(s_new), c.get(hi)))
        with c.b.if_then(c.b.not_(inside)):
            c.put(s_new, c.mul(f64(0.5), c.add(c.get(lo), c.get(hi))))
        small = c.le(c.fabs(c.sub(c.get(s_new), c.get(s))),
                     c.mul(tol, c.fmax(c.fabs(c.get(s)), f64(1e-300))))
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
    fn, a, c = helper(module, "distance2", F64,
                       [("y", PTR), ("comp", PTR), ("origin", PTR), ("pos", PTR),
                        ("mu", F64), ("n", I64), ("npos", I64)])
    with c.range(0, a["npos"]) as i:
        c.store(_shift_out(c, c.load(a["y"], i), c.load(a["comp"], i), a["origin"], a["n"], i),
                a["pos"], i)
    pos = a["pos"]
    y0, y1 = c.load(pos, i64(0)), c.load(pos, i64(1))
    s = c.var(F64, c.mul(y1, y1))
    with c.b.if_then(c.b.icmp_signed("==", a["npos"], i64(3))):
        y2 = c.load(pos, i64(2))
        c.put(s, c.add(c.get(s), c.mul(y2, y2)))
    x1 = c.add(y0, a["mu"])
    x2 = c.add(c.sub(y0, f64(1.0)), a["mu"])
    d1 = c.add(c.mul(x1, x1), c.get(s))
    d2 = c.add(c.mul(x2, x2), c.get(s))
    c.ret(c.fmin(d1, d2))
    c.b.unreachable()
    return fn


def _crossing(module, increment, locate):
    """Record in row k of ``ev_t`` / ``ev_y`` a kept crossing of ``y[c] = value + value_lo``
    inside the step; 1 when there is one, else 0."""
    fn, a, c = helper(module, "crossing", I64,
                       [("X", PTR), ("columns", I64), ("y", PTR), ("comp", PTR),
                        ("n", I64), ("p", I64), ("h", F64), ("direction", F64), ("t", F64),
                        ("ct", F64), ("c", I64), ("value", F64), ("value_lo", F64),
                        ("want", I64), ("ev_t", PTR), ("ev_y", PTR), ("k", I64)])
    X, cols, y, comp = a["X"], a["columns"], a["y"], a["comp"]
    row = c.imul(a["c"], cols)
    off = c.add(c.sub(c.load(y, a["c"]), a["value"]), c.sub(c.load(comp, a["c"]), a["value_lo"]))
    g1 = c.add(off, c.b.call(increment, [X, row, a["p"], a["h"]]))
    change = c.b.or_(c.eq(g1, f64(0.0)),
                     c.b.icmp_unsigned("!=", c.lt(off, f64(0.0)), c.lt(g1, f64(0.0))))
    with c.b.if_then(c.b.or_(c.eq(off, f64(0.0)), c.b.not_(change))):
        c.ret(i64(0))
    want = a["want"]
    with c.b.if_then(c.b.icmp_signed("!=", want, i64(0))):
        sign = c.mul(c.mul(c.sub(g1, off), a["direction"]), c.tofloat(want))
        with c.b.if_then(c.le(sign, f64(0.0))):
            c.ret(i64(0))
    tau = c.b.call(locate, [X, row, a["p"], a["h"], off, g1, off])
    c.store(c.add(a["t"], c.add(tau, a["ct"])), a["ev_t"], a["k"])
    base = c.imul(a["k"], a["n"])
    with c.range(0, a["n"]) as i:
        inc = c.b.call(increment, [X, c.imul(i, cols), a["p"], tau])
        c.store(c.add(c.load(y, i), c.add(inc, c.load(comp, i))), a["ev_y"], c.iadd(base, i))
    c.ret(i64(1))
    c.b.unreachable()
    return fn


def _stepper(module):
    """The stepper (module notes), transcribed from the numba stepper kept as the tests'
    reference (``tests/reference/taylor_stepper.py``)."""
    fn, args = function(module, NAME, I64, [("frame", PTR), ("pointers", PTR)])
    c = Code(fn)
    frame = args["frame"]
    a = {name: c.load(frame, i64(j), F64 if code == "d" else I64)
         for j, (name, code) in enumerate(CALL + SETTINGS)}
    a.update({name: c.b.inttoptr(c.load(args["pointers"], i64(j), I64), PTR)
              for j, name in enumerate(POINTERS)})
    a["out_f"] = c.at(frame, i64(RESULTS))
    a["out_i"] = c.at(frame, i64(RESULTS + 2))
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
    pos = c.at(work, c.imul(i64(2), n))
    start = c.at(work, c.imul(i64(3), n))
    start_lo = c.at(work, c.imul(i64(4), n))
    kernels = a["kernels"]
    k_abs, p_abs = c.load(kernels, i64(0), I64), c.load(kernels, i64(1), I64)
    k_rel, p_rel = c.load(kernels, i64(2), I64), c.load(kernels, i64(3), I64)
    kernel_type = ir.FunctionType(ir.VoidType(), [PTR, PTR])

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

    t = c.var(F64, f64(0.0))
    ct = c.var(F64, f64(0.0))
    steps = c.var(I64, i64(0))
    err = c.var(F64, f64(0.0))
    isample = c.var(I64, i64(0))
    n_events = c.var(I64, i64(0))
    order_used = c.var(I64, i64(0))
    status = c.var(I64, i64(SUCCESS))
    t_end = a["t_end"]
    direction = b.select(c.ge(t_end, f64(0.0)), f64(1.0), f64(-1.0))
    r2min = c.mul(a["min_radius"], a["min_radius"])
    p_factor = c.var(I64, i64(0))
    factor = c.var(F64, f64(0.0))
    done = c.var(BOOL, c.eq(t_end, f64(0.0)))
    mu, npos = a["mu"], a["npos"]
    with b.if_then(c.lt(b.call(distance2, [y, comp, origin, pos, mu, n, npos]), r2min)):
        c.put(status, i64(COLLISION))
        c.put(done, ir.Constant(BOOL, 1))
    rtol, atol = a["rtol"], a["atol"]
    times, n_times = a["times"], a["n_times"]
    xnorm_v = c.var(F64)
    p_v = c.var(I64)
    scale_v = c.var(F64)
    tau_v = c.var(F64)
    with c.loop() as main:
        main.test(b.not_(c.get(done)))
        with b.if_then(b.icmp_signed(">=", c.get(steps), a["max_steps"])):
            c.put(status, i64(MAX_STEPS))
            c.brk()
        with b.if_then(b.icmp_signed("!=", c.load(a["abort"], i64(0), I64), i64(0))):
            c.put(status, i64(INTERRUPTED))
            c.brk()
        c.put(xnorm_v, f64(0.0))
        with c.range(0, n) as i:
            c.put(xnorm_v, c.fmax(c.get(xnorm_v), c.fabs(c.load(y, i))))
        xnorm = c.get(xnorm_v)
        with b.if_else(c.le(c.mul(rtol, xnorm), atol)) as (absolute, relative):
            with absolute:
                c.put(p_v, p_abs)
                c.put(scale_v, f64(1.0))
            with relative:
                c.put(p_v, p_rel)
                c.put(scale_v, xnorm)
        p, scale = c.get(p_v), c.get(scale_v)
        with b.if_then(b.icmp_signed("!=", p, c.get(p_factor))):
            c.put(p_factor, p)
            c.put(factor, c.intrinsic("llvm.exp", c.sub(f64(-2.0), c.div(
                f64(0.7), c.tofloat(c.isub(p, i64(1)))))))
        c.put(order_used, c.imax(c.get(order_used), p))
        with c.range(0, n) as i:
            c.store(c.load(y, i), X, row(i))
        address = b.select(b.icmp_signed("==", p, p_abs), k_abs, k_rel)
        b.call(b.inttoptr(address, kernel_type.as_pointer()), [X, a["params"]])

        # the Jorba-Zou step from the last two coefficients
        n1 = c.var(F64, f64(0.0))
        n2v = c.var(F64, f64(0.0))
        pm1 = c.isub(p, i64(1))
        with c.range(0, n) as i:
            a1 = c.fabs(c.load(X, xk(i, pm1)))
            a2 = c.fabs(c.load(X, xk(i, p)))
            with b.if_then(b.not_(c.le(a1, c.get(n1)))):
                c.put(n1, a1)
            with b.if_then(b.not_(c.le(a2, c.get(n2v)))):
                c.put(n2v, a2)
        with b.if_then(b.not_(c.isfinite(c.get(n1)))):
            c.put(n2v, c.get(n1))
        log_rho = c.var(F64, f64(float("inf")))
        with b.if_then(c.gt(c.get(n1), f64(0.0))):
            c.put(log_rho, c.div(c.intrinsic("llvm.log", c.div(scale, c.get(n1))),
                                 c.tofloat(pm1)))
        with b.if_then(c.gt(c.get(n2v), f64(0.0))):
            c.put(log_rho, c.fmin(c.get(log_rho), c.div(
                c.intrinsic("llvm.log", c.div(scale, c.get(n2v))), c.tofloat(p))))
        rho = c.intrinsic("llvm.exp", c.get(log_rho))
        h_abs_v = c.var(F64, c.mul(rho, c.get(factor)))
        n2 = c.get(n2v)
        with b.if_then(b.not_(c.isfinite(n2))):
            c.put(status, i64(NON_FINITE))
            c.brk()
        remaining = c.mul(direction, c.sub(c.sub(t_end, c.get(t)), c.get(ct)))
        last = c.ge(c.get(h_abs_v), remaining)
        with b.if_else(last) as (clamp, check):
            with clamp:
                c.put(h_abs_v, remaining)
            with check:
                tv = c.get(t)
                nxt = b.call(_nextafter(module), [tv, c.mul(direction, f64(float("inf")))])
                with b.if_then(c.lt(c.get(h_abs_v), c.mul(f64(10.0), c.fabs(c.sub(nxt, tv))))):
                    c.put(status, i64(STEP_UNDERFLOW))
                    c.brk()
        h_abs = c.get(h_abs_v)
        h = c.mul(direction, h_abs)

        # samples in (t, t + h] (and t = 0 before the first step)
        with c.loop() as sampling:
            more = b.icmp_signed("<", c.get(isample), n_times)
            inside = c.var(BOOL, ir.Constant(BOOL, 0))
            with b.if_then(more):
                ts = c.load(times, c.get(isample))
                within = c.le(c.mul(direction, c.sub(c.sub(c.sub(ts, c.get(t)), c.get(ct)), h)),
                              f64(0.0))
                c.put(inside, b.or_(last, within))
            sampling.test(c.get(inside))
            ts = c.load(times, c.get(isample))
            c.put(tau_v, c.sub(c.sub(ts, c.get(t)), c.get(ct)))
            with b.if_then(b.and_(last, c.gt(c.mul(direction, c.sub(c.get(tau_v), h)),
                                             f64(0.0)))):
                c.put(tau_v, h)
            base = c.imul(c.get(isample), n)
            with c.range(0, n) as i:
                inc = b.call(increment, [X, row(i), p, c.get(tau_v)])
                c.store(_shift_out(c, c.load(y, i), c.add(inc, c.load(comp, i)), origin, n, i),
                        a["samples"], c.iadd(base, i))
            c.put(isample, c.iadd(c.get(isample), i64(1)))

        # an event: a sign change of y[c] - value over the step
        step_err = c.mul(c.mul(n2, c.int_power(h_abs, p)),
                         c.fmin(f64(1.0), c.div(h_abs, rho)))
        with b.if_then(b.icmp_signed(">", a["ev_max"], i64(0))):
            found = b.call(crossing, [X, cols, y, comp, n, p, h, direction, c.get(t), c.get(ct),
                                      ec, ev_hi, ev_lo, a["ev_dir"], a["ev_t"], a["ev_y"],
                                      c.get(n_events)])
            with b.if_then(b.icmp_signed("!=", found, i64(0))):
                c.put(n_events, c.iadd(c.get(n_events), i64(1)))
                with b.if_then(b.icmp_signed("==", c.get(n_events), a["ev_max"])):
                    last_event = c.isub(c.get(n_events), i64(1))
                    c.put(t, c.load(a["ev_t"], last_event))
                    c.put(ct, f64(0.0))
                    base = c.imul(last_event, n)
                    with c.range(0, n) as i:
                        c.store(c.load(a["ev_y"], c.iadd(base, i)), y, i)
                        c.store(f64(0.0), comp, i)
                    c.put(steps, c.iadd(c.get(steps), i64(1)))
                    c.put(err, c.add(c.get(err), c.add(step_err, c.mul(f64(6.0 * _EPS), xnorm))))
                    c.brk()

        # compensated update of state and time
        dnorm = c.var(F64, f64(0.0))
        with c.range(0, n) as i:
            d = b.call(increment, [X, row(i), p, h])
            c.put(dnorm, c.fmax(c.get(dnorm), c.fabs(d)))
            hi, lo = c.two_sum(c.load(y, i), c.add(d, c.load(comp, i)))
            c.store(hi, y, i)
            c.store(lo, comp, i)
        with b.if_else(last) as (final, going):
            with final:
                c.put(t, t_end)
                c.put(ct, f64(0.0))
                c.put(done, ir.Constant(BOOL, 1))
            with going:
                tn, low = c.two_sum(c.get(t), h)
                c.put(t, tn)
                c.put(ct, c.add(c.get(ct), low))
        c.put(steps, c.iadd(c.get(steps), i64(1)))
        rounding = c.mul(f64(_EPS), c.add(c.mul(f64(4.0), c.get(dnorm)), c.mul(f64(2.0), xnorm)))
        c.put(err, c.add(c.get(err), c.add(step_err, rounding)))
        with b.if_then(c.lt(b.call(distance2, [y, comp, origin, pos, mu, n, npos]), r2min)):
            c.put(status, i64(COLLISION))
            c.brk()

    samples = a["samples"]
    with b.if_then(c.eq(t_end, f64(0.0))):
        with c.loop() as rest:
            rest.test(b.icmp_signed("<", c.get(isample), n_times))
            base = c.imul(c.get(isample), n)
            with c.range(0, n) as i:
                c.store(_shift_out(c, c.load(y, i), c.load(comp, i), origin, n, i), samples,
                        c.iadd(base, i))
            c.put(isample, c.iadd(c.get(isample), i64(1)))
    with c.range(0, c.get(n_events)) as k:
        base = c.imul(k, n)
        with c.range(0, n) as i:
            at = c.iadd(base, i)
            c.store(_shift_out(c, c.load(a["ev_y"], at), f64(0.0), origin, n, i), a["ev_y"], at)
    ynorm = c.var(F64, f64(0.0))
    with c.range(0, n) as i:
        out = _shift_out(c, c.load(y, i), c.load(comp, i), origin, n, i)
        c.store(out, a["y_out"], i)
        c.store(c.add(c.sub(c.load(y, i), c.load(start, i)),
                      c.sub(c.load(comp, i), c.load(start_lo, i))), a["y_move"], i)
        c.put(ynorm, c.fmax(c.get(ynorm), c.fabs(out)))
    c.put(err, c.add(c.get(err), c.mul(f64(_EPS), c.get(ynorm))))
    c.store(c.get(t), a["out_f"], i64(0))
    c.store(c.get(err), a["out_f"], i64(1))
    for j, v in enumerate((steps, isample, n_events, order_used)):
        c.store(c.get(v), a["out_i"], i64(j), I64)
    c.ret(c.get(status))
    b.unreachable()
    return fn


def _nextafter(module):
    name = "nextafter"
    fn = module.globals.get(name)
    if fn is None:
        fn = ir.Function(module, ir.FunctionType(F64, [F64, F64]), name)
    return fn


def emit_ir():
    """The LLVM IR text of the stepper module (one exported function, :data:`NAME`)."""
    module = ir.Module(name="taylor_stepper")
    _stepper(module)
    return str(module)
