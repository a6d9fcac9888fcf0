"""Validation of user input: one rule per kind of parameter, one wording for every message.

Each checker returns the value converted (float, int or float array) or raises
:class:`~orbits.plumbing.errors.InputError` with a message
``"<name> must be <allowed range>, got <value>"``.
Booleans are refused where a number is expected (``True`` is an int to Python, not to a user).
"""

import math
import numbers

import numpy as np

from .errors import InputError

#: Largest integer a size or count may be: what the numba kernels and numpy index with.
INT64_MAX = 2**63 - 1
#: Longest rendering of a refused value in a message (a 400-digit integer or a long array
#: would bury the rule).
SHOWN_CHARACTERS = 80


def shown(value):
    """``repr(value)`` for a message, shortened past :data:`SHOWN_CHARACTERS` characters (an
    integer too long for ``repr`` is described instead)."""
    try:
        text = repr(value)
    except ValueError:  # int with more digits than sys.get_int_max_str_digits()
        return "an integer of more than 4300 digits"
    if len(text) > SHOWN_CHARACTERS:
        text = text[:SHOWN_CHARACTERS - 3] + "..."
    return text


def bound_text(value):
    """A bound as text: ``:g`` when that is the same number, else every digit, so that a refusal
    never reads "must be < 0.0385209, got 0.03852089651"."""
    short = f"{value:g}"
    return short if float(short) == value else repr(float(value))


def _describe(low, high, low_open, high_open):
    parts = []
    if low is not None:
        parts.append(f"{'>' if low_open else '>='} {bound_text(low)}")
    if high is not None:
        parts.append(f"{'<' if high_open else '<='} {bound_text(high)}")
    return "finite" + ("" if not parts else " and " + " and ".join(parts))


def check_number(name, value, low=None, high=None, low_open=False, high_open=False):
    """A finite real number within optional bounds, as a float."""
    if not isinstance(value, (bool, np.bool_)) and isinstance(value, (numbers.Real, np.ndarray)):
        try:
            val = float(value)
        except OverflowError:  # an int beyond the double range
            val = math.inf
        except (TypeError, ValueError):
            val = math.nan
        if (math.isfinite(val)
                and (low is None or val > low or (not low_open and val == low))
                and (high is None or val < high or (not high_open and val == high))):
            return val
        rule = _describe(low, high, low_open, high_open)
        if math.isnan(val) and not isinstance(value, numbers.Real):
            raise InputError(f"{name} must be a number ({rule}), got {shown(value)}")
        raise InputError(f"{name} must be {rule}, got {shown(value)}")
    raise InputError(f"{name} must be a number ({_describe(low, high, low_open, high_open)}), "
                     f"got {shown(value)}")


def check_positive(name, value):
    """A finite number > 0."""
    return check_number(name, value, low=0.0, low_open=True)


def check_tolerance(name, value, high=1.0):
    """A tolerance in (0, high)."""
    return check_number(name, value, low=0.0, high=high, low_open=True, high_open=True)


def check_integer(name, value, low=1, high=None):
    """An integer (not a bool, not 2.5, not '3') within [low, high], as an int; without
    ``high``, at most :data:`INT64_MAX` (what the kernels count with)."""
    rule = f"an integer >= {low}" + ("" if high is None else f" and <= {high}")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral, np.integer)):
        raise InputError(f"{name} must be {rule}, got {shown(value)}")
    if value < low or (high is not None and value > high):
        raise InputError(f"{name} must be {rule}, got {shown(value)}")
    if value > INT64_MAX:
        raise InputError(f"{name} must be {rule} and fit in 64 bits (<= 2**63 - 1), got "
                         f"{shown(value)}")
    return int(value)


def _non_number(value):
    """The first boolean, string or complex number inside ``value`` (nested sequences and
    arrays), or None: numpy would turn ``True`` into 1.0 and ``"2.5"`` into 2.5."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "bUSc":
            return value.flat[0] if value.size else value
        if value.dtype.kind != "O":
            return None
        value = value.tolist()
    if isinstance(value, (bool, np.bool_, str, bytes, complex, np.complexfloating)):
        return value
    if isinstance(value, (list, tuple)):
        for item in value:
            found = _non_number(item)
            if found is not None:
                return found
    return None


def check_finite(name, value):
    """``value`` as a float array, or raise naming ``name`` if it is not numeric (booleans,
    strings and complex numbers are refused) or not finite."""
    bad = _non_number(value)
    if bad is not None:
        raise InputError(f"{name} must be real numbers, got {type(bad).__name__} "
                         f"{shown(bad)} in {shown(value)}")
    try:
        arr = np.asarray(value, dtype=float)
    except OverflowError:  # an int beyond the double range
        raise InputError(f"{name} must be finite, got {shown(value)}") from None
    except (TypeError, ValueError):
        raise InputError(f"{name} must be finite numbers, got {shown(value)}") from None
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be finite, got {shown(value)}")
    return arr


def check_flag(name, value):
    """A boolean (True or False, numpy's too): a string such as ``"no"`` is refused, not read
    as true."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise InputError(f"{name} must be True or False, got {shown(value)}")


def check_state(state, name="state"):
    """A finite planar state (x, y, vx, vy) as a float array of shape (4,)."""
    arr = check_finite(name, state)
    if arr.shape != (4,):
        raise InputError(f"{name} must be four numbers (x, y, vx, vy), got shape {arr.shape}")
    return arr


def check_any_states(states, name="state"):
    """Finite planar ``(..., 4)`` or spatial ``(..., 6)`` states as a float array."""
    s = check_finite(name, states)
    if s.ndim == 0 or s.shape[-1] not in (4, 6):
        raise InputError(f"{name} must have shape (..., 4) or (..., 6): planar (x, y, vx, vy) "
                         f"or spatial (x, y, z, vx, vy, vz) states, got shape {s.shape}")
    return s


def check_states(states, name="state"):
    """Finite planar states of shape (..., 4) as a float array."""
    arr = check_finite(name, states)
    if arr.ndim == 0 or arr.shape[-1] != 4:
        raise InputError(f"{name} must have shape (..., 4) for (x, y, vx, vy), got shape {arr.shape}")
    return arr
