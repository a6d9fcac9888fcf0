"""Options shared by the ``orbits`` commands: the mass ratio or a named system, physical units,
output frames, tolerances, closest approaches and trajectory tables.

Units (``--units``) follow one rule: every dimensional number on the command line (states,
times, periods, amplitudes, radii) is read in the chosen units and every dimensional output is
written in them; the JSON says which under ``"units"`` and keeps the nondimensional synodic
values beside them (``state_nd``, ``period_nd``, ...), which are what the other commands take
with the default ``--units nd``.  Jacobi constants, closure and relative errors, phases and
angles stay nondimensional (radians) in every unit system.
"""

import argparse
from dataclasses import dataclass

import numpy as np

from ..model import cr3bp, systems, units
from ..plumbing.cli import finite_float
from ..plumbing.errors import InputError

DEFAULT_SYSTEM = "earth-moon"
#: Output frames of ``--frame``: name -> origin of :func:`orbits.model.frames.synodic_to_inertial`
#: (None: the synodic frame itself).
FRAMES = {"synodic": None, "inertial": "barycentre", "primary": "primary",
          "secondary": "secondary"}


def add_mass_ratio(parser):
    """``--mass-ratio MU`` or ``--system NAME`` (default earth-moon)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--mass-ratio", type=finite_float("--mass-ratio"), metavar="MU",
                       help="mass ratio mu = m2/(m1+m2), 0 < mu <= 0.5 "
                            f"(below Routh's {cr3bp.ROUTH_MASS_RATIO!r} for L4 work); "
                            "nondimensional units only")
    group.add_argument("--system", choices=list(systems.SYSTEMS), metavar="NAME",
                       help=f"catalogue system: {', '.join(systems.SYSTEMS)} (default "
                            f"{DEFAULT_SYSTEM}; 'orbits systems' lists mass ratios, lengths, "
                            "times and sources)")


def system_of(args):
    """The :class:`orbits.model.systems.System` of ``--system`` (earth-moon by default), or None
    with ``--mass-ratio`` (a bare mass ratio has no characteristic length or time)."""
    if getattr(args, "mass_ratio", None) is not None:
        return None
    return systems.get_system(getattr(args, "system", None) or DEFAULT_SYSTEM)


def mass_ratio_of(args, l4=False):
    """The mass ratio of ``--mass-ratio`` or ``--system``, checked (below Routh's value with
    ``l4``: a catalogue system above it, Pluto-Charon, is refused naming its mass ratio and
    Routh's value); the message names the flag."""
    if args.mass_ratio is not None:
        return cr3bp.check_mass_ratio(args.mass_ratio, l4=l4, name="--mass-ratio")
    system = system_of(args)
    if l4:
        try:
            systems.check_l4_system(system)
        except InputError as exc:  # "system NAME has mass ratio ..." -> "--system NAME ..."
            raise InputError(f"--{exc}") from None
    return cr3bp.check_mass_ratio(system.mass_ratio, l4=l4,
                                  name=f"--system {system.name}: mass ratio")


def add_tolerances(parser, default, what="integrator"):
    """``--rtol`` and ``--atol``, refused at or above 1e-3 (no verification at that accuracy);
    ``default`` is one value for both or a pair (rtol, atol)."""
    defaults = default if isinstance(default, tuple) else (default, default)
    for flag, kind, default in zip(("--rtol", "--atol"), ("relative", "absolute"), defaults):
        parser.add_argument(flag, type=finite_float(flag, low=0.0, high=1e-3, low_open=True,
                                                    high_open=True),
                            default=default,
                            help=f"{what} {kind} tolerance, 0 < tol < 1e-3 (default {default:g})")


# --------------------------------------------------------------------------------------------
# units
# --------------------------------------------------------------------------------------------
def _unit_system(text):
    """argparse type of ``--units``: a unit system; a single unit (km, day) is told apart."""
    if text in units.UNIT_SYSTEMS:
        return text
    kind = units.quantity_of(text)
    if kind is not None:
        raise argparse.ArgumentTypeError(
            f"{text!r} is a {kind} unit alone; --units takes a unit system (length and time "
            f"together): {', '.join(units.UNIT_SYSTEMS)}")
    raise argparse.ArgumentTypeError(
        f"--units must be one of {', '.join(units.UNIT_SYSTEMS)}, got {text!r}")


def add_units(parser):
    """``--units nd|km-s|km-day|au-day|au-yr`` (see the module docstring for the rule)."""
    parser.add_argument(
        "--units", type=_unit_system, default="nd", metavar="UNITS",
        help="units of every dimensional input and output: nd (default: primary distance 1, "
             "mean motion 1), km-s, km-day, au-day, au-yr (day = 86400 s, yr = Julian year "
             "365.25 d, au = 149597870.7 km); needs a catalogue --system unless nd.  The JSON "
             "gives the units under 'units' and the nondimensional synodic values as *_nd; "
             "Jacobi constants, relative errors and angles stay nondimensional")


@dataclass(frozen=True)
class Units:
    """The unit system of a command: ``name`` (a key of ``orbits.model.units.UNIT_SYSTEMS``) and the
    ``system`` giving its scales (None only for ``nd``)."""

    name: str
    system: object = None

    def scale(self, quantity):
        """One nondimensional unit of ``quantity`` in these units."""
        return 1.0 if self.name == "nd" else units.scale(quantity, self.name, self.system)

    def to(self, quantity, value):
        """Nondimensional ``value`` (float or array) in these units."""
        out = np.asarray(value, float) * self.scale(quantity)
        return float(out) if out.ndim == 0 else out

    def from_(self, quantity, value):
        """``value`` in these units to nondimensional."""
        out = np.asarray(value, float) / self.scale(quantity)
        return float(out) if out.ndim == 0 else out

    def _state_scales(self, n):
        return np.repeat([self.scale("length"), self.scale("velocity")], n // 2)

    def state_to(self, state):
        """Nondimensional states (..., 4|6) in these units (positions, velocities)."""
        s = np.asarray(state, float)
        return s * self._state_scales(s.shape[-1])

    def state_from(self, state):
        """States (..., 4|6) in these units to nondimensional."""
        s = np.asarray(state, float)
        return s / self._state_scales(s.shape[-1])

    def matrix_to(self, matrix):
        """A state transition matrix (..., n, n) in these units: ``D Phi D^-1`` with
        ``D = diag(L, L, V, V)`` (so the position-velocity block carries a time unit)."""
        m = np.asarray(matrix, float)
        d = self._state_scales(m.shape[-1])
        return m * d[:, None] / d[None, :]

    def describe(self):
        """The JSON ``units`` entry: labels of each quantity and the system's scales."""
        out = units.unit_labels(self.name) | {"angle": "rad", "jacobi_constant": "nd"}
        out.update(system=None if self.system is None else self.system.name,
                   length_km=None if self.system is None else self.system.length_km,
                   time_s=None if self.system is None else self.system.time_s)
        return out

    def label(self, quantity):
        """Short label for text output ('' for nondimensional)."""
        lab = units.unit_labels(self.name)[quantity]
        return "" if lab == "nd" else f" {lab}"


def units_of(args):
    """The :class:`Units` of ``--units``; refused when not ``nd`` with ``--mass-ratio`` alone."""
    name = getattr(args, "units", "nd")
    system = system_of(args)
    if name != "nd" and system is None:
        raise InputError(f"--units {name} needs a catalogue --system: --mass-ratio alone gives "
                         "no characteristic length or time (use --units nd)")
    return Units(name, None if name == "nd" else system)


# --------------------------------------------------------------------------------------------
# frames
# --------------------------------------------------------------------------------------------
def add_frame(parser):
    """``--frame`` and ``--epoch-angle`` of the outputs."""
    parser.add_argument(
        "--frame", choices=list(FRAMES), default="synodic",
        help="frame of the output states and trajectory: synodic (default, barycentric "
             "rotating), inertial (barycentric, non-rotating), primary or secondary "
             "(non-rotating, centred on that body); inputs stay synodic")
    parser.add_argument(
        "--epoch-angle", type=finite_float("--epoch-angle"), metavar="THETA0",
        help="inertial frames: angle (rad) of the primary-to-secondary line from the inertial "
             "x axis at t = 0 (default 0); at time t it is THETA0 + t (nondimensional t)")


@dataclass(frozen=True)
class Frame:
    """Output frame: ``name`` (a key of :data:`FRAMES`) and the epoch angle (rad)."""

    name: str = "synodic"
    epoch_angle: float = 0.0

    def states(self, states, times, mass_ratio):
        """Synodic nondimensional states at nondimensional ``times`` in this frame."""
        origin = FRAMES[self.name]
        if origin is None:
            return np.asarray(states, float)
        from ..model import frames

        return frames.synodic_to_inertial(states, times, self.epoch_angle, origin,
                                          None if origin == "barycentre" else mass_ratio)

    def stm(self, stm, time, time0=0.0):
        """A synodic STM Phi(time, time0) in this frame (the same for every origin)."""
        if FRAMES[self.name] is None:
            return np.asarray(stm, float)
        from ..model import frames

        return frames.stm_synodic_to_inertial(stm, time, self.epoch_angle, time0)

    def describe(self, system=None):
        """Readable description for headers and text."""
        if self.name == "synodic":
            return "synodic (barycentric, rotating with the primaries)"
        centre = {"inertial": "barycentre", "primary": "primary", "secondary": "secondary"}
        body = centre[self.name]
        if system is not None and self.name != "inertial":
            body = getattr(system, self.name)
        return (f"inertial (non-rotating, centred on the {body}), epoch angle "
                f"{self.epoch_angle!r} rad")


def frame_of(args):
    """The :class:`Frame` of ``--frame`` and ``--epoch-angle``."""
    name = getattr(args, "frame", "synodic")
    theta0 = getattr(args, "epoch_angle", None)
    if name == "synodic" and theta0 is not None:
        raise InputError("--epoch-angle applies to the inertial frames only: add --frame "
                         "inertial, primary or secondary")
    return Frame(name, 0.0 if theta0 is None else theta0)


# --------------------------------------------------------------------------------------------
# closest approach, trajectory tables
# --------------------------------------------------------------------------------------------
def approach_payload(approach, un, system=None):
    """JSON of :class:`orbits.model.systems.ClosestApproach`: per body its name, the minimum distance
    and its time in ``un`` units (and nondimensional), the radius when known."""
    out = {}
    for which in ("primary", "secondary"):
        d = getattr(approach, f"distance_{which}")
        t = getattr(approach, f"time_{which}")
        r = getattr(approach, f"radius_{which}")
        out[which] = {
            "body": None if system is None else getattr(system, which),
            "distance": un.to("length", d), "distance_nd": d,
            "time": None if t is None else un.to("time", t), "time_nd": t,
            "radius": None if r is None else un.to("length", r), "radius_nd": r,
        }
    return out


def approach_lines(approach, un, system=None):
    """Text line of the minimum distances to the primaries."""
    parts = []
    for which in ("primary", "secondary"):
        name = which if system is None else getattr(system, which)
        d = getattr(approach, f"distance_{which}")
        parts.append(f"{name} {un.to('length', d):.9g}{un.label('length')}")
    return "minimum distance to " + ", ".join(parts)


#: Trajectory CSV columns, planar and spatial.
TRAJECTORY_COLUMNS = {4: ("t", "x", "y", "vx", "vy"), 6: ("t", "x", "y", "z", "vx", "vy", "vz")}


def trajectory_csv(title, command, parameters, times, states, un, frame, system=None):
    """CSV text of a trajectory: ``#`` provenance lines (frame, units, scales, columns), then
    one row per sample ``t, x, y, vx, vy`` (or ``t, x, y, z, vx, vy, vz``) in ``un`` units and
    ``frame``."""
    from ..plumbing.files import provenance_header
    from ..plumbing.results import csv_text

    lab = units.unit_labels(un.name)
    extra = [f"frame: {frame.describe(system)}",
             f"units: {un.name} (length {lab['length']}, time {lab['time']}, velocity "
             f"{lab['velocity']})"]
    if un.system is not None:
        extra.append(f"scales: length unit L = {un.system.length_km!r} km, time unit "
                     f"T = {un.system.time_s!r} s ({un.system.name}, see 'orbits systems')")
    states = np.asarray(states, float)
    columns = TRAJECTORY_COLUMNS[states.shape[-1]]
    half = (len(columns) - 1) // 2
    extra.append(f"columns: t time since the initial state; {', '.join(columns[1:1 + half])} "
                 f"position; {', '.join(columns[1 + half:])} velocity (relative to the frame's "
                 "axes)")
    rows = np.column_stack([np.asarray(times, float), states])
    return csv_text(provenance_header(title, command, parameters, extra), columns, rows)


def command_text(name, args):
    """An ``orbits NAME ...`` command line equivalent to the parsed ``args``."""
    parts = ["orbits", name]
    for key, val in vars(args).items():
        if key in ("command", "run") or val is None or val is False:
            continue
        flag = "--" + key.replace("_", "-")
        if val is True:
            parts.append(flag)
        elif isinstance(val, (list, tuple)):
            parts.append(f"{flag} " + " ".join(repr(v) for v in val))
        elif isinstance(val, float):
            parts.append(f"{flag} {val!r}")
        else:
            parts.append(f"{flag} {val}")
    return " ".join(parts)


def check_csv_needs_samples(args):
    """``--csv`` writes the sampled trajectory, so it needs ``--samples``."""
    if getattr(args, "csv", None) is not None and not getattr(args, "samples", None):
        raise InputError("--csv writes the sampled trajectory: add --samples N")
