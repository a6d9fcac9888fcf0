"""Tests of the Taylor method of orbits.integrate (the default) against independent references.

References not produced by the code under test: mpmath's own Taylor integrator
(``mpmath.odefun``) at 30 digits on hand-written planar and spatial CR3BP fields, the matrix
exponential of the L4 linearisation, the closed-form L4 frequencies, Kepler's equation for the
mu -> 0 limit, the hand-written Jacobi integral, the crossing of the 30-digit mpmath solution
for events, scipy's DOP853 on the hand-written field, and (optional) heyoka in x87 long double.
Consistency checks of the integrator with itself, labelled so where they appear: the STM
against central finite differences of its own flow, dense samples and batches against separate
runs.
"""

import functools
import math

import mpmath as mp
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from reference import cr3bp as reference
from orbits.model import cr3bp, systems
from orbits.integrate import (
    DEFAULT_RTOL, NON_FINITE, RTOL_FLOOR, TAYLOR_RTOL_FLOOR, propagate, propagate_batch,
    propagate_stm, propagate_to_event,
)
from orbits.plumbing.errors import InputError, NumericalFailure

MU = systems.SYSTEMS["earth-moon"].mass_ratio
MODES = cr3bp.l4_linearization(MU)
T_LONG = 2.0 * math.pi / MODES.frequency_long
SHORT = cr3bp.linear_orbit_state(MU, "short", 0.1)
SPATIAL = np.array([SHORT[0], SHORT[1], 0.05, SHORT[2], SHORT[3], 0.02])
LUNAR = np.array([1.0 - MU + 0.05, 0.0, 0.0, 0.5])


# ---------------------------------------------------------------------------------------------
# mpmath references (hand-written fields, mpmath's Taylor integrator, 30 digits)
# ---------------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=None)
def _mp_reference(state, duration, mu=MU):
    with mp.workdps(30):
        sol = mp.odefun(reference.mp_field(mu, len(state) == 6), 0, [mp.mpf(v) for v in state])
        return np.array([float(v) for v in sol(duration)])


@pytest.mark.parametrize("state, duration", [(tuple(SHORT), 1.0), (tuple(SPATIAL), 1.0)])
def test_against_mpmath(state, duration):
    ref = _mp_reference(state, duration)
    for tol, bound in ((1e-13, 1e-14), (DEFAULT_RTOL, 1e-15)):
        res = propagate(state, duration, MU, rtol=tol, atol=tol)
        err = np.abs(res.state - ref).max()
        assert err < bound
        # a short arc near L4: no growth of the local errors to speak of, so the estimate
        # (sum of local errors) bounds the true error within a factor 2
        assert err <= 2.0 * res.error_estimate
        assert res.error_estimate < 10.0 * bound


def test_spatial_with_zero_z_is_the_planar_problem():
    planar = propagate(SHORT, 5.0, MU, times=[1.0, 5.0])
    spatial = propagate([SHORT[0], SHORT[1], 0.0, SHORT[2], SHORT[3], 0.0], 5.0, MU,
                        times=[1.0, 5.0])
    np.testing.assert_allclose(spatial.trajectory[:, [0, 1, 3, 4]], planar.trajectory,
                               rtol=0, atol=1e-15)
    assert np.all(spatial.trajectory[:, [2, 5]] == 0.0)


def test_kepler_limit_against_mpmath():
    # mu -> 0: Kepler orbit (a = 0.4, e = 0.3) about the origin seen in the rotating frame;
    # the float closed form itself is only good to ~5e-14 here, so mpmath is the reference
    a, e = 0.4, 0.3
    r_p = a * (1.0 - e)
    v_p = math.sqrt((1.0 + e) / r_p)  # vis-viva at periapsis, GM = 1
    start = (r_p, 0.0, 0.0, v_p - r_p)  # synodic velocity = inertial - omega x r
    ref = _mp_reference(start, 1.0, mu=1e-15)
    res = propagate(start, 1.0, 1e-15)
    assert np.abs(res.state - ref).max() < 2e-15


# ---------------------------------------------------------------------------------------------
# closed forms at L4
# ---------------------------------------------------------------------------------------------
def _l4_jacobian(mu):
    jac = np.zeros((4, 4))
    jac[:2, 2:] = np.eye(2)
    jac[2:, :2] = cr3bp.l4_hessian(mu)
    jac[2, 3], jac[3, 2] = 2.0, -2.0
    return jac


@pytest.mark.parametrize("mu", [MU, systems.SYSTEMS["sun-earth"].mass_ratio])
def test_l4_stays_put_and_stm_is_matrix_exponential(mu):
    w_long = cr3bp.l4_linearization(mu).frequency_long
    period = 2.0 * math.pi / w_long
    res = propagate_stm(cr3bp.l4_state(mu), period, mu)
    # the rounded L4 leaves a residual acceleration of a few eps, which the stable long mode
    # turns into an oscillation of amplitude ~ |a| / w_long^2 (5e-12 at Sun-Earth)
    bound = 4.0 * np.finfo(float).eps / w_long**2
    np.testing.assert_allclose(res.state, cr3bp.l4_state(mu), rtol=0, atol=bound)
    if mu == MU:
        # (at Sun-Earth that drift, over T ~ 1400 and near the mu -> 0 Jordan block, moves the
        # STM away from the exponential by far more than the integration error)
        ref = expm(_l4_jacobian(mu) * period)
        np.testing.assert_allclose(res.stm, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


@pytest.mark.parametrize("mu", [MU, systems.SYSTEMS["sun-jupiter"].mass_ratio])
def test_frequencies_from_stm_eigenvalues(mu):
    # Phi(t) at L4 has eigenvalues exp(+-i w t); w^4 - w^2 + 27 mu (1 - mu) / 4 = 0 in mpmath.
    # (Not at mu << 1e-3: the two modes' eigenvectors merge as mu -> 0, the eigenvalues of Phi
    # become ill-conditioned, and numpy's eig, not the integration, limits the comparison.)
    with mp.workdps(40):
        m = mp.mpf(mu)
        disc = mp.sqrt(1 - 27 * m * (1 - m))
        exact = [float(mp.sqrt((1 - disc) / 2)), float(mp.sqrt((1 + disc) / 2))]
    for w in exact:
        t = 0.5 * math.pi / w  # a quarter period: eigenvalue +-i, well conditioned
        lam = np.linalg.eigvals(propagate_stm(cr3bp.l4_state(mu), t, mu).stm)
        angle = np.angle(lam[np.argmin(np.abs(lam - 1j))])
        # eigenvalue condition ~ 1 / sqrt(mu) (eigenvectors merging as mu -> 0)
        assert abs(angle / t - w) < 1e-14 / math.sqrt(mu) * w


def test_jacobi_constant_conserved():
    times = np.linspace(0.0, 1000.0, 401)
    for state in (cr3bp.linear_orbit_state(MU, "long", 0.1), SHORT):
        res = propagate(state, 1000.0, MU, times=times)
        c0 = reference.jacobi_constant(state, MU)
        drift = [reference.jacobi_constant(x, MU) - c0 for x in res.trajectory]
        assert np.max(np.abs(drift)) < 1e-13


# ---------------------------------------------------------------------------------------------
# STM
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("state", [cr3bp.linear_orbit_state(MU, "long", 0.1), SPATIAL])
def test_stm_against_finite_differences(state):
    # consistency: the variational equations against differences of the same integrator's flow
    n = len(state)
    stm = propagate_stm(state, T_LONG, MU).stm
    assert stm.shape == (n, n)
    delta = 1e-6
    fd = np.empty((n, n))
    for j in range(n):
        dx = np.zeros(n)
        dx[j] = delta
        fd[:, j] = (propagate(state + dx, T_LONG, MU).state
                    - propagate(state - dx, T_LONG, MU).state) / (2.0 * delta)
    # central differences: error ~ delta^2 |third derivative| + eps / delta
    np.testing.assert_allclose(stm, fd, rtol=0, atol=1e-7 * np.abs(stm).max())


def test_stm_run_state_and_symplectic_determinant():
    a = propagate_stm(LUNAR, 1.0, MU)
    b = propagate(LUNAR, 1.0, MU)
    np.testing.assert_allclose(a.state, b.state, rtol=0, atol=1e-13)
    assert abs(np.linalg.det(a.stm) - 1.0) < 1e-10


# ---------------------------------------------------------------------------------------------
# other integrators
# ---------------------------------------------------------------------------------------------
def test_taylor_against_scipy_dop853_at_its_floor():
    ref = solve_ivp(reference.field, (0.0, 2.0), LUNAR, method="DOP853", rtol=RTOL_FLOOR,
                    atol=1e-16, args=(MU,)).y[:, -1]
    ours = propagate(LUNAR, 2.0, MU)
    dop = propagate(LUNAR, 2.0, MU, method="DOP853", rtol=RTOL_FLOOR, atol=1e-16)
    # DOP853 at its floor is good to ~1e-12 on this perilune passage
    assert np.abs(ours.state - ref).max() < 1e-11
    assert np.abs(ours.state - dop.state).max() < 1e-11


def test_sun_earth_long_arc_at_the_double_floor():
    hy = pytest.importorskip("heyoka")
    mu = systems.SYSTEMS["sun-earth"].mass_ratio
    period = 2.0 * math.pi / cr3bp.l4_linearization(mu).frequency_long  # ~1387
    x0 = cr3bp.linear_orbit_state(mu, "long", 0.02)

    ld = np.longdouble
    ref_ta = hy.taylor_adaptive(reference.heyoka_equations(hy, ld(mu)), np.array(x0, dtype=ld),
                                tol=ld(1e-19), fp_type=ld, compact_mode=True)
    ref_ta.propagate_until(ld(period))
    ref = np.array(ref_ta.state, dtype=ld)
    dbl = hy.taylor_adaptive(reference.heyoka_equations(hy, mu), list(x0), tol=1e-16)
    dbl.propagate_until(period)
    floor = float(np.abs(np.array(dbl.state, dtype=ld) - ref).max())
    ours = float(np.abs(propagate(x0, period, mu).state - ref).max())
    # ~1200 steps: heyoka's barycentric field in double leaves ~1e-12 of rounding sheared along
    # the track; ours works centred on L4 (cancellation-free field), which it must beat by far
    # (ours is ~1e-3 of it, limited by the long-double reference's own floor of ~1e-15)
    assert ours <= 0.01 * floor


# ---------------------------------------------------------------------------------------------
# dense output and events
# ---------------------------------------------------------------------------------------------
def test_samples_equal_separate_propagations():
    # consistency: dense output against separate runs of the same integrator
    times = np.array([0.0, 0.3, 1.7, 5.0, 5.0, 11.2, 20.0])
    res = propagate(SHORT, 20.0, MU, times=times)
    np.testing.assert_array_equal(res.trajectory[0], SHORT)
    np.testing.assert_array_equal(res.trajectory[-1], res.state)
    for t, sampled in zip(times, res.trajectory):
        np.testing.assert_allclose(sampled, propagate(SHORT, t, MU).state, rtol=0, atol=1e-14)
    assert propagate(SHORT, 20.0, MU).steps == res.steps


def _mp_crossing(state, component, value, guess, mu=MU):
    """Time and state where the 30-digit mpmath solution of the hand-written field crosses
    ``state[component] = value``, bracketed within 1e-6 of ``guess``."""
    with mp.workdps(30):
        sol = mp.odefun(reference.mp_field(mu), 0, [mp.mpf(v) for v in state])
        t = mp.findroot(lambda s: sol(s)[component] - mp.mpf(value),
                        (mp.mpf(guess) - mp.mpf("1e-6"), mp.mpf(guess) + mp.mpf("1e-6")),
                        solver="illinois")
        return float(t), np.array([float(v) for v in sol(t)])


def test_event_against_mpmath_crossing():
    state = cr3bp.linear_orbit_state(MU, "long", 0.05)
    y0 = state[1]
    ev = propagate_to_event(state, MU, "y", y0, direction=0, max_time=T_LONG)
    # the first return to y = y0 (after t = 0, which starts on it): located by scipy's event
    # search on the hand-written field, then refined on the mpmath solution
    sol = solve_ivp(reference.field, (0.0, T_LONG), state, method="DOP853", rtol=1e-13,
                    atol=1e-15, args=(MU,), events=lambda t, y, mu: y[1] - y0)
    guess = sol.t_events[0][sol.t_events[0] > 1e-3][0]
    t_ref, x_ref = _mp_crossing(state, 1, y0, guess)
    speed = abs(ev.state[3])
    assert abs(ev.time - t_ref) < 1e-14 / speed + 1e-15 * ev.time
    assert abs(ev.state[1] - y0) < 1e-15
    np.testing.assert_allclose(ev.state, x_ref, rtol=0, atol=1e-14)
    # consistency (the same integrator, not an independent reference): the event state is the
    # propagation to the event time
    np.testing.assert_allclose(ev.state, propagate(state, ev.time, MU).state, rtol=0, atol=1e-14)


def test_event_count_direction_backward_and_stm():
    state = cr3bp.linear_orbit_state(MU, "short", 0.05)
    both = propagate_to_event(state, MU, "x", state[0] - 0.01, max_time=50.0, count=4)
    slopes = np.sign(both.states[:, 2])  # d x / dt = vx
    assert np.all(slopes[1:] == -slopes[:-1]) and np.all(np.diff(both.times) > 0.0)
    rising = propagate_to_event(state, MU, 0, state[0] - 0.01, direction=1, max_time=50.0,
                                count=2)
    assert np.all(rising.states[:, 2] > 0.0)
    np.testing.assert_allclose(rising.times, both.times[slopes > 0][:2], rtol=0, atol=1e-13)
    back = propagate_to_event(state, MU, "x", state[0] - 0.01, max_time=-50.0)
    assert back.time < 0.0
    np.testing.assert_allclose(propagate(back.state, -back.time, MU).state, state, rtol=0,
                               atol=1e-13)
    with_stm = propagate_to_event(state, MU, "x", state[0] - 0.01, stm=True)
    np.testing.assert_allclose(with_stm.stm, propagate_stm(state, with_stm.time, MU).stm,
                               rtol=0, atol=1e-11)


def test_event_not_found_and_bad_event_input():
    with pytest.raises(NumericalFailure, match="only 0 of 1 crossings") as info:
        propagate_to_event(SHORT, MU, "y", 5.0, max_time=10.0)
    assert info.value.reached["times"].shape == (0,)
    for kwargs, match in ((dict(component="w"), "component"), (dict(component=4), "component"),
                          (dict(direction=2), "direction"), (dict(max_time=0.0), "max_time"),
                          (dict(count=0), "count"), (dict(value="a"), "value")):
        args = dict(state=SHORT, mass_ratio=MU, component="y", value=0.9)
        args.update(kwargs)
        with pytest.raises(InputError, match=match):
            propagate_to_event(**args)


# ---------------------------------------------------------------------------------------------
# tolerances, batches, results
# ---------------------------------------------------------------------------------------------
def test_tolerance_contract():
    for bad in (1e-3, 0.5, 0.0):
        with pytest.raises(InputError, match=r"rtol must be .*< 0\.001"):
            propagate(SHORT, 1.0, MU, rtol=bad)
    with pytest.raises(InputError, match="atol"):
        propagate(SHORT, 1.0, MU, atol=1e-2)
    res = propagate(SHORT, 1.0, MU, rtol=1e-20)
    assert res.rtol == TAYLOR_RTOL_FLOOR and "raised" in res.message and res.success
    assert propagate(SHORT, 1.0, MU, rtol=1e-20, method="DOP853").rtol == RTOL_FLOOR
    assert propagate(SHORT, 1.0, MU).rtol == DEFAULT_RTOL
    with pytest.raises(InputError, match="mass_ratio"):
        propagate(SHORT, 1.0, "0.01")
    with pytest.raises(InputError, match="method"):
        propagate(SHORT, 1.0, MU, method="RK45")
    with pytest.raises(InputError, match="6"):
        propagate(SHORT[:3].tolist() + [0.0, 0.0], 1.0, MU)


def test_batch_equals_single_runs():
    rng = np.random.default_rng(2)
    states = SPATIAL + 0.02 * rng.standard_normal((5, 6))
    durations = np.linspace(-2.0, 6.0, 5)
    batch = propagate_batch(states, durations, MU, stm=True)
    assert batch.ok and batch.stms.shape == (5, 6, 6)
    np.testing.assert_array_equal(batch.final_times, durations)
    for k in range(5):
        one = propagate_stm(states[k], durations[k], MU)
        np.testing.assert_array_equal(batch.states[k], one.state)
        np.testing.assert_array_equal(batch.stms[k], one.stm)
        assert batch.error_estimates[k] == one.error_estimate and batch.steps[k] == one.steps


def test_non_finite_guard_on_a_primary():
    with pytest.raises(NumericalFailure, match="non-finite") as info:
        propagate([0.5, 0.0, 0.0, 0.0, 0.0, 0.0], 1.0, 0.5, min_radius=0.0)
    assert info.value.reached["status"] == NON_FINITE


# ---------------------------------------------------------------------------------------------
# the one-line compile notice
# ---------------------------------------------------------------------------------------------
_NOTICE_SCRIPT = """
import numpy as np
from orbits import integrate
integrate.propagate(np.array([0.45, 0.85, 0.0, 0.0]), 1.0, 0.01)
"""


@pytest.mark.slow
def test_compile_notice_only_when_compiling(tmp_path):
    import os
    import subprocess
    import sys
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    runs = [subprocess.run([sys.executable, "-c", _NOTICE_SCRIPT], env=env, capture_output=True,
                           text=True, check=True) for _ in range(2)]
    cold = [line for line in runs[0].stderr.splitlines() if line.startswith("orbits:")]
    warm = [line for line in runs[1].stderr.splitlines() if line.startswith("orbits:")]
    assert len(cold) == 1 and "compiling" in cold[0]
    assert warm == []  # the second process loads the cache silently
