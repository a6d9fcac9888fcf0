"""Torus convergence sweeps (orbits.products.torus_studies): the invariance error falling with
order and scaling with the amplitude as the series' truncation says, failed cases as rows, the
shared sweep machinery (executor, progress), the CSV round trip and the plot."""

import concurrent.futures
import math

import numpy as np
import pytest

from orbits.model import systems
from orbits.plumbing import results
from orbits.plumbing.errors import InputError, NumericalFailure, SeriesWarning
from orbits.products import studies, torus_studies
from orbits.series import torus_verdict
from orbits.series.torus import build_torus_model

from reference import EARTH_MOON
import sweep_rows
from sweep_rows import TIME_COLUMNS



def assert_same_rows(a, b):
    """Every column but the timings identical (:func:`sweep_rows.assert_same_rows`)."""
    sweep_rows.assert_same_rows(a, b, torus_studies.COLUMNS)


@pytest.fixture(scope="module")
def planar_sweep():
    """Earth-Moon long and short modes, orders 3, 5, 7, amplitudes 0.01 and 0.02 for both
    modes, and one unequal vector (0.02, 0.005)."""
    return torus_studies.torus_convergence_sweep(EARTH_MOON, "long,short", [3, 5, 7],
                                                 [0.01, 0.02, [0.02, 0.005]])


def by_case(rows, order, amplitude):
    sel = rows[(rows["order"] == order) & (rows["amplitude_long"] == amplitude[0])
               & (rows["amplitude_short"] == amplitude[1])]
    assert len(sel) == 1
    return sel[0]


def test_invariance_error_falls_with_order(planar_sweep):
    rows = planar_sweep
    # the verdict's rule on the measured error: above 1e-4 (order 3 at eps = 0.02: 5.8e-4 and
    # 2.4e-4) is 'poor', the rest 'ok'
    assert list(rows["status"]) == ["ok", "poor", "poor"] + ["ok"] * 6
    assert np.all((rows["invariance_error"] > 1e-4) == (rows["status"] == "poor"))
    for amp in [(0.01, 0.01), (0.02, 0.02), (0.02, 0.005)]:
        errors = [by_case(rows, n, amp)["invariance_error"] for n in (3, 5, 7)]
        # each two orders gain at least a factor 100 at these amplitudes (eps^2 ~ 1e-4,
        # amplified by the near 1:3 resonance of the planar modes): far from the rounding floor
        assert errors[1] < errors[0] / 100 and errors[2] < errors[1] / 100, (amp, errors)
    # order 7 at eps = 0.01 is invariant to better than 1e-9 over one long period (2.1e1)
    assert by_case(rows, 7, (0.01, 0.01))["invariance_error"] < 1e-9


@pytest.mark.parametrize("order", [3, 5, 7])
def test_invariance_error_scales_as_the_truncation(planar_sweep, order):
    """Outside the code: a series exact to degree N misses the torus by O(eps^(N+1)); the
    invariance error is that miss relative to the torus' size, O(eps), so doubling every
    amplitude multiplies it by 2^(N+1) / 2 = 2^N, up to the O(eps) corrections of the next
    degree.  Tolerance 20%: the measured ratios are within 3% of 2^N (8.2, 33.0, 129.7); a
    wrong exponent (2^(N+1) or 2^(N-1)) is a factor 2 off and fails."""
    small = by_case(planar_sweep, order, (0.01, 0.01))["invariance_error"]
    large = by_case(planar_sweep, order, (0.02, 0.02))["invariance_error"]
    assert large / small == pytest.approx(2.0 ** (order + 1) / 2.0, rel=0.2)


def test_spatial_tori_fall_with_order():
    rows = torus_studies.torus_convergence_sweep(EARTH_MOON, ["long", "short", "vertical"],
                                                 [3, 5], 0.01)
    assert list(rows["modes"]) == ["long,short,vertical"] * 2
    assert list(rows["grid_points"]) == [6 ** 3] * 2  # the verdict's grid for three modes
    assert rows["invariance_error"][1] < rows["invariance_error"][0] / 100
    # the vertical frequency of a small torus is near the linear one, 1 + O(mu, eps^2)
    assert rows["frequency_vertical"][0] == pytest.approx(1.0, abs=1e-3)


def test_rows_describe_the_torus(planar_sweep):
    rows = planar_sweep
    row = by_case(rows, 5, (0.02, 0.005))
    with pytest.warns(SeriesWarning, match="resonance"):  # the 1:3 of Earth-Moon
        model = build_torus_model(EARTH_MOON, ("long", "short"), 5)
    w = model.frequencies([0.02, 0.005])
    assert row["frequency_long"] == w[0] and row["frequency_short"] == w[1]
    assert row["longest_period"] == pytest.approx(2 * math.pi / w[0], rel=1e-15)
    assert row["integration_time"] == row["longest_period"]
    assert math.isnan(row["amplitude_vertical"]) and math.isnan(row["frequency_vertical"])
    assert row["defect"] == pytest.approx(model.defect([0.02, 0.005]), rel=1e-14)
    assert row["jacobi_constant"] == pytest.approx(
        model.torus([0.02, 0.005]).jacobi_constant, rel=1e-15)
    assert row["grid_points"] == 16 ** 2 and row["modes"] == "long,short"
    # the invariance error is what the verdict's function measures on the same grid
    inv, rms = torus_verdict.invariance_error(model, [0.02, 0.005])
    assert row["invariance_error"] == inv and row["invariance_rms"] == rms
    assert 0.0 < rms <= inv
    # the smallest divisor: the near 1:3 commensurability -3 w_long + w_short of Earth-Moon
    assert row["smallest_divisor"] == pytest.approx(0.0627, abs=5e-4)
    assert "resonance" in row["warnings"] and math.isnan(row["frequency_error"])
    # the predicted figure tracks the measured one (the calibrated 0.06-2.4 of the torus docs)
    ratio = rows["invariance_error"] / rows["defect"]
    assert np.all((ratio > 0.06) & (ratio < 2.4)), ratio


def test_frequency_analysis_with_periods():
    rows = torus_studies.torus_convergence_sweep(EARTH_MOON, "long,short", [7], [0.01],
                                                 periods=50)
    row = rows[0]
    assert row["status"] == "ok" and 0.0 < row["frequency_error"] < 1e-8
    assert row["invariance_error"] < 1e-9


def test_failed_torus_is_a_row_and_the_sweep_goes_on():
    rows = torus_studies.torus_convergence_sweep(EARTH_MOON, "long,short", [3, 5],
                                                 [0.01, 0.3])
    assert list(rows["status"]) == ["ok", "failed", "ok", "failed"]
    for row in rows[[1, 3]]:
        assert row["message"].startswith("series: the order-") and "past the series' reach" \
            in row["message"]
        assert math.isnan(row["invariance_error"]) and row["defect"] > 1.0
        assert math.isnan(row["longest_period"]) and row["grid_points"] == 0
        assert row["frequency_long"] > 0.0  # the series' frequencies are still reported
    assert rows["invariance_error"][2] < 1e-6


def test_failed_build_is_rows(monkeypatch):
    real = torus_studies.build_torus_model

    def resonant(mu, modes, order):
        if order == 4:
            raise NumericalFailure("resonance of the modes at this mass ratio")
        return real(mu, modes, order)

    monkeypatch.setattr(torus_studies, "build_torus_model", resonant)
    rows = torus_studies.torus_convergence_sweep(EARTH_MOON, "long,short", [3, 4, 5],
                                                 [0.005, 0.01])
    assert list(rows["status"]) == ["ok", "ok", "failed", "failed", "ok", "ok"]
    assert all(m.startswith("build: resonance") for m in rows["message"][2:4])
    assert np.isnan(rows["invariance_error"][2:4]).all()
    assert np.isnan(rows["smallest_divisor"][2:4]).all()
    assert list(rows["amplitude_long"][2:4]) == [0.005, 0.01]


def test_failed_integration_is_a_failed_row(monkeypatch):
    monkeypatch.setattr(torus_studies, "invariance_error",
                        lambda *args, **kwargs: (math.inf, math.inf))
    rows = torus_studies.torus_convergence_sweep(EARTH_MOON, "long,short", [3], [0.01])
    assert rows["status"][0] == "failed"
    assert rows["message"][0] == "verification: the integration of a grid point failed"
    assert math.isnan(rows["invariance_error"][0]) and rows["defect"][0] > 0.0


def test_model_built_once_per_order(monkeypatch):
    real, calls = torus_studies.build_torus_model, []

    def counting(*args):
        calls.append(args)
        return real(*args)

    monkeypatch.setattr(torus_studies, "build_torus_model", counting)
    rows = torus_studies.torus_convergence_sweep(EARTH_MOON, "long,short", [3, 5],
                                                 [0.01, 0.02, [0.0, 0.01]])
    assert [order for _, _, order in calls] == [3, 5] and len(rows) == 6
    # one build time per model, shared by its rows
    assert len(set(rows["build_time"][:3])) == 1 and len(set(rows["build_time"][3:])) == 1


class RefusingExecutor(concurrent.futures.Executor):
    def submit(self, fn, *args, **kwargs):
        raise AssertionError("work started before the input was checked")


@pytest.mark.parametrize("kwargs, match", [
    (dict(orders=[0]), "orders"),
    (dict(orders=[21]), "orders must be an integer >= 1 and <= 20"),
    (dict(orders=[3, 1.5]), "orders"),
    (dict(orders=[]), "orders"),
    (dict(modes="long,long"), "modes"),
    (dict(modes=""), "modes"),
    (dict(modes="long,short,vertical", orders=[12]), "<= 11"),
    (dict(amplitudes=[0.0]), "amplitudes"),
    (dict(amplitudes=[-0.01]), "amplitudes"),
    (dict(amplitudes=[math.nan]), "amplitudes"),
    (dict(amplitudes=[[0.01, 0.01, 0.01]]), "amplitudes vectors need 2 numbers"),
    (dict(amplitudes=[[0.0, 0.0]]), "all 0"),
    (dict(amplitudes=[[0.01, -0.01]]), "amplitudes"),
    (dict(amplitudes=[]), "amplitudes"),
    (dict(amplitudes=["x"]), "amplitudes"),
    (dict(periods=0.0), "periods"),
    (dict(periods=1e9), "periods"),
    (dict(grid=1000), "grid"),
    (dict(mass_ratio=0.05), "mass_ratio|mass ratio|mu"),
    (dict(rtol=0.0), "rtol"),
])
def test_bad_input_before_any_work(kwargs, match):
    args = dict(mass_ratio=EARTH_MOON, modes="long,short", orders=[3], amplitudes=[0.01])
    args.update(kwargs)
    with pytest.raises(InputError, match=match):
        torus_studies.torus_convergence_sweep(executor=RefusingExecutor(), **args)


def test_executor_must_be_an_executor():
    with pytest.raises(InputError, match="executor"):
        torus_studies.torus_convergence_sweep(EARTH_MOON, "long", [3], [0.01],
                                              executor=object())


def test_same_rows_on_an_executor_with_progress():
    args = (EARTH_MOON, "long,short", [3, 5], [0.01, 0.3])
    serial = torus_studies.torus_convergence_sweep(*args)
    seen = []
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        pooled = torus_studies.torus_convergence_sweep(
            *args, executor=pool, progress=lambda done, total: seen.append((done, total)))
    assert_same_rows(serial, pooled)
    counts = [done for done, _ in seen]
    assert seen[-1] == (4, 4) and counts == sorted(counts) and len(seen) == 4


def test_several_mass_ratios_and_master_sets_concatenate():
    mus = [EARTH_MOON, systems.SYSTEMS["sun-jupiter"].mass_ratio]
    rows = torus_studies.torus_convergence_sweep(mus, "long,vertical", [3], [0.01])
    assert list(rows["mass_ratio"]) == mus
    assert math.isnan(rows["amplitude_short"][0]) and rows["amplitude_vertical"][1] == 0.01
    single = torus_studies.torus_convergence_sweep(mus[1], "long,vertical", [3], [0.01])
    assert_same_rows(rows[1:], single)
    planar = torus_studies.torus_convergence_sweep(mus[0], "long,short", [3], [0.01])
    both = np.concatenate([planar, single])  # one schema for every master set
    assert both.dtype == torus_studies.ROW_DTYPE and list(both["modes"]) == [
        "long,short", "long,vertical"]


def test_csv_round_trip_and_plot(planar_sweep, tmp_path):
    failed = torus_studies.torus_convergence_sweep(EARTH_MOON, "long,short", [3], [0.3])
    rows = np.concatenate([planar_sweep, failed])
    path = tmp_path / "tori.csv"
    torus_studies.write_torus_convergence_csv(rows, path, command="test",
                                              parameters=dict(modes="long|short"))
    text = path.read_text()
    assert text.startswith("# l4orbits ") and "# command: test\n" in text
    assert "# parameters: modes=long|short\n" in text
    names, body = results.read_csv(path)
    assert tuple(names) == torus_studies.COLUMNS and len(body) == len(rows)
    back = torus_studies.read_torus_convergence_csv(path)
    assert_same_rows(rows, back)
    for name in TIME_COLUMNS:  # timings too: floats by repr are exact
        assert np.array_equal(rows[name], back[name], equal_nan=True)
    assert back["message"][-1].startswith("series: ") and back["modes"][0] == "long,short"
    # a periodic table is not a torus table, and the other way round
    periodic = studies.convergence_sweep(EARTH_MOON, "long", [1], [0.01])
    studies.write_convergence_csv(periodic, tmp_path / "periodic.csv")
    with pytest.raises(InputError, match="not a torus convergence table"):
        torus_studies.read_torus_convergence_csv(tmp_path / "periodic.csv")
    with pytest.raises(InputError, match="not a convergence table"):
        studies.read_convergence_csv(path)

    ax = torus_studies.plot_torus_convergence(rows)
    # a line per amplitude case and its dashed prediction: 3 + 1 (the failed 0.3 case) cases
    assert len(ax.get_lines()) == 2 * 4
    first = ax.get_lines()[0]
    assert list(first.get_xdata()) == [3, 5, 7]
    assert first.get_ydata()[0] == pytest.approx(
        math.log10(by_case(rows, 3, (0.01, 0.01))["invariance_error"]))
    assert len(ax.get_lines()[6].get_xdata()) == 0  # the failed case has no point
    with pytest.raises(InputError, match="ROW_DTYPE"):
        torus_studies.plot_torus_convergence(periodic)
