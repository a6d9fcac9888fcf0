"""The results of a family continuation, one schema for planar and spatial runs:
:class:`Member`, :class:`Bifurcation`, :class:`Family` (``to_dict()``, ``plot(ax=None)``,
``csv_text()``), and the CSV in the layout of JPL's three-body periodic-orbit catalogue.

Synodic barycentric frame, nondimensional (see :mod:`orbits.model.spatial`): states (x, y, z,
vx, vy, vz) (a planar family has z = vz = 0), L4 at (1/2 - mu, sqrt(3)/2, 0), times in synodic
units.

CSV layout
----------
JPL's catalogue (``ssd-api.jpl.nasa.gov/periodic_orbits.api``) lists per orbit
``x, y, z, vx, vy, vz, jacobi, period, stability``; here ``stability_index_1/2`` are the two
nontrivial indices ``nu = (l + 1/l) / 2`` (JPL reports one stability number, the largest
``(|l| + 1/|l|) / 2``; both are given here, with the in-plane/out-of-plane labels where defined),
followed by this package's diagnostics.  Bifurcations are a second table
(:func:`bifurcations_csv_text`).
"""

from dataclasses import dataclass, field
import math

import numpy as np

from .. import integrate
from ..model import spatial
from ..periodic.shooting import symmetric_of
from ..plumbing import files
from ..plumbing.results import Result, csv_text, jsonable
from .events import event_of

#: Samples per orbit for the distances and the z amplitude.
SAMPLES = 401

#: Columns of the family CSV (one row per member) and keys of a member's JSON, the same for
#: every family: JPL's layout first, then this package's diagnostics.
CSV_COLUMNS = ("x", "y", "z", "vx", "vy", "vz", "jacobi_constant", "period",
               "stability_index_1", "stability_index_2", "complex_quadruplet",
               "in_plane_index", "out_of_plane_index", "z_amplitude", "max_distance",
               "closure_error", "symmetric", "iterations", "arclength",
               "min_distance_primary", "min_distance_secondary")
BIFURCATION_COLUMNS = ("member", "kind", "p", "q", "component", "stability_index",
                       "arclength", "bracket", "x", "y", "z", "vx", "vy", "vz",
                       "jacobi_constant", "period", "z_amplitude",
                       *(f"tangent_{k}" for k in range(7)), "symmetric", "event")


def symmetry_label(symmetric):
    """The ``symmetric`` CSV field: True/False (z -> -z half-period symmetry or none), or the
    name of a reversing symmetry ('xz-plane', 'x-axis')."""
    return symmetric if isinstance(symmetric, str) else bool(symmetric)


def orbit_geometry(state, period, mass_ratio):
    """(z amplitude max |z|, max distance from L4, min distance from the primary, min distance
    from the secondary) over one period, from one
    integration sampled :data:`SAMPLES` times; the minima are refined between samples on the
    cubic Hermite interpolant of the states (:func:`orbits.model.systems.closest_approach`)."""
    from ..model.systems import closest_approach

    times = np.linspace(0.0, period, SAMPLES)
    traj = np.asarray(integrate.propagate(state, period, mass_ratio, times=times).trajectory)
    pos = traj[:, :3]
    l4 = spatial.l4_state(mass_ratio)[:3]
    near = closest_approach(traj, mass_ratio, times=times)
    d1, d2 = near.distance_primary, near.distance_secondary
    return (float(np.max(np.abs(pos[:, 2]))), float(np.max(np.linalg.norm(pos - l4, axis=1))),
            d1, d2)


@dataclass(frozen=True)
class Member(Result):
    """One member of a family, planar or spatial (synodic, nondimensional; a planar member has
    z = vz = 0).

    Attributes
    ----------
    state : ndarray (6,)
        (x, y, z, vx, vy, vz).
    period, jacobi_constant : float
    indices : ndarray (2,)
        The nontrivial stability indices ``nu = (l + 1/l) / 2``, ascending (real parts if
        ``complex_quadruplet``).
    complex_quadruplet : bool
    in_plane_index, out_of_plane_index : float
        Labelled indices (NaN where the split is not defined, see
        :func:`orbits.periodic.spatial_stability.spatial_stability`); for a planar orbit the
        in-plane index is ``(trace M_xy - 2) / 2`` of the 4x4 in-plane block, the index of a
        planar continuation, and the out-of-plane one that of the (z, vz) block.
    z_amplitude, max_distance : float
        ``max |z|`` and the largest distance from L4 (over :data:`SAMPLES` samples).
    closure_error : float
        ``|X(T) - X0| / |X0 - X_L4|`` over the full period.
    symmetric : bool or str
        Corrected with the half-period z-symmetry, or the name of the reversing symmetry it
        was corrected with ('xz-plane', 'x-axis').
    iterations : int
    arclength : float
        From the first member, in (X0, T).
    min_distance_primary, min_distance_secondary : float
        The smallest distance from the centre of the primary (-mu, 0, 0) and of the secondary
        (1 - mu, 0, 0) over one period (the samples refined between samples, see
        :func:`orbit_geometry`); :attr:`min_distance` is the smaller of the two.
    """

    state: np.ndarray
    period: float
    jacobi_constant: float
    indices: np.ndarray
    complex_quadruplet: bool
    in_plane_index: float
    out_of_plane_index: float
    z_amplitude: float
    max_distance: float
    closure_error: float
    symmetric: bool
    iterations: int
    arclength: float
    min_distance_primary: float
    min_distance_secondary: float

    @classmethod
    def from_orbit(cls, orbit, arclength):
        """The member of a corrected 6-state :class:`orbits.periodic.PeriodicOrbit`."""
        st = orbit.stability
        z_amplitude, far, near1, near2 = orbit_geometry(orbit.state, orbit.period,
                                                        orbit.mass_ratio)
        return cls(orbit.state, orbit.period, orbit.jacobi_constant, st.indices,
                   st.complex_quadruplet, st.in_plane_index, st.out_of_plane_index,
                   z_amplitude, far, orbit.closure_error, symmetric_of(orbit.shooting),
                   orbit.iterations, arclength, near1, near2)

    @property
    def min_distance(self):
        """The smallest distance from either primary's centre."""
        return min(self.min_distance_primary, self.min_distance_secondary)

    @property
    def rotation_number(self):
        """``theta / 2 pi`` in [0, 1/2] of the in-plane pair ``exp(+-i theta)``
        (``cos theta`` = the in-plane index); NaN off the unit circle or where the in-plane
        index is not defined."""
        nu = self.in_plane_index
        return math.acos(nu) / (2.0 * math.pi) if abs(nu) <= 1.0 else math.nan

    def to_dict(self):
        """JSON data: the keys :data:`CSV_COLUMNS` (the same for every family)."""
        return jsonable(dict(zip(CSV_COLUMNS, self.csv_row())))

    @classmethod
    def from_dict(cls, data):
        """The member of :meth:`to_dict`'s data (a NaN index came back as None)."""
        def number(key):
            value = data[key]
            return math.nan if value is None else float(value)

        return cls(np.array([number(k) for k in CSV_COLUMNS[:6]]), number("period"),
                   number("jacobi_constant"),
                   np.array([number("stability_index_1"), number("stability_index_2")]),
                   bool(data["complex_quadruplet"]), number("in_plane_index"),
                   number("out_of_plane_index"), number("z_amplitude"), number("max_distance"),
                   number("closure_error"), data["symmetric"], int(data["iterations"]),
                   number("arclength"), number("min_distance_primary"),
                   number("min_distance_secondary"))

    def csv_row(self):
        # the order of CSV_COLUMNS: state, jacobi_constant, period, ...
        return [*map(float, self.state), self.jacobi_constant, self.period,
                *map(float, self.indices), bool(self.complex_quadruplet), self.in_plane_index,
                self.out_of_plane_index, self.z_amplitude, self.max_distance,
                self.closure_error, symmetry_label(self.symmetric), int(self.iterations),
                float(self.arclength), self.min_distance_primary, self.min_distance_secondary]


@dataclass(frozen=True)
class Bifurcation(Result):
    """A located crossing of a critical value by a stability index.

    Attributes
    ----------
    kind : str
        'branch point' (multiplier +1), 'period doubling' (-1) or 'resonance p/q'.
    p, q : int
        The crossed ``theta / 2 pi = p / q``.
    component : int
        Which of the (ascending) indices crossed.
    member : Member
        The located orbit.
    index_before : int
        Number of family members before it.
    bracket : float
        Final arclength bracket of the location.
    tangent : ndarray (7,)
        The family's tangent there (needed for branch switching).

    ``event`` is the kind, machine-readable (:data:`orbits.continuation.events.EVENTS`).
    """

    kind: str
    p: int
    q: int
    component: int
    member: Member
    index_before: int
    bracket: float
    tangent: np.ndarray = field(repr=False, default=None)
    orbit: object = field(repr=False, default=None, compare=False)

    @property
    def event(self):
        """'branch-point', 'pitchfork', 'fold', 'period-doubling' or 'resonance p/q'."""
        return event_of(self.kind)

    def to_dict(self):
        return jsonable({"kind": self.kind, "event": self.event, "p": self.p, "q": self.q,
                         "component": self.component, "member": self.member.to_dict(),
                         "index_before": self.index_before, "bracket": self.bracket,
                         "tangent": self.tangent})

    @classmethod
    def from_dict(cls, data):
        """The bifurcation of :meth:`to_dict`'s data (without the corrected orbit, which
        :func:`orbits.periodic.correct_orbit` rebuilds from the member's state)."""
        tangent = data.get("tangent")
        return cls(data["kind"], int(data["p"]), int(data["q"]), int(data["component"]),
                   Member.from_dict(data["member"]), int(data["index_before"]),
                   float(data["bracket"]), None if tangent is None else np.array(tangent, float))

    def csv_row(self):
        m = self.member
        return [self.index_before, self.kind, self.p, self.q, self.component,
                float(m.indices[self.component]), m.arclength, self.bracket,
                *map(float, m.state), m.jacobi_constant, m.period, m.z_amplitude,
                *map(float, self.tangent), symmetry_label(m.symmetric), self.event]


@dataclass(frozen=True)
class Family(Result):
    """A family of periodic orbits about L4 followed by pseudo-arclength continuation (planar
    families as 6-states with z = vz = 0).

    Attributes
    ----------
    mass_ratio : float
    family : str
        'long', 'short', 'vertical', 'axial' or another branch label.
    members : tuple of Member
        In continuation order; a located stop (bifurcation, turning point, reached family) is
        the last member.
    bifurcations : tuple of Bifurcation
        Located crossings, in continuation order (the family is continued through them).
    stop_kind, stop_reason : str
        One of :data:`orbits.continuation.events.STOP_KINDS` and a sentence.
    parameters : dict
    warnings : tuple of str
    reached_family : str
        With stop_kind 'reached_family': the family the branch reached (else '').
    stop_event : str
        The ending, machine-readable (:data:`orbits.continuation.events.EVENTS`).
    """

    mass_ratio: float
    family: str
    members: tuple
    bifurcations: tuple
    stop_kind: str
    stop_reason: str
    parameters: dict = field(default_factory=dict)
    warnings: tuple = ()
    reached_family: str = ""
    stop_event: str = ""

    def column(self, name):
        """Array of a member field (or property) across the family."""
        return np.array([getattr(m, name) for m in self.members])

    @property
    def resonance(self):
        """For ``stop_kind`` 'bifurcation' or 'resonance': the crossed ``theta / 2 pi = (p,
        q)`` of the located last bifurcation (``(0, 1)`` for +1, ``(1, 2)`` for -1); else
        None."""
        if self.stop_kind in ("bifurcation", "resonance") and self.bifurcations:
            return (self.bifurcations[-1].p, self.bifurcations[-1].q)
        return None

    @property
    def states(self):
        """Initial states, shape (n, 6)."""
        return self.column("state")

    @property
    def periods(self):
        return self.column("period")

    @property
    def jacobi_constants(self):
        return self.column("jacobi_constant")

    @property
    def max_distances(self):
        return self.column("max_distance")

    @property
    def rotation_numbers(self):
        """In-plane rotation numbers (see :attr:`Member.rotation_number`)."""
        return self.column("rotation_number")

    def to_dict(self):
        """JSON data, the same keys for every family: mass_ratio, family, count, stop_kind,
        stop_event, stop_reason, resonance ([p, q] or None), reached_family, members (keys
        :data:`CSV_COLUMNS`), bifurcations, warnings."""
        return jsonable({"mass_ratio": self.mass_ratio, "family": self.family,
                         "count": len(self.members), "stop_kind": self.stop_kind,
                         "stop_event": self.stop_event, "stop_reason": self.stop_reason,
                         "resonance": list(self.resonance) if self.resonance else None,
                         "reached_family": self.reached_family,
                         "members": [m.to_dict() for m in self.members],
                         "bifurcations": [b.to_dict() for b in self.bifurcations],
                         "warnings": list(self.warnings), "parameters": self.parameters})

    @classmethod
    def from_dict(cls, data):
        """The family of :meth:`to_dict`'s data: a JSON round trip gives an equal family."""
        return cls(float(data["mass_ratio"]), data["family"],
                   tuple(Member.from_dict(m) for m in data["members"]),
                   tuple(Bifurcation.from_dict(b) for b in data["bifurcations"]),
                   data["stop_kind"], data["stop_reason"], dict(data.get("parameters", {})),
                   tuple(data.get("warnings", ())), data.get("reached_family", ""),
                   data.get("stop_event", ""))

    def __post_init__(self):
        # the parameters as JSON data (lists, not tuples; None for NaN), so that they read
        # back equal
        object.__setattr__(self, "parameters", jsonable(dict(self.parameters)))

    def csv_text(self, command=None):
        return family_csv_text(self, command)

    def plot(self, ax=None, samples=300):
        """Three panels: the members (x-y and x-z projections overlaid as 3-D in an x-y panel
        and an x-z panel) and the stability indices against the Jacobi constant, bifurcation
        points marked.  Returns the array of 3 Axes."""
        from ..plumbing.figures import new_axes

        axes = new_axes(3, figsize=(15.0, 4.8)) if ax is None else \
            np.asarray(ax, dtype=object).ravel()
        if axes.size != 3:
            from ..plumbing.errors import InputError
            raise InputError(f"ax must be three Axes (x-y, x-z, indices against the Jacobi "
                             f"constant), got {axes.size}")
        ax_xy, ax_xz, ax_nu = axes
        mu = self.mass_ratio
        n = len(self.members)
        for k, m in enumerate(self.members[:: max(1, n // 40)]):
            times = np.linspace(0.0, m.period, samples)
            traj = integrate.propagate(m.state, m.period, mu, times=times).trajectory
            shade = k / max(n // max(1, n // 40) - 1, 1)
            color = (0.1 + 0.8 * min(shade, 1.0), 0.2, 0.9 - 0.8 * min(shade, 1.0))
            ax_xy.plot(traj[:, 0], traj[:, 1], color=color, lw=0.6)
            ax_xz.plot(traj[:, 0], traj[:, 2], color=color, lw=0.6)
        l4 = spatial.l4_state(mu)
        for a, j in ((ax_xy, 1), (ax_xz, 2)):
            a.plot(l4[0], l4[j], "k+", ms=10, label="L4")
            a.plot(-mu, 0.0, "o", color="tab:blue", ms=6, label="primary")
            a.plot(1.0 - mu, 0.0, "o", color="tab:gray", ms=4, label="secondary")
            a.set_xlabel("x (synodic)")
            a.set_ylabel("yz"[j - 1] + " (synodic)")
            a.set_aspect("equal", adjustable="datalim")
        ax_xy.set_title(f"{self.family} family about L4, mu = {mu:.6g}")
        ax_xy.legend(loc="best", fontsize=7)
        c = self.column("jacobi_constant")
        nu = self.column("indices")
        ax_nu.plot(c, nu[:, 0], ".-", ms=3, label="index 1")
        ax_nu.plot(c, nu[:, 1], ".-", ms=3, label="index 2")
        for b in self.bifurcations:
            ax_nu.plot(b.member.jacobi_constant, b.member.indices[b.component], "o", mfc="none",
                       color="tab:red")
            ax_nu.annotate(b.kind, (b.member.jacobi_constant, b.member.indices[b.component]),
                           fontsize=7)
        ax_nu.axhline(1.0, color="0.6", lw=0.6)
        ax_nu.axhline(-1.0, color="0.6", lw=0.6)
        ax_nu.set_xlabel("Jacobi constant C")
        ax_nu.set_ylabel("stability index nu = (l + 1/l)/2")
        ax_nu.set_title(f"stability; stop: {self.stop_kind}")
        ax_nu.legend(loc="best", fontsize=7)
        if ax is None:
            ax_xy.figure.tight_layout()
        return axes


def _header(family, command, what, extra=()):
    return files.provenance_header(
        f"{what} (orbits.continuation)",
        command if command is not None else "orbits.continuation.follow_spatial_family",
        family.parameters,
        [f"frame: synodic barycentric, nondimensional; mass_ratio={family.mass_ratio!r}, "
         f"family={family.family}",
         f"stop: {family.stop_kind} ({family.stop_event}): {family.stop_reason}",
         *extra])


def family_csv_text(family, command=None, extra=()):
    """CSV of the members: :data:`CSV_COLUMNS` (JPL layout first), floats by ``repr``;
    ``extra``: further provenance lines."""
    return csv_text(_header(family, command, "periodic-orbit family about L4", extra),
                    CSV_COLUMNS, [m.csv_row() for m in family.members])


def write_family_csv(family, path, command=None):
    """Write a family to CSV atomically (:func:`orbits.plumbing.files.atomic_write_text`: an
    interrupted write never leaves a partial file at ``path``); returns the path."""
    return files.atomic_write_text(path, family_csv_text(family, command))


def bifurcations_csv_text(families, command=None, extra=()):
    """CSV of the bifurcations of one or several families (:data:`BIFURCATION_COLUMNS` with a
    leading ``family`` column); ``extra``: further provenance lines."""
    families = [families] if isinstance(families, Family) else list(families)
    rows = [[f.family, *b.csv_row()] for f in families for b in f.bifurcations]
    header = _header(families[0], command, "bifurcations along L4 families", extra) \
        if families else []
    return csv_text(header, ("family",) + BIFURCATION_COLUMNS, rows)

