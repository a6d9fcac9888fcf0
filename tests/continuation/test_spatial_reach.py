"""Stops of the spatial continuation built so that the answer is known: 'reached_family' at the
branch point a branch left and at its mirror image about L5, the turning point of the Jacobi
constant at a pitchfork, the collision radius; and the CR3BP symmetries used to name families.

Independent references: the hand-written field of ``tests/reference/cr3bp.py`` integrated by
scipy (closures, Jacobi constants, distances to the primaries) and the symmetries of the
equations of motion applied here by hand (y -> -y with time reversal maps a solution to a
solution, so the mirror image of a periodic orbit must close under scipy too).
"""


import numpy as np
import pytest

from reference import cr3bp as reference
from orbits.continuation import arclength
from orbits.continuation.branches import switch_branch
from orbits.continuation.follow import follow_spatial_family
from orbits.continuation.seed import vertical_seed
from orbits.periodic import correct_orbit
from orbits.periodic.symmetric import image_distance, orbit_distance, symmetry_error

MU = 0.012150585609624
# (x, y, z, vx, vy, vz) -> (x, -y, z, -vx, vy, -vz) with t -> -t, written out here
MIRROR = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])


def closure(state, period):
    end = reference.flow(state, period, MU, rtol=1e-13, atol=1e-14)
    return np.linalg.norm(end - state) / np.linalg.norm(state - reference.l4(MU, spatial=True))


@pytest.fixture(scope="module")
def vertical():
    state, period = vertical_seed(MU, 0.05)
    return follow_spatial_family(MU, "vertical", state, period, count=70, step=0.05,
                                 stop_at=("bifurcation",))


@pytest.fixture(scope="module")
def start(vertical):
    """Second member of the branch leaving the vertical family's branch point, re-corrected,
    and the branch tangent there pointing back to the branch point."""
    k = [i for i, b in enumerate(vertical.bifurcations) if b.q == 1][0]
    branch = switch_branch(vertical, k, step=0.02, count=3)
    m = branch.members[1]
    orbit = correct_orbit(m.state, m.period, MU)
    back = np.append(branch.members[0].state - m.state, branch.members[0].period - m.period)
    return vertical.bifurcations[k], orbit, arclength.tangent(orbit, False, back)


def test_mirror_image_of_a_periodic_orbit_is_periodic(vertical):
    m = vertical.members[10]
    mirrored = MIRROR * m.state
    assert closure(mirrored, m.period) < 1e-10
    # it circles L5: its points have y < 0 where the original's have y > 0
    assert mirrored[1] == pytest.approx(-m.state[1])
    # the vertical orbit is z-symmetric (up to a half-period shift), not mirror-symmetric
    assert image_distance(m.state, m.period, MU, "z").distance < 1e-9
    assert image_distance(m.state, m.period, MU, "xz-plane").distance > 0.1
    assert image_distance(m.state, m.period, MU, "x-axis").distance > 0.1


def test_orbit_distance_finds_a_phase_shift(vertical):
    m = vertical.members[8]
    later = reference.flow(m.state, 0.37 * m.period, MU, rtol=1e-13, atol=1e-14)
    match = orbit_distance(later, m.period, m.state, m.period, MU)
    assert match.distance < 1e-9
    assert match.phase == pytest.approx(0.37 * m.period, abs=1e-8)
    other = vertical.members[12]
    assert orbit_distance(other.state, other.period, m.state, m.period, MU).error > 1e-3


def test_branch_returning_through_its_branch_point_reaches_the_vertical_family(start):
    point, orbit, back = start
    fam = follow_spatial_family(MU, "branch", None, None, count=20, step=0.02,
                                start=(orbit, back), known={
                                    "vertical of L4": [(point.member.state, point.member.period)],
                                    "vertical of L5": [(MIRROR * point.member.state,
                                                        point.member.period)]})
    assert fam.stop_kind == "reached_family"
    assert fam.reached_family == "vertical of L4"
    last = fam.members[-1]
    assert closure(last.state, last.period) < 1e-10
    assert symmetry_error(last.state, last.period, MU) < 1e-6  # z-symmetric again
    # a vertical orbit near the branch point (the location tolerance of orbits.continuation.reach)
    assert last.period == pytest.approx(point.member.period, abs=1e-5)
    assert last.jacobi_constant == pytest.approx(point.member.jacobi_constant, abs=1e-4)


def test_mirror_branch_reaches_the_vertical_family_of_l5(start):
    # the mirror image (about the xz-plane, time reversed) of the branch near L4 is a branch
    # near L5; continued back it must reach the mirror image of the branch point
    point, orbit, back = start
    mirrored = correct_orbit(MIRROR * orbit.state, orbit.period, MU)
    assert np.linalg.norm(mirrored.state - MIRROR * orbit.state) < 1e-8
    tau = np.append(MIRROR * back[:6], back[6])
    fam = follow_spatial_family(MU, "mirror branch", None, None, count=20, step=0.02,
                                start=(mirrored, arclength.tangent(mirrored, False, tau)), known={
                                    "vertical of L4": [(point.member.state, point.member.period)],
                                    "vertical of L5": [(MIRROR * point.member.state,
                                                        point.member.period)]})
    assert fam.stop_kind == "reached_family" and fam.reached_family == "vertical of L5"
    last = fam.members[-1]
    assert closure(last.state, last.period) < 1e-10
    assert np.linalg.norm(last.state - MIRROR * point.member.state) < 1e-3  # the same phase
    assert orbit_distance(last.state, last.period, MIRROR * point.member.state,
                          point.member.period, MU).error < 1e-4
    assert all(m.state[1] < 0.0 for m in fam.members)  # L5's side throughout


def test_turning_point_of_the_jacobi_constant_at_the_pitchfork(start):
    # the two halves of the branch are images of each other under z -> -z, which keeps C:
    # C is even about the branch point, so it turns there
    point, orbit, back = start
    fam = follow_spatial_family(MU, "branch", None, None, count=20, step=0.02,
                                start=(orbit, back), stop_at=("turning",), reach_family=False)
    assert fam.stop_kind == "turning"
    c = [reference.jacobi_constant(m.state, MU) for m in fam.members]
    assert c[-2] < c[-3] and c[-2] < c[-1]  # a minimum, from the reference Jacobi constant
    assert c[-2] == pytest.approx(point.member.jacobi_constant, abs=2e-3)


def test_collision_stop():
    # the vertical orbits grow towards the Moon (distance 1 from L4): a collision radius of
    # 0.97 is crossed after a few members
    state, period = vertical_seed(MU, 0.05)
    fam = follow_spatial_family(MU, "vertical", state, period, count=40, step=0.05,
                                collision_radius=0.97)
    assert fam.stop_kind == "collision" and len(fam.members) < 40

    def nearest(m):
        times = np.linspace(0.0, m.period, 2001)
        traj = reference.flow(m.state, m.period, MU, times=times, rtol=1e-12, atol=1e-13)
        moon = np.linalg.norm(traj[:, :3] - [1.0 - MU, 0.0, 0.0], axis=1)
        earth = np.linalg.norm(traj[:, :3] - [-MU, 0.0, 0.0], axis=1)
        return min(moon.min(), earth.min())
    assert nearest(fam.members[-1]) < 0.97 < nearest(fam.members[-2])


@pytest.mark.slow
def test_branch_of_the_vertical_family_reaches_an_xz_symmetric_family(vertical):
    k = [i for i, b in enumerate(vertical.bifurcations) if b.q == 1][0]
    fam = switch_branch(vertical, k, step=0.02, count=700)
    assert fam.stop_kind == "reached_family" and "xz-plane" in fam.reached_family
    last = fam.members[-1]
    assert closure(last.state, last.period) < 1e-10
    # symmetric about the xz-plane: it crosses y = 0 with vx = vz = 0, checked with scipy
    assert image_distance(last.state, last.period, MU, "xz-plane").distance < 1e-8
    mirrored = MIRROR * last.state
    assert orbit_distance(mirrored, last.period, last.state, last.period, MU).distance < 1e-8
    # no other symmetry: not planar, not z-symmetric, not symmetric about the x-axis
    assert image_distance(last.state, last.period, MU, "z").distance > 0.1
    assert image_distance(last.state, last.period, MU, "x-axis").distance > 0.1
    for m in fam.members[1:-1:40]:
        assert closure(m.state, m.period) < 1e-10
        assert image_distance(m.state, m.period, MU, "xz-plane").distance > 1e-3
