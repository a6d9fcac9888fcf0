"""Where the L4 short family ends at small mass ratio (Sun-Jupiter and Saturn-Titan).

At small mu the short family's rotation number theta/2pi starts at omega_long / omega_short
(0.0807 for Sun-Jupiter, 0.0400 for Saturn-Titan), rises a little and falls to 0: no q <= 4
resonance is ever reached.  The family ends where its stability index touches +1 without
crossing it: the Jacobi constant turns back there, at an orbit symmetric about the x-axis, where
the family meets its mirror image (the L5 short family) at a pitchfork of a family of
x-axis-symmetric orbits.  Evidence from outside the code: scipy DOP853 on the hand-written field
of tests/reference/cr3bp.py (monodromy by the variational equations at rtol 1e-13, x-axis
crossings refined by the secant method), the Jacobi constant written out by hand, the L4
frequencies in closed form.
"""

import math
import numpy as np
import pytest

from orbits import continuation
from orbits.continuation import arclength
from orbits.continuation.arclength import CorrectorSettings

from reference import cr3bp as reference

SUN_JUPITER = 9.53881151934512e-4


def hand_jacobi(state, mu):
    x, y, vx, vy = np.asarray(state)[[0, 1, 3, 4]] if len(state) == 6 else state
    r1, r2 = math.hypot(x + mu, y), math.hypot(x - 1.0 + mu, y)
    return x * x + y * y + 2.0 * (1.0 - mu) / r1 + 2.0 * mu / r2 - vx * vx - vy * vy


def test_jacobi_rate_is_the_derivative_along_the_family():
    # dC/ds at a member against a central difference of the hand-written Jacobi constant of two
    # members corrected at pseudo-arclength +-h (the corrector's (z - z0) . tau = ds)
    mu = SUN_JUPITER
    fam = continuation.follow_family(mu, "short", count=8, step=0.05)
    orbit_state, period = fam.members[-1].state, fam.members[-1].period
    from orbits.periodic import correct_orbit

    assert np.abs(orbit_state[[2, 5]]).max() < 1e-15  # planar (z = vz = 0 up to rounding)
    orbit = correct_orbit(orbit_state[[0, 1, 3, 4]], period, mu, fix="jacobi", tol=1e-11)
    tau = arclength.tangent(orbit)
    settings = CorrectorSettings(1e-11, 12, 1e-12, 1e-12)
    h = 1e-3
    plus = arclength.corrector_step(orbit, tau, h, settings)
    minus = arclength.corrector_step(orbit, tau, -h, settings)
    difference = (hand_jacobi(plus.state, mu) - hand_jacobi(minus.state, mu)) / (2 * h)
    rate = arclength.jacobi_rate(orbit, tau)
    assert rate < 0.0  # C falls as the family grows away from L4
    assert rate == pytest.approx(difference, rel=1e-4)


def x_axis_crossings(state, period, mu):
    """(t, x, vx) at every crossing of y = 0 over one period, scipy, secant-refined."""
    times = np.linspace(0.0, period, 2001)
    traj = reference.flow(state, period, mu, rtol=1e-13, atol=1e-14, times=times)
    # an orbit starting on the x-axis (the pitchfork orbit, corrected on the fixed set y = 0,
    # vx = 0 of the x-axis symmetry) crosses it at t = 0
    out = [(0.0, state[0], state[2])] if abs(state[1]) < 1e-12 else []
    for k in np.nonzero(traj[:-1, 1] * traj[1:, 1] < 0.0)[0]:
        a, b = times[k], times[k + 1]
        ya, yb = traj[k, 1], traj[k + 1, 1]
        for _ in range(30):
            t = b - yb * (b - a) / (yb - ya)
            a, ya = b, yb
            b, yb = t, reference.flow(state, t, mu, rtol=1e-13, atol=1e-14)[1]
            if abs(b - a) < 1e-12:
                break
        end = reference.flow(state, b, mu, rtol=1e-13, atol=1e-14)
        out.append((b, end[0], end[2]))
    return out


def planar(member):
    """The planar state (x, y, vx, vy) of a member continued in 3-D with z = vz = 0."""
    assert abs(member.state[2]) < 1e-15 and abs(member.state[5]) < 1e-15
    return member.state[[0, 1, 3, 4]]


def scipy_index(state, period, mu):
    """(trace M - 2) / 2 of the scipy monodromy (variational equations, rtol 1e-13)."""
    _, monodromy = reference.flow(state, period, mu, stm=True, rtol=1e-13, atol=1e-14)
    return 0.5 * (np.trace(monodromy) - 2.0)


@pytest.mark.slow
def test_sun_jupiter_short_family_ends_where_it_meets_its_mirror_image():
    mu = SUN_JUPITER
    fam = continuation.follow_family(mu, "short", count=300, step=0.05)
    # the turning point, at an orbit symmetric about the x-axis: the family reaches its mirror
    # image (the L5 short family) at a pitchfork
    assert fam.stop_kind == "reached_family" and fam.stop_event == "pitchfork"
    # the linear limit: rotation number omega_long / omega_short (0.0807)
    w_long, w_short = reference.l4_frequencies(mu)
    assert fam.rotation_numbers[0] == pytest.approx(w_long / w_short, abs=1e-4)
    # no q <= 4 resonance: by the scipy monodromy every sampled member has 0 < nu < 1, so
    # theta/2pi lies in (0, 1/4), where no p/q with q <= 4 is (the closest, 1/4, is nu = 0)
    for m in fam.members[::8]:
        nu = scipy_index(planar(m), m.period, mu)
        assert 0.85 < nu < 1.0 and math.acos(nu) / (2 * math.pi) < 0.09
    last = fam.members[-1]
    # the last member: nu = +1 (tangency) by the scipy monodromy ...
    assert scipy_index(planar(last), last.period, mu) == pytest.approx(1.0, abs=2e-6)
    # ... and it crosses the x-axis perpendicularly, twice (symmetric about it): vx = 0 there,
    # against vx of 0.04 at the same crossing of the member two before
    crossings = x_axis_crossings(planar(last), last.period, mu)
    assert len(crossings) == 2
    assert max(abs(vx) for _, _, vx in crossings) < 1e-4
    before = x_axis_crossings(planar(fam.members[-3]), fam.members[-3].period, mu)
    assert max(abs(vx) for _, _, vx in before) > 1e-2
    # the crossings are near perihelion (0.083 from the Sun) and aphelion, e = 0.92, a = 1
    # (regression values from this package, not an independent reference)
    assert sorted(round(x, 2) for _, x, _ in crossings) == [-1.92, -0.08]
    # the Jacobi constant is least there (it falls all along the family, by the hand formula)
    jacobi = [reference.jacobi_constant(m.state, mu) for m in fam.members]
    assert np.all(np.diff(jacobi) < 0.0)
    # regression values from this package, not an independent reference: where the family
    # ends, and how many members it takes to get there
    assert last.jacobi_constant == pytest.approx(1.79492, abs=1e-4)
    assert len(fam.members) < 80
