"""The `orbits l4` command: JSON contract, summary and error paths."""

import json
import subprocess
import sys

import numpy as np
import pytest

from orbits import cli
from orbits.cli import main
from reference import EARTH_MOON
from reference import cr3bp as reference
from cli_helpers import exit_code

KEYS = {"mass_ratio", "family", "order", "amplitude", "frequency", "period", "state",
        "jacobi_constant", "closure_error", "warnings", "reduced_equation"}


def run_json(capsys, *argv):
    assert main(["l4", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_contract(capsys):
    out = run_json(capsys, "--system", "earth-moon", "--family", "short", "--order", "9",
                   "--amplitude", "0.02")
    assert KEYS <= set(out)
    assert out["mass_ratio"] == EARTH_MOON and out["family"] == "short" and out["order"] == 9
    state = np.array(out["state"])
    # the hand-written C of the printed state (JSON floats round-trip exactly, so only the two
    # formulas' rounding separates them: a few ulps of C ~ 3 at most; 1e-15 is 2.25 ulps)
    assert out["jacobi_constant"] == pytest.approx(reference.jacobi_constant(state, EARTH_MOON),
                                                   abs=1e-15)
    # synodic frame: about 0.02-0.03 from L4
    assert 0.015 < np.linalg.norm(state[:2] - reference.l4(EARTH_MOON)[:2]) < 0.04
    assert out["closure_error"] < 1e-10 and out["warnings"] == []
    # S1 is the squared short-period frequency of the L4 linearisation (closed form)
    mu = EARTH_MOON
    w_short2 = (1 + np.sqrt(1 - 27 * mu * (1 - mu))) / 2
    assert out["reduced_equation"]["paper"]["S1"] == pytest.approx(w_short2, rel=1e-13)
    terms = {(i, j): c for i, j, c in out["reduced_equation"]["terms"]}
    assert set(terms) == {(i, d - i) for d in range(1, 10) for i in range(d + 1)}


def test_correct_reports_errors_against_true_orbit(capsys):
    out = run_json(capsys, "--mass-ratio", "0.001", "--family", "long", "--order", "3",
                   "--amplitude", "0.01", "--correct")
    assert 1e-10 < abs(out["period_error"]) < 1e-7
    assert 1e-9 < out["state_error"] < 1e-5
    assert out["true_period"] == pytest.approx(out["period"], rel=1e-7)


def test_radial_master_and_strict_json(capsys):
    # order 1 has no radius estimate and no divisor: null, not the invalid JSON 'Infinity'
    assert main(["l4", "--order", "1", "--master", "radial", "--amplitude", "0.001", "--json"]) == 0
    text = capsys.readouterr().out
    out = json.loads(text, parse_constant=lambda name: pytest.fail(f"non-JSON constant {name}"))
    assert out["master"] == "radial"
    assert out["radius_of_convergence"] is None and out["small_divisor"] is None


def test_summary_without_json(capsys):
    assert main(["l4", "--order", "3", "--amplitude", "0.01"]) == 0
    text = capsys.readouterr().out
    assert "closure error" in text and "S1 = " in text and "{" not in text


def test_default_main_job_via_console_script():
    proc = subprocess.run([sys.executable, "-m", "orbits", "l4", "--json"], capture_output=True,
                          text=True, check=True)
    out = json.loads(proc.stdout)
    assert out["family"] == "long" and out["mass_ratio"] == EARTH_MOON
    assert out["closure_error"] < 1e-10


@pytest.mark.parametrize("argv, match", [
    (["--order", "0"], "--order"), (["--order", "2.5"], "--order"),
    (["--amplitude", "-0.1"], "--amplitude"), (["--amplitude", "nan"], "--amplitude"),
    (["--amplitude", "0"], "--amplitude"), (["--family", "medium"], "--family"),
    (["--mass-ratio", "0.05"], "Routh"), (["--mass-ratio", "inf"], "--mass-ratio"),
    (["--master", "up"], "--master"), (["--bogus"], "unrecognized"),
    (["--amplitude", "1e-10"], "--amplitude"),
])
def test_bad_input_is_one_line_exit_2(capsys, argv, match):
    assert exit_code(["l4", *argv]) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1 and "Traceback" not in err


def test_amplitude_far_past_convergence_fails_with_exit_1(capsys):
    assert main(["l4", "--order", "9", "--amplitude", "0.5", "--json"]) == 1
    captured = capsys.readouterr()
    assert captured.out == "" and "radius of convergence" in captured.err


def test_warning_on_stderr_and_in_json(capsys):
    # order 9 at eps = 0.25: the integrated closure is well above the 1e-4 warning threshold
    assert main(["l4", "--order", "9", "--amplitude", "0.25", "--json"]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["closure_error"] > 1e-4
    assert any(w.startswith("closure error") for w in out["warnings"])
    for warning in out["warnings"]:  # every warning of the JSON is also a stderr line
        assert f"warning: {warning}\n" in captured.err


def test_spatial_state_on_propagate_and_correct(capsys):
    """A 6-number --state is a spatial state: propagate conserves the spatial Jacobi constant
    (reference formula) and correct returns a periodic vertical orbit with both indices."""
    state = [0.4875, 0.8648, 0.05, -0.0011, 0.0006, 0.0]
    argv = ["propagate", "--state", *map(repr, state), "--time", "3.0", "--json"]
    assert cli.main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["state"]) == 6
    c0 = reference.jacobi_constant(state, EARTH_MOON)
    assert out["jacobi_constant"] == pytest.approx(c0, abs=1e-14)
    assert abs(reference.jacobi_constant(out["state"], EARTH_MOON) - c0) < 1e-12
    expected = reference.flow(state, 3.0, EARTH_MOON)
    assert np.allclose(out["state"], expected, rtol=0, atol=1e-10)
    # the series' vertical orbit, corrected in 3-D
    assert cli.main(["l4", "--family", "vertical", "--order", "9", "--amplitude", "0.1",
                     "--json"]) == 0
    orbit = json.loads(capsys.readouterr().out)
    argv = ["correct", "--state", *map(repr, orbit["state"]), "--period", repr(orbit["period"]),
            "--json"]
    assert cli.main(argv) == 0
    corrected = json.loads(capsys.readouterr().out)
    final = reference.flow(corrected["state"], corrected["period"], EARTH_MOON)
    size = np.linalg.norm(np.subtract(corrected["state"], reference.l4(EARTH_MOON, True)))
    assert np.linalg.norm(final - corrected["state"]) / size < 1e-10
    assert len(corrected["stability_indices"]) == 2
    # the same orbit by the half-period z-symmetric shooting
    assert cli.main(argv + ["--symmetry", "z"]) == 0
    half = json.loads(capsys.readouterr().out)
    assert half["shooting"] == "z" and half["residuals"][-1] <= half["threshold"]
    final = reference.flow(half["state"], half["period"], EARTH_MOON)
    assert np.linalg.norm(final - half["state"]) / size < 1e-10
    # --symmetry x-axis needs a spatial state, and a 5-number state is refused, each in one line
    for bad in (["--symmetry", "x-axis"], None):
        argv = ["correct", "--state", *map(repr, orbit["state"][:5 if bad is None else 4]),
                "--period", "6.28"] + (bad or [])
        try:
            status = cli.main(argv)
        except SystemExit as exc:  # argparse's own refusal
            status = exc.code
        assert status == 2
        assert capsys.readouterr().err.count("\n") == 1


def test_master_is_refused_for_the_vertical_family(capsys):
    # the vertical family's master is z: a --master the series would ignore is refused
    try:
        status = cli.main(["l4", "--family", "vertical", "--master", "radial",
                           "--amplitude", "0.05"])
    except SystemExit as exc:
        status = exc.code
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and "--master" in err


def test_a_closure_limited_by_loose_tolerances_blames_the_integration(capsys):
    # at rtol = atol = 1e-4 the Earth-Moon order-9 orbit at eps 0.02 closes to ~4e-4, while at
    # the verification's tolerances it closes to ~2e-13: the warning names the tolerances
    assert cli.main(["l4", "--amplitude", "0.02", "--rtol", "1e-4", "--atol", "1e-4",
                     "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["closure_error"] > 1e-4
    (warning,) = [w for w in out["warnings"] if "closure error" in w]
    assert "the integration's" in warning and "lower the amplitude" not in warning
    # with the default tolerances the same orbit closes and no closure warning is given
    assert cli.main(["l4", "--amplitude", "0.02", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["closure_error"] < 1e-10 and not any("closure error" in w for w in out["warnings"])
