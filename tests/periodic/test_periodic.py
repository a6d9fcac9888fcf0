"""Differential correction of L4 periodic orbits (orbits.periodic), checked by independent routes:
scipy's solve_ivp for the closure and the transition matrix, the structure of a Hamiltonian
monodromy matrix, and the linear theory in the small-amplitude limit."""

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from orbits import InputError, NumericalFailure, cli, periodic
from orbits.model import cr3bp
from reference import EARTH_MOON
from reference import cr3bp as reference
from cli_helpers import exit_code


def scipy_flow(state, period, mu, stm=False):
    y0 = np.concatenate([state, np.eye(4).ravel()]) if stm else np.asarray(state, float)
    sol = solve_ivp(reference.field, (0.0, period), y0, method="DOP853", rtol=1e-12, atol=1e-13,
                    args=(mu,))
    assert sol.success
    return sol.y[:, -1]


def seed(mu, family, amplitude):
    omega = cr3bp.l4_linearization(mu).frequency(family)
    return cr3bp.linear_orbit_state(mu, family, amplitude), 2.0 * math.pi / omega


def check_orbit(orbit, mu):
    """Independent verification of a returned orbit."""
    xl4 = cr3bp.l4_state(mu)
    amp = np.linalg.norm(orbit.state - xl4)
    # closure by scipy, relative to the distance from L4
    final = scipy_flow(orbit.state, orbit.period, mu)
    assert np.linalg.norm(final - orbit.state) / amp < 1e-9
    # the monodromy: the same matrix by scipy's variational equations
    m_scipy = scipy_flow(orbit.state, orbit.period, mu, stm=True)[4:].reshape(4, 4)
    assert np.allclose(orbit.monodromy, m_scipy, rtol=0, atol=1e-7 * np.abs(m_scipy).max())
    # Hamiltonian structure: det 1, a double eigenvalue 1, the other pair reciprocal
    eig = np.linalg.eigvals(orbit.monodromy)
    assert abs(np.prod(eig) - 1.0) < 1e-8
    near_one = np.sort(np.abs(eig - 1.0))
    assert near_one[1] < 1e-4 < near_one[2]
    pair = eig[np.argsort(np.abs(eig - 1.0))][2:]
    assert abs(pair[0] * pair[1] - 1.0) < 1e-8
    # orbits about stable L4 (here) are stable: the pair on the unit circle
    assert np.allclose(np.abs(pair), 1.0, atol=1e-8)
    assert orbit.stability.on_unit_circle
    assert orbit.stability.index == pytest.approx(pair[0].real, abs=1e-8)
    assert orbit.jacobi_constant == pytest.approx(float(cr3bp.jacobi_constant(orbit.state, mu)), abs=1e-15)


@pytest.mark.parametrize("mu", [EARTH_MOON, 0.001])
@pytest.mark.parametrize("family", ["short", "long"])
def test_correction_from_linear_seed(mu, family):
    omega = cr3bp.l4_linearization(mu).frequency(family)
    omega_other = cr3bp.l4_linearization(mu).other_frequency(family)
    t_linear = 2.0 * math.pi / omega
    deviations = []
    for amplitude in (0.005, 0.01, 0.02, 0.04):
        state, period = seed(mu, family, amplitude)
        c_seed = float(cr3bp.jacobi_constant(state, mu))
        orbit = periodic.correct_orbit(state, period, mu, fix="jacobi")
        check_orbit(orbit, mu)
        assert 1 <= orbit.iterations <= 8
        assert orbit.closure_error < max(1e-11, 2e-12 / amplitude)
        assert orbit.jacobi_constant == pytest.approx(c_seed, abs=1e-12)  # held fixed
        # the phase condition: the state stays on the section through the guess
        flow = cr3bp.acceleration(state, mu)
        assert abs((orbit.state - state) @ flow) / np.linalg.norm(flow) < 1e-10
        # still the same family: close to the seed, nontrivial multipliers near exp(i w' T)
        assert np.linalg.norm(orbit.state - state) < 0.5 * np.linalg.norm(state - cr3bp.l4_state(mu))
        deviations.append(abs(orbit.period - t_linear))
        if amplitude <= 0.01:
            assert orbit.stability.index == pytest.approx(math.cos(omega_other * t_linear), abs=2e-3)
    # period -> 2 pi / omega as the amplitude -> 0, quadratically (ratio 4 when amplitude halves)
    assert deviations[0] < deviations[1] < deviations[2] < deviations[3]
    assert deviations[0] < 1e-4 * t_linear
    assert 2.5 < deviations[1] / deviations[0] < 6.0


def test_quadratic_convergence():
    state, period = seed(EARTH_MOON, "short", 0.05)
    orbit = periodic.correct_orbit(state, period, EARTH_MOON)
    res = orbit.residuals
    assert len(res) == orbit.iterations + 1 and res[-1] <= 1e-11
    pairs = [(a, b) for a, b in zip(res, res[1:]) if a < 1e-3 and b > 1e-11]
    assert pairs
    for a, b in pairs:
        assert b < 10.0 * a * a


def test_fixed_period_correction():
    # a guess with a period a little off the linear one: the amplitude adjusts to the period
    mu = EARTH_MOON
    ref = periodic.correct_orbit(*seed(mu, "long", 0.08), mu)
    guess = ref.state + np.array([2e-3, -1e-3, 5e-4, 0.0])
    orbit = periodic.correct_orbit(guess, ref.period, mu, fix="period")
    assert orbit.period == ref.period
    check_orbit(orbit, mu)
    # the family is locally one orbit per period: the same orbit as ref, shifted in phase
    c = float(cr3bp.jacobi_constant(orbit.state, mu))
    assert c == pytest.approx(ref.jacobi_constant, abs=1e-9)


def test_closure_error_matches_scipy():
    mu = EARTH_MOON
    state, period = seed(mu, "short", 0.05)
    value = periodic.closure_error(state, period, mu)
    final = scipy_flow(state, period, mu)
    expected = np.linalg.norm(final - state) / np.linalg.norm(state - cr3bp.l4_state(mu))
    assert value == pytest.approx(expected, rel=1e-6)
    assert value > 1e-3  # the linear seed is not periodic at this amplitude
    orbit = periodic.correct_orbit(state, period, mu)
    assert periodic.closure_error(orbit.state, orbit.period, mu) < 1e-10


def test_stability_from_trace():
    # a symplectic-like block matrix with known multipliers
    theta = 0.7
    rot = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    m = np.block([[np.array([[1.0, 3.0], [0.0, 1.0]]), np.zeros((2, 2))], [np.zeros((2, 2)), rot]])
    st = periodic.stability(m)
    assert st.index == pytest.approx(math.cos(theta))
    assert st.rotation_number == pytest.approx(theta / (2 * math.pi))
    assert np.allclose(sorted(st.multipliers, key=lambda z: z.imag), [np.exp(-1j * theta), np.exp(1j * theta)])
    hyp = np.diag([1.0, 1.0, 3.0, 1.0 / 3.0])
    st = periodic.stability(hyp)
    assert not st.on_unit_circle and math.isnan(st.rotation_number)
    assert st.index == pytest.approx(5.0 / 3.0)


def test_non_convergence_raises_with_reached():
    mu = EARTH_MOON
    state, period = seed(mu, "long", 0.1)
    with pytest.raises(NumericalFailure) as info:
        periodic.correct_orbit(state, period, mu, max_iterations=2)
    reached = info.value.reached
    assert reached["iterations"] == 2
    assert reached["residual"] > 1e-11
    assert reached["state"].shape == (4,) and np.isfinite(reached["period"])
    assert "did not converge" in str(info.value)


def test_far_guess_fails_not_returned():
    # far from any L4 orbit: must raise, never return a non-periodic "orbit"
    with pytest.raises(NumericalFailure) as info:
        periodic.correct_orbit([0.4, 0.9, 0.01, -0.01], 6.5, EARTH_MOON)
    assert {"state", "period", "iterations", "residual"} <= set(info.value.reached)


def test_period_multiple_is_reported():
    mu = EARTH_MOON
    orbit = periodic.correct_orbit(*seed(mu, "short", 0.05), mu)
    with pytest.raises(NumericalFailure) as info:
        periodic.correct_orbit(orbit.state, 2.0 * orbit.period, mu)
    assert info.value.reached["multiple"] == 2
    assert info.value.reached["minimal_period"] == pytest.approx(orbit.period, rel=1e-9)


def test_collapse_onto_l4_is_reported():
    # the Jacobi constant of L4 itself: the only "orbit" of that energy nearby is L4
    mu = EARTH_MOON
    state, period = seed(mu, "short", 0.001)
    c_l4 = float(cr3bp.jacobi_constant(cr3bp.l4_state(mu), mu))
    with pytest.raises(NumericalFailure) as info:
        periodic.correct_orbit(state, period, mu, jacobi_constant=c_l4)
    assert "equilibrium" in str(info.value)
    assert np.linalg.norm(info.value.reached["state"] - cr3bp.l4_state(mu)) < 1e-5


@pytest.mark.parametrize("kwargs, name", [
    (dict(mass_ratio=0.7), "mass_ratio"),
    (dict(period=-1.0), "period"),
    (dict(period=float("nan")), "period"),
    (dict(state=[0.4, 0.8, 0.0]), "state"),
    (dict(state=[0.4, 0.8, float("inf"), 0.0]), "state"),
    (dict(fix="energy"), "fix"),
    (dict(tol=0.0), "tol"),
    (dict(max_iterations=0), "max_iterations"),
    (dict(max_iterations="a"), r"max_iterations must be an integer >= 1"),
    (dict(max_iterations=True), "max_iterations"),
    (dict(min_iterations=-1), r"min_iterations must be an integer >= 0 and <= 25"),
    (dict(min_iterations=2.5), "min_iterations"),
    (dict(min_iterations="a"), "min_iterations"),
    (dict(min_iterations=True), "min_iterations"),
    (dict(min_iterations=4, max_iterations=3), r"min_iterations must be an integer >= 0 and <= 3"),
    (dict(fix="period", jacobi_constant=3.0), "jacobi_constant"),
    (dict(jacobi_constant="high"), "jacobi_constant"),
    (dict(state=list(cr3bp.l4_state(EARTH_MOON))), "state"),
    (dict(reference=[0.48, 0.86, 0.0]), "reference"),
    (dict(reference=list(cr3bp.l4_state(EARTH_MOON))), "reference must not be an equilibrium"),
    (dict(period=True), "period"),
    (dict(tol=True), "tol"),
])
def test_bad_input(kwargs, name):
    args = dict(state=cr3bp.linear_orbit_state(EARTH_MOON, "short", 0.02), period=6.58,
                mass_ratio=EARTH_MOON)
    args.update(kwargs)
    with pytest.raises(InputError, match=name):
        periodic.correct_orbit(args.pop("state"), args.pop("period"), args.pop("mass_ratio"), **args)


def test_cli_correct_json(capsys):
    state, period = seed(EARTH_MOON, "short", 0.04)
    argv = ["correct", "--system", "earth-moon", "--state", *(repr(float(v)) for v in state),
            "--period", repr(period), "--json"]
    assert cli.main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("state", "period", "jacobi_constant", "closure_error", "iterations",
                "monodromy_eigenvalues"):
        assert key in out
    assert len(out["monodromy_eigenvalues"]) == 4 and all(len(p) == 2 for p in out["monodromy_eigenvalues"])
    final = scipy_flow(np.array(out["state"]), out["period"], EARTH_MOON)
    assert np.linalg.norm(final - out["state"]) < 1e-11
    assert out["jacobi_constant"] == pytest.approx(float(cr3bp.jacobi_constant(state, EARTH_MOON)), abs=1e-12)


def test_cli_correct_fix_period_text(capsys):
    orbit = periodic.correct_orbit(*seed(0.001, "long", 0.05), 0.001)
    argv = ["correct", "--mass-ratio", "0.001", "--state", *(repr(float(v)) for v in orbit.state + 1e-4),
            "--period", repr(orbit.period), "--fix", "period"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "periodic orbit" in out and repr(orbit.period)[:10] in out


def test_cli_correct_failures(capsys):
    assert exit_code(["correct", "--state", "0.4", "0.9", "0.01", "-0.01", "--period", "6.5"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "numerical failure" in err
    state, period = seed(EARTH_MOON, "short", 0.04)
    for bad, word in ((["--mass-ratio", "0.9"], "--mass-ratio"), (["--period", "-2"], "--period"),
                      (["--fix", "energy"], "--fix")):
        argv = ["correct", "--state", *(repr(float(v)) for v in state), "--period", repr(period)] + bad
        assert exit_code(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and word in err


@pytest.mark.parametrize("kwargs, name", [
    (dict(rtol=0.5), "rtol"), (dict(rtol=1e-7), "rtol"), (dict(atol=1e-3), "atol"),
    (dict(rtol=0.0), "rtol"), (dict(atol=math.nan), "atol"), (dict(rtol=True), "rtol"),
])
def test_loose_integration_refused(kwargs, name):
    # rtol = 0.5 used to return the guess after 0 iterations as "converged" (closure 0.31)
    state, period = seed(EARTH_MOON, "short", 0.02)
    with pytest.raises(InputError, match=rf"{name} must be .*<= 1e-08.*accurate integration"):
        periodic.correct_orbit(state, period, EARTH_MOON, **kwargs)


@pytest.mark.parametrize("family", ["short", "long"])
def test_loosest_allowed_tolerance_still_gives_an_orbit(family):
    # at rtol = atol = 1e-8 and a distance 0.001 from L4 the noise floor 10 rtol |X0| / amp is
    # 1e-4; capped at 1e-8 the returned orbit closes to that under an accurate integration
    state, period = seed(EARTH_MOON, family, 0.001)
    orbit = periodic.correct_orbit(state, period, EARTH_MOON, rtol=1e-8, atol=1e-8)
    assert orbit.closure_error <= 1e-8 and orbit.iterations >= 1
    final = scipy_flow(orbit.state, orbit.period, EARTH_MOON)
    amp = np.linalg.norm(orbit.state - cr3bp.l4_state(EARTH_MOON))
    assert np.linalg.norm(final - orbit.state) / amp < 1e-8


def test_min_iterations_forces_updates():
    mu = EARTH_MOON
    orbit = periodic.correct_orbit(*seed(mu, "short", 0.03), mu)
    again = periodic.correct_orbit(orbit.state, orbit.period, mu)
    assert again.iterations == 0  # already periodic: nothing to update
    forced = periodic.correct_orbit(orbit.state, orbit.period, mu, min_iterations=3)
    assert forced.iterations == 3 and len(forced.residuals) == 4
    check_orbit(forced, mu)
    # the updates stay on the same orbit (phase and Jacobi constant held)
    assert np.linalg.norm(forced.state - orbit.state) < 1e-9
    # min_iterations = max_iterations is allowed
    assert periodic.correct_orbit(orbit.state, orbit.period, mu, min_iterations=2,
                                  max_iterations=2).iterations == 2


def test_reference_sets_the_phase_section():
    mu = EARTH_MOON
    orbit = periodic.correct_orbit(*seed(mu, "long", 0.03), mu)
    # a point a quarter period along the orbit (by scipy) defines the section
    point = scipy_flow(orbit.state, orbit.period / 4.0, mu)
    guess = point + np.array([3e-5, -2e-5, 1e-5, 2e-5])
    with_ref = periodic.correct_orbit(guess, orbit.period, mu, reference=point,
                                      jacobi_constant=orbit.jacobi_constant)
    check_orbit(with_ref, mu)
    # the section through `point` meets the orbit at `point` itself
    assert np.linalg.norm(with_ref.state - point) < 1e-8
    assert with_ref.period == pytest.approx(orbit.period, rel=1e-9)
    # through the guess instead, the corrected state is a different point of the orbit
    without = periodic.correct_orbit(guess, orbit.period, mu, jacobi_constant=orbit.jacobi_constant)
    assert np.linalg.norm(without.state - point) > 1e-6
    flow = cr3bp.acceleration(guess, mu)
    assert abs((without.state - guess) @ flow) / np.linalg.norm(flow) < 1e-10


@pytest.mark.parametrize("offset", [[0.003, -0.002, 1e-4, -2e-5],
                                    [0.003, -0.002, 0.004, 1e-4, -2e-5, 3e-4]],
                         ids=["planar", "spatial"])
def test_jacobi_excess_against_mpmath(offset):
    # C(X) - C(L4) by mpmath at 40 digits (independent of the cancellation-free form)
    import mpmath as mp
    from orbits.model.problem import CR3BP
    d = len(offset) // 2
    for mu in (3.04e-6, EARTH_MOON):
        xl4 = np.zeros(2 * d)
        xl4[:2] = 0.5 - mu, math.sqrt(3.0) / 2.0
        x = xl4 + np.array(offset)
        with mp.workdps(40):
            m = mp.mpf(mu)

            def jacobi(s):
                rest = sum(s[k] ** 2 for k in range(2, d))
                r1 = mp.sqrt((s[0] + m) ** 2 + s[1] ** 2 + rest)
                r2 = mp.sqrt((s[0] - 1 + m) ** 2 + s[1] ** 2 + rest)
                return (s[0] ** 2 + s[1] ** 2 + 2 * (1 - m) / r1 + 2 * m / r2
                        - sum(v ** 2 for v in s[d:]))
            exact = float(jacobi([mp.mpf(float(v)) for v in x])
                          - jacobi([mp.mpf(float(v)) for v in xl4]))
        value, _ = CR3BP(mu, d).integral_excess(x)
        assert abs(value - exact) < 1e-11 * abs(exact)  # naive C(X) - C(L4): about 1e-9


@pytest.mark.parametrize("mu, order, amplitude", [
    (3.0034806e-06, 9, 0.02), (3e-6, 7, 0.01), (3e-6, 5, 0.005)])
def test_small_mu_long_orbits_correct(mu, order, amplitude):
    # failed before ("diverged ... 2.15e-11 to 3.66e-08"): the Jacobi row was rounded at ulp(3)
    import orbits
    orbit = orbits.build_model(mu, "long", order).orbit(amplitude)
    true = periodic.correct_orbit(orbit.state, orbit.period, mu, rtol=1e-13, atol=1e-13,
                                  min_iterations=2)
    assert true.iterations == 2 and 0.0 < true.closure_noise < 1e-8
    assert 1e-3 < true.smallest_singular_value <= 1.0
    assert np.linalg.norm(true.state - orbit.state) < 1e-8 * true.amplitude
    # independent closure check by scipy's DOP853 at its floor, within its own noise
    final = scipy_flow(true.state, true.period, mu)
    assert np.linalg.norm(final - true.state) / true.amplitude < 1e-8


def test_a_period_guess_below_any_orbit_is_refused():
    # over T = 1e-300 every state closes to rounding: the correction would "converge" onto a
    # multiple of a shorter orbit; such a guess is bad input, named with its range
    state = cr3bp.l4_state(EARTH_MOON) + np.array([0.01, 0.0, 0.0, 0.0])
    with pytest.raises(InputError, match="period must be finite and >= 1e-06"):
        periodic.correct_orbit(state, 1e-300, EARTH_MOON)
