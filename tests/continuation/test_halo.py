"""The xz-plane-symmetric family through the axial family's pitchfork reaches the plane at the
L1 Lyapunov orbit where the L1 halo family branches off (Earth-Moon).

Independent references: the hand-written CR3BP field of ``tests/reference/cr3bp.py`` integrated
by scipy's DOP853 at rtol 1e-13 (closure, reversibility, the in-plane finite-difference
monodromy), the out-of-plane variational equation z'' = -((1-mu)/r1^3 + mu/r2^3) z written out
here, and L1 from Szebehely's quintic for gamma = 1 - mu - x_L1 (solved by numpy.roots, not by
the package's bracketing).  The step check is tested on hand-made index sequences.
"""

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from reference import cr3bp as reference
from orbits.model import cr3bp
from orbits.continuation.axial import follow_reversible_family
from orbits.continuation import events
from orbits.continuation.events import MAX_INDEX_CHANGE

MU = 0.012150585609624
# (x, y, z, vx, vy, vz) -> (x, -y, z, -vx, vy, -vz) with t -> -t, and the rotation about the
# x-axis (x, -y, -z, -vx, vy, vz) with t -> -t, written out here
XZ_MIRROR = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
X_AXIS = np.array([1.0, -1.0, -1.0, -1.0, 1.0, 1.0])
# The pitchfork where the axial family ends (regression input: this package's Earth-Moon axial
# run, /work/notes/axial_notes.md); everything below is checked independently of it.
PITCHFORK = np.array([0.92994246, 0.0, 0.28724930, 0.0, 0.08172927, 0.0])
PITCHFORK_PERIOD = 2.1308129036


def l1_quintic(mu):
    """x of L1 from gamma^5 - (3-mu) gamma^4 + (3-2mu) gamma^3 - mu gamma^2 + 2mu gamma - mu = 0
    (gamma the distance of L1 from the secondary; Szebehely 1967, sec. 4.5)."""
    roots = np.roots([1.0, -(3.0 - mu), 3.0 - 2.0 * mu, -mu, 2.0 * mu, -mu])
    gamma = [r.real for r in roots if abs(r.imag) < 1e-12 and 0.0 < r.real < 1.0]
    assert len(gamma) == 1
    return 1.0 - mu - gamma[0]


def planar_with_vertical_stm(t, y):
    """Planar CR3BP (x, y, vx, vy) with the 2x2 STM of the out-of-plane variation."""
    x, yy, vx, vy = y[:4]
    r1, r2 = np.hypot(x + MU, yy), np.hypot(x - 1.0 + MU, yy)
    ax = x + 2.0 * vy - (1.0 - MU) * (x + MU) / r1**3 - MU * (x - 1.0 + MU) / r2**3
    ay = yy - 2.0 * vx - (1.0 - MU) * yy / r1**3 - MU * yy / r2**3
    k = (1.0 - MU) / r1**3 + MU / r2**3
    phi = y[4:].reshape(2, 2)
    return np.concatenate([[vx, vy, ax, ay], (np.array([[0.0, 1.0], [-k, 0.0]]) @ phi).ravel()])


def vertical_index(state, period):
    y0 = np.concatenate([state[[0, 1, 3, 4]], np.eye(2).ravel()])
    sol = solve_ivp(planar_with_vertical_stm, (0.0, period), y0, method="DOP853", rtol=1e-13,
                    atol=1e-14)
    return 0.5 * np.trace(sol.y[4:, -1].reshape(2, 2))


def flow(state, t, times=None):
    return reference.flow(state, t, MU, times=times, rtol=1e-13, atol=1e-14)


@pytest.fixture(scope="module")
def halo():
    return follow_reversible_family(PITCHFORK, PITCHFORK_PERIOD, MU, "xz-plane", count=800,
                                    step=0.05, direction=-1, family="halo")


@pytest.mark.slow
def test_the_family_reaches_a_planar_l1_orbit_with_its_vertical_pair_at_one(halo):
    assert halo.stop_kind == "reached_family"
    assert "L1 halo family" in halo.reached_family
    end = halo.members[-1]
    x0, t = np.asarray(end.state), end.period
    # planar and on the xz-plane's fixed set: y = z = vx = vz = 0 at t = 0
    assert np.max(np.abs(x0[[1, 2, 3, 5]])) < 1e-12
    # a periodic orbit (the in-plane multiplier is ~2400: closure limited by its growth)
    assert np.linalg.norm(flow(x0, t) - x0) < 1e-8
    # symmetric about the xz-plane: perpendicular crossing at T/2, X(-t) = G X(t)
    assert np.max(np.abs(flow(x0, 0.5 * t)[[1, 3, 5]])) < 1e-9
    assert np.allclose(flow(x0, -0.25 * t), XZ_MIRROR * flow(x0, 0.25 * t), atol=1e-8)
    # it encircles L1 once and neither primary (winding numbers of the sampled orbit)
    times = np.linspace(0.0, t, 4001)
    traj = flow(x0, t, times=times)

    def winding(xc):
        angle = np.unwrap(np.arctan2(traj[:, 1], traj[:, 0] - xc))
        return (angle[-1] - angle[0]) / (2.0 * np.pi)
    xl1 = l1_quintic(MU)
    assert abs(abs(winding(xl1)) - 1.0) < 1e-6
    assert abs(winding(-MU)) < 1e-6 and abs(winding(1.0 - MU)) < 1e-6
    assert traj[:, 0].min() < xl1 < traj[:, 0].max()
    # the out-of-plane pair is at +1 (the branch point of the halo family), from the vertical
    # variational equation: a Lyapunov-type orbit, strongly unstable in the plane
    assert vertical_index(x0, t) == pytest.approx(1.0, abs=1e-9)
    cols = []
    for k in (0, 1, 3, 4):  # in-plane finite-difference monodromy (x, y, vx, vy)
        e = np.zeros(6)
        e[k] = 1e-7
        cols.append(((flow(x0 + e, t) - flow(x0 - e, t)) / 2e-7)[[0, 1, 3, 4]])
    in_plane = 0.5 * (np.trace(np.array(cols).T) - 2.0)  # the pair (l, 1/l) plus the two 1s
    assert in_plane > 100.0
    assert end.in_plane_index == pytest.approx(in_plane, rel=1e-3)
    assert reference.jacobi_constant(x0, MU) == pytest.approx(end.jacobi_constant, abs=1e-10)


@pytest.mark.slow
def test_the_family_is_xz_symmetric_not_x_axis_symmetric_near_the_plane(halo):
    # a member a little above the plane: the halo (xz-plane) type, not the axial (x-axis) type
    m = next(m for m in reversed(halo.members) if m.state[2] > 0.02)
    x0, t = np.asarray(m.state), m.period
    assert np.linalg.norm(flow(x0, t) - x0) < 1e-8
    traj = flow(x0, t, times=np.linspace(0.0, t, 4001))
    assert np.min(np.linalg.norm(traj - XZ_MIRROR * x0, axis=1)) < 1e-3  # G X0 on the orbit
    assert np.min(np.linalg.norm(traj - X_AXIS * x0, axis=1)) > 1e-2


def test_collinear_points_against_szebehely_quintic():
    x1 = cr3bp.collinear_points(MU)[0]
    assert x1 == pytest.approx(l1_quintic(MU), abs=1e-12)
    assert x1 == pytest.approx(0.83691513, abs=1e-6)  # Earth-Moon L1 (Szebehely: 0.8369)


def _member(*indices):
    return SimpleNamespace(stability=SimpleNamespace(indices=np.array(indices)))


def test_index_check_holds_an_approach_back_except_at_the_last_step():
    check = events.EventClassifier(4, last_step=1e-4).step_problem
    # 2e-3 from +1 and moving by 1.5e-3 towards it without crossing: more than half the gap
    old, new = _member(-0.3, 0.998), _member(-0.3, 0.9995)
    assert check(old, new, 1e-2) is not None
    assert check(old, new, 5e-5) is None  # the last step the controller tries passes
    # crossing +1 is always allowed (it is located afterwards)
    assert check(old, _member(-0.3, 1.003), 1e-2) is None
    # far from the critical values, MAX_INDEX_CHANGE holds (relative above |index| 2)
    assert check(_member(0.2, 0.7), _member(0.2, 0.7 + 2 * MAX_INDEX_CHANGE), 1e-2) is not None
    assert check(_member(0.2, 100.0), _member(0.2, 104.0), 1e-2) is None
