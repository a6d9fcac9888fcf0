"""Symmetries of spatial periodic orbits: how far an orbit is from its image under a symmetry
of the CR3BP, the monodromy of a z-symmetric orbit from half a period, the L5 mirror image.

The symmetries are the model's (:attr:`orbits.model.problem.CR3BP.symmetries`): ``z``
(z -> -z), and the reversing ``xz-plane`` and ``x-axis`` (with t -> -t).  With
``S X(t + T/2) = X(t)`` (S: z -> -z) the flow commutes with S (``phi_t(S X) = S phi_t(X)``),
so ``D phi_{T/2}(S X0) = S Phi(T/2) S`` and the monodromy is ``M = (S Phi(T/2))^2``
(:func:`symmetric_monodromy`).  The half-period corrections are the ``symmetry`` shootings of
:func:`orbits.periodic.correct_orbit`.
"""

from dataclasses import dataclass

import numpy as np

from ..integrate import propagate
from ..model.problem import CR3BP
from ..model.cr3bp import acceleration
from ..model.spatial import l4_state
from ..plumbing.errors import InputError
from ..plumbing.results import Result

#: The three symmetries of the spatial CR3BP by name: matrix on states.
SYMMETRIES = {name: s.matrix for name, s in CR3BP(0.0, 3).symmetries.items()}
#: S: z -> -z on states.
Z_REFLECTION = SYMMETRIES["z"]
#: Reflection in the xz-plane with time reversal, (x, y, z, vx, vy, vz, t) ->
#: (x, -y, z, -vx, vy, -vz, -t): maps L4 to L5 (see :func:`image_distance`).
XZ_REFLECTION = SYMMETRIES["xz-plane"]
#: Samples per period for the first guess of the phase in :func:`orbit_distance`.
PHASE_SAMPLES = 400


def symmetric_monodromy(half_period_stm):
    """The monodromy ``(S Phi(T/2))^2`` of a z-symmetric orbit from its half-period STM."""
    half = Z_REFLECTION @ np.asarray(half_period_stm, dtype=float)
    return half @ half


def symmetry_error(state, period, mass_ratio):
    """``|X(T/2) - S X(0)| / |X(0) - L4|``: how far an orbit is from the z-symmetry (0 for the
    vertical family, not for an orbit that breaks it)."""
    x0 = np.asarray(state, dtype=float)
    end = propagate(x0, 0.5 * period, mass_ratio).state
    return float(np.linalg.norm(end - Z_REFLECTION @ x0)
                 / np.linalg.norm(x0 - l4_state(mass_ratio)))


@dataclass(frozen=True)
class OrbitMatch(Result):
    """How far a state is from the closed curve of a periodic orbit (up to a phase shift).

    Attributes
    ----------
    distance : float
        ``min_t |X_b(t) - X_a| / |X_a - L4|`` (6-state norm, synodic).
    phase : float
        The minimising t (synodic time, in [0, T_b)).
    period_difference : float
        ``|T_a - T_b| / T_a``.
    defect : ndarray (6,)
        ``X_b(t) - X_a`` at the minimum, over ``|X_a - L4|``: its sign flips when a family
        passes through the other orbit (a signed form of ``distance``).
    """

    distance: float
    phase: float
    period_difference: float
    defect: np.ndarray

    @property
    def error(self):
        """``max(distance, period_difference)``: below a tolerance the orbits are one."""
        return max(self.distance, self.period_difference)


def orbit_distance(state_a, period_a, state_b, period_b, mass_ratio, samples=PHASE_SAMPLES,
                   trajectory=None, scale=None):
    """Distance of the state ``state_a`` from the closed curve of orbit b, and the periods.

    Orbit b is sampled at ``samples`` equally spaced times over its period (or ``trajectory``
    is those samples, already computed); from the nearest sample the phase is refined by
    Gauss-Newton on ``d/dt |X_b(t) - X_a|^2 = 2 f . (X_b(t) - X_a) = 0`` (f the field) with
    short propagations from that sample.  Two periodic orbits are one orbit when this distance
    and the period difference vanish.  Distances are relative to ``scale`` (default
    ``|X_a - L4|``).

    Returns
    -------
    OrbitMatch
    """
    mu = mass_ratio
    a, b = np.asarray(state_a, dtype=float), np.asarray(state_b, dtype=float)
    if trajectory is None:
        times = np.linspace(0.0, period_b, samples, endpoint=False)
        trajectory = propagate(b, period_b, mu, times=times).trajectory
    samples = len(trajectory)
    k = int(np.argmin(np.linalg.norm(trajectory - a, axis=1)))
    base, dt = trajectory[k], 0.0
    x = base
    for _ in range(10):
        f = acceleration(x, mu)
        change = -f @ (x - a) / (f @ f)
        dt += change
        x = propagate(base, dt, mu).state if dt else base
        if abs(change) < 1e-13 * max(1.0, period_b):
            break
    scale = np.linalg.norm(a - l4_state(mu)) if scale is None else scale
    phase = (k * period_b / samples + dt) % period_b
    return OrbitMatch(float(np.linalg.norm(x - a) / scale), float(phase),
                      abs(period_a - period_b) / period_a, (x - a) / scale)


def image_distance(state, period, mass_ratio, symmetry, trajectory=None):
    """:func:`orbit_distance` between an orbit and its image under a symmetry of the CR3BP.

    The symmetries (from the equations of motion: Omega is even in y and in z)::

        z:        (x, y, z, vx, vy, vz, t) -> (x, y, -z, vx, vy, -vz, t)
        xz-plane: (x, y, z, vx, vy, vz, t) -> (x, -y, z, -vx, vy, -vz, -t)
        x-axis:   (x, y, z, vx, vy, vz, t) -> (x, -y, -z, -vx, vy, vz, -t)   (their product)

    The image of the solution X(t) under G (with time reversal for the last two) is G X(+-t),
    the closed curve G(orbit) with the same period.  G is an involutive isometry, so the
    distance of X(0) from G(orbit) is that of G X(0) from the orbit itself: one propagation
    of the orbit (or its samples ``trajectory``, :data:`PHASE_SAMPLES` over a period) serves
    every symmetry.  The orbit has the symmetry iff the distance is 0: for 'z' the vertical
    family (``S X(t + T/2) = X(t)``) and every planar orbit; for 'xz-plane' an orbit crossing
    y = 0 perpendicularly (vx = vz = 0 there); for 'x-axis' one crossing the x-axis with
    vx = 0.  The last two map a neighbourhood of L4 to one of L5.

    Parameters
    ----------
    state, period : initial synodic state (6,) and period of a periodic orbit.
    mass_ratio : float
    symmetry : {'z', 'xz-plane', 'x-axis'}
    trajectory : ndarray (m, 6), optional
        The orbit sampled at ``m`` equally spaced times over [0, period).

    Returns
    -------
    OrbitMatch
    """
    if symmetry not in SYMMETRIES:
        raise InputError(f"symmetry must be one of {sorted(SYMMETRIES)}, got {symmetry!r}")
    x0 = np.asarray(state, dtype=float)
    return orbit_distance(SYMMETRIES[symmetry] @ x0, period, x0, period, mass_ratio,
                          trajectory=trajectory,
                          scale=float(np.linalg.norm(x0 - l4_state(mass_ratio))))


def mirror_orbit(state, period):
    """Initial state and period of the image of an orbit under the xz-plane reflection with
    time reversal (L4 <-> L5): ``(XZ_REFLECTION @ state, period)``."""
    return XZ_REFLECTION @ np.asarray(state, dtype=float), float(period)
