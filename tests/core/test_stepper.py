"""The generated Taylor stepper (orbits.core.generated.stepper, LLVM code called through ctypes
by orbits.core.single) against the numba stepper written by hand and kept in
tests/reference/taylor_stepper.py: every output equal bit for bit (status, time, steps, error estimate, samples, crossings, final state and its move)
over random cases that reach every ending (end time, crossings, samples, step limit, collision,
abort), planar and spatial, with and without the STM, forward, backward and of zero length."""

import threading
from collections import Counter

import numpy as np
import pytest

from reference import taylor_stepper as reference
from orbits.core import single
from orbits.core.status import COLLISION, INTERRUPTED, MAX_STEPS, SUCCESS
from orbits.integrate import propagate, propagate_stm, propagate_to_event
from orbits.integrate.arguments import field_arguments

MASS_RATIOS = (0.012150585609624, 0.001, 0.0385, 0.3)
#: (rtol, atol): equal, and apart so that a run switches between the two orders (few pairs:
#: each compiles kernels of its own on a fresh install)
TOLERANCES = ((1e-12, 1e-12), (1e-15, 1e-15), (1e-10, 1e-13), (1e-13, 1e-9))


def _outputs(n, times, count):
    return [np.full((times.shape[0], n), np.nan), np.full(count, np.nan),
            np.full((count, n), np.nan)]


def _generated(mu, y0, t_end, rtol, atol, times, event, max_steps, min_radius, abort):
    samples, ev_t, ev_y = out = _outputs(y0.shape[0], times, event[3])
    *result, y_out, y_move = single.taylor_run(
        y0, t_end, mu, rtol, atol, max_steps, min_radius,
        field_arguments(mu, y0.shape[0], "taylor", rtol, atol),
        np.array([abort], dtype=np.int64), times, samples, (*event, ev_t, ev_y))
    return tuple(result), [y_out, y_move, *out]


def _hand_written(mu, y0, t_end, rtol, atol, times, event, max_steps, min_radius, abort):
    n = y0.shape[0]
    y_out, y_move = np.full(n, np.nan), np.full(n, np.nan)
    samples, ev_t, ev_y = out = _outputs(n, times, event[3])
    result = reference.taylor_run(y0, t_end, mu, rtol, atol, times, max_steps, min_radius,
                                  y_out, y_move, samples, *event, ev_t, ev_y,
                                  *field_arguments(mu, n, "taylor", rtol, atol),
                                  np.array([abort], dtype=np.int64))
    return result, [y_out, y_move, *out]


def _case(rng, k):
    mu = MASS_RATIOS[k % 4]
    n = 6 if k % 3 == 0 else 4
    y = np.zeros(n)
    y[:2] = 0.5 - mu, np.sqrt(3) / 2
    y += rng.normal(0.0, 0.02 if n == 6 else 0.03, n)
    if k % 7 == 0:  # towards the smaller primary
        y[0], y[1], y[n // 2 + 1] = 1 - mu + 0.05, 0.0, 1.5
    if k % 5 == 0:
        y = np.concatenate([y, np.eye(n).ravel()])
    t_end = rng.uniform(-30.0, 30.0) if k % 11 else 0.0
    rtol, atol = TOLERANCES[k % len(TOLERANCES)]
    times = np.sort(rng.uniform(0.0, 1.0, int(rng.integers(0, 5))) * t_end)
    if t_end < 0:
        times = times[::-1].copy()
    event = (0, 0.0, 0, 0)
    if k % 4 == 1:
        c = int(rng.integers(0, y.shape[0]))
        event = (c, float(y[c] + rng.normal(0.0, 0.01)), int(rng.integers(-1, 2)),
                 int(rng.integers(1, 4)))
    max_steps = 10**6 if k % 13 else int(rng.integers(1, 20))
    min_radius = 1e-4 if k % 17 else 0.2
    return mu, y, t_end, rtol, atol, times, event, max_steps, min_radius, int(k % 29 == 0)


@pytest.mark.parametrize("seed", [1, 2])
def test_generated_stepper_equals_the_hand_written_one_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    endings, crossings, sampled = Counter(), 0, 0
    for k in range(300):
        case = _case(rng, k)
        got, got_out = _generated(*case)
        want, want_out = _hand_written(*case)
        assert got == want, (k, case)
        for a, b in zip(got_out, want_out):
            np.testing.assert_array_equal(a, b, err_msg=f"case {k}")
        endings[got[0]] += 1
        crossings += got[5]
        sampled += got[4]
    # the cases reach every ending the random draws aim at, not only the end time
    assert {SUCCESS, MAX_STEPS, COLLISION, INTERRUPTED} <= set(endings), endings
    assert crossings > 20 and sampled > 200, (crossings, sampled)


def test_runs_in_several_threads_at_once_equal_the_serial_runs():
    """Each thread has its own frame (arguments and buffers of the ctypes call): four threads
    interleaving planar, spatial, STM, sampled and event runs get the serial results."""
    mu = MASS_RATIOS[0]
    planar = np.array([0.5 - mu + 0.01, np.sqrt(3) / 2, 0.0, 0.0])
    spatial = np.array([0.5 - mu, np.sqrt(3) / 2 + 0.01, 0.01, 0.0, 0.0, 0.01])
    jobs = [lambda: propagate(planar, 30.0, mu).state,
            lambda: propagate(spatial, 20.0, mu, rtol=1e-10, atol=1e-10).state,
            lambda: propagate_stm(planar, 15.0, mu).stm.ravel(),
            lambda: propagate(spatial, 10.0, mu, times=[1.0, 5.0, 9.5]).trajectory.ravel(),
            lambda: propagate_to_event(planar, mu, "y", planar[1], count=2).times]
    serial = [job() for job in jobs]
    results, errors = {}, []

    def worker(k):
        try:
            for round_ in range(40):
                j = (k + round_) % len(jobs)
                results[k, round_] = (j, jobs[j]())
        except Exception as exc:  # reported below, with the thread's number
            errors.append((k, exc))

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert errors == [] and len(results) == 160
    for j, got in results.values():
        np.testing.assert_array_equal(got, serial[j])
