"""The plumbing layer: result protocol, CSV writer, command toolkit, output checks, numba
cache fallback.  Each test states the behaviour a user relies on."""

import argparse
import io
import json
import math
import os
import subprocess
import sys
import time
import types
from dataclasses import dataclass

import numpy as np
import pytest

from orbits import InputError, NumericalFailure
from orbits.plumbing import cli, numba_cache, results


def test_jsonable_gives_strict_json():
    data = {"a": np.array([1.0, np.nan, np.inf]), "b": np.float32(0.5), "c": np.int64(3),
            "d": 1 + 2j, "e": (np.bool_(True), None, "x"), 4: -np.inf}
    out = results.jsonable(data)
    assert out == {"a": [1.0, None, None], "b": 0.5, "c": 3, "d": [1.0, 2.0],
                   "e": [True, None, "x"], "4": None}
    json.dumps(out, allow_nan=False)  # raises on NaN/inf


@dataclass(frozen=True)
class _Thing(results.Result):
    value: float
    vector: np.ndarray


def test_result_to_dict_is_json_safe_and_nests():
    thing = _Thing(math.nan, np.array([1.0, 2.0]))
    assert thing.to_dict() == {"value": None, "vector": [1.0, 2.0]}
    assert results.jsonable([thing]) == [{"value": None, "vector": [1.0, 2.0]}]


def test_csv_text_round_trips_floats_and_quotes_text(tmp_path):
    rows = [[0.1, 1, "a, b"], {"x": 1e-300, "n": -2, "s": 'say "hi"'}]
    text = results.csv_text(["# provenance"], ("x", "n", "s"), rows)
    path = tmp_path / "t.csv"
    path.write_text(text)
    names, body = results.read_csv(path)
    assert names == ["x", "n", "s"]
    assert float(body[0][0]) == 0.1 and body[0][2] == "a, b"
    assert float(body[1][0]) == 1e-300 and body[1][1] == "-2" and body[1][2] == 'say "hi"'
    assert text.startswith("# provenance\nx,n,s\n")


def test_int_option_says_why_the_bound_exists():
    parse = cli.int_option("--samples", low=2, high=10, why="memory")
    assert parse("10") == 10
    with pytest.raises(argparse.ArgumentTypeError, match=r"<= 10 \(memory\), got '11'"):
        parse("11")
    with pytest.raises(argparse.ArgumentTypeError, match=">= 2"):
        parse("1")
    with pytest.raises(argparse.ArgumentTypeError, match="integer"):
        parse("2.5")


def test_check_outputs_refuses_before_any_work(tmp_path):
    with pytest.raises(InputError, match="--csv must be a file path, not the directory"):
        cli.check_outputs(csv=tmp_path)
    with pytest.raises(InputError, match="--csv must be a file path"):
        cli.check_outputs(csv="")
    with pytest.raises(InputError, match="does not exist"):
        cli.check_outputs(csv=tmp_path / "missing" / "a.csv")
    with pytest.raises(InputError, match=r"--plot: cannot draw a figure as 'txt'"):
        cli.check_outputs(plot=tmp_path / "f.txt")
    cli.check_outputs(csv=tmp_path / "a.csv", plot=tmp_path / "a.svg")  # fine
    assert os.listdir(tmp_path) == []  # nothing written by a check


def test_check_out_dir(tmp_path):
    new = tmp_path / "new" / "deeper"
    assert cli.check_out_dir(new) == str(new) and new.is_dir()
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError, match="--out must be a directory, got the file"):
        cli.check_out_dir(tmp_path / "file")
    with pytest.raises(InputError, match="must be an existing directory"):
        cli.check_out_dir(tmp_path / "absent", create=False)


def _program(run):
    """A one-command program whose command runs ``run(args)``."""
    module = types.ModuleType("fake_command")
    module.add_arguments = lambda p: cli.add_json(p)
    module.run = run
    sys.modules["fake_command"] = module
    return {"go": cli.Command("fake_command", "a test command")}


@pytest.mark.parametrize("error, status, text", [
    (InputError("--x must be > 0, got -1"), 2, "prog: error: --x must be > 0, got -1\n"),
    (NumericalFailure("no convergence"), 1, "prog: numerical failure: no convergence\n"),
    (KeyboardInterrupt(), 130, "prog: interrupted\n"),
    (PermissionError(13, "Permission denied", "/x.csv"), 1,
     "prog: error: cannot write '/x.csv': Permission denied\n"),
])
def test_main_turns_failures_into_one_line(error, status, text, capsys):
    def run(args):
        raise error
    assert cli.main("prog", "d", _program(run), ["go"]) == status
    out, err = capsys.readouterr()
    assert out == "" and err == text


def test_numpy_floating_point_warning_is_a_numerical_failure(capsys):
    def run(args):
        np.float64(1e300) * np.float64(1e300)  # overflow: numpy only warns
        return cli.Report({}, ["unreachable"])
    assert cli.main("prog", "d", _program(run), ["go"]) == 1
    out, err = capsys.readouterr()
    assert out == "" and err.startswith("prog: numerical failure: overflow")
    assert err.count("\n") == 1


def test_package_warnings_become_warning_lines_and_json_lists_them(capsys):
    import warnings
    from orbits.plumbing.errors import SeriesWarning

    def run(args):
        warnings.warn("amplitude near the series' reach", SeriesWarning)
        return cli.Report({"value": math.nan}, ["done"], ("kept on the result",))
    assert cli.main("prog", "d", _program(run), ["go", "--json"]) == 0
    out, err = capsys.readouterr()
    assert err == "warning: kept on the result\nwarning: amplitude near the series' reach\n"
    assert json.loads(out) == {"value": None, "warnings": ["kept on the result",
                                                           "amplitude near the series' reach"]}


def test_help_imports_only_the_command_asked_for():
    code = ("import sys; from orbits.cli import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in sys.modules if m.startswith(('numba', 'orbits.'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    loaded = eval(out.strip().splitlines()[-1])
    assert not any(m.startswith("numba") for m in loaded)
    assert not any(m.startswith(("orbits.cli.", "orbits.series.models", "orbits.integrate"))
                   for m in loaded)


def test_the_toolkit_face_re_exports_its_parts():
    """The commands import every toolkit name from :mod:`orbits.plumbing.cli`; the names live
    in the modules of one idea each, and the face gives the same objects."""
    from orbits.plumbing import options, outputs, streams

    homes = {options: ("OneLineParser", "add_json", "finite_float", "gather_numbers",
                       "int_option", "number_list"),
             outputs: ("check_out_dir", "check_out_files", "check_outputs"),
             streams: ("TERMINATING", "StdoutError", "Terminated", "emit")}
    for module, names in homes.items():
        for name in names:
            assert getattr(cli, name) is getattr(module, name), name
            if callable(getattr(module, name)):  # defined there, not imported there
                assert getattr(module, name).__module__ == module.__name__, name
    assert set(cli.__all__) >= {n for names in homes.values() for n in names}
    assert {"Report", "Command", "main", "build_parser"} <= set(cli.__all__)


def _unset_numba_cache_dir(monkeypatch):
    """Unset NUMBA_CACHE_DIR for the test, and have whatever :func:`configure` sets undone
    after it (``delenv`` of an absent variable records nothing to undo: it would leak into
    the later tests' subprocesses)."""
    monkeypatch.setenv("NUMBA_CACHE_DIR", "unset")
    monkeypatch.delenv("NUMBA_CACHE_DIR")


def test_numba_cache_falls_back_when_nothing_is_writable(monkeypatch, tmp_path):
    _unset_numba_cache_dir(monkeypatch)
    # a read-only package directory and no usable home cache: both places refuse
    monkeypatch.setattr(numba_cache, "_writable",
                        lambda path: str(path).startswith(str(tmp_path / "tmp")))
    monkeypatch.setattr(numba_cache.tempfile, "gettempdir", lambda: str(tmp_path / "tmp"))
    stream = io.StringIO()
    chosen = numba_cache.configure("/read/only/orbits", stream=stream)
    assert chosen == os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "tmp" /
                                                          f"l4orbits-numba-{os.getuid()}")
    assert stream.getvalue().count("\n") == 1 and chosen in stream.getvalue()


def test_numba_cache_left_alone_when_writable_or_set(monkeypatch, tmp_path):
    _unset_numba_cache_dir(monkeypatch)
    assert numba_cache.configure(str(tmp_path)) is None
    assert "NUMBA_CACHE_DIR" not in os.environ
    # a directory the user set is kept while it is writable, whatever else is not
    monkeypatch.setenv("NUMBA_CACHE_DIR", "/somewhere")
    monkeypatch.setattr(numba_cache, "_writable", lambda path: path == "/somewhere")
    assert numba_cache.configure("/read/only") is None
    assert os.environ["NUMBA_CACHE_DIR"] == "/somewhere"


def test_an_unwritable_numba_cache_dir_is_replaced_with_a_note(monkeypatch, tmp_path):
    monkeypatch.setenv("NUMBA_CACHE_DIR", "/proc/nonexistent/cache")
    note = io.StringIO()
    chosen = numba_cache.configure(str(tmp_path), stream=note)
    assert chosen is not None and os.environ["NUMBA_CACHE_DIR"] == chosen
    assert os.access(chosen, os.W_OK) and "/proc/nonexistent/cache" in note.getvalue()
    # a writable one is kept, silently
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    note = io.StringIO()
    assert numba_cache.configure(str(tmp_path), stream=note) is None
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path) and note.getvalue() == ""


@pytest.mark.parametrize("raised", ["KeyboardInterrupt", "Terminated"])
def test_an_interruption_swallowed_by_a_finaliser_is_raised_again(raised, capsys):
    # Python cannot raise out of a finaliser: it prints "Exception ignored" and goes on, which
    # would lose a Ctrl-C (or SIGTERM) that lands in a weakref callback
    import signal as _signal

    from orbits.plumbing import streams

    exc = KeyboardInterrupt() if raised == "KeyboardInterrupt" else \
        streams.Terminated(_signal.SIGTERM)

    class Finalised:
        def __del__(self):
            raise exc

    with pytest.raises(KeyboardInterrupt) as info:
        with streams.terminating_signals_raise():
            Finalised()  # collected at once: its __del__ raises
            end = time.monotonic() + 10.0  # a busy machine may start the thread late
            while time.monotonic() < end:
                pass  # the interruption, delivered again, is raised here
            pytest.fail("the interruption was lost")
    assert type(info.value).__name__ == raised
    assert "Exception ignored" not in capsys.readouterr().err
