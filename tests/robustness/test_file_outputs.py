"""Output files and directories of both programs: refused before any work when they cannot be
written, created when missing."""

import os

import pytest

import linear_modes.cli
import orbits.cli
from robustness_helpers import run_in_process
from robustness_helpers import warm  # noqa: F401  (autouse: the kernels loaded once)


@pytest.mark.parametrize("path", ["a.csv/", "bad\x00name.csv"])
def test_output_paths_refused_before_the_work(path, tmp_path, monkeypatch):
    """A path that names a directory ('a.csv/') or holds a NUL byte is an input error, before
    any work: not a failure after the integration about an internal temporary file, nor a
    'numerical failure'."""
    monkeypatch.chdir(tmp_path)
    status, out, err, _ = run_in_process(orbits.cli.main, [
        "propagate", "--state", "0.5", "0.8", "0", "0", "--time", "1", "--samples", "3",
        "--csv", path])
    assert status == 2 and "--csv" in err and ".tmp-" not in err
    assert os.listdir(tmp_path) == []


def test_missing_out_directory_is_created_by_both_programs(tmp_path, monkeypatch):
    """``orbits data`` and ``linear-modes paper-tables`` treat a missing --out the same way:
    both create it (nested), before the work (the data products are stubbed: the check is of
    the directory handling, not of the products)."""
    import orbits.products.data

    def fake(out_dir, quick, command, executor=None, progress=None):
        return tuple(str(p) for p in [os.path.join(out_dir, n) for n in orbits.products.data.FILES])

    monkeypatch.setattr(orbits.products.data, "generate_data", fake)
    for main, command, folder in ((orbits.cli.main, "data", tmp_path / "a" / "b"),
                                  (linear_modes.cli.main, "paper-tables", tmp_path / "c" / "d")):
        status, out, err, _ = run_in_process(main, [command, "--out", str(folder), "--json"])
        assert status == 0 and folder.is_dir(), err
    assert sorted(os.listdir(tmp_path / "c" / "d")) == ["paper_table1.csv", "paper_table3.csv"]


@pytest.mark.parametrize("main, command, name", [
    (orbits.cli.main, "data", "earth-moon_long_family.csv"),
    (linear_modes.cli.main, "paper-tables", "paper_table3.csv")])
def test_a_directory_in_place_of_a_product_is_refused_first(main, command, name, tmp_path):
    (tmp_path / name).mkdir()
    status, out, err, seconds = run_in_process(main, [command, "--out", str(tmp_path)])
    assert status == 2 and name in err and "--out" in err and seconds < 2.0
