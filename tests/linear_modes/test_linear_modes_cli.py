"""The linear-modes command line: JSON contract, errors, help, paper tables."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from linear_modes import campbell, cli, rotors, sandwich, timoshenko
from linear_modes.cli import sandwich as sandwich_command
from linear_modes.cli import timoshenko as timoshenko_command

DATA = Path(__file__).resolve().parents[2] / "data"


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

    monkeypatch.setattr(campbell, "campbell", never)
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
        # regression check: the committed copy in data/ holds the same rows (the values
        # themselves are checked against the paper and the closed forms below and in
        # test_linear_modes_timoshenko / _sandwich)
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


# ---------------------------------------------------------------- bounds and clean failures

def one_line_error(capsys, argv, status):
    try:
        code = cli.main(argv)
    except SystemExit as exc:            # argparse's refusal of an option
        code = exc.code
    assert code == status
    captured = capsys.readouterr()
    err = captured.err
    assert err.count("\n") == 1 and "Traceback" not in err and "Warning" not in err, err
    assert ".py" not in err, err             # no file paths of the package
    return err


@pytest.mark.parametrize("argv, words", [
    (["campbell", *ROTOR_ARGS, "--max-speed", "10", "--points", "100000000"],
     ["--points", "<= 10000", "time"]),
    (["timoshenko", "--thickness-ratio", "0.1", "--modes", "1000000"],
     ["--modes", "<= 5000", "time"]),
    (["timoshenko", "--thickness-ratio", "0.1", "--modes", "201", "--method", "ritz"],
     ["--modes", "<= 200", "--method ritz", "O(N^4)"]),
    (["timoshenko", "--thickness-ratio", "0.1", "--modes", "300", "--compare"],
     ["--modes", "<= 200", "--compare"]),
    (["sandwich", "--modes", "1000000"], ["--modes", "<= 2000"]),
    (["sandwich", "--modes", "201", "--method", "ritz"], ["--modes", "<= 200"]),
    (["campbell", *ROTOR_ARGS, "--max-speed", "10", "--orders",
      ",".join(["1"] * 101)], ["--orders", "at most 100"]),
    (["rotor", "--speed", "1", "--mass", "1", "--jt", "1", "--jp", "1", "--d11", "1",
      "--d12", "2", "--d22", "1"], ["--d11, --d12, --d22", "positive definite"]),
])
def test_size_bounds_and_cross_checks_exit_2(capsys, argv, words):
    err = one_line_error(capsys, argv, 2)
    assert all(word in err for word in words), err


def test_bounds_are_checked_before_any_work(capsys, monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("computed before checking --modes")

    monkeypatch.setitem(timoshenko.METHODS, "substitution", never)
    monkeypatch.setitem(timoshenko.METHODS, "ritz", never)
    one_line_error(capsys, ["timoshenko", "--thickness-ratio", "0.1", "--modes", "201",
                            "--compare"], 2)


@pytest.mark.parametrize("argv, words", [
    (["rotor", "--speed", "1e300", *ROTOR_ARGS], ["numerical failure", "--speed", "--jp"]),
    (["rotor", "--speed", "1e10", *ROTOR_ARGS], ["eigenproblem", "slowest whirl", "--speed"]),
    (["rotating-mass", "--mass", "1", "--stiffness", "1", "--speed", "1e300"],
     ["numerical failure", "--speed"]),
    (["campbell", *ROTOR_ARGS, "--max-speed", "1e300", "--points", "3"],
     ["numerical failure", "--max-speed"]),
    (["timoshenko", "--thickness-ratio", "0.1", "--modes", "3", "--shear-coefficient",
      "1e-300"], ["numerical failure", "--shear-coefficient"]),
    (["sandwich", "--modes", "2", "--length", "1e-300"], ["numerical failure", "--length"]),
    (["two-dof", "--m1", "1e-300", "--m2", "1e-300", "--k1", "1e300", "--k2", "1e300"],
     ["numerical failure"]),
])
def test_absurd_scales_are_numerical_failures_exit_1(capsys, argv, words):
    err = one_line_error(capsys, argv, 1)
    assert all(word in err for word in words), err
    assert "_" not in err.split("options:")[-1]      # flags, not Python parameter names


def test_absurd_speed_in_a_fresh_process_prints_one_line():
    done = subprocess.run([sys.executable, "-m", "linear_modes", "rotor", "--speed", "1e300",
                           *ROTOR_ARGS], capture_output=True, text=True)
    assert done.returncode == 1 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and "--speed" in done.stderr
    assert "Warning" not in done.stderr and ".py" not in done.stderr


def test_unwritable_plot_targets(capsys, tmp_path, monkeypatch):
    argv = ["campbell", *ROTOR_ARGS, "--max-speed", "150", "--points", "3", "--plot"]
    err = one_line_error(capsys, argv + [str(tmp_path)], 2)            # a directory
    assert "--plot" in err and "directory" in err
    err = one_line_error(capsys, argv + [str(tmp_path / "c.txt")], 2)  # not a figure format
    assert "--plot" in err
    # a directory check_outputs lets through but the write fails (the tests may run as root,
    # for whom no permission bit refuses): exit 1, one line, nothing left behind
    from orbits.plumbing import files

    real_open = files.os.open

    def refuse(path, *args, **kwargs):
        if os.path.basename(path).startswith(".tmp-"):  # the temporary file beside the target
            raise PermissionError(13, "Permission denied", path)
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(files.os, "open", refuse)
    err = one_line_error(capsys, argv + [str(tmp_path / "c.png")], 1)
    assert "cannot write" in err and "Permission denied" in err
    assert list(tmp_path.iterdir()) == []


def test_paper_tables_output_directory(capsys, tmp_path, monkeypatch):
    # a missing --out directory is created, as `orbits data` does
    out = tmp_path / "new" / "tables"
    assert cli.main(["paper-tables", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["paper_table1.csv", "paper_table3.csv"]
    capsys.readouterr()
    # --out naming a file, or a table's path taken by a directory: refused before computing
    monkeypatch.setattr("linear_modes.tables.table1_rows",
                        lambda: pytest.fail("computed before checking --out"))
    (tmp_path / "file").write_text("x")
    err = one_line_error(capsys, ["paper-tables", "--out", str(tmp_path / "file")], 2)
    assert "--out" in err and "file" in err
    blocked = tmp_path / "blocked"
    (blocked / "paper_table3.csv").mkdir(parents=True)
    err = one_line_error(capsys, ["paper-tables", "--out", str(blocked)], 2)
    assert "--out" in err and "directory" in err
    assert [p.name for p in blocked.iterdir()] == ["paper_table3.csv"]


def test_paper_tables_write_failure_leaves_old_files(capsys, tmp_path, monkeypatch):
    assert cli.main(["paper-tables", "--out", str(tmp_path)]) == 0
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    capsys.readouterr()
    from orbits.plumbing import files
    real = files.os.replace
    calls = []

    def fail_second(src, dst):
        calls.append(dst)
        if len(calls) == 1:
            raise OSError(28, "No space left on device", dst)
        return real(src, dst)

    monkeypatch.setattr(files.os, "replace", fail_second)
    err = one_line_error(capsys, ["paper-tables", "--out", str(tmp_path)], 1)
    assert "No space left" in err
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before   # no .tmp-* left


def test_cli_copies_of_defaults_agree_with_the_library():
    # the command modules repeat a few constants so that --help imports no science module
    assert timoshenko_command.MIN_THICKNESS_RATIO == timoshenko.MIN_THICKNESS_RATIO
    assert timoshenko_command.DEFAULT_SHEAR_COEFFICIENT == timoshenko.DEFAULT_SHEAR_COEFFICIENT
    assert timoshenko_command.DEFAULT_POISSON == timoshenko.DEFAULT_POISSON
    assert set(timoshenko_command.METHODS) == set(timoshenko.METHODS)
    assert set(sandwich_command.METHODS) == set(sandwich.METHODS)
    beam = sandwich.SandwichBeam()
    for name, _, _, default in sandwich_command.OPTIONS:
        assert getattr(beam, name) == default


LOADED = "import sys; {}; print(sorted(m for m in sys.modules if m.split('.')[0] in " \
         "('numba', 'llvmlite', 'orbits', 'linear_modes', 'matplotlib', 'scipy')))"


@pytest.mark.parametrize("code", ["import linear_modes",
                                  "from linear_modes import cli; "
                                  "cli.main(['--help']) if False else None",
                                  "import linear_modes.cli"])
def test_import_loads_no_numba_and_no_orbits_science(code):
    done = subprocess.run([sys.executable, "-c", LOADED.format(code)], capture_output=True,
                          text=True, check=True)
    loaded = eval(done.stdout)
    assert not [m for m in loaded if m.split(".")[0] in ("numba", "llvmlite", "matplotlib")]
    assert all(m == "orbits" or m.startswith("orbits.plumbing") for m in loaded
               if m.startswith("orbits")), loaded
    assert not [m for m in loaded if m.startswith("linear_modes.")
                and m.split(".")[1] in ("rotors", "campbell", "timoshenko", "sandwich", "discrete")]


@pytest.mark.parametrize("argv", [["--help"], ["rotor", "--help"], ["campbell", "--help"],
                                  ["timoshenko", "--help"]])
def test_help_loads_no_numba_and_no_science_module(argv):
    code = ("import sys, runpy; sys.argv = ['linear-modes'] + {!r}\n"
            "try:\n    runpy.run_module('linear_modes', run_name='__main__')\n"
            "except SystemExit:\n    pass\n"
            "print('LOADED', sorted(m for m in sys.modules if m.split('.')[0] in "
            "('numba', 'llvmlite', 'orbits', 'linear_modes', 'scipy')))").format(argv)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    loaded = eval(done.stdout.split("LOADED", 1)[1])
    assert not [m for m in loaded if m.split(".")[0] in ("numba", "llvmlite", "scipy")], loaded
    assert all(m == "orbits" or m.startswith("orbits.plumbing") for m in loaded
               if m.startswith("orbits")), loaded
    assert "usage" in done.stdout
