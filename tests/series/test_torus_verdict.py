"""The a-posteriori verdict on series tori (invariance error, NAFF frequencies) and the torus
through a given state, against closed-form quasi-periodic signals, scipy DOP853 integrations,
an independent windowed-Fourier frequency estimate and the periodic families' engine."""

import json
import math
import re
import warnings

import numpy as np
import pytest

from orbits.model import cr3bp
from orbits.plumbing.errors import InputError, NumericalFailure, SeriesWarning
from orbits.plumbing.results import results_equal
from orbits.series.models import build_model
from orbits.series.torus import build_torus_model
from orbits.series.torus_fit import TorusFit, fit_torus
from orbits.series.torus_verdict import (TorusVerdict, angle_grid, hann, invariance_error,
                                         measure_frequencies, measured_modes, status_of,
                                         verify_torus)
from reference import EARTH_MOON
from reference import cr3bp as ref
from reference.naff import peak_frequency

SUN_JUPITER = 9.537e-4


def quiet(*args):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SeriesWarning)
        return build_torus_model(*args)


def recorded(fn, *args, **kwargs):
    """fn's result and the messages of the SeriesWarnings it issued."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SeriesWarning)
        out = fn(*args, **kwargs)
    return out, [str(w.message) for w in caught if issubclass(w.category, SeriesWarning)]


@pytest.fixture(scope="module")
def planar9():
    return quiet(EARTH_MOON, ("long", "short"), 9)


def test_naff_reads_a_closed_form_quasi_periodic_signal():
    # the linear torus (order 1: the linear modes exactly) at frequencies chosen here, plus
    # closed-form lines of other frequencies: the measured frequencies, amplitudes and
    # phases are those put in, whatever the model's
    model = quiet(EARTH_MOON, ("long", "short"), 1)
    w = np.array([0.2990123456789, 0.9521987654321])
    eps, theta0 = np.array([0.01, 0.004]), np.array([0.7, -2.1])
    times = 0.2 * np.arange(60_000)
    x = model.principal_state(eps, theta0 + np.outer(times, w))
    # a line of each combination tone, and one at a frequency of its own, in every coordinate
    x += 3e-5 * np.cos((w[0] + w[1]) * times + 0.3)[:, None]
    x += 2e-5 * np.cos(2.0 * w[0] * times)[:, None] + 1e-5 * np.sin(1.7 * times)[:, None]
    f, a, p = measure_frequencies(times, x, EARTH_MOON, ("long", "short"), w * (1 + 1e-6))
    assert np.max(np.abs(f - w) / w) < 1e-12
    assert np.max(np.abs(a - eps)) < 1e-12
    assert np.max(np.abs(p - theta0)) < 1e-9
    # a mode left out (NaN guess) is not measured
    f, a, p = measure_frequencies(times, x, EARTH_MOON, ("long", "short"), [w[0], math.nan])
    assert math.isnan(f[1]) and math.isnan(a[1]) and abs(f[0] - w[0]) < 1e-12 * w[0]
    with pytest.raises(InputError, match="equally spaced"):
        measure_frequencies(times ** 1.01, x, EARTH_MOON, ("long", "short"), w)
    with pytest.raises(InputError, match=r"shape \(n, 4\)"):
        measure_frequencies(times[:50], x[:50], EARTH_MOON, ("long", "short"), w)


def test_verdict_at_the_double_precision_floor(planar9):
    # Earth-Moon, two planar masters, order 9 at 0.005 each: invariant over one long period
    # at the floor and NAFF frequencies of a 200-period integration equal to the series'
    v = verify_torus(planar9, [0.005, 0.005], periods=200, grid=6)
    assert v.status == "ok" and v.warnings[-1].startswith("near a low-order resonance")
    assert v.invariance_error < 1e-11 and v.invariance_rms <= v.invariance_error
    assert np.max(v.frequency_errors) < 1e-10
    assert np.max(np.abs(v.measured_amplitudes - 0.005)) < 1e-10
    assert v.time == pytest.approx(2 * np.pi / v.frequencies[0], rel=1e-15)
    assert v.grid_points == 36 and v.analysis_samples > 200 * 32 * 3
    # the linear torus at the same amplitudes misses the torsion (relative 1e-6 to 1e-5),
    # which the measurement sees: its state flows on the true torus through it, whose
    # frequencies are those of the order-9 torus fitted through that state
    linear = quiet(EARTH_MOON, ("long", "short"), 1)
    lin, said = recorded(verify_torus, linear, [0.005, 0.005], periods=200, grid=6)
    assert any("predicted error" in w for w in said) and any("measured error" in w
                                                             for w in said)
    assert np.all(lin.frequency_errors > 1e-6) and lin.status == "poor"
    fitted = planar9.fit(linear.state([0.005, 0.005])[0])
    assert np.max(np.abs(lin.measured_frequencies - fitted.frequencies)
                  / fitted.frequencies) < 1e-10
    assert lin.invariance_error > 1e4 * v.invariance_error


def test_invariance_error_against_scipy(planar9):
    # an order-3 torus misses by about 1e-5: the error from the package's Taylor integrator
    # and from scipy DOP853 (rtol 1e-13) on the same grid agree to 1e-6 of it
    model = quiet(EARTH_MOON, ("long", "short"), 3)
    amps = [0.02, 0.01]
    top, rms = invariance_error(model, amps, grid=3)
    theta = angle_grid(3, 2)
    w = model.frequencies(amps)
    t = 2 * np.pi / w[0]
    start = model.principal_state(amps, theta)
    flown = np.array([ref.flow(s, t, EARTH_MOON, rtol=1e-13, atol=1e-15)
                      for s in model.state(amps, theta)])
    later = model.state(amps, theta + t * w)
    # the synodic and principal frames differ by a rotation: norms agree
    miss = np.linalg.norm(flown - later, axis=1) / np.sqrt(np.mean(np.sum(start ** 2, 1)))
    assert 1e-7 < top < 1e-3
    assert top == pytest.approx(np.max(miss), rel=1e-6)
    assert rms == pytest.approx(np.sqrt(np.mean(miss ** 2)), rel=1e-6)


def test_nafflib_against_an_independent_estimate(planar9):
    # the frequencies measured on an integrated torus, against the root of the derivative of
    # the windowed Fourier modulus (tests/reference/naff.py) on the same modal signal
    from orbits.integrate import propagate
    from orbits.series.torus_verdict import modal_rows

    amps = [0.01, 0.003]
    torus = planar9.torus(amps, [[0.2, 0.9]])
    times = 0.2 * np.arange(40_000)
    run = propagate(torus.states[0], times[-1], EARTH_MOON, times=times)
    x = cr3bp.principal_transform(run.trajectory, EARTH_MOON, "tangential")
    f, _, _ = measure_frequencies(times, x, EARTH_MOON, planar9.modes, torus.frequencies)
    signals = x @ modal_rows(EARTH_MOON, planar9.modes).T
    for j in range(2):
        other = peak_frequency(times, signals[:, j], torus.frequencies[j])
        assert abs(f[j] - other) < 1e-12 * other
        assert abs(f[j] - torus.frequencies[j]) < 1e-10 * other


def test_spatial_verdict_sun_jupiter():
    model = quiet(SUN_JUPITER, ("long", "vertical"), 7)
    v = model.verify([0.01, 0.02], periods=50, grid=4, angles=[1.0, 0.5])
    assert v.status == "ok" and v.invariance_error < 1e-10
    assert np.max(v.frequency_errors) < 1e-9
    # w_vertical = 1 exactly (the vertical frequency of L4) at small amplitude
    assert v.measured_frequencies[1] == pytest.approx(1.0, abs=1e-3)


def test_poor_and_failed_are_measured():
    model = quiet(EARTH_MOON, ("long", "short"), 9)
    with pytest.warns(SeriesWarning, match="predicted error"):
        predicted = model.torus([0.2, 0.2]).defect
    assert 1e-4 < predicted < 1.0   # the prediction lets this torus through as poor ...
    with pytest.warns(SeriesWarning, match="predicted error"):
        v = verify_torus(model, [0.2, 0.2], periods=20, grid=3)
    assert v.status == "failed" and v.invariance_error > 1.0   # ... the integration does not
    p, said = recorded(verify_torus, model, [0.12, 0.12], periods=20, grid=3)
    assert any(re.search(r"measured error .* \(poor\)", w) for w in said)
    assert p.status == "poor" and 1e-4 < p.invariance_error < 1e-2
    assert any("(poor)" in w for w in p.warnings)
    assert [status_of(x) for x in (0.0, 1e-4, 2e-4, 1.0, 1.5, math.inf, math.nan)] == \
        ["ok", "ok", "poor", "poor", "failed", "failed", "failed"]


def test_round_trips(planar9):
    v = verify_torus(planar9, [0.005, 0.0], periods=20, grid=2)
    # the zero-amplitude mode is not measured: NaN survives as null and comes back
    assert math.isnan(v.measured_frequencies[1]) and v.status == "ok"
    back = TorusVerdict.from_dict(json.loads(json.dumps(v.to_dict(), allow_nan=False)))
    assert results_equal(back, v)
    fit = fit_torus(planar9, planar9.torus([0.01, 0.002], [[0.1, 0.2]]).states[0])
    again = TorusFit.from_dict(json.loads(json.dumps(fit.to_dict(), allow_nan=False)))
    assert results_equal(again, fit)
    assert fit.to_dict()["elements"] == {"libration": fit.amplitudes[0],
                                         "epicycle": fit.amplitudes[1]}


@pytest.mark.parametrize("modes, amps, angles", [
    (("long", "short"), [0.02, 0.005], [0.4, -2.0]),
    (("short", "long"), [0.003, 0.015], [3.0, 1.0]),
    (("long", "short", "vertical"), [0.01, 0.003, 0.02], [2.5, 0.1, -1.0])])
def test_fit_recovers_the_amplitudes_and_angles(modes, amps, angles):
    model = quiet(EARTH_MOON, modes, 7)
    state = model.torus(amps, [angles]).states[0]
    fit = model.fit(state, check=True, periods=60)
    assert fit.residual < 1e-14 and fit.iterations <= 8
    assert np.max(np.abs(fit.amplitudes - amps)) < 1e-15
    assert np.max(np.abs(np.angle(np.exp(1j * (fit.angles - angles))))) < 1e-12
    # NAFF of the integrated state: its frequencies and first-harmonic amplitudes
    assert np.max(np.abs(fit.measured_frequencies - fit.frequencies) / fit.frequencies) < 1e-9
    assert np.max(np.abs(fit.measured_amplitudes - amps)) < 1e-9
    assert fit.jacobi_constant == pytest.approx(ref.jacobi_constant(state, EARTH_MOON),
                                                abs=1e-14)


def test_fit_of_a_periodic_orbit():
    # a long-period orbit of the one-master engine is the torus with no short amplitude,
    # at phase 0 (the maximum of the tangential coordinate's first harmonic)
    orbit = build_model(EARTH_MOON, "long", 11).orbit(0.03)
    fit = fit_torus(quiet(EARTH_MOON, ("long", "short"), 11), orbit.state)
    assert fit.amplitudes[0] == pytest.approx(0.03, rel=1e-11)
    assert fit.amplitudes[1] < 1e-11
    assert abs(fit.angles[0]) < 1e-10
    assert fit.frequencies[0] == pytest.approx(orbit.frequency, rel=1e-11)


def test_fit_refusals(planar9):
    l4 = ref.l4(EARTH_MOON)
    with pytest.raises(InputError, match="needs the modes 'long' and 'short'"):
        fit_torus(quiet(EARTH_MOON, ("long",), 3), l4 + [0.01, 0, 0, 0])
    with pytest.raises(InputError, match="4 .* or 6"):
        fit_torus(planar9, [0.5, 0.8, 0.0])
    with pytest.raises(InputError, match="state"):
        fit_torus(planar9, [math.nan, 0.8, 0.0, 0.0])
    with pytest.raises(InputError, match="within 0.5 of L4"):
        fit_torus(planar9, l4 + [0.6, 0, 0, 0])
    with pytest.raises(InputError, match="L4 itself"):
        fit_torus(planar9, cr3bp.principal_transform(np.zeros(4), EARTH_MOON, "tangential",
                                                     inverse=True))
    # 0.3 from L4 along the tangential axis: past the series' reach
    far = cr3bp.principal_transform(np.array([0.3, 0.0, 0.0, 0.0]), EARTH_MOON, "tangential",
                                    inverse=True)
    with pytest.raises(NumericalFailure, match="too far from L4|past the series' reach"):
        fit_torus(planar9, far)


def test_verify_refusals(planar9):
    with pytest.raises(InputError, match="not all be 0"):
        verify_torus(planar9, [0.0, 0.0])
    with pytest.raises(InputError, match="grid must be at most 316"):
        verify_torus(planar9, [0.01, 0.01], grid=400)
    with pytest.raises(InputError, match="periods must be at most"):
        verify_torus(planar9, [0.01, 0.01], periods=1e6, grid=2)
    with pytest.raises(InputError, match="periods"):
        verify_torus(planar9, [0.01, 0.01], periods=-1.0, grid=2)
    with pytest.raises(NumericalFailure, match="past the series' reach"):
        verify_torus(planar9, [0.6, 0.6])


def test_small_helpers():
    assert angle_grid(3, 2).shape == (9, 2)
    assert np.allclose(angle_grid(4, 1)[:, 0], [0, np.pi / 2, np.pi, 3 * np.pi / 2])
    assert hann(1000).mean() == pytest.approx(1.0, rel=1e-14) and hann(1000)[0] == 0.0
    assert list(measured_modes([0.01, 1e-4, 5e-5, 0.0])) == [True, True, False, False]


@pytest.mark.slow
@pytest.mark.parametrize("mu, modes, order", [
    (EARTH_MOON, ("long", "short"), 15), (SUN_JUPITER, ("long", "short"), 15),
    (EARTH_MOON, ("long", "vertical"), 9), (SUN_JUPITER, ("long", "short", "vertical"), 9)])
def test_issue_targets(mu, modes, order):
    # amplitudes 0.01: invariant over one long period below 1e-12 and the NAFF frequencies
    # of a 1,000-period integration within 1e-10 of the series'
    v = verify_torus(quiet(mu, modes, order), [0.01] * len(modes))
    assert v.invariance_error < 1e-12
    assert np.max(v.frequency_errors) < 1e-10
    assert v.analysis_time == pytest.approx(1000 * 2 * np.pi / v.frequencies[0], rel=1e-3)
