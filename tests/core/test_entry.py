"""Tests of the compiled entry of a single Taylor run (``orbits.core.generated.entry``, called by
``orbits.core.single.state_run``): it takes exactly a 1-D float64 array of the field's state
size with finite values and a finite float duration, reads any stride, and gives the numbers
of the run packed in Python (``single.taylor_run``), bit for bit; anything else it refuses
(None), for the caller to validate.
"""

import numpy as np
import pytest

from orbits.core import single
from orbits.integrate import arguments, interrupt
from orbits.model import cr3bp

MU = 0.012150585609624
TOL = 1e-13
STATE = cr3bp.linear_orbit_state(MU, "long", 0.03)
SPATIAL = np.array([*STATE[:2], 0.02, *STATE[2:], 0.001])


def _runs(state, duration, width):
    field = arguments.field_arguments(MU, width, "taylor", TOL, TOL)
    abort = interrupt.flag()
    fast = single.state_run(state, duration, MU, TOL, TOL, 10**6, 1e-6, field, abort)
    n = len(state)
    start = list(np.asarray(state, float)) + (np.eye(n).ravel().tolist() if width > n else [])
    slow = single.taylor_run(start, float(duration), MU, TOL, TOL, 10**6, 1e-6, field, abort)
    return fast, slow


def test_the_layout_the_entry_reads_is_this_interpreters():
    assert single.layout_ok() and single._frame().entry is not None


@pytest.mark.parametrize("state, width", [(STATE, 4), (STATE, 20), (SPATIAL, 6),
                                          (SPATIAL, 42)], ids=["4", "4+stm", "6", "6+stm"])
def test_the_entry_gives_the_packed_runs_numbers(state, width):
    for duration in (12.5, -3.0, 0.0):
        fast, slow = _runs(state, duration, width)
        assert fast[:7] == slow[:7] and fast[0] == 0 and (fast[2] > 0) == (duration != 0.0)
        assert np.array_equal(fast[7], slow[7]) and np.array_equal(fast[8], slow[8])


def test_the_entry_reads_views_of_any_stride():
    wide = np.zeros((4, 3))
    wide[:, 1] = STATE
    backwards = STATE[::-1].copy()[::-1]
    for view in (wide[:, 1], backwards):
        assert not view.flags["C_CONTIGUOUS"]
        fast, slow = _runs(view, 7.0, 4)
        assert fast is not None and np.array_equal(fast[7], slow[7])


@pytest.mark.parametrize("state, duration", [
    (list(STATE), 1.0), (STATE.astype(np.float32), 1.0), (STATE.astype(">f8"), 1.0),
    (STATE[:3], 1.0), (np.tile(STATE, (2, 1)), 1.0), (np.array(STATE[0]), 1.0),
    (np.array([STATE[0], np.nan, *STATE[2:]]), 1.0), (np.array([np.inf, *STATE[1:]]), 1.0),
    (STATE, 1), (STATE, np.float64(1.0)), (STATE, np.inf), (STATE, np.nan), (STATE, "1"),
], ids=["list", "float32", "big-endian", "3", "2-D", "0-D", "nan", "inf", "int-duration",
        "numpy-duration", "inf-duration", "nan-duration", "str-duration"])
def test_anything_else_is_left_to_the_caller(state, duration):
    field = arguments.field_arguments(MU, 4, "taylor", TOL, TOL)
    assert single.state_run(state, duration, MU, TOL, TOL, 10**6, 1e-6, field,
                            interrupt.flag()) is None


def test_a_state_of_the_other_size_is_refused_not_misread():
    field = arguments.field_arguments(MU, 4, "taylor", TOL, TOL)
    assert single.state_run(SPATIAL, 1.0, MU, TOL, TOL, 10**6, 1e-6, field,
                            interrupt.flag()) is None
