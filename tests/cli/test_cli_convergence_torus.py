"""``orbits convergence --modes ...``: the torus convergence study on the command line (CSV,
plot, JSON, units, bad input with exit 2 naming the flag)."""

import json
import math
import os

import numpy as np
import pytest

from orbits import cli
from orbits.model import systems
from orbits.products import torus_studies

from reference import EARTH_MOON
from cli_helpers import assert_refused, exit_code


def test_torus_study_csv_plot_and_json(tmp_path, capsys):
    csv_path, png = tmp_path / "tori.csv", tmp_path / "tori.png"
    argv = ["convergence", "--system", "earth-moon", "--modes", "long,short", "--orders", "3,5",
            "--amplitudes", "0.01,0.02:0.005", "--csv", str(csv_path), "--plot", str(png),
            "--json"]
    assert cli.main(argv) == 0
    out, err = capsys.readouterr()
    # no progress bar off a terminal, the model's warnings kept on the rows (a first use of
    # the kernels in this process may say that it compiles them)
    assert [line for line in err.splitlines() if not line.startswith("orbits: compiling")] == []
    payload = json.loads(out)
    assert payload["modes"] == ["long", "short"] and payload["failed"] == 0
    rows = payload["rows"]
    assert [(r["order"], r["amplitude_long"], r["amplitude_short"]) for r in rows] == [
        (3, 0.01, 0.01), (3, 0.02, 0.005), (5, 0.01, 0.01), (5, 0.02, 0.005)]
    assert rows[0]["amplitude_vertical"] is None and rows[0]["frequency_error"] is None
    assert rows[2]["invariance_error"] < rows[0]["invariance_error"] / 100
    lines = csv_path.read_text().splitlines()
    assert lines[0].startswith("# l4orbits ") and "tori" in lines[0]
    command = next(line for line in lines if line.startswith("# command: "))
    assert ("orbits convergence --mass-ratio 0.012150585609624 --modes long,short --orders 3,5"
            " --amplitudes 0.01:0.01,0.02:0.005") in command
    table = torus_studies.read_torus_convergence_csv(csv_path)
    assert list(table["invariance_error"]) == [r["invariance_error"] for r in rows]
    assert png.stat().st_size > 20000
    assert sorted(os.listdir(tmp_path)) == ["tori.csv", "tori.png"]


def test_torus_study_text_periods_and_failures(tmp_path, capsys):
    csv_path = tmp_path / "tori.csv"
    argv = ["convergence", "--mass-ratio", repr(EARTH_MOON), "--modes", "long,vertical",
            "--orders", "5", "--amplitudes", "0.01,0.5", "--periods", "30", "--csv",
            str(csv_path), "--quiet"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "Torus of long,vertical" in out and "1 failed" in out and "failed: series:" in out
    assert "NAFF frequency error" in out
    rows = torus_studies.read_torus_convergence_csv(csv_path)
    assert list(rows["status"]) == ["ok", "failed"]
    assert 0.0 < rows["frequency_error"][0] < 1e-7 and math.isnan(rows["frequency_error"][1])


def test_torus_study_amplitudes_in_units(tmp_path, capsys):
    length_km = systems.SYSTEMS["earth-moon"].length_km
    argv = ["convergence", "--system", "earth-moon", "--modes", "long,short", "--orders", "3",
            "--amplitudes", f"{0.01 * length_km!r}", "--units", "km-s", "--csv",
            str(tmp_path / "t.csv"), "--json"]
    assert cli.main(argv) == 0
    row = json.loads(capsys.readouterr().out)["rows"][0]
    assert row["amplitude_long_nd"] == pytest.approx(0.01, rel=1e-14)
    assert row["amplitude_long"] == pytest.approx(0.01 * length_km, rel=1e-14)
    # the period in seconds is the nondimensional one times the time unit
    time_s = systems.SYSTEMS["earth-moon"].time_s
    assert row["longest_period"] == pytest.approx(row["longest_period_nd"] * time_s, rel=1e-14)
    table = torus_studies.read_torus_convergence_csv(tmp_path / "t.csv")
    assert table["amplitude_long"][0] == pytest.approx(0.01, rel=1e-14)  # the CSV stays nd


@pytest.mark.parametrize("change, match", [
    (["--modes", "long,long"], "--modes must be"),
    (["--modes", "radial"], "--modes must be"),
    (["--orders", "21"], "--orders must be integers from 1 to 20 for --modes long,short"),
    (["--modes", "long,short,vertical", "--orders", "12"], "from 1 to 11"),
    (["--amplitudes", "0.01:0.01:0.01"], "--amplitudes vectors need 2 numbers"),
    (["--amplitudes", "0:0"], "--amplitudes vectors must not be all 0"),
    (["--amplitudes", "0"], "--amplitudes must be > 0"),
    (["--amplitudes", "0.01:x"], "--amplitudes must be numbers"),
    (["--amplitudes", "0.01:nan"], "--amplitudes must be finite"),
    (["--amplitudes", "1:1:1:1"], "at most 3 numbers"),
    (["--correct"], "--correct applies to --family"),
    (["--periods", "0"], "--periods"),
    (["--periods", "1e9"], "--periods"),
    (["--family", "long"], "not allowed with argument --modes"),
])
def test_torus_study_bad_input(tmp_path, capsys, change, match):
    csv_path = tmp_path / "t.csv"
    argv = ["convergence", "--modes", "long,short", "--orders", "3", "--amplitudes", "0.01",
            "--csv", str(csv_path)] + change
    assert_refused(capsys, argv, match, csv_path)


@pytest.mark.parametrize("change, match", [
    (["--amplitudes", "0.01:0.02"], "--amplitudes vectors A1:A2 apply to --modes"),
    (["--periods", "10"], "--periods applies to --modes"),
])
def test_family_study_refuses_the_torus_options(tmp_path, capsys, change, match):
    argv = ["convergence", "--family", "long", "--orders", "3", "--amplitudes", "0.01",
            "--csv", str(tmp_path / "c.csv")] + change
    assert exit_code(argv) == 2
    assert match in capsys.readouterr().err
    assert not (tmp_path / "c.csv").exists()


def test_family_or_modes_is_required(tmp_path, capsys):
    argv = ["convergence", "--orders", "3", "--amplitudes", "0.01", "--csv",
            str(tmp_path / "c.csv")]
    assert exit_code(argv) == 2
    assert "one of the arguments --family --modes is required" in capsys.readouterr().err


def test_unwritable_csv_refused_before_the_sweep(tmp_path, capsys, monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("the sweep ran before the outputs were checked")

    monkeypatch.setattr(torus_studies, "torus_convergence_sweep", refuse)
    argv = ["convergence", "--modes", "long,short", "--orders", "3", "--amplitudes", "0.01",
            "--csv", str(tmp_path / "missing" / "t.csv")]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--csv" in err


def test_workers_match_serial(tmp_path, capsys):
    base = ["convergence", "--modes", "long,short", "--orders", "3,5", "--amplitudes",
            "0.01,0.3", "--quiet"]
    assert cli.main(base + ["--csv", str(tmp_path / "serial.csv")]) == 0
    assert cli.main(base + ["--csv", str(tmp_path / "pool.csv"), "--workers", "2"]) == 0
    capsys.readouterr()
    a = torus_studies.read_torus_convergence_csv(tmp_path / "serial.csv")
    b = torus_studies.read_torus_convergence_csv(tmp_path / "pool.csv")
    for name in ("invariance_error", "defect", "frequency_long"):
        assert np.array_equal(a[name], b[name], equal_nan=True)
    assert list(a["status"]) == list(b["status"]) == ["ok", "failed", "ok", "failed"]
