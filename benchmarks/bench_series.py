"""Benchmark of the series model build (force expansion, relations, Lindstedt-Poincare).

Run by hand::

    python benchmarks/bench_series.py

Single core (BLAS threads pinned to one before numpy loads).  Timings are the best of several
repeats of :func:`orbits.series.build_model` after a warm-up (numba compilation or its on-disk
cache load is not timed).  Side by side in the same run, the baseline is the sympy closed-form
route at third order (:func:`orbits.symbolic.third_order_relations`, then its numeric
evaluation), the only other way the package has of computing relations.

Targets (Earth-Moon, long family, tangential master): order 15 under 50 ms, order 25 under 0.3 s.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import time  # noqa: E402

from orbits import cr3bp, symbolic  # noqa: E402
from orbits.expansion import force_expansion  # noqa: E402
from orbits.series import build_model  # noqa: E402

MU = cr3bp.SYSTEMS["earth-moon"]
TARGETS = {15: 0.050, 25: 0.300}


def best_of(fn, repeats):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def main():
    build_model(MU, "long", 3)  # warm-up: numba kernels
    print(f"series build, mu = {MU}, one core, best of repeats")
    print(f"{'family':>6} {'order':>5} {'build [ms]':>11} {'target [ms]':>12} {'ok':>3}")
    times = {}
    for family in ("long", "short"):
        for order in (3, 9, 15, 25):
            t = best_of(lambda: build_model(MU, family, order), 7)
            times[family, order] = t
            target = TARGETS.get(order)
            ok = "" if target is None else ("yes" if t < target else "NO")
            tgt = "" if target is None else f"{target * 1e3:.0f}"
            print(f"{family:>6} {order:>5} {t * 1e3:11.2f} {tgt:>12} {ok:>3}")

    # baseline: the sympy route at order 3 (symbolic solve cached after the first call, so
    # the first call is timed once and the numeric evaluation separately)
    symbolic.third_order_relations.cache_clear()
    start = time.perf_counter()
    symbolic.third_order_relations()
    t_symbolic = time.perf_counter() - start
    exp = force_expansion(MU, 3)
    t_eval = best_of(lambda: symbolic.third_order_numeric(exp, "long"), 3)
    t_numeric = times["long", 3]
    print()
    print(f"order 3 relations: numeric engine {t_numeric * 1e3:.2f} ms; sympy closed form "
          f"{t_symbolic * 1e3:.0f} ms to derive + {t_eval * 1e3:.1f} ms to evaluate")
    print(f"ratio sympy (derive + evaluate) / numeric: {(t_symbolic + t_eval) / t_numeric:.0f}x; "
          f"evaluate only / numeric: {t_eval / t_numeric:.0f}x")


if __name__ == "__main__":
    main()
