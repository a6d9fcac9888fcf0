"""The data products (orbits.data, ``orbits data``): every file written with provenance, the
third-order coefficients agreeing with the sympy route, family members verified by the
integrator, series seeds, and interrupted runs leaving no partial files."""

import csv
import json
import os

import numpy as np
import pytest

from orbits import cli, continuation, cr3bp, data, files, periodic, studies
from orbits.errors import InputError
from orbits.series import build_model

EARTH_MOON = cr3bp.SYSTEMS["earth-moon"]


def read_table(path):
    with open(path, newline="") as fh:
        lines = [line for line in fh if not line.startswith("#")]
    return list(csv.DictReader(lines))


def comments(path):
    return [line.rstrip("\n") for line in open(path) if line.startswith("#")]


@pytest.fixture(scope="module")
def products(tmp_path_factory):
    out = tmp_path_factory.mktemp("data")
    paths = data.generate_data(out, quick=True, command="orbits data --quick (test)")
    return out, paths


def test_every_product_written_with_provenance(products):
    out, paths = products
    assert [os.path.basename(p) for p in paths] == list(data.FILES)
    assert sorted(os.listdir(out)) == sorted(data.FILES)  # no temporary files left
    for path in paths:
        head = comments(path)
        assert head[0].startswith(f"# l4orbits {files.package_version()} ")
        assert any(line.startswith("# command: orbits data --quick (test)") for line in head)
        assert any(line.startswith("# parameters: ") and "0.012150585609624" in line
                   for line in head)
        assert len(read_table(path)) > 0


def test_convergence_table(products):
    out, _ = products
    rows = studies.read_convergence_csv(os.path.join(out, "earth-moon_convergence.csv"))
    quick = data.QUICK_PARAMETERS
    assert len(rows) == 2 * len(quick["orders"]) * len(quick["amplitudes"])
    assert set(rows["family"]) == {"long", "short"} and (rows["status"] == "ok").all()
    assert np.isfinite(rows["period_error"]).all()  # corrected against the true orbits
    for family in ("long", "short"):
        sel = rows[(rows["family"] == family) & (rows["amplitude"] == 0.01)]
        assert np.all(np.diff(np.log10(sel["closure_error"])) < -1.0)


def test_family_tables_seeded_by_the_series_and_verified(products):
    out, _ = products
    for family in ("long", "short"):
        path = os.path.join(out, f"earth-moon_{family}_family.csv")
        table = read_table(path)
        assert len(table) == data.QUICK_PARAMETERS["family_count"]
        # the seed recorded is the order-9 series orbit, not the linear one
        state, period = data.series_seed(EARTH_MOON, family, 0.01, 9)
        params = next(line for line in comments(path) if line.startswith("# parameters: "))
        assert f"seed_period={float(period)}" in params
        assert str([float(v) for v in state]) in params
        for member in table:
            x0 = np.array([float(member[k]) for k in ("x", "y", "vx", "vy")])
            t = float(member["period"])
            assert periodic.closure_error(x0, t, EARTH_MOON) < 1e-9
            assert float(member["jacobi_constant"]) == cr3bp.jacobi_constant(x0, EARTH_MOON)


def test_third_order_coefficients(products):
    out, _ = products
    table = read_table(os.path.join(out, "earth-moon_third_order.csv"))
    assert {r["family"] for r in table} == {"long", "short"}
    assert {r["relation"] for r in table} == {"F1", "F2", "g", "paper"}
    for row in table:
        assert abs(float(row["coefficient"]) - float(row["sympy"])) <= \
            1e-10 * max(1.0, abs(float(row["sympy"])))
        assert float(row["difference"]) == float(row["coefficient"]) - float(row["sympy"])
    for family in ("long", "short"):
        rel = build_model(EARTH_MOON, family, 3).relations
        rows = [r for r in table if r["family"] == family]
        g = {(int(r["i"]), int(r["j"])): float(r["coefficient"]) for r in rows
             if r["relation"] == "g"}
        assert g == rel.reduced_coefficients()  # every term of g, degree 1 to 3
        paper = {r["paper_name"]: float(r["coefficient"]) for r in rows if r["relation"] == "paper"}
        expected = rel.paper_coefficients()
        assert paper == {k: expected[k] for k in ("S1", "S2", "S3", "S4", "S5")}
        assert paper["S1"] == -g[(1, 0)] and paper["S4"] == g[(1, 2)]
        f2 = {(int(r["i"]), int(r["j"])): float(r["coefficient"]) for r in rows
              if r["relation"] == "F2"}
        assert f2 == {(i, j): float(rel.f2[i, j]) for (i, j) in f2}


def test_interrupted_run_leaves_no_partial_files(tmp_path, monkeypatch):
    out = tmp_path / "data"
    out.mkdir()
    (out / "earth-moon_third_order.csv").write_text("old\n")
    real = files.atomic_write_bytes

    def failing(path, payload):
        if os.path.basename(path) == "earth-moon_third_order.csv":
            # fail inside the write, after the temporary file exists
            monkeypatch.setattr(files.os, "replace", _raise_interrupt)
        return real(path, payload)

    monkeypatch.setattr(files, "atomic_write_bytes", failing)
    with pytest.raises(KeyboardInterrupt):
        data.generate_data(out, quick=True)
    names = sorted(os.listdir(out))
    assert not [n for n in names if n.startswith(".tmp-")]
    assert (out / "earth-moon_third_order.csv").read_text() == "old\n"


def _raise_interrupt(src, dst):
    raise KeyboardInterrupt


def test_failed_computation_writes_nothing(tmp_path, monkeypatch):
    def failing(*args, **kwargs):
        raise RuntimeError("continuation failed (simulated)")

    monkeypatch.setattr(continuation, "follow_family", failing)
    with pytest.raises(RuntimeError, match="simulated"):
        data.generate_data(tmp_path, quick=True)
    assert os.listdir(tmp_path) == []


def test_out_dir_must_be_a_directory(tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    with pytest.raises(InputError, match="out_dir"):
        data.generate_data(target, quick=True)


def test_cli_data(tmp_path, capsys):
    out = tmp_path / "new" / "data"
    assert cli.main(["data", "--out", str(out), "--quick", "--json"]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    payload = json.loads(captured.out)
    assert [os.path.basename(p) for p in payload["files"]] == list(data.FILES)
    assert sorted(os.listdir(out)) == sorted(data.FILES)
    head = comments(out / "earth-moon_convergence.csv")
    assert f"# command: orbits data --out {out} --quick" in head


def test_cli_family_seeds_with_the_series(tmp_path, capsys):
    path = tmp_path / "short.csv"
    argv = ["family", "--family", "short", "--count", "3", "--seed-amplitude", "0.02",
            "--csv", str(path)]
    assert cli.main(argv) == 0
    orbit = build_model(EARTH_MOON, "short", 9).orbit(0.02)
    params = next(line for line in comments(path) if line.startswith("# parameters: "))
    assert str([float(v) for v in orbit.state]) in params
    assert f"seed_period={float(orbit.period)}" in params
    first = read_table(path)[0]
    # the series seed is within the series' accuracy of the corrected first member
    x0 = np.array([float(first[k]) for k in ("x", "y", "vx", "vy")])
    assert np.linalg.norm(x0 - orbit.state) < 1e-8
