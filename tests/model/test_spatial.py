"""The spatial CR3BP model about L4 against a hand-written 3-D field and closed forms."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from orbits.model import cr3bp, spatial
from orbits.series import verdict
from orbits.series.expansion import force_expansion
from orbits.periodic import correct_orbit
from orbits.plumbing.errors import InputError
from reference import EARTH_MOON
from reference import cr3bp as reference


def field(t, y, mu):
    return reference.field(t, y, mu)


def l4(mu):
    return reference.l4(mu, spatial=True)


def test_acceleration_matches_hand_written_field(mass_ratio):
    rng = np.random.default_rng(1)
    states = l4(mass_ratio) + rng.normal(scale=0.2, size=(20, 6))
    expected = np.array([field(0, s, mass_ratio) for s in states])
    assert np.allclose(cr3bp.acceleration(states, mass_ratio), expected, rtol=1e-13, atol=1e-14)
    # the plane z = 0 is the planar problem
    planar = states[0, [0, 1, 3, 4]]
    assert np.allclose(cr3bp.acceleration(planar, mass_ratio),
                       cr3bp.acceleration(np.insert(np.insert(planar, 2, 0), 5, 0),
                                            mass_ratio)[[0, 1, 3, 4]], rtol=1e-14)


def test_jacobi_constant_is_conserved_and_closed_form_at_l4(mass_ratio):
    mu = mass_ratio
    assert cr3bp.jacobi_constant(l4(mu), mu) == pytest.approx(3 - mu * (1 - mu), abs=1e-14)
    y0 = l4(mu) + np.array([0.01, -0.02, 0.05, 0.003, 0.0, -0.01])
    sol = solve_ivp(field, (0, 10), y0, method="DOP853", rtol=1e-12, atol=1e-12, args=(mu,))
    c = cr3bp.jacobi_constant(sol.y.T, mu)
    assert np.ptp(c) < 1e-11
    assert abs(c[0] - 2.9) < 0.2  # a real number, not a constant of the code


def test_l4_jacobian_against_finite_differences_and_frequencies(mass_ratio):
    mu = mass_ratio
    jac = spatial.l4_jacobian(mu)
    h = 1e-6
    fd = np.column_stack([(field(0, l4(mu) + h * e, mu) - field(0, l4(mu) - h * e, mu)) / (2 * h)
                          for e in np.eye(6)])
    assert np.allclose(jac, fd, atol=1e-8)
    freqs = np.sort(np.abs(np.linalg.eigvals(jac).imag))
    # w^4 - w^2 + 27 mu (1 - mu) / 4 = 0 in the plane, 1 out of it
    disc = math.sqrt(1 - 27 * mu * (1 - mu))
    w_long, w_short = math.sqrt((1 - disc) / 2), math.sqrt((1 + disc) / 2)
    assert np.allclose(freqs, np.sort([w_long] * 2 + [w_short] * 2 + [1.0] * 2), atol=1e-12)
    modes = spatial.l4_linearization(mu)
    assert modes.frequency_vertical == 1.0
    for w, v in ((modes.frequency_long, modes.shape_long), (modes.frequency_short,
                 modes.shape_short), (modes.frequency_vertical, modes.shape_vertical)):
        assert np.allclose(jac @ v, 1j * w * v, atol=1e-12)


def test_force_expansion_against_field_with_degree_scaling(mass_ratio):
    mu = mass_ratio
    exp6 = force_expansion(mu, 6, dimension=3)
    rot = exp6.rotation
    direction = np.array([0.6, -0.3, 0.74])
    errors = []
    for scale in (0.02, 0.01):
        d = scale * direction
        pos = l4(mu)[:3] + np.concatenate([rot @ d[:2], d[2:]])
        acc = field(0, np.concatenate([pos, [0, 0, 0]]), mu)[3:]
        principal = np.concatenate([rot.T @ acc[:2], acc[2:]])
        lin = -np.array([exp6.k1, exp6.k2, exp6.k3]) * d
        nonlin = [np.polynomial.polynomial.polyval3d(*d, c) for c in (exp6.n1, exp6.n2, exp6.n3)]
        errors.append(np.linalg.norm(principal - lin - nonlin))
    # the remainder is of degree 7: halving the displacement divides it by 2^7
    assert errors[0] < 1e-11  # ~ |d|^7 = 1.3e-12 times O(1) coefficients
    assert errors[0] / errors[1] == pytest.approx(128, rel=0.05)
    assert exp6.k3 == pytest.approx(1.0, abs=1e-15)


def test_force_expansion_parity_and_planar_limit(mass_ratio):
    exp3 = force_expansion(mass_ratio, 8, dimension=3)
    assert not exp3.n1[:, :, 1::2].any() and not exp3.n2[:, :, 1::2].any()
    assert not exp3.n3[:, :, 0::2].any()
    # the plane z = 0 is invariant: the planar expansion is the zeta^0 part of the spatial one,
    # the same recursion on fewer entries, so equal to the last bit
    planar = force_expansion(mass_ratio, 8)
    assert planar.dimension == 2 and planar.n1.shape == (9, 9)
    assert planar.stiffnesses == exp3.stiffnesses[:2]
    for a in range(2):
        assert np.array_equal(planar.forces[a], exp3.forces[a][:, :, 0])
        assert np.array_equal(exp3.planar().forces[a], planar.forces[a])
    with pytest.raises(AttributeError, match="no n3"):
        planar.n3
    # the coefficient of zeta^3 in N3 is 3/2 for every mass ratio (sum of masses times 3/2)
    assert exp3.n3[0, 0, 3] == pytest.approx(1.5, abs=1e-14)


def test_frames_round_trip():
    rng = np.random.default_rng(2)
    states = rng.normal(size=(5, 6))
    back = spatial.principal_to_synodic(spatial.synodic_to_principal(states, EARTH_MOON),
                                        EARTH_MOON)
    assert np.allclose(back, states, atol=1e-15)
    principal = spatial.synodic_to_principal(states, EARTH_MOON)
    assert np.array_equal(principal[:, [2, 5]], states[:, [2, 5]])
    planar = cr3bp.synodic_to_principal(states[:, [0, 1, 3, 4]], EARTH_MOON)
    assert np.allclose(principal[:, [0, 1, 3, 4]], planar, atol=1e-15)


def test_bad_input():
    with pytest.raises(InputError, match="shape"):
        cr3bp.jacobi_constant([1, 2, 3, 4, 5], EARTH_MOON)
    with pytest.raises(InputError, match="Routh"):
        force_expansion(0.04, 3, dimension=3)
    with pytest.raises(InputError, match="mass_ratio"):
        cr3bp.acceleration(np.zeros(6), 0.0)
    with pytest.raises(InputError, match="states and rates"):
        verdict.equation_defect(np.ones((3, 6)), np.zeros((3, 4)), 1.0, EARTH_MOON)


def test_equation_defect_predicts_the_closure_error(mass_ratio):
    """A circle of the linear vertical mode, z = a cos t: its defect against its closure."""
    mu = mass_ratio
    amp, period = 0.02, 2 * math.pi
    t = period * np.arange(64) / 64
    states = l4(mu) + amp * np.column_stack([0 * t, 0 * t, np.cos(t), 0 * t, 0 * t, -np.sin(t)])
    rates = amp * np.column_stack([0 * t, 0 * t, -np.sin(t), 0 * t, 0 * t, -np.cos(t)])
    defect = verdict.equation_defect(states, rates, period, mu)
    # the residual is the in-plane force of z^2 (3/2 |l| z^2), of size (3/2) a^2: T (3/2) a / sqrt 2
    expected = period * 1.5 * math.sqrt(1 - mu + mu * mu) * amp * math.sqrt(3 / 8)
    assert defect == pytest.approx(expected, rel=0.05)
    planar = states[:, [0, 1, 3, 4]] + [0.01, 0, 0, 0]
    planar_rates = np.array([field(0, [x, y, 0, vx, vy, 0], mu)[[0, 1, 3, 4]]
                             for x, y, vx, vy in planar])
    assert verdict.equation_defect(planar, planar_rates, period, mu) < 1e-13  # exact rates


def test_symmetric_correction_from_the_linear_mode(mass_ratio):
    mu = mass_ratio
    amp = 0.05
    guess = l4(mu) + [0, 0, amp, 0, 0, 0]
    orbit = correct_orbit(guess, 2 * math.pi, mu, symmetry="z")
    assert orbit.shooting == "z" and orbit.closure_error < 1e-10
    assert orbit.state[5] == pytest.approx(0, abs=1e-14)
    assert orbit.jacobi_constant == pytest.approx(cr3bp.jacobi_constant(guess, mu), abs=1e-13)
    sol = solve_ivp(field, (0, orbit.period), orbit.state, method="DOP853", rtol=1e-13,
                    atol=1e-13, args=(mu,), dense_output=True)
    closure = np.linalg.norm(sol.y[:, -1] - orbit.state) / np.linalg.norm(orbit.state - l4(mu))
    assert closure < 1e-10
    # z -> -z half a period later, and the period is close to 2 pi (vertical frequency 1)
    half = sol.sol(orbit.period / 2)
    assert np.allclose(half, orbit.state * [1, 1, -1, 1, 1, -1], atol=1e-11)
    assert abs(orbit.period - 2 * math.pi) < 1e-3


def test_symmetric_correction_failure_and_bad_input():
    from orbits.plumbing.errors import NumericalFailure

    guess = l4(EARTH_MOON) + [0.01, 0, 0.1, 0, 0.02, 0]
    with pytest.raises(NumericalFailure, match="did not converge") as info:
        correct_orbit(guess, 2 * math.pi, EARTH_MOON, max_iterations=1, symmetry="z")
    assert info.value.reached["residual"] > 1e-10
    with pytest.raises(InputError, match="period"):
        correct_orbit(guess, -1.0, EARTH_MOON, symmetry="z")
    with pytest.raises(InputError, match="shape"):
        correct_orbit(guess[:5], 2 * math.pi, EARTH_MOON, symmetry="z")
