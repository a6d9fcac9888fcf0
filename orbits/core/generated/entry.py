"""The compiled entry of a single Taylor run: a CPython function (``METH_FASTCALL``) that takes
the state array and the duration as Python objects, checks and copies them into the stepper's
frame and runs the stepper with the GIL released, in place of the Python packing and the
ctypes call (:mod:`orbits.core.single`).

Why: a one-period orbit takes the stepper a few microseconds, so that packing the arguments
with :mod:`struct`, calling through ctypes and checking the state in Python are a visible part
of a propagation (``python benchmarks/bench_integrate.py``).  The entry reads the objects in
place: ``ob_type`` of every object (offset 8), a float's value (offset 16) and a numpy array's
``data``, ``nd``, ``dimensions``, ``strides`` and ``descr`` (offsets 16, 24, 32, 40, 56 of
``PyArrayObject_fields``, the layout that every compiled numpy extension reads through
numpy's inline accessors).  The layout is checked on live objects before the entry is used
(:func:`orbits.core.single.layout_ok`).  Where it differs, or where the arguments are anything
but a 1-D float64 array of the frame's state size with finite values and a finite float, the
entry returns -1 and the caller takes the Python path, which validates and reports.

Signature::

    PyObject *taylor_entry(PyObject *frame, PyObject *const *args, Py_ssize_t nargs)

``frame`` is the float64 array of the frame (its ``self``), whose first :data:`HEADER` slots
hold, as int64, the addresses named by :data:`HEADER_NAMES` and the bound state size ``n``
and vector size ``width`` (``width > n``: the STM, started from the identity).  ``args`` is
``(state, duration)``.  Returns a new int (``PyLong_FromLongLong``): the stepper's status, or
-1.  The C functions come from the header, so the object code holds no address of this
process and is cached like the stepper.
"""

from llvmlite import ir

from .builder import F64, I64, PTR, Code, f64, function, i64

NAME = "taylor_entry"

#: The frame's header, in int64 slots: addresses of the stepper, its pointer table, the
#: C-API functions and type objects, then the sizes bound (written by the frame).
HEADER_NAMES = ("stepper", "pointers", "save_thread", "restore_thread", "long_from",
                "ndarray", "float64", "float", "n", "width")
HEADER = len(HEADER_NAMES)
_H = {name: j for j, name in enumerate(HEADER_NAMES)}
I32 = ir.IntType(32)
I8 = ir.IntType(8)


def _field(c, obj, offset, typ):
    """The member of type ``typ`` at byte ``offset`` of the object ``obj``."""
    at = c.b.gep(obj, [i64(offset)], inbounds=True, source_etype=I8)
    return c.b.load(at, typ=typ)


def emit_ir(y0_at, slots_at, call_slots):
    """The module's IR text.  ``y0_at`` and ``slots_at``: the slot of the frame's array where
    the initial vector of ``n`` (ending there: it starts at ``y0_at - width``) and the
    stepper's slots begin; ``call_slots`` the stepper's per-run slots (``t_end`` first, the
    others set to zero: no samples, no events)."""
    module = ir.Module(name=NAME)
    fn, a = function(module, NAME, PTR, [("frame", PTR), ("args", PTR), ("nargs", I64)])
    c = Code(fn)
    b = c.b
    base = _field(c, a["frame"], 16, PTR)

    def header(name, typ=I64):
        return c.load(base, i64(_H[name]), typ)

    long_from = b.inttoptr(header("long_from"), ir.FunctionType(PTR, [I64]).as_pointer())
    refuse = fn.append_basic_block("refuse")

    def unless(cond):
        go = fn.append_basic_block("go")
        b.cbranch(cond, go, refuse)
        b.position_at_end(go)

    unless(b.icmp_signed("==", a["nargs"], i64(2)))
    state = c.load(a["args"], i64(0), PTR)
    duration = c.load(a["args"], i64(1), PTR)
    unless(b.icmp_unsigned("==", b.ptrtoint(_field(c, duration, 8, PTR), I64), header("float")))
    t_end = _field(c, duration, 16, F64)
    unless(c.isfinite(t_end))
    unless(b.icmp_unsigned("==", b.ptrtoint(_field(c, state, 8, PTR), I64), header("ndarray")))
    unless(b.icmp_signed("==", _field(c, state, 24, I32), ir.Constant(I32, 1)))
    unless(b.icmp_unsigned("==", b.ptrtoint(_field(c, state, 56, PTR), I64), header("float64")))
    n = header("n")
    unless(b.icmp_signed("==", c.load(_field(c, state, 32, PTR), i64(0), I64), n))
    stride = c.load(_field(c, state, 40, PTR), i64(0), I64)
    data = _field(c, state, 16, PTR)
    width = header("width")
    y0 = c.at(base, c.isub(i64(y0_at), width))
    with c.range(0, n) as i:
        at = b.gep(data, [b.mul(i, stride)], inbounds=True, source_etype=I8)
        v = b.load(at, typ=F64)
        v.align = 1  # any stride of a float64 view
        with b.if_then(b.not_(c.isfinite(v))):
            b.branch(refuse)
            b.position_at_end(fn.append_basic_block("unreachable"))
        c.store(v, y0, i)
    with c.range(n, width) as i:  # the STM's initial value, row-major identity
        k = c.isub(i, n)
        diagonal = b.icmp_signed("==", b.sdiv(k, n), b.srem(k, n))
        c.store(b.select(diagonal, f64(1.0), f64(0.0)), y0, i)
    slots = c.at(base, i64(slots_at))
    c.store(t_end, slots, i64(0))
    for j, code in enumerate(call_slots[1:], start=1):
        if code == "d":
            c.store(f64(0.0), slots, i64(j))
        else:
            c.store(i64(0), slots, i64(j), I64)
    save = b.inttoptr(header("save_thread"), ir.FunctionType(PTR, []).as_pointer())
    restore = b.inttoptr(header("restore_thread"),
                         ir.FunctionType(ir.VoidType(), [PTR]).as_pointer())
    run = b.inttoptr(header("stepper"), ir.FunctionType(I64, [PTR, PTR]).as_pointer())
    thread = b.call(save, [])
    status = b.call(run, [slots, b.inttoptr(header("pointers"), PTR)])
    b.call(restore, [thread])
    b.ret(b.call(long_from, [status]))
    b.position_at_end(refuse)
    b.ret(b.call(long_from, [i64(-1)]))
    return str(module)
