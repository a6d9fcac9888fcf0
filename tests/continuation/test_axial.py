"""The pitchfork where the axial family of L4 meets the xz-plane-symmetric (L1 halo) family, the
reversible correction, and branch switching at the pitchfork.

Independent references: the hand-written CR3BP field of ``tests/reference/cr3bp.py`` integrated
by scipy's DOP853 at rtol 1e-13 (closures, the half-period reversibility conditions, the
finite-difference monodromy whose singular values count the multipliers at +1 without the
trace formula under test) and the reflection y -> -y with time reversal written out here.
"""

import numpy as np
import pytest

from reference import cr3bp as reference
from orbits.continuation import arclength, reach
from orbits.continuation.axial import follow_reversible_family
from orbits.continuation.branches import branch_from
from orbits.periodic import correct_orbit

MU = 0.012150585609624
# (x, y, z, vx, vy, vz) -> (x, -y, z, -vx, vy, -vz) with t -> -t, written out here
MIRROR = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
# A guess near the pitchfork on the xz-plane-symmetric family (regression input: a rounded
# state of this package's Earth-Moon axial run); everything below is checked independently of
# where it came from.
GUESS = np.array([0.92994, 0.0, 0.28725, 0.0, 0.08173, 0.0])
GUESS_PERIOD = 2.13081
SETTINGS = arclength.CorrectorSettings(1e-11, 10, 1e-13, 1e-13, False)


def flow(state, t):
    return reference.flow(state, t, MU, rtol=1e-13, atol=1e-14)


def fd_monodromy(state, period, h=1e-6):
    cols = []
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        cols.append((flow(state + e, period) - flow(state - e, period)) / (2 * h))
    return np.array(cols).T


@pytest.fixture(scope="module")
def pitchfork():
    start = correct_orbit(GUESS, GUESS_PERIOD, MU, symmetry="xz-plane")
    fork = reach.locate_pitchfork(start, "xz-plane", SETTINGS)
    assert fork is not None
    return start, fork


def test_reversible_correction_gives_an_xz_symmetric_periodic_orbit(pitchfork):
    start, _ = pitchfork
    x0, t = start.state, start.period
    assert np.linalg.norm(x0[[1, 3, 5]]) < 1e-14  # starts on y = vx = vz = 0
    half = flow(x0, 0.5 * t)
    assert np.linalg.norm(half[[1, 3, 5]]) < 1e-9  # crosses the xz-plane perpendicularly
    end = flow(x0, t)
    assert np.linalg.norm(end - x0) / np.linalg.norm(x0 - reference.l4(MU, True)) < 1e-10
    # reversibility: X(-t) = G X(t), here at t = T/4
    assert np.allclose(flow(x0, -0.25 * t), MIRROR * flow(x0, 0.25 * t), atol=1e-9)


@pytest.mark.slow
def test_pitchfork_has_a_second_multiplier_pair_at_one(pitchfork):
    start, (orbit, bracket, tangent, j) = pitchfork
    assert bracket < 1e-10
    assert orbit.stability.indices[j] == pytest.approx(1.0, abs=1e-8)
    assert reference.jacobi_constant(orbit.state, MU) == pytest.approx(2.9470096, abs=2e-6)
    # independent monodromy: M - I has two (near-)zero singular values at the pitchfork (flow
    # direction and the new pair), one elsewhere on the family (the flow direction only)
    sv = np.linalg.svd(fd_monodromy(orbit.state, orbit.period) - np.eye(6))[1]
    assert sv[-1] < 1e-6 and sv[-2] < 1e-6 and sv[-3] > 0.1
    away = follow_reversible_family(orbit.state, orbit.period, MU, "xz-plane", count=4,
                                    step=0.02, direction=-1).members[-1]
    sv_away = np.linalg.svd(fd_monodromy(away.state, away.period) - np.eye(6))[1]
    assert sv_away[-1] < 1e-6 and sv_away[-2] > 1e-4


@pytest.mark.slow
def test_branch_at_the_pitchfork_is_not_symmetric_and_its_sides_are_mirror_images(pitchfork):
    _, (orbit, _, tangent, _) = pitchfork
    sides = [branch_from(orbit, tangent, step=0.02, side=side, count=3, reach_family=False)
             for side in (1, -1)]
    for fam in sides:
        m = fam.members[-1]
        assert np.linalg.norm(flow(m.state, m.period) - m.state) < 1e-10
        # no longer symmetric: the mirror image of its initial state is far from the orbit
        times = np.linspace(0.0, m.period, 4001)
        traj = reference.flow(m.state, m.period, MU, times=times, rtol=1e-13, atol=1e-14)
        assert np.min(np.linalg.norm(traj - MIRROR * m.state, axis=1)) > 1e-3
    # the two sides are images of each other under the reflection: the mirrored member of one
    # side lies on the other side's family, near its member of the same period
    a, b = sides[0].members[-1], sides[1].members[-1]
    assert a.period == pytest.approx(b.period, abs=1e-3)
    times = np.linspace(0.0, b.period, 4001)
    traj = reference.flow(b.state, b.period, MU, times=times, rtol=1e-13, atol=1e-14)
    assert np.min(np.linalg.norm(traj - MIRROR * a.state, axis=1)) < 2e-3
