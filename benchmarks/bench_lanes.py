"""Can numba evaluate the Taylor recurrences of several states at once (SIMD lanes)?  Run by
hand::

    python benchmarks/bench_lanes.py

heyoka's batch integrator evaluates the recurrences of several states at once in SIMD
registers (8 doubles with AVX-512).  This times the package's state recurrences
(:func:`orbits.core.series._forces`, planar, far from the primaries) for one state against a
copy that carries 8 states at once as tuples of 8 floats, lane by lane (``forces8``; it keeps
the accumulators in registers, the layout LLVM's SLP vectoriser packs), at the orders the
Taylor stepper uses for tolerances 1e-13 to 1e-16.  Each runs in two new processes: numba's
default ``NUMBA_SLP_VECTORIZE=0`` and ``=1`` (a process-wide numba setting, which a library
cannot change for its own kernels only).  Printed: microseconds per state, the ratio (> 1: the
8 lanes are faster per state), the packed FMA instructions (``vfmadd...pd``) in the compiled
lanes, and the largest difference between the two results relative to the coefficients.

(A lane loop over arrays, ``W[row, k, lane]`` with the lane index innermost, is left to LLVM's
loop vectoriser with run-time alias checks, numba marking no array argument ``noalias``; in
trials it ran slower per state than the scalar code, so it is not timed here.)  The functions
here are not cached, so that each process compiles them under its own setting.
"""

import os
import re
import subprocess
import sys
import time

import numpy as np
from numba import njit

from orbits.core import series
from orbits.core.series import (_D1, _D2, _E, _E1, _E2, _S1, _S2, _S3_HI, _S3_LO, _SQRT3, _SY,
                                _SZ, _U1, _U2, _Y, _inverse_cube)

_JIT = dict(cache=False, error_model="numpy", fastmath={"contract"})
_INLINE = dict(_JIT, inline="always")
MU = 0.0121505856
ORDERS = (16, 19, 21)


# 8-lane tuple arithmetic (a tuple is 8 values, one per state; numba has no vector type)
@njit(**_INLINE)
def ld(A, r, k):
    return (A[r, k, 0], A[r, k, 1], A[r, k, 2], A[r, k, 3],
            A[r, k, 4], A[r, k, 5], A[r, k, 6], A[r, k, 7])


@njit(**_INLINE)
def st(A, r, k, v):
    for m in range(8):
        A[r, k, m] = v[m]


@njit(**_INLINE)
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3],
            a[4] + b[4], a[5] + b[5], a[6] + b[6], a[7] + b[7])


@njit(**_INLINE)
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3],
            a[4] - b[4], a[5] - b[5], a[6] - b[6], a[7] - b[7])


@njit(**_INLINE)
def scale(c, a):
    return (c * a[0], c * a[1], c * a[2], c * a[3], c * a[4], c * a[5], c * a[6], c * a[7])


@njit(**_INLINE)
def fma(acc, a, b):  # acc + a b
    return (acc[0] + a[0] * b[0], acc[1] + a[1] * b[1], acc[2] + a[2] * b[2],
            acc[3] + a[3] * b[3], acc[4] + a[4] * b[4], acc[5] + a[5] * b[5],
            acc[6] + a[6] * b[6], acc[7] + a[7] * b[7])


@njit(**_INLINE)
def fmaw(acc, w, a, b):  # acc + w a b
    return (acc[0] + w * a[0] * b[0], acc[1] + w * a[1] * b[1], acc[2] + w * a[2] * b[2],
            acc[3] + w * a[3] * b[3], acc[4] + w * a[4] * b[4], acc[5] + w * a[5] * b[5],
            acc[6] + w * a[6] * b[6], acc[7] + w * a[7] * b[7])


@njit(**_INLINE)
def div(a, b):
    return (a[0] / b[0], a[1] / b[1], a[2] / b[2], a[3] / b[3],
            a[4] / b[4], a[5] / b[5], a[6] / b[6], a[7] / b[7])


_ZERO = (0.0,) * 8


@njit(**_JIT)
def forces8(X, W, p, mu):
    """``series._forces`` (planar, far from the primaries) for 8 states at once: ``X[:, :, m]``
    and ``W[:, :, m]`` are state m's arrays."""
    for k in range(p):
        if k == 0:
            for m in range(8):
                dx = X[0, 0, m]
                dy = X[1, 0, m]
                d1 = 0.5 + dx
                d2 = dx - 0.5
                yy = (dy + _S3_HI) + _S3_LO
                W[_D1, 0, m] = d1
                W[_D2, 0, m] = d2
                W[_Y, 0, m] = yy
                W[_S1, 0, m] = d1 * d1
                W[_S2, 0, m] = d2 * d2
                W[_SY, 0, m] = yy * yy
                W[_SZ, 0, m] = 0.0
                common = _SQRT3 * dy + (dx * dx + dy * dy)
                u1, e1 = _inverse_cube(common + dx, d1 * d1 + yy * yy)
                u2, e2 = _inverse_cube(common - dx, d2 * d2 + yy * yy)
                W[_U1, 0, m] = u1
                W[_U2, 0, m] = u2
                W[_E1, 0, m] = (1.0 - mu) * e1
                W[_E2, 0, m] = mu * e2
            e1 = ld(W, _E1, 0)
            e2 = ld(W, _E2, 0)
            fx = fy = _ZERO
        else:
            x0k = ld(X, 0, k)
            x1k = ld(X, 1, k)
            st(W, _D1, k, x0k)
            st(W, _D2, k, x0k)
            st(W, _Y, k, x1k)
            sx = sy = _ZERO
            for j in range(1, (k + 1) // 2):
                sx = fma(sx, ld(X, 0, j), ld(X, 0, k - j))
                sy = fma(sy, ld(X, 1, j), ld(X, 1, k - j))
            sx = scale(2.0, sx)
            sy = scale(2.0, sy)
            if k % 2 == 0:
                a = ld(X, 0, k // 2)
                b = ld(X, 1, k // 2)
                sx = fma(sx, a, a)
                sy = fma(sy, b, b)
            xk2 = scale(2.0, x0k)
            s1 = fma(sx, ld(W, _D1, 0), xk2)
            s2 = fma(sx, ld(W, _D2, 0), xk2)
            sy = fma(sy, scale(2.0, ld(W, _Y, 0)), x1k)
            st(W, _S1, k, s1)
            st(W, _S2, k, s2)
            st(W, _SY, k, sy)
            u1k = add(s1, sy)
            u2k = add(s2, sy)
            st(W, _U1, k, u1k)
            st(W, _U2, k, u2k)
            g1 = scale(-1.5 * k * (1.0 - mu), u1k)
            g2 = scale(-1.5 * k * mu, u2k)
            fx = fy = _ZERO
            w = -1.5 * k
            for j in range(k):
                g1 = fmaw(g1, w, ld(W, _U1, k - j), ld(W, _E1, j))
                g2 = fmaw(g2, w, ld(W, _U2, k - j), ld(W, _E2, j))
                w += 0.5
                e = ld(W, _E, j)
                fx = fma(fx, e, ld(X, 0, k - j))
                fy = fma(fy, e, ld(X, 1, k - j))
            e1 = div(g1, scale(k, ld(W, _U1, 0)))
            e2 = div(g2, scale(k, ld(W, _U2, 0)))
            st(W, _E1, k, e1)
            st(W, _E2, k, e2)
        e = add(e1, e2)
        st(W, _E, k, e)
        fx = add(fma(fx, e, ld(X, 0, 0)), scale(0.5, sub(e1, e2)))
        fy = add(fma(fy, e, ld(X, 1, 0)), add(scale(_S3_HI, e), scale(_S3_LO, e)))
        inv = 1.0 / (k + 1)
        vx = ld(X, 2, k)
        vy = ld(X, 3, k)
        st(X, 0, k + 1, scale(inv, vx))
        st(X, 1, k + 1, scale(inv, vy))
        st(X, 2, k + 1, scale(inv, sub(scale(2.0, vy), fx)))
        st(X, 3, k + 1, scale(inv, sub(scale(-2.0, vx), fy)))


@njit(**_JIT)
def _repeat_lanes(X, W, p, mu, calls):
    for _ in range(calls):
        forces8(X, W, p, mu)


@njit(**_JIT)
def _repeat_scalar(X, W, p, mu, calls):
    for _ in range(calls):
        series._forces(X, W, p, mu, 2)


def _best(func, *args):
    func(*args[:-1], 10)
    best = np.inf
    for _ in range(9):
        t = time.perf_counter()
        func(*args)
        best = min(best, time.perf_counter() - t)
    return best


def child():
    """Print, per order: us per state (scalar, 8 lanes), packed FMAs, largest difference."""
    states = 0.05 * np.random.default_rng(0).standard_normal((8, 4))
    for p in ORDERS:
        X8 = np.zeros((4, p + 1, 8))
        X8[:, 0, :] = states.T
        W8 = np.zeros((series.N_AUX, p + 1, 8))
        forces8(X8, W8, p, MU)
        diff = 0.0
        for m in range(8):
            X = np.zeros((4, p + 1))
            X[:, 0] = states[m]
            W = np.zeros((series.N_AUX, p + 1))
            series._forces(X, W, p, MU, 2)
            diff = max(diff, np.abs(X - X8[:, :, m]).max() / np.abs(X).max())
        calls = 20000
        t1 = _best(_repeat_scalar, X, W, p, MU, 8 * calls) / (8 * calls)
        t8 = _best(_repeat_lanes, X8, W8, p, MU, calls) / (8 * calls)
        packed = len(re.findall(r"vfmadd\w*pd", forces8.inspect_asm(forces8.signatures[0])))
        print(p, t1 * 1e6, t8 * 1e6, packed, diff)


def main():
    print(f"load average {os.getloadavg()}, {os.cpu_count()} cores")
    print(f"{'NUMBA_SLP_VECTORIZE':>19s} {'order':>5s} {'scalar us':>9s} {'8 lanes us':>10s} "
          f"{'ratio':>6s} {'packed FMAs':>11s} {'difference':>10s}")
    for slp in ("0", "1"):
        env = dict(os.environ, NUMBA_SLP_VECTORIZE=slp)
        out = subprocess.run([sys.executable, os.path.abspath(__file__), "--child"], env=env,
                             check=True, capture_output=True, text=True).stdout
        for line in out.splitlines():
            p, t1, t8, packed, diff = line.split()
            print(f"{slp:>19s} {p:>5s} {float(t1):9.3f} {float(t8):10.3f} "
                  f"{float(t1) / float(t8):6.2f} {packed:>11s} {float(diff):10.1e}")
    print(f"load average at the end {os.getloadavg()}")


if __name__ == "__main__":
    child() if sys.argv[1:] == ["--child"] else main()
