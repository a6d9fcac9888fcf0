"""Relations of several master modes (invariant manifolds of dimension 2m) and the reduced
m-DOF equations, checked against the one-master engine and the exact CR3BP field."""

import math

import numpy as np
import pytest

from orbits.model import cr3bp
from orbits.plumbing.errors import InputError, NumericalFailure
from orbits.series.expansion import force_expansion
from orbits.series.relations import build_relations
from orbits.series.torus_relations import (MasterSet, build_torus_relations, check_modes,
                                           relations_state)
from reference import EARTH_MOON
from reference import cr3bp as ref
from reference.l4_expansion import force_coefficients

DIMENSION = {"long": 2, "short": 2, "vertical": 3}


@pytest.mark.parametrize("family", ["long", "short", "vertical"])
def test_one_master_reproduces_the_circle_engine(family):
    # the same relations by another route (monomials of (z, conj z) instead of samples on
    # the circle): equal to rounding, coefficient by coefficient, slaves and g
    n = 12
    ex = force_expansion(EARTH_MOON, n, "tangential", DIMENSION[family])
    old = build_relations(ex, family, n)
    new = build_torus_relations(ex, [family], n)
    basis = new.basis
    g_new = (new.linear.p @ new.field)[1]
    for deg in range(2, n + 1):
        for p in range(deg + 1):
            i = basis.index((p, deg - p))
            scale_s = np.max(np.abs(old.slaves_complex[:, deg]))
            scale_g = np.max(np.abs(old.reduced.coefficients[deg])) or 1.0
            assert np.max(np.abs(new.slaves[:, i] - old.slaves_complex[:, deg, p])) \
                <= 1e-11 * scale_s
            assert abs(g_new[i] - old.reduced.coefficients[deg, p]) <= 1e-11 * scale_g
    # and in monomials of (u, u'), as the paper writes them
    mono = new.slaves_in_state()
    for deg in range(1, n + 1):
        for j in range(deg + 1):
            i = basis.index((deg - j, j))
            assert np.allclose(mono[:, i], old.slaves[:, deg - j, j], rtol=1e-9,
                               atol=1e-12 * np.max(np.abs(old.slaves[:, deg - j, j]) + 1e-300))
    red_new = new.reduced_coefficients()
    (name, red), = red_new.items()
    for key, value in old.reduced_coefficients().items():
        assert red.get(key, 0.0) == pytest.approx(value, rel=1e-9, abs=1e-12)


def test_two_planar_masters_are_the_planar_problem():
    # no slave: the reduced equations are the equations of motion, the linear part
    # xi'' = 2 eta' - k1 xi, eta'' = -2 xi' - k2 eta and the forces of the sympy reference
    ex = force_expansion(EARTH_MOON, 3, "tangential", 2)
    rel = build_torus_relations(ex, ["long", "short"], 3)
    assert rel.masters.slave_coordinates == () and rel.slaves.shape[0] == 0
    red = rel.reduced_coefficients()
    k1, k2 = ex.stiffnesses
    # exponents over (xi, eta, xi', eta')
    assert red["xi"][(0, 0, 0, 1)] == pytest.approx(2.0, abs=1e-13)
    assert red["xi"][(1, 0, 0, 0)] == pytest.approx(-k1, abs=1e-13)
    assert red["eta"][(0, 0, 1, 0)] == pytest.approx(-2.0, abs=1e-13)
    assert red["eta"][(0, 1, 0, 0)] == pytest.approx(-k2, abs=1e-13)
    forces = force_coefficients(EARTH_MOON, "tangential", 3)
    assert float(forces["k1"]) == pytest.approx(k1, rel=1e-13)
    count = 0
    for name, coordinate in (("n1", "xi"), ("n2", "eta")):
        for (i, j, _), c in forces[name].items():
            got = red[coordinate].get((i, j, 0, 0), 0.0)
            assert got == pytest.approx(float(c), rel=1e-11, abs=1e-13)
            count += 1
    assert count == 14   # degrees 2 and 3 of two forces
    # nothing depends on the velocities beyond the Coriolis terms (to the rounding of the
    # change to modal coordinates and back, measured 3e-13 of the largest coefficient)
    for row in red.values():
        top = max(abs(v) for v in row.values())
        assert all(abs(v) < 1e-11 * top for e, v in row.items() if e[2] + e[3] and sum(e) > 1)


def test_three_masters_have_no_slave():
    ex = force_expansion(EARTH_MOON, 3, "tangential", 3)
    rel = build_torus_relations(ex, ["long", "short", "vertical"], 3)
    assert rel.slaves.shape[0] == 0
    assert rel.masters.master_names == ("xi", "eta", "zeta", "xi'", "eta'", "zeta'")


def _principal_field(x, mu):
    """(q', q'') of principal-axis states from the reference's synodic field."""
    d = len(x) // 2
    syn = cr3bp.principal_transform(np.asarray(x), mu, "tangential", inverse=True)
    f = ref.field(0.0, syn, mu)
    rot = np.eye(d)
    rot[:2, :2] = cr3bp.principal_frame(mu, "tangential")[0]
    return np.concatenate([f[:d] @ rot, f[d:] @ rot])


def _invariance_defect(rel, mu, zeta):
    """The slaves' rate from the manifold (chain rule along the exact master flow) against
    the exact field's slave rate, at the point of modal coordinates zeta."""
    x = relations_state(rel, zeta)
    f = _principal_field(x, mu)
    mi, si = rel.masters.state_indices, rel.masters.slave_indices
    zeta_dot = rel.linear.p_inv @ f[mi]
    # d S / d zeta by complex-step-free central differences on the polynomial (exact here:
    # the relations are polynomials, evaluated in complex arithmetic)
    h = 1e-7 * np.max(np.abs(zeta))
    rate = np.zeros(len(si))
    for v in range(len(zeta)):
        e = np.zeros(len(zeta), dtype=complex)
        e[v] = h
        ds = (rel.basis.evaluate(rel.slaves, zeta + e) - rel.basis.evaluate(rel.slaves,
                                                                                zeta - e)) / (2 * h)
        lin = rel.linear.l @ rel.linear.p[:, v]
        rate = rate + ((ds + lin) * zeta_dot[v]).real
    return np.max(np.abs(rate - f[si]))


@pytest.mark.parametrize("modes", [("long", "vertical"), ("vertical", "short")])
def test_two_master_manifold_is_invariant_under_the_exact_flow(modes):
    # the defect of an order-N manifold is O(|zeta|^(N+1)): halving the point divides it by
    # about 2^(N+1) = 64 at N = 5
    n = 5
    mu = EARTH_MOON
    ex = force_expansion(mu, n, "tangential", 3)
    rel = build_torus_relations(ex, modes, n)
    m = len(modes)
    rng = np.random.default_rng(3)
    ratios = []
    for _ in range(3):
        z = 0.04 * np.exp(1j * rng.uniform(0, 2 * np.pi, m)) * rng.uniform(0.5, 1.0, m)
        zeta = np.concatenate([z, np.conj(z)])
        big, small = _invariance_defect(rel, mu, zeta), _invariance_defect(rel, mu, zeta / 2)
        assert big < 1e-6
        ratios.append(big / small)
    assert 30.0 < np.median(ratios) < 130.0


def test_the_slaves_are_even_in_the_vertical_mode():
    ex = force_expansion(EARTH_MOON, 6, "tangential", 3)
    rel = build_torus_relations(ex, ["long", "vertical"], 6)
    odd = rel.masters.parity(rel.basis.exponents) == 1
    assert np.all(rel.slaves[:, odd] == 0.0)
    assert np.any(rel.slaves[:, ~odd] != 0.0)


def test_divisors_at_earth_moon():
    # the smallest divisor of {long, vertical} at degree 3 is the 1:3 commensurability of the
    # planar modes, |3 w_long - w_short|, from the closed-form frequencies
    ex = force_expansion(EARTH_MOON, 3, "tangential", 3)
    rel = build_torus_relations(ex, ["long", "vertical"], 3)
    w_long, w_short = ref.l4_frequencies(EARTH_MOON)
    smallest = rel.divisors[0]
    assert smallest.stage == "relations" and smallest.mode == "short"
    assert smallest.harmonic == (3, 0)
    assert smallest.value == pytest.approx(abs(3 * w_long - w_short), rel=1e-12)
    assert smallest.resonance_order == 4
    assert any("3 w_long - w_short" in w for w in rel.warnings)
    # every divisor is |k.w - w_short| for a harmonic met
    w = np.array([w_long, 1.0])
    for d in rel.divisors:
        assert d.value == pytest.approx(abs(np.dot(d.harmonic, w) - w_short), abs=1e-12)


def test_refused_at_the_one_to_three_resonance():
    # w_short = 3 w_long where w_long^2 = 1/10, w_short^2 = 9/10: mu (1 - mu) = 4 (9/100) / 27
    mu = 0.5 * (1.0 - math.sqrt(1.0 - 4.0 / 75.0))
    ex = force_expansion(mu, 3, "tangential", 3)
    with pytest.raises(NumericalFailure, match=r"3 w_long - w_short"):
        build_torus_relations(ex, ["long", "vertical"], 3)
    # below degree 3 the resonance is not met
    build_torus_relations(ex, ["long", "vertical"], 2)


@pytest.mark.parametrize("modes, message", [
    ([], "non-empty"), (["long", "long"], "without repeats"), (["lon"], "subset"),
    ("long,long", "without repeats"), ([1], "subset"), (None, "subset")])
def test_bad_modes(modes, message):
    with pytest.raises(InputError, match=message):
        check_modes(modes)


def test_modes_keep_their_order():
    assert check_modes("vertical, long") == ("vertical", "long")
    ms = MasterSet.of(("vertical", "long"))
    assert ms.coordinates == (0, 2) and ms.slave_names == ("eta", "eta'")
    assert ms.others == ("short",)


def test_planar_expansion_refused_for_the_vertical_mode():
    ex = force_expansion(EARTH_MOON, 3, "tangential", 2)
    with pytest.raises(InputError, match="3-D force expansion"):
        build_torus_relations(ex, ["long", "vertical"], 3)
