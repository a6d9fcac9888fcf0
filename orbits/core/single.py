"""The single-state Taylor run: the generated stepper (:mod:`orbits.core.generated.stepper`)
called with one frame of arguments per thread, through the generated CPython entry
(:mod:`orbits.core.generated.entry`) for a state array, else through ctypes.

Why not a numba wrapper: the run then needs no numba (its import and registry load take about
half a second of a new process), and the call costs less than numba's dispatch of some twenty
arguments.  Each thread keeps a frame: one float64 buffer holding the entry's header, the
initial vector right before the stepper's slots (so that one :class:`struct.Struct` packs the
vector with the arguments of the run; another packs the settings, only when they change, and
a third unpacks the results), the table of array addresses, and buffers for the vector out
and the scratch, whose addresses are computed once.  The addresses of the model's arrays
(kernels, parameters, origin) and of the abort flag are computed when they change; those of
the sample times and crossings only for the runs that have them.  Both calls release the GIL
while the stepper runs, so the thread that sets ``abort`` runs
(:mod:`orbits.integrate.interrupt`).
"""

import ctypes
import struct
import threading

import numpy as np

from .generated import entry, stepper
from .generated.llvm import build_code, build_stepper

_SLOTS = stepper.RESULTS + 6
_P = {name: j for j, name in enumerate(stepper.POINTERS)}
_MAX_N = 42  # the largest vector: the spatial state with its 6x6 STM
_SIZES = (4, 6, 20, 42)
_STATE = {4: 4, 20: 4, 6: 6, 42: 6}  # vector size -> state size
_Y0_END = entry.HEADER + _MAX_N  # the slot where y0 ends and the stepper's slots begin
_CALL_CODES = "".join(code for _, code in stepper.CALL)
#: Per vector size n: the packing of y0 and the run's arguments, at byte offset
#: 8 (_Y0_END - n) of the frame's buffer.
_ARGS = {n: struct.Struct(f"<{n}d{_CALL_CODES}") for n in _SIZES}
_SETTINGS = struct.Struct("<" + "".join(code for _, code in stepper.SETTINGS))
_SETTINGS_AT = 8 * (_Y0_END + len(stepper.CALL))
_RESULTS = struct.Struct("<2d4q")
_RESULTS_AT = 8 * (_Y0_END + stepper.RESULTS)
_CALL = ctypes.CFUNCTYPE(ctypes.c_int64, ctypes.c_void_p, ctypes.c_void_p)


class _MethodDef(ctypes.Structure):
    _fields_ = [("ml_name", ctypes.c_char_p), ("ml_meth", ctypes.c_void_p),
                ("ml_flags", ctypes.c_int), ("ml_doc", ctypes.c_char_p)]


_METH_FASTCALL = 0x80
_ENTRY = []  # [the PyMethodDef of the entry, kept for the process] once built, [None] if not


def _address(function):
    return ctypes.cast(function, ctypes.c_void_p).value


def layout_ok():
    """True when this interpreter's objects have the layout the entry reads (module notes of
    :mod:`orbits.core.generated.entry`), checked on a live float and array."""
    x, a = 2.5, np.arange(4.0)[::-1]
    ptr, pyint = ctypes.c_void_p.from_address, ctypes.c_int.from_address
    dims, strides = ptr(id(a) + 32).value, ptr(id(a) + 40).value
    return (ptr(id(x) + 8).value == id(float) and ctypes.c_double.from_address(id(x) + 16).value
            == x and ptr(id(a) + 8).value == id(np.ndarray)
            and ptr(id(a) + 16).value == a.ctypes.data and pyint(id(a) + 24).value == 1
            and dims is not None and ctypes.c_int64.from_address(dims).value == 4
            and strides is not None and ctypes.c_int64.from_address(strides).value == -8
            and ptr(id(a) + 56).value == id(a.dtype) and a.dtype is np.dtype(np.float64))


def _entry_def():
    """The entry's PyMethodDef (built, or loaded from the cache, once), or None where the
    layout check fails."""
    if not _ENTRY:
        method = None
        if layout_ok():
            name = f"entry-{_Y0_END}-{_CALL_CODES}"  # the layout is part of the cache key
            address = build_code(name, lambda: entry.emit_ir(_Y0_END, _Y0_END, _CALL_CODES),
                                 (entry.NAME,), entry.__file__)[0]
            method = _MethodDef(entry.NAME.encode(), address, _METH_FASTCALL, None)
        _ENTRY.append(method)
    return _ENTRY[0]


def _entry_function(buffer):
    """The entry as a builtin function whose ``self`` is ``buffer`` (the frame's), or None."""
    method = _entry_def()
    if method is None:
        return None
    new = ctypes.PYFUNCTYPE(ctypes.py_object, ctypes.c_void_p, ctypes.py_object,
                            ctypes.py_object)(("PyCFunction_NewEx", ctypes.pythonapi))
    return new(ctypes.addressof(method), buffer, None)


class _Frame:
    """One thread's arguments, buffers and their addresses (see the module notes)."""

    def __init__(self):
        self.buffer = np.zeros(_Y0_END + _SLOTS)  # header, y0 (its last n), the slots
        self.pointers = np.zeros(len(stepper.POINTERS), dtype=np.int64)
        self.y_out = np.zeros(_MAX_N)
        self.y_move = np.zeros(_MAX_N)
        self.work = np.zeros(5 * _MAX_N)
        self.X = np.zeros(0)
        for name in ("y_out", "y_move", "work"):
            self.pointers[_P[name]] = getattr(self, name).ctypes.data
        self.views = {n: (self.y_out[:n], self.y_move[:n]) for n in _SIZES}
        self.field = self.abort = self.settings = self.max_steps = self.min_radius = None
        self.n = self.columns = self.npos = self.at = 0
        self.args = None
        address = build_stepper()
        self.run = _CALL(address)
        self.start = self.buffer.ctypes.data
        self.addresses = (self.start + 8 * _Y0_END, self.pointers.ctypes.data)
        api = ctypes.pythonapi
        header = self.buffer[:entry.HEADER].view(np.int64)
        header[:8] = [address, self.addresses[1], _address(api.PyEval_SaveThread),
                      _address(api.PyEval_RestoreThread), _address(api.PyLong_FromLongLong),
                      id(np.ndarray), id(np.dtype(np.float64)), id(float)]
        self.header = header
        self.entry = _entry_function(self.buffer)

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
        self.at = 8 * (_Y0_END - n)
        self.args = _ARGS[n]
        self.pointers[_P["y0"]] = self.start + self.at
        self.header[8:] = _STATE[n], n
        self.settings = None  # packed again at the next run


_LOCAL = threading.local()
_NO_EVENT = (0, 0.0, 0, 0, None, None)


def _frame():
    frame = getattr(_LOCAL, "frame", None)
    if frame is None:
        frame = _LOCAL.frame = _Frame()
    return frame


def _prepare(frame, field, n, mu, rtol, atol, max_steps, min_radius, abort):
    """Bind the frame to the field, the settings and the abort flag of a run (its settings
    are ``field``'s once packed: :meth:`_Frame.bind` forgets them)."""
    if field is not frame.field or n != frame.n:
        frame.bind(field, n)
    if abort is not frame.abort:
        frame.abort = abort
        frame.pointers[_P["abort"]] = abort.ctypes.data
    if field is not frame.settings or max_steps != frame.max_steps or \
            min_radius != frame.min_radius:  # (the field is one per mu, n and tolerances)
        _SETTINGS.pack_into(frame.buffer, _SETTINGS_AT, mu, rtol, atol, min_radius, max_steps,
                            n, frame.columns, frame.npos)
        frame.settings, frame.max_steps, frame.min_radius = field, max_steps, min_radius


def _finish(frame, status):
    t, err, steps, sampled, events, order = _RESULTS.unpack_from(frame.buffer, _RESULTS_AT)
    y_out, y_move = frame.views[frame.n]
    return status, t, steps, err, sampled, events, order, y_out.copy(), y_move.copy()


def taylor_run(y0, t_end, mu, rtol, atol, max_steps, min_radius, field, abort, times=None,
               samples=None, event=_NO_EVENT):
    """Integrate ``y0`` (4, 6, 20 or 42 floats, the caller's coordinates: a list is the
    fastest to pack) from t = 0 to ``t_end`` by the generated stepper.

    ``field`` is ``(kernels, params, origin)`` of :func:`orbits.integrate.arguments.field_arguments`
    for ``mu`` and the tolerances (one tuple per model and tolerances: the frame recognises it,
    and the settings packed with it, by identity), ``abort`` the
    int64 flag read before every step.  ``times`` (sorted in the direction of integration) and
    ``samples`` ``(len(times), n)`` are C-contiguous float64 arrays, ``samples`` written in
    place; ``event = (component, value, direction, count, ev_t, ev_y)`` asks for the first
    ``count`` kept crossings of ``y[component] = value`` (direction +1, -1 or 0 for both),
    written into ``ev_t`` ``(count,)`` and ``ev_y`` ``(count, n)``.  Returns ``(status, t,
    steps, error_estimate, n_sampled, n_events, max_order, y_out, y_move)``, the last two new
    arrays: the state reached and its move from ``y0`` formed in the centred coordinates.
    """
    frame = _frame()
    n = len(y0)
    _prepare(frame, field, n, mu, rtol, atol, max_steps, min_radius, abort)
    pointers = frame.pointers
    n_times = 0
    if times is not None:
        n_times = times.shape[0]
        pointers[_P["times"]] = times.ctypes.data
        pointers[_P["samples"]] = samples.ctypes.data
    ev_comp, ev_value, ev_dir, ev_max, ev_t, ev_y = event
    if ev_max:
        pointers[_P["ev_t"]] = ev_t.ctypes.data
        pointers[_P["ev_y"]] = ev_y.ctypes.data
    frame.args.pack_into(frame.buffer, frame.at, *y0, t_end, ev_value, n_times, ev_comp,
                         ev_dir, ev_max)
    return _finish(frame, frame.run(*frame.addresses))


def state_run(state, t_end, mu, rtol, atol, max_steps, min_radius, field, abort):
    """The run of :func:`taylor_run` (no samples, no events) of ``state`` and ``t_end`` as the
    caller gave them, through the compiled entry, which checks and reads them in place: its
    result, or None when the entry refuses them (anything but a 1-D float64 array of the
    field's state size with finite values and a finite float duration) or is not available;
    the caller then validates them and calls :func:`taylor_run`.  ``field`` is that of the
    state, or of the state with its STM (started from the identity)."""
    frame = _frame()
    run = frame.entry
    if run is None:
        return None
    # _prepare's tests, here first: the call costs more than the run of a zero duration
    if field is not frame.settings or abort is not frame.abort or \
            max_steps != frame.max_steps or min_radius != frame.min_radius:
        _prepare(frame, field, field[2].shape[1], mu, rtol, atol, max_steps, min_radius, abort)
    status = run(state, t_end)
    if status < 0:
        return None
    return _finish(frame, status)
