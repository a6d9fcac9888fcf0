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
"""

import argparse
import contextlib
from dataclasses import dataclass, field
import errno
import importlib
import json
import math
import os
import signal
import sys
import threading
import warnings

from .checks import check_number
from .errors import InputError, NumericalFailure, OrbitsWarning
from .results import jsonable


#: Environment variable that lets an internal error (a bug) end in its traceback.
INTERNAL_TRACEBACK = "L4ORBITS_TRACEBACK"


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit status 2."""

    def error(self, message):
        # "argument --x: --x must be ..." says the flag twice: keep the message's own
        flag, sep, rest = message.partition(": ")
        if sep and flag.startswith("argument ") and rest.startswith(flag[len("argument "):]):
            message = rest
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(2)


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


def gather_numbers(argv, option, count):
    """Rewrite ``option a b c ...`` as ``option=a,b,c`` so that argparse accepts numbers such as
    ``-5.4e-18`` (which it would otherwise take for an option).  At most ``count`` numbers are
    taken, up to the next ``--option``."""
    out, i = [], 0
    while i < len(argv):
        tok = argv[i]
        if tok == option:
            vals = []
            for val in argv[i + 1:i + 1 + count]:
                if val.startswith("--"):  # the next option: too few numbers, said below
                    break
                vals.append(val)
            out.append(f"{option}={','.join(vals)}")
            i += 1 + len(vals)
        else:
            out.append(tok)
            i += 1
    return out


def number_list(name, count=None, kind=float, max_count=1000):
    """argparse type for comma-separated numbers: ``count`` of them (an int or a tuple of the
    allowed counts) when given, else 1 to ``max_count``."""
    counts = (count,) if isinstance(count, int) else count

    def parse(text):
        parts = [p for p in text.replace(",", " ").split() if p]
        try:
            vals = [kind(p) for p in parts]
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{name} must be {'numbers' if kind is float else 'integers'}, got {text!r}") from None
        if counts is not None and len(vals) not in counts:
            need = " or ".join(map(str, counts))
            raise argparse.ArgumentTypeError(f"{name} needs {need} numbers, got {len(vals)}")
        if not vals:
            raise argparse.ArgumentTypeError(f"{name} needs at least one value")
        if len(vals) > max_count:
            raise argparse.ArgumentTypeError(f"{name} takes at most {max_count} values, "
                                             f"got {len(vals)}")
        if kind is float and not all(math.isfinite(v) for v in vals):
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {text!r}")
        return vals

    return parse


def finite_float(name, low=None, high=None, low_open=False, high_open=False):
    """argparse type for one finite float with optional bounds (the rules of
    :func:`orbits.plumbing.checks.check_number`, the message naming the option)."""

    def parse(text):
        try:
            val = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        try:
            return check_number(name, val, low, high, low_open, high_open)
        except InputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    return parse


def int_option(name, low=1, high=None, why=None):
    """argparse type for an integer in ``[low, high]``; ``why`` says what the upper bound
    protects (memory, time, accuracy) and is part of the message."""

    def parse(text):
        rule = f"an integer >= {low}" + ("" if high is None else f" and <= {high}")
        try:
            val = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be {rule}, got {text!r}") from None
        if val < low or (high is not None and val > high):
            reason = f" ({why})" if why and high is not None and val > high else ""
            raise argparse.ArgumentTypeError(f"{name} must be {rule}{reason}, got {text!r}")
        return val

    return parse


def add_json(parser):
    parser.add_argument("--json", action="store_true", help="print the result as JSON on stdout")


def check_outputs(**paths):
    """Refuse, before any computation, output paths that could not be written afterwards or
    that would lose data.

    All the outputs of a command are checked together: each path is resolved (symlinks
    followed) and identified by its file (device and inode, so that ``a.png``, ``./a.png``,
    a symlink to it and a hard link of it are one file), and two options naming one file
    are refused.  The write itself follows :mod:`orbits.plumbing.files` (regular files
    atomically with their mode kept, special files and hard-linked files in place).

    Parameters
    ----------
    **paths : str or None
        ``option=path`` pairs, e.g. ``csv=args.csv, plot=args.plot``; the option ``plot`` (or
        any ending in ``plot``) must also have a figure suffix matplotlib writes.

    Returns
    -------
    dict
        ``{option: Output}`` of the paths given (see :func:`orbits.plumbing.files.inspect_output`).

    Raises
    ------
    InputError
        Naming the flag: an empty path, a directory, a directory that does not exist or cannot
        be written, a write-protected file, a block device or socket, two options naming one
        file, a figure format that cannot be drawn.
    """
    from .figures import check_figure_path

    found, seen = {}, {}
    for key, path in paths.items():
        if path is None:
            continue
        option = "--" + key.replace("_", "-")
        output = _check_output(path, option)
        if output.identity in seen:
            other, other_path = seen[output.identity]
            same = (f"{other_path!r}" if other_path == output.path
                    else f"{other_path!r} and {output.path!r} are one file")
            raise InputError(f"{other} and {option} name the same file ({same}): each output "
                             "needs its own path")
        seen[output.identity] = (option, output.path)
        if key.endswith("plot"):
            check_figure_path(output.path, option)
        found[option] = output
    return found


def _check_output(path, option, name=None):
    """One output path examined (:func:`orbits.plumbing.files.inspect_output`) and refused,
    naming ``option`` (and ``name``, a file of an ``--out`` directory), when it cannot or
    must not be written.  Returns the :class:`~orbits.plumbing.files.Output`."""
    from . import files

    path = _path_text(path, option, "a file path")
    where = option if name is None else f"{option} {os.path.dirname(path)!r}"
    shown = repr(path if name is None else name)
    if os.path.isdir(path):
        if name is not None:
            raise InputError(f"{where}: there is a directory where the file {shown} is to be "
                             "written")
        raise InputError(f"{option} must be a file path, not the directory {path!r}")
    if path.endswith(tuple(sep for sep in (os.sep, os.altsep) if sep)):
        raise InputError(f"{option} must be a file path, not a directory name ending in "
                         f"{path[-1]!r}, got {path!r}")
    try:
        output = files.inspect_output(path)
    except OSError as exc:
        raise InputError(f"{where}: cannot write {shown}: {exc.strerror}") from None
    why = files.refusal(output)
    if why:
        raise InputError(f"{where}: cannot write {shown}: {why}")
    if output.how == "atomic":  # a new file appears in the target's directory
        folder = os.path.dirname(output.target)
        if os.path.islink(path):
            shown += f" (a link to {output.target!r})"
        if not os.path.isdir(folder):
            raise InputError(f"{where}: the directory of {shown} does not exist")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise InputError(f"{where}: the directory of {shown} is not writable")
    return output


def _path_text(path, option, what):
    """``path`` as a str, refused (naming ``option``) when empty or holding a NUL byte (which
    no file system takes; os functions would raise a bare ValueError)."""
    path = os.fspath(path)
    if not path.strip() or "\0" in path:
        raise InputError(f"{option} must be {what}, got {path!r}")
    return path


def check_out_dir(path, option="--out", create=True):
    """An output directory: created when missing (``create``), else refused; refused when it
    is a file or not writable.  Returns the path."""
    path = _path_text(path, option, "a directory")
    if os.path.exists(path) and not os.path.isdir(path):
        raise InputError(f"{option} must be a directory, got the file {path!r}")
    if not os.path.isdir(path):
        if not create:
            raise InputError(f"{option} must be an existing directory, got {path!r}")
        try:
            os.makedirs(path, exist_ok=True)
        except OSError as exc:
            raise InputError(f"{option}: cannot create {path!r}: {exc.strerror or exc}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise InputError(f"{option}: the directory {path!r} is not writable")
    return path


def check_out_files(folder, names, option="--out"):
    """The paths of the files ``names`` in the output directory ``folder`` (checked with
    :func:`check_out_dir`), each checked as :func:`check_outputs` checks one (a directory in
    the way, a write-protected file, two names that are one file refused), before the work."""
    paths = [os.path.join(folder, name) for name in names]
    seen = {}
    for name, path in zip(names, paths):
        output = _check_output(path, option, name)
        if output.identity in seen:
            raise InputError(f"{option} {folder!r}: {seen[output.identity]!r} and {name!r} are "
                             "one file (hard links): each product needs its own")
        seen[output.identity] = name
    return paths


class StdoutError(OSError):
    """The report could not be written to stdout (closed, a broken pipe, a full disk)."""


def _say(text):
    """Write ``text`` on stderr; nothing when stderr itself is closed or broken (there is
    nowhere left to say it)."""
    try:
        sys.stderr.write(text)
        sys.stderr.flush()
    except (AttributeError, OSError, ValueError):
        pass


def emit(report, as_json):
    """Print the report: its warnings on stderr, then JSON (strict) or the readable lines,
    flushed.

    Raises
    ------
    StdoutError
        stdout is closed (``sys.stdout`` None, a bad descriptor) or the write failed (a
        broken pipe: ``errno.EPIPE``; a full disk), where ``print`` would have dropped the
        report or left the failure to the interpreter's exit.
    """
    for warning in report.warnings:
        _say(f"warning: {warning}\n")
    if as_json:
        payload = dict(report.payload)
        payload.setdefault("warnings", list(report.warnings))
        text = json.dumps(jsonable(payload), allow_nan=False)
    else:
        text = "\n".join(report.lines)
    out = sys.stdout
    if out is None:  # fd 1 was closed when the interpreter started
        raise StdoutError(errno.EBADF, "stdout is closed")
    try:
        out.write(text + "\n")
        out.flush()
    except (OSError, ValueError) as exc:  # ValueError: a closed file object
        code = getattr(exc, "errno", None) or errno.EBADF
        raise StdoutError(code, getattr(exc, "strerror", None) or "stdout is closed") \
            from None


def _silence_stdout():
    """Point the descriptor of a failed stdout at /dev/null, so that the interpreter's own
    flush at exit does not fail again with a traceback-like 'Exception ignored' message."""
    try:
        fd = sys.stdout.fileno()
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, fd)
        os.close(null)
    except (AttributeError, OSError, ValueError):
        pass


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP received under :func:`main`: raised like Ctrl-C's KeyboardInterrupt
    (a subclass of it), so that every clean-up of an interruption runs for it too (the
    temporary files of a group write, a worker pool)."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


#: Signals :func:`main` turns into :class:`Terminated`, and what its one line says.
TERMINATING = {signal.SIGTERM: "terminated", signal.SIGHUP: "hung up"}


@contextlib.contextmanager
def _terminating_signals_raise():
    """Within the block, SIGTERM and SIGHUP raise :class:`Terminated` in this process.

    Only a signal at its default action is taken over (one ignored by ``nohup`` or a caller's
    own handler is left alone), only in the main thread (where Python runs handlers), and
    the previous handlers are restored after the block.  A child forked meanwhile gets the
    default action back if signalled (it has no clean-up of its own to run).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    owner = os.getpid()

    def handler(signum, frame):
        if os.getpid() != owner:
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)
            return
        raise Terminated(signum)

    previous = {}
    for sig in TERMINATING:
        if signal.getsignal(sig) == signal.SIG_DFL:
            previous[sig] = signal.signal(sig, handler)
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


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
    with _terminating_signals_raise():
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
        _say(f"{prog}: {TERMINATING[exc.signum]}\n")
        return 128 + exc.signum
    except KeyboardInterrupt:
        _say(f"{prog}: interrupted\n")
        return 130
    except InputError as exc:
        _say(f"{prog}: error: {exc}\n")
        return 2
    except StdoutError as exc:
        _silence_stdout()
        if exc.errno == errno.EPIPE:  # the reader has gone (| head): nothing to say
            return 128 + signal.SIGPIPE
        _say(f"{prog}: error: cannot write the report to stdout: {exc.strerror}\n")
        return 1
    except OSError as exc:
        where = f"cannot write {exc.filename!r}: " if exc.filename else ""
        _say(f"{prog}: error: {where}{exc.strerror or exc}\n")
        return 1
    except MemoryError:
        _say(f"{prog}: numerical failure: out of memory (ask for fewer samples, "
             "a lower order or fewer cases)\n")
        return 1
    except (ArithmeticError, RuntimeWarning) as exc:
        # numpy's floating-point warning made an error, or Python's OverflowError: the numbers
        # left double precision
        _say(f"{prog}: numerical failure: {exc} (the input is too extreme for "
             "double precision)\n")
        return 1
    except (NumericalFailure, ValueError) as exc:
        # a ValueError that is not an InputError comes from numpy or scipy on numbers the
        # input checks let through (a singular matrix, say): a numerical failure
        _say(f"{prog}: numerical failure: {exc}\n")
        return 1
    except Exception as exc:  # a bug: one line, not a traceback (INTERNAL_TRACEBACK shows it)
        if os.environ.get(INTERNAL_TRACEBACK):
            raise
        _say(f"{prog}: internal error (a bug, please report it with the command "
             f"line; set {INTERNAL_TRACEBACK}=1 for the traceback): "
             f"{type(exc).__name__}: {exc}\n")
        return 1
