"""The Taylor kernel of ``orbits/core`` at a git revision against the working tree's, in one
process with their timing rounds interleaved.  Run by hand::

    python benchmarks/bench_core_versions.py 6e2dd1e

On a shared machine the speed drifts over seconds by more than a 10-30% change, so two
separate benchmark runs cannot resolve one; here each round of one version is followed by a
round of the other and the best of 25 rounds of about 0.05 s is kept for each
(``paired_times`` and ``kernel_call`` of bench_integrate).  The revision's ``orbits`` package is
copied into a temporary directory under another name, its absolute imports of ``orbits``
renamed (its kernels compile there on first use); its Taylor run is called as
``kernel_call`` calls that revision's (the generated stepper, or the numba ``taylor_run``),
on the working tree's generated field.  Cases: one period of the Earth-Moon
order-15 series orbits (long eps = 0.05, short eps = 0.1) at three tolerances, the state alone
and with the STM; the kernel is called directly (no Python validation or result object).
"""

import importlib
import os
import re
import subprocess
import sys
import tempfile

import numpy as np

import orbits
from bench_integrate import MU, kernel_call, paired_times  # the same kernel call and timing
ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def core_at(revision, where):
    """Import ``orbits/core`` as it was at ``revision``, from a copy of that revision's
    ``orbits`` package in ``where`` named ``orbits_<revision>``."""
    name = "orbits_" + "".join(c for c in revision if c.isalnum())
    files = subprocess.run(["git", "-C", ROOT, "ls-tree", "-r", "--name-only", revision,
                            "orbits/"], check=True, capture_output=True, text=True)
    for path in files.stdout.split():
        if not path.endswith(".py"):
            continue
        text = subprocess.run(["git", "-C", ROOT, "show", f"{revision}:{path}"],
                              check=True, capture_output=True, text=True).stdout
        text = re.sub(r"\b(from|import) orbits\b", rf"\1 {name}", text)
        target = os.path.join(where, name, os.path.relpath(path, "orbits"))
        os.makedirs(os.path.dirname(target), exist_ok=True)
        with open(target, "w") as f:
            f.write(text)
    sys.path.insert(0, where)
    return importlib.import_module(name + ".core")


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
                    a = kernel_call(y0, period, tol, core=old)
                    b = kernel_call(y0, period, tol)
                    steps_a, steps_b = a()[2], b()[2]
                    t_a, t_b = paired_times([a, b], repeat=25)
                    print(f"  {family:5s} {'state+STM' if stm else 'state    '} tol {tol:g}: "
                          f"A {t_a * 1e6:7.1f} us  B {t_b * 1e6:7.1f} us  A/B {t_a / t_b:.2f}"
                          f"  (steps {steps_a} / {steps_b})")
    print(f"load average at the end {os.getloadavg()}")


if __name__ == "__main__":
    main()
