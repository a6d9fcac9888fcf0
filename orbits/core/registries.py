"""Numba's one-time registry load, with the stopping signals held.

Numba fills its typing and target registries on the first call of any kernel in a process
(importing its implementation modules, about 0.6 s).  A ``KeyboardInterrupt`` that stops one of
those imports half-way is not undone: the next call imports the module again, its
registrations collide, and every later kernel call in the process fails ("duplicate
registration").  :func:`load_registries` runs the load before the first numba kernel is
called (:func:`orbits.integrate.arguments.numba_kernels`, the torus builder) with the Python
handlers of SIGINT, SIGTERM and SIGHUP held, and runs them when it is done.
"""

import signal
import threading

from numba.core.registry import cpu_target


#: The signals whose Python handler waits while the registries load.
_HELD = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP")
              if hasattr(signal, name))

_loaded = False


def load_registries():
    """Fill numba's typing and target registries once per process, the stopping signals'
    Python handlers held meanwhile (main thread only: elsewhere no handler runs) and run
    afterwards for each signal that came: Ctrl-C then raises ``KeyboardInterrupt`` here, with
    numba whole."""
    global _loaded
    if _loaded:
        return
    came = []
    held = {}
    if threading.current_thread() is threading.main_thread():
        for signum in _HELD:
            handler = signal.getsignal(signum)
            if callable(handler):  # SIG_DFL and SIG_IGN stay: neither runs Python code
                held[signum] = handler
                signal.signal(signum, lambda signum, frame: came.append(signum))
    try:
        cpu_target.target_context.refresh()  # the typing context's too
        _loaded = True
    finally:
        for signum, handler in held.items():
            signal.signal(signum, handler)
    for signum in dict.fromkeys(came):
        held[signum](signum, None)
