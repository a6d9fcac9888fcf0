"""Pseudo-arclength continuation in (X0, T) space: tangent, predictor-corrector step, step
controller and the location of a crossing along the arclength.

Nothing here assumes a model, a dimension or a symmetry: the unknowns are ``z = (X0, T)`` with
``X0`` of whatever size the orbit has; the field, the monodromy and the equilibrium come from
the orbit and its model, the shooting kind from :class:`CorrectorSettings`.

Method
------
From a corrected member ``z_k`` the unit tangent ``tau_k`` is the null vector of the shooting
Jacobian bordered by the phase row (:func:`system_matrix`: for the full period ``[Phi - I, f]``
and ``f(X0)^T / |f|``; it has exactly one, the Jacobi redundancy taken into account).  The
predictor ``z_k + ds tau_k`` is corrected by Gauss-Newton (:mod:`orbits.periodic.newton`) on
the shooting equations, the phase condition and the pseudo-arclength condition
``(z - z_k) . tau_k = ds``, which passes turning points in the period or the Jacobi constant.
Every event along a family (a critical stability index, a turning point, a symmetric orbit)
is located by one bisection, :func:`locate`, to a bracket below 1e-10 in arclength.
"""

from dataclasses import dataclass

import numpy as np

from ..plumbing.errors import NumericalFailure
from ..periodic.newton import newton
from ..integrate.flow import flow
from ..integrate.limits import DEFAULT_ATOL, DEFAULT_RTOL
from ..periodic.conditions import (COLLAPSE_FRACTION, arclength_condition, combine,
                                   phase_condition, velocity_phase_condition)
from ..periodic.shooting import shooting_of

#: Smallest step, as a fraction of the initial (largest) step.
MIN_STEP_FRACTION = 1.0 / 1024.0
#: A failed or refused step is retried with the step times this.
STEP_SHRINK = 0.5
#: After an easy correction the step grows by this factor (up to the largest step).
STEP_GROWTH = 1.5
#: A correction taking at most this many Newton updates is easy.
EASY_ITERATIONS = 3
#: A corrected member farther than this many steps from the previous one (in (X0, T)) jumped
#: to another branch.
NEIGHBOURHOOD_FACTOR = 2.0
#: Bracket width (pseudo-arclength, nondimensional) at which a crossing counts as located.
LOCATE_ARCLENGTH = 1e-10
#: Most corrector calls spent locating one crossing.
LOCATE_ITERATIONS = 80


@dataclass(frozen=True)
class CorrectorSettings:
    """Correction threshold (relative closure), Newton updates per member, integrator
    tolerances and symmetry of every corrector step (validated by the caller).  ``symmetric``:
    False (the full period), True (z -> -z with a half-period shift) or 'xz-plane'/'x-axis'
    (a reversing symmetry, :mod:`orbits.periodic.reversible`); see
    :func:`orbits.periodic.shooting.shooting_of`."""

    tol: float
    max_iterations: int
    rtol: float
    atol: float
    symmetric: bool = False


class StepUnderflow(NumericalFailure):
    """No step down to the smallest one gave an acceptable member: ``step`` is the last step
    tried and ``cause`` the last reason."""

    def __init__(self, step, cause):
        super().__init__(f"no acceptable member down to the step {step:.3g}: {cause}",
                         step=step)
        self.step = step
        self.cause = cause


def unknowns(orbit):
    """``z = (X0, T)`` of an orbit."""
    return np.append(orbit.state, orbit.period)


def system_matrix(orbit, symmetric=False):
    """The square Jacobian in (X0, T) of the shooting rows and the phase row at ``orbit``: its
    null vector is the tangent of the family.

    Full period: ``[[M - I, f], [f^T / |f|, 0]]`` (the monodromy of the orbit, f the field at
    X0).  Half period under z -> -z: ``[[Phi(T/2) - S, f(X(T/2)) / 2], [e_vz^T, 0]]``.  A
    reversing symmetry: its rows (X0 on the fixed set, X(T/2) on it), no phase row needed.
    """
    model, x0, t = orbit.model, orbit.state, orbit.period
    n = x0.size
    if isinstance(symmetric, str):
        from ..periodic.reversible import system_matrix as reversible_matrix
        return reversible_matrix(orbit, symmetric)
    if symmetric:
        s = model.symmetries["z"].matrix
        run = flow(model, x0, 0.5 * t, DEFAULT_RTOL, DEFAULT_ATOL, stm=True)
        top = np.column_stack([run.stm - s, 0.5 * model.field(run.state)])
        phase = np.zeros(n + 1)
        phase[n - 1] = 1.0
    else:
        f = model.field(x0)
        top = np.column_stack([orbit.monodromy - np.eye(n), f])
        phase = np.append(f / np.linalg.norm(f), 0.0)
    return np.vstack([top, phase])


def tangent(orbit, symmetric=False, previous=None, away_from=None):
    """Unit tangent of the family at ``orbit`` in (X0, T): the null vector of
    :func:`system_matrix`.

    Oriented along ``previous`` (the last tangent) or, for the first step, so that X0 moves
    away from the state ``away_from`` (default the model's equilibrium).
    """
    n = orbit.state.size
    tau = np.linalg.svd(system_matrix(orbit, symmetric))[2][-1]
    if previous is not None:
        return tau if tau @ previous >= 0.0 else -tau
    origin = orbit.model.equilibrium if away_from is None else away_from
    return tau if tau[:n] @ (orbit.state - origin) >= 0.0 else -tau


def jacobi_rate(orbit, previous):
    """``dC/ds``, the rate of change of the Jacobi constant along the family at ``orbit``: the
    gradient of C dotted with the unit tangent (oriented along ``previous``).

    It changes sign at a turning point of the Jacobi constant (a fold, or the pitchfork where a
    family meets its mirror image), where the family's tangent is tangent to the energy level.
    C is constant along the orbit, so the phase along the orbit does not enter.
    """
    return jacobi_slope(orbit, tangent(orbit, previous=previous))


def jacobi_slope(orbit, tau):
    """``dC/ds`` at ``orbit`` along the unit tangent ``tau`` (X0, T) of its family."""
    n = orbit.state.size
    return float(orbit.model.first_integral_gradient(orbit.state) @ tau[:n])


def corrector_step(orbit, tau, ds, settings):
    """Predict ``z + ds tau`` from ``orbit`` and correct with the phase condition of the
    shooting (:mod:`orbits.periodic.conditions`) and the pseudo-arclength condition; return
    the corrected :class:`orbits.periodic.PeriodicOrbit`."""
    n, model = orbit.state.size, orbit.model
    z_prev = unknowns(orbit)
    amp_prev = orbit.amplitude
    shooting = shooting_of(settings.symmetric)
    # the arclength row in units of the previous amplitude, like the other rows
    rows = [arclength_condition(tau, z_prev, ds, amp_prev)]
    if shooting == "full":
        rows.insert(0, phase_condition(model, orbit.state))
    elif shooting == "z":
        rows.insert(0, velocity_phase_condition(n - 1, n))  # vz(0) = 0
    guess = z_prev + ds * tau
    return newton(model, guess[:n], guess[n], combine(*rows), shooting, tol=settings.tol,
                  max_iterations=settings.max_iterations, rtol=settings.rtol, atol=settings.atol,
                  collapse_distance=COLLAPSE_FRACTION * amp_prev)


def neighbourhood_problem(old, new, ds):
    """Why ``new`` is refused as the next member after ``old`` (step ``ds``), or None: a member
    that jumped away from the predictor is another branch."""
    if np.linalg.norm(unknowns(new) - unknowns(old)) > NEIGHBOURHOOD_FACTOR * ds:
        return "corrector left the predictor's neighbourhood"
    return None


def jacobi_change_problem(max_change):
    """A step check refusing a change of the Jacobi constant larger than ``max_change``."""
    def problem(old, new, ds):
        if abs(new.jacobi_constant - old.jacobi_constant) > max_change:
            return "Jacobi change too large"
        return None
    return problem


class StepController:
    """Chooses the pseudo-arclength step: halves it while the corrector fails or a check
    refuses the member, grows it after easy corrections.

    Parameters
    ----------
    step : float
        Initial and largest step.
    corrector : callable
        ``corrector(orbit, tau, ds) -> orbit``, raising :class:`NumericalFailure`.
    checks : sequence of callable
        ``check(old, new, ds) -> str or None``: a reason to refuse ``new``.
    """

    def __init__(self, step, corrector, checks=()):
        self.largest = step
        self.smallest = step * MIN_STEP_FRACTION
        self.ds = step
        self.corrector = corrector
        self.checks = tuple(checks)

    def advance(self, orbit, tau):
        """The next member and the step that reached it; :class:`StepUnderflow` once the step
        falls below the smallest."""
        while True:
            try:
                new = self.corrector(orbit, tau, self.ds)
                for check in self.checks:
                    problem = check(orbit, new, self.ds)
                    if problem:
                        raise NumericalFailure(problem)
                return new, self.ds
            except NumericalFailure as exc:
                self.ds *= STEP_SHRINK
                if self.ds < self.smallest:
                    raise StepUnderflow(self.ds / STEP_SHRINK, exc) from exc

    def accepted(self, new):
        """Record that ``new`` became a member (the step grows after an easy correction)."""
        if new.iterations <= EASY_ITERATIONS:
            self.ds = min(self.largest, STEP_GROWTH * self.ds)


def locate(orbit, new, ds, g, step_to, width=LOCATE_ARCLENGTH, max_iterations=LOCATE_ITERATIONS,
           refuse=None, tolerance=0.0):
    """Illinois bisection on the arclength s in (0, ds) for ``g(orbit(s)) = 0``, to a bracket
    below ``width``: the one locator of every event along a family.

    Parameters
    ----------
    orbit, new : the members at s = 0 and s = ds, with ``g`` of opposite signs (or zero).
    g : callable, orbit -> float
    step_to : callable, s -> orbit (the corrector from ``orbit`` by s); a
        :class:`NumericalFailure` ends the search with the bracket reached.
    width : float
        Bracket width (pseudo-arclength) at which the crossing counts as located.
    max_iterations : int
        Largest number of corrector calls.
    refuse : callable, orbit -> bool, optional
        True for a trial orbit that is not on the family followed: ends the search too.
    tolerance : float
        Also end at a trial with ``|g| <= tolerance`` (for a ``g`` that vanishes along a
        whole crossing family, such as a mirror defect at a pitchfork, where bisecting on
        would wander along that family).

    Returns
    -------
    (orbit, s, bracket)
        The member at the end of the final bracket with the smaller ``|g|``, its arclength
        from ``orbit`` and the final bracket width.
    """
    lo, g_lo, o_lo = 0.0, g(orbit), orbit
    hi, g_hi, o_hi = ds, g(new), new
    side = 0
    for _ in range(max_iterations):
        if hi - lo <= width or g_lo == 0.0 or g_hi == 0.0:
            break
        s = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
        if not lo < s < hi or (hi - lo) < 1e3 * width:
            s = 0.5 * (lo + hi)
        try:
            trial = step_to(s)
        except NumericalFailure:
            break
        if refuse is not None and refuse(trial):
            break
        value = g(trial)
        if abs(value) <= tolerance:
            return trial, s, hi - lo
        if value * g_lo > 0.0:
            lo, g_lo, o_lo = s, value, trial
            if side == -1:
                g_hi *= 0.5  # Illinois: halve the stale end's value
            side = -1
        else:
            hi, g_hi, o_hi = s, value, trial
            if side == 1:
                g_lo *= 0.5
            side = 1
    if abs(g(o_lo)) <= abs(g(o_hi)):
        return o_lo, lo, hi - lo
    return o_hi, hi, hi - lo
