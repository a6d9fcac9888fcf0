"""Lindstedt-Poincare series in several frequencies: the invariant tori about L4 and their
frequency-amplitude (torsion) coefficients, against the periodic families, the exact field,
the classical closed forms of the fourth-order normal form and a Birkhoff normalisation."""

import math

import numpy as np
import pytest

from orbits.model import cr3bp
from orbits.series.expansion import force_expansion
from orbits.series.models import build_model
from orbits.series.torus_lindstedt import torus_lindstedt
from orbits.series.torus_relations import build_torus_relations
from reference import EARTH_MOON
from reference import cr3bp as ref
from reference.birkhoff_l4 import deprit_coefficients, normal_form

DIMENSION = {"long": 2, "short": 2, "vertical": 3}


def series(mu, modes, order):
    dim = 3 if "vertical" in modes else 2
    ex = force_expansion(mu, order, "tangential", dim)
    return torus_lindstedt(build_torus_relations(ex, modes, order), order)


@pytest.mark.parametrize("family", ["long", "short", "vertical"])
def test_one_master_is_the_periodic_family(family):
    # the 1-torus is the periodic orbit: frequencies w_2k and states equal to rounding
    # (a regression against the periodic engine, itself checked by integration)
    n = 12
    ts = series(EARTH_MOON, [family], n)
    model = build_model(EARTH_MOON, family, n)
    w = model.series.frequencies
    for row, r in enumerate(ts.frequency_exponents):
        k = 2 * int(r[0])
        assert ts.frequency_coefficients[row, 0] == pytest.approx(w[k], rel=1e-10,
                                                                  abs=1e-13 * w[0])
    eps = 0.05 if family == "vertical" else 0.02
    tau = np.linspace(0.0, 2.0 * np.pi, 9)
    assert np.max(np.abs(ts.principal_state([eps], tau[:, None])
                         - model.principal_state(eps, tau))) < 1e-15


@pytest.mark.parametrize("modes, family", [(("long", "short"), "long"),
                                           (("short", "vertical"), "short"),
                                           (("long", "short", "vertical"), "vertical")])
def test_one_amplitude_zero_gives_the_periodic_family(modes, family):
    # (the periodic model's velocity of the master is w(eps) x'(tau), a product of two
    # truncated series, so the two agree to eps^(N + 1) = 1e-16 at eps = 0.01, N = 7)
    n = 7
    ts = series(EARTH_MOON, modes, n)
    model = build_model(EARTH_MOON, family, n)
    j = modes.index(family)
    eps = np.zeros(len(modes))
    eps[j] = 0.01
    assert ts.frequencies(eps)[j] == pytest.approx(model.series.frequency(0.01), rel=1e-13)
    tau = np.linspace(0.0, 2.0 * np.pi, 5)
    theta = np.zeros((5, len(modes)))
    theta[:, j] = tau
    x = ts.principal_state(eps, theta)
    y = model.principal_state(0.01, tau)
    if x.shape == y.shape:
        assert np.max(np.abs(x - y)) < 1e-15
    else:   # a planar family inside a spatial torus: zeta = zeta' = 0
        planar = [0, 1, 3, 4]
        assert np.max(np.abs(x[:, planar] - y)) < 1e-15
        assert np.max(np.abs(x[:, [2, 5]])) == 0.0


def _exact_rates(x, mu):
    d = x.shape[-1] // 2
    syn = cr3bp.principal_transform(x, mu, "tangential", inverse=True)
    rot = np.eye(d)
    rot[:2, :2] = cr3bp.principal_frame(mu, "tangential")[0]
    f = np.array([ref.field(0.0, s, mu) for s in syn])
    return np.concatenate([f[:, :d] @ rot, f[:, d:] @ rot], axis=-1)


@pytest.mark.parametrize("modes", [("long", "short"), ("long", "vertical"),
                                   ("long", "short", "vertical")])
def test_torus_is_invariant_under_the_exact_field(modes):
    # d/dt along the torus (omega . d/dtheta) against the reference field: O(eps^(N+1)), so
    # halving every amplitude divides the defect by about 2^6 at N = 5
    # (and the linear torus, order 1, misses by O(eps^2): the series gains over 1e3 on it)
    rng = np.random.default_rng(11)
    theta = rng.uniform(0.0, 2.0 * np.pi, (24, len(modes)))
    defects = {}
    for n in (1, 5):
        ts = series(EARTH_MOON, modes, n)
        for eps in (0.04, 0.02):
            amps = np.full(len(modes), eps)
            x = ts.principal_state(amps, theta)
            defects[n, eps] = np.max(np.abs(ts.principal_rates(amps, theta)
                                            - _exact_rates(x, EARTH_MOON)))
    assert defects[5, 0.04] < 1e-3 * defects[1, 0.04]
    assert 3.0 < defects[1, 0.04] / defects[1, 0.02] < 5.0
    assert 35.0 < defects[5, 0.04] / defects[5, 0.02] < 110.0


def test_amplitude_convention():
    # eps_j is the amplitude of cos(theta_j) in xi (planar) or zeta (vertical), to all orders
    ts = series(EARTH_MOON, ("long", "short", "vertical"), 7)
    amps = np.array([0.03, 0.02, 0.04])
    # 9 angles per axis: of the harmonics |k_j| <= 7 only k = e_j has k_j = 1 and the other
    # k_l = 0 modulo 9, so none aliases onto it
    count = 9
    axis = 2.0 * np.pi * np.arange(count) / count
    grid = np.array(np.meshgrid(axis, axis, axis, indexing="ij")).reshape(3, -1).T
    x = ts.principal_state(amps, grid)
    for j, coordinate in enumerate((0, 0, 2)):
        harmonic = np.mean(x[:, coordinate] * np.exp(-1j * grid[:, j])) * 2.0
        assert harmonic.real == pytest.approx(amps[j], rel=1e-13)
        assert abs(harmonic.imag) < 1e-15


def test_state_is_real_and_frequencies_are_real():
    ts = series(EARTH_MOON, ("long", "vertical"), 9)
    basis = ts.basis
    # the conjugate of the a^p b^q coefficient is that of a^q b^p: to rounding (measured
    # 1.5e-15 of the largest coefficient of each degree)
    for n in range(1, ts.order + 1):
        blk = basis.block(n)
        top = np.max(np.abs(ts.state[:, blk]))
        assert np.max(np.abs(basis.conj_swap(ts.state)[:, blk] - ts.state[:, blk])) < 1e-14 * top
    assert ts.frequency_residual < 1e-12


def test_deprit_determinant_vanishes_at_the_published_mass_ratio():
    # checks the transcription of the closed forms: D = 0 at mu = 0.010913667 (Deprit and
    # Deprit-Bartholome 1967), and w1^2 + w2^2 = 1
    from scipy.optimize import brentq

    root = brentq(lambda m: deprit_coefficients(m)[-1], 0.005, 0.0135, xtol=1e-15)
    assert root == pytest.approx(0.010913667, abs=1e-9)   # the published nine decimals
    # D simplifies to (36 - 541 x + 644 x^2) / (8 (1 - 4 x)(4 - 25 x)), x = w1^2 w2^2 =
    # 27 mu (1 - mu) / 4: its smaller root, in closed form
    x = (541.0 - math.sqrt(541.0 ** 2 - 4.0 * 644.0 * 36.0)) / (2.0 * 644.0)
    assert root == pytest.approx(0.5 * (1.0 - math.sqrt(1.0 - 16.0 * x / 27.0)), rel=1e-12)
    w1, w2 = deprit_coefficients(EARTH_MOON)[:2]
    assert w1 ** 2 + w2 ** 2 == pytest.approx(1.0, rel=1e-15)


def _deprit_torsion(mu, nf):
    """d omega / d eps^2 from the closed forms (w1 short, w2 long, H = w1 I1 - w2 I2 + ...),
    with the actions per squared amplitude of the reference's linear modes."""
    _, _, a, b, c, _ = deprit_coefficients(mu)
    c_long, c_short = nf["amplitude_factors"]
    per_eps2 = np.array([1.0 / (2.0 * c_long ** 2), 1.0 / (2.0 * c_short ** 2)])
    # omega_long = w2 - dH4/dI2 = w2 - (B I1 + C I2), omega_short = w1 + (A I1 + B I2)
    return np.array([[-c * per_eps2[0], -b * per_eps2[1]],
                     [b * per_eps2[0], a * per_eps2[1]]])


@pytest.mark.parametrize("mu", [0.001, EARTH_MOON, 0.03])
def test_planar_torsion_against_the_closed_forms(mu):
    # the eps^2 frequency-amplitude coefficients of the {long, short} series against
    # Deprit's closed forms (and the Birkhoff normalisation of the reference, which must
    # itself reproduce them); tolerance 1e-9 relative: the rounding of the two routes
    nf = normal_form(mu)
    assert nf["names"] == ("long", "short")
    assert tuple(nf["signs"]) == (-1.0, 1.0)
    closed = _deprit_torsion(mu, nf)
    assert np.allclose(nf["torsion"], closed, rtol=1e-9, atol=0)
    ts = series(mu, ("long", "short"), 3)
    assert np.allclose(ts.torsion(), closed, rtol=1e-9, atol=0)


@pytest.mark.parametrize("mu", [pytest.param(0.001, marks=pytest.mark.slow), EARTH_MOON,
                                pytest.param(0.03, marks=pytest.mark.slow)])
def test_spatial_torsion_against_the_birkhoff_normal_form(mu):
    # all nine coefficients of the three modes, the vertical ones included, against the
    # reference's Lie-series normalisation of the spatial Hamiltonian
    nf = normal_form(mu, spatial=True)
    assert nf["names"] == ("long", "short", "vertical")
    ts = series(mu, ("long", "short", "vertical"), 3)
    assert np.allclose(ts.torsion(), nf["torsion"], rtol=1e-9, atol=1e-14)
    # the same coefficients from the two-master tori with their slave (eta, eta')
    for modes in (("long", "vertical"), ("short", "vertical")):
        idx = [nf["names"].index(m) for m in modes]
        got = series(mu, modes, 3).torsion()
        assert np.allclose(got, nf["torsion"][np.ix_(idx, idx)], rtol=1e-9, atol=1e-14)


def test_torsion_of_one_master_is_the_periodic_family_frequency_slope():
    # outside check of the one-master limit: omega(eps) - w against the family's frequency
    # measured from model.orbit at small amplitude (regression on the periodic engine)
    ts = series(EARTH_MOON, ("long", "short"), 5)
    for j, family in enumerate(("long", "short")):
        model = build_model(EARTH_MOON, family, 5)
        eps = 1e-3
        slope = (model.orbit(eps).frequency - model.relations.frequency) / eps ** 2
        assert slope == pytest.approx(ts.torsion()[j, j], rel=1e-4)


def test_a_lower_order_from_higher_relations_is_the_same_series():
    ex = force_expansion(EARTH_MOON, 8, "tangential", 3)
    high = build_torus_relations(ex, ("long", "vertical"), 8)
    low = build_torus_relations(force_expansion(EARTH_MOON, 5, "tangential", 3),
                                ("long", "vertical"), 5)
    a, b = torus_lindstedt(high, 5), torus_lindstedt(low)
    assert np.allclose(a.state, b.state, rtol=0, atol=1e-13 * np.max(np.abs(b.state)))
    assert np.allclose(a.frequency_coefficients, b.frequency_coefficients, rtol=1e-12)
