"""Benchmark of the vertical-family series model build (``build_model(mu, "vertical", N)``).

Run by hand::

    python benchmarks/bench_vertical.py

Single core (BLAS threads pinned to one before numpy loads), best of several repeats after a
warm-up (numba compilation or its on-disk cache load is not timed), split into the stages:
3-D force expansion, vertical relations with the reduced equation, Lindstedt-Poincare with the
slave series (the rest of :func:`orbits.series.models.build_model`: radius estimate, checks, is the
difference to the total).  Side by side in the same run, the baseline is the sympy closed form
at third order (:mod:`orbits.series.symbolic_vertical`), the only other route to the relations.

Target: the order-25 build under 0.3 s on one core.  Also printed: the predicted
closure (the orbit's own defect figure) at z-amplitude 0.05 for each order.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import time  # noqa: E402
import warnings  # noqa: E402

from orbits.model import systems  # noqa: E402
from orbits.series import symbolic_vertical  # noqa: E402
from orbits.series.expansion import force_expansion  # noqa: E402
from orbits.series.lindstedt import lindstedt_series  # noqa: E402
from orbits.series.models import build_vertical_model  # noqa: E402
from orbits.series.relations import build_relations  # noqa: E402

MU = systems.SYSTEMS["earth-moon"].mass_ratio
ORDERS = (3, 9, 15, 25, 35)
TARGET_25 = 0.3


def best(func, repeats=5):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    warnings.simplefilter("ignore")
    build_vertical_model(MU, 5)  # warm-up: numba compilation / cache load
    print(f"load: {os.getloadavg()[0]:.2f} (1-min average); mu = {MU}")
    print(f"{'order':>5} {'expansion':>10} {'relations':>10} {'lindstedt':>10} {'total':>9}"
          f" {'defect(0.05)':>13}")
    totals = {}
    for order in ORDERS:
        exp = force_expansion(MU, order, dimension=3)
        rel = build_relations(exp, "vertical", order)
        t_exp = best(lambda: force_expansion(MU, order, dimension=3))
        t_rel = best(lambda: build_relations(exp, "vertical", order))
        t_lp = best(lambda: lindstedt_series(rel.reduced.coefficients, rel.frequency, order,
                                             tuple(rel.slaves_complex)))
        totals[order] = best(lambda: build_vertical_model(MU, order))
        defect = build_vertical_model(MU, order).defect(0.05)
        print(f"{order:5d} {t_exp:10.4f} {t_rel:10.4f} {t_lp:10.4f} {totals[order]:9.4f}"
              f" {defect:13.2e}")
    start = time.perf_counter()
    symbolic_vertical.third_order_relations.cache_clear()
    symbolic_vertical.third_order_numeric(MU)
    sym = time.perf_counter() - start
    print(f"baseline: sympy third order (closed form + evaluation) {sym:.3f} s; "
          f"numeric order 3 {totals[3]:.4f} s (ratio {sym / totals[3]:.0f})")
    verdict = "meets" if totals[25] < TARGET_25 else "MISSES"
    print(f"order-25 build {totals[25]:.4f} s {verdict} the {TARGET_25} s target")


if __name__ == "__main__":
    main()
