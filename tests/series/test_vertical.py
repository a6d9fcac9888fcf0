"""The vertical family of L4 by polynomial relations, against independent references.

References: a hand-written 3-D CR3BP field integrated by scipy (and by heyoka's Taylor method
in extended precision for the 1e-12 closure target), the sympy closed form at third order
(derived from the potential, not from the engine's expansion), the linear vertical mode and
the z -> -z symmetry.
"""

import dataclasses
import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from orbits.model import cr3bp, spatial, systems
from orbits.series.lindstedt import lindstedt_series
from orbits.series.models import build_vertical_model
from orbits.plumbing.errors import InputError, NumericalFailure, SeriesWarning
from orbits.periodic import correct_orbit
from orbits.series.relations import build_relations
from reference import EARTH_MOON
from reference import cr3bp as reference

field = reference.field


def l4(mu):
    return reference.l4(mu, spatial=True)

SUN_JUPITER = systems.SYSTEMS["sun-jupiter"].mass_ratio
MASS_RATIOS = [EARTH_MOON, 0.001, SUN_JUPITER]
IDS = ["earth-moon", "mu=0.001", "sun-jupiter"]
S = np.array([1, 1, -1, 1, 1, -1])


def closure(state, period, mu, rtol=1e-13):
    sol = solve_ivp(field, (0, period), state, method="DOP853", rtol=rtol, atol=rtol, args=(mu,))
    return np.linalg.norm(sol.y[:, -1] - state) / np.linalg.norm(state - l4(mu))


@pytest.fixture(scope="module")
def taylor():
    """heyoka Taylor integrator (long double, tol 1e-19) of the hand-written field."""
    hy = pytest.importorskip("heyoka")
    eqs = reference.heyoka_equations(hy, hy.par[0], spatial=True)
    ld = np.longdouble
    ta = hy.taylor_adaptive(eqs, [ld(0)] * 6, pars=[ld(0.01)], tol=ld(1e-19), fp_type=ld,
                            compact_mode=True)

    def run(state, period, mass_ratio):
        ta.time = ld(0)
        ta.state[:] = np.asarray(state, dtype=ld)
        ta.pars[0] = ld(mass_ratio)
        ta.propagate_until(ld(period))
        return ta.state.astype(float)
    return run


@pytest.mark.parametrize("mu", MASS_RATIOS, ids=IDS)
def test_order_three_at_0_01(mu):
    orbit = build_vertical_model(mu, 3).orbit(0.01)
    assert closure(orbit.state, orbit.period, mu) < 1e-5
    assert orbit.defect < 1e-5


@pytest.mark.parametrize("mu", MASS_RATIOS, ids=IDS)
def test_order_fifteen_closure_below_1e_12_at_0_05(mu, taylor):
    orbit = build_vertical_model(mu, 15).orbit(0.05)
    end = taylor(orbit.state, orbit.period, mu)
    assert np.linalg.norm(end - orbit.state) / np.linalg.norm(orbit.state - l4(mu)) < 1e-12
    assert orbit.defect < 1e-13


def _sine_residual_rounding(model, trials=3):
    """The rounding scale of the per-order relative sine residual of ``model``: its largest
    change when the force-expansion coefficients are perturbed by relative 1e-16 at random (the
    relations build amplifies the rounding of its inputs, by 1e6 to 1e8 at order 25)."""
    rng = np.random.default_rng(1)
    series, ex = model.series, model.expansion
    keep = series.rhs_norms > 0.0
    scale = 0.0
    for _ in range(trials):
        perturbed = dataclasses.replace(ex, forces=tuple(
            n * (1.0 + 1e-16 * rng.standard_normal(n.shape)) for n in ex.forces))
        rel = build_relations(perturbed, "vertical", model.order)
        change = (lindstedt_series(rel.reduced.coefficients, rel.frequency, model.order)[0]
                  .sine_residual - series.sine_residual)
        scale = max(scale, np.max(np.abs(change[keep]) / series.rhs_norms[keep]))
    return scale


@pytest.mark.parametrize("mu", MASS_RATIOS, ids=IDS)
def test_order_25_builds_and_closes(mu):
    model = build_vertical_model(mu, 25)
    assert model.warnings == ()
    # a centre: the sine-secular residual (4e-11 to 2.1e-9, depending on the processor's
    # rounding) is no larger than what the rounding of the inputs makes of it; a reduced
    # equation that is not a centre leaves a residual far above that scale
    # (tests/series/test_series.py: above 1e-3)
    assert model.series.relative_sine_residual() <= 3.0 * _sine_residual_rounding(model)
    # the primaries, at distance 1 from L4, bound the force expansion's convergence: the
    # estimate (from decaying norms, 1.13-1.14 here) sits just above 1, past which the orbits'
    # own defect grows with the order (at eps = 1.1: 0.6 at order 9, 1.3 at order 35)
    assert 1.0 < model.radius_of_convergence < 1.2
    orbit = model.orbit(0.2)
    assert closure(orbit.state, orbit.period, mu) < 2e-12  # DOP853's floor at rtol 1e-13
    assert orbit.defect < 1e-14


def test_closure_and_defect_fall_with_order():
    orbits = [build_vertical_model(EARTH_MOON, n).orbit(0.1) for n in (3, 5, 7, 9)]
    closures = [closure(o.state, o.period, EARTH_MOON) for o in orbits]
    assert all(b < a / 10 for a, b in zip(closures, closures[1:]))
    defects = [o.defect for o in orbits]
    assert all(b < a / 10 for a, b in zip(defects, defects[1:]))
    # the defect predicts the closure error (the integration's floor is ~1e-12)
    assert all(0.3 < c / d < 3 for c, d in zip(closures, defects) if c > 1e-10)


@pytest.mark.parametrize("mu", MASS_RATIOS, ids=IDS)
def test_period_against_the_corrected_orbit_at_the_same_jacobi_constant(mu):
    for order, eps, bound in ((3, 0.05, 1e-8), (11, 0.2, 1e-11)):
        orbit = build_vertical_model(mu, order).orbit(eps)
        true = correct_orbit(orbit.state, orbit.period, mu, tol=1e-12, symmetry="z")
        assert true.jacobi_constant == pytest.approx(orbit.jacobi_constant, abs=1e-13)
        assert abs(orbit.period - true.period) / true.period < bound
        # the corrected orbit is a real periodic orbit with the half-period symmetry
        assert closure(true.state, true.period, mu) < 1e-11


# order 1 misses the nonlinear terms: its predicted closure error is above 1e-4 even here
@pytest.mark.filterwarnings("ignore::orbits.plumbing.errors.SeriesWarning")
def test_order_one_is_the_linear_vertical_mode(mass_ratio):
    model = build_vertical_model(mass_ratio, 1)
    tau = np.linspace(0, 2 * math.pi, 7)
    eps = 1e-3
    expected = l4(mass_ratio) + eps * np.column_stack(
        [0 * tau, 0 * tau, np.cos(tau), 0 * tau, 0 * tau, -np.sin(tau)])
    assert np.allclose(model.state(eps, tau), expected, atol=1e-16)
    assert model.period(eps) == 2 * math.pi


def test_linear_limit_of_the_period(mass_ratio):
    from orbits.series.symbolic_vertical import third_order_numeric

    w2 = third_order_numeric(mass_ratio, digits=20)["frequency2"]
    model = build_vertical_model(mass_ratio, 9)
    for eps in (1e-2, 1e-3):
        # T = 2 pi / (1 + w2 eps^2 + O(eps^4))
        expected = -2 * math.pi * w2 * eps ** 2
        assert model.period(eps) - 2 * math.pi == pytest.approx(expected, rel=1e-3, abs=1e-14)
    assert abs(model.period(1e-6) - 2 * math.pi) < 1e-13


def test_third_order_against_the_sympy_closed_form(mass_ratio):
    from orbits.series.symbolic_vertical import third_order_numeric

    ref = third_order_numeric(mass_ratio)
    model = build_vertical_model(mass_ratio, 3)
    rel = model.relations
    for k in range(4):
        for (i, j), value in ref["P"][k].items():
            assert rel.p[k, i, j] == pytest.approx(value, rel=1e-12, abs=1e-15)
        assert np.count_nonzero(rel.p[k]) == len(ref["P"][k])
    for (i, j), value in ref["g"].items():
        assert rel.g[i, j] == pytest.approx(value, rel=1e-12, abs=1e-15)
    assert model.series.frequencies[2] == pytest.approx(ref["frequency2"], rel=1e-12)
    assert model.series.cos[3, 3] == pytest.approx(ref["z3"][0], rel=1e-12)
    assert model.series.sin[3, 3] == pytest.approx(ref["z3"][1], abs=1e-15)


def test_symbolic_sine_secular_term_cancels_by_the_potential():
    from orbits.series import symbolic_vertical as sv

    expr = sv.third_order_relations()["sine_secular"]
    assert expr != 0  # with independent symbols it does not vanish ...
    assert expr.subs({sv.GAMMA1: 2 * sv.ALPHA, sv.GAMMA2: 2 * sv.BETA}) == 0  # ... by Omega it does


def test_z_reflection_symmetry(mass_ratio):
    model = build_vertical_model(mass_ratio, 11)
    rel = model.relations
    i, j = np.indices(rel.g.shape)
    assert not rel.p[:, (i + j) % 2 == 1].any()  # relations even
    assert not rel.g[(i + j) % 2 == 0].any()      # reduced equation odd
    tau = np.linspace(0, 2 * math.pi, 9)
    a, b = model.state(0.1, tau), model.state(0.1, tau + math.pi)
    assert np.allclose((b - l4(mass_ratio)) * S, a - l4(mass_ratio), atol=1e-16)
    assert np.all(model.series.frequencies[1::2] == 0)  # w(eps) even in eps


def test_relations_are_invariant_under_the_full_flow():
    """A point on the surface stays on it, to the truncation error, under the hand-written field."""
    mu = EARTH_MOON
    errors = []
    for order in (4, 8):
        model = build_vertical_model(mu, order)
        start = model.state(0.05, 0.3)
        sol = solve_ivp(field, (0, 2.0), start, method="DOP853", rtol=1e-13, atol=1e-13,
                        args=(mu,))
        end = sol.y[:, -1]
        pr = spatial.synodic_to_principal(end, mu)
        s, v = pr[2], pr[5]
        predicted = [np.polynomial.polynomial.polyval2d(s, v, model.relations.p[k])
                     for k in range(4)]
        errors.append(np.abs(np.array(predicted) - pr[[0, 1, 3, 4]]).max())
    assert errors[0] < 1e-6
    assert errors[1] < errors[0] / 100


def test_refusals():
    with pytest.raises(InputError, match="Routh"):
        build_vertical_model(cr3bp.ROUTH_MASS_RATIO, 5)
    with pytest.raises(InputError, match="Routh"):
        build_vertical_model(0.1, 5)
    with pytest.raises(InputError, match="order"):
        build_vertical_model(EARTH_MOON, 0)
    model = build_vertical_model(EARTH_MOON, 15)
    radius = model.radius_of_convergence
    # far past the series' reach the orbit misses the equations of motion: refused
    with pytest.raises(NumericalFailure, match="predicted closure error"):
        model.orbit(1.5 * radius)
    # at eps = 1, the distance of the primaries that bounds the force expansion's convergence,
    # the orbit is poor, and says so; the prediction is the size of the measured closure
    # (independently integrated: the reference field in scipy)
    with pytest.warns(SeriesWarning, match="predicted closure error"):
        orbit = model.orbit(1.0)
    assert any("predicted closure error" in w for w in orbit.warnings)
    assert 1e-4 < orbit.defect < 1.0
    final = reference.flow(orbit.state, orbit.period, EARTH_MOON)
    closure = np.linalg.norm(final - orbit.state) / np.linalg.norm(
        orbit.state - reference.l4(EARTH_MOON, spatial=True))
    assert orbit.defect / 3 < closure < 3 * orbit.defect
    with pytest.raises(InputError, match="amplitude"):
        model.orbit(-0.1)


def test_small_divisor_warning_and_resonance_failure():
    # m = 0 meets w_long, which vanishes with mu: w_long ~ sqrt(27 mu / 4)
    model = build_vertical_model(1e-7, 4)
    assert model.relations.small_divisor == pytest.approx(math.sqrt(27e-7 / 4), rel=1e-5)
    assert model.relations.small_divisor_harmonic == 0
    assert any("resonance" in w for w in model.warnings)
    with pytest.raises(NumericalFailure, match="resonance"):
        build_vertical_model(1e-20, 4)
    em = build_vertical_model(EARTH_MOON, 8)
    disc = math.sqrt(1 - 27 * EARTH_MOON * (1 - EARTH_MOON))
    assert em.relations.small_divisor == pytest.approx(math.sqrt((1 - disc) / 2), rel=1e-12)
    assert em.warnings == ()


def test_orbit_result_interface():
    model = build_vertical_model(EARTH_MOON, 7)
    assert (model.family, model.order, model.mass_ratio) == ("vertical", 7, EARTH_MOON)
    orbit = model.orbit(0.05, samples=16)
    assert orbit.trajectory.shape == (16, 6) and orbit.phases.shape == (16,)
    assert np.allclose(orbit.trajectory[0], orbit.state, atol=0)
    # z's first harmonic has amplitude eps: project the samples on cos tau
    z = model.state(0.05, 2 * math.pi * np.arange(64) / 64)[:, 2]
    assert np.mean(z * np.cos(2 * math.pi * np.arange(64) / 64)) * 2 == pytest.approx(0.05,
                                                                                      rel=1e-13)
    text = json.dumps(orbit.to_dict(), allow_nan=False)
    assert len(json.loads(text)["state"]) == 6
    assert orbit.jacobi_constant == cr3bp.jacobi_constant(orbit.state, EARTH_MOON)


def test_order_one_meets_no_divisor():
    rel = build_vertical_model(EARTH_MOON, 1).relations
    assert (rel.small_divisor, rel.small_divisor_harmonic) == (math.inf, -1)
    assert not rel.p.any()
