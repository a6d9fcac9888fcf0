"""Spatial L4 families: 6x6 stability, spatial correction, continuation, bifurcations, branch
switching, CSV/JSON.

Independent references: the hand-written CR3BP field of ``tests/reference/cr3bp.py`` integrated
by scipy (closures and finite-difference monodromies, whose eigenvalues give the indices by
``nu = (l + 1/l) / 2`` without the trace formula under test), symplectic matrices built with
known multipliers, the linear L4 frequencies (Szebehely's quartic) and the values of an
independent symmetric-shooting continuation of the vertical and short families, supplied with
the specification of the spatial families.
"""

import json
import math

import numpy as np
import pytest
from scipy.linalg import expm

from reference import cr3bp as reference
from orbits.continuation.family import bifurcations_csv_text, family_csv_text, CSV_COLUMNS
from orbits.continuation.branches import switch_branch
from orbits.continuation.follow import follow_spatial_family
from orbits.continuation.seed import planar_seed, vertical_seed
from orbits.periodic import correct_orbit
from orbits.periodic.spatial_stability import index_pair, spatial_stability
from orbits.periodic.symmetric import symmetry_error
from orbits.plumbing.errors import InputError

MU = 0.012150585609624


def fd_monodromy(state, period, mu, h=1e-6):
    """Central finite differences of the scipy flow of the reference field."""
    cols = []
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        plus = reference.flow(state + e, period, mu, rtol=1e-13, atol=1e-14)
        minus = reference.flow(state - e, period, mu, rtol=1e-13, atol=1e-14)
        cols.append((plus - minus) / (2 * h))
    return np.array(cols).T


def eigen_indices(monodromy):
    """Nontrivial indices from eigenvalues: drop the two closest to 1, pair the rest."""
    lam = np.linalg.eigvals(monodromy)
    lam = lam[np.argsort(np.abs(lam - 1.0))][2:]
    s = np.sort(((lam + 1.0 / lam) / 2.0).real)
    return np.array([s[0], s[2]])  # each index appears twice (l and 1/l)


def closure(state, period, mu):
    end = reference.flow(state, period, mu, rtol=1e-13, atol=1e-14)
    return np.linalg.norm(end - state) / np.linalg.norm(state - reference.l4(mu, spatial=True))


# ---- stability -----------------------------------------------------------------------------

def symplectic_with(blocks, seed=1):
    """A 6x6 symplectic matrix with the given 2x2 symplectic blocks (in (q_k, p_k) pairs),
    conjugated by a random symplectic matrix exp(J S)."""
    m = np.zeros((6, 6))
    for k, b in enumerate(blocks):
        idx = [k, k + 3]
        m[np.ix_(idx, idx)] = b
    rng = np.random.default_rng(seed)
    sym = rng.normal(size=(6, 6)) * 0.3
    j = np.block([[np.zeros((3, 3)), np.eye(3)], [-np.eye(3), np.zeros((3, 3))]])
    p = expm(j @ (sym + sym.T))
    return p @ m @ np.linalg.inv(p)


def rotation(theta):
    return np.array([[math.cos(theta), math.sin(theta)], [-math.sin(theta), math.cos(theta)]])


def test_indices_of_a_built_symplectic_matrix():
    m = symplectic_with([[[1.0, 0.7], [0.0, 1.0]], rotation(1.1), np.diag([3.0, 1 / 3.0])])
    st = spatial_stability(m)
    assert st.indices == pytest.approx(sorted([math.cos(1.1), (3 + 1 / 3) / 2]), abs=1e-10)
    assert not st.complex_quadruplet and not st.stable
    lam = sorted(abs(st.multipliers))
    assert lam == pytest.approx([1 / 3, 1, 1, 3], abs=1e-9)


def test_complex_quadruplet():
    # l = r e^{i a}: the index pair is (l + 1/l)/2 and its conjugate
    r, a = 1.3, 0.8
    lam = r * np.exp(1j * a)
    nu = (lam + 1 / lam) / 2
    s1, s2 = 2 * nu, 2 * np.conj(nu)
    trace = 2 + (s1 + s2).real
    second = (3 + 2 * (s1 + s2) + s1 * s2).real
    values, imag = index_pair(trace, second)
    assert values == pytest.approx([nu.real] * 2, abs=1e-12)
    assert imag == pytest.approx(abs(nu.imag), abs=1e-12)


def test_vertical_orbit_indices_against_finite_difference_monodromy():
    state, period = vertical_seed(MU, 0.3)
    orbit = correct_orbit(state, period, MU, symmetry="z")
    reference_indices = eigen_indices(fd_monodromy(orbit.state, orbit.period, MU))
    assert orbit.stability.indices == pytest.approx(reference_indices, abs=1e-6)
    general = correct_orbit(state, period, MU)
    assert general.stability.indices == pytest.approx(reference_indices, abs=1e-6)
    assert closure(orbit.state, orbit.period, MU) < 1e-10
    assert closure(general.state, general.period, MU) < 1e-10


def test_planar_orbit_splits_into_in_plane_and_out_of_plane_blocks():
    state, period = planar_seed(MU, "short", 0.05)
    orbit = correct_orbit(state, period, MU)
    st = orbit.stability
    planar = np.array(orbit.state)[[0, 1, 3, 4]]
    _, stm4 = reference.flow(planar, orbit.period, MU, stm=True, rtol=1e-13, atol=1e-14)
    stm6 = fd_monodromy(orbit.state, orbit.period, MU)
    assert st.in_plane_index == pytest.approx((np.trace(stm4) - 2) / 2, abs=1e-8)
    assert st.out_of_plane_index == pytest.approx((stm6[2, 2] + stm6[5, 5]) / 2, abs=1e-6)
    assert sorted(st.out_of_plane_content) == pytest.approx([0.0, 1.0], abs=1e-9)


@pytest.mark.parametrize("family", ["long", "short"])
def test_linear_limit_out_of_plane_pair(family):
    # vertical frequency 1: the out-of-plane pair of a small planar orbit of period T is
    # exp(+-i T), so its index tends to cos(T) = cos(2 pi / w)
    w_long, w_short = reference.l4_frequencies(MU)
    w = w_long if family == "long" else w_short
    state, period = planar_seed(MU, family, 0.002)
    st = correct_orbit(state, period, MU).stability
    assert st.out_of_plane_index == pytest.approx(math.cos(2 * math.pi / w), abs=2e-4)


def test_linear_limit_of_the_vertical_orbit():
    # near L4 the in-plane pairs of a vertical orbit of period ~2 pi are exp(+-2 pi i w)
    w_long, w_short = reference.l4_frequencies(MU)
    state, period = vertical_seed(MU, 0.01)
    st = correct_orbit(state, period, MU, symmetry="z").stability
    expected = sorted([math.cos(2 * math.pi * w_long), math.cos(2 * math.pi * w_short)])
    assert st.indices == pytest.approx(expected, abs=5e-4)


def test_bad_monodromy_shape():
    with pytest.raises(InputError, match="6x6"):
        spatial_stability(np.eye(4))


# ---- the vertical family --------------------------------------------------------------------

@pytest.fixture(scope="module")
def vertical_family():
    state, period = vertical_seed(MU, 0.05)
    return follow_spatial_family(MU, "vertical", state, period, count=70, step=0.05)


def interpolate(fam, z, field):
    zs, vals = fam.column("z_amplitude"), np.array([getattr(m, field) if field != "nu"
                                                    else m.indices[1] for m in fam.members])
    k = int(np.argmax(zs > z))
    return np.interp(z, zs[k - 1:k + 1], vals[k - 1:k + 1])


def test_vertical_family_matches_the_shooting_values(vertical_family):
    fam = vertical_family
    # the independent symmetric shooting (z-amplitude = max |z|): period 6.29970 at
    # z-amplitude 0.95, index 0.99850 at 0.85 and 1.00089 at 0.90.  This package gives
    # 6.299667, 0.998484, 1.000867, all 2-3e-5 below; the source does not say how its
    # amplitude is defined or rounded, so 5e-5 (five digits) is what the comparison can support.
    assert interpolate(fam, 0.95, "period") == pytest.approx(6.29970, abs=5e-5)
    assert interpolate(fam, 0.85, "nu") == pytest.approx(0.99850, abs=5e-5)
    assert interpolate(fam, 0.90, "nu") == pytest.approx(1.00089, abs=5e-5)
    # linear limit: T -> 2 pi with T - 2 pi quadratic in the amplitude.  (The shooting source
    # quotes 6.28322 at z-amplitude 0.01; that is this package's period at 0.05, and the
    # quadratic law below puts the period at 0.01 25 times closer to 2 pi.)
    small, large = (correct_orbit(*vertical_seed(MU, z), MU, symmetry="z")
                    for z in (0.01, 0.05))
    ratio = (large.period - 2 * math.pi) / (small.period - 2 * math.pi)
    assert ratio == pytest.approx(25.0, rel=0.01)


def test_vertical_members_are_periodic(vertical_family):
    for m in vertical_family.members[::10]:
        assert closure(m.state, m.period, MU) < 1e-10
        assert symmetry_error(m.state, m.period, MU) < 1e-10


def test_vertical_branch_point_located(vertical_family):
    points = [b for b in vertical_family.bifurcations if b.kind == "branch point"]
    assert len(points) == 1
    b = points[0]
    assert 0.85 < b.member.z_amplitude < 0.90
    assert b.bracket < 1e-10
    assert b.member.indices[b.component] == pytest.approx(1.0, abs=1e-7)
    # independent check: members on either side have the pair on / off the unit circle
    before = vertical_family.members[b.index_before - 1]
    after = vertical_family.members[b.index_before]
    assert eigen_indices(fd_monodromy(before.state, before.period, MU))[1] < 1.0
    assert eigen_indices(fd_monodromy(after.state, after.period, MU))[1] > 1.0
    # the family goes on through it
    assert max(m.z_amplitude for m in vertical_family.members[b.index_before:]) > 0.95


def test_known_crossing_of_a_quarter_resonance(vertical_family):
    # the lower index crosses 0 (multipliers +-i, theta/2pi = 1/4): the finite-difference
    # monodromy of the located orbit must have eigenvalues at +-i
    res = [b for b in vertical_family.bifurcations if (b.p, b.q) == (1, 4)]
    assert res and res[0].bracket < 1e-10
    m = res[0].member
    lam = np.linalg.eigvals(fd_monodromy(m.state, m.period, MU))
    assert np.min(np.abs(lam - 1j)) < 1e-6 and np.min(np.abs(lam + 1j)) < 1e-6


def test_branch_switching_lands_on_a_different_orbit(vertical_family):
    k = [i for i, b in enumerate(vertical_family.bifurcations) if b.q == 1][0]
    branch = switch_branch(vertical_family, k, step=0.02, count=6)
    b = vertical_family.bifurcations[k].member
    for m in branch.members[1:]:
        assert closure(m.state, m.period, MU) < 1e-10
        # breaks the z-symmetry that every vertical orbit has
        assert symmetry_error(m.state, m.period, MU) > 1e-3
    last = branch.members[-1]
    # a vertical orbit at the same Jacobi constant is a different orbit (other period)
    same_c = correct_orbit(b.state, b.period, MU, jacobi_constant=last.jacobi_constant,
                           symmetry="z")
    assert abs(same_c.period - last.period) > 1e-4 or \
        symmetry_error(last.state, last.period, MU) > 1e-2


# ---- planar families in 3-D ------------------------------------------------------------------

def test_short_family_out_of_plane_index_and_resonance_stop():
    state, period = planar_seed(MU, "short", 0.01)
    fam = follow_spatial_family(MU, "short", state, period, count=200, step=0.05,
                                stop_at=("resonance",))
    assert fam.stop_kind == "resonance" and fam.stop_event == "resonance 1/3"
    out = fam.column("out_of_plane_index")
    # the independent shooting's value: near 0.956 up to the 1/3 resonance
    assert np.all(np.abs(out - 0.956) < 0.005)
    last = fam.members[-1]
    assert last.in_plane_index == pytest.approx(-0.5, abs=1e-9)
    assert np.all(fam.column("z_amplitude") < 1e-15)  # stays in the plane


def test_long_family_out_of_plane_index():
    state, period = planar_seed(MU, "long", 0.01)
    fam = follow_spatial_family(MU, "long", state, period, count=60, step=0.05,
                                max_distance=0.69)
    assert fam.stop_kind == "max_distance"
    out = fam.column("out_of_plane_index")
    assert out[0] == pytest.approx(-0.605, abs=0.01)
    d = fam.column("max_distance")
    assert np.interp(0.69, d, out) == pytest.approx(-0.914, abs=0.01)
    for m in fam.members[::15]:
        assert closure(m.state, m.period, MU) < 1e-10


# ---- stops, output, input -------------------------------------------------------------------

def test_count_and_jacobi_range_stops():
    state, period = vertical_seed(MU, 0.05)
    fam = follow_spatial_family(MU, "vertical", state, period, count=3)
    assert fam.stop_kind == "count" and len(fam.members) == 3
    c0 = fam.members[0].jacobi_constant
    fam = follow_spatial_family(MU, "vertical", state, period, count=50,
                                jacobi_range=(c0 - 0.05, c0 + 1.0))
    assert fam.stop_kind == "jacobi_range"
    assert fam.members[-1].jacobi_constant < c0 - 0.05 <= fam.members[-2].jacobi_constant


def test_bifurcation_stop(vertical_family):
    state, period = vertical_seed(MU, 0.05)
    fam = follow_spatial_family(MU, "vertical", state, period, count=70, step=0.05,
                                stop_at=("bifurcation",))
    assert fam.stop_kind == "bifurcation" and fam.stop_event == "branch-point"


def test_csv_and_json_layout(vertical_family):
    text = family_csv_text(vertical_family)
    lines = [line for line in text.splitlines() if not line.startswith("#")]
    assert lines[0].split(",")[:8] == ["x", "y", "z", "vx", "vy", "vz", "jacobi_constant",
                                       "period"]
    assert len(lines) == len(vertical_family.members) + 1
    row = dict(zip(CSV_COLUMNS, lines[1].split(",")))
    assert float(row["z"]) == vertical_family.members[0].state[2]
    bif_text = bifurcations_csv_text(vertical_family)
    assert "branch point" in bif_text and "resonance 1/4" in bif_text
    payload = json.loads(json.dumps(vertical_family.to_dict(), allow_nan=False))
    assert payload["bifurcations"][0]["kind"] in ("branch point", "resonance 1/4")


def test_bad_input():
    state, period = vertical_seed(MU, 0.05)
    with pytest.raises(InputError, match="stop_at"):
        follow_spatial_family(MU, "vertical", state, period, stop_at=("nonsense",))
    with pytest.raises(InputError, match="jacobi_range"):
        follow_spatial_family(MU, "vertical", state, period, jacobi_range=(3.0, 2.0))
