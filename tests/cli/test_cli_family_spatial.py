"""`orbits family` in 3-D: the JPL-layout CSV and JSON contract, the bifurcations CSV and
--from-bifurcation, exit codes and one-line errors.  Periodicity of the written members is
checked with the scipy integration of the hand-written field (tests/reference)."""

import csv
import json

import numpy as np
import pytest

from orbits.cli import main
from reference import cr3bp as reference
from cli_helpers import exit_code

MU = 0.012150585609624
JPL = ["x", "y", "z", "vx", "vy", "vz", "jacobi_constant", "period"]


def table(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def test_vertical_family_csv_and_json(tmp_path, capsys):
    path = tmp_path / "vertical.csv"
    assert main(["family", "--system", "earth-moon", "--family", "vertical", "--count", "5",
                 "--csv", str(path), "--json"]) == 0
    out = capsys.readouterr()
    payload = json.loads(out.out)
    assert payload["count"] == 5 and payload["stop_kind"] == "count"
    assert payload["family"] == "vertical" and payload["frame"] == "synodic"
    rows = table(path)
    assert list(rows[0])[:8] == JPL
    assert "stability_index_1" in rows[0] and "stability_index_2" in rows[0]
    assert len(rows) == 5
    for row, member in zip(rows, payload["members"]):
        state = np.array([float(row[k]) for k in JPL[:6]])
        period = float(row["period"])
        assert member["period"] == period
        end = reference.flow(state, period, MU, rtol=1e-13, atol=1e-14)
        assert np.linalg.norm(end - state) / np.linalg.norm(
            state - reference.l4(MU, spatial=True)) < 1e-10
        assert float(row["jacobi_constant"]) == pytest.approx(
            reference.jacobi_constant(state, MU), abs=1e-12)
    assert open(path).readline().startswith("# ")  # provenance


def test_bifurcations_written_with_their_type_and_continued(tmp_path, capsys):
    fam, bifs = tmp_path / "v.csv", tmp_path / "bif.csv"
    assert main(["family", "--system", "earth-moon", "--family", "vertical", "--count", "70",
                 "--step", "0.05", "--stop-at", "bifurcation", "--csv", str(fam),
                 "--bifurcations", str(bifs), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["stop_kind"] == "bifurcation"
    rows = table(bifs)
    kinds = [r["kind"] for r in rows]
    assert kinds[-1] == "branch point" and "resonance 1/4" in kinds
    assert [b["kind"] for b in payload["bifurcations"]] == kinds
    point = rows[-1]
    assert float(point["stability_index"]) == pytest.approx(1.0, abs=1e-6)
    # continue the branch from that row
    branch = tmp_path / "branch.csv"
    assert main(["family", "--system", "earth-moon", "--from-bifurcation",
                 f"{bifs}:{len(rows) - 1}", "--count", "4", "--csv", str(branch),
                 "--json"]) == 0
    members = table(branch)
    assert len(members) == 4
    z = [float(m["z_amplitude"]) for m in members]
    assert z[0] == pytest.approx(float(point["z_amplitude"]), abs=0.02)
    # a resonance row is refused
    res = kinds.index("resonance 1/4")
    assert exit_code(["family", "--system", "earth-moon", "--from-bifurcation", f"{bifs}:{res}",
                      "--csv", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a branch point" in err[0]


@pytest.mark.parametrize("argv, words", [
    (["--family", "vertical", "--count", "1"], "--count"),
    (["--family", "vertical", "--from-bifurcation", "x.csv:0"], "exactly one"),
    (["--from-bifurcation", "missing.csv:0"], "cannot read"),
    (["--from-bifurcation", "nocolon"], "PATH:ROW"),
    (["--family", "vertical-branch"], "--family"),  # the family's name is axial
])
def test_bad_input_one_line_exit_2(tmp_path, capsys, monkeypatch, argv, words):
    monkeypatch.chdir(tmp_path)
    code = exit_code(["family", "--system", "earth-moon", *argv, "--csv", "out.csv"])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0] and "Traceback" not in err[0]
    assert not (tmp_path / "out.csv").exists()


def test_max_jacobi_change_holds_in_3d(tmp_path, capsys):
    # the largest step 0.05 changes C by 3e-3 to 1e-2 per member on the vertical family; the
    # limit 1e-4 shortens the steps, checked on the written states by the hand formula
    path = tmp_path / "vertical.csv"
    assert main(["family", "--family", "vertical", "--count", "4", "--step", "0.05",
                 "--max-jacobi-change", "1e-4", "--csv", str(path)]) == 0
    capsys.readouterr()
    rows = table(path)
    jacobi = [reference.jacobi_constant([float(r[k]) for k in JPL[:6]], MU) for r in rows]
    assert len(jacobi) == 4 and 0.0 < np.max(np.abs(np.diff(jacobi))) <= 1e-4


def test_planar_families_take_the_3d_flags(tmp_path, capsys):
    # one continuation: --bifurcations and --stop-at apply to long and short as well, and
    # --spatial is accepted and changes nothing
    paths = [tmp_path / name for name in ("a.csv", "b.csv", "a_bif.csv", "b_bif.csv")]
    for extra, path, bif in ((["--spatial"], paths[0], paths[2]), ([], paths[1], paths[3])):
        assert main(["family", "--family", "short", "--count", "3", "--stop-at", "turning",
                     *extra, "--csv", str(path), "--bifurcations", str(bif)]) == 0
    capsys.readouterr()
    assert table(paths[0]) == table(paths[1]) and len(table(paths[0])) == 3
    assert table(paths[2]) == table(paths[3]) == []


@pytest.mark.parametrize("argv, flag", [
    (["--family", "vertical", "--side", "-1"], "--side"),
    (["--family", "long", "--spatial", "--side", "1"], "--side"),
    (["--family", "long", "--step", "1e-300"], "--step"),
])
def test_flags_that_would_be_ignored_are_refused(tmp_path, capsys, argv, flag):
    assert exit_code(["family", *argv, "--csv", str(tmp_path / "f.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and flag in err
    assert not (tmp_path / "f.csv").exists()


@pytest.mark.slow
def test_axial_family_runs_to_its_pitchfork_and_flags_the_members_inside_the_moon(tmp_path,
                                                                                   capsys):
    # by default a family runs to its natural end: the Earth-Moon axial family to the
    # pitchfork on the L1 halo family, whose orbits pass inside the Moon
    path = tmp_path / "axial.csv"
    assert main(["family", "--system", "earth-moon", "--family", "axial", "--csv", str(path),
                 "--json"]) == 0
    out = capsys.readouterr()
    payload = json.loads(out.out)
    assert payload["stop_kind"] == "reached_family" and payload["stop_event"] == "reached-family"
    inside = [k for k, m in enumerate(payload["members"]) if m["inside_body"] == "Moon"]
    assert inside and inside[-1] == len(payload["members"]) - 1  # the pitchfork orbit hits it
    assert any("inside the Moon" in w for w in payload["warnings"]) and "inside the Moon" in out.err
    # independently: the last member, integrated by scipy on the hand-written field, comes
    # closer to the Moon's centre than its radius (1737.4 km of 384400 km), and the first does
    # not
    moon = np.array([1.0 - MU, 0.0, 0.0])
    for m, closer in ((payload["members"][-1], True), (payload["members"][0], False)):
        state = [m[f"{k}_nd"] for k in JPL[:6]]
        times = np.linspace(0.0, m["period_nd"], 4001)
        traj = reference.flow(state, m["period_nd"], MU, times=times)
        nearest = np.min(np.linalg.norm(traj[:, :3] - moon, axis=1))
        assert (nearest < 1737.4 / 384400.0) == closer
