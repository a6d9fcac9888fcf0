"""The command-line toolkit of both programs (``orbits`` and ``linear-modes``).

A program is a table of commands, each a module with ``add_arguments(parser)`` and
``run(args) -> Report``.  :func:`main` imports only the module of the command asked for (as pip
does), so ``--help`` and a cheap command never load numba or the science modules of another.

Contract of every command: JSON on stdout only with ``--json`` (strict: non-finite numbers
become ``null``); warnings and progress on stderr; one line on stderr and exit status 2 for bad
input (:class:`InputError`, the message naming the flag), 1 for a numerical failure
(:class:`NumericalFailure`, or an overflow numpy would only have warned about) or an output
that cannot be written, 130 for Ctrl-C and 143 for SIGTERM (both leave no partial file);
never a traceback.  Every output path of a command is checked before the work, together
(:func:`check_outputs`); the writes follow :mod:`orbits.plumbing.files`.

This module is the program's loop and the toolkit's one face: the commands import everything
from here.  The parts live in :mod:`.options` (the parser and the argparse types),
:mod:`.outputs` (the output paths checked before the work) and :mod:`.streams` (the report on
stdout, the lines on stderr, SIGTERM and SIGHUP raised like Ctrl-C).
"""

from dataclasses import dataclass, field
import errno
import importlib
import os
import signal
import sys
import warnings

from .errors import InputError, NumericalFailure, OrbitsWarning
from .options import (OneLineParser, add_json, finite_float, gather_numbers, int_option,
                      number_list)
from .outputs import check_out_dir, check_out_files, check_outputs
from .streams import (TERMINATING, StdoutError, Terminated, emit, say, silence_stdout,
                      terminating_signals_raise)

__all__ = ["INTERNAL_TRACEBACK", "TERMINATING", "Command", "OneLineParser", "Report",
           "StdoutError", "Terminated", "add_json", "build_parser", "check_out_dir",
           "check_out_files", "check_outputs", "emit", "finite_float", "gather_numbers",
           "int_option", "main", "number_list"]

#: Environment variable that lets an internal error (a bug) end in its traceback.
INTERNAL_TRACEBACK = "L4ORBITS_TRACEBACK"


@dataclass(frozen=True)
class Report:
    """What a command returns: the JSON ``payload``, the readable ``lines`` and the warnings.

    ``payload`` gets a ``warnings`` list when there are warnings; the status is the exit code
    (0 unless the command says otherwise).
    """

    payload: dict
    lines: list
    warnings: tuple = ()
    status: int = 0


@dataclass(frozen=True)
class Command:
    """One entry of a program's command table: the module that implements it and the one-line
    summary shown by ``--help`` without importing the module."""

    module: str
    summary: str
    number_options: tuple = field(default=())  # (option, count) pairs, see gather_numbers


def _check_environment():
    """Refuse settings of the environment that numba would turn into a failure deep inside
    the first compiled call."""
    threads = os.environ.get("NUMBA_NUM_THREADS")
    if threads is not None and not (threads.strip().isdigit() and int(threads) > 0):
        raise InputError(f"the environment variable NUMBA_NUM_THREADS must be a positive "
                         f"integer, got {threads!r}")


def build_parser(prog, description, commands, selected=None):
    """The program's parser; only the ``selected`` command's module is imported and gets its
    options (the others are listed by their summaries)."""
    # no abbreviations: a mistyped "--sta" is refused by name, not read as "--state"
    parser = OneLineParser(prog=prog, description=description, allow_abbrev=False)
    sub = parser.add_subparsers(metavar="COMMAND", parser_class=OneLineParser, dest="command")
    for name, command in commands.items():
        p = sub.add_parser(name, help=command.summary, description=command.summary,
                           allow_abbrev=False)
        if name == selected:
            module = importlib.import_module(command.module)
            if module.__doc__:
                p.description = module.__doc__.strip().split("\n\n")[0].replace("\n", " ")
            module.add_arguments(p)
            p.set_defaults(run=module.run)
    return parser


def _selected(argv, commands):
    for tok in argv:
        if not tok.startswith("-"):
            return tok if tok in commands else None
    return None


def main(prog, description, commands, argv=None):
    """Parse ``argv``, run the chosen command and turn every failure into one line on stderr.

    Exit status: 0 success (or the report's status), 2 bad input, 1 numerical failure, an
    output that could not be written (a file, or stdout: closed, full) or an internal error
    (a bug: one line naming the exception; the traceback with ``L4ORBITS_TRACEBACK=1``), 130
    Ctrl-C, 143 SIGTERM and 129 SIGHUP (handled like Ctrl-C: whatever was being written is
    left as it was, no temporary file), 141 quietly for a broken pipe (``| head``: the
    status a shell shows for a tool killed by SIGPIPE).  The package's warnings are printed
    as ``warning:`` lines; a numpy floating-point warning (overflow, invalid value) is a
    numerical failure, never a warning with a file path.
    """
    with terminating_signals_raise():
        return _main(prog, description, commands, argv)


def _main(prog, description, commands, argv):
    argv = list(sys.argv[1:] if argv is None else argv)
    for stream in (sys.stdout, sys.stderr):  # a non-UTF-8 file name is echoed, escaped
        try:
            stream.reconfigure(errors="backslashreplace")
        except (AttributeError, ValueError, OSError):
            pass
    selected = _selected(argv, commands)
    if selected is not None:
        for option, count in commands[selected].number_options:
            argv = gather_numbers(argv, option, count)
    try:
        _check_environment()
        args = build_parser(prog, description, commands, selected).parse_args(argv)
        if not hasattr(args, "run"):
            build_parser(prog, description, commands).print_help(sys.stderr)
            return 2
        if sys.stdout is None:  # the report would be lost: refused before the work
            raise StdoutError(errno.EBADF, "stdout is closed")
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            warnings.simplefilter("error", RuntimeWarning)
            report = args.run(args)
        seen = set(report.warnings)
        extra = tuple(str(w.message) for w in caught
                      if issubclass(w.category, OrbitsWarning) and str(w.message) not in seen)
        if extra:
            report = Report(report.payload, report.lines, report.warnings + extra, report.status)
        emit(report, getattr(args, "json", False))
        return report.status
    except Terminated as exc:
        say(f"{prog}: {TERMINATING[exc.signum]}\n")
        return 128 + exc.signum
    except KeyboardInterrupt:
        say(f"{prog}: interrupted\n")
        return 130
    except InputError as exc:
        say(f"{prog}: error: {exc}\n")
        return 2
    except StdoutError as exc:
        silence_stdout()
        if exc.errno == errno.EPIPE:  # the reader has gone (| head): nothing to say
            return 128 + signal.SIGPIPE
        say(f"{prog}: error: cannot write the report to stdout: {exc.strerror}\n")
        return 1
    except OSError as exc:
        where = f"cannot write {exc.filename!r}: " if exc.filename else ""
        say(f"{prog}: error: {where}{exc.strerror or exc}\n")
        return 1
    except MemoryError:
        say(f"{prog}: numerical failure: out of memory (ask for fewer samples, "
             "a lower order or fewer cases)\n")
        return 1
    except (ArithmeticError, RuntimeWarning) as exc:
        # numpy's floating-point warning made an error, or Python's OverflowError: the numbers
        # left double precision
        say(f"{prog}: numerical failure: {exc} (the input is too extreme for "
             "double precision)\n")
        return 1
    except (NumericalFailure, ValueError) as exc:
        # a ValueError that is not an InputError comes from numpy or scipy on numbers the
        # input checks let through (a singular matrix, say): a numerical failure
        say(f"{prog}: numerical failure: {exc}\n")
        return 1
    except Exception as exc:  # a bug: one line, not a traceback (INTERNAL_TRACEBACK shows it)
        if os.environ.get(INTERNAL_TRACEBACK):
            raise
        say(f"{prog}: internal error (a bug, please report it with the command "
             f"line; set {INTERNAL_TRACEBACK}=1 for the traceback): "
             f"{type(exc).__name__}: {exc}\n")
        return 1
