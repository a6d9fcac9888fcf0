"""The `orbits torus` command: JSON contract, the torus through a state, CSV, plot, units and
the error paths."""

import json
import math
import warnings

import numpy as np
import pytest

from orbits.cli import main
from orbits.model import systems
from orbits.plumbing.errors import SeriesWarning
from orbits.plumbing.results import read_csv
from orbits.series.torus import build_torus_model
from orbits.series.torus_verdict import angle_grid
from reference import EARTH_MOON
from reference import cr3bp as ref
from cli_helpers import exit_code

FAST = ("--periods", "30", "--grid", "4")


def run_json(capsys, *argv):
    assert main(["torus", *argv, "--json"]) == 0
    captured = capsys.readouterr()
    return json.loads(captured.out), captured.err


def model(modes, order):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SeriesWarning)
        return build_torus_model(EARTH_MOON, modes, order)


def test_json_contract(capsys):
    out, err = run_json(capsys, "--modes", "long,short", "--amplitudes", "0.01,0.005",
                        "--angles", "0.5,-1", "--order", "9", *FAST)
    assert out["modes"] == ["long", "short"] and out["order"] == 9
    assert out["mass_ratio"] == EARTH_MOON and out["system"] == "earth-moon"
    # the state is the API's torus at those angles, and C is the hand-written formula's
    api = model(("long", "short"), 9).torus([0.01, 0.005], [[0.5, -1.0]])
    assert out["state"] == api.states[0].tolist()
    assert out["jacobi_constant"] == pytest.approx(ref.jacobi_constant(out["state"],
                                                                       EARTH_MOON), abs=1e-14)
    w_long, w_short = ref.l4_frequencies(EARTH_MOON)
    assert out["frequencies"] == pytest.approx([w_long, w_short], rel=1e-3)
    assert out["periods"] == pytest.approx(2 * np.pi / np.array(out["frequencies"]), rel=1e-15)
    v = out["verdict"]
    assert v["status"] == "ok" and v["invariance_error"] < 1e-11 and v["grid_points"] == 16
    # NAFF over 30 long periods resolves the frequencies to about 1e-8 (1e-15 over 1000)
    assert max(v["frequency_errors"]) < 1e-7
    assert out["elements"] == {"libration": 0.01, "epicycle": 0.005}
    assert np.shape(out["torsion"]) == (2, 2)
    assert out["smallest_divisor"]["harmonic"] in ([-2, 1], [2, -1])
    # the 1:3 near-resonance of Earth-Moon is a warning, on stderr and in the JSON
    assert "low-order resonance" in err and out["warnings"]


def test_state_gives_the_torus_through_it(capsys):
    m = model(("long", "short", "vertical"), 7)
    amps, angles = [0.01, 0.004, 0.02], [1.0, -0.5, 2.0]
    state = m.torus(amps, [angles]).states[0]
    out, _ = run_json(capsys, "--modes", "long,short,vertical", "--order", "7", "--state",
                      *[repr(float(v)) for v in state], *FAST)
    assert out["amplitudes"] == pytest.approx(amps, abs=1e-15)
    assert out["angles"] == pytest.approx(angles, abs=1e-12)
    assert out["state"] == pytest.approx(list(state), abs=2e-16)
    fit = out["fit"]
    assert fit["residual"] < 1e-14 and fit["state"] == list(state)
    assert fit["measured_amplitudes"] == pytest.approx(amps, abs=1e-8)
    assert np.allclose(fit["measured_frequencies"], out["frequencies"], rtol=1e-7, atol=0)
    assert set(out["elements"]) == {"libration", "epicycle", "inclination"}


def test_csv_grid_and_units(tmp_path, capsys):
    path = tmp_path / "torus.csv"
    sj = systems.SYSTEMS["sun-jupiter"]
    amp_km = 0.01 * sj.length_km
    out, _ = run_json(capsys, "--system", "sun-jupiter", "--modes", "short,long",
                      "--amplitudes", f"{amp_km!r},{amp_km / 2!r}", "--units", "km-s",
                      "--order", "7", "--csv", str(path), *FAST)
    assert out["amplitudes_nd"] == pytest.approx([0.01, 0.005], rel=1e-15)
    assert out["csv"] == str(path)
    text = path.read_text()
    assert "# command: orbits torus" in text and "units: km-s" in text
    columns, rows = read_csv(path)
    assert columns == ["theta_short", "theta_long", "x", "y", "vx", "vy"]
    values = np.array(rows, dtype=float)
    assert values.shape == (16, 6)
    assert np.array_equal(values[:, :2], angle_grid(4, 2))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SeriesWarning)
        m = build_torus_model(sj.mass_ratio, ("short", "long"), 7)
    nd = m.state([0.01, 0.005], values[:, :2])
    scale = np.repeat([sj.length_km, sj.length_km / sj.time_s], 2)
    assert np.allclose(values[:, 2:], nd * scale, rtol=1e-14, atol=0)


def test_plot(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    path = tmp_path / "torus.png"
    out, _ = run_json(capsys, "--modes", "long,short", "--amplitudes", "0.01,0.01",
                      "--order", "5", "--plot", str(path), *FAST)
    assert out["plot"] == str(path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_text_output(capsys):
    assert main(["torus", "--modes", "long", "--amplitudes", "0.02", "--order", "9",
                 *FAST]) == 0
    text = capsys.readouterr().out
    assert "long (libration): amplitude 0.02" in text and "verdict ok" in text


@pytest.mark.parametrize("argv, flag", [
    (["--modes", "long,long", "--amplitudes", "0.01,0.01"], "--modes"),
    (["--modes", "long,short", "--amplitudes", "0.01"], "--amplitudes needs 2"),
    (["--modes", "long,short"], "--amplitudes"),
    (["--modes", "long,short", "--amplitudes", "0.01,-0.01"], "--amplitudes must be >= 0"),
    (["--modes", "long,short", "--amplitudes", "0,0"], "not all be 0"),
    (["--modes", "long,vertical", "--amplitudes", "0.01,0.01", "--order", "13"],
     "--order must be <= 12"),
    (["--modes", "long,vertical", "--state", "0.48", "0.87", "0", "0", "0", "0"],
     "--modes long,short,vertical"),
    (["--modes", "long,short", "--state", "0.48", "0.87", "0", "0", "--amplitudes",
      "0.01,0.01"], "not both"),
    (["--modes", "long,short,vertical", "--amplitudes", "0.01,0.01,0.01", "--grid", "50"],
     "--grid must be <= 46"),
    (["--system", "pluto-charon", "--amplitudes", "0.01,0.01"], "--system"),
    (["--modes", "long,short", "--state", "1.5", "0.87", "0", "0"],
     "--state must lie within 0.5 of L4"),
    (["--amplitudes", "0.01,0.01", "--periods", "1e7"], "--periods must be at most"),
])
def test_bad_input_exits_2(argv, flag, capsys):
    assert exit_code(["torus", *argv]) == 2
    err = capsys.readouterr().err
    assert flag in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_refusals_exit_1(capsys):
    # w_short = 3 w_long at mu (1 - mu) = 1/75: the series does not exist
    mu = 0.5 * (1.0 - math.sqrt(1.0 - 4.0 / 75.0))
    assert exit_code(["torus", "--mass-ratio", repr(mu), "--amplitudes", "0.01,0.01",
                      "--order", "3"]) == 1
    assert "resonance" in capsys.readouterr().err
    # predicted poor, measured useless: the verdict refuses it
    assert exit_code(["torus", "--amplitudes", "0.2,0.2", "--order", "9", "--periods", "5",
                      "--grid", "3"]) == 1
    err = capsys.readouterr().err
    assert "failed its verification" in err and "Traceback" not in err
