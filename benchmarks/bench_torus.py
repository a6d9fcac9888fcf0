"""Benchmark of the torus models: build times, and calibration of the torus' defect figure.

Run by hand::

    python benchmarks/bench_torus.py              # build times against the issue's targets
    python benchmarks/bench_torus.py --calibrate  # defect against integrated invariance error
    python benchmarks/bench_torus.py --targets    # the verdict on the issue's target tori

Build times: single core (BLAS threads pinned to one before numpy loads), best of three
:func:`orbits.series.torus.build_torus_model` after a warm-up; targets a 2-master order-15
model under 1 s and a 3-master order-9 model under 5 s.

Targets: Earth-Moon and Sun-Jupiter, amplitudes 0.01 per mode, {long, short} at orders 3 to
15 and {long, vertical}, {long, short, vertical} at orders 3 to 9: the verdict of
:func:`orbits.series.torus_verdict.verify_torus` (invariance error over one longest period on
the default grid; NAFF of a 1,000-longest-period integration); targets below 1e-12 and 1e-10.

Calibration: Earth-Moon and Sun-Jupiter, the master sets {long, short}, {long, vertical},
{short, vertical} and all three, orders 3 to 15 (9 with the vertical mode), equal amplitudes
from 0.005 to 0.35: the predicted error :attr:`orbits.series.torus.TorusState.defect` against
the invariance error of :func:`orbits.series.torus_verdict.invariance_error` (grid points
integrated over one longest period at rtol 1e-15, atol 1e-17).  Prints the distribution of
log10(invariance / defect) where the invariance error is above the integration floor (1e-11),
and how the thresholds 1e-4 (poor) and 1 (refused) sort the cases.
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

from orbits.model import systems  # noqa: E402
from orbits.plumbing.errors import OrbitsWarning  # noqa: E402
from orbits.series.torus import build_torus_model  # noqa: E402
from orbits.series.torus_verdict import invariance_error  # noqa: E402
from orbits.series.verdict import DEFECT_FAILURE, DEFECT_WARNING  # noqa: E402

SYSTEMS = ("earth-moon", "sun-jupiter")
MODE_SETS = (("long", "short"), ("long", "vertical"), ("short", "vertical"),
             ("long", "short", "vertical"))
AMPLITUDES = (0.005, 0.01, 0.02, 0.04, 0.07, 0.12, 0.2, 0.35)
FLOOR = 1e-11


def build_times():
    mu = systems.SYSTEMS["earth-moon"].mass_ratio
    for modes, order, target in ((("long", "short"), 15, 1.0),
                                 (("long", "short", "vertical"), 9, 5.0)):
        build_torus_model(mu, modes, order)
        best = math.inf
        for _ in range(3):
            start = time.perf_counter()
            build_torus_model(mu, modes, order)
            best = min(best, time.perf_counter() - start)
        print(f"{','.join(modes):>20} order {order:2d}: {best:.3f} s (target {target:g} s)")


def targets():
    from orbits.series.torus_verdict import verify_torus

    for name in SYSTEMS:
        mu = systems.SYSTEMS[name].mass_ratio
        for modes, orders in ((("long", "short"), (3, 5, 9, 15)),
                              (("long", "vertical"), (3, 5, 9)),
                              (("long", "short", "vertical"), (3, 5, 9))):
            for order in orders:
                model = build_torus_model(mu, modes, order)
                start = time.perf_counter()
                v = verify_torus(model, [0.01] * len(modes))
                print(f"{name:>12} {','.join(modes):>20} N={order:2d}: invariance "
                      f"{v.invariance_error:9.2e}, NAFF frequency error "
                      f"{np.max(v.frequency_errors):9.2e}, {v.status} "
                      f"({time.perf_counter() - start:.1f} s)")


def calibrate():
    ratios, rows = [], []
    for name in SYSTEMS:
        mu = systems.SYSTEMS[name].mass_ratio
        for modes in MODE_SETS:
            orders = (3, 5, 7, 9) if "vertical" in modes else (3, 5, 9, 15)
            for order in orders:
                model = build_torus_model(mu, modes, order)
                for eps in AMPLITUDES:
                    amps = [eps] * len(modes)
                    defect = model.defect(amps)
                    if not defect <= DEFECT_FAILURE:
                        rows.append((name, modes, order, eps, defect, math.nan))
                        continue
                    inv, _ = invariance_error(model, amps, grid=6)
                    rows.append((name, modes, order, eps, defect, inv))
                    if inv > FLOOR:
                        ratios.append(inv / defect)
    for name, modes, order, eps, defect, inv in rows:
        print(f"{name:>12} {','.join(modes):>20} N={order:2d} eps={eps:<6g} "
              f"defect {defect:9.2e} invariance {inv:9.2e}")
    logs = np.log10(ratios)
    print(f"\n{len(rows)} cases, {len(ratios)} resolved (invariance > {FLOOR:g}): "
          f"log10(invariance / defect) in [{logs.min():.2f}, {logs.max():.2f}], median "
          f"{np.median(logs):.2f}, 95% below {np.quantile(logs, 0.95):.2f}")
    kept = [r for r in rows if r[4] <= DEFECT_WARNING]
    poor = [r for r in rows if DEFECT_WARNING < r[4] <= DEFECT_FAILURE]
    refused = [r for r in rows if not r[4] <= DEFECT_FAILURE]
    print(f"predicted <= {DEFECT_WARNING:g}: {len(kept)}, worst invariance "
          f"{max(r[5] for r in kept):.2e}")
    if poor:
        print(f"predicted in ({DEFECT_WARNING:g}, {DEFECT_FAILURE:g}]: {len(poor)}, invariance "
              f"{min(r[5] for r in poor):.2e} to {max(r[5] for r in poor):.2e}")
    print(f"refused (predicted > {DEFECT_FAILURE:g}): {len(refused)}")


if __name__ == "__main__":
    warnings.simplefilter("ignore", OrbitsWarning)
    if "--calibrate" in sys.argv[1:]:
        calibrate()
    elif "--targets" in sys.argv[1:]:
        targets()
    else:
        build_times()
