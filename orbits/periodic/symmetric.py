"""Differential correction of z-symmetric periodic orbits of the spatial CR3BP (vertical family).

The flow and its 6x6 STM come from :func:`orbits.integrate.propagate_stm` (Taylor method at the
package's default tolerance).

With ``S X(t + T/2) = X(t)`` the flow commutes with S (``phi_t(S X) = S phi_t(X)``), so
``D phi_{T/2}(S X0) = S Phi(T/2) S`` and the monodromy is ``M = (S Phi(T/2))^2``: a
half-period integration gives the full stability (:func:`symmetric_monodromy`).  The
continuation's symmetric corrector is :func:`orbits.periodic.spatial.newton_spatial` with
``symmetric=True``.
"""

from dataclasses import dataclass
import math

import numpy as np

from ..model import cr3bp
from ..integrate import propagate, propagate_stm
from ..plumbing.checks import check_integer, check_number, check_positive
from ..plumbing.errors import NumericalFailure
from ..plumbing.results import Result
from ..model.spatial import acceleration, check_spatial_states, l4_state

from .spatial import Z_REFLECTION  # S X(t + T/2) = X(t) on the vertical family

#: Reflection in the xz-plane with time reversal, (x, y, z, vx, vy, vz, t) ->
#: (x, -y, z, -vx, vy, -vz, -t): maps L4 to L5 (see :func:`image_distance`).
XZ_REFLECTION = np.diag([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
#: Rotation by pi about the x-axis with time reversal (the composition of the two above),
#: (x, -y, -z, -vx, vy, vz, -t): also maps L4 to L5.
X_AXIS_REFLECTION = Z_REFLECTION @ XZ_REFLECTION
#: The three symmetries of the CR3BP by name: matrix on states.
SYMMETRIES = {"z": Z_REFLECTION, "xz-plane": XZ_REFLECTION, "x-axis": X_AXIS_REFLECTION}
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
class SymmetricOrbit(Result):
    """A z-symmetric periodic orbit from :func:`correct_symmetric`.

    Attributes
    ----------
    state : ndarray (6,)
        Synodic state at t = 0, where vz = 0 (an extremum of z).
    period : float
        Synodic time units.
    jacobi_constant : float
    half_period_error : float
        ``|X(T/2) - S X(0)| / |X(0) - L4|`` at the solution (S: z -> -z).
    iterations : int
    """

    state: np.ndarray
    period: float
    jacobi_constant: float
    half_period_error: float
    iterations: int


def correct_symmetric(state, period, mass_ratio, jacobi_constant=None, tolerance=1e-10,
                      max_iterations=12):
    """Differential correction of a periodic orbit with ``S X(t + T/2) = X(t)``, S: z -> -z.

    The vertical family has this symmetry (odd harmonics in z, even in-plane); there is no
    reversing (time-reversal) symmetry about L4, because the xz-plane reflection maps L4 to
    L5.  Unknowns X(0) and T; equations ``X(T/2) - S X(0) = 0`` (6, one redundant by the Jacobi
    integral), ``vz(0) = 0`` (phase) and ``C(X(0)) = jacobi_constant``, solved by Gauss-Newton
    with the STM over half a period.  Propagation failures (a collision guard, too many
    steps) propagate as NumericalFailure.

    Parameters
    ----------
    state : array_like (6,)
        Initial guess (synodic).
    period : float
        Guess of the period (> 0).
    mass_ratio : float
    jacobi_constant : float, optional
        C to hold fixed; default that of ``state``.
    tolerance : float
        Stop when the residual (half-period mismatch, vz(0), C - jacobi_constant) relative to
        ``|X(0) - L4|`` is below it (>= 1e-13, about the propagation floor).
    max_iterations : int

    Returns
    -------
    SymmetricOrbit

    Raises
    ------
    NumericalFailure
        No convergence within ``max_iterations``.
    """
    mu = cr3bp.check_mass_ratio(mass_ratio)
    x0 = check_spatial_states(state).reshape(6).copy()
    t = check_positive("period", period)
    c_target = (float(_jacobi(x0, mu)) if jacobi_constant is None
                else check_number("jacobi_constant", jacobi_constant))
    tolerance = check_number("tolerance", tolerance, low=1e-13, high=1e-3)
    max_iterations = check_integer("max_iterations", max_iterations)
    l4 = l4_state(mu)
    err = math.inf
    for it in range(1, max_iterations + 1):
        run = propagate_stm(x0, 0.5 * t, mu)
        end, phi = run.state, run.stm
        half = end - Z_REFLECTION @ x0
        res = np.concatenate([half, [x0[5], _jacobi(x0, mu) - c_target]])
        scale = np.linalg.norm(x0 - l4)
        err = np.linalg.norm(half) / scale
        if np.linalg.norm(res) / scale < tolerance:
            return SymmetricOrbit(x0, t, float(_jacobi(x0, mu)), float(err), it)
        grad_c = _jacobi_gradient(x0, mu)
        jac = np.zeros((8, 7))
        jac[:6, :6] = phi - Z_REFLECTION
        jac[:6, 6] = 0.5 * acceleration(end, mu)
        jac[6, 5] = 1.0
        jac[7, :6] = grad_c
        step = np.linalg.lstsq(jac, -res, rcond=None)[0]
        x0, t = x0 + step[:6], t + step[6]
    raise NumericalFailure(f"symmetric correction did not converge in {max_iterations} "
                           f"iterations (half-period error {err:.2e})", state=x0, period=t,
                           error=err)


def _jacobi(state, mu):
    """C of one state (no validation)."""
    x, y, z = state[:3]
    r1 = math.sqrt((x + mu) ** 2 + y * y + z * z)
    r2 = math.sqrt((x - 1.0 + mu) ** 2 + y * y + z * z)
    return x * x + y * y + 2.0 * (1.0 - mu) / r1 + 2.0 * mu / r2 - state[3:] @ state[3:]


def _jacobi_gradient(state, mu):
    """dC/dX = (2 Omega_x, 2 Omega_y, 2 Omega_z, -2 v)."""
    acc = acceleration(state, mu)[3:]
    omega_grad = acc - np.array([2.0 * state[4], -2.0 * state[3], 0.0])
    return np.concatenate([2.0 * omega_grad, -2.0 * state[3:]])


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
        from ..plumbing.errors import InputError
        raise InputError(f"symmetry must be one of {sorted(SYMMETRIES)}, got {symmetry!r}")
    x0 = np.asarray(state, dtype=float)
    return orbit_distance(SYMMETRIES[symmetry] @ x0, period, x0, period, mass_ratio,
                          trajectory=trajectory,
                          scale=float(np.linalg.norm(x0 - l4_state(mass_ratio))))


def mirror_orbit(state, period):
    """Initial state and period of the image of an orbit under the xz-plane reflection with
    time reversal (L4 <-> L5): ``(XZ_REFLECTION @ state, period)``."""
    return XZ_REFLECTION @ np.asarray(state, dtype=float), float(period)
