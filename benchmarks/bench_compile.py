"""Cold compile time of the integrator kernels and the warm first call, run by hand::

    python benchmarks/bench_compile.py

1. cold: a new process with an empty ``NUMBA_CACHE_DIR`` (which also holds the cache of the
   generated code) calls, in order, ``propagate`` (Taylor), ``propagate_stm``,
   ``propagate_to_event``, the same with ``method="DOP853"`` and ``propagate_batch`` for both
   methods, each on planar and spatial states.  Printed per entry point (``taylor_run``: the
   single Taylor run of :mod:`orbits.core.single`, the generated stepper and kernels, no numba;
   the others: the numba entry points of :mod:`orbits.core.kernels`): the wall time of the
   calls that compile it and the number of numba functions (specialisations) compiled on the
   way, with the process's CPU time beside the wall time, and the part of it spent in LLVM
   (numba's ``llvm_lock`` event: optimisation and code generation); the rest is numba's own
   typing and lowering, or for ``taylor_run`` the generation of the IR.
2. warm: a second new process on the cache filled by the first: the import time and the first
   call of each entry point (the first numba one loads numba's registries).

The load average is printed beside the figures, which depend on whatever else runs on the
cores.
"""

import os
import subprocess
import sys
import tempfile

_CHILD = r"""
import sys, time
t0 = time.perf_counter()
import numpy as np
from numba.core import event
from orbits.integrate import propagate, propagate_batch, propagate_stm, propagate_to_event
t_import = time.perf_counter() - t0
MU = 0.0121505856
P = np.array([0.487849, 0.866025, 0.01, -0.01])
S = np.array([0.487849, 0.866025, 0.01, 0.01, -0.01, 0.005])
calls = [
    ("taylor_run", lambda: propagate(P, 1.0, MU)),
    ("taylor_run", lambda: propagate(S, 1.0, MU)),
    ("taylor_run", lambda: propagate_stm(P, 1.0, MU, times=[0.5])),
    ("taylor_run", lambda: propagate_stm(S, 1.0, MU)),
    ("taylor_run", lambda: propagate_to_event(P, MU, "y", 0.866025, max_time=10.0)),
    ("dop853_run", lambda: propagate(P, 1.0, MU, method="DOP853")),
    ("dop853_run", lambda: propagate(S, 1.0, MU, method="DOP853", times=[0.5])),
    ("dop853_run", lambda: propagate_stm(P, 1.0, MU, method="DOP853")),
    ("dop853_run", lambda: propagate_stm(S, 1.0, MU, method="DOP853")),
    ("taylor_batch", lambda: propagate_batch(np.tile(P, (3, 1)), 1.0, MU)),
    ("taylor_batch", lambda: propagate_batch(np.tile(S, (3, 1)), 1.0, MU, stm=True)),
    ("dop853_batch", lambda: propagate_batch(np.tile(P, (3, 1)), 1.0, MU, method="DOP853")),
    ("dop853_batch", lambda: propagate_batch(np.tile(S, (3, 1)), 1.0, MU, stm=True,
                                             method="DOP853")),
]
times, cpu, llvm, counts = {}, {}, {}, {}
for name, call in calls:
    llvm_s = []
    with event.install_recorder("numba:compile") as rec, \
            event.install_timer("numba:llvm_lock", llvm_s.append):
        t, c = time.perf_counter(), time.process_time()
        call()
        dt, dc = time.perf_counter() - t, time.process_time() - c
    n = sum(1 for _, ev in rec.buffer if ev.is_start)
    times[name] = times.get(name, 0.0) + dt
    cpu[name] = cpu.get(name, 0.0) + dc
    llvm[name] = llvm.get(name, 0.0) + sum(llvm_s)
    counts[name] = counts.get(name, 0) + n
print(f"import {t_import:.3f}")
for name in times:
    print(f"{name} {times[name]:.3f} {counts[name]} {cpu[name]:.3f} {llvm[name]:.3f}")
"""


def _child(cache):
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    out = subprocess.run([sys.executable, "-c", _CHILD], env=env, check=True,
                         capture_output=True, text=True).stdout
    return [line.split() for line in out.splitlines()]


def main():
    print(f"load average {os.getloadavg()}, {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as cache:
        cold = _child(cache)
        warm = _child(cache)
    print(f"{'entry point':14s} {'cold s':>8s} {'(CPU s)':>8s} {'(LLVM s)':>8s} {'compiled':>8s} "
          f"{'warm first call s':>18s}")
    total = [0.0] * 4
    for c, w in zip(cold[1:], warm[1:]):
        row = (float(c[1]), float(c[3]), float(c[4]), float(w[1]))
        total = [a + b for a, b in zip(total, row)]
        print(f"{c[0]:14s} {row[0]:8.2f} {row[1]:8.2f} {row[2]:8.2f} {c[2]:>8s} {row[3]:18.3f}")
    print(f"{'all':14s} {total[0]:8.2f} {total[1]:8.2f} {total[2]:8.2f} {'':8s} {total[3]:18.3f}")
    print(f"import (cold cache / warm cache): {float(cold[0][1]):.3f} / {float(warm[0][1]):.3f} s")
    print(f"load average at the end {os.getloadavg()}")


if __name__ == "__main__":
    main()
