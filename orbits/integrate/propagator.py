"""Single-state propagation set up once: :class:`Propagator`, what :func:`~.api.propagate` and
:func:`~.api.propagate_stm` run.

The mass ratio, tolerances, guards and method are validated, and the compiled field of each
vector size looked up, when a propagator is made; a call checks only the state, duration and
sample times.  A one-period orbit takes the compiled stepper a few microseconds, so the Python
work around it is a visible part of the call: a float64 array state and a float duration go to
the compiled entry (:func:`orbits.core.single.state_run`), which checks and reads them in
place; anything else, and sample times, is validated here and packed for the stepper.
"""

import math

import numpy as np

from ..core import single
from ..core.status import INTERRUPTED
from ..plumbing import checks
from .arguments import field_arguments, numba_kernels
from .interrupt import flag, handle_pending
from .limits import (DEFAULT_ATOL, DEFAULT_MAX_STEPS, DEFAULT_MIN_RADIUS, DEFAULT_RTOL,
                     STATUS_MESSAGES, SUCCESS)
from .results import _propagation
from .validation import (_IDENTITY, _NO_ROWS, _NO_TIMES, _check_duration, _check_limits,
                         _check_method, _check_mu, _check_times, _check_tolerances, _failure,
                         _state_values)


class Propagator:
    """Propagations of planar or spatial CR3BP states with one set of settings.

    ``Propagator(mass_ratio, rtol, atol, max_steps, min_radius, method).propagate(state,
    duration, times)`` is ``propagate(state, duration, mass_ratio, rtol, atol, times,
    max_steps, min_radius, method)``, the same numbers; with ``stm=True`` it is
    :func:`~orbits.integrate.propagate_stm`.  The settings are validated once, when the
    propagator is made, which saves a good part of the Python work of a short propagation
    repeated many times (shooting, differential correction, Monte Carlo).  A propagator may be
    shared between threads.

    Parameters
    ----------
    mass_ratio : float
        mu in (0, 0.5].
    rtol, atol, max_steps, min_radius, method
        As in :func:`~orbits.integrate.propagate`.
    stm : bool
        Integrate the state transition matrix with the state (``Phi(0) = I``).

    Attributes
    ----------
    mass_ratio, rtol, atol, max_steps, min_radius, method, stm
        The settings validated (``rtol`` raised to the method's floor where it was below).

    Raises
    ------
    InputError
        For an invalid setting.
    """

    __slots__ = ("_mu", "_rtol", "_atol", "_max_steps", "_min_radius", "_method", "_stm",
                 "_message", "_fields", "_taylor", "_widths")

    def __init__(self, mass_ratio, rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL,
                 max_steps=DEFAULT_MAX_STEPS, min_radius=DEFAULT_MIN_RADIUS, method="taylor",
                 stm=False):
        self._method = _check_method(method)
        self._mu = _check_mu(mass_ratio)
        self._rtol, self._atol, note = _check_tolerances(rtol, atol, self._method)
        self._max_steps, self._min_radius = _check_limits(max_steps, min_radius)
        self._stm = checks.check_flag("stm", stm)
        self._message = STATUS_MESSAGES[SUCCESS] + note
        self._fields = {}  # vector size -> the compiled field's arguments
        self._taylor = self._method == "taylor"
        self._widths = {n: n + n * n if self._stm else n for n in (4, 6)}  # state -> vector

    mass_ratio = property(lambda self: self._mu)
    rtol = property(lambda self: self._rtol)
    atol = property(lambda self: self._atol)
    max_steps = property(lambda self: self._max_steps)
    min_radius = property(lambda self: self._min_radius)
    method = property(lambda self: self._method)
    stm = property(lambda self: self._stm)

    def __repr__(self):
        return (f"Propagator(mass_ratio={self._mu!r}, rtol={self._rtol!r}, atol={self._atol!r}, "
                f"max_steps={self._max_steps!r}, min_radius={self._min_radius!r}, "
                f"method={self._method!r}, stm={self._stm!r})")

    def _field(self, width):
        field = self._fields[width] = field_arguments(self._mu, width, self._method,
                                                      self._rtol, self._atol)
        return field

    def _run(self, state, duration, times):
        """The run validated in Python (any argument; samples), both methods: ``(status, t,
        steps, error estimate, rejected, evaluations, order, vector out, displacement,
        sample times, samples, duration, state size)``."""
        y0 = _state_values(state)
        if not (type(duration) is float and -math.inf < duration < math.inf):
            duration = _check_duration(duration)
        t_eval = None if times is None else _check_times(times, duration)
        n = len(y0)
        if self._stm:
            y0 = y0 + _IDENTITY[n]
        width = len(y0)
        field = self._fields.get(width) or self._field(width)
        samples = None if t_eval is None else np.empty((t_eval.shape[0], width))
        if not self._taylor:
            x0 = np.array(y0)
            y_out = np.empty(width)
            run = numba_kernels().dop853_run
            t_arr = _NO_TIMES if t_eval is None else t_eval
            rows = _NO_ROWS[width] if t_eval is None else samples
        abort = flag()
        mu, rtol, atol = self._mu, self._rtol, self._atol
        while True:
            if self._taylor:
                status, t, steps, err, _, _, order, y_out, move = single.taylor_run(
                    y0, duration, mu, rtol, atol, self._max_steps, self._min_radius, field,
                    abort, t_eval, samples)
            else:
                status, t, steps, rejected, nfev, _ = run(
                    x0, duration, mu, rtol, atol, t_arr, self._max_steps, self._min_radius,
                    y_out, rows, *field, abort)
            if status != INTERRUPTED:
                break
            handle_pending()  # KeyboardInterrupt, say, raised here
            abort[0] = 0  # the handler returned: again
        if self._taylor:
            rejected, nfev = 0, steps
        else:
            err, order = None, 0
            move = y_out - x0
        return (status, t, steps, err, rejected, nfev, order, y_out, move, t_eval, samples,
                duration, n)

    def propagate(self, state, duration, times=None):
        """Propagate ``state`` from t = 0 to ``duration``.

        Parameters
        ----------
        state : array_like (4,) or (6,)
            Initial synodic state: (x, y, vx, vy) or (x, y, z, vx, vy, vz).
        duration : float
            Final time in synodic units; negative integrates backwards, 0 returns the state.
        times : array_like (m,), optional
            Sample times between 0 and ``duration``, sorted in the direction of integration.

        Returns
        -------
        Propagation
            As returned by :func:`~orbits.integrate.propagate`.

        Raises
        ------
        InputError
            For an invalid argument.
        NumericalFailure
            When a guard stops the integration (see :func:`~orbits.integrate.propagate`).
        """
        out = None
        if times is None and self._taylor and type(state) is np.ndarray and state.ndim == 1:
            n = state.shape[0]
            width = self._widths.get(n)  # (any other size: refused below)
            if width is not None:
                field = self._fields.get(width) or self._field(width)
                abort = flag()
                while True:
                    out = single.state_run(state, duration, self._mu, self._rtol, self._atol,
                                           self._max_steps, self._min_radius, field, abort)
                    if out is None or out[0] != INTERRUPTED:
                        break
                    handle_pending()  # KeyboardInterrupt, say, raised here
                    abort[0] = 0  # the handler returned: again
        if out is None:
            (status, t, steps, err, rejected, nfev, order, y_out, move, t_eval, samples,
             duration, n) = self._run(state, duration, times)
        else:
            status, t, steps, err, _, _, order, y_out, move = out
            rejected, nfev, t_eval = 0, steps, None
        stm = self._stm
        if status != SUCCESS:
            raise _failure(status, t, y_out, n, steps, rejected, nfev, stm)
        if stm:
            move = move[:n].copy()
        traj = stm_traj = None
        if t_eval is not None:
            traj = samples[:, :n].copy() if stm else samples
            stm_traj = samples[:, n:].reshape(-1, n, n).copy() if stm else None
        return _propagation({
            "state": y_out[:n].copy() if stm else y_out, "time": duration, "steps": steps,
            "rejected": rejected, "evaluations": nfev, "times": t_eval, "trajectory": traj,
            "stm": y_out[n:].reshape(n, n).copy() if stm else None, "stm_trajectory": stm_traj,
            "status": SUCCESS, "message": self._message, "error_estimate": err,
            "rtol": self._rtol, "atol": self._atol, "method": self._method, "order": order,
            "displacement": move})


#: (settings) -> Propagator, for the propagation functions' calls with settings of the exact
#: types float, int and str (a value of another type may compare equal to a valid one and
#: still be refused: ``True == 1``).
_CACHED = {}
#: The settings objects of the last call and their Propagator: a caller passing the same
#: objects again (a mass ratio held in a variable, the default tolerances) is recognised by
#: identity, which implies type and value.
_LAST = [(object(),) * 7, None]  # (nothing a caller holds)


def propagator(mass_ratio, rtol, atol, max_steps, min_radius, method, stm):
    """The :class:`Propagator` of these settings: kept for settings of the exact types float,
    int and str, made (and validated) anew for others."""
    last, out = _LAST
    if mass_ratio is last[0] and rtol is last[1] and atol is last[2] and \
            max_steps is last[3] and min_radius is last[4] and method is last[5] and \
            stm is last[6]:
        return out
    if type(mass_ratio) is float and type(rtol) is float and type(atol) is float and \
            type(max_steps) is int and type(min_radius) is float and type(method) is str:
        key = (mass_ratio, rtol, atol, max_steps, min_radius, method, stm)
        out = _CACHED.get(key)
        if out is None:
            out = Propagator(*key)
            if len(_CACHED) >= 1024:  # a sweep over many mass ratios or tolerances
                _CACHED.clear()
            _CACHED[key] = out
        _LAST[:] = key, out  # (one assignment: another thread sees the old pair or the new)
        return out
    return Propagator(mass_ratio, rtol, atol, max_steps, min_radius, method, stm)
