"""The data products (orbits.products.data, ``orbits data``): every file written with
provenance, the third-order coefficients agreeing with the sympy route, family members verified
by an independent integration, series seeds, and interrupted runs leaving no partial files.

The sympy closed forms are evaluated at force coefficients from tests/reference/l4_expansion.py
(sympy derivatives of the written-out potential), the Jacobi constants and closures are those
of tests/reference/cr3bp.py (hand-written formula, scipy DOP853 on the hand-written field), so
neither repeats the package's own computation.
"""

import csv
import json
import os

import numpy as np
import pytest
import sympy as sp

from orbits import cli, continuation
from orbits.products import data, studies, torus_studies
from orbits.series import symbolic
from orbits.plumbing import files
from orbits.plumbing.errors import InputError
from orbits.series.models import build_model

from reference import EARTH_MOON, l4_expansion
from reference import cr3bp as reference

#: The CSV columns are written with repr (round-trip exact), so the only difference between the
#: file's Jacobi constant and the reference's, computed from the file's state columns, is the
#: rounding of the two formulas: five terms of size up to 3, each rounded to half an ulp.
#: Measured: at most 2 ulps of C over the Earth-Moon long and short families.
JACOBI_ULPS = 3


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
    assert set(rows["family"]) == {"long", "short"}
    assert list(rows["status"]) == ["poor" if d > 1e-4 else "ok" for d in rows["defect"]]
    assert np.isfinite(rows["period_error"]).all()  # corrected against the true orbits
    for family in ("long", "short"):
        sel = rows[(rows["family"] == family) & (rows["amplitude"] == 0.01)]
        assert np.all(np.diff(np.log10(sel["closure_error"])) < -1.0)


def test_torus_convergence_table(products):
    out, _ = products
    path = os.path.join(out, "earth-moon_torus_convergence.csv")
    rows = torus_studies.read_torus_convergence_csv(path)
    quick = data.QUICK_PARAMETERS
    planar = len(quick["torus_orders"]) * len(quick["torus_amplitudes"])
    spatial = len(quick["torus_spatial_orders"]) * len(quick["torus_spatial_amplitudes"])
    assert len(rows) == planar + spatial
    assert list(rows["modes"]) == ["long,short"] * planar + ["long,short,vertical"] * spatial
    assert np.isnan(rows["amplitude_vertical"][:planar]).all()
    assert (rows["amplitude_vertical"][planar:] == 0.01).all()  # each amplitude to every mode
    assert list(rows["status"]) == ["ok"] * len(rows)
    # the frequency analysis of the verdict ran (periods=20 here), and agrees with the series
    assert np.all(rows["frequency_error"] < 1e-6)
    # orders 3 -> 5 at eps = 0.01: the invariance error falls by the eps^2 of two orders
    assert rows["invariance_error"][1] < rows["invariance_error"][0] / 100
    assert any("periods=20" in line for line in comments(path))


def lifted(state):
    """A planar state (x, y, vx, vy) as the 6-state (x, y, 0, vx, vy, 0) the continuation
    records."""
    x, y, vx, vy = (float(v) for v in state)
    return [x, y, 0.0, vx, vy, 0.0]


def test_family_tables_seeded_by_the_series_and_verified(products):
    out, _ = products
    for family in ("long", "short"):
        path = os.path.join(out, f"earth-moon_{family}_family.csv")
        table = read_table(path)
        assert len(table) == data.QUICK_PARAMETERS["family_count"]
        # the seed recorded is the order-9 series orbit, not the linear one
        orbit = build_model(EARTH_MOON, family, 9).orbit(0.01)
        params = next(line for line in comments(path) if line.startswith("# parameters: "))
        assert f"seed_period={float(orbit.period)}" in params
        assert str(lifted(orbit.state)) in params
        for member in table:
            # a planar family, continued in 3-D with z = vz = 0
            x0 = np.array([float(member[k]) for k in ("x", "y", "z", "vx", "vy", "vz")])
            assert abs(x0[2]) < 1e-15 and abs(x0[5]) < 1e-15
            t = float(member["period"])
            end = reference.flow(x0, t, EARTH_MOON, rtol=1e-13, atol=1e-14)
            assert np.linalg.norm(end - x0) / np.linalg.norm(
                x0 - reference.l4(EARTH_MOON, spatial=True)) < 1e-9
            c = reference.jacobi_constant(x0, EARTH_MOON)
            assert abs(float(member["jacobi_constant"]) - c) <= JACOBI_ULPS * np.spacing(c)


# every monomial u^i v^j of degree 1 to 3, built here independently of orbits.series.polynomials
ALL_MONOMIALS = {(i, d - i) for d in (1, 2, 3) for i in range(d + 1)}


def test_third_order_coefficients(products):
    out, _ = products
    table = read_table(os.path.join(out, "earth-moon_third_order.csv"))
    assert {r["family"] for r in table} == {"long", "short"}
    assert {r["relation"] for r in table} == {"F1", "F2", "g", "paper"}
    # the second route, recomputed here: sympy's closed forms (a term sympy omits is 0) at the
    # force coefficients of the reference expansion (tangential master, as the products)
    forces = l4_expansion.planar_arrays(EARTH_MOON, "tangential", 3)
    for family in ("long", "short"):
        sym = symbolic.third_order_numeric(forces, family)
        rows = [r for r in table if r["family"] == family]
        for name in ("F1", "F2", "g"):
            coeffs = {(int(r["i"]), int(r["j"])): float(r["coefficient"]) for r in rows
                      if r["relation"] == name}
            assert set(coeffs) == ALL_MONOMIALS, name  # no coefficient missing, none extra
            for monomial in ALL_MONOMIALS:
                expected = float(sym[name].get(monomial, 0.0))
                assert abs(coeffs[monomial] - expected) <= 1e-10 * max(1.0, abs(expected)), \
                    (name, monomial)
        # g's coefficients are not all zero or trivially equal: the reduced equation has
        # xi'' = -omega^2 xi + ..., omega the family's linear frequency (closed form)
        omega = reference.l4_frequencies(EARTH_MOON)[0 if family == "long" else 1]
        g10 = next(float(r["coefficient"]) for r in rows
                   if r["relation"] == "g" and (int(r["i"]), int(r["j"])) == (1, 0))
        assert g10 == pytest.approx(-omega ** 2, rel=1e-12)
        # the paper's S1..S5 of Eq. (42) against the sympy route: S1 = -g_10, S2..S5 = g terms
        paper = {r["paper_name"]: float(r["coefficient"]) for r in rows if r["relation"] == "paper"}
        assert set(paper) == {"S1", "S2", "S3", "S4", "S5"}
        for label, monomial, sign in (("S1", (1, 0), -1.0), ("S2", (2, 0), 1.0),
                                      ("S3", (0, 2), 1.0), ("S4", (1, 2), 1.0),
                                      ("S5", (3, 0), 1.0)):
            expected = sign * float(sym["g"][monomial])
            assert paper[label] == pytest.approx(expected, rel=1e-10, abs=1e-10), label


def test_interrupted_run_leaves_no_partial_files(tmp_path, monkeypatch):
    out = tmp_path / "data"
    out.mkdir()
    for name in data.FILES:
        (out / name).write_text(f"old {name}\n")
    seen = []

    def interrupted_replace(src, dst):
        # the first rename: by now every new file must already be written in full
        seen.append(sorted(n for n in os.listdir(out) if n.startswith(".tmp-")))
        raise KeyboardInterrupt

    monkeypatch.setattr(files.os, "replace", interrupted_replace)
    with pytest.raises(KeyboardInterrupt):
        data.generate_data(out, quick=True)
    assert len(seen) == 1 and len(seen[0]) == len(data.FILES)
    # no temporary file left, and not one of the four old files replaced
    assert sorted(os.listdir(out)) == sorted(data.FILES)
    for name in data.FILES:
        assert (out / name).read_text() == f"old {name}\n"


def test_group_write_failing_midway_removes_the_rest(tmp_path, monkeypatch):
    paths = [tmp_path / name for name in ("a.csv", "b.csv", "c.csv")]
    for path in paths:
        path.write_text("old\n")
    real = os.replace
    calls = []

    def second_fails(src, dst):
        calls.append(dst)
        if len(calls) == 2:
            raise OSError("disk gone (simulated)")
        return real(src, dst)

    monkeypatch.setattr(files.os, "replace", second_fails)
    with pytest.raises(OSError, match="simulated"):
        files.atomic_write_group({path: f"new {path.name}\n" for path in paths})
    # the first file was renamed, the others stay old, and no temporary file remains
    assert [p.read_text() for p in paths] == ["new a.csv\n", "old\n", "old\n"]
    assert sorted(os.listdir(tmp_path)) == ["a.csv", "b.csv", "c.csv"]
    monkeypatch.setattr(files.os, "replace", real)
    assert files.atomic_write_group({path: "x\n" for path in paths}) == tuple(map(str, paths))
    assert [p.read_text() for p in paths] == ["x\n"] * 3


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
    assert str(lifted(orbit.state)) in params
    assert f"seed_period={float(orbit.period)}" in params
    first = read_table(path)[0]
    # the series seed is within the series' accuracy of the corrected first member
    x0 = np.array([float(first[k]) for k in ("x", "y", "vx", "vy")])
    assert np.linalg.norm(x0 - orbit.state) < 1e-8


# ---- the spatial products (orbits.products.data_spatial) ---------------------------------------------

def test_vertical_convergence_table(products):
    out, _ = products
    rows = studies.read_convergence_csv(os.path.join(out, "earth-moon_vertical_convergence.csv"))
    quick = data.QUICK_PARAMETERS
    assert len(rows) == len(quick["vertical_orders"]) * len(quick["vertical_amplitudes"])
    assert set(rows["family"]) == {"vertical"}
    sel = rows[rows["amplitude"] == 0.01]
    assert np.all(np.diff(np.log10(sel["closure_error"])) < -1.0)  # orders 1, 3, 5
    # linear limit: the true period tends to 2 pi (vertical frequency 1)
    assert sel["true_period"][0] == pytest.approx(2 * np.pi, abs=1e-4)


def vertical_closed_forms(mu):
    """(P1..P4, g): the vertical closed forms of orbits.series.symbolic_vertical evaluated at the
    force coefficients of the reference expansion (zeta^2 terms of N1, N2 and the xi zeta,
    eta zeta, zeta^3 terms of N3), each a dict {(i, j): coefficient of s^i v^j}."""
    from orbits.series import symbolic_vertical as sv

    f = l4_expansion.force_coefficients(mu, "tangential", 3, spatial=True)
    values = {sv.K1: f["k1"], sv.K2: f["k2"], sv.ALPHA: f["n1"][(0, 0, 2)],
              sv.BETA: f["n2"][(0, 0, 2)], sv.GAMMA1: f["n3"][(1, 0, 1)],
              sv.GAMMA2: f["n3"][(0, 1, 1)], sv.GAMMA3: f["n3"][(0, 0, 3)]}
    sym = sv.third_order_relations()

    def table(expr):
        return {m: float(c) for m, c in sp.Poly(expr.xreplace(values), sv.S, sv.V).terms()}

    return [table(p) for p in sym["P"]], table(sym["g"])


def test_vertical_third_order_against_sympy(products):
    out, _ = products
    table = read_table(os.path.join(out, "earth-moon_vertical_third_order.csv"))
    p, g = vertical_closed_forms(EARTH_MOON)  # the second route, recomputed
    closed = dict(zip(["P1 (xi)", "P2 (eta)", "P3 (xi')", "P4 (eta')"], p), g=g)
    assert {r["relation"] for r in table} == set(closed)
    for r in table:
        monomial = (int(r["i"]), int(r["j"]))
        expected = float(closed[r["relation"]].get(monomial, 0.0))
        assert abs(float(r["coefficient"]) - expected) <= 1e-10 * max(1.0, abs(expected))
    # z'' = -z + ...: vertical frequency 1 (the linear term of g)
    g10 = next(float(r["coefficient"]) for r in table if r["relation"] == "g"
               and (r["i"], r["j"]) == ("1", "0"))
    assert g10 == pytest.approx(-1.0, abs=1e-12)


def test_vertical_family_and_bifurcations(products):
    out, _ = products
    members = read_table(os.path.join(out, "earth-moon_vertical_family.csv"))
    assert len(members) == data.QUICK_PARAMETERS["vertical_count"]
    for m in members[::8]:
        x0 = np.array([float(m[k]) for k in ("x", "y", "z", "vx", "vy", "vz")])
        t = float(m["period"])
        end = reference.flow(x0, t, EARTH_MOON, rtol=1e-13, atol=1e-14)
        assert np.linalg.norm(end - x0) / np.linalg.norm(
            x0 - reference.l4(EARTH_MOON, spatial=True)) < 1e-10
        assert float(m["jacobi_constant"]) == pytest.approx(
            reference.jacobi_constant(x0, EARTH_MOON), abs=1e-12)
    bifs = read_table(os.path.join(out, "earth-moon_bifurcations.csv"))
    point = [b for b in bifs if b["family"] == "vertical" and b["kind"] == "branch point"]
    assert len(point) == 1
    assert float(point[0]["stability_index"]) == pytest.approx(1.0, abs=1e-7)
    # an independent symmetric shooting (given with the task of the vertical family) has the
    # index at 0.99850 for z-amplitude 0.85 and 1.00089 at 0.90: the branch point between
    assert 0.85 < float(point[0]["z_amplitude"]) < 0.90
    branch = read_table(os.path.join(out, "earth-moon_axial_family.csv"))
    assert len(branch) == data.QUICK_PARAMETERS["branch_count"]
    assert abs(float(branch[0]["jacobi_constant"]) - float(point[0]["jacobi_constant"])) < 0.01
