"""The L4-centred, cancellation-free Taylor field (generated from the model's equations,
orbits.model.equations, by orbits.core.generated), against independent
references: the barycentric CR3BP field and its solution in mpmath at 40 / 30 digits (hand
written here), and (optional) heyoka's Taylor integrator in quadruple precision.

The point of the centred field is accuracy relative to the distance from L4: the barycentric
field sums O(1) terms that cancel there, so its absolute noise (~1e-16) swamps the tiny
accelerations of long-period orbits at small mass ratio.
"""


import mpmath as mp
import numpy as np
import pytest

from reference import cr3bp as reference
import orbits
from orbits.model import cr3bp, systems
from orbits.core.generated import taylor_kernels
from orbits.core.generated.llvm import build
from orbits.model.expression_calculus import powm1_value
from orbits.model.problem import CR3BP
from orbits.integrate import propagate, propagate_to_event

SUN_EARTH = systems.get_system("sun-earth").mass_ratio
EARTH_MOON = systems.get_system("earth-moon").mass_ratio


def _mp_acceleration(centred, mu):
    """Barycentric planar CR3BP acceleration in mpmath (40 digits) at L4 + ``centred``
    (exactly: the state the centred stepper holds)."""
    with mp.workdps(40):
        mu = mp.mpf(mu)
        dx, dy, vx, vy = (mp.mpf(float(v)) for v in centred)
        x, y = mp.mpf(0.5) - mu + dx, mp.sqrt(3) / 2 + dy
        r1c = ((x + mu) ** 2 + y ** 2) ** mp.mpf(1.5)
        r2c = ((x - 1 + mu) ** 2 + y ** 2) ** mp.mpf(1.5)
        ax = x + 2 * vy - (1 - mu) * (x + mu) / r1c - mu * (x - 1 + mu) / r2c
        ay = y - 2 * vx - (1 - mu) * y / r1c - mu * y / r2c
        return np.array([float(ax), float(ay)])


def _centred(state, mu):
    """The barycentric float state minus L4, in mpmath, rounded once."""
    with mp.workdps(40):
        l4 = [mp.mpf(0.5) - mp.mpf(mu), mp.sqrt(3) / 2] + [0] * (len(state) - 2)
        return np.array([float(mp.mpf(float(v)) - c) for v, c in zip(state, l4)])


def _series_first_coefficients(centred, mu, order=3):
    """X[:, :order + 1] of the centred series at the centred state (the generated kernel)."""
    model = CR3BP(mu, len(centred) // 2)
    kernel = build(taylor_kernels.decomposition(model, False), order)
    X = np.zeros((len(centred), order + 1))
    X[:, 0] = centred
    kernel(X, taylor_kernels.parameter_vector(model))
    return X


def test_origin_is_l4_as_a_double_double():
    o = CR3BP(SUN_EARTH, 2).taylor_origin()
    with mp.workdps(40):
        x = mp.mpf(o[0, 0]) + mp.mpf(o[1, 0]) - (mp.mpf(0.5) - mp.mpf(SUN_EARTH))
        y = mp.mpf(o[0, 1]) + mp.mpf(o[1, 1]) - mp.sqrt(3) / 2
        assert abs(x) < 1e-32 and abs(y) < 1e-32
    assert np.all(o[:, 2:] == 0.0)


@pytest.mark.parametrize("s", [-0.999, -0.9, -0.5000000001, -0.5, -0.4999999999, -0.3, -1e-3,
                               -1e-9, 1e-12, 1e-6, 0.01, 0.5, 3.0])
def test_inverse_cube_is_cancellation_free(s):
    with mp.workdps(40):
        u = 1 + mp.mpf(s)
        ref = u ** mp.mpf(-1.5) - 1
        value = float(powm1_value(np.array(s), np.array(float(u)), -1.5))
        # a few ulp of the result itself, including r^-3 - 1 ~ -1.5 s at tiny s
        assert abs(mp.mpf(value) - ref) <= 4 * np.finfo(float).eps * abs(ref)


@pytest.mark.parametrize("mu, delta", [(SUN_EARTH, 1e-3), (SUN_EARTH, 1e-6), (EARTH_MOON, 1e-4),
                                       (0.3, 0.2)])
def test_acceleration_accurate_relative_to_the_distance_from_l4(mu, delta):
    # the accelerations near L4 are ~ |d| (times a mass-ratio factor in the long direction);
    # the barycentric sums would err by ~1e-16 absolute, i.e. 1e-10 relative at |d| = 1e-6
    centred = _centred(cr3bp.l4_state(mu) + delta * np.array([0.6, -0.8, 0.3, 0.5]), mu)
    ref = _mp_acceleration(centred, mu)
    X = _series_first_coefficients(centred, mu)
    ours = X[2:, 1]
    size = np.abs(ref).max()
    assert np.abs(ours - ref).max() <= 8 * np.finfo(float).eps * size


def test_acceleration_near_each_primary():
    # the near-primary branch (r^2 < 1/2 takes r^2 from the primary-to-body offsets).  (The
    # centred state itself resolves positions to ulp(1/2) there, against ulp(x) of the
    # barycentric one: near the big primary that is the price of the frame.)
    mu = EARTH_MOON
    for state in ([-mu + 0.05, 0.01, 0.0, 4.0], [1.0 - mu - 0.02, 0.005, 0.1, 0.3]):
        centred = _centred(state, mu)
        ref = _mp_acceleration(centred, mu)
        ours = _series_first_coefficients(centred, mu)[2:, 1]
        assert np.abs(ours - ref).max() <= 8 * np.finfo(float).eps * np.abs(ref).max()


def _mp_orbit(state, duration, mu):
    with mp.workdps(30):
        x0 = [mp.mpf(float(v)) for v in state]
        sol = mp.odefun(reference.mp_field(mu), 0, x0)
        return np.array([float(a - b) for a, b in zip(sol(duration), x0)])


def test_small_displacement_against_mpmath_at_sun_earth():
    # an orbit 1e-4 from L4 at Sun-Earth: the displacement X(t) - X0 is good relative to the
    # orbit's size, far below ulp(X) ~ 1e-16, which the barycentric state cannot resolve
    mu = SUN_EARTH
    state = cr3bp.l4_state(mu) + np.array([1e-4, -5e-5, 2e-6, 1e-6])
    ref = _mp_orbit(state, 3.0, mu)
    res = propagate(state, 3.0, mu, atol=1e-19)  # absolute 1e-19: |d| ~ 1e-4
    assert np.abs(res.displacement - ref).max() < 1e-19
    # the state itself is that, rounded once to the barycentric frame
    assert np.abs(res.state - state - ref).max() <= np.finfo(float).eps


def test_displacement_is_the_state_change():
    state = cr3bp.linear_orbit_state(EARTH_MOON, "short", 0.1)
    for method in ("taylor", "DOP853"):
        res = propagate(state, 5.0, EARTH_MOON, method=method)
        np.testing.assert_allclose(res.displacement, res.state - state, rtol=0, atol=2.3e-16)


def test_event_plane_through_the_state_and_shifted_outputs():
    # the plane y = y0 passes exactly through the (centred) initial state: not a crossing
    mu = SUN_EARTH
    state = cr3bp.linear_orbit_state(mu, "short", 0.01)
    ev = propagate_to_event(state, mu, "y", state[1], direction=0, max_time=10.0)
    assert ev.time > 1.0
    assert ev.state[1] == pytest.approx(state[1], abs=2.3e-16)
    # the crossing state is the barycentric propagation to that time
    np.testing.assert_allclose(ev.state, propagate(state, ev.time, mu).state, rtol=0,
                               atol=1e-15)


def test_sun_earth_long_orbit_closure_against_quadruple_precision():
    # (heyoka in x87 long double is not enough here: its own barycentric field leaves ~1e-15
    # absolute over this arc, as large as the error measured)
    hy = pytest.importorskip("heyoka")
    ld = hy.real128
    mu = SUN_EARTH
    orb = orbits.build_model(mu, "long", order=15).orbit(0.02)
    x0, period = np.asarray(orb.state, float), float(orb.period)  # T ~ 1387
    sys_ = reference.heyoka_equations(hy, hy.par[0])
    start = np.array([ld(float(v)) for v in x0])
    ta = hy.taylor_adaptive(sys_, start, tol=ld(1e-32), fp_type=ld, compact_mode=True,
                            pars=np.array([ld(mu)]))
    ta.propagate_until(ld(period))
    true_move = np.array([float(a - b) for a, b in zip(ta.state, start)])
    res = propagate(x0, period, mu)
    amp = np.linalg.norm(x0 - cr3bp.l4_state(mu))
    true_closure = np.linalg.norm(true_move) / amp  # ~2e-13: the orbit's, not the integrator's
    # the reported closure within a factor 3 of the truth, though it is near the floor of
    # double precision (the verdict on a series orbit relies on it)
    assert 1 / 3 < (np.linalg.norm(res.displacement) / amp) / true_closure < 3
    error = np.abs(res.displacement - true_move).max()
    # ... which needs an error below 2/3 of the true closure (the error is 0.41 of it)
    assert error < 2 / 3 * true_closure * amp
    # the error estimate is within a factor 10 of the true error here
    assert error / 10 < res.error_estimate < 10 * error
