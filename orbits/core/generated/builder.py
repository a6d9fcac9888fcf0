"""A small layer over llvmlite's IR builder for code written like numba's Python: variables on
the stack (promoted to registers by the optimiser), element access through opaque pointers,
``for`` and ``while`` loops with ``break``, and numba's float semantics (ordered comparisons,
``!=`` unordered, ``max(a, b)`` as ``b if b > a else a``, a float to an integer power by
square and multiply), so that generated code gives numba's numbers bit for bit.
"""

from llvmlite import ir

F64 = ir.DoubleType()
I64 = ir.IntType(64)
BOOL = ir.IntType(1)
PTR = ir.PointerType()


def f64(v):
    return ir.Constant(F64, v)


def i64(v):
    return ir.Constant(I64, v)


class Code:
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

    def at(self, ptr, index, typ=F64):
        return self.b.gep(ptr, [index], inbounds=True, source_etype=typ)

    def load(self, ptr, index, typ=F64):
        return self.b.load(self.at(ptr, index, typ), typ=typ)

    def store(self, value, ptr, index, typ=F64):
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
        fn = self.fn.module.declare_intrinsic(name, [F64])
        return self.b.call(fn, list(args))

    def fabs(self, a):
        return self.intrinsic("llvm.fabs", a)

    def isfinite(self, a):
        return self.b.fcmp_ordered("!=", self.fabs(a), f64(float("inf")))

    def fmax(self, acc, v):
        """numba's ``max(acc, v)``: ``v if v > acc else acc``."""
        return self.b.select(self.gt(v, acc), v, acc)

    def fmin(self, acc, v):
        """numba's ``min(acc, v)``: ``v if v < acc else acc``."""
        return self.b.select(self.lt(v, acc), v, acc)

    def imax(self, acc, v):
        return self.b.select(self.b.icmp_signed(">", v, acc), v, acc)

    def tofloat(self, a):
        return self.b.sitofp(a, F64)

    def two_sum(self, a, c):
        s = self.add(a, c)
        bb = self.sub(s, a)
        return s, self.add(self.sub(a, self.sub(s, bb)), self.sub(c, bb))

    def int_power(self, a, p):
        """``a ** p`` for an int64 ``p >= 0`` as numba computes it (square and multiply)."""
        r = self.var(F64, f64(1.0))
        base = self.var(F64, a)
        e = self.var(I64, p)
        with self.loop() as top:
            top.test(self.b.icmp_signed("!=", self.get(e), i64(0)))
            odd = self.b.icmp_signed("!=", self.b.and_(self.get(e), i64(1)), i64(0))
            with self.b.if_then(odd):
                self.put(r, self.mul(self.get(r), self.get(base)))
            self.put(e, self.b.ashr(self.get(e), i64(1)))
            self.put(base, self.mul(self.get(base), self.get(base)))
        return self.get(r)

    # control flow
    def loop(self):
        return Loop(self)

    def range(self, start, stop, step=1):
        """``for i in range(start, stop, step)`` (step a Python int): a context manager giving
        the index variable's current value."""
        return Range(self, start, stop, step)

    def brk(self):
        """``break`` out of the innermost loop."""
        self.b.branch(self._exits[-1])
        self.b.position_at_end(self.fn.append_basic_block("after_break"))

    def ret(self, value):
        self.b.ret(value)
        self.b.position_at_end(self.fn.append_basic_block("after_return"))


class Loop:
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


class Range:
    def __init__(self, code, start, stop, step):
        self.code, self.start, self.stop, self.step = code, start, stop, step

    def __enter__(self):
        c = self.code
        self.i = c.var(I64, self.start if isinstance(self.start, ir.Value) else i64(self.start))
        self.loop = c.loop().__enter__()
        stop = self.stop if isinstance(self.stop, ir.Value) else i64(self.stop)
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
        c.put(self.i, c.iadd(c.get(self.i), i64(self.step)))
        self.loop.__exit__(*exc)
        return False


def function(module, name, ret, params):
    fn = ir.Function(module, ir.FunctionType(ret, [t for _, t in params]), name)
    for arg, (pname, _) in zip(fn.args, params):
        arg.name = pname
    return fn, {p: a for (p, _), a in zip(params, fn.args)}


def helper(module, name, ret, params):
    fn, args = function(module, name, ret, params)
    fn.linkage = "internal"
    return fn, args, Code(fn)
