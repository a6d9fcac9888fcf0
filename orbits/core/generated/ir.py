"""The LLVM IR text of a Taylor kernel: the straight-line program of a decomposition
(:func:`orbits.core.generated.decomposition.program`) translated instruction by instruction,
on ``double`` or ``<w x double>`` values, optionally with the orders from 3 on in loops over
a coefficient table (:class:`_Looped`); the function's signature and layout are those of
:mod:`orbits.core.generated.llvm`, which compiles it.
"""

import struct

from .decomposition import program


def _literal(v):
    """A double as an LLVM hexadecimal literal (exact)."""
    return f"0x{struct.unpack('<Q', struct.pack('<d', v))[0]:016X}"


def _types(width):
    t = "double" if width == 1 else f"<{width} x double>"
    suffix = "f64" if width == 1 else f"v{width}f64"
    mask = "i1" if width == 1 else f"<{width} x i1>"
    zero = "0.0" if width == 1 else "zeroinitializer"
    return t, suffix, mask, zero


def _splat(lit, width):
    return lit if width == 1 else "<" + ", ".join([f"double {lit}"] * width) + ">"


def _straight(code, width, stride):
    """IR lines of a straight-line program, and the IR value of each of its results."""
    t, suffix, mask, zero = _types(width)
    val = [None] * len(code)
    out = []
    ap = out.append
    for i, ins in enumerate(code):
        kind = ins[0]
        r = f"%v{i}"
        if kind == "const":
            val[i] = _splat(_literal(ins[1]), width)
            continue
        if kind in ("add", "sub", "mul", "div"):
            ap(f"  {r} = f{kind} {t} {val[ins[1]]}, {val[ins[2]]}")
        elif kind == "fma":
            ap(f"  {r} = call {t} @llvm.fma.{suffix}({t} {val[ins[1]]}, {t} {val[ins[2]]}, "
               f"{t} {val[ins[3]]})")
        elif kind == "neg":
            ap(f"  {r} = fneg {t} {val[ins[1]]}")
        elif kind == "sqrt":
            ap(f"  {r} = call {t} @llvm.sqrt.{suffix}({t} {val[ins[1]]})")
        elif kind == "pow":
            ap(f"  {r} = call {t} @llvm.pow.{suffix}({t} {val[ins[1]]}, {t} {val[ins[2]]})")
        elif kind == "select":
            ap(f"  %c{i} = fcmp ole {t} {val[ins[1]]}, {zero}")
            ap(f"  {r} = select {mask} %c{i}, {t} {val[ins[2]]}, {t} {val[ins[3]]}")
        elif kind == "load":
            ap(f"  %g{i} = getelementptr inbounds double, ptr %X, i64 {ins[1] * stride}")
            ap(f"  {r} = load {t}, ptr %g{i}, align 8")
        elif kind == "param":
            ap(f"  %g{i} = getelementptr inbounds double, ptr %P, i64 {ins[1] * width}")
            ap(f"  {r} = load {t}, ptr %g{i}, align 8")
        elif kind == "store":
            ap(f"  %g{i} = getelementptr inbounds double, ptr %X, "
               f"i64 {ins[1] * stride + ins[2] * width}")
            ap(f"  store {t} {val[ins[3]]}, ptr %g{i}, align 8")
        else:
            raise ValueError(f"unknown instruction {kind!r}")
        val[i] = r
    return out, val


def _module(name, width, body):
    t, suffix, _, _ = _types(width)
    return "\n".join([
        f"define void @{name}(ptr noalias nocapture %X, ptr noalias nocapture readonly %P) #0 {{",
        "entry:", *body, "  ret void", "}",
        f"declare {t} @llvm.sqrt.{suffix}({t})",
        f"declare {t} @llvm.pow.{suffix}({t}, {t})",
        f"declare {t} @llvm.fma.{suffix}({t}, {t}, {t})",
        "attributes #0 = { nounwind }", ""])


def emit_ir(dec, p, width, name, columns=None, looped=False):
    """The LLVM IR module text of the Taylor kernel (module notes) for ``dec`` to order ``p``,
    rows of ``columns`` coefficients (default ``p + 1``).

    ``looped``: orders 0..2 straight-line, the orders from 3 on in a loop over the order whose
    body runs each slot's recurrence with its sums as loops, over a coefficient table on the
    stack (:class:`_Looped`).  The same operations in the same order as the straight-line
    program with one chain per sum (``program(..., split=False)``): bit-identical results, in
    code whose size does not grow with the order.
    """
    stride = (columns or p + 1) * width
    k0 = 3
    if not looped or p <= k0:
        return _module(name, width, _straight(program(dec, p), width, stride)[0])
    code, c, aux = program(dec, k0, tables=True, split=False)
    lines, val = _straight(code, width, stride)
    body = _Looped(dec, p, width, stride, val, c, aux, lines, k0).emit()
    return _module(name, width, body)


_FUSED = 8  # sums per fused loop: their accumulators and operands stay in registers


class _Looped:
    """Emitter of the looped orders k0..p-1 (see :func:`emit_ir`): the coefficients of the
    slots that vary in time are kept in a table ``T[slot, k]`` on the stack (the state's in
    X); order-0 quantities are the straight-line part's values."""

    def __init__(self, dec, p, width, stride, val, c, aux, lines, k0):
        self.dec, self.p, self.w, self.stride, self.k0 = dec, p, width, stride, k0
        self.t, self.suffix, self.mask, self.zero = _types(width)
        self.val = val
        self.c0 = [None if row[0] is None else val[row[0]] for row in c]
        self.aux = [self._values(a) for a in aux]
        self.out = lines
        self.n_tmp = 0
        self.rows = {}
        for s in range(dec.n, len(dec.ops)):
            if not dec.invariant[s]:
                self.rows[s] = len(self.rows)
        self.prefix = c  # the straight-line orders, to copy into the table

    def _values(self, a):
        if a is None:
            return None
        if isinstance(a, (list, tuple)):
            return type(a)(self._values(x) for x in a)
        return self.val[a]

    def tmp(self, stem="t"):
        self.n_tmp += 1
        return f"%L{stem}{self.n_tmp}"  # L: apart from the straight-line part's names

    def ap(self, line):
        self.out.append("  " + line)

    def label(self, name):
        self.out.append(f"{name}:")
        self.block = name

    # -- values ---------------------------------------------------------------------------
    def addr(self, slot, kidx):
        """Pointer to coefficient kidx (an i64 IR value or int) of a varying slot."""
        w = self.w
        if slot < self.dec.n:
            base, off = "%X", slot * self.stride
        else:
            base, off = "%T", self.rows[slot] * (self.p + 1) * w
        if isinstance(kidx, int):
            idx = str(off + kidx * w)
        else:
            kw = kidx
            if w > 1:
                kw = self.tmp("i")
                self.ap(f"{kw} = mul i64 {kidx}, {w}")
            idx = self.tmp("i")
            self.ap(f"{idx} = add i64 {kw}, {off}")
        g = self.tmp("g")
        self.ap(f"{g} = getelementptr inbounds double, ptr {base}, i64 {idx}")
        return g

    def load(self, slot, kidx):
        """Coefficient kidx of a slot; its order-0 value for kidx == 0 (an int)."""
        if isinstance(kidx, int) and kidx == 0:
            return self.c0[slot]
        g = self.addr(slot, kidx)
        r = self.tmp("l")
        self.ap(f"{r} = load {self.t}, ptr {g}, align 8")
        return r

    def store(self, slot, kidx, v):
        g = self.addr(slot, kidx)
        self.ap(f"store {self.t} {v}, ptr {g}, align 8")

    def op(self, kind, *args):
        r = self.tmp()
        t = self.t
        if kind == "fma":
            self.ap(f"{r} = call {t} @llvm.fma.{self.suffix}({t} {args[0]}, {t} {args[1]}, "
                    f"{t} {args[2]})")
        elif kind == "neg":
            self.ap(f"{r} = fneg {t} {args[0]}")
        else:
            self.ap(f"{r} = f{kind} {t} {args[0]}, {args[1]}")
        return r

    def const(self, v):
        return _splat(_literal(v), self.w)

    def splat(self, scalar):
        """A double IR value on every lane."""
        if self.w == 1:
            return scalar
        a, r = self.tmp(), self.tmp()
        self.ap(f"{a} = insertelement {self.t} poison, double {scalar}, i64 0")
        self.ap(f"{r} = shufflevector {self.t} {a}, {self.t} poison, <{self.w} x i32> "
                f"zeroinitializer")
        return r

    def as_double(self, i64):
        r = self.tmp("f")
        self.ap(f"{r} = sitofp i64 {i64} to double")
        return r

    def isub(self, a, b):
        r = self.tmp("i")
        self.ap(f"{r} = sub i64 {a}, {b}")
        return r

    def iadd(self, a, b):
        r = self.tmp("i")
        self.ap(f"{r} = add i64 {a}, {b}")
        return r

    def loop(self, lo, hi, accs, terms):
        """The accumulators after ``accs[m] = terms[m](j, accs[m])`` for j = lo .. hi - 1
        (i64 IR values or ints): independent sums in one loop, their chains side by side."""
        pre = self.block
        head, body, done = self.tmp("H")[1:], self.tmp("B")[1:], self.tmp("E")[1:]
        j, jn = self.tmp("j"), self.tmp("j")
        phis = [self.tmp("a") for _ in accs]
        self.ap(f"br label %{head}")
        self.label(head)
        at = len(self.out)
        self.out.extend([""] * (1 + len(accs)))  # the phis, once the body's end is known
        cond = self.tmp("c")
        self.ap(f"{cond} = icmp slt i64 {j}, {hi}")
        self.ap(f"br i1 {cond}, label %{body}, label %{done}")
        self.label(body)
        nxt = [term(j, a) for term, a in zip(terms, phis)]
        self.ap(f"{jn} = add i64 {j}, 1")
        self.ap(f"br label %{head}")
        last = self.block
        self.out[at] = f"  {j} = phi i64 [{lo}, %{pre}], [{jn}, %{last}]"
        for m, (a, a0, an) in enumerate(zip(phis, accs, nxt)):
            self.out[at + 1 + m] = f"  {a} = phi {self.t} [{a0}, %{pre}], [{an}, %{last}]"
        self.label(done)
        return phis

    # -- one order of one slot ------------------------------------------------------------
    def varying(self, s):
        return s < self.dec.n or not self.dec.invariant[s]

    def coef(self, s, kidx):
        """Coefficient kidx >= 1 of slot s, None where it is an exact zero."""
        return self.load(s, kidx) if self.varying(s) else None

    def level(self, s, k, kf):
        """Order k of slot s: ``(value, None)``, or ``(init, (lo, hi, term, finish))`` for a
        sum over j in [lo, hi) started at ``init``, whose result ``finish`` completes."""
        op, a, v = self.dec.ops[s]
        fma, mul = (lambda x, y, z: self.op("fma", x, y, z)), (lambda x, y: self.op("mul", x, y))
        ident = (lambda acc: acc)
        if op in ("add", "sub"):
            x, y = self.coef(a[0], k), self.coef(a[1], k)
            if x is None:
                return (y if op == "add" else self.op("neg", y)), None
            if y is None:
                return x, None
            return self.op(op, x, y), None
        if op == "neg":
            return self.op("neg", self.coef(a[0], k)), None
        if op == "mul":
            x, y = a
            if not self.varying(x):
                return mul(self.c0[x], self.load(y, k)), None
            if not self.varying(y):
                return mul(self.load(x, k), self.c0[y]), None
            return mul(self.c0[x], self.load(y, k)), (1, self.iadd(k, 1), lambda j, acc: fma(
                self.load(x, j), self.load(y, self.isub(k, j)), acc), ident)
        if op in ("square", "sqrt"):
            x = a[0]
            src = x if op == "square" else s
            half = mul(self.load(src, 1), self.load(src, self.isub(k, 1)))
            hi = self.tmp("i")
            self.ap(f"{hi} = lshr i64 {self.iadd(k, 1)}, 1")

            def finish(half):
                r = self.op("add", half, half)
                h = self.tmp("i")
                self.ap(f"{h} = lshr i64 {k}, 1")
                xh = self.load(src, h)
                even = self.tmp("c")
                self.ap(f"{even} = icmp eq i64 {self.op_i('and', k, 1)}, 0")
                r2 = fma(xh, xh, r)
                last = self.tmp()
                self.ap(f"{last} = select i1 {even}, {self.t} {r2}, {self.t} {r}")
                if op == "square":
                    return fma(self.aux[s], self.load(x, k), last)
                return self.op("div", self.op("sub", self.load(x, k), last), self.aux[s])

            return half, (2, hi, lambda j, acc: fma(
                self.load(src, j), self.load(src, self.isub(k, j)), acc), finish)
        if op == "div":
            x, y = a
            if not self.varying(y):
                return self.op("div", self.load(x, k), self.c0[y]), None
            if self.varying(x):
                acc, lo = self.load(x, k), 1
            else:
                acc, lo = mul(self.op("neg", self.load(y, 1)), self.load(s, self.isub(k, 1))), 2
            return acc, (lo, self.iadd(k, 1), lambda j, acc: fma(
                self.op("neg", self.load(y, j)), self.load(s, self.isub(k, j)), acc),
                lambda acc: self.op("div", acc, self.c0[y]))
        if op in ("pow", "powm1"):
            x = a[0] if op == "pow" else a[1]
            alpha = self.const(v)

            def weight(j):  # alpha (k - j) - j, exact (alpha a multiple of 1/2)
                kj = self.as_double(self.isub(k, j))
                jf = self.as_double(j)
                return self.splat(self.scalar_op("fsub", self.scalar_op("fmul", _literal(v), kj),
                                                 jf))

            ku = self.op("mul", self.splat(kf), self.c0[x] if op == "pow" else self.aux[s])
            if op == "pow":
                acc = mul(mul(self.op("mul", self.splat(kf), alpha), self.load(x, k)),
                          self.c0[s])
                lo = 1
            else:
                acc = mul(self.op("mul", alpha, self.splat(kf)), self.load(x, k))
                lo = 0
            return acc, (lo, k, lambda j, acc: fma(
                mul(weight(j), self.load(x, self.isub(k, j))), self.load(s, j), acc),
                lambda acc: self.op("div", acc, ku))
        if op == "offset_sum":
            x, tot, fs = a[0], a[1], a[2:]
            parts = self.aux[s]

            def finish(acc):
                for f, (_, lo) in zip(fs, parts):
                    if self.varying(f):
                        fk = self.load(f, k)
                        acc = mul(fk, lo) if acc is None else fma(fk, lo, acc)
                for f, (hi, _) in zip(fs, parts):
                    if self.varying(f):
                        fk = self.load(f, k)
                        acc = mul(fk, hi) if acc is None else fma(fk, hi, acc)
                return acc

            if not self.varying(x):
                return finish(None), None
            acc = mul(self.c0[tot], self.load(x, k))
            if not self.varying(tot):
                return finish(acc), None
            return acc, (1, k, lambda j, acc: fma(
                self.load(tot, j), self.load(x, self.isub(k, j)), acc), finish)
        if op == "dot":
            pairs = [(a[2 * i], a[2 * i + 1], sg) for i, sg in enumerate(v)]

            def term(x, y, sg, acc):
                x = x if sg > 0 else self.op("neg", x)
                return mul(x, y) if acc is None else fma(x, y, acc)

            init = None
            for x, y, sg in pairs:  # j = 0
                if self.varying(y):
                    init = term(self.c0[x], self.load(y, k), sg, init)

            def finish(acc):  # j = k
                for x, y, sg in pairs:
                    if self.varying(x):
                        acc = term(self.load(x, k), self.c0[y], sg, acc)
                return acc

            both = [(x, y, sg) for x, y, sg in pairs if self.varying(x) and self.varying(y)]
            if not both:
                return finish(init), None

            def body(j, acc):
                for x, y, sg in both:
                    acc = term(self.load(x, j), self.load(y, self.isub(k, j)), sg, acc)
                return acc

            return init, (1, k, body, finish)
        if op == "select":
            t0 = self.c0[a[0]]
            x = self.coef(a[1], k) or self.const(0.0)
            y = self.coef(a[2], k) or self.const(0.0)
            cnd, r = self.tmp("c"), self.tmp()
            self.ap(f"{cnd} = fcmp ole {self.t} {t0}, {self.zero}")
            self.ap(f"{r} = select {self.mask} {cnd}, {self.t} {x}, {self.t} {y}")
            return r, None
        raise ValueError(f"operation {op!r} has no looped form")

    def op_i(self, kind, a, b):
        r = self.tmp("i")
        self.ap(f"{r} = {kind} i64 {a}, {b}")
        return r

    def scalar_op(self, kind, a, b):
        r = self.tmp("f")
        self.ap(f"{r} = {kind} double {a}, {b}")
        return r

    def emit(self):
        dec, p, w = self.dec, self.p, self.w
        ntab = max(1, len(self.rows)) * (p + 1) * w
        self.out.insert(0, f"  %T = alloca double, i64 {ntab}, align 64")
        # the straight-line orders into the table (order 0 too: the sums read it)
        for s, row in enumerate(self.prefix):
            if s in self.rows:
                for k, v in enumerate(row):
                    self.store(s, k, self.val[v] if v is not None else self.const(0.0))
        self.block = "entry"
        head, body, done = "K", "Kbody", "Kdone"
        self.ap(f"br label %{head}")
        self.label(head)
        phi = len(self.out)
        self.ap("")
        cond = self.tmp("c")
        self.ap(f"{cond} = icmp slt i64 %k, {p}")
        self.ap(f"br i1 {cond}, label %{body}, label %{done}")
        self.label(body)
        kf = self.as_double("%k")
        # slots of one depth (independent within an order) together, their sums over the
        # same range fused into one loop
        depth = [0] * len(dec.ops)
        groups = {}
        for s in range(dec.n, len(dec.ops)):
            depth[s] = 1 + max((depth[x] for x in dec.ops[s][1]), default=0)
            if s in self.rows:
                groups.setdefault(depth[s], []).append(s)
        for d in sorted(groups):
            plans = [(s, *self.level(s, "%k", kf)) for s in groups[d]]
            ranges = {}
            for s, init, sums in plans:
                if sums is None:
                    self.store(s, "%k", init)
                else:
                    ranges.setdefault((str(sums[0]), str(sums[1])), []).append((s, init, sums))
            for members in ranges.values():
                for at in range(0, len(members), _FUSED):
                    part = members[at:at + _FUSED]
                    lo, hi = part[0][2][0], part[0][2][1]
                    accs = self.loop(lo, hi, [m[1] for m in part], [m[2][2] for m in part])
                    for (s, _, sums), acc in zip(part, accs):
                        self.store(s, "%k", sums[3](acc))
        k1 = self.iadd("%k", 1)
        scale = self.splat(self.scalar_op("fdiv", "1.0", self.as_double(k1)))
        for i, o in enumerate(dec.outputs):
            x = self.op("mul", self.load(o, "%k"), scale) if self.varying(o) else self.const(0.0)
            self.store(i, k1, x)
        self.ap(f"br label %{head}")
        self.out[phi] = f"  %k = phi i64 [{self.k0}, %entry], [{k1}, %{self.block}]"
        self.label(done)
        return self.out
