"""Benchmark of the series model build, and calibration of the series orbits' defect figure.

Run by hand::

    python benchmarks/bench_series.py              # build times
    python benchmarks/bench_series.py --calibrate  # defect against true closure, a grid

Build times: single core (BLAS threads pinned to one before numpy loads), best of several
repeats of :func:`orbits.series.models.build_model` after a warm-up (numba compilation or its
on-disk cache load is not timed), split into the stages (force expansion, relations with the
reduced equation, Lindstedt-Poincare with the slave series).  Side by side in the same run, the
baseline is the sympy closed-form route at third order
(:func:`orbits.series.symbolic.third_order_relations`, then its numeric evaluation), the only
other way the package has of computing relations.

Targets (Earth-Moon, tangential master, both families): order 25 under 0.1 s, order 40 under
0.5 s, order 40 without the sine-secular warning.

Calibration: for mu in {0.0121505856, 0.001}, both families, orders 3..25 and amplitudes from a
quarter of the estimated radius of convergence to three times it, the predicted closure
(:meth:`orbits.series.models.SeriesModel.defect`) against the true closure
|X(T) - X0| / |X0 - X_L4| of ``orbits.propagate(state, period, mu, rtol=1e-13, atol=1e-13)``;
prints the distribution of log10(true / predicted) where the true closure is above the
integration floor (1e-10), and how the thresholds of :mod:`orbits.series.verdict`,
``DEFECT_WARNING`` (1e-4, warning) and ``DEFECT_FAILURE`` (1, refusal), sort the cases.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

from orbits.model import cr3bp, systems  # noqa: E402
from orbits.series import symbolic
from orbits.series.expansion import force_expansion  # noqa: E402
from orbits.series.lindstedt import lindstedt_series  # noqa: E402
from orbits.plumbing.errors import NumericalFailure  # noqa: E402
from orbits.series.relations import build_relations  # noqa: E402
from orbits.series.models import build_model  # noqa: E402
from orbits.series.verdict import DEFECT_FAILURE, DEFECT_WARNING  # noqa: E402

MU = systems.SYSTEMS["earth-moon"].mass_ratio
TARGETS = {25: 0.100, 40: 0.500}
ORDERS = (3, 9, 15, 25, 40, 60)


def best_of(fn, repeats):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def stages(family, order):
    """Best-of times of the three stages."""
    exp = force_expansion(MU, order)
    rel = build_relations(exp, family, order)
    t_exp = best_of(lambda: force_expansion(MU, order), 3)
    t_rel = best_of(lambda: build_relations(exp, family, order), 3)
    t_lin = best_of(lambda: lindstedt_series(rel.reduced.coefficients, rel.frequency, order,
                                             tuple(rel.slaves_complex)), 3)
    return t_exp, t_rel, t_lin


def timings():
    warnings.simplefilter("ignore")
    build_model(MU, "long", 3)  # warm-up: numba kernels
    print(f"series build, mu = {MU}, one core, best of repeats")
    print(f"{'family':>6} {'order':>5} {'build [ms]':>11} {'target [ms]':>12} {'ok':>3} "
          f"{'expansion':>10} {'relations':>10} {'lindstedt':>10} {'sine warning':>13}")
    times = {}
    for family in ("long", "short"):
        for order in ORDERS:
            repeats = 7 if order <= 25 else 3
            t = best_of(lambda: build_model(MU, family, order), repeats)
            times[family, order] = t
            target = TARGETS.get(order)
            ok = "" if target is None else ("yes" if t < target else "NO")
            tgt = "" if target is None else f"{target * 1e3:.0f}"
            split = " ".join(f"{s * 1e3:10.2f}" for s in stages(family, order))
            sine = any("sine-secular" in w for w in build_model(MU, family, order).warnings)
            print(f"{family:>6} {order:>5} {t * 1e3:11.2f} {tgt:>12} {ok:>3} {split} "
                  f"{'yes' if sine else 'no':>13}")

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


def true_closure(state, period, mu):
    """|X(T) - X0| / |X0 - X_L4| with the accurate integration (inf when it fails)."""
    from orbits import propagate

    try:
        end = propagate(state, period, mu, rtol=1e-13, atol=1e-13).state
    except NumericalFailure:
        return math.inf
    return float(np.linalg.norm(end - state) / np.linalg.norm(state - cr3bp.l4_state(mu)))


def calibration_cases():
    """(mu, family, order, eps, predicted, true) over the calibration grid."""
    fractions = (0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 3.0)
    for mu in (0.0121505856, 0.001):
        for family in ("long", "short"):
            for order in (3, 5, 7, 9, 12, 15, 20, 25):
                model = build_model(mu, family, order)
                radius = min(model.radius_of_convergence, 0.9)
                for f in fractions:
                    eps = f * radius
                    predicted = model.defect(eps)
                    w = model.series.frequency(eps)
                    if not (w > 0.0 and math.isfinite(predicted)):
                        yield mu, family, order, eps, predicted, math.inf
                        continue
                    state = cr3bp.principal_to_synodic(model._principal_state(eps, 0.0), mu)
                    yield mu, family, order, eps, predicted, true_closure(state, 2 * math.pi / w, mu)


def calibrate():
    warnings.simplefilter("ignore")
    rows = list(calibration_cases())
    pred = np.array([r[4] for r in rows])
    true = np.array([r[5] for r in rows])
    resolved = np.isfinite(pred) & np.isfinite(true) & (true > 1e-10)
    ratio = np.log10(true[resolved] / pred[resolved])
    print(f"{len(rows)} cases; {resolved.sum()} with 1e-10 < true closure < inf")
    print("log10(true / predicted): min %.2f, 5%% %.2f, median %.2f, 95%% %.2f, max %.2f"
          % (ratio.min(), *np.percentile(ratio, [5, 50, 95]), ratio.max()))
    for name, lo, hi in (("ok", 0.0, DEFECT_WARNING), ("warned", DEFECT_WARNING, DEFECT_FAILURE),
                         ("refused", DEFECT_FAILURE, math.inf)):
        sel = (pred > lo) & (pred <= hi) if hi < math.inf else ~(pred <= lo)
        t = true[sel]
        print(f"{name:>8}: {sel.sum():4d} cases, true closure min {np.min(t, initial=math.inf):.2e}, "
              f"max {np.max(t, initial=0):.2e}, median {np.median(t) if len(t) else math.nan:.2e}, "
              f"below 1e-4: {(t < 1e-4).sum()}, below 1e-1: {(t < 1e-1).sum()}")
    score = np.where(resolved, true / np.where(pred > 0, pred, np.inf), -np.inf)
    worst = np.argsort(-score)[:5]
    print("largest true / predicted among the resolved cases:")
    for k in worst:
        print("   mu %.4g %5s order %2d eps %.3f predicted %.2e true %.2e" % rows[k])


if __name__ == "__main__":
    calibrate() if "--calibrate" in sys.argv[1:] else timings()
