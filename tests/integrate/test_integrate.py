"""Tests of orbits.integrate with method="DOP853" (the Taylor method: test_taylor.py), the shared
API contract (guards, input errors, batches) for both methods, and ``orbits propagate``.

References not produced by the code under test: scipy's solve_ivp(DOP853) with the package's
NumPy acceleration (same algorithm: identical step counts, results equal to rounding), Kepler's
equation for mu -> 0, the matrix exponential of the L4 linearisation, finite differences and
the Jacobi integral.
"""

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from orbits import cli
from orbits.model import cr3bp, systems
from orbits.plumbing.errors import InputError, NumericalFailure
from orbits.integrate import (
    COLLISION, MAX_STEPS, NON_FINITE, RTOL_FLOOR, STEP_UNDERFLOW, SUCCESS, BatchPropagation,
    Propagation, propagate, propagate_batch, propagate_stm,
)
from reference import cr3bp as reference

MU = systems.SYSTEMS["earth-moon"].mass_ratio
T_LONG = 2.0 * math.pi / cr3bp.l4_linearization(MU).frequency_long
NEAR_L4 = cr3bp.linear_orbit_state(MU, "long", 0.02)
SHORT = cr3bp.linear_orbit_state(MU, "short", 0.1)
LUNAR = np.array([1.0 - MU + 0.05, 0.0, 0.0, 0.5])  # eccentric orbit about the Moon


def scipy_rhs(t, y):
    return cr3bp.acceleration(y, MU)


def scipy_rhs_stm(t, y):
    """State + row-major STM, with the Hessian from finite-difference-free closed forms."""
    x, yy = y[0], y[1]
    out = np.empty(20)
    out[:4] = cr3bp.acceleration(y[:4], MU)
    hess = np.zeros((2, 2))
    for m, cx in ((1.0 - MU, -MU), (MU, 1.0 - MU)):
        d = np.array([x - cx, yy])
        r = np.linalg.norm(d)
        hess += m * (3.0 * np.outer(d, d) / r**5 - np.eye(2) / r**3)
    hess += np.eye(2)
    a = np.zeros((4, 4))
    a[:2, 2:] = np.eye(2)
    a[2:, :2] = hess
    a[2, 3], a[3, 2] = 2.0, -2.0
    out[4:] = (a @ y[4:].reshape(4, 4)).ravel()
    return out


DOP = dict(method="DOP853", rtol=1e-12, atol=1e-12)  # what scipy_dop853 runs


def scipy_dop853(rhs, y0, t, **kw):
    return solve_ivp(rhs, (0.0, t), y0, method="DOP853", rtol=1e-12, atol=1e-12, **kw)


# ---------------------------------------------------------------------------------------------
# agreement with scipy's DOP853
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("state, duration, tol", [
    (NEAR_L4, T_LONG, 1e-13),        # one period of the near-L4 long-period orbit
    (SHORT, 2.0 * math.pi, 1e-13),   # farther from L4: short-period family, amplitude 0.1
    (LUNAR, 2.0, 1e-12),             # perilune passages: many rejected steps
])
def test_same_steps_and_state_as_scipy(state, duration, tol):
    ours = propagate(state, duration, MU, **DOP)
    ref = scipy_dop853(scipy_rhs, state, duration)
    assert ref.status == 0
    assert ours.steps == ref.t.size - 1
    assert ours.evaluations == ref.nfev  # hence the same number of rejected attempts too
    assert ours.time == duration
    np.testing.assert_allclose(ours.state, ref.y[:, -1], rtol=0, atol=tol)


def test_lunar_case_has_rejections():
    assert propagate(LUNAR, 2.0, MU, **DOP).rejected > 0


def test_stm_same_steps_and_values_as_scipy():
    ours = propagate_stm(NEAR_L4, T_LONG, MU, **DOP)
    y0 = np.concatenate([NEAR_L4, np.eye(4).ravel()])
    ref = scipy_dop853(scipy_rhs_stm, y0, T_LONG)
    assert ours.steps == ref.t.size - 1
    assert ours.evaluations == ref.nfev
    np.testing.assert_allclose(ours.state, ref.y[:4, -1], rtol=0, atol=1e-13)
    np.testing.assert_allclose(ours.stm, ref.y[4:, -1].reshape(4, 4), rtol=0, atol=1e-11)


def test_dense_output_equals_scipy_t_eval():
    times = np.linspace(0.0, T_LONG, 13)
    ours = propagate(NEAR_L4, T_LONG, MU, times=times, **DOP)
    ref = scipy_dop853(scipy_rhs, NEAR_L4, T_LONG, t_eval=times)
    assert ours.evaluations == ref.nfev  # the extra dense-output stages are counted alike
    np.testing.assert_array_equal(ours.times, times)
    np.testing.assert_allclose(ours.trajectory, ref.y.T, rtol=0, atol=1e-13)
    np.testing.assert_array_equal(ours.trajectory[0], NEAR_L4)


def test_rtol_floor_as_scipy():
    a = propagate(NEAR_L4, 3.0, MU, rtol=1e-18, method="DOP853")
    b = propagate(NEAR_L4, 3.0, MU, rtol=RTOL_FLOOR, method="DOP853")
    np.testing.assert_array_equal(a.state, b.state)
    assert a.steps == b.steps


# ---------------------------------------------------------------------------------------------
# accuracy against independent references
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("state, duration, bound", [
    (cr3bp.linear_orbit_state(MU, "long", 0.1), 1000.0, 1e-11),  # ~13 long periods
    (SHORT, 1000.0, 1e-11),
    (LUNAR, 200.0, 1e-9),  # ~200 perilune passages at 0.05 from the Moon
])
def test_jacobi_constant_conserved_over_long_arcs(state, duration, bound):
    times = np.linspace(0.0, duration, 401)
    res = propagate(state, duration, MU, times=times)
    drift = cr3bp.jacobi_constant(res.trajectory, MU) - cr3bp.jacobi_constant(state, MU)
    assert np.max(np.abs(drift)) < bound


def _kepler_synodic(t, a, e):
    """Synodic state at time t of a Kepler orbit about the origin (GM = 1, periapsis on +x at
    t = 0), the mu -> 0 limit of the CR3BP."""
    n = a**-1.5
    big_m = n * t
    big_e = big_m
    for _ in range(50):  # Newton on Kepler's equation
        big_e -= (big_e - e * math.sin(big_e) - big_m) / (1.0 - e * math.cos(big_e))
    cos_e, sin_e = math.cos(big_e), math.sin(big_e)
    b = a * math.sqrt(1.0 - e * e)
    pos = np.array([a * (cos_e - e), b * sin_e])
    edot = n / (1.0 - e * cos_e)
    vel = np.array([-a * sin_e * edot, b * cos_e * edot])
    c, s = math.cos(t), math.sin(t)
    rot = np.array([[c, s], [-s, c]])  # inertial -> synodic, frame rotating at rate 1
    p, v = rot @ pos, rot @ vel
    return np.array([p[0], p[1], v[0] + p[1], v[1] - p[0]])


def test_kepler_limit():
    mu = 1e-15
    a, e = 0.4, 0.3
    times = np.linspace(0.0, 10.0, 21)
    ref = np.array([_kepler_synodic(t, a, e) for t in times])
    # the global error of ~6 eccentric revolutions follows the tolerance down
    for tol, bound in ((1e-12, 2e-9), (1e-14, 1e-11)):
        res = propagate(ref[0], 10.0, mu, rtol=tol, atol=tol, times=times)
        np.testing.assert_allclose(res.trajectory, ref, rtol=0, atol=bound)


def test_stm_at_l4_is_matrix_exponential():
    # at the equilibrium the variational equations have constant coefficients
    jac = np.zeros((4, 4))
    jac[:2, 2:] = np.eye(2)
    jac[2:, :2] = cr3bp.l4_hessian(MU)
    jac[2, 3], jac[3, 2] = 2.0, -2.0
    res = propagate_stm(cr3bp.l4_state(MU), T_LONG, MU)
    ref = expm(jac * T_LONG)
    np.testing.assert_allclose(res.stm, ref, rtol=0, atol=1e-10 * np.abs(ref).max())
    np.testing.assert_allclose(res.state, cr3bp.l4_state(MU), rtol=0, atol=1e-13)


def test_stm_against_finite_differences():
    state = cr3bp.linear_orbit_state(MU, "long", 0.1)
    duration, delta = T_LONG, 1e-6
    stm = propagate_stm(state, duration, MU).stm
    fd = np.empty((4, 4))
    for j in range(4):
        dx = np.zeros(4)
        dx[j] = delta
        plus = propagate(state + dx, duration, MU, rtol=1e-14, atol=1e-14).state
        minus = propagate(state - dx, duration, MU, rtol=1e-14, atol=1e-14).state
        fd[:, j] = (plus - minus) / (2.0 * delta)
    np.testing.assert_allclose(stm, fd, rtol=0, atol=1e-7 * np.abs(stm).max())


def test_stm_of_propagate_stm_agrees_with_its_state_run():
    a = propagate_stm(LUNAR, 1.0, MU)
    b = propagate(LUNAR, 1.0, MU)
    np.testing.assert_allclose(a.state, b.state, rtol=0, atol=1e-10)
    assert abs(np.linalg.det(a.stm) - 1.0) < 1e-8  # the flow is symplectic: det = 1


def test_samples_equal_separate_propagations():
    state = cr3bp.linear_orbit_state(MU, "long", 0.1)
    times = np.array([0.0, 0.3, 1.7, 5.0, 5.0, 11.2, 20.0])
    res = propagate(state, 20.0, MU, times=times)
    for t, sampled in zip(times, res.trajectory):
        alone = propagate(state, t, MU).state
        np.testing.assert_allclose(sampled, alone, rtol=0, atol=1e-10)
    np.testing.assert_array_equal(res.trajectory[-1], res.state)
    # sampling does not change the step sequence or the final state
    plain = propagate(state, 20.0, MU)
    assert plain.steps == res.steps
    np.testing.assert_array_equal(plain.state, res.state)


def test_stm_samples():
    times = np.linspace(0.0, 3.0, 4)
    res = propagate_stm(LUNAR, 3.0, MU, times=times)
    assert res.trajectory.shape == (4, 4) and res.stm_trajectory.shape == (4, 4, 4)
    np.testing.assert_array_equal(res.stm_trajectory[0], np.eye(4))
    np.testing.assert_array_equal(res.stm_trajectory[-1], res.stm)  # step end: exact
    mid = propagate_stm(LUNAR, 1.0, MU)
    np.testing.assert_allclose(res.stm_trajectory[1], mid.stm, rtol=1e-8, atol=1e-8)


def test_backward_integration_returns():
    fwd = propagate(LUNAR, 2.0, MU, **DOP)
    back = propagate(fwd.state, -2.0, MU, times=[0.0, -1.0, -2.0], **DOP)
    assert back.time == -2.0 and back.method == "DOP853" and back.error_estimate is None
    np.testing.assert_allclose(back.state, LUNAR, rtol=0, atol=1e-10)
    mid = propagate(LUNAR, 1.0, MU, **DOP)
    np.testing.assert_allclose(back.trajectory[1], mid.state, rtol=0, atol=1e-10)
    ref = scipy_dop853(scipy_rhs, fwd.state, -2.0)
    assert back.steps == ref.t.size - 1


def test_zero_duration():
    res = propagate(NEAR_L4, 0.0, MU, times=[0.0, 0.0])
    assert isinstance(res, Propagation)
    assert res.steps == 0 and res.time == 0.0
    np.testing.assert_array_equal(res.state, NEAR_L4)
    np.testing.assert_array_equal(res.trajectory, [NEAR_L4, NEAR_L4])
    assert propagate(NEAR_L4, 0.0, MU).trajectory is None
    np.testing.assert_array_equal(propagate_stm(NEAR_L4, 0.0, MU).stm, np.eye(4))


# ---------------------------------------------------------------------------------------------
# batch
# ---------------------------------------------------------------------------------------------
def test_batch_equals_single_propagations_exactly():
    rng = np.random.default_rng(1)
    states = NEAR_L4 + 0.05 * rng.standard_normal((7, 4))
    durations = np.linspace(-3.0, 8.0, 7)
    batch = propagate_batch(states, durations, MU)
    assert isinstance(batch, BatchPropagation) and batch.ok
    for k in range(7):
        one = propagate(states[k], durations[k], MU)
        np.testing.assert_array_equal(batch.states[k], one.state)
        assert batch.steps[k] == one.steps and batch.rejected[k] == one.rejected
        assert batch.evaluations[k] == one.evaluations and batch.final_times[k] == durations[k]
    with_stm = propagate_batch(states[:3], 4.0, MU, stm=True)
    for k in range(3):
        one = propagate_stm(states[k], 4.0, MU)
        np.testing.assert_array_equal(with_stm.states[k], one.state)
        np.testing.assert_array_equal(with_stm.stms[k], one.stm)


def test_batch_failures_reported_or_raised():
    states = np.array([NEAR_L4, [1.0 - MU + 1e-3, 0.0, 0.0, -1e-3], SHORT])
    res = propagate_batch(states, 1.0, MU, min_radius=1e-4, raise_on_failure=False)
    np.testing.assert_array_equal(res.status, [SUCCESS, COLLISION, SUCCESS])
    np.testing.assert_array_equal(res.failed, [1])
    assert not res.ok and "primary" in res.message(1)
    assert res.final_times[1] < 1.0
    with pytest.raises(NumericalFailure) as info:
        propagate_batch(states, 1.0, MU, min_radius=1e-4)
    np.testing.assert_array_equal(info.value.reached["failed"], [1])
    assert info.value.reached["result"].status[1] == COLLISION


@pytest.mark.parametrize("method", ["taylor", "DOP853"])
def test_batch_slices_on_threads_equal_single_runs(method):
    """Whatever the number of threads (slices of the rows), each row, a failed one included,
    is the single run bit for bit, with its status and counts in its own row."""
    rng = np.random.default_rng(3)
    states = NEAR_L4 + 0.05 * rng.standard_normal((5, 4))
    states[2] = [1.0 - MU + 1e-3, 0.0, 0.0, -1e-3]  # collides (min_radius below)
    for workers in (1, 2, 3, 9):
        res = propagate_batch(states, 2.0, MU, min_radius=1e-4, raise_on_failure=False,
                              method=method, workers=workers)
        np.testing.assert_array_equal(res.failed, [2])
        assert res.status[2] == COLLISION
        for k in (0, 1, 3, 4):
            one = propagate(states[k], 2.0, MU, min_radius=1e-4, method=method)
            np.testing.assert_array_equal(res.states[k], one.state)
            assert (res.steps[k], res.rejected[k], res.evaluations[k]) == \
                (one.steps, one.rejected, one.evaluations)
            assert method == "DOP853" or res.error_estimates[k] == one.error_estimate
        with pytest.raises(NumericalFailure) as info:
            propagate(states[2], 2.0, MU, min_radius=1e-4, method=method)
        reached = info.value.reached
        np.testing.assert_array_equal(res.states[2], reached["state"])
        assert res.final_times[2] == reached["time"] and res.steps[2] == reached["steps"]


def test_batch_input_validation():
    for workers in (0, 2.5, True, "2"):
        with pytest.raises(InputError, match="workers"):
            propagate_batch(np.tile(NEAR_L4, (3, 1)), 1.0, MU, workers=workers)
    with pytest.raises(InputError, match="states"):
        propagate_batch(np.zeros((3, 3)), 1.0, MU)
    with pytest.raises(InputError, match="duration"):
        propagate_batch(np.tile(NEAR_L4, (3, 1)), [1.0, 2.0], MU)
    with pytest.raises(InputError, match="duration"):
        propagate_batch(np.tile(NEAR_L4, (2, 1)), [1.0, np.nan], MU)
    with pytest.raises(InputError, match="duration must be a number"):
        propagate_batch(np.tile(NEAR_L4, (2, 1)), True, MU)
    assert propagate_batch(np.zeros((0, 4)), 1.0, MU).states.shape == (0, 4)


# ---------------------------------------------------------------------------------------------
# guards and input validation
# ---------------------------------------------------------------------------------------------
def test_max_steps_guard():
    n = propagate(NEAR_L4, T_LONG, MU).steps
    assert propagate(NEAR_L4, T_LONG, MU, max_steps=n).steps == n
    with pytest.raises(NumericalFailure, match="maximum number of steps") as info:
        propagate(NEAR_L4, T_LONG, MU, max_steps=n - 1)
    reached = info.value.reached
    assert reached["status"] == MAX_STEPS and reached["steps"] == n - 1
    assert 0.0 < reached["time"] < T_LONG and reached["state"].shape == (4,)


def test_collision_guard():
    # released at rest relative to the Moon: radial fall
    state = [1.0 - MU + 1e-3, 0.0, 0.0, -1e-3]
    with pytest.raises(NumericalFailure, match="min_radius") as info:
        propagate(state, 1.0, MU)
    reached = info.value.reached
    assert reached["status"] == COLLISION
    assert math.hypot(reached["state"][0] - 1.0 + MU, reached["state"][1]) < 1e-6
    with pytest.raises(NumericalFailure) as info:
        propagate_stm([-MU + 1e-3, 0.0, 0.0, 0.0], 1.0, MU, min_radius=1e-2)
    assert info.value.reached["status"] == COLLISION and info.value.reached["steps"] == 0
    assert info.value.reached["stm"].shape == (4, 4)


def test_step_underflow_guard():
    # the same fall without the radius guard: the perilune is ~1e-23, so the step underflows
    with pytest.raises(NumericalFailure, match="underflow") as info:
        propagate([1.0 - MU + 1e-3, 0.0, 0.0, -1e-3], 1.0, MU, min_radius=0.0, **DOP)
    assert info.value.reached["status"] == STEP_UNDERFLOW
    assert np.all(np.isfinite(info.value.reached["state"]))
    # the Taylor coefficients overflow (r^-3 to high order) before its step underflows
    with pytest.raises(NumericalFailure) as info:
        propagate([1.0 - MU + 1e-3, 0.0, 0.0, -1e-3], 1.0, MU, min_radius=0.0)
    assert info.value.reached["status"] in (STEP_UNDERFLOW, NON_FINITE)
    assert np.all(np.isfinite(info.value.reached["state"]))
    assert math.hypot(info.value.reached["state"][0] - 1.0 + MU,
                      info.value.reached["state"][1]) < 1e-6


def test_non_finite_guard():
    # exactly on the smaller primary of mu = 1/2: the acceleration is NaN
    with pytest.raises(NumericalFailure, match="non-finite") as info:
        propagate([0.5, 0.0, 0.0, 0.0], 1.0, 0.5, min_radius=0.0)
    assert info.value.reached["status"] == NON_FINITE
    # overflow of a finite state
    with pytest.raises(NumericalFailure, match="non-finite"):
        propagate([0.5, 0.5, 1e308, 1e308], 1.0, MU)


@pytest.mark.parametrize("kwargs, match", [
    (dict(state=[0.5, 0.8, 0.0]), "state"),
    (dict(state=[0.5, 0.8, np.nan, 0.0]), "state"),
    (dict(state=[0.5, 0.8, np.inf, 0.0]), "state"),
    (dict(duration=np.inf), "duration"),
    (dict(duration=np.nan), "duration"),
    (dict(duration="long"), "duration"),
    (dict(mass_ratio=0.0), "mass_ratio"),
    (dict(mass_ratio=0.6), "mass_ratio"),
    (dict(rtol=0.0), "rtol"),
    (dict(rtol=-1e-9), "rtol"),
    (dict(rtol=np.nan), "rtol"),
    (dict(atol=0.0), "atol"),
    (dict(atol=np.inf), "atol"),
    (dict(times=[0.0, 2.0, 1.0]), "sorted"),
    (dict(times=[0.0, 6.0]), "within"),
    (dict(times=[-1.0]), "within"),
    (dict(times=[[0.0, 1.0]]), "1-D"),
    (dict(times=[0.0, np.nan]), "times"),
    (dict(max_steps=0), "max_steps"),
    (dict(max_steps=2.5), "max_steps"),
    (dict(min_radius=-1.0), "min_radius"),
    # booleans are not numbers here, and non-numbers give the package's message, not numpy's
    (dict(duration=True), r"duration must be a number"),
    (dict(rtol=True), r"rtol must be a number"),
    (dict(atol=False), r"atol must be a number"),
    (dict(max_steps=True), r"max_steps must be an integer >= 1"),
    (dict(min_radius=True), r"min_radius must be a number"),
    (dict(state="abcd"), "state must be"),
    (dict(state=[0.5, 0.8, "x", 0.0]), "state must be"),
])
def test_input_errors(kwargs, match):
    args = dict(state=NEAR_L4, duration=5.0, mass_ratio=MU)
    args.update(kwargs)
    with pytest.raises(InputError, match=match):
        propagate(**args)


def test_backward_times_must_decrease():
    with pytest.raises(InputError, match="decreasing"):
        propagate(NEAR_L4, -2.0, MU, times=[-1.0, -0.5])
    with pytest.raises(InputError, match="within"):
        propagate(NEAR_L4, -2.0, MU, times=[0.5])


def test_mass_ratio_beyond_routh_allowed():
    res = propagate([0.2, 0.6, 0.0, 0.0], 1.0, 0.3)
    assert res.steps > 0


# ---------------------------------------------------------------------------------------------
# command line
# ---------------------------------------------------------------------------------------------
def _run_cli(capsys, *argv):
    try:
        code = cli.main(list(argv))
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_json_contract(capsys):
    code, out, err = _run_cli(capsys, "propagate", "--system", "earth-moon", "--state",
                              *(repr(float(v)) for v in NEAR_L4), "--time", repr(T_LONG), "--json")
    assert code == 0 and err == ""
    data = json.loads(out)
    ref = propagate(NEAR_L4, T_LONG, MU, rtol=1e-12, atol=1e-12)  # the command's default
    np.testing.assert_array_equal(data["state"], ref.state)
    assert data["steps"] == ref.steps and data["time"] == T_LONG
    # the hand-written C of the start (a few ulps of rounding between the two formulas)
    assert data["jacobi_constant"] == pytest.approx(reference.jacobi_constant(NEAR_L4, MU),
                                                    abs=1e-15)
    assert abs(data["jacobi_drift"]) < 1e-12
    assert "times" not in data and "trajectory" not in data


def test_cli_samples_stm_and_tiny_numbers(capsys):
    code, out, _ = _run_cli(capsys, "propagate", "--mass-ratio", "0.01", "--state", "0.49",
                            "0.866", "-5.4e-18", "0", "--time", "2", "--rtol", "1e-10",
                            "--atol", "1e-11", "--samples", "5", "--stm", "--json")
    assert code == 0
    data = json.loads(out)
    ref = propagate_stm([0.49, 0.866, -5.4e-18, 0.0], 2.0, 0.01, rtol=1e-10, atol=1e-11,
                        times=np.linspace(0.0, 2.0, 5))
    np.testing.assert_array_equal(data["times"], ref.times)
    np.testing.assert_array_equal(data["trajectory"], ref.trajectory)
    np.testing.assert_array_equal(data["stm"], ref.stm)
    assert data["mass_ratio"] == 0.01 and data["rtol"] == 1e-10


def test_cli_text_output(capsys):
    code, out, _ = _run_cli(capsys, "propagate", "--state", "0.49", "0.86", "0", "0",
                            "--time", "1")
    assert code == 0 and "Jacobi constant" in out


@pytest.mark.parametrize("argv", [
    ["--state", "0.49", "0.86", "0", "0", "--time", "-1"],
    ["--state", "0.49", "0.86", "nan", "0", "--time", "1"],
    ["--state", "0.49", "0.86", "0", "--time", "1"],
    ["--state", "0.49", "0.86", "0", "x", "--time", "1"],
    ["--state", "0.49", "0.86", "0", "0", "--time", "inf"],
    ["--state", "0.49", "0.86", "0", "0", "--time", "1", "--rtol", "0"],
    ["--state", "0.49", "0.86", "0", "0", "--time", "1", "--samples", "1"],
    ["--state", "0.49", "0.86", "0", "0", "--time", "1", "--mass-ratio", "0.7"],
    ["--state", "0.49", "0.86", "0", "0"],
])
def test_cli_input_errors_exit_2(capsys, argv):
    code, out, err = _run_cli(capsys, "propagate", *argv, "--json")
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "error" in err


def test_cli_numerical_failure_exit_1(capsys):
    code, out, err = _run_cli(capsys, "propagate", "--state", "0.49", "0.86", "0", "0",
                              "--time", "10", "--max-steps", "3", "--json")
    assert code == 1 and out == ""
    assert len(err.strip().splitlines()) == 1 and "maximum number of steps" in err
