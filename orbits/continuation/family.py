"""The results of a family continuation: :class:`FamilyMember`, :class:`Family` (with the
result protocol: ``to_dict()``, ``plot(ax=None)``, ``csv_text()``) and the family CSV.

Synodic barycentric frame, nondimensional (see :mod:`orbits.model.cr3bp`): states (x, y, vx, vy),
L4 at (1/2 - mu, sqrt(3)/2), times in synodic units (2 pi per revolution of the primaries).
"""

from dataclasses import dataclass, field

import numpy as np

from ..model import cr3bp
from ..plumbing import files
from ..plumbing.results import Result, csv_text, jsonable

#: Samples per orbit for the maximum distance from L4.
DISTANCE_SAMPLES = 401
#: Points per drawn orbit in :meth:`Family.plot`.
PLOT_SAMPLES = 400

#: Columns of the family CSV, one row per member.
CSV_COLUMNS = ("index", "x", "y", "vx", "vy", "period", "jacobi_constant", "max_distance",
               "closure_error", "stability_index", "rotation_number",
               "eig1_re", "eig1_im", "eig2_re", "eig2_im", "eig3_re", "eig3_im", "eig4_re",
               "eig4_im", "iterations", "arclength", "min_distance_primary",
               "min_distance_secondary")


def _sampled_orbit(state, period, mass_ratio, samples, rtol, atol):
    """(times, states) of one period sampled ``samples`` times, both ends included."""
    from .. import integrate

    times = np.linspace(0.0, period, samples)
    traj = np.asarray(integrate.propagate(state, period, mass_ratio, rtol=rtol, atol=atol,
                                          times=times).trajectory)
    return times, traj


def max_distance_from_l4(state, period, mass_ratio, samples=DISTANCE_SAMPLES, rtol=1e-12,
                         atol=1e-12):
    """Maximum synodic-plane distance from L4 along one period (sampled ``samples`` times,
    both ends included), nondimensional."""
    _, traj = _sampled_orbit(state, period, mass_ratio, samples, rtol, atol)
    return float(np.max(np.linalg.norm(traj[:, :2] - cr3bp.l4_position(mass_ratio), axis=1)))


def orbit_distances(state, period, mass_ratio, samples=DISTANCE_SAMPLES, rtol=1e-12,
                    atol=1e-12):
    """(max distance from L4, min distance from the primary, min distance from the secondary)
    along one period of a planar orbit, nondimensional, from one integration.

    The maximum is over the ``samples`` samples (as :func:`max_distance_from_l4`); the minima
    are refined between samples on the cubic Hermite interpolant of the sampled states
    (:func:`orbits.model.systems.closest_approach`), the distances to the body centres at
    (-mu, 0) and (1 - mu, 0).
    """
    from ..model.systems import closest_approach

    times, traj = _sampled_orbit(state, period, mass_ratio, samples, rtol, atol)
    far = float(np.max(np.linalg.norm(traj[:, :2] - cr3bp.l4_position(mass_ratio), axis=1)))
    near = closest_approach(traj, mass_ratio, times=times)
    return far, near.distance_primary, near.distance_secondary


@dataclass(frozen=True)
class FamilyMember(Result):
    """One corrected member of a family (synodic barycentric frame, nondimensional).

    Attributes
    ----------
    state : ndarray (4,)
        Initial state (x, y, vx, vy).
    period : float
        Period (synodic time units).
    jacobi_constant : float
    max_distance : float
        Maximum distance of the orbit from L4 in the synodic plane (from 401 samples per period).
    closure_error : float
        ``|X(T) - X0| / |X0 - X_L4|``.
    monodromy_eigenvalues : ndarray (4,) complex
        Ordered by distance from 1 (trivial pair first).
    stability_index : float
        ``nu = (trace M - 2) / 2``; stable for ``|nu| < 1``.
    rotation_number : float
        ``theta / 2 pi`` of the nontrivial pair ``exp(+-i theta)`` in [0, 1/2]; NaN off the unit
        circle.
    iterations : int
        Gauss-Newton updates of this member's correction.
    arclength : float
        Pseudo-arclength from the first member in (X0, T) space.
    min_distance_primary, min_distance_secondary : float
        Minimum distance of the orbit from the centre of the primary (at (-mu, 0)) and of the
        secondary (at (1 - mu, 0)) over one period (the 401 samples refined between samples,
        see :func:`orbit_distances`).
    """

    state: np.ndarray
    period: float
    jacobi_constant: float
    max_distance: float
    closure_error: float
    monodromy_eigenvalues: np.ndarray
    stability_index: float
    rotation_number: float
    iterations: int
    arclength: float
    min_distance_primary: float
    min_distance_secondary: float

    @classmethod
    def from_orbit(cls, orbit, arclength, rtol=1e-12, atol=1e-12):
        """The member of a corrected :class:`orbits.periodic.PeriodicOrbit` (its distances
        from L4 and the primaries from one integration with ``rtol``, ``atol``)."""
        st = orbit.stability
        far, near1, near2 = orbit_distances(orbit.state, orbit.period, orbit.mass_ratio,
                                            rtol=rtol, atol=atol)
        return cls(
            state=orbit.state, period=orbit.period, jacobi_constant=orbit.jacobi_constant,
            max_distance=far, min_distance_primary=near1, min_distance_secondary=near2,
            closure_error=orbit.closure_error, monodromy_eigenvalues=orbit.monodromy_eigenvalues,
            stability_index=st.index, rotation_number=st.rotation_number,
            iterations=orbit.iterations, arclength=arclength)

    def to_dict(self):
        """The member as JSON data (the keys of ``orbits family --json``; eigenvalues as
        ``[re, im]``, a NaN rotation number as ``None``)."""
        return jsonable({
            "state": self.state, "period": self.period,
            "jacobi_constant": self.jacobi_constant, "max_distance": self.max_distance,
            "closure_error": self.closure_error, "stability_index": self.stability_index,
            "rotation_number": self.rotation_number,
            "monodromy_eigenvalues": self.monodromy_eigenvalues, "iterations": self.iterations,
            "min_distance_primary": self.min_distance_primary,
            "min_distance_secondary": self.min_distance_secondary,
        })

    def csv_row(self, index):
        """The member's CSV row (values in :data:`CSV_COLUMNS` order)."""
        eig = [part for value in self.monodromy_eigenvalues for part in (value.real, value.imag)]
        return [index, *(float(v) for v in self.state), self.period, self.jacobi_constant,
                self.max_distance, self.closure_error, self.stability_index,
                self.rotation_number, *(float(v) for v in eig), int(self.iterations),
                float(self.arclength), self.min_distance_primary, self.min_distance_secondary]


@dataclass(frozen=True)
class Family(Result):
    """A family of periodic orbits followed from near L4.

    Attributes
    ----------
    mass_ratio : float
    family : {'long', 'short'}
    members : tuple of FamilyMember
        In continuation order; with a bifurcation or resonance stop the last member is the
        located crossing.
    stop_kind : str
        One of :data:`orbits.continuation.STOP_KINDS`.
    stop_reason : str
        A sentence saying why the continuation ended.
    resonance : tuple (p, q) or None
        For ``stop_kind`` 'bifurcation' or 'resonance', the crossed ``theta / 2 pi = p / q``
        (``(0, 1)`` for the multiplier +1, ``(1, 2)`` for -1).
    parameters : dict
        The continuation parameters (for provenance).
    warnings : tuple of str
        What went wrong on the way (also issued as
        :class:`orbits.plumbing.errors.ContinuationWarning`): a 'failure' stop.
    stop_event : str
        The ending, machine-readable (:data:`orbits.continuation.events.EVENTS`): 'fold',
        'pitchfork', 'branch-point', 'period-doubling', 'resonance p/q', 'max-distance',
        'count', 'failure'.
    """

    mass_ratio: float
    family: str
    members: tuple
    stop_kind: str
    stop_reason: str
    resonance: tuple = None
    parameters: dict = field(default_factory=dict)
    warnings: tuple = ()
    stop_event: str = ""

    @property
    def states(self):
        """Initial states, shape (n, 4)."""
        return np.array([m.state for m in self.members])

    @property
    def periods(self):
        return np.array([m.period for m in self.members])

    @property
    def jacobi_constants(self):
        return np.array([m.jacobi_constant for m in self.members])

    @property
    def max_distances(self):
        return np.array([m.max_distance for m in self.members])

    @property
    def stability_indices(self):
        return np.array([m.stability_index for m in self.members])

    @property
    def rotation_numbers(self):
        return np.array([m.rotation_number for m in self.members])

    def to_dict(self):
        """JSON data: mass_ratio, family, count, stop_kind, stop_event, stop_reason, resonance
        ([p, q] or None) and members (see :meth:`FamilyMember.to_dict`)."""
        return {
            "mass_ratio": float(self.mass_ratio),
            "family": self.family,
            "count": len(self.members),
            "stop_kind": self.stop_kind,
            "stop_event": self.stop_event,
            "stop_reason": self.stop_reason,
            "resonance": list(self.resonance) if self.resonance else None,
            "members": [m.to_dict() for m in self.members],
        }

    def csv_text(self, command=None):
        """The CSV text: see :func:`family_csv_text`."""
        return family_csv_text(self, command)

    def plot(self, ax=None, samples=PLOT_SAMPLES):
        """Draw the family: the members in the synodic plane around L4, and the period
        against the Jacobi constant (the last member marked with the stop kind).

        Parameters
        ----------
        ax : pair of matplotlib Axes, optional
            (orbits, period-Jacobi) panels; default a new figure with two panels side by side.
        samples : int
            Points per drawn orbit (each member is integrated over one period).

        Returns
        -------
        ndarray of 2 Axes
        """
        from .. import integrate
        from ..plumbing.figures import new_axes

        if ax is None:
            axes = new_axes(2, figsize=(11.0, 5.0))
        else:
            axes = np.asarray(ax, dtype=object).ravel()
            if axes.size != 2:
                from ..plumbing.errors import InputError
                raise InputError(f"ax must be a pair of Axes (orbits, period against Jacobi "
                                 f"constant), got {axes.size}")
        ax_orb, ax_tc = axes
        mu = self.mass_ratio
        n = len(self.members)
        for k, member in enumerate(self.members):
            shade = k / max(n - 1, 1)  # blue (first) to red (last)
            times = np.linspace(0.0, member.period, samples)
            traj = np.asarray(integrate.propagate(member.state, member.period, mu,
                                                  times=times).trajectory)
            ax_orb.plot(traj[:, 0], traj[:, 1], color=(0.1 + 0.8 * shade, 0.2, 0.9 - 0.8 * shade),
                        lw=0.8)
        ax_orb.plot(*cr3bp.l4_position(mu), "k+", ms=10, label="L4")
        ax_orb.plot(-mu, 0.0, "o", color="tab:blue", ms=6, label="primary")
        ax_orb.plot(1.0 - mu, 0.0, "o", color="tab:gray", ms=4, label="secondary")
        ax_orb.set_aspect("equal", adjustable="datalim")
        ax_orb.set_xlabel("x (synodic)")
        ax_orb.set_ylabel("y (synodic)")
        ax_orb.set_title(f"{self.family}-period family about L4, mu = {mu:.6g}")
        ax_orb.legend(loc="best", fontsize=8)

        ax_tc.plot(self.jacobi_constants, self.periods, ".-", color="tab:blue")
        ax_tc.plot(self.jacobi_constants[-1], self.periods[-1], "o", mfc="none",
                   color="tab:red", label=f"stop: {self.stop_kind}")
        ax_tc.set_xlabel("Jacobi constant C")
        ax_tc.set_ylabel("period T (synodic time units)")
        ax_tc.set_title("period against Jacobi constant")
        ax_tc.legend(loc="best", fontsize=8)
        if ax is None:
            ax_orb.figure.tight_layout()
        return axes


def family_csv_text(family, command=None, extra=()):
    """The CSV text of a family: ``#`` provenance lines, the column line, one line per member.

    Parameters
    ----------
    family : Family
    command : str, optional
        The command line that produced the family (recorded in the header).
    extra : iterable of str, optional
        Further provenance lines (e.g. the units a command reported its JSON in).

    Returns
    -------
    str

    Columns
    -------
    :data:`CSV_COLUMNS`: index, synodic state x, y, vx, vy, period, jacobi_constant,
    max_distance (from L4), closure_error, stability_index, rotation_number, the four monodromy
    eigenvalues as real/imaginary parts, iterations, arclength, and min_distance_primary,
    min_distance_secondary (from the body centres).  Floats are written with ``repr``
    (round-trip exact).
    """
    header = files.provenance_header(
        "periodic-orbit family about L4 (orbits.continuation)",
        command if command is not None else "orbits.continuation.follow_family",
        family.parameters,
        [f"frame: synodic barycentric, nondimensional; mass_ratio={family.mass_ratio!r}, "
         f"family={family.family}",
         f"stop: {family.stop_kind} ({family.stop_event}): {family.stop_reason}", *extra])
    rows = [member.csv_row(i) for i, member in enumerate(family.members)]
    return csv_text(header, CSV_COLUMNS, rows)


def write_family_csv(family, path, command=None):
    """Write a family to CSV atomically (see :func:`family_csv_text` for the layout).

    The text is formatted first, then written to a temporary file in the target directory and
    moved into place with ``os.replace`` (:func:`orbits.plumbing.files.atomic_write_text`), so an
    interrupted write never leaves a partial file at ``path``.

    Returns
    -------
    str
        The path written.
    """
    return files.atomic_write_text(path, family_csv_text(family, command))
