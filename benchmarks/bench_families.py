"""Benchmark: four L4 families of Earth-Moon in 3-D (long, short, vertical and the axial family
from the vertical family's first branch point), with every bifurcation located, and the same
run for Sun-Jupiter and Saturn-Titan.

Run by hand::

    python benchmarks/bench_families.py [--systems earth-moon,sun-jupiter,saturn-titan]

Progress bars on stderr (tqdm), one line per family on stdout: members, bifurcations, stop,
largest independent closure of a sample of members (scipy DOP853 on the hand-written field of
tests/reference/cr3bp.py, rtol 1e-13), and wall time.  Target: the Earth-Moon four-family
run under 5 minutes.  Baseline side by side: the planar (4-state) continuation of
the same long/short families, ``orbits.continuation.follow_family``.
"""

import argparse
import os
import sys
import time

import numpy as np
from tqdm import tqdm

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
from reference import cr3bp as reference  # noqa: E402

from orbits import continuation as c  # noqa: E402
from orbits.model.systems import SYSTEMS  # noqa: E402

MASS_RATIOS = {"earth-moon": 0.012150585609624, "sun-jupiter": SYSTEMS["sun-jupiter"].mass_ratio,
               "saturn-titan": 2.366e-4}
COUNTS = {"long": 300, "short": 300, "vertical": 120, "axial": 700}


def closure(m, mu):
    end = reference.flow(m.state, m.period, mu, rtol=1e-13, atol=1e-14)
    return np.linalg.norm(end - m.state) / np.linalg.norm(m.state - reference.l4(mu, True))


def run(name, mu, label, func):
    bar = tqdm(total=COUNTS[label], desc=f"{name} {label}", unit="member", file=sys.stderr,
               leave=False)
    start = time.perf_counter()
    fam = func(lambda m: bar.update(1))
    wall = time.perf_counter() - start
    bar.close()
    sample = fam.members[:: max(1, len(fam.members) // 10)] + (fam.members[-1],)
    worst = max(closure(m, mu) for m in sample)
    kinds = ", ".join(f"{b.kind}@C={b.member.jacobi_constant:.6f}" for b in fam.bifurcations)
    last = fam.members[-1]
    print(f"{name:12s} {label:8s} {len(fam.members):4d} members {wall:7.2f} s  closure "
          f"{worst:.1e}  stop {fam.stop_kind} (last member {len(fam.members) - 1}: "
          f"C = {last.jacobi_constant:.10f}, T = {last.period:.10f})  [{kinds}]", flush=True)
    print(f"{'':12s} {label:8s} stop reason: {fam.stop_reason}", flush=True)
    return fam, wall


def system(name):
    mu = MASS_RATIOS[name]
    total = 0.0
    for fam_name in ("long", "short"):
        state, period = c.planar_seed(mu, fam_name)
        _, wall = run(name, mu, fam_name, lambda p, s=state, t=period, f=fam_name:
                      c.follow_spatial_family(mu, f, s, t, count=COUNTS[f], step=0.05,
                                              stop_at=("resonance",), progress=p))
        total += wall
    state, period = c.vertical_seed(mu, 0.05)
    vertical, wall = run(name, mu, "vertical", lambda p: c.follow_spatial_family(
        mu, "vertical", state, period, count=COUNTS["vertical"], step=0.05, progress=p))
    total += wall
    points = [k for k, b in enumerate(vertical.bifurcations) if b.q == 1]
    if points:
        _, wall = run(name, mu, "axial", lambda p: c.switch_branch(
            vertical, points[0], step=0.02, count=COUNTS["axial"], family="axial",
            progress=p))
        total += wall
    else:
        print(f"{name:12s} axial: no branch point on the vertical family")
    start = time.perf_counter()
    for fam_name in ("long", "short"):
        c.follow_family(mu, fam_name, count=COUNTS[fam_name], step=0.05)
    print(f"{name:12s} total {total:.1f} s (baseline: planar 4-state long+short "
          f"{time.perf_counter() - start:.1f} s)", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--systems", default="earth-moon,sun-jupiter,saturn-titan")
    args = parser.parse_args()
    print(f"load: {os.getloadavg()[0]:.2f} (1-min average)")
    for name in args.systems.split(","):
        system(name)


if __name__ == "__main__":
    main()
