"""Tests of :class:`orbits.integrate.Propagator`: settings validated once, the propagation
functions' numbers, and the per-thread frame of the generated stepper kept consistent when
runs with different settings follow one another.

References outside the code under test: the Jacobi integral (conserved) and the runs of
:func:`propagate` / :func:`propagate_stm` made before, in the same process, compared bit for
bit (one implementation: a difference means a setting leaked from one run into another).
"""

import math
import threading

import numpy as np
import pytest

from orbits.integrate import (MAX_STEPS, TAYLOR_RTOL_FLOOR, Propagator, propagate,
                              propagate_stm)
from orbits.model import cr3bp, systems
from orbits.plumbing.errors import InputError, NumericalFailure

MU = systems.SYSTEMS["earth-moon"].mass_ratio
PLANAR = cr3bp.linear_orbit_state(MU, "long", 0.02)
SPATIAL = np.array([*PLANAR[:2], 0.01, *PLANAR[2:], 0.0])
LUNAR = np.array([1.0 - MU + 0.05, 0.0, 0.0, 0.5])


def _same(a, b):
    for name in ("state", "displacement", "stm", "trajectory", "stm_trajectory"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), name
        if x is not None:
            assert np.array_equal(x, y), name
    for name in ("time", "steps", "rejected", "evaluations", "error_estimate", "rtol", "atol",
                 "method", "order", "message", "status"):
        assert getattr(a, name) == getattr(b, name), name


@pytest.mark.parametrize("method", ["taylor", "DOP853"])
@pytest.mark.parametrize("stm", [False, True])
@pytest.mark.parametrize("state", [PLANAR, SPATIAL], ids=["planar", "spatial"])
def test_a_propagator_gives_the_functions_numbers(method, stm, state):
    function = propagate_stm if stm else propagate
    tol = dict(rtol=1e-12, atol=1e-12)
    times = [0.5, 2.0, 3.0]
    ref = function(state, 3.0, MU, times=times, method=method, **tol)
    prop = Propagator(MU, method=method, stm=stm, **tol)
    _same(prop.propagate(state, 3.0, times=times), ref)
    back = prop.propagate(state, -2.0)
    _same(back, function(state, -2.0, MU, method=method, **tol))
    jacobi = cr3bp.jacobi_constant(np.asarray(back.state)[None, :], MU)[0]
    assert math.isclose(jacobi, cr3bp.jacobi_constant(state[None, :], MU)[0], abs_tol=1e-10)


def test_runs_with_other_settings_in_between_keep_their_numbers():
    """The stepper's frame keeps the settings it packed last (per thread); a run with the same
    field but another step limit or collision radius must repack them."""
    tol = dict(rtol=1e-13, atol=1e-13)
    first = propagate(LUNAR, 2.0, MU, **tol)
    with pytest.raises(NumericalFailure) as failed:
        propagate(LUNAR, 2.0, MU, max_steps=3, **tol)
    assert failed.value.reached["status"] == MAX_STEPS and failed.value.reached["steps"] == 3
    _same(propagate(LUNAR, 2.0, MU, **tol), first)
    with pytest.raises(NumericalFailure, match="min_radius"):
        propagate(LUNAR, 2.0, MU, min_radius=0.06, **tol)  # starts 0.05 from the Moon
    _same(propagate(LUNAR, 2.0, MU, **tol), first)
    other = propagate(LUNAR, 2.0, MU, rtol=1e-10, atol=1e-10)
    assert other.order < first.order
    _same(propagate(LUNAR, 2.0, MU, **tol), first)


def test_the_settings_are_validated_once_and_shown():
    prop = Propagator(MU, rtol=1e-20, atol=1e-14, max_steps=10, min_radius=0.0)
    assert prop.rtol == TAYLOR_RTOL_FLOOR and prop.atol == 1e-14
    assert (prop.mass_ratio, prop.max_steps, prop.min_radius) == (MU, 10, 0.0)
    assert (prop.method, prop.stm) == ("taylor", False)
    assert "raised to the taylor floor" in prop.propagate(PLANAR, 0.1).message
    assert repr(prop).startswith(f"Propagator(mass_ratio={MU!r}, rtol=2.22")
    with pytest.raises(AttributeError):
        prop.rtol = 1e-3  # read-only: the compiled field was looked up for the old one
    for kwargs, name in ((dict(mass_ratio=0.6), "mass_ratio"), (dict(rtol=0.1), "rtol"),
                         (dict(max_steps=0), "max_steps"), (dict(method="rk4"), "method"),
                         (dict(stm="yes"), "stm"), (dict(min_radius=-1.0), "min_radius")):
        with pytest.raises(InputError, match=name):
            Propagator(**{"mass_ratio": MU, **kwargs})
    with pytest.raises(InputError, match="state"):
        prop.propagate([0.5, np.nan, 0.0, 0.0], 1.0)
    with pytest.raises(InputError, match="duration"):
        prop.propagate(PLANAR, math.inf)


def test_an_equal_value_of_another_type_is_still_checked():
    """The functions keep a Propagator per settings of the exact types float, int and str; a
    value that compares equal to a valid one (``True == 1``) must still be refused."""
    propagate(PLANAR, 0.1, MU, max_steps=1)
    with pytest.raises(InputError, match="max_steps"):
        propagate(PLANAR, 0.1, MU, max_steps=True)
    np_mu = np.float64(MU)  # a numpy float is a valid mass ratio, and gives the same numbers
    _same(propagate(PLANAR, 1.0, np_mu), propagate(PLANAR, 1.0, MU))


def test_one_propagator_shared_by_threads_gives_the_serial_results():
    prop = Propagator(MU, rtol=1e-13, atol=1e-13)
    starts = [cr3bp.linear_orbit_state(MU, "long", 0.01 + 0.002 * k) for k in range(8)]
    serial = [prop.propagate(s, 5.0 + k) for k, s in enumerate(starts)]
    got = [None] * len(starts)
    barrier = threading.Barrier(4)

    def work(j):
        barrier.wait()
        for _ in range(20):
            for k in range(j, len(starts), 4):
                got[k] = prop.propagate(starts[k], 5.0 + k)

    threads = [threading.Thread(target=work, args=(j,)) for j in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(got, serial):
        _same(a, b)
