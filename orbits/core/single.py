"""The single-state Taylor run: the generated stepper (:mod:`orbits.core.generated.stepper`)
called through ctypes, with one frame of arguments per thread.

Why ctypes and not a numba wrapper: the run then needs no numba (its import and registry load
take about half a second of a new process), and the call costs less than numba's dispatch of
some twenty arguments.  Each thread keeps a frame: the stepper's 20 slots (the scalars packed
by one :class:`struct.Struct`, the results unpacked by another), the table of array addresses,
and buffers for the state in and out and the scratch, whose addresses are computed once.  The
addresses of the model's arrays (kernels, parameters, origin) and of the abort flag are
computed when they change; those of the sample times and crossings only for the runs that
have them.  ctypes releases the GIL during the call, so the thread that sets ``abort`` runs
(:mod:`orbits.integrate.interrupt`).
"""

import ctypes
import struct
import threading

import numpy as np

from .generated import stepper
from .generated.llvm import build_stepper

_ARGS = struct.Struct(f"<{len(stepper.FLOATS)}d{len(stepper.INTS)}q")
_RESULTS = struct.Struct("<2d4q")
_RESULTS_AT = 8 * stepper.RESULTS
_SLOTS = stepper.RESULTS + 6
_P = {name: j for j, name in enumerate(stepper.POINTERS)}
_MAX_N = 42  # the largest vector: the spatial state with its 6x6 STM
_CALL = ctypes.CFUNCTYPE(ctypes.c_int64, ctypes.c_void_p, ctypes.c_void_p)


class _Frame:
    """One thread's arguments, buffers and their addresses (see the module notes)."""

    def __init__(self):
        self.slots = np.zeros(_SLOTS)
        self.pointers = np.zeros(len(stepper.POINTERS), dtype=np.int64)
        self.y0 = np.zeros(_MAX_N)
        self.y_out = np.zeros(_MAX_N)
        self.y_move = np.zeros(_MAX_N)
        self.work = np.zeros(5 * _MAX_N)
        self.X = np.zeros(0)
        for name in ("y0", "y_out", "y_move", "work"):
            self.pointers[_P[name]] = getattr(self, name).ctypes.data
        self.views = {n: (self.y0[:n], self.y_out[:n], self.y_move[:n]) for n in (4, 6, 20, 42)}
        self.field = self.abort = None
        self.n = self.columns = self.npos = 0
        self.run = _CALL(build_stepper())
        self.addresses = (self.slots.ctypes.data, self.pointers.ctypes.data)

    def bind(self, field, n):
        """Point the frame at a model's ``field = (kernels, params, origin)`` for vectors of
        ``n`` components."""
        kernels, params, origin = field
        self.columns = int(max(kernels[1], kernels[3])) + 1
        if self.X.shape[0] < n * self.columns:
            self.X = np.zeros(n * self.columns)
            self.pointers[_P["X"]] = self.X.ctypes.data
        for name, array in (("kernels", kernels), ("params", params), ("origin", origin)):
            self.pointers[_P[name]] = array.ctypes.data
        self.field, self.n = field, n
        self.npos = 2 if n in (4, 20) else 3


_LOCAL = threading.local()
_NO_EVENT = (0, 0.0, 0, 0, None, None)


def _frame():
    frame = getattr(_LOCAL, "frame", None)
    if frame is None:
        frame = _LOCAL.frame = _Frame()
    return frame


def taylor_run(y0, t_end, mu, rtol, atol, max_steps, min_radius, field, abort, times=None,
               samples=None, event=_NO_EVENT):
    """Integrate ``y0`` (float64 of 4, 6, 20 or 42 components, the caller's coordinates) from
    t = 0 to ``t_end`` by the generated stepper.

    ``field`` is ``(kernels, params, origin)`` of :func:`orbits.integrate.arguments.field_arguments`
    (one tuple per model and tolerances: the frame recognises it by identity), ``abort`` the
    int64 flag read before every step.  ``times`` (sorted in the direction of integration) and
    ``samples`` ``(len(times), n)`` are C-contiguous float64 arrays, ``samples`` written in
    place; ``event = (component, value, direction, count, ev_t, ev_y)`` asks for the first
    ``count`` kept crossings of ``y[component] = value`` (direction +1, -1 or 0 for both),
    written into ``ev_t`` ``(count,)`` and ``ev_y`` ``(count, n)``.  Returns ``(status, t,
    steps, error_estimate, n_sampled, n_events, max_order, y_out, y_move)``, the last two new
    arrays: the state reached and its move from ``y0`` formed in the centred coordinates.
    """
    frame = _frame()
    n = y0.shape[0]
    if field is not frame.field or n != frame.n:
        frame.bind(field, n)
    pointers = frame.pointers
    if abort is not frame.abort:
        frame.abort = abort
        pointers[_P["abort"]] = abort.ctypes.data
    n_times = 0
    if times is not None:
        n_times = times.shape[0]
        pointers[_P["times"]] = times.ctypes.data
        pointers[_P["samples"]] = samples.ctypes.data
    ev_comp, ev_value, ev_dir, ev_max, ev_t, ev_y = event
    if ev_max:
        pointers[_P["ev_t"]] = ev_t.ctypes.data
        pointers[_P["ev_y"]] = ev_y.ctypes.data
    state, y_out, y_move = frame.views[n]
    state[:] = y0
    _ARGS.pack_into(frame.slots, 0, t_end, mu, rtol, atol, min_radius, ev_value, n, n_times,
                    max_steps, ev_comp, ev_dir, ev_max, frame.columns, frame.npos)
    status = frame.run(*frame.addresses)
    t, err, steps, sampled, events, order = _RESULTS.unpack_from(frame.slots, _RESULTS_AT)
    return status, t, steps, err, sampled, events, order, y_out.copy(), y_move.copy()
