"""The Taylor batch on SIMD lanes (orbits.core.lanes): each row as a single run would give it,
against the scipy reference flow (tests/reference/cr3bp.py), with the statuses of rows that
end early kept to their own lane."""

import numpy as np
import pytest

from orbits.core.status import COLLISION, MAX_STEPS, SUCCESS
from orbits.integrate import LANES, propagate, propagate_batch, propagate_stm
from reference import cr3bp as reference

MU = 0.012150585609624
L4 = np.array([0.5 - MU, np.sqrt(3.0) / 2.0, 0.0, 0.0])


def _states(count, spread, seed=7):
    rng = np.random.default_rng(seed)
    return L4 + spread * rng.standard_normal((count, 4))


@pytest.mark.parametrize("count", [1, LANES - 1, LANES + 3, 3 * LANES])
def test_a_batch_on_lanes_is_the_single_runs_and_the_reference_flow(count):
    # rows that do not fill the last group of lanes, and durations of both signs
    states = _states(count, 0.02)
    durations = np.linspace(-6.0, 9.0, count)
    batch = propagate_batch(states, durations, MU, rtol=1e-13, atol=1e-13, workers=1)
    assert batch.ok and batch.final_times.tolist() == durations.tolist()
    for k in range(count):
        alone = propagate(states[k], durations[k], MU, rtol=1e-13, atol=1e-13)
        np.testing.assert_array_equal(batch.states[k], alone.state)  # the same steps, bit for bit
        assert batch.steps[k] == alone.steps
        truth = reference.flow(states[k], durations[k], MU, rtol=1e-13, atol=1e-15)
        assert np.abs(batch.states[k] - truth).max() < 1e-11


def test_rows_that_end_early_keep_their_status_and_spare_the_others():
    states = _states(LANES + 2, 0.01)
    states[1] = [-MU + 1e-7, 0.0, 0.0, 0.0]  # inside the guard radius 1e-6: a collision at once
    durations = np.full(len(states), 5.0)
    durations[2] = 0.0  # nothing to do
    batch = propagate_batch(states, durations, MU, rtol=1e-12, atol=1e-12, workers=1,
                            raise_on_failure=False)
    assert batch.status[1] == COLLISION and batch.steps[1] == 0
    assert batch.status[2] == SUCCESS and batch.steps[2] == 0
    np.testing.assert_array_equal(batch.states[2], states[2])
    for k in [0, 3, len(states) - 1]:
        alone = propagate(states[k], 5.0, MU, rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(batch.states[k], alone.state)
    few = propagate_batch(states[:3], 50.0, MU, max_steps=4, workers=1, raise_on_failure=False)
    assert few.status.tolist() == [MAX_STEPS, COLLISION, MAX_STEPS]


def test_a_batch_with_the_stm_matches_the_single_runs():
    states = _states(LANES + 1, 0.01, seed=3)
    batch = propagate_batch(states, 4.0, MU, stm=True, workers=2)
    for k in (0, LANES):
        alone = propagate_stm(states[k], 4.0, MU)
        np.testing.assert_array_equal(batch.stms[k], alone.stm)
        np.testing.assert_array_equal(batch.states[k], alone.state)
