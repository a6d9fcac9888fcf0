"""Order-convergence sweeps (orbits.products.studies): errors falling with order, failed cases as rows,
the same rows on every executor (serial, spawn process pool, dask LocalCluster), the CSV and
plot, the CLI contract, the progress bar and atomic writes."""

import concurrent.futures
import io
import json
import math
import os

import numpy as np
import pytest

from orbits import cli, periodic
from orbits.products import studies
from orbits.model import systems
from orbits.plumbing import figures, files, results
from orbits.plumbing.progress import Progress
from orbits.plumbing.errors import InputError, NumericalFailure

from reference import EARTH_MOON
import sweep_rows
from sweep_rows import TIME_COLUMNS
from cli_helpers import assert_refused


def assert_same_rows(a, b):
    """Every column but the timings identical (:func:`sweep_rows.assert_same_rows`)."""
    sweep_rows.assert_same_rows(a, b, studies.COLUMNS)


@pytest.fixture(scope="module")
def small_sweep():
    """Both families, orders 1..7, a small and a moderate amplitude, with the correction."""
    return studies.convergence_sweep(EARTH_MOON, ["long", "short"], [1, 3, 5, 7], [0.01, 0.03],
                                     correct=True)


def test_errors_fall_with_order(small_sweep):
    rows = small_sweep
    assert len(rows) == 2 * 4 * 2
    # the status follows the orbit's own predicted closure error, and no orbit whose measured
    # closure is poor passes as ok (the calibration bounds the truth by 2.5 x the prediction)
    assert list(rows["status"]) == ["poor" if d > 1e-4 else "ok" for d in rows["defect"]]
    assert (rows["status"][rows["closure_error"] > 2.5e-4] == "poor").all()
    for family in ("long", "short"):
        for amp in (0.01, 0.03):
            sel = rows[(rows["family"] == family) & (rows["amplitude"] == amp)]
            assert list(sel["order"]) == [1, 3, 5, 7]
            closure = sel["closure_error"]
            # each added pair of orders gains more than a decade (eps / radius <= 0.2 here)
            assert np.all(closure[1:] < 0.1 * closure[:-1])
            assert np.all(np.diff(np.log10(closure)) < 0)
            assert np.all(np.diff(np.log10(sel["state_error"])) < 0)
            assert abs(sel["period_error"][-1]) < abs(sel["period_error"][0])
    # the errors grow with amplitude at a fixed order (order 5: away from the floor)
    for family in ("long", "short"):
        sel = rows[(rows["family"] == family) & (rows["order"] == 5)]
        assert sel["closure_error"][0] < sel["closure_error"][1]


def test_rows_describe_the_series_orbit(small_sweep):
    from orbits.series.models import build_model
    row = small_sweep[(small_sweep["family"] == "short") & (small_sweep["order"] == 5)][0]
    orbit = build_model(EARTH_MOON, "short", 5).orbit(row["amplitude"])
    assert row["period"] == orbit.period and row["jacobi_constant"] == orbit.jacobi_constant
    assert row["frequency"] == orbit.frequency and row["mass_ratio"] == EARTH_MOON
    assert row["master"] == "tangential"
    check = periodic.verify_orbit(orbit.state, orbit.period, EARTH_MOON, correct=True)
    assert row["closure_error"] == check.closure_error
    assert row["period_error"] == check.period_error
    assert row["true_period"] == check.true_orbit.period
    assert all(np.isfinite(row[t]) and row[t] >= 0 for t in TIME_COLUMNS)


def test_failed_cases_are_rows_not_aborts():
    # the order-3 long-period series: 0.1 is a poor orbit (warned), 0.4 a useless one (refused)
    rows = studies.convergence_sweep(EARTH_MOON, "long", [3], [0.01, 0.1, 0.4])
    ok, warned, failed = rows
    assert ok["status"] == "ok" and ok["warnings"] == "" and np.isfinite(ok["closure_error"])
    assert warned["status"] == "poor" and "predicted closure error" in warned["warnings"]
    assert warned["closure_error"] > 1e-4  # measured: it is poor indeed
    assert failed["status"] == "failed" and failed["message"].startswith("series:")
    assert "radius of convergence" in failed["message"]
    for name in ("period", "jacobi_constant", "closure_error", "period_error", "state_error"):
        assert math.isnan(failed[name])
    assert np.isnan(ok["period_error"])  # no correction asked for


@pytest.mark.parametrize("correct", [False, True])
def test_case_refused_by_the_verification_is_a_failed_row(correct):
    # eps = 1e-10 is a valid amplitude, but its series state is within 1e-9 of L4, where the
    # relative closure is undefined: that case fails alone, the sweep goes on
    rows = studies.convergence_sweep(EARTH_MOON, "short", [3], [1e-10, 0.01], correct=correct)
    tiny, ok = rows
    assert tiny["status"] == "failed" and tiny["message"].startswith("integration:")
    assert "must differ from L4" in tiny["message"]
    assert math.isnan(tiny["closure_error"]) and math.isnan(tiny["period_error"])
    assert np.isfinite(tiny["period"])  # the series orbit itself was evaluated
    assert ok["status"] == "ok" and ok["closure_error"] < 1e-5
    if correct:
        assert np.isfinite(ok["period_error"])


def test_failed_correction_keeps_the_closure(monkeypatch):
    # a correction that fails (simulated: every series orbit the verdict accepts corrects)
    from orbits.periodic import verification

    def runaway(*args, **kwargs):
        raise NumericalFailure("differential correction diverged (simulated)")

    monkeypatch.setattr(verification, "correct_orbit", runaway)
    row = studies.convergence_sweep(EARTH_MOON, "long", [3], [0.02], correct=True)[0]
    assert row["status"] == "failed" and row["message"].startswith("correction:")
    assert "simulated" in row["message"]
    # the closure, measured without the correction, is kept
    orbit = studies.build_model(EARTH_MOON, "long", 3).orbit(0.02)
    assert row["closure_error"] == periodic.closure_error(orbit.state, orbit.period, EARTH_MOON)
    assert np.isnan(row["period_error"])


def test_model_built_once_per_order(monkeypatch):
    calls = []
    real = studies.build_model

    def counting(*args):
        calls.append(args)
        return real(*args)

    monkeypatch.setattr(studies, "build_model", counting)
    rows = studies.convergence_sweep(EARTH_MOON, "short", [2, 4], [0.01, 0.02, 0.04])
    assert len(rows) == 6 and len(calls) == 2
    # the build time is the model's, shared by its rows
    assert len(set(rows["build_time"][:3])) == 1 and len(set(rows["build_time"][3:])) == 1


def test_failed_build_is_rows(monkeypatch):
    from orbits.plumbing.errors import NumericalFailure
    real = studies.build_model

    def resonant(mu, family, order, master):
        if order == 4:
            raise NumericalFailure("internal resonance (simulated)")
        return real(mu, family, order, master)

    monkeypatch.setattr(studies, "build_model", resonant)
    rows = studies.convergence_sweep(EARTH_MOON, "short", [3, 4, 5], [0.01, 0.02])
    assert list(rows["status"]) == ["ok", "ok", "failed", "failed", "ok", "ok"]
    assert all(m.startswith("build: internal resonance") for m in rows["message"][2:4])
    assert np.isnan(rows["closure_error"][2:4]).all() and np.isnan(rows["radius_of_convergence"][2])


class RefusingExecutor(concurrent.futures.Executor):
    def submit(self, fn, *args, **kwargs):
        raise AssertionError("work started before the input was checked")


@pytest.mark.parametrize("kwargs, match", [
    (dict(orders=[0]), "orders"),
    (dict(orders=[3, 1.5]), "orders"),
    (dict(orders=[True]), "orders"),
    (dict(orders=[]), "orders"),
    (dict(amplitudes=[0.01, 0.0]), "amplitudes"),
    (dict(amplitudes=[-0.01]), "amplitudes"),
    (dict(amplitudes=[0.01, math.nan]), "amplitudes"),
    (dict(amplitudes=[math.inf]), "amplitudes"),
    (dict(amplitudes=["x"]), "amplitudes"),
    (dict(family="medium"), "family"),
    (dict(mass_ratio=0.05), "mass_ratio|mass ratio|mu"),
    (dict(rtol=0.0), "rtol"),
    (dict(rtol=True), r"rtol must be a number"),
    (dict(atol=2.0), "atol"),
    (dict(amplitudes=[True]), "amplitudes"),
    # the correction needs an accurate integration: refused for the sweep, not case by case
    (dict(correct=True, rtol=1e-6), "rtol.*accurate integration"),
])
def test_bad_input_before_any_work(kwargs, match):
    args = dict(mass_ratio=EARTH_MOON, family="long", orders=[1, 3], amplitudes=[0.01])
    args.update(kwargs)
    with pytest.raises(InputError, match=match):
        studies.convergence_sweep(executor=RefusingExecutor(), **args)


def test_executor_must_be_an_executor():
    with pytest.raises(InputError, match="executor"):
        studies.convergence_sweep(EARTH_MOON, "long", [1], [0.01], executor=object())
    with pytest.raises(InputError, match="workers"):
        studies.process_pool(0)


def test_a_cancelled_case_of_a_broken_pool_stays_cancelled():
    """What the manager thread of a pool whose worker died does to every case it lists
    (CPython 3.11's ``terminate_broken``): ``set_exception``.  On a case the caller cancelled
    meanwhile it must not raise (the thread would die with a traceback on stderr); on a
    finished one it still does."""
    broken = concurrent.futures.process.BrokenProcessPool("a worker died")
    with studies.process_pool(1) as pool:
        first = pool.submit(math.sqrt, 4.0)
        queued = pool.submit(math.sqrt, 9.0)
        assert isinstance(queued, studies._Future) and first.result(timeout=60) == 2.0
    cancelled = studies._Future()
    assert cancelled.cancel()
    cancelled.set_exception(broken)
    assert cancelled.cancelled()
    with pytest.raises(concurrent.futures.InvalidStateError):
        first.set_exception(broken)
    plain = concurrent.futures.Future()
    plain.cancel()
    with pytest.raises(concurrent.futures.InvalidStateError):  # what the pool's would do
        plain.set_exception(broken)


def test_same_rows_serial_process_pool_and_dask():
    from dask.distributed import Client, LocalCluster

    args = (EARTH_MOON, ["long", "short"], [1, 3, 5], [0.01, 0.05, 0.3])
    serial = studies.convergence_sweep(*args, correct=True)
    assert (serial["status"] == "failed").any()  # the failure path travels too
    seen = []
    with studies.process_pool(2) as pool:
        pooled = studies.convergence_sweep(*args, correct=True, executor=pool,
                                           progress=lambda done, total: seen.append((done, total)))
    assert_same_rows(serial, pooled)
    counts = [done for done, _ in seen]
    assert seen[-1] == (len(serial), len(serial)) and counts == sorted(counts)
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        distributed = studies.convergence_sweep(*args, correct=True,
                                                executor=client.get_executor())
    assert_same_rows(serial, distributed)


def test_several_mass_ratios_in_one_sweep():
    mus = [EARTH_MOON, systems.SYSTEMS["sun-jupiter"].mass_ratio]
    rows = studies.convergence_sweep(mus, "short", [3, 5], [0.01])
    assert list(rows["mass_ratio"]) == [mus[0], mus[0], mus[1], mus[1]]
    single = studies.convergence_sweep(mus[1], "short", [3, 5], [0.01])
    assert_same_rows(rows[2:], single)


def test_csv_round_trip_and_plot(small_sweep, tmp_path):
    from orbits.plumbing import plotting
    path = tmp_path / "conv.csv"
    studies.write_convergence_csv(small_sweep, path, command="a test", parameters={"x": 1})
    text = path.read_text()
    comments = [line for line in text.splitlines() if line.startswith("#")]
    assert any(files.package_version() in c for c in comments)
    assert "# command: a test" in comments and "# parameters: x=1" in comments
    back = studies.read_convergence_csv(path)
    assert_same_rows(small_sweep, back)
    assert np.array_equal(small_sweep["build_time"], back["build_time"])
    png = tmp_path / "conv.png"
    axes = plotting.plot_convergence(small_sweep)
    # closure, period and state errors (the sweep corrected); one line per (family, amplitude)
    assert len(axes) == 3 and all(ax.get_xlabel() == "series order N" for ax in axes)
    lines = axes[0].get_lines()
    assert len(lines) == 2 * 2
    assert list(lines[0].get_xdata()) == [1, 3, 5, 7]
    first = small_sweep[(small_sweep["family"] == "long") & (small_sweep["amplitude"] == 0.01)]
    assert np.allclose(lines[0].get_ydata(), np.log10(first["closure_error"]))
    figures.save_figure(axes[0].figure, png)
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000
    assert sorted(os.listdir(tmp_path)) == ["conv.csv", "conv.png"]


def test_interrupted_writes_leave_no_partial_files(small_sweep, tmp_path, monkeypatch):
    path = tmp_path / "conv.csv"
    real = results.format_value
    count = []

    def failing(value):
        count.append(1)
        if len(count) > 40:
            raise OSError("disk full (simulated)")
        return real(value)

    monkeypatch.setattr(results, "format_value", failing)
    with pytest.raises(OSError, match="simulated"):
        studies.write_convergence_csv(small_sweep, path)
    assert os.listdir(tmp_path) == []
    monkeypatch.setattr(results, "format_value", real)

    # a failure while the bytes go to disk: the temporary file is removed, the old file stays
    path.write_text("old\n")

    def failing_replace(src, dst):
        raise OSError("interrupted (simulated)")

    monkeypatch.setattr(files.os, "replace", failing_replace)
    with pytest.raises(OSError, match="simulated"):
        studies.write_convergence_csv(small_sweep, path)
    from orbits.plumbing import plotting
    with pytest.raises(OSError, match="simulated"):
        figures.save_figure(plotting.plot_convergence(small_sweep)[0].figure,
                            tmp_path / "conv.png")
    assert os.listdir(tmp_path) == ["conv.csv"] and path.read_text() == "old\n"


def test_atomic_write_gives_ordinary_permissions(tmp_path):
    path = files.atomic_write_text(tmp_path / "a.txt", "x\n")
    mask = os.umask(0o022)
    os.umask(mask)
    assert os.stat(path).st_mode & 0o777 == 0o666 & ~mask


class FakeTerminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_only_on_a_terminal():
    quiet_pipe = io.StringIO()
    bar = Progress(stream=quiet_pipe, delay=0.0)
    for k in range(1, 4):
        bar(k, 3)
    bar.close()
    assert quiet_pipe.getvalue() == ""
    tty = FakeTerminal()
    with Progress("sweep ", stream=tty, delay=0.0) as bar:
        for k in range(1, 4):
            bar(k, 3)
    assert "sweep:" in tty.getvalue() and "3/3" in tty.getvalue() and tty.getvalue().endswith("\n")
    muted = FakeTerminal()
    with Progress(stream=muted, quiet=True, delay=0.0) as bar:
        bar(1, 1)
    assert muted.getvalue() == ""
    # a sweep that ends before the delay prints nothing at all
    fast = FakeTerminal()
    with Progress(stream=fast, delay=60.0) as bar:
        studies.convergence_sweep(EARTH_MOON, "short", [1, 3], [0.01], progress=bar)
    assert fast.getvalue() == ""


def test_cli_convergence_contract(tmp_path, capsys):
    csv_path, png = tmp_path / "conv.csv", tmp_path / "conv.png"
    argv = ["convergence", "--system", "earth-moon", "--family", "short", "--orders", "1,3,5",
            "--amplitudes", "0.01,0.05", "--correct", "--csv", str(csv_path), "--plot", str(png),
            "--json"]
    assert cli.main(argv) == 0
    out, err = capsys.readouterr()
    assert err == ""  # stderr is not a terminal: no progress bar
    payload = json.loads(out)
    assert payload["failed"] == 0 and len(payload["rows"]) == 6
    lines = csv_path.read_text().splitlines()
    assert lines[0].startswith("# l4orbits ") and "convergence" in lines[0]
    command = next(line for line in lines if line.startswith("# command: "))
    assert "orbits convergence --mass-ratio 0.012150585609624 --family short" in command
    assert "--orders 1,3,5" in command and "--correct" in command
    header = next(line for line in lines if not line.startswith("#"))
    columns = header.split(",")
    for required in ("mass_ratio", "family", "order", "amplitude", "period", "jacobi_constant",
                     "closure_error", "period_error", "state_error", "build_time",
                     "evaluation_time", "status", "message", "warnings"):
        assert required in columns
    rows = studies.read_convergence_csv(csv_path)
    assert list(rows["order"]) == [1, 1, 3, 3, 5, 5]
    assert np.isfinite(rows["period_error"]).all()
    assert rows["closure_error"][4] < rows["closure_error"][0]
    assert png.stat().st_size > 20000
    assert sorted(os.listdir(tmp_path)) == ["conv.csv", "conv.png"]


def test_cli_convergence_text_and_failures(tmp_path, capsys):
    csv_path = tmp_path / "conv.csv"
    argv = ["convergence", "--mass-ratio", repr(EARTH_MOON), "--family", "long", "--orders", "3",
            "--amplitudes", "0.01,0.4", "--csv", str(csv_path), "--quiet"]
    assert cli.main(argv) == 0
    out, err = capsys.readouterr()
    assert "1 failed" in out and "failed: series:" in out
    rows = studies.read_convergence_csv(csv_path)
    assert list(rows["status"]) == ["ok", "failed"] and np.isnan(rows["period_error"]).all()


@pytest.mark.parametrize("change, match", [
    (["--orders", "0,3"], "orders"),
    (["--orders", "1.5"], "orders"),
    (["--amplitudes", "0.01,0"], "amplitudes"),
    (["--amplitudes", "nan"], "amplitudes"),
    (["--workers", "0"], "workers"),
    (["--mass-ratio", "0.2"], "mass"),
])
def test_cli_convergence_bad_input(tmp_path, capsys, change, match):
    csv_path = tmp_path / "conv.csv"
    argv = ["convergence", "--family", "long", "--orders", "1,3", "--amplitudes", "0.01",
            "--csv", str(csv_path)] + change
    assert_refused(capsys, argv, match, csv_path)


def test_cli_workers_match_serial(tmp_path, capsys):
    base = ["convergence", "--family", "long", "--orders", "1,5", "--amplitudes", "0.01,0.3",
            "--correct"]
    assert cli.main(base + ["--csv", str(tmp_path / "serial.csv")]) == 0
    assert cli.main(base + ["--csv", str(tmp_path / "pool.csv"), "--workers", "2"]) == 0
    capsys.readouterr()
    assert_same_rows(studies.read_convergence_csv(tmp_path / "serial.csv"),
                     studies.read_convergence_csv(tmp_path / "pool.csv"))


def test_cli_convergence_unwritable_path(tmp_path, capsys):
    argv = ["convergence", "--family", "long", "--orders", "1", "--amplitudes", "0.01",
            "--csv", str(tmp_path / "missing" / "conv.csv")]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--csv" in err


def test_plot_orbit_draws_the_projections_of_a_spatial_orbit():
    from orbits.plumbing import plotting
    t = np.linspace(0.0, 2.0 * np.pi, 50)
    mu = EARTH_MOON
    l4 = (0.5 - mu, np.sqrt(3.0) / 2.0)
    traj = np.column_stack([l4[0] + 0.01 * np.cos(t), l4[1] + 0.02 * np.sin(t), 0.05 * np.sin(t),
                            np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)])
    axes = plotting.plot_orbit(traj, mu)
    assert [(ax.get_xlabel()[0], ax.get_ylabel()[0]) for ax in axes] == [("x", "y"), ("x", "z"),
                                                                         ("y", "z")]
    drawn = axes[1].get_lines()[0]
    assert np.array_equal(drawn.get_xdata(), traj[:, 0]) and np.array_equal(drawn.get_ydata(),
                                                                            traj[:, 2])
    # L4 marked where it is
    marks = {line.get_label(): (line.get_xdata()[0], line.get_ydata()[0])
             for line in axes[0].get_lines()[1:]}
    assert marks["L4"] == pytest.approx(l4) and marks["secondary"] == pytest.approx((1 - mu, 0))
    planar = plotting.plot_orbit(traj[:, [0, 1, 3, 4]], mu)
    assert len(planar) == 1
    with pytest.raises(InputError, match="shape"):
        plotting.plot_orbit(traj[:, :5], mu)
