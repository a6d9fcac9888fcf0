"""Physical units for nondimensional CR3BP values, both ways.

Every number inside the package is nondimensional: one length unit is the system's
characteristic length ``L`` (km), one time unit its characteristic time ``T`` (s, the inverse
mean motion of the primaries, so a turn of the synodic frame is ``2 pi``), velocities are in
``L / T`` and accelerations in ``L / T^2`` (see :mod:`orbits.model.systems`).  This module converts at
the edges.

Unit systems (the ``units`` argument, also the CLI's ``--units``):

============  ==========  ==============================================================
``nd``        L, T        nondimensional (the default)
``km-s``      km, s
``km-day``    km, day     day = 86400 s
``au-day``    au, day     au = 149597870.7 km exactly (IAU 2012 Resolution B2)
``au-yr``     au, yr      yr = Julian year, 365.25 days = 31557600 s
============  ==========  ==============================================================

A single quantity may also be given in one unit: a length in ``km``, ``m`` or ``au``; a time
in ``s``, ``day`` or ``yr``; a velocity as ``<length>/<time>`` (``km/s``), an acceleration as
``<length>/<time>^2`` and an angular frequency as ``rad/<time>``.

Quantities: ``length``, ``time`` (also periods), ``velocity``, ``acceleration`` and
``frequency`` (angular frequency, radians per time unit).  States are ``(..., 4)`` planar
``(x, y, vx, vy)`` or ``(..., 6)`` spatial ``(x, y, z, vx, vy, vz)``: positions scale as
lengths, velocities as velocities, in whatever frame the state is (conversion of units and of
frames commute; see :mod:`orbits.model.frames`).

astropy (optional, the ``units`` extra) is never required: when a value is an
``astropy.units.Quantity`` its own unit is used, and ``to_quantity=True`` returns one.
"""

import numpy as np

from ..plumbing.checks import check_any_states, check_finite, check_flag, shown
from ..plumbing.errors import InputError
from .systems import AU_KM, DAY_S, JULIAN_YEAR_S, check_system

#: Unit systems: name -> (length unit, time unit).
UNIT_SYSTEMS = {"nd": ("nd", "nd"), "km-s": ("km", "s"), "km-day": ("km", "day"),
                "au-day": ("au", "day"), "au-yr": ("au", "yr")}
_LENGTHS = {"km": 1.0, "m": 1e-3, "au": AU_KM}          # km per unit
_TIMES = {"s": 1.0, "day": DAY_S, "yr": JULIAN_YEAR_S}   # s per unit
#: Quantities and their dimensions (exponent of length, exponent of time).
QUANTITIES = {"length": (1, 0), "time": (0, 1), "velocity": (1, -1),
              "acceleration": (1, -2), "frequency": (0, -1)}
_ASTROPY = {"nd": "", "km": "km", "m": "m", "au": "AU", "s": "s", "day": "day", "yr": "yr"}


def check_units(units):
    """The name of a unit system, validated (see the module docstring)."""
    if not isinstance(units, str) or units not in UNIT_SYSTEMS:
        raise InputError(f"units must be one of {', '.join(UNIT_SYSTEMS)}, got {units!r}")
    return units


def _check_quantity(quantity):
    if not isinstance(quantity, str) or quantity not in QUANTITIES:
        raise InputError(f"quantity must be one of {', '.join(QUANTITIES)}, got "
                         f"{shown(quantity)}")
    return QUANTITIES[quantity]


def _single_units(units):
    """(length unit, time unit, dimension) of a one-quantity unit such as 'km/s', or None."""
    if units in _LENGTHS:
        return units, "nd", (1, 0)
    if units in _TIMES:
        return "nd", units, (0, 1)
    top, sep, bottom = units.partition("/")
    if not sep:
        return None
    if bottom.endswith("^2") and top in _LENGTHS and bottom[:-2] in _TIMES:
        return top, bottom[:-2], (1, -2)
    if top in _LENGTHS and bottom in _TIMES:
        return top, bottom, (1, -1)
    if top == "rad" and bottom in _TIMES:
        return "nd", bottom, (0, -1)
    return None


def quantity_of(unit):
    """The quantity a single unit measures (``'length'`` for ``'km'``, ``'velocity'`` for
    ``'km/s'``), or None when ``unit`` is not a single unit (a unit system is not one)."""
    single = _single_units(unit) if isinstance(unit, str) else None
    return None if single is None else next(q for q, d in QUANTITIES.items() if d == single[2])


def _parse(units, quantity):
    """(length unit, time unit) for ``units`` used on ``quantity``; InputError if it is not a
    unit or does not fit the quantity."""
    dim = _check_quantity(quantity)
    if isinstance(units, str) and units in UNIT_SYSTEMS:
        return UNIT_SYSTEMS[units]
    single = _single_units(units) if isinstance(units, str) else None
    if single is None:
        raise InputError(f"units must be one of {', '.join(UNIT_SYSTEMS)} or, for one "
                         f"quantity, a unit such as km, day, km/s, got {units!r}")
    if single[2] != dim:
        kind = next(q for q, d in QUANTITIES.items() if d == single[2])
        raise InputError(f"units {units!r} measure a {kind} and do not fit a {quantity}")
    return single[0], single[1]


def scale(quantity, units, system):
    """Size of one nondimensional unit of ``quantity`` expressed in ``units``.

    ``value_in_units = value_nd * scale(...)``.  E.g. ``scale('length', 'km-s', em)`` is the
    Earth-Moon length in km and ``scale('time', 'au-yr', sj)`` the Sun-Jupiter ``T`` in years.
    """
    lu, tu = _parse(units, quantity)
    a, b = QUANTITIES[quantity]
    system = check_system(system)
    length = 1.0 if lu == "nd" else system.length_km / _LENGTHS[lu]
    time = 1.0 if tu == "nd" else system.time_s / _TIMES[tu]
    return length ** a * time ** b


def _is_quantity(value):
    return type(value).__module__.startswith("astropy") and hasattr(value, "to_value")


def _astropy_units():
    try:
        import astropy.units as u
    except ImportError:
        raise InputError("astropy is not installed: install the 'units' extra "
                         "(pip install 'l4orbits[units]') to use Quantity values") from None
    return u


def astropy_unit(quantity, units):
    """The ``astropy.units`` unit of ``quantity`` in ``units`` (InputError if astropy is
    absent)."""
    u = _astropy_units()
    lu, tu = _parse(units, quantity)
    a, b = QUANTITIES[quantity]
    unit = u.dimensionless_unscaled
    if a and lu != "nd":
        unit = unit * u.Unit(_ASTROPY[lu]) ** a
    if b and tu != "nd":
        unit = unit * u.Unit(_ASTROPY[tu]) ** b
    return unit if quantity != "frequency" or tu == "nd" else u.rad * unit


def _quantity_value(value, quantity):
    """A Quantity's value in km-s units, or nondimensional if it is dimensionless, as
    (array, units)."""
    u = _astropy_units()
    if value.unit.physical_type == "dimensionless":
        return np.asarray(value.to_value(u.dimensionless_unscaled), float), "nd"
    target = astropy_unit(quantity, "km-s")
    try:  # radians are dimensionless to astropy only under this equivalency
        return np.asarray(value.to_value(target, equivalencies=u.dimensionless_angles()),
                          float), "km-s"
    except u.UnitConversionError:
        raise InputError(f"{quantity} must be given in units of {target.physical_type}, "
                         f"got {value.unit}") from None


def from_units(value, quantity, system, units="nd"):
    """Convert ``value`` of ``quantity`` from ``units`` to nondimensional.

    Parameters
    ----------
    value : float, array_like or astropy Quantity
        A Quantity is converted from its own unit (``units`` is then ignored); a dimensionless
        Quantity counts as nondimensional.
    quantity : {'length', 'time', 'velocity', 'acceleration', 'frequency'}
    system : str or System
    units : str
        A unit system or a single unit (module docstring).

    Returns
    -------
    float or ndarray
    """
    _check_quantity(quantity)
    if _is_quantity(value):
        value, units = _quantity_value(value, quantity)
    factor = scale(quantity, units, system)
    arr = check_finite("value", value)
    with np.errstate(over="ignore"):
        out = _finite(arr / factor, "value", units, value, quantity)
    return float(out) if out.ndim == 0 else out


def _finite(out, name, units, value, quantity=None):
    """``out`` if every converted value is finite: a conversion that overflows the doubles
    (``1e308`` nondimensional lengths in km) is refused, not returned as inf.  ``name`` is the
    parameter, ``quantity`` what it measures when that is one quantity."""
    if not np.all(np.isfinite(out)):
        what = "" if quantity is None else f" (a {quantity})"
        raise InputError(f"{name} {shown(value)}{what} does not fit in a double in {units!r} "
                         "units (the conversion overflows)")
    return out


def to_units(value, quantity, system, units="nd", to_quantity=False):
    """Convert a nondimensional ``value`` of ``quantity`` to ``units``.

    ``to_quantity=True`` returns an ``astropy.units.Quantity`` (InputError if astropy is not
    installed).  Other parameters as in :func:`from_units`.
    """
    to_quantity = check_flag("to_quantity", to_quantity)
    factor = scale(quantity, units, system)
    arr = check_finite("value", value)
    with np.errstate(over="ignore"):
        out = _finite(arr * factor, "value", units, value, quantity)
    if to_quantity:
        return out * astropy_unit(quantity, units)
    return float(out) if out.ndim == 0 else out


def state_to_units(state, system, units="nd", to_quantity=False):
    """Nondimensional states ``(..., 4)`` or ``(..., 6)`` to ``units`` (a unit system).

    Returns an array of the same shape (positions in the length unit, velocities in the
    velocity unit), or with ``to_quantity=True`` a pair ``(position, velocity)`` of Quantities
    (a Quantity array cannot mix units).
    """
    to_quantity = check_flag("to_quantity", to_quantity)
    check_units(units)
    s = check_any_states(state)
    dim = s.shape[-1] // 2
    with np.errstate(over="ignore"):
        pos = _finite(s[..., :dim] * scale("length", units, system), "state", units, state)
        vel = _finite(s[..., dim:] * scale("velocity", units, system), "state", units, state)
    if to_quantity:
        return pos * astropy_unit("length", units), vel * astropy_unit("velocity", units)
    return np.concatenate([pos, vel], axis=-1)


def state_from_units(state, system, units="nd", velocity=None):
    """States in ``units`` (a unit system) to nondimensional.

    Either ``state`` holds whole states ``(..., 4)`` / ``(..., 6)`` in ``units``, or ``state``
    is the position Quantity ``(..., 2|3)`` and ``velocity`` the velocity Quantity (as
    returned by :func:`state_to_units` with ``to_quantity=True``; ``units`` is then ignored).
    """
    if velocity is not None or _is_quantity(state):
        if velocity is None:
            raise InputError("state given as a Quantity needs velocity= (a Quantity array "
                             "cannot mix length and velocity units)")
        pos = np.asarray(from_units(state, "length", system), float)
        vel = np.asarray(from_units(velocity, "velocity", system), float)
        if pos.shape != vel.shape or pos.ndim == 0 or pos.shape[-1] not in (2, 3):
            raise InputError(f"position and velocity must have the same shape (..., 2) or "
                             f"(..., 3), got {pos.shape} and {vel.shape}")
        return np.concatenate([pos, vel], axis=-1)
    check_units(units)
    s = check_any_states(state)
    dim = s.shape[-1] // 2
    with np.errstate(over="ignore"):
        out = np.concatenate([s[..., :dim] / scale("length", units, system),
                              s[..., dim:] / scale("velocity", units, system)], axis=-1)
    return _finite(out, "state", units, state)


def unit_labels(units):
    """Labels of each quantity in ``units`` (a unit system), for JSON and tables; e.g.
    ``unit_labels('km-s')['velocity'] == 'km/s'``."""
    lu, tu = UNIT_SYSTEMS[check_units(units)]
    if lu == "nd":
        return {q: "nd" for q in QUANTITIES} | {"units": "nd"}
    return {"units": units, "length": lu, "time": tu, "velocity": f"{lu}/{tu}",
            "acceleration": f"{lu}/{tu}^2", "frequency": f"rad/{tu}"}

