"""One verdict for every evaluator of a series model: warnings past DEFECT_WARNING, refusals
past DEFECT_FAILURE, the diagnosis of amplitudes too small for float64 about L4, the verdict
kept per amplitude, and the SeriesOrbit's own plot.

The amplitudes were chosen from the measured predicted closure errors (``model.defect``) of the
Earth-Moon order-15 models, asserted below so that a change of the defect shows here first:
long family 0.05 -> 8.2e-14, 0.35 -> 4.1e-2, 0.5 -> 6.4; vertical family 0.05 -> 2.7e-14,
0.95 -> 7.5e-2, 1.5 -> 2.8.
"""

import decimal
import math
import re
import warnings

import numpy as np
import pytest

from orbits.model import cr3bp
from orbits.plumbing.errors import InputError, NumericalFailure, SeriesWarning
from orbits.series import verdict
from orbits.series.models import SeriesModel, build_model
from reference import EARTH_MOON

PHASES = np.linspace(0.0, 2.0 * math.pi, 7)
#: Every public evaluator of a model that takes an amplitude, called on one.
EVALUATORS = {
    "state": lambda m, eps: m.state(eps, PHASES),
    "principal_state": lambda m, eps: m.principal_state(eps, PHASES),
    "period": lambda m, eps: m.period(eps),
    "frequency": lambda m, eps: m.frequency(eps),
    "orbit": lambda m, eps: m.orbit(eps, samples=4),
}
#: family -> (inside the reach, past DEFECT_WARNING, past DEFECT_FAILURE)
AMPLITUDES = {"long": (0.05, 0.35, 0.5), "vertical": (0.05, 0.95, 1.5)}


@pytest.fixture(scope="module")
def models():
    return {family: build_model(EARTH_MOON, family, 15) for family in AMPLITUDES}


def test_the_amplitudes_sit_where_the_tests_need_them(models):
    for family, (inside, poor, refused) in AMPLITUDES.items():
        model = models[family]
        assert model.defect(inside) < 1e-12, family
        assert 10 * verdict.DEFECT_WARNING < model.defect(poor) < verdict.DEFECT_FAILURE / 10
        assert model.defect(refused) > 2 * verdict.DEFECT_FAILURE, family


@pytest.mark.parametrize("name", EVALUATORS)
@pytest.mark.parametrize("family", AMPLITUDES)
def test_every_evaluator_warns_past_the_warning_threshold(models, family, name):
    model, eps = models[family], AMPLITUDES[family][1]
    with pytest.warns(SeriesWarning, match=f"amplitude {eps:g}: predicted closure error") as got:
        EVALUATORS[name](model, eps)
    # issued at the caller's line, where a user looks for it
    assert {w.filename for w in got if issubclass(w.category, SeriesWarning)} == {__file__}


@pytest.mark.parametrize("name", EVALUATORS)
@pytest.mark.parametrize("family", AMPLITUDES)
def test_every_evaluator_refuses_past_the_failure_threshold(models, family, name):
    model, eps = models[family], AMPLITUDES[family][2]
    with pytest.raises(NumericalFailure, match="predicted closure error") as caught:
        EVALUATORS[name](model, eps)
    assert caught.value.reached["defect"] == model.defect(eps)
    assert "Lower the amplitude" in str(caught.value)


@pytest.mark.parametrize("name", EVALUATORS)
@pytest.mark.parametrize("family", AMPLITUDES)
def test_no_warning_inside_the_reach(models, family, name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        EVALUATORS[name](models[family], AMPLITUDES[family][0])


@pytest.mark.parametrize("family", AMPLITUDES)
def test_the_evaluators_agree_with_the_orbit_bit_for_bit(models, family):
    model, eps = models[family], AMPLITUDES[family][1]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SeriesWarning)
        orbit = model.orbit(eps, samples=5)
        assert model.period(eps) == orbit.period
        assert model.frequency(eps) == orbit.frequency
        assert np.array_equal(model.state(eps), orbit.state)
        assert np.array_equal(model.state(eps, orbit.phases), orbit.trajectory)
        assert orbit.defect == model.defect(eps)
    assert orbit.warnings == model.check_amplitude(eps)[1]


def test_the_verdict_is_kept_per_amplitude(monkeypatch):
    model = build_model(EARTH_MOON, "long", 15)
    calls = []
    real = SeriesModel.defect

    def counted(self, amplitude):
        calls.append(amplitude)
        return real(self, amplitude)

    monkeypatch.setattr(SeriesModel, "defect", counted)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SeriesWarning)
        for phase in PHASES:
            model.state(0.35, phase)
        model.period(0.35)
        model.orbit(0.35)
    assert calls == [0.35]
    for _ in range(3):  # refusals too
        with pytest.raises(NumericalFailure, match="predicted closure error"):
            model.state(0.5)
    assert calls == [0.35, 0.5]
    model.state(np.float64(0.05))
    model.frequency(0.05)
    assert calls == [0.35, 0.5, 0.05]
    # each model keeps its own verdicts
    assert build_model(EARTH_MOON, "long", 15).check_amplitude(0.05)[2] == model.defect(0.05)
    assert calls[-2:] == [0.05, 0.05]


def test_the_cache_is_bounded(monkeypatch):
    import orbits.series.models as models_module

    monkeypatch.setattr(models_module, "VERDICT_CACHE_SIZE", 3)
    model = build_model(EARTH_MOON, "long", 5)
    for eps in (0.01, 0.02, 0.03, 0.04):
        model.frequency(eps)
    assert list(model._verdicts) == [0.02, 0.03, 0.04]


@pytest.mark.parametrize("name", EVALUATORS)
@pytest.mark.parametrize("bad", [0.0, -0.01, math.nan, math.inf, "0.1"])
def test_bad_amplitude_for_every_evaluator(models, name, bad):
    with pytest.raises(InputError, match="amplitude"):
        EVALUATORS[name](models["long"], bad)


@pytest.mark.parametrize("family", AMPLITUDES)
def test_an_amplitude_too_small_for_float64_is_out_of_range(models, family):
    # At eps = 1e-20 the synodic position is L4's float position, which itself misses L4 by
    # more than 1e3 eps: no order can give the orbit, and lowering the amplitude (the former
    # advice) makes it worse.  The refusal names the amplitude and the smallest one allowed,
    # and that one is returned.
    model = models[family]
    position = model._to_synodic(model._principal_state(1e-20, 0.0))[:2]
    assert np.array_equal(position, cr3bp.l4_position(EARTH_MOON)[:2])
    with decimal.localcontext() as ctx:
        ctx.prec = 40
        missed = abs(decimal.Decimal(position[1]) - decimal.Decimal(3).sqrt() / 2)
    assert missed > decimal.Decimal(1e-17)
    for name, evaluate in EVALUATORS.items():
        with pytest.raises(InputError, match=r"amplitude must be >= \S+ for the order-15") as got:
            evaluate(model, 1e-20)
        assert "Lower" not in str(got.value) and "lower" not in str(got.value), name
    smallest = float(re.search(r">= (\S+) for", str(got.value)).group(1))
    assert 1e-15 < smallest < 1e-13
    with pytest.raises(InputError, match=f"amplitude must be >= {smallest:.2g}"):
        model.orbit(0.9 * smallest)
    with pytest.warns(SeriesWarning, match="rounding floor") as caught:
        orbit = model.orbit(smallest)
    assert orbit.defect < verdict.DEFECT_FAILURE
    text = str(caught[0].message)
    assert "a larger amplitude is more accurate" in text and "ower" not in text


@pytest.mark.parametrize("family", ["long", "short", "vertical"])
def test_the_rounding_floor_bounds_the_defect_of_tiny_orbits(family):
    # where rounding is all of the defect it grows like 1 / eps, and the floor bounds it
    # without overstating it more than three times
    model = build_model(0.001, family, 9)
    for eps in (1e-14, 1e-13, 1e-12):
        floor = verdict.rounding_floor(2 * math.pi / model.series.frequency(eps),
                                       model.displacement(eps))
        assert floor / 3 < model.defect(eps) <= floor, eps
    assert model.defect(1e-13) * 1e-13 == pytest.approx(model.defect(1e-12) * 1e-12, rel=0.3)


def test_a_small_orbit_past_the_warning_is_blamed_on_rounding_a_large_one_on_the_series(models):
    model = models["long"]
    with pytest.warns(SeriesWarning) as small:
        model.orbit(1e-12)
    assert model.defect(1e-12) > verdict.DEFECT_WARNING
    assert "rounding floor" in str(small[0].message)
    with pytest.warns(SeriesWarning) as large:
        model.orbit(0.35)
    assert "rounding" not in str(large[0].message)
    assert "defect of the series orbit" in str(large[0].message)


def test_the_radial_master_is_advised_the_tangential_one():
    model = build_model(EARTH_MOON, "long", 15, "radial")
    assert model.defect(0.1) > 1
    with pytest.raises(NumericalFailure, match="use the tangential master"):
        model.state(0.1)
    with pytest.raises(NumericalFailure, match="not positive.*use the tangential master"):
        model.period(0.3)
    with pytest.raises(NumericalFailure) as tangential:
        build_model(EARTH_MOON, "long", 15).state(0.5)
    assert "master" not in str(tangential.value)


def test_series_orbit_plots_with_its_own_mass_ratio():
    pytest.importorskip("matplotlib")
    import matplotlib.pyplot as plt

    mu = 0.001
    planar = build_model(mu, "long", 5).orbit(0.02, samples=16)
    assert planar.mass_ratio == mu
    axes = planar.plot()
    markers = {line.get_label(): line.get_xydata()[0] for line in axes[0].lines}
    assert np.array_equal(markers["L4"], [0.5 - mu, math.sqrt(3.0) / 2.0])
    assert np.array_equal(markers["secondary"], [1.0 - mu, 0.0])
    assert np.array_equal(axes[0].lines[0].get_xydata(), planar.trajectory[:, :2])
    fig, given = plt.subplots(1, 3)
    spatial_orbit = build_model(mu, "vertical", 5).orbit(0.05, samples=16)
    assert list(spatial_orbit.plot(ax=given)) == list(given)
    plt.close("all")
    with pytest.raises(InputError, match="samples"):
        build_model(mu, "long", 5).orbit(0.02).plot()
