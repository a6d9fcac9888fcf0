"""Planar L4 families continued in 3-D (z = 0) at small mass ratio: where the short family ends,
and the stability indices of a planar orbit from the blocks of its monodromy.

At Sun-Jupiter and Saturn-Titan the short family has no q <= 4 resonance; it ends where it meets
its mirror image, the L5 short family, at a pitchfork of a family of orbits symmetric about the
x-axis (the in-plane index touches +1 there).  Evidence from outside the code: scipy DOP853 on
the hand-written field and variational equations of tests/reference/cr3bp.py (rtol 1e-13), the
Jacobi constant written out by hand, and symplectic matrices built with known multipliers.
Where a family ends (its Jacobi constant, its last state) has no independent value: those
literals are regression values from this package, labelled so.
"""

import math
import types

import numpy as np
import pytest

from orbits.continuation import arclength, loop
from orbits.continuation.follow import follow_spatial_family
from orbits.continuation.seed import planar_seed
from orbits.periodic.spatial_stability import spatial_stability

from reference import cr3bp as reference

SUN_JUPITER = 9.53881151934512e-4
SATURN_TITAN = 2.366e-4
EARTH_MOON = 0.012150585609624
IN_PLANE, OUT_OF_PLANE = [0, 1, 3, 4], [2, 5]


def scipy_block_indices(state, period, mu):
    """(in-plane, out-of-plane) index of the scipy monodromy: (tr M_xy - 2) / 2, tr M_z / 2,
    and the largest coupling entry."""
    _, m = reference.flow(state, period, mu, stm=True, rtol=1e-13, atol=1e-14)
    coupling = max(np.abs(m[np.ix_(IN_PLANE, OUT_OF_PLANE)]).max(),
                   np.abs(m[np.ix_(OUT_OF_PLANE, IN_PLANE)]).max())
    return (0.5 * (np.trace(m[np.ix_(IN_PLANE, IN_PLANE)]) - 2.0),
            0.5 * np.trace(m[np.ix_(OUT_OF_PLANE, OUT_OF_PLANE)]), coupling)


@pytest.fixture(scope="module")
def sun_jupiter_short():
    state, period = planar_seed(SUN_JUPITER, "short")
    return follow_spatial_family(SUN_JUPITER, "short", state, period, count=300, step=0.05,
                                 stop_at=("resonance",))


def test_short_family_in_3d_ends_at_the_pitchfork_with_its_mirror_image(sun_jupiter_short):
    fam, mu = sun_jupiter_short, SUN_JUPITER
    assert fam.stop_kind == "reached_family"
    assert "L5" in fam.reached_family and "x-axis" in fam.reached_family
    assert "short" in fam.reached_family and fam.stop_event == "pitchfork"
    # the pitchfork is recorded, located on the symmetric family to 1e-10 in arclength
    (fork,) = fam.bifurcations
    assert fork.kind == "pitchfork (x-axis)" and fork.bracket < 1e-10
    last = fam.members[-1]
    assert fork.member.jacobi_constant == last.jacobi_constant
    # no loop through the L5 family: the 3-D run ends where the planar run does, far short of
    # the count of 300 a run past the pitchfork (L4 -> L5 -> L4) would reach
    assert len(fam.members) < 80
    # the Jacobi constant falls all along the family (hand formula) and is least at the end
    jacobi = [reference.jacobi_constant(m.state, mu) for m in fam.members]
    assert np.all(np.diff(jacobi) < 0.0)
    assert jacobi[-1] == pytest.approx(last.jacobi_constant, abs=1e-12)
    # the last orbit starts on the x-axis moving perpendicular to it (y = vx = 0) and is back
    # there at T/2 (scipy): symmetric about the x-axis
    x, y, z, vx, vy, vz = last.state
    assert abs(y) < 1e-12 and abs(vx) < 1e-12 and abs(z) < 1e-12 and abs(vz) < 1e-12
    half = reference.flow(last.state, 0.5 * last.period, mu, rtol=1e-13, atol=1e-14)
    assert abs(half[1]) < 1e-8 and abs(half[3]) < 1e-8
    # regression values from this package, not an independent reference: aphelion and
    # perihelion of the last orbit (e = 0.92, a = 1)
    assert round(x, 3) == -1.917 and round(half[0], 2) == -0.08
    # the in-plane multipliers sit on +1 there (scipy monodromy), the out-of-plane ones near it
    nu_in, nu_out, coupling = scipy_block_indices(last.state, last.period, mu)
    assert coupling < 1e-12
    assert nu_in == pytest.approx(1.0, abs=1e-9)
    assert last.in_plane_index == pytest.approx(nu_in, abs=1e-9)
    assert last.out_of_plane_index == pytest.approx(nu_out, abs=1e-9)
    # the two lie 4e-7 apart, too close for the quadratic in the traces of the whole monodromy
    assert 1.0 - nu_out > 1e-7
    # regression value from this package, not an independent reference (the planar follower's
    # turning point, located on the branch, is 8.6e-6 below): where the family ends
    assert last.jacobi_constant == pytest.approx(1.794930615, abs=1e-8)


def test_decoupled_indices_against_the_scipy_monodromy(sun_jupiter_short):
    # two members near the end, where both indices are within 1e-3 of 1 (too close for the
    # quadratic in the traces of the whole monodromy to split them): the code's indices
    # against scipy's blocks
    mu = SUN_JUPITER
    for m in sun_jupiter_short.members[-3:-1]:
        nu_in, nu_out, _ = scipy_block_indices(m.state, m.period, mu)
        assert 0.999 < nu_in < 1.0 and 0.999 < nu_out < 1.0
        assert m.in_plane_index == pytest.approx(nu_in, abs=1e-9)
        assert m.out_of_plane_index == pytest.approx(nu_out, abs=1e-9)
        assert list(m.indices) == sorted([m.in_plane_index, m.out_of_plane_index])


def rotation(theta):
    return np.array([[math.cos(theta), math.sin(theta)], [-math.sin(theta), math.cos(theta)]])


def test_decoupled_indices_of_a_built_planar_monodromy():
    # in-plane block: the trivial Jordan block at 1 (flow and family) and a rotation by
    # theta_1; z block: a rotation by theta_2; indices cos(theta) to rounding, though they
    # are 1e-7 apart and 4e-7 from 1
    t1, t2 = math.acos(1.0 - 4e-7), math.acos(1.0 - 5e-7)
    m = np.zeros((6, 6))
    block = np.zeros((4, 4))
    block[:2, :2] = [[1.0, 0.3], [0.0, 1.0]]
    block[2:, 2:] = rotation(t1)
    mix = np.array([[1.0, 0.2, 0.0, 0.1], [0.0, 1.0, 0.3, 0.0], [0.5, 0.0, 1.0, 0.0],
                    [0.0, 0.0, 0.0, 1.0]])  # a non-orthogonal change of basis in the plane
    m[np.ix_(IN_PLANE, IN_PLANE)] = mix @ block @ np.linalg.inv(mix)
    m[np.ix_(OUT_OF_PLANE, OUT_OF_PLANE)] = rotation(t2)
    st = spatial_stability(m)
    assert st.in_plane_index == pytest.approx(1.0 - 4e-7, abs=1e-14)
    assert st.out_of_plane_index == pytest.approx(1.0 - 5e-7, abs=1e-14)
    assert list(st.indices) == pytest.approx([1.0 - 5e-7, 1.0 - 4e-7], abs=1e-14)
    assert list(st.out_of_plane_content) == [1.0, 0.0] and not st.complex_quadruplet


def fake(indices, state):
    return types.SimpleNamespace(stability=types.SimpleNamespace(indices=np.array(indices)),
                                 state=np.array(state, float), period=1.0)


def test_location_refuses_a_trial_that_leaves_the_family():
    # component 0 crosses -1 on the step; a trial whose other index (component 1) jumps above
    # +1, or which lands farther than twice the step away, is not on the family followed
    old = fake([-0.9, 0.99], [1.0, 0, 0, 0, 0, 0])
    new = fake([-1.1, 0.995], [1.1, 0, 0, 0, 0, 0])
    refuse = loop.off_family(old, new, 0.1, 0)
    assert not refuse(fake([-1.0, 0.999], [1.05, 0, 0, 0, 0, 0]))
    assert refuse(fake([-1.0, 1.0001], [1.05, 0, 0, 0, 0, 0]))
    assert refuse(fake([-1.0, 0.999], [1.5, 0, 0, 0, 0, 0]))
    # arclength.locate ends the search at the first refused trial with the bracket reached
    calls = []

    def step_to(s):
        calls.append(s)
        return fake([-0.9 - 2.0 * s, 1.0001], [1.0 + s, 0, 0, 0, 0, 0])
    located, s, bracket = arclength.locate(old, new, 0.1, lambda o: o.stability.indices[0] + 1.0,
                                     step_to, refuse=refuse)
    assert len(calls) == 1 and bracket == pytest.approx(0.1)
    assert located is old or located is new


def test_planar_family_watched_for_reached_family_does_not_stop_on_z_noise():
    # every planar member is z-symmetric up to rounding (z ~ 1e-23): the 'z' defect flips sign
    # from member to member, which must not read as "reaches a planar family"
    state, period = planar_seed(EARTH_MOON, "short")
    fam = follow_spatial_family(EARTH_MOON, "short", state, period, count=8, step=0.05,
                                reach_family=True)
    assert fam.stop_kind == "count" and len(fam.members) == 8


def test_saturn_titan_short_family_in_3d_ends_at_the_pitchfork():
    mu = SATURN_TITAN
    state, period = planar_seed(mu, "short")
    fam = follow_spatial_family(mu, "short", state, period, count=300, step=0.05,
                                stop_at=("resonance",))
    assert fam.stop_kind == "reached_family" and "L5" in fam.reached_family
    assert len(fam.members) < 80 and fam.bifurcations[-1].bracket < 1e-10
    last = fam.members[-1]
    nu_in, nu_out, _ = scipy_block_indices(last.state, last.period, mu)
    # (the lower bound on nu_out is a regression bound from this package's orbit)
    assert nu_in == pytest.approx(1.0, abs=1e-9) and 0.9999999 < nu_out < 1.0
    assert last.out_of_plane_index == pytest.approx(nu_out, abs=1e-9)
    half = reference.flow(last.state, 0.5 * last.period, mu, rtol=1e-13, atol=1e-14)
    assert abs(half[1]) < 1e-8 and abs(half[3]) < 1e-8
    # regression value from this package, not an independent reference: C at the pitchfork
    assert last.jacobi_constant == pytest.approx(1.795135769, abs=1e-8)


@pytest.mark.slow
def test_earth_moon_long_family_past_its_resonances_ends_at_a_located_fold():
    # with only +-1 watched, the Earth-Moon long family runs past 1/4 and 1/3 to a turning
    # point of the Jacobi constant at an orbit that is not symmetric: a fold, where the
    # in-plane multipliers must meet +1 (scipy monodromy) and C is extremal (hand formula)
    mu = EARTH_MOON
    state, period = planar_seed(mu, "long")
    fam = follow_spatial_family(mu, "long", state, period, count=300, step=0.05,
                                max_resonance_order=2)
    assert fam.stop_kind == "turning" and fam.stop_event == "fold"
    assert "bracket" in fam.stop_reason and not fam.reached_family
    last = fam.members[-1]
    nu_in, nu_out, _ = scipy_block_indices(last.state, last.period, mu)
    assert nu_in == pytest.approx(1.0, abs=1e-7) and abs(nu_out) < 0.9
    jacobi = [reference.jacobi_constant(m.state, mu) for m in fam.members]
    assert max(jacobi[-6:]) == pytest.approx(jacobi[-1], abs=1e-9)  # C rises to the fold
    # regression value from this package, not an independent reference: where it turns
    assert last.jacobi_constant == pytest.approx(2.99796103, abs=1e-7)
