"""The public torus model: validation, the result protocol, and the torus against scipy
integrations of the reference field."""

import json
import math
import warnings

import numpy as np
import pytest

from orbits.plumbing.errors import InputError, NumericalFailure, SeriesWarning
from orbits.plumbing.results import results_equal
from orbits.series.torus import TorusModel, TorusState, build_torus_model
from reference import EARTH_MOON, ROUTH
from reference import cr3bp as ref


def quiet(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SeriesWarning)
        return build_torus_model(*args, **kwargs)


@pytest.mark.parametrize("modes", [("long", "short"), ("long", "vertical")])
def test_torus_follows_the_integrated_flow(modes):
    # the state at angles theta, integrated by scipy DOP853 (rtol 1e-12) over one long
    # period, against the series at theta + omega t: the torus is invariant and its
    # frequencies right; measured 2e-11 relative at order 9 and amplitudes 0.005
    model = quiet(EARTH_MOON, modes, 9)
    amps = [0.005, 0.005]
    theta0 = np.array([[0.3, 1.1]])
    torus = model.torus(amps, theta0)
    period = torus.periods[0]
    times = np.linspace(0.0, period, 5)
    flown = ref.flow(torus.states[0], period, EARTH_MOON, times=times, rtol=1e-12,
                     atol=1e-14)
    later = model.state(amps, theta0 + np.outer(times, torus.frequencies))
    size = np.max(np.abs(model.principal_state(amps, theta0)))
    err = np.max(np.abs(flown - later)) / size
    assert err < 1e-9
    # and the linear torus (order 1) misses by far more: the check can fail
    linear = quiet(EARTH_MOON, modes, 1)
    lin_later = linear.state(amps, theta0 + np.outer(times, linear.frequencies(amps)))
    with pytest.warns(SeriesWarning, match="predicted error"):
        start = linear.torus(amps, theta0).states[0]
    lin_flown = ref.flow(start, period, EARTH_MOON, times=times, rtol=1e-12, atol=1e-14)
    assert np.max(np.abs(lin_flown - lin_later)) / size > 1e3 * err


def test_jacobi_constant_is_constant_on_the_torus():
    model = quiet(EARTH_MOON, ("long", "short", "vertical"), 7)
    rng = np.random.default_rng(5)
    theta = rng.uniform(0, 2 * np.pi, (20, 3))
    torus = model.torus([0.01, 0.005, 0.01], theta)
    c = np.array([ref.jacobi_constant(s, EARTH_MOON) for s in torus.states])
    # C - C(L4) is O(eps^2) ~ 1e-4; its spread over the torus is O(eps^(N+1))
    c_l4 = 3.0 - EARTH_MOON * (1.0 - EARTH_MOON)
    assert abs(c[0] - c_l4) > 1e-6
    assert np.ptp(c) < 1e-12
    assert torus.jacobi_constant == pytest.approx(c[0], abs=1e-14)
    assert torus.states.shape == (20, 6)


def test_round_trip_of_model_and_torus():
    model = quiet(EARTH_MOON, ("short", "vertical"), 5)
    back = TorusModel.from_dict(json.loads(json.dumps(model.to_dict(), allow_nan=False)))
    assert results_equal(back, model)
    torus = model.torus([0.01, 0.02], [[0.0, 0.0], [1.0, 2.0]])
    again = TorusState.from_dict(json.loads(json.dumps(torus.to_dict(), allow_nan=False)))
    assert results_equal(again, torus)
    # the rebuilt model evaluates the same torus, bit for bit
    assert np.array_equal(back.torus([0.01, 0.02], [[0.0, 0.0], [1.0, 2.0]]).states,
                          torus.states)


def test_frequencies_and_divisors_are_reported():
    with pytest.warns(SeriesWarning, match=r"-3 w_long \+ w_short"):
        model = build_torus_model(EARTH_MOON, "long,short", 5)
    torus = model.torus([0.01, 0.01])
    w_long, w_short = ref.l4_frequencies(EARTH_MOON)
    assert np.allclose(model.linear_frequencies, [w_long, w_short], rtol=1e-14)
    assert np.all(np.abs(torus.frequencies - model.linear_frequencies) < 1e-3)
    smallest = model.smallest_divisor
    assert smallest.value == pytest.approx(abs(3 * w_long - w_short), rel=1e-12)
    # smallest first (equal values, to 1e-10 of the scale, by the degree they are met at)
    values = [round(d.relative, 10) for d in torus.divisors]
    assert values == sorted(values) and len(values) > 10
    assert any("near a low-order resonance" in w for w in torus.warnings)
    assert model.torsion().shape == (2, 2)


def test_spatial_model_lists_both_stages():
    model = quiet(EARTH_MOON, ("long", "vertical"), 4)
    stages = {d.stage for d in model.divisors}
    assert stages == {"relations", "lindstedt"}
    assert {d.mode for d in model.divisors if d.stage == "relations"} == {"short"}


def test_defect_verdict():
    model = quiet(EARTH_MOON, ("long", "short"), 9)
    small = model.torus([0.005, 0.005])
    assert small.defect < 1e-8 and not any("predicted error" in w for w in small.warnings)
    # above the rounding floor the defect falls with the amplitude as eps^N (N = 9): about
    # 2^9 per halving
    assert 250.0 < model.defect([0.04, 0.04]) / model.defect([0.02, 0.02]) < 1000.0
    with pytest.warns(SeriesWarning, match="predicted error"):
        poor = model.torus([0.12, 0.06])
    assert 1e-4 < poor.defect <= 1.0
    with pytest.raises(NumericalFailure, match="past the series' reach"):
        model.torus([0.6, 0.6])


@pytest.mark.parametrize("kwargs, message", [
    (dict(mass_ratio=ROUTH), "Routh"), (dict(mass_ratio=0.0), "mass_ratio"),
    (dict(modes=("long", "long")), "without repeats"), (dict(modes=()), "non-empty"),
    (dict(modes=("radial",)), "subset"), (dict(order=0), "order must be"),
    (dict(order=21), r"<= 20"), (dict(modes=("long", "vertical"), order=13), r"<= 12"),
    (dict(order=2.0), "order must be")])
def test_bad_build_input(kwargs, message):
    args = dict(mass_ratio=EARTH_MOON, modes=("long", "short"), order=3) | kwargs
    with pytest.raises(InputError, match=message):
        build_torus_model(**args)


@pytest.mark.parametrize("amplitudes, message", [
    ([0.01], "2 numbers"), ([0.01, -0.01], r"amplitudes\[1\]"), (0.01, "2 numbers"),
    ([0.01, math.nan], r"amplitudes\[1\]"), (["a", 0.01], r"amplitudes\[0\]")])
def test_bad_amplitudes(amplitudes, message):
    model = quiet(EARTH_MOON, ("long", "short"), 3)
    with pytest.raises(InputError, match=message):
        model.torus(amplitudes)


def test_bad_angles():
    model = quiet(EARTH_MOON, ("long", "short"), 3)
    with pytest.raises(InputError, match=r"shape \(n, 2\)"):
        model.torus([0.01, 0.01], [[0.0, 1.0, 2.0]])
    with pytest.raises(InputError, match="angles"):
        model.torus([0.01, 0.01], [[0.0, math.inf]])


@pytest.mark.slow
def test_the_sixteen_to_five_commensurability_is_named_at_order_twenty():
    # w_short / w_long = 3.2007 at Earth-Moon: 16 w_long - 5 w_short = 1.2e-3 (relative to
    # w_short), from the closed-form frequencies, met first at degree 20
    w_long, w_short = ref.l4_frequencies(EARTH_MOON)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SeriesWarning)
        model = build_torus_model(EARTH_MOON, ("long", "short"), 20)
    assert any("|-16 w_long + 5 w_short|" in str(w.message) for w in caught)
    assert model.smallest_divisor.value == pytest.approx(abs(16 * w_long - 5 * w_short),
                                                         rel=1e-9)
    assert model.smallest_divisor.degree == 20


def test_refused_at_a_resonance_of_the_modes():
    # w_short = 3 w_long at mu (1 - mu) = 1/75
    mu = 0.5 * (1.0 - math.sqrt(1.0 - 4.0 / 75.0))
    with pytest.raises(NumericalFailure, match="resonance"):
        quiet(mu, ("long", "short"), 3)
