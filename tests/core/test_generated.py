"""Generated Taylor kernels (orbits.core.generated) against references outside them: the
hand-written recurrences of orbits.core.series, the barycentric CR3BP solution's Taylor
coefficients by series arithmetic in mpmath (40 digits, written here), and its STM by mpmath
central differences; the LLVM code against the decomposition's numpy reference evaluator."""

import io
import math
import os
from fractions import Fraction

import mpmath as mp
import numpy as np
import pytest
from numba import njit

from reference import taylor_recurrences as series
from orbits.core.generated import cache
from orbits.core import fields
from orbits.core.generated import llvm as gl
from orbits.core.generated.decomposition import decompose, program
from orbits.core.generated.reference import fma, taylor_coefficients
from orbits.model.equations import S3_HI, cr3bp_centred

MU = 0.012150585609624
P_1E12, P_1E15 = 15, 19  # orbits.core.taylor.order_for(1e-12), order_for(1e-15)

# centred offsets: near L4, mid-range, and two within r^2 <= 1/2 of a primary (the near form)
OFFSETS = [[1e-6, -2e-6, 1e-6, 3e-6, 1e-6, -2e-6], [0.1, -0.05, 0.02, 0.1, -0.2, 0.03],
           [-0.6, -0.4, 0.01, 0.1, 0.2, 0.0], [0.45, -0.82, 0.0, 0.1, 0.2, 0.0]]


@pytest.fixture(autouse=True, scope="module")
def private_cache(tmp_path_factory):
    """Kernels compiled into a cache of this module's own."""
    with pytest.MonkeyPatch.context() as mpatch:
        mpatch.setenv("NUMBA_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
        gl.forget()
        yield
    gl.forget()


def _offset(spatial, i):
    o = OFFSETS[i]
    return np.array(o[:3] + o[3:] if spatial else o[:2] + o[3:5])


def _state(spatial, stm, i):
    d = _offset(spatial, i)
    return np.concatenate([d, np.eye(len(d)).ravel()]) if stm else d


def _series(x0, p):
    X = np.zeros((len(x0), p + 1))
    X[:, 0] = x0
    series.cr3bp(X, np.zeros((series.N_AUX, p + 1)), p, MU)
    return X


def _column_ulps(A, B, rows):
    """max over rows of |A - B| per column, in ulp of the column's largest |B|."""
    scale = np.spacing(np.max(np.abs(B[rows]), axis=0))
    return (np.abs(A[rows] - B[rows]) / scale).max(axis=0)


def test_exact_fma_emulation():
    rng = np.random.default_rng(0)
    a = rng.normal(size=3000) * np.exp(rng.normal(size=3000) * 4)
    b = rng.normal(size=3000) * np.exp(rng.normal(size=3000) * 4)
    c = -a * b * (1 + rng.normal(size=3000) * 1e-14)  # near-total cancellation
    c[::4] = rng.normal(size=750)
    got = fma(a, b, c)
    want = [float(Fraction(x) * Fraction(y) + Fraction(z)) for x, y, z in zip(a, b, c)]
    np.testing.assert_array_equal(got, want)
    assert np.any(got != a * b + c)  # the rounding of the separate product shows


def test_decomposition_structure():
    dec = decompose(cr3bp_centred(False))
    assert dec.n == 4 and dec.params == ("mass_ratio",)
    assert dec.ops[:4] == tuple(("var", (), i) for i in range(4))
    assert dec.outputs[:2] == (2, 3)  # dx' = vx, dy' = vy
    assert len(set(dec.ops)) == len(dec.ops)  # no slot twice
    ops = [o for o, _, _ in dec.ops]
    assert ops.count("powm1") == 2 and ops.count("param") == 1
    c1 = [s for s, (o, a, _) in enumerate(dec.ops) if o == "sub" and dec.ops[a[1]][0] == "param"]
    assert len(c1) == 1 and dec.invariant[c1[0]]  # 1 - mu: constant in time
    assert not any(dec.invariant[:4])
    stm = decompose(cr3bp_centred(True, stm=True))
    assert stm.n == 42 and stm.key() != dec.key() and stm.key() == decompose(
        cr3bp_centred(True, stm=True)).key()


@pytest.mark.parametrize("spatial", [False, True])
@pytest.mark.parametrize("stm", [False, True])
def test_reference_coefficients_match_series(spatial, stm):
    p = P_1E15
    dec = decompose(cr3bp_centred(spatial, stm))
    npos = 3 if spatial else 2
    x0 = np.stack([_state(spatial, stm, i) for i in range(4)], axis=1)
    got = taylor_coefficients(dec, x0, p, [MU])
    worst = np.zeros(p + 1)
    for lane in range(4):
        want = _series(x0[:, lane], p)
        assert np.array_equal(got[:, 0, lane], want[:, 0])
        worst = np.maximum(worst, _column_ulps(got[:, :, lane], want, slice(0, 2 * npos)))
        if stm:
            worst = np.maximum(worst, _column_ulps(got[:, :, lane], want, slice(2 * npos, None)))
    # measured up to 7 ulp at k = 1 and ~200 at k = 19 (both round differently; the terms
    # of the high-order sums are far larger than their results)
    bound = 8.0 + (16.0 if stm else 8.0) * np.arange(p + 1)
    assert np.all(worst <= bound), worst.round(0)
    assert worst.max() > 0  # two different roundings: not the same code


def _mp_taylor(state, p, spatial, dps=40):
    """Barycentric CR3BP Taylor coefficients by series arithmetic in mpmath."""
    with mp.workdps(dps):
        mu = mp.mpf(MU)
        npos = 3 if spatial else 2
        X = [[mp.mpf(v)] for v in state]
        cube = [[], []]
        u = [[], []]

        def cauchy(a, b, k):
            return mp.fsum(a[j] * b[k - j] for j in range(k + 1))

        for k in range(p):
            fx = fy = fz = 0
            for i, (m, cx) in enumerate(((1 - mu, -mu), (mu, 1 - mu))):
                dxs = [X[0][j] - (cx if j == 0 else 0) for j in range(k + 1)]
                uk = cauchy(dxs, dxs, k) + cauchy(X[1], X[1], k)
                if spatial:
                    uk += cauchy(X[2], X[2], k)
                u[i].append(uk)
                if k == 0:
                    cube[i].append(uk ** mp.mpf(-1.5))
                else:
                    g = mp.fsum((mp.mpf(-1.5) * (k - j) - j) * u[i][k - j] * cube[i][j]
                                for j in range(k))
                    cube[i].append(g / (k * u[i][0]))
                fx += m * cauchy(cube[i], dxs, k)
                fy += m * cauchy(cube[i], X[1], k)
                if spatial:
                    fz += m * cauchy(cube[i], X[2], k)
            acc = [2 * X[npos + 1][k] + X[0][k] - fx, -2 * X[npos][k] + X[1][k] - fy]
            if spatial:
                acc.append(-fz)
            nxt = [X[npos + i][k] for i in range(npos)] + acc
            for i in range(2 * npos):
                X[i].append(nxt[i] / (k + 1))
        return X


def _mp_centred_coefficients(d, p, spatial, dps=40):
    """Truth for the centred coefficients: the barycentric solution through L4 + d (exact)."""
    with mp.workdps(dps):
        st = [mp.mpf(float(v)) for v in d]
        st[0] += mp.mpf(0.5) - mp.mpf(MU)
        st[1] += mp.sqrt(3) / 2
        T = _mp_taylor(st, p, spatial, dps)
        for i in range(len(d)):
            T[i][0] = mp.mpf(float(d[i]))
        return T


@pytest.mark.parametrize("spatial", [False, True])
def test_coefficients_match_mpmath(spatial):
    p = P_1E12
    dec = decompose(cr3bp_centred(spatial))
    for i in range(4):
        d = _offset(spatial, i)
        got = taylor_coefficients(dec, d, p, [MU])
        T = _mp_centred_coefficients(d, p, spatial)
        want = np.array([[float(v) for v in row] for row in T])
        err = _column_ulps(got, want, slice(None))
        ref = _column_ulps(_series(d, p), want, slice(None))
        # measured: a few ulp at low orders, up to ~100 at k = 15 (series.py: up to ~35)
        assert np.all(err[:4] <= 8), (i, err.round(0))
        assert np.all(err <= 8.0 + 8.0 * np.arange(p + 1)), (i, err.round(0))
        assert np.all(ref <= 8.0 + 8.0 * np.arange(p + 1))


def test_stm_coefficients_match_mpmath_derivatives():
    # the STM rows are the derivatives of the state's coefficients along the initial state
    p = 10
    dec = decompose(cr3bp_centred(False, stm=True))
    d = _offset(False, 1)
    got = taylor_coefficients(dec, np.concatenate([d, np.eye(4).ravel()]), p, [MU])
    h = mp.mpf(10) ** -25
    with mp.workdps(60):
        for j in range(4):
            plus, minus = [mp.mpf(float(v)) for v in d], [mp.mpf(float(v)) for v in d]
            plus[j] += h
            minus[j] -= h
            base = [mp.mpf(0.5) - mp.mpf(MU), mp.sqrt(3) / 2, 0, 0]
            Tp = _mp_taylor([a + b for a, b in zip(plus, base)], p, False, 60)
            Tm = _mp_taylor([a + b for a, b in zip(minus, base)], p, False, 60)
            for i in range(4):
                want = np.array([float((Tp[i][k] - Tm[i][k]) / (2 * h)) for k in range(p + 1)])
                row = got[4 + 4 * i + j]
                scale = np.max(np.abs(want))
                assert np.max(np.abs(row - want)) <= 64 * 2.0 ** -53 * scale, (i, j)


def _near_primary(spatial, primary, r, angle=0.7):
    """Centred state at distance r from a primary (Earth 1, Moon 2), moving."""
    cx = -MU if primary == 1 else 1.0 - MU
    pos = [cx + r * math.cos(angle), r * math.sin(angle), 0.3 * r][:3 if spatial else 2]
    vel = [0.1, -0.2, 0.05][:3 if spatial else 2]
    d = np.array(pos + vel)
    d[0] -= 0.5 - MU
    d[1] -= S3_HI
    return d


@pytest.mark.parametrize("spatial", [False, True])
@pytest.mark.parametrize("primary,r", [(2, 0.01), (2, 0.2), (1, 0.1), (1, 0.6)])
def test_coefficients_near_a_primary_match_mpmath(spatial, primary, r):
    # within r^2 <= 1/2 of a primary: powm1 takes r^2 from the offsets and the forces keep
    # their offsets exact; errors stay a few ulp of the coefficients (relative to r^-2 forces)
    p = 10
    dec = decompose(cr3bp_centred(spatial))
    d = _near_primary(spatial, primary, r)
    got = taylor_coefficients(dec, d, p, [MU])
    want = np.array([[float(v) for v in row] for row in _mp_centred_coefficients(d, p, spatial)])
    err = _column_ulps(got, want, slice(None))
    ref = _column_ulps(_series(d, p), want, slice(None))
    # measured: at most 60 ulp (k = 6, 0.2 from the Moon, where series.py has 32)
    assert np.all(err <= 16.0 + 8.0 * np.arange(p + 1)), err.round(0)
    assert np.all(err <= 2.0 * ref + 16.0), (err.round(0), ref.round(0))


CASES = [(False, False, P_1E15), (False, True, 8), (True, False, 8), (True, True, 6)]


@pytest.mark.parametrize("spatial,stm,p", CASES)
def test_llvm_kernel_is_bit_identical_to_reference(spatial, stm, p):
    dec = decompose(cr3bp_centred(spatial, stm))
    x0 = np.stack([_state(spatial, stm, i) for i in range(4)], axis=1)
    want = taylor_coefficients(dec, x0, p, [MU])
    k1 = gl.build(dec, p, 1)
    for lane in range(4):
        X = np.zeros((dec.n, p + 1))
        X[:, 0] = x0[:, lane]
        k1(X, np.array([MU]))
        np.testing.assert_array_equal(X, want[:, :, lane])


@pytest.mark.parametrize("spatial,stm,p", [(False, True, P_1E12), (True, True, 6),
                                           (True, False, 4)])
def test_looped_kernel_is_bit_identical_to_reference(spatial, stm, p):
    dec = decompose(cr3bp_centred(spatial, stm))
    w = gl.simd_width()
    x0 = np.stack([_state(spatial, stm, i % 4) * (1 + 0.01 * i) for i in range(w)], axis=1)
    want = taylor_coefficients(dec, x0, p, [MU], looped=True)
    kern = gl.build(dec, p, w, looped=True)
    X = np.zeros((dec.n, p + 1, w))
    X[:, 0] = x0
    kern(X, np.full((1, w), MU))
    np.testing.assert_array_equal(X, want)
    one = gl.build(dec, p, 1, looped=True)
    Y = np.zeros((dec.n, p + 1))
    Y[:, 0] = x0[:, 0]
    one(Y, np.array([MU]))
    np.testing.assert_array_equal(Y, want[:, :, 0])
    assert gl.cache_key(dec, p, w, looped=True) != gl.cache_key(dec, p, w)


@pytest.mark.parametrize("spatial,stm,p", CASES[:3])
def test_simd_lanes_equal_scalar_kernel(spatial, stm, p):
    # lanes mix the two forms of powm1's zeroth coefficient (a per-lane select)
    dec = decompose(cr3bp_centred(spatial, stm))
    w = gl.simd_width()
    kw, k1 = gl.build(dec, p, w), gl.build(dec, p, 1)
    XW = np.zeros((dec.n, p + 1, w))
    mus = np.linspace(0.001, 0.03, w)
    for lane in range(w):
        XW[:, 0, lane] = _state(spatial, stm, lane % 4) * (1 + 0.01 * lane)
    kw(XW, mus[None, :].copy())
    for lane in range(w):
        X = np.zeros((dec.n, p + 1))
        X[:, 0] = XW[:, 0, lane]
        k1(X, np.array([mus[lane]]))
        np.testing.assert_array_equal(XW[:, :, lane], X)
    assert len({XW[:, 2, lane].tobytes() for lane in range(w)}) == w  # lanes really differ


@njit
def _taylor_steps(address, X, P, h, n):
    """A numba caller: n Taylor steps of size h through the generated kernel."""
    p = X.shape[1] - 1
    for _ in range(n):
        fields.call(address, X, P)
        for i in range(X.shape[0]):
            acc = X[i, p]
            for k in range(p - 1, -1, -1):
                acc = acc * h + X[i, k]
            X[i, 0] = acc
    return X[:, 0].copy()


def test_numba_caller_matches_ctypes_and_reference_flow():
    p = P_1E12
    dec = decompose(cr3bp_centred(False))
    kern = gl.build(dec, p, 1)
    d = _offset(False, 1)
    X = np.zeros((4, p + 1))
    X[:, 0] = d
    P = np.array([MU])
    fields.call(kern.address, X, P)  # the cache=True entry point, from Python
    Y = np.zeros((4, p + 1))
    Y[:, 0] = d
    kern(Y, P)
    np.testing.assert_array_equal(X, Y)
    X[:, 1:] = 0.0
    end = _taylor_steps(kern.address, X, P, 0.05, 20)
    from reference import cr3bp as reference
    bary = reference.flow(d + np.array([0.5 - MU, S3_HI, 0, 0]), 1.0, MU, rtol=1e-13,
                          atol=1e-15)
    np.testing.assert_allclose(end + np.array([0.5 - MU, S3_HI, 0, 0]), bary, atol=1e-12)


def test_object_code_cache_hit_loads_without_compiling():
    dec = decompose(cr3bp_centred(False))
    p = 7
    gl.forget()
    gl._NOTICE.clear()  # as in a new process
    out = io.StringIO()
    first = gl.build(dec, p, 1, stream=out)
    assert first.compiled and out.getvalue() == ("orbits: compiling the integrator kernels "
                                                 "(first use; cached on disk afterwards)\n")
    files = os.listdir(cache.directory())
    assert gl.cache_key(dec, p, 1) + ".o" in files
    assert cache.directory().startswith(os.environ["NUMBA_CACHE_DIR"])
    assert gl.build(dec, p, 1, stream=out) is first  # this process's table
    gl.forget()
    out2 = io.StringIO()
    second = gl.build(dec, p, 1, stream=out2)
    assert not second.compiled and out2.getvalue() == ""
    assert second.address != first.address  # a second copy, linked from the file
    x = np.zeros((4, p + 1))
    x[:, 0] = _offset(False, 2)
    y = x.copy()
    first(x, np.array([MU]))
    second(y, np.array([MU]))
    np.testing.assert_array_equal(x, y)
    keys = {gl.cache_key(dec, p, 1), gl.cache_key(dec, p + 1, 1), gl.cache_key(dec, p, 4),
            gl.cache_key(decompose(cr3bp_centred(True)), p, 1)}
    assert len(keys) == 4


def test_program_size_is_straight_line():
    # one instruction per operation and order: no loops, and zero coefficients folded away
    dec = decompose(cr3bp_centred(False))
    code = program(dec, 5)
    kinds = [c[0] for c in code]
    assert kinds.count("store") == 4 * 5 and kinds.count("load") == 4
    assert kinds.count("param") == 1  # invariant slots at level 0 only
    assert math.isclose(len(program(dec, 10)) / len(code), 3.0, rel_tol=0.35)  # ~p^2


def test_wider_rows_leave_extra_columns_alone():
    # the stepper's array has p_max + 1 columns and serves kernels of two orders
    dec = decompose(cr3bp_centred(False))
    p, cols = 6, 10
    kern = gl.build(dec, p, 1, columns=cols)
    X = np.full((4, cols), 7.0)
    X[:, 0] = _offset(False, 1)
    kern(X, np.array([MU]))
    np.testing.assert_array_equal(X[:, :p + 1], taylor_coefficients(dec, X[:, 0], p, [MU]))
    assert np.all(X[:, p + 1:] == 7.0)


def test_cache_directory_falls_back_when_unwritable(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(blocker / "numba"))  # under a file: not creatable
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker / "xdg"))
    monkeypatch.setattr(cache.tempfile, "gettempdir", lambda: str(tmp_path / "tmp"))
    path = cache.directory()
    assert path == str(tmp_path / "tmp" / f"l4orbits-numba-{os.getuid()}" / "l4orbits-generated")
    key = cache.digest("x", 1)
    assert cache.load(key) is None
    assert cache.store(key, b"object") == os.path.join(path, key + ".o")
    assert cache.load(key) == b"object"
    assert not [f for f in os.listdir(path) if f.startswith(".tmp-")]  # atomic: no leftovers
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))  # now the user cache works
    assert cache.directory() == str(tmp_path / "xdg" / "l4orbits-generated")


def test_split_sums_are_the_straight_kernels_and_not_the_looped_ones():
    """The straight-line kernels sum each recurrence in two chains (``split``), the looped ones
    in one: the programs differ by an addition per sum of four terms or more, and so do their
    coefficients, in the last bits (the split form's accuracy against mpmath:
    ``test_coefficients_match_mpmath``)."""
    dec = decompose(cr3bp_centred(False, False))
    assert len(program(dec, 10)) > len(program(dec, 10, split=False))
    assert len(program(dec, 3)) == len(program(dec, 3, split=False))  # no sum of four terms
    x0 = np.stack([_state(False, False, i) for i in range(4)], axis=1)
    split = taylor_coefficients(dec, x0, 15, [MU])
    chain = taylor_coefficients(dec, x0, 15, [MU], looped=True)
    assert not np.array_equal(split, chain)
    np.testing.assert_allclose(split, chain, rtol=1e-12, atol=0.0)
