"""Prompt Ctrl-C (and SIGTERM, SIGHUP) during a compiled propagation.

Python runs a signal handler in the main thread between two bytecodes, so a signal that
arrives while a numba kernel runs would wait for the kernel to return (seconds to minutes
on a long run).  Instead every kernel reads a one-element flag before each step and returns
status INTERRUPTED when it is set, and this module sets the flag when a stopping signal
arrives:

* CPython's C-level handler writes the number of every signal that has a Python handler to
  the wakeup file descriptor (:func:`signal.set_wakeup_fd`) at once, whatever the main thread
  is doing.  The first propagation in the main thread makes that descriptor the write end of
  a pipe whose other end a daemon thread, the watcher, reads; on SIGINT, SIGTERM or SIGHUP
  the watcher sets :data:`FLAG` and the flags of the batches running (the kernels release the
  GIL, so the watcher can run).
* Once the kernel has returned, the caller (:mod:`.api`) runs the pending Python handlers
  (:func:`handle_pending`): ``KeyboardInterrupt``, or the command line's ``Terminated``, ends
  the propagation.  One that a finaliser or a callback from C swallowed (Python prints
  "Exception ignored" and goes on) is delivered again a moment later
  (:func:`orbits.plumbing.streams.deliver_swallowed_interrupts`, installed with the
  watcher): the run started again stops within a step.  A handler that returns normally (a caller's own) has asked for nothing:
  the caller clears the flag and runs the kernel again from the start, so the result is the
  uninterrupted one.  A flag left set by a signal that arrived between two propagations costs
  one such restart; clearing it before a run instead could lose a signal that arrives just
  then.
* A batch has a flag of its own (:func:`batch_flag`), which nothing but a deliberate restart
  clears: a slice that starts late, after the batch was interrupted, still stops at once.

A descriptor already installed by someone else (an asyncio loop's signal handlers) is left
in place, and so is any change made to it later: the propagation is then interruptible only
when it returns, as without this module.  Runs outside the main thread get a flag of their
own that no signal sets (Python delivers signals to the main thread).

Why not a thread per run, the main thread waiting on it: starting and joining a thread costs
about 70 us, several times a one-period propagation (about 10 us); here a run pays a thread
check, one more kernel argument and a GIL release (well under 1 us).
"""

import contextlib
import os
import signal
import threading

import numpy as np

from ..plumbing.streams import deliver_swallowed_interrupts

#: The signals that stop a running kernel: those asking the process to stop (others that
#: have a Python handler, e.g. a profiler's timer, would only make it start again).
STOPPING = frozenset({signal.SIGINT, signal.SIGTERM, signal.SIGHUP})

#: The flag of the main thread's single runs: set by the watcher, cleared by the caller of a
#: kernel that returned INTERRUPTED.
FLAG = np.zeros(1, dtype=np.int64)

_ready = False  # the watcher tried (once per process)
_pipe = None  # (read, write) of the watcher's pipe, when installed
_main_ident = threading.main_thread().ident
_batches = {}  # id -> flag of each batch running from the main thread


def _watcher(fd):
    """Read signal numbers from the pipe until it closes; on a stopping one set :data:`FLAG`
    and the flags of the batches running."""
    stopping = {int(s) for s in STOPPING}
    while True:
        try:
            data = os.read(fd, 256)
        except OSError:
            return
        if not data:
            return
        if not stopping.isdisjoint(data):
            FLAG[0] = 1
            for abort in list(_batches.values()):
                abort[0] = 1


def _install():
    """Make the wakeup descriptor a pipe read by the watcher, unless one is installed already
    (tried once per process, from the main thread)."""
    global _ready, _pipe
    _ready = True
    deliver_swallowed_interrupts()
    try:
        read, write = os.pipe()
    except OSError:
        return
    try:
        os.set_blocking(write, False)  # set_wakeup_fd requires it: a full pipe never blocks
        previous = signal.set_wakeup_fd(write)
    except (OSError, ValueError):  # no signal support here (an embedded interpreter)
        previous = None
    if previous != -1:  # none installed, or someone else's, which stays
        if previous is not None:
            signal.set_wakeup_fd(previous)
        os.close(read)
        os.close(write)
        return
    _pipe = (read, write)
    threading.Thread(target=_watcher, args=(read,), name="orbits-interrupt",
                     daemon=True).start()


def _after_fork():
    """In a forked child: no watcher runs there, and the pipe is the parent's.  Put the
    descriptor back and let the child's first propagation install its own."""
    global _ready, _pipe, _main_ident
    _main_ident = threading.main_thread().ident
    FLAG[0] = 0
    _batches.clear()
    pipe, _pipe, _ready = _pipe, None, False
    if pipe is None:
        return
    try:
        current = signal.set_wakeup_fd(-1)
        if current != pipe[1]:  # replaced meanwhile: not ours to remove
            signal.set_wakeup_fd(current)
    except (OSError, ValueError):
        pass
    for fd in pipe:
        try:
            os.close(fd)
        except OSError:
            pass


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork)


_others = threading.local()  # .flag: the flag of a thread other than the main one


def flag():
    """The abort flag for a single run started in this thread: :data:`FLAG` in the main
    thread (installing the watcher on first use), else the thread's own flag, which nothing
    sets (kept, so that the stepper's frame finds it again)."""
    if threading.get_ident() != _main_ident:
        own = getattr(_others, "flag", None)
        if own is None:
            own = _others.flag = np.zeros(1, dtype=np.int64)
        return own
    if not _ready:
        _install()
    return FLAG


@contextlib.contextmanager
def batch_flag():
    """A new abort flag for the slices of one batch, set by the watcher while the block runs
    (when it runs in the main thread)."""
    abort = np.zeros(1, dtype=np.int64)
    if threading.get_ident() != _main_ident:
        yield abort
        return
    if not _ready:
        _install()
    _batches[id(abort)] = abort
    try:
        yield abort
    finally:
        del _batches[id(abort)]


def handle_pending():
    """Run now the Python handlers of the signals received (main thread only; elsewhere
    nothing): a handler that raises raises here.

    The interpreter would run them at its next check in the main thread, but a signal that
    the C-level handler took in another thread (a batch's slice, the watcher) does not
    schedule that check, so a restart could begin before the handler runs.
    ``signal.pthread_sigmask`` runs the pending handlers as it returns; an empty block
    changes no mask.
    """
    if threading.get_ident() == _main_ident and hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_BLOCK, ())
