"""Validation of the propagation functions' arguments, with fast paths for the common call
(a wrapper's overhead is a visible part of a short propagation)."""

import math

import numpy as np

from ..model import cr3bp
from ..plumbing import checks
from ..plumbing.errors import InputError, NumericalFailure
from .limits import _FLOORS, MAX_TOLERANCE, METHODS, STATUS_MESSAGES

def _check_method(method):
    if method not in METHODS:
        raise InputError(f"method must be 'taylor' or 'DOP853', got {method!r}")
    return method


def _check_tolerances(rtol, atol, method):
    """(rtol used, atol, note): both in (0, MAX_TOLERANCE); rtol raised to the floor."""
    if not (type(rtol) is float and 0.0 < rtol < MAX_TOLERANCE):
        rtol = checks.check_number("rtol", rtol, low=0.0, high=MAX_TOLERANCE, low_open=True,
                                   high_open=True)
    if not (type(atol) is float and 0.0 < atol < MAX_TOLERANCE):
        atol = checks.check_number("atol", atol, low=0.0, high=MAX_TOLERANCE, low_open=True,
                                   high_open=True)
    floor = _FLOORS[method]
    if rtol < floor:
        return floor, atol, f" (rtol {rtol:g} raised to the {method} floor {floor:.3g})"
    return rtol, atol, ""


def _check_mu(mass_ratio):
    if type(mass_ratio) is float and 0.0 < mass_ratio <= 0.5:  # the common call, fast
        return mass_ratio
    return cr3bp.check_mass_ratio(mass_ratio)  # refuses strings and booleans too


_F64 = np.dtype(np.float64)


def _state_values(state, name="state"):
    """A finite planar (4) or spatial (6) state as a list of floats, what the generated
    stepper packs (:func:`orbits.core.single.taylor_run`); fast path for a float64 array
    (the sum of finite numbers is finite unless it overflows, then each is checked)."""
    if type(state) is np.ndarray and state.dtype is _F64 and state.ndim == 1 and \
            (state.shape[0] == 4 or state.shape[0] == 6):
        values = state.tolist()
        if math.isfinite(sum(values)) or all(map(math.isfinite, values)):
            return values
    # booleans, strings and complex numbers refused; anything else converted
    arr = checks.check_finite(name, state)
    if arr.shape not in ((4,), (6,)):
        raise InputError(f"{name} must be 4 numbers (x, y, vx, vy) or 6 (x, y, z, vx, vy, "
                         f"vz), got shape {arr.shape}")
    return arr.tolist()


def _check_limits(max_steps, min_radius):
    if not (type(max_steps) is int and 1 <= max_steps <= checks.INT64_MAX):
        max_steps = checks.check_integer("max_steps", max_steps, low=1)
    if not (type(min_radius) is float and 0.0 <= min_radius < math.inf):
        min_radius = checks.check_number("min_radius", min_radius, low=0.0)
    return max_steps, min_radius


def _check_duration(duration, name="duration"):
    if type(duration) is float and math.isfinite(duration):
        return duration
    return checks.check_number(name, duration)


def _check_times(times, duration):
    """Sample times: 1-D, finite, within [0, duration], sorted in the direction of integration
    (increasing forward, decreasing backward; repeats allowed)."""
    if times is None:
        return None
    arr = checks.check_finite("times", times)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise InputError(f"times must be a 1-D sequence, got shape {arr.shape}")
    lo, hi = min(0.0, duration), max(0.0, duration)
    if np.any(arr < lo) or np.any(arr > hi):
        raise InputError(f"times must lie within [0, duration] = [{lo}, {hi}] "
                         f"(between 0 and duration={duration})")
    if np.any(np.diff(arr) * (1.0 if duration >= 0.0 else -1.0) < 0.0):
        raise InputError("times must be sorted in the direction of integration "
                         f"({'increasing' if duration >= 0.0 else 'decreasing'} for "
                         f"duration={duration})")
    return np.ascontiguousarray(arr, dtype=float)


#: The identity matrix row-major as a list, by state size (the STM's initial value).
_IDENTITY = {n: np.eye(n).ravel().tolist() for n in (4, 6)}


def _failure(status, time, y, n, steps, rejected, evaluations, stm):
    reached = dict(status=int(status), time=float(time), state=y[:n].copy(), steps=int(steps),
                   rejected=int(rejected), evaluations=int(evaluations))
    if stm:
        reached["stm"] = y[n:].reshape(n, n).copy()
    return NumericalFailure(
        f"propagation failed at t = {time:.17g} after {steps} steps: {STATUS_MESSAGES[status]}"
        f" (state {', '.join(f'{v:.17g}' for v in y[:n])})", **reached)


_NO_TIMES = np.empty(0)
_NO_ROWS = {w: np.empty((0, w)) for w in (4, 6, 20, 42)}
