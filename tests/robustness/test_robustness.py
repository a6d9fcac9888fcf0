"""Robustness of both programs and of the public functions (issue 13, "What to show").

Property-based part (hypothesis)
--------------------------------
Random and hostile argument lists go to every ``orbits`` and ``linear-modes`` subcommand, in
this process through ``orbits.cli.main(argv)`` / ``linear_modes.cli.main(argv)``.  Every
example must end with exit status 0, 1 or 2 (130 only for Ctrl-C, which no example sends),
never a traceback or a Python file path on stderr (at most a few lines there), strict JSON on
stdout when ``--json`` was given and the status is 0 (``NaN``/``Infinity`` refused by the
parser), nothing on stdout after a failure, and within :data:`BOUND` seconds.  The same for the
public Python functions: only :class:`InputError` or :class:`NumericalFailure` may escape.

No example can start an expensive valid computation, by construction of the strategies:

* every output path (``--csv``, ``--plot``) and every output directory (``--out`` of
  ``orbits data`` and ``linear-modes paper-tables``) is one the commands refuse before any
  work: under a directory that does not exist, under a regular file, empty, a directory, a
  figure suffix matplotlib does not write.  So ``family``, ``convergence``, ``data`` and
  ``paper-tables`` never compute, and nothing is ever written;
* sizes are small when valid: series orders <= 8, samples and points <= a few hundred,
  Timoshenko/sandwich modes <= 30 (2N Ritz <= 8), Newton iterations <= 3, family members 2;
* durations and periods are short when valid (|t| <= 10 synodic units, or a large time only
  with a step budget of at most 2000 steps).

Those limits leave every hostile value in: NaN, infinities, 1e308, subnormals, negative and
zero sizes, integers of 20 digits, non-numbers, empty strings, wrong counts, unknown options.

Fault part
----------
SIGINT and SIGKILL during writes (``orbits data --quick`` in a subprocess, and a group write
of large files, signalled at several moments); SIGKILL of ``orbits convergence --workers 2``
leaves no worker or resource-tracker process; Ctrl-C prints one line and exits 130; a
read-only install still runs.
"""

import contextlib
import glob
import io
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import linear_modes.cli
import orbits.cli
from orbits.plumbing.errors import InputError, NumericalFailure

#: Seconds any one example may take (an l4 --correct or a family of 2 members is about 1 s).
BOUND = 20.0
#: Lines stderr may hold: a message, or a few 'warning:' lines.
MAX_STDERR_LINES = 8
#: A directory that does not exist, so every output under it is refused before the work.
MISSING = "/nonexistent-l4orbits-robustness"
#: A regular file: nothing can be created under it.
A_FILE = os.path.abspath(__file__)
PYTHON_PATH_RE = re.compile(r'\.py", line \d+|\.py:\d+: ')
#: A Python parameter name in a message (mass_ratio, out_dir; tol and orders without '--').
PYTHON_NAME_RE = re.compile(
    r"(?<![-\w/.])(?:[a-z]+_[a-z_]+|tol|orders|amplitudes|modes)\b(?![\w/.'])")

FAST = settings(max_examples=25, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
SLOW = settings(max_examples=150, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# ------------------------------------------------------------------------------ tokens
HOSTILE_NUMBERS = (
    "nan", "NaN", "-nan", "inf", "-inf", "+Infinity", "infinity", "1e308", "-1e308", "1e309",
    "1e-320", "5e-324", "-5e-324", "0", "-0", "-0.0", "-1", "1e300", "-1e300", "abc", "", " ",
    "0x10", "1_000", "\u0661", "1e", "--", "-", "99999999999999999999",
    "-99999999999999999999", "1,2", "1 2", "\u00e9", "1e-30", "2", "0.5", "1.5",
)
#: Hostile durations: no huge valid number (1e300 time units would run the full step budget,
#: some 10 s; that case has its own test with a small --max-steps).
HOSTILE_TIMES = tuple(v for v in HOSTILE_NUMBERS
                      if not (v.lstrip("-").startswith(("1e30", "9999")) and v != "1e309"))
HOSTILE_INTEGERS = ("0", "-1", "1.5", "1e3", "abc", "", "99999999999999999999", "nan", "inf",
                    "-99999999999999999999", "\u0661", "0x10", "1_0", " 3")
JUNK = ("--bogus", "-x", "---", "-", "--", "=", "\u00e9", "--json=1", "-1", "1e308", "nan")
#: Output files the commands refuse before any work.
BAD_FILES = (f"{MISSING}/out.csv", f"{A_FILE}/out.csv", "", " ", "/", ".", f"{MISSING}/",
             "a.csv/", "/tmp/", "out.txt\x00")
BAD_FIGURES = (f"{MISSING}/figure.png", f"{A_FILE}/figure.png", "", "/", "figure.txt",
               "figure", "figure.png/", "figure.csv", f"{MISSING}/figure.xyz")
#: Output directories the commands refuse before any work (they create a missing one).
BAD_DIRS = ("", " ", A_FILE, f"{A_FILE}/sub", "/proc/nonexistent/sub", "/proc/version",
            "bad\x00dir")
UNITS = ("nd", "km-s", "km-day", "au-day", "au-yr")
BAD_UNITS = ("km", "day", "", "ND", "si")
SYSTEM_NAMES = ("earth-moon", "sun-jupiter", "pluto-charon", "sun-earth", "mars-phobos")
BAD_SYSTEM_NAMES = ("Earth-Moon", "", "moon")
FRAMES = ("synodic", "inertial", "primary", "secondary")


def _positive_number(text):
    try:
        return math.isfinite(float(text)) and float(text) > 0
    except ValueError:
        return False


def mostly(usual, rare, tenths=8):
    """``usual`` in ``tenths`` of the draws, ``rare`` in the others: most examples get past
    the parser with one or two hostile values, rather than failing at the first."""
    return st.integers(0, 9).flatmap(lambda k: usual if k < tenths else rare)


def floats_text(low, high, hostile=HOSTILE_NUMBERS):
    """Valid numbers in [low, high] as text, sometimes a hostile number."""
    return mostly(st.floats(low, high).map(repr), st.sampled_from(hostile))


def ints_text(low, high):
    return mostly(st.integers(low, high).map(str), st.sampled_from(HOSTILE_INTEGERS))


def one(values):
    """An option's value: one token, rarely none or two (wrong counts)."""
    return mostly(values.map(lambda v: [v]),
                  st.one_of(st.just([]), st.tuples(values, values).map(list)), 9)


def several(values, count):
    """``count`` tokens, rarely one less or one more."""
    return mostly(st.just(count), st.sampled_from([count - 1, count + 1]), 9).flatmap(
        lambda n: st.lists(values, min_size=n, max_size=n))


def choice(valid, invalid=("", "x")):
    return one(mostly(st.sampled_from(valid), st.sampled_from(invalid)))


FLAG = st.just([])
MASS_RATIO = one(st.one_of(floats_text(0.0, 0.5), floats_text(0.0385, 0.0386),
                           st.sampled_from(["0.03852089651", "0.0385208965045513",
                                            "0.03852089650455137", "0.5", "0.50000001"])))
# near L4 of the Earth-Moon system, or anywhere, or hostile
STATE = several(st.one_of(floats_text(-1.5, 1.5), st.sampled_from(["0.4878", "0.866"])), 4)
COMMON = {"--mass-ratio": MASS_RATIO, "--system": choice(SYSTEM_NAMES, BAD_SYSTEM_NAMES),
          "--json": FLAG}
FRAME = {"--frame": choice(FRAMES), "--epoch-angle": one(floats_text(-10, 10)),
         "--units": choice(UNITS, BAD_UNITS)}
TOLERANCES = {"--rtol": one(floats_text(1e-14, 1e-6)), "--atol": one(floats_text(1e-14, 1e-6))}

#: command -> (option -> token strategy, options appended last with refused values)
ORBITS = {
    "l4": ({**COMMON, **FRAME, **TOLERANCES,
            "--family": choice(("long", "short"), ("medium", "")),
            "--order": one(ints_text(1, 8)), "--amplitude": one(floats_text(0.0, 0.6)),
            "--master": choice(("tangential", "radial")), "--correct": FLAG,
            "--samples": one(ints_text(2, 200))},
           {"--csv": BAD_FILES}),  # --csv optional here (see OPTIONAL_LAST)
    "propagate": ({**COMMON, **FRAME, **TOLERANCES, "--state": STATE,
                   "--time": one(floats_text(-10.0, 10.0, HOSTILE_TIMES)), "--samples": one(ints_text(2, 200)),
                   "--stm": FLAG, "--max-steps": one(ints_text(1, 2000)),
                   "--min-radius": one(floats_text(0.0, 0.1)),
                   "--collision-radius": one(st.one_of(floats_text(0.0, 0.1),
                                                       st.just("physical")))},
                  {"--csv": BAD_FILES}),
    "correct": ({**COMMON, "--units": choice(UNITS, BAD_UNITS), "--state": STATE, "--period": one(floats_text(0.1, 30.0, HOSTILE_TIMES)),
                 "--fix": choice(("jacobi", "period"), ("energy",)),
                 "--jacobi-constant": one(floats_text(2.9, 3.1)),
                 "--tol": one(floats_text(1e-13, 1e-8)),
                 "--max-iterations": one(ints_text(1, 3))}, {}),
    "family": ({**COMMON, "--units": choice(UNITS, BAD_UNITS),
                "--family": choice(("long", "short", "vertical", "axial"), ("vertical-branch",)),
                "--count": one(ints_text(2, 10**4)), "--step": one(floats_text(0.0, 1.0)),
                "--max-jacobi-change": one(floats_text(0.0, 1.0)),
                "--seed-amplitude": one(floats_text(0.0, 1.0)),
                "--max-resonance-order": one(ints_text(2, 100)),
                "--max-distance": one(floats_text(0.0, 2.0))},
               {"--plot": BAD_FIGURES, "--csv": BAD_FILES}),
    "convergence": ({**COMMON, "--units": choice(UNITS, BAD_UNITS),
                     "--family": choice(("long", "short", "vertical")),
                     "--orders": one(mostly(
                         st.lists(st.integers(1, 8).map(str), min_size=1, max_size=4),
                         st.lists(ints_text(-5, 70), min_size=0, max_size=4)).map(",".join)),
                     "--amplitudes": one(mostly(
                         st.lists(st.floats(1e-9, 0.6).map(repr), min_size=1, max_size=4),
                         st.lists(floats_text(-1, 2), min_size=0, max_size=4)).map(",".join)),
                     "--correct": FLAG, "--workers": one(ints_text(1, 4)), "--quiet": FLAG},
                    {"--plot": BAD_FIGURES, "--csv": BAD_FILES}),
    "data": ({"--quick": FLAG, "--workers": one(ints_text(1, 4)), "--quiet": FLAG,
              "--json": FLAG}, {"--out": BAD_DIRS}),
    "systems": ({"--json": FLAG}, {}),
}

POSITIVE = one(st.one_of(floats_text(1e-3, 1e3), floats_text(1e-300, 1e300)))
#: Hostile numbers that every positive option refuses (no valid extreme among them).
REFUSED_NUMBERS = tuple(v for v in HOSTILE_NUMBERS if not _positive_number(v))
#: Positive options of the sandwich beam and the rotor: moderate and extreme valid values (the
#: extreme ones once reached the library bugs of FORMER_LIBRARY_BUGS).
MODERATE = POSITIVE
ROTOR = {"--mass": MODERATE, "--jt": MODERATE, "--jp": MODERATE, "--d11": MODERATE,
         "--d12": one(st.one_of(floats_text(-1e3, 1e3, REFUSED_NUMBERS),
                                floats_text(-1e300, 1e300, REFUSED_NUMBERS))),
         "--d22": MODERATE}
ROTOR_REQUIRED = ("--mass", "--jt", "--jp", "--d11", "--d12", "--d22")
LINEAR_MODES = {
    "two-dof": ({"--m1": POSITIVE, "--m2": POSITIVE, "--k1": POSITIVE, "--k2": POSITIVE,
                 "--json": FLAG}, {}),
    # valid --modes <= 8 so that --compare / --method ritz (O(N^4)) stays quick
    "timoshenko": ({"--thickness-ratio": one(floats_text(0.0, 1.0)),
                    "--modes": one(ints_text(1, 8)),
                    "--method": choice(("exact", "ritz", "substitution"), ("fem",)),
                    "--shear-coefficient": POSITIVE,
                    "--poisson": one(floats_text(-1.0, 0.5)), "--compare": FLAG,
                    "--youngs-modulus": POSITIVE, "--density": POSITIVE, "--length": POSITIVE,
                    "--json": FLAG}, {}),
    "sandwich": ({"--modes": one(ints_text(1, 8)),
                  "--method": choice(("ritz", "substitution"), ("exact",)),
                  "--youngs-modulus": MODERATE, "--core-shear-modulus": MODERATE,
                  "--face-density": MODERATE, "--core-density": MODERATE,
                  "--face-thickness": MODERATE, "--core-thickness": MODERATE,
                  "--length": MODERATE, "--compare": FLAG, "--json": FLAG}, {}),
    "rotating-mass": ({"--mass": POSITIVE, "--stiffness": POSITIVE,
                       "--speed": one(floats_text(0.0, 1e300)), "--json": FLAG}, {}),
    "rotor": ({**ROTOR, "--speed": one(floats_text(0.0, 1e300)), "--json": FLAG}, {}),
    "campbell": ({**ROTOR, "--max-speed": MODERATE, "--points": one(ints_text(2, 300)),
                  "--orders": one(mostly(
                      st.lists(st.floats(0.1, 5).map(repr), min_size=1, max_size=3),
                      st.lists(floats_text(-2, 5), min_size=0, max_size=3)).map(",".join)),
                  "--json": FLAG}, {"--plot": BAD_FIGURES}),
    "paper-tables": ({"--json": FLAG}, {"--out": BAD_DIRS}),
}
#: Bugs the fuzz found in linear_modes with extreme valid values (fixed; kept as regression
#: cases, each one command line that must now be a one-line numerical failure).
FORMER_LIBRARY_BUGS = {
    # numpy's Polynomial.__add__ swallows the FloatingPointError of in_double_range's errstate
    # and returns NotImplemented: "TypeError: unsupported operand type(s) for +"
    "sandwich TypeError": "sandwich --core-shear-modulus 70.59 --core-thickness 1.175e-38 "
                          "--youngs-modulus 7.65e299 --face-thickness 70.59 --length 8.9 "
                          "--modes 10",
    # genuine_roots finds one root where it indexes two: "IndexError: index 1 is out of bounds"
    "sandwich IndexError": "sandwich --length 4.25e16 --youngs-modulus 1e-30 --core-density "
                           "4.82e299 --modes 3",
    # scipy brentq's RuntimeError "Failed to converge after 500 iterations" is not caught
    "rotor brentq": "rotor --jt 1.71e299 --mass 0.001 --d12 0 --jp 0.001 --d11 0.001 "
                    "--d22 0.001",
    "campbell brentq": "campbell --mass 0.001 --max-speed 0.001 --jp 0.001 --jt 0.001 --d12 0 "
                       "--d22 0.001 --d11 1e-300",
}
#: Options most examples should carry, so that the run gets past argparse often.
REQUIRED = {"propagate": ("--state", "--time"),
            "correct": ("--state", "--period", "--max-iterations"),
            "family": ("--family",), "convergence": ("--family", "--orders", "--amplitudes"),
            "two-dof": ("--m1", "--m2", "--k1", "--k2"),
            "timoshenko": ("--thickness-ratio", "--modes"), "sandwich": ("--modes",),
            "rotating-mass": ("--mass", "--stiffness"), "rotor": ROTOR_REQUIRED,
            "campbell": ROTOR_REQUIRED + ("--max-speed",)}


#: Options that exclude each other (argparse refuses both): rarely given together.
EXCLUSIVE = (("--mass-ratio", "--system"), ("--epoch-angle", "--frame"))
#: Output options that are optional: given in a quarter of the examples (refused when given).
OPTIONAL_LAST = {"--plot", "--csv:l4", "--csv:propagate"}


@st.composite
def argument_lists(draw, command, table):
    """``[command, ...]``: options of the command (the usual ones with probability 0.9 each),
    mostly valid values with some hostile ones, rarely junk tokens, and the refused outputs
    last (optional ones in a quarter of the examples)."""
    options, last = table[command]
    usual = REQUIRED.get(command, ())
    chosen = [o for o in usual if draw(st.integers(0, 9)) < 9]
    others = [o for o in options if o not in usual]
    chosen += draw(st.lists(st.sampled_from(others), unique=True, max_size=min(len(others), 5))
                   if others else st.just([]))
    for group in EXCLUSIVE:
        if draw(st.integers(0, 9)) < 9:  # usually at most one of the group
            chosen = [o for o in chosen if o not in group[1:]] if group[0] in chosen else chosen
    if "--epoch-angle" in chosen and draw(st.integers(0, 9)) < 9:
        chosen.append("--frame")  # and then an inertial frame (below), usually
    chosen = draw(st.permutations(chosen))
    argv = [command]
    for option in chosen:
        values = draw(options[option])
        if option == "--frame" and "--epoch-angle" in chosen and draw(st.integers(0, 9)) < 9:
            values = [draw(st.sampled_from(FRAMES[1:]))]
        argv += [option, *values]
    for token in draw(mostly(st.just([]), st.lists(st.sampled_from(JUNK), max_size=2), 7)):
        argv.insert(draw(st.integers(1, len(argv))), token)
    for option, values in last.items():  # last: a later valid value cannot override them
        if ({option, f"{option}:{command}"} & OPTIONAL_LAST) and draw(st.integers(0, 3)) < 3:
            continue
        argv += [option, draw(st.sampled_from(values))]
    return argv


def _strict(text):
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


def check_command_contract(main, argv):
    status, out, err, seconds = run_in_process(main, argv)
    said = f"argv={argv!r}\nstatus={status}\nstderr={err[-2000:]}\nstdout={out[:500]}"
    assert status in (0, 1, 2), said
    assert "Traceback" not in err and not PYTHON_PATH_RE.search(err), said
    assert "internal error" not in err, said  # a bug caught by the last-resort handler
    assert len(err.splitlines()) <= MAX_STDERR_LINES, said
    if status != 0:
        assert out == "", said
        assert err.strip(), said  # a failure says why
    elif "--json" in argv:
        _strict(out)
    if status == 2:  # the message names the flag, not the Python parameter
        unquoted = re.sub(r"'[^']*'|\"[^\"]*\"", "''", err)
        assert not PYTHON_NAME_RE.search(unquoted), said
    assert seconds < BOUND, said
    return status


@pytest.fixture(scope="module", autouse=True)
def warm():
    """Load (or compile) the numba kernels once, so that no example pays for it."""
    run_in_process(orbits.cli.main, ["l4", "--order", "3", "--correct", "--samples", "3"])
    run_in_process(orbits.cli.main, ["propagate", "--state", "0.5", "0.8", "0", "0",
                                     "--time", "1", "--stm", "--samples", "3"])


def _fuzz(main, table, command, examples):
    @settings(examples)
    @given(argument_lists(command, table))
    def check(argv):
        check_command_contract(main, argv)

    check()


@pytest.mark.parametrize("command", list(ORBITS))
def test_orbits_commands_never_crash(command):
    _fuzz(orbits.cli.main, ORBITS, command, FAST)


@pytest.mark.parametrize("command", list(LINEAR_MODES))
def test_linear_modes_commands_never_crash(command):
    _fuzz(linear_modes.cli.main, LINEAR_MODES, command, FAST)


@pytest.mark.slow
@pytest.mark.parametrize("command", list(ORBITS))
def test_orbits_commands_never_crash_many(command):
    _fuzz(orbits.cli.main, ORBITS, command, SLOW)


@pytest.mark.slow
@pytest.mark.parametrize("command", list(LINEAR_MODES))
def test_linear_modes_commands_never_crash_many(command):
    _fuzz(linear_modes.cli.main, LINEAR_MODES, command, SLOW)


def test_every_command_is_fuzzed():
    """A command added to a program's table must be added here too."""
    from linear_modes.cli import COMMANDS as LM
    from orbits.cli import COMMANDS as OC

    assert set(OC) == set(ORBITS) and set(LM) == set(LINEAR_MODES)


# ------------------------------------------------------------------- the Python functions
def _hostile_objects(huge_ints=True):
    return st.sampled_from([None, "0.01", "abc", "", [], (), {}, [0.01], [[0.01]], True, False,
                            1j, object(), np.array([]), np.array([0.01, 0.02]),
                            np.array(["a"]), b"1", slice(1), float("nan"), float("inf"),
                            -float("inf")] + ([10**400, -(10**400)] if huge_ints else []))


def number(low, high, tenths=7):
    """A valid number (float, numpy scalar or int) in [low, high], or a hostile value."""
    valid = st.one_of(st.floats(low, high), st.floats(low, high).map(np.float64),
                      st.floats(low, high).map(np.float32))
    return mostly(valid, st.one_of(st.floats(), _hostile_objects()), tenths)


def integer(low, high, tenths=7, huge=True):
    """A valid integer in [low, high], or a hostile one: zero or negative, past 64 bits (with
    ``huge``), not an int at all -- never a large valid count that would start long work."""
    big = [st.integers(2**63, 10**30)] if huge else []
    return mostly(st.one_of(st.integers(low, high), st.integers(low, high).map(np.int64)),
                  st.one_of(st.integers(-(10**30), 0), *big, st.sampled_from(
                      [0, -1, 2.5, 3.0, "3", True, np.float64(3.0)]),
                      _hostile_objects(huge)), tenths)


def array(shape, low, high, huge_ints=True):
    """A float array of ``shape`` with entries in [low, high], or a hostile array."""
    size = int(np.prod(shape))
    valid = st.lists(st.floats(low, high), min_size=size, max_size=size).map(
        lambda v: np.reshape(v, shape))
    wrong = st.one_of(st.lists(st.floats(), min_size=0, max_size=7).map(np.asarray),
                      st.lists(st.floats(low, high), min_size=size, max_size=size).map(
                          lambda v: [repr(x) for x in v]),
                      st.lists(st.floats(low, high), min_size=size, max_size=size).map(
                          lambda v: np.reshape(v, (1, *shape))), _hostile_objects(huge_ints))
    return mostly(valid, wrong, 7)


MU = number(1e-4, 0.05)
FAMILY = mostly(st.sampled_from(["long", "short"]), st.sampled_from(["LONG", "", None, 1]))
MASTER = mostly(st.sampled_from(["tangential", "radial"]), st.sampled_from(["x", None, 0]))
def _near_l4(huge_ints=True):
    return array((4,), -0.05, 0.05, huge_ints).map(
        lambda s: s + np.array([0.4878494, 0.8660254, 0, 0]) if isinstance(s, np.ndarray)
        and s.shape == (4,) else s)


NEAR_L4 = _near_l4()
#: propagate(10**400, ...) once raised OverflowError from np.asarray (fixed: InputError).
PROPAGATED_STATE = NEAR_L4
TOLERANCE = number(1e-14, 1e-6)
SMALL_TIME = number(-10.0, 10.0)


def _call(function, **kwargs):
    """Call; only InputError and NumericalFailure may escape (and in BOUND seconds), and a
    normal return must not follow a floating-point warning (an overflow passed on as a
    result: numpy warns where it should have stopped)."""
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            function(**kwargs)
        except (InputError, NumericalFailure):
            caught = []
    numeric = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)
               or "LinAlgWarning" in w.category.__name__]
    assert not numeric, (numeric, kwargs)
    assert time.perf_counter() - start < BOUND, kwargs


def _api(function, examples, **strategies):
    @settings(examples)
    @given(st.fixed_dictionaries(strategies))
    def check(kwargs):
        _call(function, **kwargs)

    check()


def _orbits_cases():
    from orbits import (build_model, convergence_sweep, correct_orbit, follow_family,
                        propagate, propagate_stm, verify_orbit)

    return {
        # orders <= 8 when valid: the build grows like order^5
        "build_model": (build_model, dict(mass_ratio=MU, family=FAMILY,
                                          order=integer(1, 8), master=MASTER)),
        # a step budget of <= 2000 steps bounds every duration
        "propagate": (propagate, dict(
            state=PROPAGATED_STATE, duration=mostly(SMALL_TIME, number(-1e300, 1e300), 8),
            mass_ratio=MU, rtol=TOLERANCE, atol=TOLERANCE,
            # a plain int max_steps of 2**64 once reached numba as an OverflowError (fixed)
            times=mostly(st.none(), array((3,), -10, 10), 7),
            max_steps=integer(1, 2000, 9),
            min_radius=number(0.0, 0.1), method=mostly(st.sampled_from(["taylor", "DOP853"]),
                                                       st.sampled_from(["rk4", None, 3])))),
        "propagate_stm": (propagate_stm, dict(
            state=PROPAGATED_STATE, duration=SMALL_TIME, mass_ratio=MU, rtol=TOLERANCE, atol=TOLERANCE,
            max_steps=integer(1, 2000, 9))),
        # periods <= 30, at most 3 Newton updates
        "correct_orbit": (correct_orbit, dict(
            state=NEAR_L4, period=number(0.1, 30.0), mass_ratio=MU,
            fix=mostly(st.sampled_from(["jacobi", "period"]), st.sampled_from(["x", None])),
            jacobi_constant=mostly(st.none(), number(2.9, 3.1)), tol=number(1e-12, 1e-8),
            max_iterations=integer(1, 3, 9), rtol=TOLERANCE, atol=TOLERANCE)),
        "verify_orbit": (verify_orbit, dict(
            state=NEAR_L4, period=number(0.1, 30.0), mass_ratio=MU,
            correct=st.sampled_from([False, False, True, "yes"]), rtol=TOLERANCE,
            atol=TOLERANCE)),
        # two members at most when the count is valid (a member is about a second)
        "follow_family": (follow_family, dict(
            mass_ratio=MU, family=FAMILY, count=mostly(st.just(2), integer(2, 2, 0), 3),
            step=number(1e-4, 0.1), max_jacobi_change=mostly(st.none(), number(1e-6, 1.0)),
            seed_amplitude=number(1e-4, 0.05), max_resonance_order=integer(2, 10),
            max_distance=mostly(st.none(), number(1e-3, 1.0)), tol=number(1e-12, 1e-8),
            max_iterations=integer(1, 12), rtol=TOLERANCE, atol=TOLERANCE)),
        # at most 4 x 3 cases of order <= 6, serially
        "convergence_sweep": (convergence_sweep, dict(
            mass_ratio=MU, family=FAMILY,
            orders=mostly(st.lists(st.integers(1, 6), min_size=1, max_size=4),
                          st.one_of(integer(1, 6, 0), st.lists(integer(1, 6), max_size=3))),
            amplitudes=mostly(st.lists(st.floats(1e-6, 0.5), min_size=1, max_size=3),
                              st.one_of(number(1e-6, 0.5, 0),
                                        st.lists(number(1e-6, 0.5), max_size=3))),
            correct=st.just(False), master=MASTER, rtol=TOLERANCE, atol=TOLERANCE)),
    }


POSITIVE_NUMBER = number(1e-3, 1e3)


def _linear_modes_cases():
    import importlib

    from linear_modes import discrete, rotors, sandwich, timoshenko

    try:  # the Campbell diagram has its own module now
        diagrams = importlib.import_module("linear_modes.campbell")
    except ImportError:
        diagrams = rotors

    rotor = dict(mass=POSITIVE_NUMBER, jt=POSITIVE_NUMBER, jp=POSITIVE_NUMBER,
                 d11=POSITIVE_NUMBER, d12=number(-10.0, 10.0), d22=POSITIVE_NUMBER)
    beam = dict(thickness_ratio=number(1e-6, 0.99), modes=integer(1, 30),
                shear_coefficient=POSITIVE_NUMBER, poisson=number(-0.99, 0.49))
    return {
        "two_dof": (discrete.two_dof, dict(m1=POSITIVE_NUMBER, m2=POSITIVE_NUMBER,
                                           k1=POSITIVE_NUMBER, k2=POSITIVE_NUMBER)),
        "substitution_modes": (discrete.substitution_modes, dict(
            mass=array((3, 3), -10, 10), stiffness=array((3, 3), -10, 10),
            master=integer(0, 2))),
        "eigen_modes": (discrete.eigen_modes, dict(
            mass=array((2, 2), -10, 10), stiffness=array((2, 2), -10, 10))),
        "timoshenko.substitution": (timoshenko.substitution, beam),
        "timoshenko.exact": (timoshenko.exact, beam),
        "timoshenko.ritz": (timoshenko.ritz, {**beam, "modes": integer(1, 8)}),
        "timoshenko.angular_frequencies": (timoshenko.angular_frequencies, dict(
            frequency_parameters=array((3,), 0.1, 10), youngs_modulus=POSITIVE_NUMBER,
            density=POSITIVE_NUMBER, thickness=POSITIVE_NUMBER, length=POSITIVE_NUMBER)),
        "sandwich.substitution": (sandwich.substitution, dict(
            modes=integer(1, 20), beam=mostly(st.none(), st.just(sandwich.SandwichBeam())))),
        "sandwich.beam": (sandwich.SandwichBeam, dict(
            youngs_modulus=number(1e9, 1e12), core_shear_modulus=number(1e6, 1e9),
            face_density=POSITIVE_NUMBER, core_density=POSITIVE_NUMBER,
            face_thickness=number(1e-4, 1e-2), core_thickness=number(1e-3, 1e-1),
            length=number(0.1, 10.0))),
        "rotating_mass": (rotors.rotating_mass, dict(mass=POSITIVE_NUMBER,
                                                     stiffness=POSITIVE_NUMBER,
                                                     speed=number(0.0, 1e3))),
        "rotor": (rotors.rotor, {**rotor, "speed": number(0.0, 1e3)}),
        "rotor_eigen": (rotors.rotor_eigen, {**rotor, "speed": number(0.0, 1e3)}),
        "critical_speeds": (diagrams.critical_speeds, {**rotor, "order": number(0.1, 5.0)}),
        "campbell": (diagrams.campbell, {**rotor, "speeds": array((5,), 0.0, 100.0),
                                       "orders": mostly(st.just((1.0,)),
                                                        st.lists(number(0.1, 5.0),
                                                                 max_size=3))}),
    }


ORBITS_FUNCTIONS = ("build_model", "propagate", "propagate_stm", "correct_orbit",
                    "verify_orbit", "follow_family", "convergence_sweep")
LINEAR_MODES_FUNCTIONS = ("two_dof", "substitution_modes", "eigen_modes",
                          "timoshenko.substitution", "timoshenko.exact", "timoshenko.ritz",
                          "timoshenko.angular_frequencies", "sandwich.substitution",
                          "sandwich.beam", "rotating_mass", "rotor", "rotor_eigen",
                          "critical_speeds", "campbell")
API_FAST = settings(FAST, max_examples=12)


@pytest.mark.parametrize("name", ORBITS_FUNCTIONS)
def test_orbits_functions_raise_only_input_error_or_numerical_failure(name):
    function, strategies = _orbits_cases()[name]
    _api(function, settings(API_FAST, max_examples=4) if name == "follow_family" else API_FAST,
         **strategies)


@pytest.mark.parametrize("name", LINEAR_MODES_FUNCTIONS)
def test_linear_modes_functions_raise_only_input_error_or_numerical_failure(name):
    function, strategies = _linear_modes_cases()[name]
    _api(function, API_FAST, **strategies)


@pytest.mark.slow
@pytest.mark.parametrize("name", ORBITS_FUNCTIONS + LINEAR_MODES_FUNCTIONS)
def test_functions_raise_only_input_error_or_numerical_failure_many(name):
    function, strategies = {**_orbits_cases(), **_linear_modes_cases()}[name]
    _api(function, settings(SLOW, max_examples=30 if name == "follow_family" else 100),
         **strategies)


def test_propagate_huge_time_stops_at_the_step_budget():
    """The one hostile duration the strategies leave out (see HOSTILE_TIMES): 1e300 time units
    with a budget of 1000 steps is a step-limit failure, quickly."""
    status, out, err, seconds = run_in_process(orbits.cli.main, [
        "propagate", "--state", "0.5", "0.8", "0", "0", "--time", "1e300", "--max-steps",
        "1000"])
    assert status == 1 and out == "" and len(err.splitlines()) == 1 and seconds < BOUND


@pytest.mark.parametrize("path", ["a.csv/", "bad\x00name.csv"])
def test_output_paths_refused_before_the_work(path, tmp_path, monkeypatch):
    """A path that names a directory ('a.csv/') used to pass the check and fail after the
    integration with a message about an internal temporary file; a NUL byte used to be a
    'numerical failure'.  Both are input errors now, before any work."""
    monkeypatch.chdir(tmp_path)
    status, out, err, _ = run_in_process(orbits.cli.main, [
        "propagate", "--state", "0.5", "0.8", "0", "0", "--time", "1", "--samples", "3",
        "--csv", path])
    assert status == 2 and "--csv" in err and ".tmp-" not in err
    assert os.listdir(tmp_path) == []


# ------------------------------------------------------------------------------ faults
def _environment(**extra):
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTEST", "COV_"))}
    env.update(extra)
    return env


def _orbits_command(*args):
    return [sys.executable, "-c", "import sys; from orbits.cli import main; sys.exit(main())",
            *args]


def _processes_in_group(pgid):
    """Pids of the live processes (zombies excluded) whose process group is ``pgid``."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as fh:
                stat = fh.read()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if fields[0] != "Z" and int(fields[2]) == pgid:  # state, ppid, pgrp
            found.append(int(entry))
    return found


def _children(pid):
    return [p for p in _processes_in_group(os.getpgid(pid)) if p != pid]


def _wait_gone(pgid, seconds=5.0):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if not _processes_in_group(pgid):
            return []
        time.sleep(0.05)
    return _processes_in_group(pgid)


def _whole_csv(path):
    """A complete product file: provenance header, a newline at the end, every data row as
    long as the header row."""
    import csv

    text = open(path, encoding="utf-8").read()
    assert text.startswith("# l4orbits") and text.endswith("\n"), path
    rows = list(csv.reader(line for line in text.splitlines() if not line.startswith("#")))
    assert len(rows) >= 2 and all(len(r) == len(rows[0]) for r in rows), path


def _signal_when(proc, folder, sig, delay):
    """Send ``sig`` after ``delay`` seconds, or (delay None) as soon as a temporary file of a
    group write appears in ``folder`` (the write under way); True if the signal was sent
    before the process ended."""
    end = time.monotonic() + (60.0 if delay is None else delay)
    while time.monotonic() < end and proc.poll() is None:
        if delay is None and glob.glob(os.path.join(folder, ".tmp-*")):
            break
        time.sleep(0.001 if delay is None else 0.01)
    if proc.poll() is not None:
        return False
    proc.send_signal(sig)
    return True


def _data_run_signalled(folder, sig, delay):
    from orbits.products.data import FILES

    os.makedirs(folder, exist_ok=True)
    old = {}
    for name in FILES:  # the previous products: recognisable content
        old[name] = f"# previous {name}\nx\n1\n".encode()
        with open(os.path.join(folder, name), "wb") as fh:
            fh.write(old[name])
    proc = subprocess.Popen(_orbits_command("data", "--quick", "--quiet", "--out", folder),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=_environment(), start_new_session=True)
    sent = _signal_when(proc, folder, sig, delay)
    out, err = proc.communicate(timeout=120)
    replaced = 0
    for name in FILES:
        path = os.path.join(folder, name)
        data = open(path, "rb").read()
        if data != old[name]:
            _whole_csv(path)
            replaced += 1
    return (sent, proc.returncode, err.decode(), glob.glob(os.path.join(folder, ".tmp-*")),
            replaced == len(FILES))


def _interrupted(err):
    """stderr of an interrupted run: 'orbits: interrupted', after at most the one-line notice
    that numba compiles (a cold cache, as on a fresh install)."""
    lines = err.splitlines()
    return lines[-1:] == ["orbits: interrupted"] and len(lines) <= 2 and "Traceback" not in err \
        and all(line.startswith("orbits: compiling") for line in lines[:-1])


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["SIGINT", "SIGKILL"])
def test_signal_during_the_data_write_leaves_previous_files_whole(sig, tmp_path):
    """``orbits data --quick`` signalled the moment its group write starts (a temporary file
    appears): every product is its previous bytes or a whole new file; after SIGINT, exit 130,
    the one line 'interrupted' and no temporary file left (SIGKILL cannot clean up)."""
    sent, status, err, leftovers, _ = _data_run_signalled(str(tmp_path / "data"), sig, None)
    if sig == signal.SIGINT and sent:
        # the write of these small files can end between the last poll and the signal: then
        # the run finished (exit 0) with every file whole, which is as good
        assert status in (0, 130) and leftovers == [] and "Traceback" not in err
        assert status == 0 or _interrupted(err)
    elif sig == signal.SIGKILL and sent:
        assert status == -signal.SIGKILL


@pytest.mark.slow
# from 1 s on: a Ctrl-C in the interpreter's own start-up (imports before the command's code
# runs, about the first 0.3 s on a loaded machine) is Python's KeyboardInterrupt, not ours
@pytest.mark.parametrize("delay", [1.0, 1.5, 3.0, 4.5, 6.0])
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["SIGINT", "SIGKILL"])
def test_signal_at_any_moment_of_data_leaves_previous_files_whole(sig, delay, tmp_path):
    sent, status, err, leftovers, all_new = _data_run_signalled(str(tmp_path / "data"), sig,
                                                                delay)
    if sig == signal.SIGINT and sent:
        assert "Traceback" not in err and leftovers == []
        # a signal after the group write had replaced every product (the whole run lasts
        # about 5 s on a fast machine) finds the work done: exit 0, or, once the interpreter's
        # shutdown has reset the SIGINT handler, death by the signal (the shell's 130)
        if not (all_new and status in (0, -signal.SIGINT)):
            assert status == 130 and _interrupted(err)


GROUP_WRITE = textwrap.dedent("""
    import sys
    from orbits.plumbing.files import atomic_write_group
    folder = sys.argv[1]
    big = b"new\\n" * (40 * 2**20 // 4)  # 40 MB each: the write lasts long enough to hit
    atomic_write_group({f"{folder}/{name}": big for name in ("a.csv", "b.csv", "c.csv")})
""")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["SIGINT", "SIGKILL"])
@pytest.mark.parametrize("moment", [None, 0.05])
def test_signal_during_a_group_write_keeps_every_file_whole(sig, moment, tmp_path):
    """A group write of three 40 MB files, signalled when its first temporary file appears
    or shortly after: each target is wholly old or wholly new; SIGINT removes every
    temporary file."""
    old = {name: f"old {name}\n".encode() for name in ("a.csv", "b.csv", "c.csv")}
    for name, data in old.items():
        (tmp_path / name).write_bytes(data)
    proc = subprocess.Popen([sys.executable, "-c", GROUP_WRITE, str(tmp_path)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=_environment())
    end = time.monotonic() + 30
    while not glob.glob(str(tmp_path / ".tmp-*")) and proc.poll() is None \
            and time.monotonic() < end:
        time.sleep(0.0005)
    if moment:
        time.sleep(moment)
    sent = proc.poll() is None
    if sent:
        proc.send_signal(sig)
    proc.communicate(timeout=60)
    new = b"new\n" * (40 * 2**20 // 4)
    for name, data in old.items():
        assert (tmp_path / name).read_bytes() in (data, new)
    if sig == signal.SIGINT:
        assert glob.glob(str(tmp_path / ".tmp-*")) == []
    assert sent or proc.returncode == 0


CONVERGENCE = ("convergence", "--mass-ratio", "0.001", "--family", "long", "--orders",
               "5,7,9,11,13,15", "--amplitudes", "0.01,0.02,0.03,0.04,0.05,0.06",
               "--correct", "--quiet", "--workers", "2")


def _start_convergence(tmp_path):
    proc = subprocess.Popen(_orbits_command(*CONVERGENCE, "--csv", str(tmp_path / "c.csv")),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=_environment(), start_new_session=True)
    end = time.monotonic() + 60  # until both workers run (and the resource tracker)
    while len(_children(proc.pid)) < 2 and proc.poll() is None and time.monotonic() < end:
        time.sleep(0.05)
    time.sleep(0.5)
    assert proc.poll() is None, proc.communicate()
    return proc


def test_sigkill_of_a_workers_run_leaves_no_process(tmp_path):
    """SIGKILL of ``orbits convergence --workers 2``: the pool workers and the resource
    tracker end too, within a few seconds (process group scanned in /proc)."""
    proc = _start_convergence(tmp_path)
    pgid = os.getpgid(proc.pid)
    assert len(_processes_in_group(pgid)) >= 3  # the run and its two workers
    proc.kill()
    proc.communicate(timeout=30)
    left = _wait_gone(pgid)
    for pid in left:  # do not leave them to other tests
        os.kill(pid, signal.SIGKILL)
    assert left == []
    assert not (tmp_path / "c.csv").exists()


def test_ctrl_c_of_a_workers_run_is_one_line_and_exit_130(tmp_path):
    """Ctrl-C reaches the whole foreground process group (the run and its workers): the run
    prints the one line 'orbits: interrupted', exits 130, and no worker prints a traceback
    or stays behind."""
    proc = _start_convergence(tmp_path)
    pgid = os.getpgid(proc.pid)
    os.killpg(pgid, signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    left = _wait_gone(pgid)
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    assert proc.returncode == 130 and _interrupted(err.decode()), err.decode()
    assert out == b"" and left == []
    assert not (tmp_path / "c.csv").exists()


# ---------------------------------------------------------------------- read-only install
READ_ONLY_MOUNT = shutil.which("unshare") is not None and shutil.which("mount") is not None


def _read_only_install(tmp_path, code):
    """Run ``code`` with the package copied to a directory bind-mounted read-only (in a
    private mount namespace, ``unshare -m``: nothing outside the subprocess sees the mount),
    HOME and XDG_CACHE_HOME unwritable (/proc/nonexistent), NUMBA_CACHE_DIR unset."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(orbits.__file__)))
    pkg = tmp_path / "pkg"
    for name in ("orbits", "linear_modes"):
        shutil.copytree(os.path.join(root, name), pkg / name,
                        ignore=shutil.ignore_patterns("__pycache__"))
    (tmp_path / "tmp").mkdir()
    # python -S: no site, so the editable install's path hook does not point back at this
    # tree; the dependencies come from site-packages on PYTHONPATH, after the copy
    site_packages = os.path.dirname(os.path.dirname(np.__file__))
    env = _environment(HOME="/proc/nonexistent", XDG_CACHE_HOME="/proc/nonexistent",
                       PYTHONPATH=f"{pkg}{os.pathsep}{site_packages}",
                       TMPDIR=str(tmp_path / "tmp"), PYTHONDONTWRITEBYTECODE="1")
    env.pop("NUMBA_CACHE_DIR", None)
    script = (f"mount --bind -o ro {pkg} {pkg} && touch {pkg}/x 2>/dev/null && exit 9; "
              f'exec "{sys.executable}" -S -c "$0"')
    return subprocess.run(["unshare", "-m", "sh", "-c", script, code], capture_output=True,
                          text=True, env=env, timeout=600, cwd=tmp_path)  # not this tree


READ_ONLY_IMPORTS = textwrap.dedent("""
    import orbits, orbits.integrate, orbits.series.planar, orbits.series.lindstedt, orbits.series.trivariate
    import orbits.series.vertical_relations, orbits.cli.l4, orbits.cli.propagate
    print(orbits.__file__)
    from orbits.cli import main
    raise SystemExit(main(["systems", "--json"]))
""")


@pytest.mark.skipif(not READ_ONLY_MOUNT, reason="needs unshare and mount")
def test_read_only_install_imports_and_runs(tmp_path):
    """The package on a read-only bind mount with no writable HOME: every numba module
    imports (numba's cache decorator used to raise "no locator available" at import), one
    line on stderr names the fallback cache directory, and a command succeeds."""
    res = _read_only_install(tmp_path, "import sys\n" + READ_ONLY_IMPORTS)
    assert res.returncode == 0, res.stderr
    assert res.stdout.splitlines()[0].startswith(str(tmp_path / "pkg"))
    _strict(res.stdout.splitlines()[1])
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and "not writable; numba caches compiled kernels in" in lines[0]
    assert str(tmp_path / "tmp") in lines[0]


@pytest.mark.slow
@pytest.mark.skipif(not READ_ONLY_MOUNT, reason="needs unshare and mount")
def test_read_only_install_propagates(tmp_path):
    """The same, with the integrator compiled into the fallback cache (some 20 s)."""
    res = _read_only_install(tmp_path, textwrap.dedent("""
        from orbits.cli import main
        raise SystemExit(main(["propagate", "--state", "0.5", "0.8", "0", "0", "--time", "1",
                               "--json"]))
    """))
    assert res.returncode == 0, res.stderr
    assert _strict(res.stdout)["time"] == 1.0


# ------------------------------------------------------------------------------ messages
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


@pytest.mark.parametrize("argv, expected", [
    # the bound unrounded: 0.03852089651 is above Routh's 0.038520896504551...
    (["l4", "--mass-ratio", "0.03852089651"], "0.03852089650455137"),
    (["correct", "--state", "0.5", "0.8", "0", "0", "--period", "6", "--fix", "period",
      "--jacobi-constant", "3"], "--jacobi-constant applies to --fix jacobi"),
    (["propagate", "--state", "0.5", "0.8", "0", "0", "--time", "1", "--max-steps",
      "99999999999999999999"], "--max-steps"),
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


@pytest.mark.parametrize("name", sorted(FORMER_LIBRARY_BUGS))
def test_former_library_bugs_are_numerical_failures(name, capsys):
    """Regression: each command line once raised TypeError, IndexError or brentq's
    RuntimeError from the library; now a one-line numerical failure naming the options."""
    from linear_modes.cli import main as linear_modes_main

    assert linear_modes_main(FORMER_LIBRARY_BUGS[name].split()) == 1
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and "numerical failure" in err
    assert "internal error" not in err and "(options: --" in err
