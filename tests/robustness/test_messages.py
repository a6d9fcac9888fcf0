"""Messages of refusals and failures: they name the flag and the exact bound, huge values are
input errors, and an internal error is one line."""

import re
import sys

import pytest

import orbits.cli
from orbits.plumbing.errors import InputError
from robustness_helpers import PYTHON_NAME_RE, run_in_process


@pytest.mark.parametrize("argv, expected", [
    # the bound unrounded: 0.03852089651 is above Routh's 0.038520896504551...
    (["l4", "--mass-ratio", "0.03852089651"], "0.03852089650455137"),
    (["correct", "--state", "0.5", "0.8", "0", "0", "--period", "6", "--fix", "period",
      "--jacobi-constant", "3"], "--jacobi-constant applies to --fix jacobi"),
    (["propagate", "--state", "0.5", "0.8", "0", "0", "--time", "1", "--max-steps",
      "99999999999999999999"], "--max-steps"),
    # an abbreviated flag is not read as the full one (it gave "--state needs 4 or 6 numbers")
    (["correct", "--sta", "0.5", "0.8", "0", "0", "--period", "6"], "--state"),
    (["family", "--family", "long", "--seed-amplitude", "1e-12", "--csv", "f.csv"],
     "--seed-amplitude must be at least 1e-06"),
    (["correct", "--state", "0.5", "0.8", "0", "0", "--period", "1e-300"],
     "period must be finite and >= 1e-06"),
])
def test_refusals_name_the_flag_and_the_exact_bound(argv, expected):
    status, out, err, _ = run_in_process(orbits.cli.main, argv)
    assert status == 2 and expected in err and not PYTHON_NAME_RE.search(
        re.sub(r"'[^']*'", "''", err)), err


def test_bounds_are_printed_exactly_and_huge_values_refused():
    """Closed expectations: a bound that :g would round is printed in full; an int past the
    double range or past 64 bits is an InputError, not an OverflowError."""
    from orbits.plumbing import checks

    with pytest.raises(InputError, match=r"< 0\.03852089650455137, got 0\.0385209"):
        checks.check_number("mu", 0.0385209, high=0.03852089650455137, high_open=True)
    with pytest.raises(InputError, match=r"<= 0\.001, got"):
        checks.check_number("tol", 0.002, high=1e-3)
    with pytest.raises(InputError, match="must be finite"):
        checks.check_number("x", 10**400)
    with pytest.raises(InputError, match="must be finite"):
        checks.check_finite("x", [10**400])
    with pytest.raises(InputError, match="64 bits"):
        checks.check_integer("n", 2**63)
    assert checks.check_integer("n", 2**63 - 1) == 2**63 - 1
    with pytest.raises(InputError, match="more than 4300 digits"):
        checks.check_integer("n", -(10**5000))


def test_an_internal_error_is_one_line_naming_the_exception(monkeypatch):
    """The last-resort handler: a bug (here a command that raises TypeError) is one line and
    exit 1, the traceback only with L4ORBITS_TRACEBACK=1."""
    from orbits.plumbing import cli as toolkit

    module = type(sys)("fake_command")
    module.add_arguments = lambda p: None

    def broken(args):
        raise TypeError("unsupported operand")

    module.run = broken
    monkeypatch.setitem(sys.modules, "fake_command", module)
    commands = {"broken": toolkit.Command("fake_command", "always fails")}
    status, out, err, _ = run_in_process(lambda a: toolkit.main("prog", "", commands, a),
                                         ["broken"])
    assert status == 1 and out == "" and err.count("\n") == 1
    assert err.startswith("prog: internal error") and "TypeError: unsupported operand" in err
    monkeypatch.setenv(toolkit.INTERNAL_TRACEBACK, "1")
    with pytest.raises(TypeError):
        toolkit.main("prog", "", commands, ["broken"])


def test_a_bad_numba_thread_count_is_an_input_error(monkeypatch):
    # numba would fail inside the first compiled call ("numerical failure: Number of threads
    # specified must be > 0"): the environment is checked first, exit 2
    monkeypatch.setenv("NUMBA_NUM_THREADS", "0")
    status, out, err, _ = run_in_process(orbits.cli.main, ["systems"])
    assert status == 2 and out == "" and "NUMBA_NUM_THREADS must be a positive integer" in err


def test_a_non_utf8_file_name_is_written_and_echoed(tmp_path):
    # a file name that is not UTF-8 is a file like any other: written, and echoed escaped on
    # stdout and in the provenance lines (it was "numerical failure: 'utf-8' codec can't
    # encode character '\\udcff'")
    import os
    import subprocess
    name = os.fsencode(str(tmp_path)) + b"/traj\xff.csv"
    proc = subprocess.run([sys.executable, "-m", "orbits", "l4", "--amplitude", "0.02",
                           "--samples", "4", "--csv", name], capture_output=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert os.path.exists(name) and b"traj\\udcff.csv" in proc.stdout
    with open(name, "rb") as fh:
        text = fh.read().decode("utf-8")  # the provenance lines stay valid UTF-8
    assert "traj\\udcff.csv" in text and len(text.splitlines()) > 4
