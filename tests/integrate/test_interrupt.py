"""The abort flag of the compiled propagations (orbits.integrate.interrupt), in process: a
stopping signal sets it through the watcher thread, the kernel returns INTERRUPTED, and a
handler that returns (a caller's own) gets the uninterrupted result, the run done again; other
signals, other threads and a forked child leave it alone.  That Ctrl-C ends a long run at
once is tested on subprocesses in tests/robustness/test_kernel_interrupt.py."""

import os
import signal
import threading
import time

import numpy as np
import pytest

from orbits.core import single
from orbits.integrate import arguments
from orbits.integrate import (INTERRUPTED, STATUS_MESSAGES, SUCCESS, interrupt, propagate,
                              propagate_batch, propagate_to_event)
from reference import EARTH_MOON

NEAR_L4 = np.array([0.5 - EARTH_MOON + 0.01, 3**0.5 / 2, 0.0, 0.0])


@pytest.fixture
def own_sigint_handler():
    """A SIGINT handler that counts and returns (as a caller's own may), restored after."""
    calls = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: calls.append(signum))
    yield calls
    signal.signal(signal.SIGINT, previous)
    interrupt.FLAG[0] = 0


def _signalled_once(monkeypatch, name, cut=1):
    """Wrap the kernel ``name`` (a single Taylor run of ``orbits.core.single``, or a numba
    entry point of ``orbits.core.kernels``): its first call sends SIGINT to this process, and
    its first ``cut`` calls (the slices of a batch's first pass, in their threads) wait until
    the watcher has set the flag they were given before they start.  Returns the list of the
    statuses the kernel gives (a batch's: the status column of its slice)."""
    module = single if name in ("taylor_run", "state_run") else arguments.numba_kernels()
    real, statuses, lock, calls = getattr(module, name), [], threading.Lock(), []

    def wrapper(*args, **kwargs):
        with lock:
            calls.append(len(calls))
            first, wait = len(calls) == 1, len(calls) <= cut
        if first:
            os.kill(os.getpid(), signal.SIGINT)
        abort = args[8] if module is single else args[-1]  # the kernel's own flag
        end = time.monotonic() + 10.0
        while wait and not abort[0] and time.monotonic() < end:
            time.sleep(0.001)
        out = real(*args, **kwargs)
        statuses.append(out[0] if out is not None else args[8][:, 0].copy())  # stats
        return out

    monkeypatch.setattr(module, name, wrapper)
    return statuses


def test_the_main_thread_has_a_watcher():
    assert interrupt.flag() is interrupt.FLAG
    assert interrupt._pipe is not None and interrupt.FLAG[0] == 0


@pytest.mark.parametrize("method, name, start", [
    ("taylor", "state_run", NEAR_L4),  # an array: the compiled entry
    ("taylor", "taylor_run", list(NEAR_L4)),  # anything else: validated in Python
    ("DOP853", "dop853_run", NEAR_L4)])
def test_a_handler_that_returns_gets_the_uninterrupted_result(method, name, start, monkeypatch,
                                                              own_sigint_handler):
    expected = propagate(start, 50.0, EARTH_MOON, method=method)
    statuses = _signalled_once(monkeypatch, name)
    got = propagate(start, 50.0, EARTH_MOON, method=method)
    assert statuses == [INTERRUPTED, SUCCESS] and own_sigint_handler == [signal.SIGINT]
    assert np.array_equal(got.state, expected.state) and got.steps == expected.steps
    assert interrupt.FLAG[0] == 0


def test_an_interrupted_crossing_search_is_run_again(monkeypatch, own_sigint_handler):
    expected = propagate_to_event(NEAR_L4, EARTH_MOON, "y", NEAR_L4[1], count=3)
    statuses = _signalled_once(monkeypatch, "taylor_run")
    got = propagate_to_event(NEAR_L4, EARTH_MOON, "y", NEAR_L4[1], count=3)
    assert statuses == [INTERRUPTED, SUCCESS]
    assert np.array_equal(got.times, expected.times) and got.times.shape == (3,)


@pytest.mark.parametrize("workers", [1, 2])
def test_the_rows_of_an_interrupted_batch_are_run_again(workers, monkeypatch,
                                                        own_sigint_handler):
    states = NEAR_L4 + 1e-3 * np.arange(12)[:, None] * np.array([1.0, 0.0, 0.0, 1.0])
    expected = propagate_batch(states, 30.0, EARTH_MOON, workers=workers)
    statuses = _signalled_once(monkeypatch, "taylor_batch", cut=workers)
    got = propagate_batch(states, 30.0, EARTH_MOON, workers=workers)
    # every slice of the first pass stopped at its first step; the second pass ran all rows
    rows = np.concatenate(statuses)
    assert len(statuses) == 2 * workers and rows.shape == (24,)
    assert np.all(rows[:12] == INTERRUPTED) and np.all(rows[12:] == SUCCESS)
    assert np.array_equal(got.states, expected.states) and np.all(got.status == SUCCESS)
    assert np.array_equal(got.steps, expected.steps)
    assert interrupt._batches == {} and interrupt.FLAG[0] == 1  # the batch had its own flag


def test_a_flag_left_set_costs_one_restart():
    expected = propagate(NEAR_L4, 10.0, EARTH_MOON)
    interrupt.FLAG[0] = 1  # a Ctrl-C between two propagations, its exception handled
    got = propagate(NEAR_L4, 10.0, EARTH_MOON)
    assert np.array_equal(got.state, expected.state) and interrupt.FLAG[0] == 0


def _watch_bytes(data):
    """The watcher run on a pipe holding ``data`` (then closed): the flag it leaves."""
    read, write = os.pipe()
    os.write(write, bytes(data))
    os.close(write)
    saved = interrupt.FLAG[0]
    interrupt.FLAG[0] = 0
    try:
        interrupt._watcher(read)  # returns at the end of the pipe
        return int(interrupt.FLAG[0])
    finally:
        interrupt.FLAG[0] = saved
        os.close(read)


@pytest.mark.parametrize("signals, stops", [
    ([signal.SIGINT], 1), ([signal.SIGTERM], 1), ([signal.SIGHUP], 1),
    ([signal.SIGUSR1, signal.SIGCHLD, signal.SIGALRM], 0), ([signal.SIGUSR1, signal.SIGINT], 1),
])
def test_only_the_stopping_signals_set_the_flag(signals, stops):
    assert _watch_bytes(signals) == stops


def test_a_run_in_another_thread_has_a_flag_nothing_sets():
    found = []
    thread = threading.Thread(target=lambda: found.append(interrupt.flag()))
    thread.start()
    thread.join()
    assert found[0] is not interrupt.FLAG and found[0].shape == (1,) and found[0][0] == 0


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork")
def test_a_forked_child_drops_the_parents_pipe_and_installs_its_own():
    interrupt.flag()
    parent_pipe = interrupt._pipe
    pid = os.fork()
    if pid == 0:  # the child: report by exit status, never return into pytest
        code = 1
        try:
            dropped = interrupt._pipe is None and signal.set_wakeup_fd(-1) == -1
            fresh = interrupt.flag() is interrupt.FLAG and interrupt._pipe is not None
            code = 0 if dropped and fresh and signal.set_wakeup_fd(-1) == interrupt._pipe[1] \
                else 2
        finally:
            os._exit(code)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0
    assert interrupt._pipe == parent_pipe


def test_the_status_has_a_message():
    assert "interrupted" in STATUS_MESSAGES[INTERRUPTED]


def test_a_ctrl_c_that_a_finaliser_swallowed_still_stops_the_propagation(own_sigint_handler):
    # Python cannot raise out of a __del__ (nor a weakref or ctypes callback): the hook gives
    # the signal again a moment later, and the propagation running then stops at once
    from orbits.plumbing import streams

    signal.signal(signal.SIGINT, signal.default_int_handler)
    streams.deliver_swallowed_interrupts()  # (pytest has put a hook of its own in between)

    class Finalised:
        def __del__(self):
            raise KeyboardInterrupt

    Finalised()
    with pytest.raises(KeyboardInterrupt):
        propagate(NEAR_L4, 1e7, EARTH_MOON, max_steps=10 ** 9)  # minutes, uninterrupted
