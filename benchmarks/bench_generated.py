"""Generated Taylor kernels (LLVM, :mod:`orbits.core.generated`) against the hand-written numba
recurrences (``tests/reference/taylor_recurrences.py``, the former core), side by side in one
run.  Run by hand::

    python benchmarks/bench_generated.py

For each field (planar, spatial; with and without the STM) and the orders of the Taylor
stepper at rtol 1e-12 and 1e-15 (``order_for``: 15 and 19), printed: microseconds per
evaluation of the Taylor coefficients of one state for series.py, the generated scalar kernel
and the generated SIMD kernel (per state: the time of one call over its lanes), each the best
of 7 repeats of a numba loop of calls (so the call overhead is numba's, as in the stepper);
then the compile time of each generated kernel from an empty cache (the one line it prints on
stderr is silenced here) and the time to load it from the cache in a fresh table; for the
straight-line kernels and for the looped ones (``build(..., looped=True)``).  The state is an
Earth-Moon L4 offset of 0.05, mu of Earth-Moon.
"""

import contextlib
import io
import os
import sys
import tempfile
import time

import numpy as np
from numba import njit

from orbits.core import fields
from orbits.core.generated import llvm as gl
from orbits.core.generated.decomposition import decompose
from orbits.core.taylor import order_for
from orbits.model.equations import cr3bp_centred

# the hand-written recurrences, kept once in the tests (tests/reference) as the baseline
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
from reference import taylor_recurrences as series  # noqa: E402

MU = 0.012150585609624
ORDERS = (order_for(1e-12), order_for(1e-15))
CALLS = 20000


@njit(cache=False)
def _loop_series(X, W, p, mu, n):
    for _ in range(n):
        series.cr3bp(X, W, p, mu)


@njit(cache=False)
def _loop_generated(address, X, P, n):
    for _ in range(n):
        fields.call(address, X, P)


def _best(f, *args):
    f(*args[:-1], 10)
    best = np.inf
    for _ in range(7):
        t = time.perf_counter()
        f(*args)
        best = min(best, time.perf_counter() - t)
    return best / args[-1]


def _state(spatial, stm):
    npos = 3 if spatial else 2
    d = np.array([0.03, -0.04, 0.01, 0.02, 0.03, -0.01] if spatial else [0.03, -0.04, 0.02, 0.03])
    return np.concatenate([d, np.eye(2 * npos).ravel()]) if stm else d


def main():
    width = gl.simd_width()
    os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="bench-generated-")  # cold cache
    gl.forget()
    print(f"lanes: {width} (host {gl._host()['cpu']});  us per state; compile = cold, load = "
          f"from the disk cache")
    for looped in (False, True):
        print("\nlooped kernels (orders >= 3 in loops)" if looped else
              "straight-line kernels")
        print(f"{'field':<16}{'p':>3}{'series.py':>11}{'gen x1':>9}{'gen x' + str(width):>9}"
              f"{'ratio1':>8}{'ratioW':>8}{'compile1':>10}{'compileW':>10}{'load1':>8}"
              f"{'loadW':>8}")
        for spatial in (False, True):
            for stm in (False, True):
                _rows(spatial, stm, width, looped)
    print("ratio: series.py time / generated time per state (> 1: generated faster)")


def _rows(spatial, stm, width, looped):
    dec = decompose(cr3bp_centred(spatial, stm))
    n = dec.n
    x0 = _state(spatial, stm)
    for p in ORDERS:
        with contextlib.redirect_stderr(io.StringIO()):
            k1 = gl.build(dec, p, 1, looped=looped)
            kw = gl.build(dec, p, width, looped=looped)
        gl.forget()
        l1 = gl.build(dec, p, 1, looped=looped)
        lw = gl.build(dec, p, width, looped=looped)
        assert not (l1.compiled or lw.compiled)
        X = np.zeros((n, p + 1))
        X[:, 0] = x0
        W = np.zeros((series.N_AUX, p + 1))
        XW = np.zeros((n, p + 1, width))
        XW[:, 0] = x0[:, None]
        P, PW = np.array([MU]), np.full((1, width), MU)
        ts = _best(_loop_series, X, W, p, MU, CALLS)
        t1 = _best(_loop_generated, l1.address, X, P, CALLS)
        tw = _best(_loop_generated, lw.address, XW, PW, CALLS) / width
        name = ("spatial" if spatial else "planar") + (" + STM" if stm else "")
        print(f"{name:<16}{p:>3}{ts * 1e6:>11.3f}{t1 * 1e6:>9.3f}{tw * 1e6:>9.3f}"
              f"{ts / t1:>8.2f}{ts / tw:>8.2f}{k1.seconds:>9.2f}s{kw.seconds:>9.2f}s"
              f"{l1.seconds * 1e3:>6.1f}ms{lw.seconds * 1e3:>6.1f}ms")


if __name__ == "__main__":
    main()
