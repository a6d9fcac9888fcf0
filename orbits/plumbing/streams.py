"""Where a command's report goes and what stops it: the report written to stdout (a failure
to write it is an error, never lost output), one-line messages on stderr, and SIGTERM and
SIGHUP raised like Ctrl-C under :func:`orbits.plumbing.cli.main`."""

import contextlib
import errno
import json
import os
import _thread
import signal
import sys
import threading
import time

from .results import jsonable


class StdoutError(OSError):
    """The report could not be written to stdout (closed, a broken pipe, a full disk)."""


def say(text):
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
        say(f"warning: {warning}\n")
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


def silence_stdout():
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
    """SIGTERM or SIGHUP received under :func:`.cli.main`: raised like Ctrl-C's KeyboardInterrupt
    (a subclass of it), so that every clean-up of an interruption runs for it too (the
    temporary files of a group write, a worker pool)."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


#: Signals :func:`.cli.main` turns into :class:`Terminated`, and what its one line says.
TERMINATING = {signal.SIGTERM: "terminated", signal.SIGHUP: "hung up"}


def _interrupt_later(signum):
    """Simulate ``signum`` in the main thread in a moment (a finaliser that swallowed it has
    returned by then; one that swallows it again gets it once more)."""
    time.sleep(0.01)
    _thread.interrupt_main(signum)


def deliver_swallowed_interrupts():
    """Make an interruption that a finaliser or a callback from C swallowed arrive again.

    Python cannot raise out of a weakref callback, a ``__del__`` or a ctypes callback: a
    KeyboardInterrupt (or :class:`Terminated`) raised there is printed as "Exception ignored"
    and lost, and the program goes on.  Installed once per process (chained before the
    previous :data:`sys.unraisablehook`, which gets every other exception), the hook delivers
    its signal again from another thread a moment later, to be raised where the program is;
    a compiled propagation running then stops within a step, as for any signal
    (:mod:`orbits.integrate.interrupt`)."""
    if getattr(sys.unraisablehook, "delivers_interrupts", False):
        return
    owner, previous = os.getpid(), sys.unraisablehook

    def hook(info):
        if isinstance(info.exc_value, KeyboardInterrupt) and os.getpid() == owner:
            signum = getattr(info.exc_value, "signum", signal.SIGINT)
            threading.Thread(target=_interrupt_later, args=(signum,), daemon=True).start()
            return
        previous(info)

    hook.delivers_interrupts = True
    sys.unraisablehook = hook


@contextlib.contextmanager
def terminating_signals_raise():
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
    deliver_swallowed_interrupts()
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
