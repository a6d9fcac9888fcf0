"""The linear-modes command line: JSON contract, errors, help, paper tables."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from linear_modes import cli, rotors, sandwich, timoshenko

DATA = Path(__file__).resolve().parents[1] / "data"


def run_json(capsys, argv):
    assert cli.main(argv + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_two_dof(capsys):
    out = run_json(capsys, ["two-dof", "--m1", "1", "--m2", "2", "--k1", "3", "--k2", "4"])
    # det(K - w^2 M) = m1 m2 w^4 - (m1 k2 + m2 (k1 + k2)) w^2 + k1 k2 = 2 w^4 - 18 w^2 + 12
    # for m = (1, 2), k = (3, 4): w^2 = (9 -+ sqrt(57)) / 2
    w2 = np.sort(np.roots([2.0, -18.0, 12.0]))
    np.testing.assert_allclose(out["frequencies"], np.sqrt(w2), rtol=1e-14)
    np.testing.assert_allclose(out["ratios"], 4.0 / (4.0 - 2.0 * w2), rtol=1e-13)


@pytest.mark.parametrize("method", ["substitution", "ritz", "exact"])
def test_timoshenko(capsys, method):
    out = run_json(capsys, ["timoshenko", "--thickness-ratio", "0.2", "--modes", "5",
                            "--method", method, "--shear-coefficient", "0.8333333333333334"])
    expected = timoshenko.exact(0.2, 5, 5 / 6, 0.3).frequencies
    np.testing.assert_allclose(out["frequencies"], expected, rtol=1e-12)
    assert out["frequencies"] == sorted(out["frequencies"])


def test_timoshenko_rad_per_s(capsys):
    e_mod, rho, length, ratio = 2e11, 8000.0, 2.0, 0.01
    out = run_json(capsys, ["timoshenko", "--thickness-ratio", "0.01", "--modes", "2",
                            "--method", "exact", "--youngs-modulus", "2e11", "--density", "8000",
                            "--length", "2"])
    # Omega from the frequency equation written here, r^4 e s^2 - (1 + r^2 b^2 (1 + e)) s
    # + b^4 = 0 (kappa = 1, nu = 0.3), then omega = Omega^2 sqrt(E I / (rho A)) / L^2 with
    # I / A = h^2 / 12
    r2, e = ratio ** 2 / 12, 2.6
    omega = []
    for n in (1, 2):
        b2 = (n * np.pi) ** 2
        s1 = min(np.roots([r2 * r2 * e, -(1 + r2 * b2 * (1 + e)), b2 * b2]))
        omega.append(np.sqrt(s1) * np.sqrt(e_mod * (ratio * length) ** 2 / 12 / rho) / length ** 2)
    np.testing.assert_allclose(out["angular_frequencies"], omega, rtol=1e-13)


def test_timoshenko_json_computes_only_what_is_cheap(capsys):
    out = run_json(capsys, ["timoshenko", "--thickness-ratio", "0.001", "--modes", "1500",
                            "--method", "exact"])
    assert set(out["comparison"]) == {"exact", "substitution"}      # no O(N^4) Ritz
    n = 1500
    b2, r2 = (n * np.pi) ** 2, 1e-6 / 12
    s1 = min(np.roots([r2 * r2 * 2.6, -(1 + r2 * b2 * 3.6), b2 * b2]))
    assert out["frequencies"][-1] == pytest.approx(s1 ** 0.25, rel=1e-12)
    out = run_json(capsys, ["timoshenko", "--thickness-ratio", "0.1", "--modes", "3",
                            "--compare"])
    assert set(out["comparison"]) == {"exact", "substitution", "ritz"}
    np.testing.assert_allclose(out["comparison"]["ritz"], out["exact"], rtol=1e-12)


def test_sandwich(capsys):
    out = run_json(capsys, ["sandwich", "--modes", "5", "--method", "ritz"])
    assert np.all(np.abs(np.array(out["frequencies_hz"])
                         - sandwich.PAPER_TABLE3["Substitution method"]) <= 0.5)
    out = run_json(capsys, ["sandwich", "--modes", "2", "--core-shear-modulus", "1e8"])
    ref = sandwich.ritz(2, sandwich.SandwichBeam(core_shear_modulus=1e8)).frequencies_hz
    np.testing.assert_allclose(out["frequencies_hz"], ref, rtol=1e-12)


def test_rotating_mass(capsys):
    out = run_json(capsys, ["rotating-mass", "--mass", "2", "--stiffness", "8", "--speed",
                            "0.5"])
    assert out["forward"] == pytest.approx(1.5, abs=1e-13)
    assert out["backward"] == pytest.approx(2.5, abs=1e-13)


ROTOR_ARGS = ["--mass", "10", "--jt", "0.8", "--jp", "0.3", "--d11", "1e5", "--d12", "2e3",
              "--d22", "5e3"]


def test_rotor(capsys):
    out = run_json(capsys, ["rotor", "--speed", "100"] + ROTOR_ARGS)
    eig = rotors.rotor_eigen(100.0, 10.0, 0.8, 0.3, 1e5, 2e3, 5e3)
    np.testing.assert_allclose(out["forward"], eig.forward, rtol=1e-12)
    np.testing.assert_allclose(out["backward"], eig.backward, rtol=1e-12)


def test_campbell_plot(capsys, tmp_path):
    plot = tmp_path / "c.png"
    out = run_json(capsys, ["campbell", *ROTOR_ARGS, "--max-speed", "150", "--points", "11",
                            "--orders", "1,2", "--plot", str(plot)])
    assert plot.stat().st_size > 1000
    assert len(out["speeds"]) == 11 and np.array(out["forward"]).shape == (11, 2)
    assert {c["order"] for c in out["critical_speeds"]} == {1.0, 2.0}


@pytest.mark.parametrize("argv, word", [
    (["two-dof", "--m1", "0", "--m2", "1", "--k1", "1", "--k2", "1"], "--m1"),
    (["two-dof", "--m1", "1", "--m2", "1", "--k1", "1", "--k2", "-2"], "--k2"),
    (["timoshenko", "--thickness-ratio", "1.2", "--modes", "3"], "--thickness-ratio"),
    (["timoshenko", "--thickness-ratio", "0", "--modes", "3"], "--thickness-ratio"),
    (["timoshenko", "--thickness-ratio", "-0.1", "--modes", "3"], "--thickness-ratio"),
    (["timoshenko", "--thickness-ratio", "1e-7", "--modes", "3"], ">= 1e-06"),
    (["timoshenko", "--thickness-ratio", "0.1", "--modes", "3", "--poisson", "0.5"],
     "--poisson"),
    (["timoshenko", "--thickness-ratio", "0.1", "--modes", "3", "--poisson", "-1"], "--poisson"),
    (["timoshenko", "--thickness-ratio", "0.1", "--modes", "3", "--length", "2"],
     "--youngs-modulus"),
    (["rotor", "--speed", "-1", "--mass", "1", "--jt", "1", "--jp", "1", "--d11", "1",
      "--d12", "0.1", "--d22", "1"], "--speed"),
    (["rotating-mass", "--mass", "1", "--stiffness", "1", "--speed", "-2"], "--speed"),
    (["campbell", "--mass", "1", "--jt", "1", "--jp", "1", "--d11", "1", "--d12", "0.1",
      "--d22", "1", "--max-speed", "10", "--orders", "-1,2"], "--orders"),
    (["campbell", "--mass", "1", "--jt", "1", "--jp", "1", "--d11", "1", "--d12", "0.1",
      "--d22", "1", "--max-speed", "10", "--plot", "/nonexistent-dir/x.png"], "--plot"),
    (["campbell", "--mass", "1", "--jt", "1", "--jp", "1", "--d11", "1", "--d12", "0.1",
      "--d22", "1", "--max-speed", "10", "--points", "1"], "--points"),
    (["paper-tables", "--out", "/nonexistent-dir"], "--out"),
    (["timoshenko", "--thickness-ratio", "0.1", "--modes", "0"], "--modes"),
    (["sandwich", "--modes", "0"], "--modes"),
    (["sandwich", "--modes", "2", "--face-thickness", "-1"], "--face-thickness"),
    (["rotating-mass", "--mass", "-1", "--stiffness", "1"], "--mass"),
    (["rotating-mass", "--mass", "1", "--stiffness", "0"], "--stiffness"),
    (["rotor", "--mass", "1", "--jt", "0", "--jp", "1", "--d11", "1", "--d12", "0.1",
      "--d22", "1"], "--jt"),
    (["timoshenko", "--thickness-ratio", "abc", "--modes", "3"], "--thickness-ratio"),
])
def test_bad_input_is_one_line_exit_2(capsys, argv, word):
    with pytest.raises(SystemExit) as exc:
        sys.exit(cli.main(argv))
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and word in err and "Traceback" not in err


def test_negative_coupling_and_crossing_through_the_cli(capsys):
    # --d12 -2e3 reaches the validator (argparse alone takes -2e3 for an option)
    out = run_json(capsys, ["rotor", "--speed", "100", *ROTOR_ARGS[:-4], "--d12", "-2e3",
                            "--d22", "5e3"])
    # the spectrum does not depend on the sign of D12 (phi -> -phi)
    eig = rotors.rotor_eigen(100.0, 10.0, 0.8, 0.3, 1e5, 2e3, 5e3)
    np.testing.assert_allclose(out["forward"], eig.forward, rtol=1e-12)
    # the reviewer's reproducer: the translational and tilt lines cross at Omega = 100 rad/s
    out = run_json(capsys, ["campbell", "--mass", "10", "--jt", "0.8", "--jp", "0.3", "--d11",
                            "1e5", "--d12", "0", "--d22", "5e3", "--max-speed", "200.00001",
                            "--points", "3"])
    speed = 100.000005
    tilt = (speed * 0.3 + np.sqrt((speed * 0.3) ** 2 + 4 * 0.8 * 5e3)) / 1.6
    np.testing.assert_allclose(out["forward"][1], [100.0, tilt], rtol=1e-14)


def test_bad_plot_path_fails_before_computing(capsys, monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("computed before checking --plot")

    monkeypatch.setattr(rotors, "campbell", never)
    assert cli.main(["campbell", *ROTOR_ARGS, "--max-speed", "10", "--plot",
                     "/nonexistent-dir/x.png"]) == 2
    assert "--plot" in capsys.readouterr().err


def test_sandwich_extreme_scales_exit_1(capsys):
    assert cli.main(["sandwich", "--modes", "2", "--length", "1e-300"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "length" in err and "Traceback" not in err


def test_help_states_units_and_defaults(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["timoshenko", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    assert "default 1" in text and "default 0.3" in text and "Omega" in text
    with pytest.raises(SystemExit):
        cli.main(["sandwich", "--help"])
    text = capsys.readouterr().out
    assert "Hz" in text and "default 2.2e+07" in text and "Pa" in text


def test_python_dash_m():
    done = subprocess.run([sys.executable, "-m", "linear_modes", "rotating-mass", "--mass", "1",
                           "--stiffness", "4", "--speed", "0.5", "--json"],
                          capture_output=True, text=True, check=True)
    assert json.loads(done.stdout)["backward"] == pytest.approx(2.5, abs=1e-13)


def data_rows(path):
    with open(path) as fh:
        lines = fh.read().splitlines()
    comments = [line for line in lines if line.startswith("#")]
    return comments, list(csv.DictReader(line for line in lines if not line.startswith("#")))


def test_paper_tables_regenerate(tmp_path, capsys):
    assert cli.main(["paper-tables", "--out", str(tmp_path)]) == 0
    for name in ("paper_table1.csv", "paper_table3.csv"):
        comments, rows = data_rows(tmp_path / name)
        assert any("linear-modes paper-tables" in c for c in comments)
        assert any("l4orbits" in c for c in comments)
        # the committed copy in data/ holds the same rows
        assert data_rows(DATA / name)[1] == rows
    _, t1 = data_rows(tmp_path / "paper_table1.csv")
    assert len(t1) == 60
    row = next(r for r in t1 if r["thickness_ratio"] == "0.2" and r["mode"] == "1"
               and r["paper_row"] == "Ref. [18]")
    assert float(row["package"]) == pytest.approx(3.0453, abs=0.5e-4)
    assert float(row["difference"]) == pytest.approx(float(row["package"]) - 3.0453, abs=1e-6)
    _, t3 = data_rows(tmp_path / "paper_table3.csv")
    assert [r["agrees"] for r in t3 if r["paper_row"] == "Substitution method"] == ["yes"] * 5
    assert not list(tmp_path.glob(".tmp-*"))
