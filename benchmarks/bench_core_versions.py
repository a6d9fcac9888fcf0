"""The Taylor kernel of ``orbits/core`` at a git revision against the working tree's, in one
process with their timing rounds interleaved.  Run by hand::

    python benchmarks/bench_core_versions.py 6e2dd1e

The shared machine's speed drifts by up to 1.5x over seconds, so two separate benchmark runs
cannot resolve a 10-30% change; here each round of one version is followed by a round of the
other and the best of 25 rounds is kept for each.  The revision's ``orbits/core`` is copied
into a temporary package (its numba kernels compile there on first use, about 30 s) and must
have the working tree's ``kernels.taylor_run`` signature.  Cases: one period of the Earth-Moon
order-15 series orbits (long eps = 0.05, short eps = 0.1) at three tolerances, the state alone
and with the STM; the kernel is called directly (no Python validation or result object).
"""

import importlib
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import orbits
from orbits import systems
from orbits.core import kernels
from orbits.integrate.limits import DEFAULT_MAX_STEPS, DEFAULT_MIN_RADIUS

MU = systems.SYSTEMS["earth-moon"].mass_ratio
ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def core_at(revision, where):
    """Import ``orbits/core`` as it was at ``revision`` as a package in ``where``."""
    name = "core_" + "".join(c for c in revision if c.isalnum())
    files = subprocess.run(["git", "-C", ROOT, "ls-tree", "--name-only", revision,
                            "orbits/core/"], check=True, capture_output=True, text=True)
    os.makedirs(os.path.join(where, name))
    for path in files.stdout.split():
        if path.endswith(".py"):
            text = subprocess.run(["git", "-C", ROOT, "show", f"{revision}:{path}"],
                                  check=True, capture_output=True, text=True).stdout
            with open(os.path.join(where, name, os.path.basename(path)), "w") as f:
                f.write(text)
    sys.path.insert(0, where)
    return importlib.import_module(name + ".kernels")


def runner(kern, y0, period, tol):
    n = y0.shape[0]
    y_out, y_move = np.empty(n), np.empty(n)
    no_times, no_rows, zero = np.empty(0), np.empty((0, n)), np.int64(0)

    def run():
        return kern.taylor_run(y0, period, MU, tol, tol, no_times, DEFAULT_MAX_STEPS,
                               DEFAULT_MIN_RADIUS, y_out, y_move, no_rows, zero, 0.0, zero, zero,
                               no_times, no_rows)
    return run


def rounds(run, number):
    start = time.perf_counter()
    for _ in range(number):
        run()
    return time.perf_counter() - start


def main():
    revision = sys.argv[1] if len(sys.argv) > 1 else "HEAD"
    print(f"load average {os.getloadavg()}; A = orbits/core at {revision}, B = working tree; "
          "A/B > 1: the working tree is faster")
    with tempfile.TemporaryDirectory() as where:
        old = core_at(revision, where)
        for family, eps in (("long", 0.05), ("short", 0.1)):
            orb = orbits.build_model(MU, family, order=15).orbit(eps)
            state, period = np.asarray(orb.state, float), float(orb.period)
            for stm in (False, True):
                y0 = np.concatenate([state, np.eye(4).ravel()]) if stm else state
                for tol in (1e-11, 1e-13, 1e-15):
                    a, b = runner(old, y0, period, tol), runner(kernels, y0, period, tol)
                    ra, rb = a(), b()
                    number = max(1, int(0.02 / max(rounds(b, 1), 1e-7)))
                    best_a = best_b = math.inf
                    for _ in range(25):
                        best_a = min(best_a, rounds(a, number))
                        best_b = min(best_b, rounds(b, number))
                    print(f"  {family:5s} {'state+STM' if stm else 'state    '} tol {tol:g}: "
                          f"A {best_a / number * 1e6:7.1f} us  B {best_b / number * 1e6:7.1f} us"
                          f"  A/B {best_a / best_b:.2f}  (steps {ra[2]} / {rb[2]})")
    print(f"load average at the end {os.getloadavg()}")


if __name__ == "__main__":
    main()
