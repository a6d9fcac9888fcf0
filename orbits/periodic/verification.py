"""Verification of an approximate periodic orbit (e.g. from the series): its closure over one
period and, with a correction, its period and state errors against the true orbit.

Every state is synodic barycentric and nondimensional (see :mod:`orbits.model.cr3bp`).
"""

from dataclasses import dataclass

import numpy as np

from ..model import cr3bp
from ..model.problem import CR3BP
from .. import integrate
from ..integrate.limits import VERIFY_ATOL, VERIFY_RTOL
from ..plumbing import checks
from ..plumbing.errors import InputError, NumericalFailure
from ..plumbing.results import Result
from .conditions import EQUILIBRIUM_DISTANCE
from .correction import check_orbit_state, correct_orbit
from .newton import PeriodicOrbit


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
#: integration noise where that is larger).  The two forced updates take the correction to
#: the floor of the integration whatever it is; below about 1e-13 the half-period residual of
#: a vertical orbit no longer falls with a Newton step (the map from X0 is rough at the level
#: of the integrator's step-size changes).
VERIFY_CORRECTION_TOL = 1e-13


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
    x0 = check_orbit_state(state)
    t = checks.check_positive("period", period)
    amplitude = CR3BP(mu, x0.size // 2).distance_from_equilibrium(x0)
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
    period_error: float | None = None
    state_error: float | None = None
    true_orbit: PeriodicOrbit | None = None


def verify_orbit(state, period, mass_ratio, correct=False, rtol=VERIFY_RTOL, atol=VERIFY_ATOL):
    """Closure of an approximate periodic orbit and, with ``correct``, its error against the
    true orbit at the same Jacobi constant.

    The state is corrected by :func:`orbits.periodic.correct_orbit` at the verification's
    tolerances: a planar one with the phase section through ``state``; a spatial one, an orbit
    of the vertical family, by the half-period z-symmetric shooting (section ``vz = 0``, where
    the series puts phase 0).

    Raises
    ------
    NumericalFailure
        If the integration or the correction fails.
    """
    correct = checks.check_flag("correct", correct)
    closure = closure_error(state, period, mass_ratio, rtol=rtol, atol=atol)
    if not correct:
        return Verification(closure)
    x0 = check_orbit_state(state)
    spatial_orbit = len(x0) == 6
    true = correct_orbit(x0, period, mass_ratio, fix="jacobi", tol=VERIFY_CORRECTION_TOL,
                         rtol=rtol, atol=atol, min_iterations=2,
                         symmetry="z" if spatial_orbit else None)
    if spatial_orbit:
        x0 = _onto_symmetric_section(x0, period, float(mass_ratio), rtol, atol)
    distance = true.amplitude
    return Verification(closure, float((period - true.period) / true.period),
                        float(np.linalg.norm(x0 - true.state) / distance), true)
