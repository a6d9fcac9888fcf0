"""Shared helpers of the robustness suites in this folder (imported by name: tests/robustness is
not a package, and this module's name is unique under tests/)."""

import contextlib
import io
import json
import os
import re
import sys
import time

import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

import orbits.cli

#: Seconds any one example may take (an l4 --correct or a family of 2 members is about 1 s).
BOUND = 20.0
#: Lines stderr may hold: a message, or a few 'warning:' lines.
MAX_STDERR_LINES = 8
PYTHON_PATH_RE = re.compile(r'\.py", line \d+|\.py:\d+: ')
#: A Python parameter name in a message (mass_ratio, out_dir; tol and orders without '--').
PYTHON_NAME_RE = re.compile(
    r"(?<![-\w/.])(?:[a-z]+_[a-z_]+|tol|orders|amplitudes|modes)\b(?![\w/.'])")

# Both tiers draw the same examples on every run (derandomize: a seed from the test's code), so
# that CI never fails on a draw it has not made before; a change of the test or of hypothesis
# draws a new set.
FAST = settings(max_examples=25, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
SLOW = settings(FAST, max_examples=150)


def mostly(usual, rare, tenths=8):
    """``usual`` in ``tenths`` of the draws, ``rare`` in the others: most examples get past
    the parser with one or two hostile values, rather than failing at the first."""
    return st.integers(0, 9).flatmap(lambda k: usual if k < tenths else rare)


def strict_json(text):
    """``json.loads`` refusing the non-strict constants NaN and Infinity."""
    def refuse(name):
        raise ValueError(f"non-strict JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def run_in_process(main, argv):
    """(status, stdout, stderr, seconds) of ``main(argv)`` (argparse's sys.exit included)."""
    out, err = io.StringIO(), io.StringIO()
    start = time.perf_counter()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(list(argv))
        except SystemExit as exc:  # argparse refuses an option by sys.exit(2)
            status = exc.code
    return status, out.getvalue(), err.getvalue(), time.perf_counter() - start


@pytest.fixture(scope="module", autouse=True)
def warm():
    """Load (or compile) the numba kernels once, so that no example pays for it (autouse in
    each module that imports it)."""
    run_in_process(orbits.cli.main, ["l4", "--order", "3", "--correct", "--samples", "3"])
    run_in_process(orbits.cli.main, ["propagate", "--state", "0.5", "0.8", "0", "0",
                                     "--time", "1", "--stm", "--samples", "3"])


def environment(**extra):
    """The environment for a subprocess: this one's, without pytest's own variables."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTEST", "COV_"))}
    env.update(extra)
    return env


def orbits_command(*args):
    """The ``orbits`` command line run by this interpreter."""
    return [sys.executable, "-c", "import sys; from orbits.cli import main; sys.exit(main())",
            *args]


def fake_program(run, module="fake_robustness_command"):
    """A one-command program table for :func:`orbits.plumbing.cli.main` whose command ``go``
    (options ``--json`` and ``--csv``, ``--plot``, ``--bifurcations`` paths) runs
    ``run(args)``."""
    import types

    from orbits.plumbing import cli

    def add_arguments(p):
        cli.add_json(p)
        for option in ("--csv", "--plot", "--bifurcations"):
            p.add_argument(option)

    command = types.ModuleType(module)
    command.add_arguments = add_arguments
    command.run = run
    sys.modules[module] = command
    return {"go": cli.Command(module, "a test command")}


def identity(path):
    """(st_dev, st_ino) of ``path``, symlinks not followed: what a rename would change."""
    st = os.lstat(path)
    return st.st_dev, st.st_ino
