"""Verification of an approximate periodic orbit (e.g. from the series): its closure over one
period and, with a correction, its period and state errors against the true orbit.

Every state is synodic barycentric and nondimensional (see :mod:`orbits.model.cr3bp`).
"""

from dataclasses import dataclass

import numpy as np

from ..model import cr3bp, spatial
from .. import integrate
from ..integrate.limits import VERIFY_ATOL, VERIFY_RTOL
from ..plumbing import checks
from ..plumbing.errors import InputError, NumericalFailure
from ..plumbing.results import Result
from .conditions import EQUILIBRIUM_DISTANCE
from .correction import PeriodicOrbit, correct_orbit


def _state(state):
    """A planar (4) or spatial (6) state as a float array."""
    x0 = checks.check_finite("state", state)
    if x0.shape not in ((4,), (6,)):
        raise InputError("state must be four numbers (x, y, vx, vy) or six (x, y, z, vx, vy, "
                         f"vz), got shape {x0.shape}")
    return x0


def _l4_state(mu, size):
    return cr3bp.l4_state(mu) if size == 4 else spatial.l4_state(mu)


def _onto_symmetric_section(state, period, mu, rtol, atol):
    """The state where the flow from ``state`` nearest in time crosses ``vz = 0`` (the
    section of the symmetric correction): the series puts phase 0 at the maximum of the first
    harmonic of z, which its higher harmonics move slightly off that section."""
    best = None
    for sign in (1.0, -1.0):
        try:
            hit = integrate.propagate_to_event(state, mu, "vz", 0.0, max_time=sign * period / 4,
                                               rtol=rtol, atol=atol)
        except NumericalFailure:
            continue
        if best is None or abs(hit.time) < abs(best.time):
            best = hit
    return state if best is None else best.state


#: Convergence threshold of the correction behind ``verify_orbit`` (raised to the measured
#: integration noise where that is larger).
VERIFY_CORRECTION_TOL = 1e-14


def closure_error(state, period, mass_ratio, rtol=VERIFY_RTOL, atol=VERIFY_ATOL):
    """Relative closure ``|X(T) - X0| / |X0 - X_L4|`` of a state over a period.

    The displacement ``X(T) - X0`` is the integrator's own (:attr:`Propagation.displacement`,
    formed in the L4-centred frame before rounding back to barycentric coordinates), so a
    closure far below the spacing of the doubles near X0 is still resolved.

    Parameters
    ----------
    state : array_like (4,) or (6,)
        Initial state, planar (x, y, vx, vy) or spatial (x, y, z, vx, vy, vz), synodic frame,
        nondimensional.
    period : float
        Integration time T > 0 (synodic time units).
    mass_ratio : float
        0 < mu <= 1/2.
    rtol, atol : float
        Integrator tolerances (:func:`orbits.integrate.propagate`).

    Returns
    -------
    float
        The closure relative to the distance from L4 (the state-space norm of
        ``X0 - X_L4``).
    """
    mu = cr3bp.check_mass_ratio(mass_ratio)
    x0 = _state(state)
    t = checks.check_positive("period", period)
    amplitude = np.linalg.norm(x0 - _l4_state(mu, len(x0)))
    if amplitude < EQUILIBRIUM_DISTANCE:
        raise InputError(f"state must differ from L4 by more than {EQUILIBRIUM_DISTANCE:g} "
                         f"(relative closure is undefined at the equilibrium), got {amplitude:.3g}")
    move = integrate.propagate(x0, t, mu, rtol=rtol, atol=atol).displacement
    return float(np.linalg.norm(move) / amplitude)


@dataclass(frozen=True)
class Verification(Result):
    """How well an approximate orbit (e.g. from the series) matches the true one.

    Attributes
    ----------
    closure_error : float
        Relative closure ``|X(T) - X0| / |X0 - X_L4|`` of the approximate state over its period.
    period_error : float or None
        Relative period error ``(T_approx - T_true) / T_true`` against the true orbit at the
        same Jacobi constant through the same Poincare section; None without correction.
    state_error : float or None
        Relative state error ``|X_approx - X_true| / |X_true - X_L4|`` on that section (the
        same scaling as the closure error); None without correction.
    true_orbit : PeriodicOrbit or None
    """

    closure_error: float
    period_error: float = None
    state_error: float = None
    true_orbit: PeriodicOrbit = None


def verify_orbit(state, period, mass_ratio, correct=False, rtol=VERIFY_RTOL, atol=VERIFY_ATOL):
    """Closure of an approximate periodic orbit and, with ``correct``, its error against the
    true orbit at the same Jacobi constant.

    A planar state is corrected by :func:`orbits.periodic.correct_orbit` (phase section through
    ``state``); a spatial one, an orbit of the vertical family, by the symmetric half-period
    correction :func:`orbits.periodic.symmetric.correct_symmetric` (section ``vz = 0``, where
    the series puts phase 0).

    Raises
    ------
    NumericalFailure
        If the integration or the correction fails.
    """
    closure = closure_error(state, period, mass_ratio, rtol=rtol, atol=atol)
    if not correct:
        return Verification(closure)
    x0 = _state(state)
    if len(x0) == 4:
        true = correct_orbit(x0, period, mass_ratio, fix="jacobi", tol=VERIFY_CORRECTION_TOL,
                             rtol=rtol, atol=atol, min_iterations=2)
    else:
        from .symmetric import correct_symmetric

        # the floor tolerance: a guess good to 1e-11 still differs from the true orbit
        true = correct_symmetric(x0, period, mass_ratio, tolerance=1e-13)
        x0 = _onto_symmetric_section(x0, period, float(mass_ratio), rtol, atol)
    distance = np.linalg.norm(true.state - _l4_state(float(mass_ratio), len(x0)))
    return Verification(closure, float((period - true.period) / true.period),
                        float(np.linalg.norm(x0 - true.state) / distance), true)
