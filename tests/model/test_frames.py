"""Frames: synodic <-> inertial, against hand formulas and an integration in the inertial frame.

The references here are independent of orbits.model.frames: the equations of motion are written out
in both frames (in the inertial frame the primaries move on circles), integrated with scipy, and
the STMs come from finite differences of those integrations.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from orbits.model import frames
from orbits.plumbing.errors import InputError

MU = 0.012150585609624
THETA0 = 0.7


def synodic_field(t, s, mu):
    dim = len(s) // 2
    r = np.zeros(3)
    r[:dim] = s[:dim]
    v = np.zeros(3)
    v[:dim] = s[dim:]
    d1, d2 = r - [-mu, 0, 0], r - [1 - mu, 0, 0]
    g = -(1 - mu) * d1 / np.linalg.norm(d1) ** 3 - mu * d2 / np.linalg.norm(d2) ** 3
    a = g + np.array([r[0] + 2 * v[1], r[1] - 2 * v[0], 0.0])
    return np.concatenate([v[:dim], a[:dim]])


def inertial_field(t, s, mu, theta0):
    """Barycentric inertial frame: primaries on circles at angle theta0 + t."""
    dim = len(s) // 2
    r = np.zeros(3)
    r[:dim] = s[:dim]
    u = np.array([math.cos(theta0 + t), math.sin(theta0 + t), 0.0])
    d1, d2 = r + mu * u, r - (1 - mu) * u
    a = -(1 - mu) * d1 / np.linalg.norm(d1) ** 3 - mu * d2 / np.linalg.norm(d2) ** 3
    return np.concatenate([s[dim:], a[:dim]])


def integrate(field, s0, t0, t1, args, times=None):
    sol = solve_ivp(field, (t0, t1), s0, method="DOP853", rtol=1e-12, atol=1e-12, args=args,
                    t_eval=times, dense_output=False)
    assert sol.success
    return sol.y.T if times is not None else sol.y[:, -1]


PLANAR = np.array([0.5 - MU + 0.02, math.sqrt(3) / 2 - 0.01, 0.01, -0.02])
SPATIAL = np.array([0.5 - MU + 0.02, math.sqrt(3) / 2 - 0.01, 0.03, 0.01, -0.02, 0.005])


@pytest.mark.parametrize("state", [PLANAR, SPATIAL], ids=["planar", "spatial"])
@pytest.mark.parametrize("origin", ["barycentre", "barycenter", "primary", "secondary"])
def test_round_trip(state, origin):
    rng = np.random.default_rng(3)
    traj = state + 0.3 * rng.normal(size=(50, state.size))
    times = np.linspace(-20.0, 40.0, 50)
    mu = None if origin.startswith("barycent") else MU  # the barycentre needs no mass ratio
    there = frames.synodic_to_inertial(traj, times, THETA0, origin, mu)
    back = frames.inertial_to_synodic(there, times, THETA0, origin, mu)
    np.testing.assert_allclose(back, traj, rtol=1e-15, atol=1e-15 * np.abs(traj).max())
    single = frames.synodic_to_inertial(traj[7], times[7], THETA0, origin, mu)
    np.testing.assert_array_equal(single, there[7])


def test_primaries_move_on_circles():
    """Hand formulas: the primaries rest in the synodic frame and circle the barycentre."""
    t = np.array([0.0, 1.0, 2.5, -4.0])
    th = THETA0 + t
    u = np.stack([np.cos(th), np.sin(th)], axis=1)
    du = np.stack([-np.sin(th), np.cos(th)], axis=1)
    for xc, mass_factor in ((-MU, -MU), (1 - MU, 1 - MU)):
        syn = np.tile([xc, 0.0, 0.0, 0.0], (t.size, 1))
        inert = frames.synodic_to_inertial(syn, t, THETA0)
        np.testing.assert_allclose(inert[:, :2], mass_factor * u, rtol=0, atol=1e-16)
        np.testing.assert_allclose(inert[:, 2:], mass_factor * du, rtol=0, atol=1e-16)
    # primary-centred: the primary is the origin, the other body is at distance 1
    p = frames.synodic_to_inertial([-MU, 0, 0, 0], 1.0, THETA0, "primary", MU)
    np.testing.assert_array_equal(p, np.zeros(4))
    q = frames.synodic_to_inertial([1 - MU, 0, 0, 0], 1.0, THETA0, "primary", MU)
    np.testing.assert_allclose(q, [math.cos(THETA0 + 1), math.sin(THETA0 + 1),
                                   -math.sin(THETA0 + 1), math.cos(THETA0 + 1)], atol=2e-16)


def test_spatial_z_untouched_and_planar_consistent():
    s6 = frames.synodic_to_inertial(SPATIAL, 1.3, THETA0)
    assert s6[2] == SPATIAL[2] and s6[5] == SPATIAL[5]
    s4 = frames.synodic_to_inertial(SPATIAL[[0, 1, 3, 4]], 1.3, THETA0)
    np.testing.assert_allclose(s6[[0, 1, 3, 4]], s4, rtol=0, atol=1e-16)


def test_state_rotation_matrix_matches_hand_matrix():
    t = 0.9
    c, s = math.cos(THETA0 + t), math.sin(THETA0 + t)
    r = np.array([[c, -s], [s, c]])
    w = np.array([[0.0, -1.0], [1.0, 0.0]])
    hand = np.block([[r, np.zeros((2, 2))], [r @ w, r]])
    np.testing.assert_allclose(frames.state_rotation(t, THETA0), hand, atol=1e-16)
    m6 = frames.state_rotation(t, THETA0, 6)
    np.testing.assert_allclose(m6[np.ix_([0, 1, 3, 4], [0, 1, 3, 4])], hand, atol=1e-16)
    assert m6[2, 2] == 1 and m6[5, 5] == 1 and m6[5, 2] == 0


@pytest.mark.parametrize("state", [PLANAR, SPATIAL], ids=["planar", "spatial"])
@pytest.mark.parametrize("origin", ["barycentre", "primary", "secondary"])
def test_against_inertial_integration(state, origin):
    """Synodic integration then conversion == conversion then inertial integration."""
    times = np.linspace(0.0, 6.0, 13)
    syn = integrate(synodic_field, state, 0.0, 6.0, (MU,), times)
    converted = frames.synodic_to_inertial(syn, times, THETA0, origin,
                                           None if origin == "barycentre" else MU)
    start = frames.synodic_to_inertial(state, 0.0, THETA0)  # barycentric for the field
    inert = integrate(inertial_field, start, 0.0, 6.0, (MU, THETA0), times)
    if origin != "barycentre":  # subtract the body's circular motion, written by hand
        k = -MU if origin == "primary" else 1 - MU
        th = THETA0 + times
        dim = state.size // 2
        inert = inert.copy()
        inert[:, 0] -= k * np.cos(th)
        inert[:, 1] -= k * np.sin(th)
        inert[:, dim] += k * np.sin(th)
        inert[:, dim + 1] -= k * np.cos(th)
    np.testing.assert_allclose(converted, inert, rtol=0, atol=1e-9)


def fd_stm(field, s0, t0, t1, args, h=1e-6):
    cols = []
    for j in range(s0.size):
        e = np.zeros(s0.size)
        e[j] = h
        cols.append((integrate(field, s0 + e, t0, t1, args)
                     - integrate(field, s0 - e, t0, t1, args)) / (2 * h))
    return np.column_stack(cols)


@pytest.mark.parametrize("state", [PLANAR, SPATIAL], ids=["planar", "spatial"])
@pytest.mark.parametrize("t0", [0.0, 0.8])
def test_stm_against_inertial_finite_differences(state, t0):
    t1 = 2.5
    # synodic STM Phi(t1, t0) by finite differences of the synodic integration
    phi_syn = fd_stm(synodic_field, state, t0, t1, (MU,))
    start = frames.synodic_to_inertial(state, t0, THETA0)
    phi_in = fd_stm(inertial_field, start, t0, t1, (MU, THETA0))
    got = frames.stm_synodic_to_inertial(phi_syn, t1, THETA0, t0)
    scale = np.abs(phi_in).max()
    np.testing.assert_allclose(got, phi_in, rtol=0, atol=1e-7 * scale)
    back = frames.stm_inertial_to_synodic(got, t1, THETA0, t0)
    np.testing.assert_allclose(back, phi_syn, rtol=0, atol=1e-14 * scale)


def test_stm_of_the_package_propagator():
    """The same check with orbits.propagate_stm's synodic STM trajectory (planar)."""
    from orbits.integrate import propagate_stm

    times = np.array([0.5, 1.5, 2.5])
    res = propagate_stm(PLANAR, 2.5, MU, times=times)
    got = frames.stm_synodic_to_inertial(res.stm_trajectory, times, THETA0)
    start = frames.synodic_to_inertial(PLANAR, 0.0, THETA0)
    for k, t in enumerate(times):
        ref = fd_stm(inertial_field, start, 0.0, t, (MU, THETA0))
        np.testing.assert_allclose(got[k], ref, rtol=0, atol=1e-7 * np.abs(ref).max())


def test_errors():
    with pytest.raises(InputError, match="origin must be one of"):
        frames.synodic_to_inertial(PLANAR, 0.0, origin="moon")
    with pytest.raises(InputError, match="needs mass_ratio"):
        frames.synodic_to_inertial(PLANAR, 0.0, origin="primary")
    with pytest.raises(InputError, match="mass_ratio is not used"):
        frames.synodic_to_inertial(PLANAR, 0.0, origin="barycentre", mass_ratio=0.7)
    with pytest.raises(InputError, match=r"\(\.\.\., 4\) or \(\.\.\., 6\)"):
        frames.synodic_to_inertial([1.0, 2.0, 3.0], 0.0)
    with pytest.raises(InputError, match="time must broadcast"):
        frames.synodic_to_inertial(np.zeros((5, 4)), np.zeros(3))
    with pytest.raises(InputError, match="theta0"):
        frames.synodic_to_inertial(PLANAR, 0.0, theta0=float("nan"))
    with pytest.raises(InputError, match="stm must have shape"):
        frames.stm_synodic_to_inertial(np.eye(5), 0.0)
    with pytest.raises(InputError, match="dimension must be"):
        frames.state_rotation(0.0, dimension=5)
