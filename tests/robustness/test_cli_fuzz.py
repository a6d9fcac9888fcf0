"""Fuzzing of both programs' command lines (hypothesis).

Random and hostile argument lists go to every ``orbits`` and ``linear-modes`` subcommand, in
this process through ``orbits.cli.main(argv)`` / ``linear_modes.cli.main(argv)``.  Every
example must end with exit status 0, 1 or 2 (130 only for Ctrl-C, which no example sends),
never a traceback or a Python file path on stderr (at most a few lines there), strict JSON on
stdout when ``--json`` was given and the status is 0 (``NaN``/``Infinity`` refused by the
parser), nothing on stdout after a failure, and within :data:`BOUND` seconds.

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
"""

import math
import os
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import linear_modes.cli
import orbits.cli
from robustness_helpers import (BOUND, FAST, MAX_STDERR_LINES, PYTHON_NAME_RE, PYTHON_PATH_RE,
                                SLOW, mostly, run_in_process, strict_json)
from robustness_helpers import warm  # noqa: F401  (autouse: the kernels loaded once)

#: A directory that does not exist, so every output under it is refused before the work.
MISSING = "/nonexistent-l4orbits-robustness"
#: A regular file: nothing can be created under it.
A_FILE = os.path.abspath(__file__)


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
    "torus": ({**COMMON, "--units": choice(UNITS, BAD_UNITS), **TOLERANCES,
               "--modes": choice(("long,short", "long", "long,short,vertical"), ("long,long", "")),
               "--amplitudes": one(st.lists(floats_text(0.0, 0.3), min_size=1,
                                            max_size=3).map(",".join)),
               "--state": STATE, "--order": one(ints_text(1, 9)), "--grid": one(ints_text(1, 6)),
               "--periods": one(floats_text(0.0, 40.0))},
              {"--plot": BAD_FIGURES, "--csv": BAD_FILES}),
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
                     # a torus study instead of --family (both: refused by argparse)
                     "--modes": choice(("long,short", "long,vertical", "long,short,vertical"),
                                       ("long,long", "", "radial")),
                     "--orders": one(mostly(
                         st.lists(st.integers(1, 8).map(str), min_size=1, max_size=4),
                         st.lists(ints_text(-5, 70), min_size=0, max_size=4)).map(",".join)),
                     # cases: numbers, or A1:A2[:A3] vectors (valid with --modes)
                     "--amplitudes": one(mostly(
                         st.lists(st.one_of(
                             st.floats(1e-9, 0.6).map(repr),
                             st.lists(st.floats(0.0, 0.3).map(repr), min_size=2,
                                      max_size=3).map(":".join)), min_size=1, max_size=4),
                         st.lists(st.one_of(floats_text(-1, 2), st.lists(
                             floats_text(-1, 2), min_size=1, max_size=4).map(":".join)),
                             min_size=0, max_size=4)).map(",".join)),
                     "--periods": one(floats_text(0.0, 50.0)),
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
#: extreme ones reach the internal failures of FORMER_LIBRARY_BUGS).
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
#: Command lines whose extreme valid values drive linear_modes into an internal exception
#: (regression cases): each must be a one-line numerical failure.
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
REQUIRED = {"propagate": ("--state", "--time"), "torus": ("--amplitudes", "--periods", "--grid"),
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
        strict_json(out)
    if status == 2:  # the message names the flag, not the Python parameter
        unquoted = re.sub(r"'[^']*'|\"[^\"]*\"", "''", err)
        assert not PYTHON_NAME_RE.search(unquoted), said
    assert seconds < BOUND, said
    return status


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


def test_propagate_huge_time_stops_at_the_step_budget():
    """The one hostile duration the strategies leave out (see HOSTILE_TIMES): 1e300 time units
    with a budget of 1000 steps is a step-limit failure, quickly."""
    status, out, err, seconds = run_in_process(orbits.cli.main, [
        "propagate", "--state", "0.5", "0.8", "0", "0", "--time", "1e300", "--max-steps",
        "1000"])
    assert status == 1 and out == "" and len(err.splitlines()) == 1 and seconds < BOUND


@pytest.mark.parametrize("name", sorted(FORMER_LIBRARY_BUGS))
def test_former_library_bugs_are_numerical_failures(name, capsys):
    """Regression cases: each command line drives the library into a TypeError, IndexError or
    brentq's RuntimeError internally; the program reports a one-line numerical failure naming
    the options."""
    from linear_modes.cli import main as linear_modes_main

    assert linear_modes_main(FORMER_LIBRARY_BUGS[name].split()) == 1
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and "numerical failure" in err
    assert "internal error" not in err and "(options: --" in err
