"""The series engine's compiled loops, generated as LLVM code: the Lindstedt-Poincare recursion
on the samples of one period (:mod:`orbits.series.lindstedt`) and the Legendre recursion of
the inverse distance (:mod:`orbits.series.expansion`).

Each function is the transcription of a numba kernel kept as the tests' reference
(``tests/reference/series_kernels.py``), written with :mod:`orbits.core.generated.builder`:
the same IEEE operations in the same order (complex products as CPython's ``_Py_c_prod``,
``(ac - bd) + i (ad + bc)``), so the numbers are the same bit for bit.  Compiled once per host
and cached (:func:`orbits.core.generated.llvm.build_code`); called through ctypes, so that
building a series model needs no numba.  Arrays are C-contiguous; complex arrays are
interleaved (real, imaginary) doubles.

C signatures (``n1 = N + 1`` orders, ``m`` samples, ``cc`` the columns of ``c``)::

    void recursion(double *c, int64 cc, double w0, double *ct, double *st, double *x,
                   double *dx, double *ddx, double *zp, double *w, double *wsq,
                   double *cos_c, double *sin_c, double *sine_res, double *rhs_norms,
                   double *real_work, double *acc, int64 n1, int64 m)
    void expand(double *p, int64 cc, double *zp, double *ct, double *st, double *pcos,
                double *psin, double *real_work, double *acc, int64 n1, int64 m)
    void inverse_distance(double *c, double a0, double a1, int64 degree, int64 zeta_degree)
    void multiply(double *a, double *b, double *out, int64 n, int64 nb, int64 degree)

with the shapes of :func:`orbits.series.lindstedt._kernel` (``ct``, ``st`` ``(m, n1)``;
``x``, ``dx``, ``ddx`` ``(n1, m)``; ``zp`` complex ``(n1, n1, m)``; ``cos_c``, ``sin_c``,
``pcos``, ``psin`` ``(n1, n1)``; ``real_work`` ``(3, m)``; ``acc`` complex ``(m,)``) and, for
the inverse distance, ``c`` ``(degree + 1, degree + 1, zeta_degree + 1)``, zeroed; for the
product of two polynomials of :mod:`orbits.series.polynomials`, ``a`` and ``out`` ``(n, n)``,
``out`` zeroed, ``b`` ``(nb, nb)``.
"""

import ctypes
import functools

from llvmlite import ir

from ..core.generated.builder import F64, I64, PTR, Code, f64, function, helper, i64
from ..core.generated.llvm import build_code

NAMES = ("recursion", "expand", "inverse_distance", "multiply")


class _Complex:
    """Element access to an interleaved complex array."""

    def __init__(self, code, ptr):
        self.c, self.ptr = code, ptr

    def get(self, index):
        c = self.c
        at = c.imul(index, i64(2))
        return c.load(self.ptr, at), c.load(self.ptr, c.iadd(at, i64(1)))

    def put(self, index, value):
        c = self.c
        at = c.imul(index, i64(2))
        c.store(value[0], self.ptr, at)
        c.store(value[1], self.ptr, c.iadd(at, i64(1)))


def _cmul(c, z, w):
    a, b = z
    x, y = w
    return c.sub(c.mul(a, x), c.mul(b, y)), c.add(c.mul(a, y), c.mul(b, x))


def _cadd(c, z, w):
    return c.add(z[0], w[0]), c.add(z[1], w[1])


def _index(c, *pairs):
    """Row-major flat index from ``(index, extent)`` pairs (the first extent unused)."""
    out = pairs[0][0]
    for index, extent in pairs[1:]:
        out = c.iadd(c.imul(out, extent), index)
    return out


def _pair(module):
    """out = order-k coefficient of z^p conj(z)^q from zp[p, l] = [z^p]_l (complex)."""
    fn, a, c = helper(module, "pair", ir.VoidType(),
                      [("zp", PTR), ("n1", I64), ("m", I64), ("p", I64), ("q", I64), ("k", I64),
                       ("out", PTR)])
    zp, out, n1, m = _Complex(c, a["zp"]), _Complex(c, a["out"]), a["n1"], a["m"]
    with c.range(0, m) as s:
        out.put(s, (f64(0.0), f64(0.0)))
    with c.range(a["p"], c.iadd(c.isub(a["k"], a["q"]), i64(1))) as ell:
        with c.range(0, m) as s:
            br, bi = zp.get(_index(c, (a["q"], None), (c.isub(a["k"], ell), n1), (s, m)))
            term = _cmul(c, zp.get(_index(c, (a["p"], None), (ell, n1), (s, m))),
                         (br, c.b.fneg(bi)))
            out.put(s, _cadd(c, out.get(s), term))
    c.b.ret_void()
    return fn


def _compose(module, pair):
    """out = order-k coefficient of sum_{n >= lowest} c[n, p] z^p conj(z)^(n-p) (real)."""
    fn, a, c = helper(module, "compose", ir.VoidType(),
                      [("c", PTR), ("cc", I64), ("zp", PTR), ("n1", I64), ("m", I64),
                       ("k", I64), ("lowest", I64), ("acc", PTR), ("out", PTR)])
    b = c.b
    coef, acc, m = _Complex(c, a["c"]), _Complex(c, a["acc"]), a["m"]
    with c.range(0, m) as s:
        c.store(f64(0.0), a["out"], s)
    with c.range(a["lowest"], c.iadd(a["k"], i64(1))) as n:
        with c.range(0, c.iadd(n, i64(1))) as p:
            q = c.isub(n, p)
            cr, ci = coef.get(_index(c, (n, None), (p, a["cc"])))
            zero = b.and_(c.eq(cr, f64(0.0)), c.eq(ci, f64(0.0)))
            skip = b.or_(b.icmp_signed("<", p, q), zero)
            with b.if_then(b.not_(skip)):
                b.call(pair, [a["zp"], a["n1"], m, p, q, a["k"], a["acc"]])
                weight = b.select(b.icmp_signed("==", p, q), f64(1.0), f64(2.0))
                with c.range(0, m) as s:
                    real = _cmul(c, (cr, ci), acc.get(s))[0]
                    c.store(c.add(c.load(a["out"], s), c.mul(weight, real)), a["out"], s)
    b.ret_void()
    return fn


def _analyse(module):
    """Fourier coefficients 0..top of the samples f (cos_out[0] the mean)."""
    fn, a, c = helper(module, "analyse", ir.VoidType(),
                      [("f", PTR), ("ct", PTR), ("st", PTR), ("n1", I64), ("m", I64),
                       ("top", I64), ("cos_out", PTR), ("sin_out", PTR)])
    m, n1 = a["m"], a["n1"]
    fm = c.tofloat(m)
    sa, sb = c.var(F64), c.var(F64)
    with c.range(0, c.iadd(a["top"], i64(1))) as h:
        c.put(sa, f64(0.0))
        c.put(sb, f64(0.0))
        with c.range(0, m) as s:
            fs = c.load(a["f"], s)
            at = _index(c, (s, None), (h, n1))
            c.put(sa, c.add(c.get(sa), c.mul(fs, c.load(a["ct"], at))))
            c.put(sb, c.add(c.get(sb), c.mul(fs, c.load(a["st"], at))))
        c.store(c.div(c.mul(f64(2.0), c.get(sa)), fm), a["cos_out"], h)
        c.store(c.div(c.mul(f64(2.0), c.get(sb)), fm), a["sin_out"], h)
    c.store(c.mul(c.load(a["cos_out"], i64(0)), f64(0.5)), a["cos_out"], i64(0))
    c.b.ret_void()
    return fn


def _recursion(module, compose, analyse):
    fn, a = function(module, "recursion", ir.VoidType(), [
        ("c", PTR), ("cc", I64), ("w0", F64), ("ct", PTR), ("st", PTR), ("x", PTR),
        ("dx", PTR), ("ddx", PTR), ("zp", PTR), ("w", PTR), ("wsq", PTR), ("cos_c", PTR),
        ("sin_c", PTR), ("sine_res", PTR), ("rhs_norms", PTR), ("real_work", PTR),
        ("acc", PTR), ("n1", I64), ("m", I64)])
    c = Code(fn)
    b = c.b
    n1, m, w0 = a["n1"], a["m"], a["w0"]
    zp = _Complex(c, a["zp"])
    rhs = a["real_work"]
    spec_c = c.at(rhs, m)
    spec_s = c.at(rhs, c.imul(i64(2), m))
    ct, st, x, dx, ddx = a["ct"], a["st"], a["x"], a["dx"], a["ddx"]
    w, wsq, cos_c, sin_c = a["w"], a["wsq"], a["cos_c"], a["sin_c"]
    norm = c.var(F64)
    tot = c.var(F64)
    acc3 = [c.var(F64) for _ in range(3)]
    y = c.var(F64)
    with c.range(2, n1) as k:
        with c.range(2, c.iadd(k, i64(1))) as p:
            with c.range(1, c.iadd(c.isub(k, p), i64(2))) as ell:
                with c.range(0, m) as s:
                    at = _index(c, (p, None), (k, n1), (s, m))
                    term = _cmul(c, zp.get(_index(c, (i64(1), None), (ell, n1), (s, m))),
                                 zp.get(_index(c, (c.isub(p, i64(1)), None),
                                               (c.isub(k, ell), n1), (s, m))))
                    zp.put(at, _cadd(c, zp.get(at), term))
        b.call(compose, [a["c"], a["cc"], a["zp"], n1, m, k, i64(2), a["acc"], rhs])
        with c.range(1, c.isub(k, i64(1))) as j:
            with c.range(0, m) as s:
                d = c.mul(c.load(wsq, j), c.load(ddx, _index(c, (c.isub(k, j), None), (s, m))))
                c.store(c.sub(c.load(rhs, s), d), rhs, s)
        b.call(analyse, [rhs, ct, st, n1, m, k, spec_c, spec_s])
        c.store(c.mul(c.load(spec_c, i64(0)), f64(2.0)), spec_c, i64(0))
        c.put(norm, f64(0.0))
        with c.range(0, c.iadd(k, i64(1))) as h:
            sc, ss = c.load(spec_c, h), c.load(spec_s, h)
            c.put(norm, c.add(c.get(norm), c.add(c.mul(sc, sc), c.mul(ss, ss))))
        c.store(c.intrinsic("llvm.sqrt", c.get(norm)), a["rhs_norms"], k)
        c.store(c.load(spec_s, i64(1)), a["sine_res"], k)
        km1 = c.isub(k, i64(1))
        c.store(b.fneg(c.load(spec_c, i64(1))), wsq, km1)
        c.put(tot, c.load(wsq, km1))
        with c.range(1, km1) as j:
            c.put(tot, c.sub(c.get(tot), c.mul(c.load(w, j), c.load(w, c.isub(km1, j)))))
        c.store(c.div(c.get(tot), c.mul(f64(2.0), c.load(w, i64(0)))), w, km1)
        with c.range(0, c.iadd(k, i64(1))) as h:
            with b.if_then(b.icmp_signed("!=", h, i64(1))):
                d = c.mul(c.load(wsq, i64(0)), c.sub(f64(1.0), c.tofloat(c.imul(h, h))))
                at = _index(c, (k, None), (h, n1))
                c.store(c.div(c.load(spec_c, h), d), cos_c, at)
                c.store(c.div(c.load(spec_s, h), d), sin_c, at)
        at0 = _index(c, (k, None), (i64(0), n1))
        c.store(c.mul(c.load(cos_c, at0), f64(0.5)), cos_c, at0)
        with c.range(0, m) as s:
            for v in acc3:
                c.put(v, f64(0.0))
            with c.range(0, c.iadd(k, i64(1))) as h:
                at = _index(c, (k, None), (h, n1))
                cc, ss = c.load(cos_c, at), c.load(sin_c, at)
                ath = _index(c, (s, None), (h, n1))
                cth, sth = c.load(ct, ath), c.load(st, ath)
                fh = c.tofloat(h)
                c.put(acc3[0], c.add(c.get(acc3[0]), c.add(c.mul(cth, cc), c.mul(sth, ss))))
                c.put(acc3[1], c.add(c.get(acc3[1]),
                                     c.mul(fh, c.sub(c.mul(cth, ss), c.mul(sth, cc)))))
                c.put(acc3[2], c.sub(c.get(acc3[2]), c.mul(
                    c.tofloat(c.imul(h, h)), c.add(c.mul(cth, cc), c.mul(sth, ss)))))
            at = _index(c, (k, None), (s, m))
            c.store(c.get(acc3[0]), x, at)
            c.store(c.get(acc3[1]), dx, at)
            c.store(c.get(acc3[2]), ddx, at)
        with c.range(0, m) as s:
            c.put(y, f64(0.0))
            with c.range(0, k) as ell:
                c.put(y, c.add(c.get(y), c.mul(c.load(w, ell), c.load(
                    dx, _index(c, (c.isub(k, ell), None), (s, m))))))
            zp.put(_index(c, (i64(1), None), (k, n1), (s, m)),
                   (c.load(x, _index(c, (k, None), (s, m))), c.b.fneg(c.div(c.get(y), w0))))
    b.ret_void()
    return fn


def _expand(module, compose, analyse):
    fn, a = function(module, "expand", ir.VoidType(), [
        ("p", PTR), ("cc", I64), ("zp", PTR), ("ct", PTR), ("st", PTR), ("pcos", PTR),
        ("psin", PTR), ("real_work", PTR), ("acc", PTR), ("n1", I64), ("m", I64)])
    c = Code(fn)
    n1, m = a["n1"], a["m"]
    rhs = a["real_work"]
    with c.range(1, n1) as k:
        c.b.call(compose, [a["p"], a["cc"], a["zp"], n1, m, k, i64(1), a["acc"], rhs])
        row = c.imul(k, n1)
        c.b.call(analyse, [rhs, a["ct"], a["st"], n1, m, k, c.at(a["pcos"], row),
                           c.at(a["psin"], row)])
    c.b.ret_void()
    return fn


def _inverse_distance(module):
    fn, a = function(module, "inverse_distance", ir.VoidType(), [
        ("c", PTR), ("a0", F64), ("a1", F64), ("degree", I64), ("zeta_degree", I64)])
    c = Code(fn)
    b = c.b
    arr, deg, zd = a["c"], a["degree"], a["zeta_degree"]
    d1, z1 = c.iadd(deg, i64(1)), c.iadd(zd, i64(1))

    def at(i, j, k):
        return _index(c, (i, None), (j, d1), (k, z1))

    c.store(f64(1.0), arr, i64(0))
    with b.if_then(b.icmp_signed(">=", deg, i64(1))):
        c.store(b.fneg(a["a0"]), arr, at(i64(1), i64(0), i64(0)))
        c.store(b.fneg(a["a1"]), arr, at(i64(0), i64(1), i64(0)))
    x_t, rho_t = c.var(F64), c.var(F64)
    with c.range(1, deg) as n:
        with c.range(0, c.iadd(n, i64(2))) as i:
            low = c.isub(c.isub(c.iadd(n, i64(1)), i), zd)
            low = b.select(b.icmp_signed(">", low, i64(0)), low, i64(0))
            with c.range(low, c.isub(c.iadd(n, i64(2)), i)) as j:
                k = c.isub(c.isub(c.iadd(n, i64(1)), i), j)
                c.put(x_t, f64(0.0))
                with b.if_then(b.icmp_signed(">", i, i64(0))):
                    c.put(x_t, c.sub(c.get(x_t), c.mul(a["a0"], c.load(
                        arr, at(c.isub(i, i64(1)), j, k)))))
                with b.if_then(b.icmp_signed(">", j, i64(0))):
                    c.put(x_t, c.sub(c.get(x_t), c.mul(a["a1"], c.load(
                        arr, at(i, c.isub(j, i64(1)), k)))))
                c.put(rho_t, f64(0.0))
                for cond, idx in ((i, lambda: at(c.isub(i, i64(2)), j, k)),
                                  (j, lambda: at(i, c.isub(j, i64(2)), k)),
                                  (k, lambda: at(i, j, c.isub(k, i64(2))))):
                    with b.if_then(b.icmp_signed(">", cond, i64(1))):
                        c.put(rho_t, c.add(c.get(rho_t), c.load(arr, idx())))
                num = c.sub(c.mul(c.tofloat(c.iadd(c.imul(i64(2), n), i64(1))), c.get(x_t)),
                            c.mul(c.tofloat(n), c.get(rho_t)))
                c.store(c.div(num, c.tofloat(c.iadd(n, i64(1)))), arr, at(i, j, k))
    b.ret_void()
    return fn


def _multiply(module):
    fn, a = function(module, "multiply", ir.VoidType(), [
        ("a", PTR), ("b", PTR), ("out", PTR), ("n", I64), ("nb", I64), ("degree", I64)])
    c = Code(fn)
    b = c.b
    n = a["n"]
    with c.range(0, n) as i1:
        with c.range(0, c.isub(n, i1)) as j1:
            coef = c.load(a["a"], _index(c, (i1, None), (j1, n)))
            rem = c.isub(c.isub(a["degree"], i1), j1)
            go = b.and_(c.ne(coef, f64(0.0)), b.icmp_signed(">=", rem, i64(0)))
            with b.if_then(go):
                with c.range(0, c.iadd(rem, i64(1))) as i2:
                    with c.range(0, c.iadd(c.isub(rem, i2), i64(1))) as j2:
                        at = _index(c, (c.iadd(i1, i2), None), (c.iadd(j1, j2), n))
                        term = c.mul(coef, c.load(a["b"], _index(c, (i2, None), (j2, a["nb"]))))
                        c.store(c.add(c.load(a["out"], at), term), a["out"], at)
    b.ret_void()
    return fn


def emit_ir():
    """The LLVM IR text of the module (the functions :data:`NAMES`)."""
    module = ir.Module(name="series_kernels")
    pair = _pair(module)
    compose = _compose(module, pair)
    analyse = _analyse(module)
    _recursion(module, compose, analyse)
    _expand(module, compose, analyse)
    _inverse_distance(module)
    _multiply(module)
    return str(module)


_P, _I, _F = ctypes.c_void_p, ctypes.c_int64, ctypes.c_double


@functools.cache
def functions():
    """The ctypes functions :data:`NAMES`, in order (compiled on first use)."""
    addresses = build_code("series", emit_ir, NAMES, __file__, vectorise=True)
    types = ((None, _P, _I, _F, *[_P] * 14, _I, _I),
             (None, _P, _I, *[_P] * 7, _I, _I),
             (None, _P, _F, _F, _I, _I),
             (None, _P, _P, _P, _I, _I, _I))
    return tuple(ctypes.CFUNCTYPE(*t)(address) for t, address in zip(types, addresses))
