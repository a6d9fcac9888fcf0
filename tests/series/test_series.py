"""Series orbits against the true periodic orbits (integration and differential correction)."""

import math

import warnings

import numpy as np
import pytest

from orbits.model import cr3bp
from orbits.plumbing.errors import InputError, NumericalFailure, SeriesWarning
from orbits.periodic import closure_error, verify_orbit
from orbits.series.models import build_model
from reference import EARTH_MOON

FAMILIES = ["long", "short"]


@pytest.mark.parametrize("family", FAMILIES)
def test_order_three_targets(mass_ratio, family):
    model = build_model(mass_ratio, family, 3)
    orbit = model.orbit(0.01)
    check = verify_orbit(orbit.state, orbit.period, mass_ratio, correct=True)
    assert check.closure_error < 1e-5
    assert abs(check.period_error) < 1e-7
    # the true orbit really is periodic, so the errors are against a real orbit
    assert check.true_orbit.closure_error < 1e-10


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("order, eps", [(9, 0.02), (15, 0.05)])
def test_high_order_closure_targets(mass_ratio, family, order, eps):
    orbit = build_model(mass_ratio, family, order).orbit(eps)
    assert closure_error(orbit.state, orbit.period, mass_ratio) < 1e-10


def test_order_25_long_earth_moon():
    orbit = build_model(EARTH_MOON, "long", 25).orbit(0.1)
    assert closure_error(orbit.state, orbit.period, EARTH_MOON) < 1e-10


@pytest.mark.parametrize("family", FAMILIES)
def test_closure_falls_with_order(family):
    errors = [closure_error(o.state, o.period, EARTH_MOON)
              for o in (build_model(EARTH_MOON, family, n).orbit(0.05) for n in (1, 3, 5, 7))]
    assert all(b < a / 3 for a, b in zip(errors, errors[1:]))


@pytest.mark.parametrize("family", FAMILIES)
def test_state_and_period_against_true_orbit(family):
    orbit = build_model(EARTH_MOON, family, 11).orbit(0.04)
    check = verify_orbit(orbit.state, orbit.period, EARTH_MOON, correct=True)
    assert abs(check.period_error) < 1e-11
    assert check.state_error < 1e-9


@pytest.mark.parametrize("family", FAMILIES)
def test_jacobi_constant_is_constant_along_the_series_orbit(family):
    # C is an exact integral of the CR3BP: along a good series orbit it may vary only by the
    # series' own error (closed form of C in orbits.model.cr3bp, independent of the series)
    model = build_model(EARTH_MOON, family, 15)
    orbit = model.orbit(0.05, samples=16)
    c = cr3bp.jacobi_constant(orbit.trajectory, EARTH_MOON)
    assert np.ptp(c) < 1e-11
    low = build_model(EARTH_MOON, family, 3).orbit(0.05, samples=16)
    assert np.ptp(cr3bp.jacobi_constant(low.trajectory, EARTH_MOON)) > 1e3 * np.ptp(c)


# order 1 misses the nonlinear terms: its predicted closure error is above 1e-4 even here
@pytest.mark.filterwarnings("ignore::orbits.plumbing.errors.SeriesWarning")
@pytest.mark.parametrize("family", FAMILIES)
def test_order_one_is_the_linear_orbit(mass_ratio, family):
    from test_relations import l4_jacobian_modes

    model = build_model(mass_ratio, family, 1)
    freqs, vecs = l4_jacobian_modes(mass_ratio)
    k = 0 if family == "long" else 1
    # the eigenvector scaled so that its tangential position component is 1
    axes = cr3bp.principal_axes(mass_ratio)
    v = vecs[:, k] / (axes.tangential @ vecs[:2, k])
    eps = 0.003
    for phase in (0.0, 1.0, 2.5):
        expected = cr3bp.l4_state(mass_ratio) + eps * np.real(v * np.exp(1j * phase))
        assert np.allclose(model.state(eps, phase), expected, rtol=0, atol=1e-15)
    assert model.frequency(eps) == pytest.approx(freqs[k], rel=1e-12)


def test_frequency_correction_is_even_in_amplitude():
    # eps -> -eps is the phase shift tau -> tau + pi, so w(eps) is even: each odd w_k vanishes
    # to rounding on the scale of its even neighbour w_(k+1) (which grows with k)
    f = build_model(EARTH_MOON, "long", 12).series.frequencies
    assert np.all(np.abs(f[1:11:2]) < 1e-12 * np.abs(f[2:12:2]))


@pytest.mark.parametrize("family", FAMILIES)
def test_sampled_orbit_follows_the_flow(family):
    from orbits.integrate import propagate

    model = build_model(EARTH_MOON, family, 13)
    orbit = model.orbit(0.03, samples=8)
    times = orbit.phases / orbit.frequency
    flown = propagate(orbit.state, times[-1], EARTH_MOON, rtol=1e-13, atol=1e-13, times=times).trajectory
    assert np.abs(flown - orbit.trajectory).max() < 1e-12


def test_radial_master_agrees_with_tangential_on_the_same_orbit():
    # the same true orbit described from either axis: same period at the same Jacobi constant
    tang = build_model(EARTH_MOON, "short", 11, "tangential").orbit(0.01)
    rad = build_model(EARTH_MOON, "short", 11, "radial")
    # find the radial amplitude with the tangential orbit's Jacobi constant by bisection
    lo, hi = 1e-4, 0.02
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if rad.orbit(mid).jacobi_constant > tang.jacobi_constant:
            lo = mid
        else:
            hi = mid
    assert rad.orbit(lo).period == pytest.approx(tang.period, rel=1e-11)


@pytest.mark.parametrize("mu, family, order, eps", [
    (EARTH_MOON, "long", 9, 0.1), (EARTH_MOON, "short", 5, 0.2), (0.001, "long", 15, 0.268),
    (EARTH_MOON, "long", 25, 0.25), (EARTH_MOON, "short", 3, 0.36), (EARTH_MOON, "short", 40, 0.6),
    (0.001, "short", 7, 0.4),
])
def test_defect_bounds_the_true_closure(mu, family, order, eps):
    # the a-posteriori figure against an accurate integration of the full equations; the
    # factor 3 is the calibration's bound (true / predicted < 2.5, orbits.series.verdict.DEFECT_WARNING)
    # and the lower side its 95 % range
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SeriesWarning)
        orbit = build_model(mu, family, order).orbit(eps)
    true = closure_error(orbit.state, orbit.period, mu)
    assert 1e-9 < true < 3.0 * orbit.defect
    assert orbit.defect < 100.0 * true


def test_verdict_follows_the_defect_not_the_radius():
    # the three cases of issue 13, judged against the true closure
    good = build_model(0.001, "long", 15).orbit(0.268)
    assert closure_error(good.state, good.period, 0.001) < 1e-6
    assert not any("closure" in w or "radius" in w for w in good.warnings)
    with pytest.raises(NumericalFailure, match="predicted closure error"):
        build_model(0.001, "long", 9).orbit(0.99)
    with pytest.warns(SeriesWarning, match="predicted closure error"):
        poor = build_model(EARTH_MOON, "short", 3).orbit(0.36)
    assert closure_error(poor.state, poor.period, EARTH_MOON) > 1e-2
    assert any("predicted closure error" in w for w in poor.warnings)


def test_order_40_is_well_conditioned_and_accurate():
    # target of issue 8: no sine-secular warning on either Earth-Moon family at order 40, and
    # the order-40 series beats order 25 where truncation, not rounding, limits order 25
    for family in FAMILIES:
        assert not any("sine-secular" in w for w in build_model(EARTH_MOON, family, 40).warnings)
    o25 = build_model(EARTH_MOON, "long", 25).orbit(0.25)
    o40 = build_model(EARTH_MOON, "long", 40).orbit(0.25)
    c25 = closure_error(o25.state, o25.period, EARTH_MOON)
    c40 = closure_error(o40.state, o40.period, EARTH_MOON)
    assert c40 < 1e-8 and c40 < c25 / 100


@pytest.mark.parametrize("bad", [0.0, -0.01, math.nan, math.inf])
def test_bad_amplitude(bad):
    with pytest.raises(InputError, match="amplitude"):
        build_model(EARTH_MOON, "long", 3).orbit(bad)


@pytest.mark.parametrize("kwargs, match", [
    (dict(order=0), "order"), (dict(order=2.5), "order"), (dict(order=True), "order"),
    (dict(order=61), "at most 60"), (dict(order=10 ** 20), "order"),
    (dict(family="medium"), "family"), (dict(master="normal"), "master"),
    (dict(mass_ratio=0.05), "Routh"), (dict(mass_ratio=math.nan), "mass_ratio"),
    (dict(mass_ratio=-0.1), "mass_ratio"),
])
def test_bad_model_parameters(kwargs, match):
    args = dict(mass_ratio=EARTH_MOON, family="long", order=3)
    args.update(kwargs)
    with pytest.raises(InputError, match=match):
        build_model(**args)


@pytest.mark.parametrize("family", FAMILIES)
def test_papers_even_only_reduced_equation_gives_a_worse_period(family):
    # Eq. (42) keeps only even powers of xi'; the odd ones shift w_2 (by 6 % on the long
    # family, 23 % on the short for Earth-Moon) and so the period, against the true orbit
    from orbits.series.lindstedt import lindstedt_poincare

    model = build_model(EARTH_MOON, family, 3)
    even = model.relations.g.copy()
    even[:, 1::2] = 0.0
    even_series = lindstedt_poincare(even, 3)
    orbit = model.orbit(0.01)
    true = verify_orbit(orbit.state, orbit.period, EARTH_MOON, correct=True).true_orbit
    full_error = abs(orbit.period - true.period)
    even_error = abs(2 * math.pi / even_series.frequency(0.01) - true.period)
    assert even_error > 50 * full_error


@pytest.mark.parametrize("mu, family", [(1e-100, "long"), (1e-100, "short"), (1e-18, "short")])
def test_degenerate_mass_ratio_fails_instead_of_nan(mu, family):
    with pytest.raises(NumericalFailure):
        build_model(mu, family, 9)


def test_sine_secular_residual_is_reported_where_it_reaches_the_orbit():
    # the radial master's relations converge ten times less far (orbits.series.models); their order-25
    # series has a large per-order sine residual at high order, but it weighs on the orbit only
    # near the radius: inside, the orbit closes; outside, it is reported (and the orbit is poor)
    model = build_model(EARTH_MOON, "long", 25, "radial")
    assert model.series.relative_sine_residual() > 1e-3
    inside = model.orbit(0.02)
    assert closure_error(inside.state, inside.period, EARTH_MOON) < 1e-10
    assert inside.warnings == ()
    with pytest.warns(SeriesWarning, match="sine-secular"):
        outside = model.orbit(0.05)
    assert any("sine-secular" in w for w in outside.warnings)
    assert closure_error(outside.state, outside.period, EARTH_MOON) > 1e-5


def test_non_centre_reduced_equation_warns_at_build(monkeypatch):
    # a reduced equation with linear damping's nonlinear cousin, u'' = -w^2 u + u^2 u', has no
    # periodic orbits; the build must say so.  Fed in place of the L4 reduced equation.
    import orbits.series.models as series_module
    from orbits.series.lindstedt import lindstedt_series as real

    def pumped(coefficients, frequency, order, compose=()):
        c = np.array(coefficients)
        c[3, 2] += 0.01j * frequency          # z^2 zbar - zbar^2 z ~ i v |z|^2: u^2 u' kind
        c[3, 1] = np.conj(c[3, 2])
        return real(c, frequency, order, compose)

    monkeypatch.setattr(series_module, "lindstedt_series", pumped)
    with pytest.warns(SeriesWarning, match="sine-secular"):
        model = series_module.build_model(EARTH_MOON, "long", 9)
    assert any("not a centre" in w for w in model.warnings)


@pytest.mark.parametrize("kwargs", [dict(samples=2.5), dict(samples=True), dict(samples=-1)])
def test_bad_samples(kwargs):
    with pytest.raises(InputError, match="samples"):
        build_model(EARTH_MOON, "long", 3).orbit(0.01, **kwargs)


def test_bad_phase():
    with pytest.raises(InputError, match="phase"):
        build_model(EARTH_MOON, "long", 3).state(0.01, math.nan)


def test_radius_estimate_reads_growth_and_decay():
    # the root test on closed-form norms: c_k = 2^k has radius 1/2, c_k = 2^-k radius 2 (an
    # estimate above 1 is kept: the vertical family's is near 1, where the primaries sit)
    from orbits.series.verdict import estimate_radius

    k = np.arange(12)
    assert estimate_radius(2.0 ** k) == pytest.approx(0.5, rel=1e-12)
    assert estimate_radius(0.5 ** k) == pytest.approx(2.0, rel=1e-12)
    assert estimate_radius(np.zeros(5)) == math.inf


def test_sine_check_is_capped_at_the_primaries():
    # the build judges the sine-secular residual at 0.8 of the estimated radius, but never
    # beyond eps = 1 (the force expansion converges only inside the primaries' distance)
    from orbits.series.verdict import build_warnings

    class Series:
        asked = []

        def sine_defect(self, eps):
            self.asked.append(eps)
            return 0.0

    series = Series()
    build_warnings(series, 0.5, (), "test")
    build_warnings(series, 10.0, (), "test")
    build_warnings(series, math.inf, (), "test")
    assert series.asked == [0.4, 1.0, 1.0]


def test_one_model_class_for_every_family():
    # the former class names are the one class; the vertical builder is build_model's family
    import orbits
    from orbits.series.models import SeriesModel, build_vertical_model

    assert orbits.SeriesModel is SeriesModel and not hasattr(orbits, "L4Model")
    planar = build_model(EARTH_MOON, "short", 5)
    spatial = build_model(EARTH_MOON, "vertical", 5)
    assert isinstance(planar, SeriesModel) and isinstance(spatial, SeriesModel)
    assert planar.relations.slave_names == ("eta", "eta'")
    assert spatial.relations.slave_names == ("xi", "eta", "xi'", "eta'")
    assert (spatial.master, len(spatial.slave_series), spatial.state(0.05).shape) == ("z", 8, (6,))
    assert build_vertical_model(EARTH_MOON, 5).orbit(0.05).period == spatial.orbit(0.05).period
    with pytest.raises(InputError, match="'vertical'"):
        build_model(EARTH_MOON, "axial", 5)
    with pytest.raises(InputError, match="3-D force expansion"):
        from orbits.series.expansion import force_expansion
        from orbits.series.relations import build_relations

        build_relations(force_expansion(EARTH_MOON, 3), "vertical", 3)
