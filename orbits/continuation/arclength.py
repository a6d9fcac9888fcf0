"""Pseudo-arclength continuation in (X0, T) space: tangent, predictor-corrector step, step
controller and the location of a crossing along the arclength.

Nothing here assumes a planar state: the unknowns are ``z = (X0, T)`` with ``X0`` of whatever
size the orbit has, the flow ``f(X0)`` and the monodromy come from the orbit.

Method
------
From a corrected member ``z_k`` the unit tangent ``tau_k`` is the null vector of the periodicity
Jacobian ``[Phi - I, f]`` bordered by the phase row ``f(X0)^T / |f|`` (it has exactly one, the
Jacobi redundancy taken into account).  The predictor ``z_k + ds tau_k`` is corrected by
Gauss-Newton on the periodicity equations, the phase condition ``(X0 - X0_k) . f(X0_k) = 0`` and
the pseudo-arclength condition ``(z - z_k) . tau_k = ds``, which passes turning points in the
period or the Jacobi constant.
"""

from dataclasses import dataclass

import numpy as np

from ..model import cr3bp
from ..plumbing.errors import NumericalFailure
from .. import periodic
from ..periodic.conditions import COLLAPSE_FRACTION  # of the previous member's amplitude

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
#: |g| at which a located crossing is accepted, and the bound on regula-falsi iterations.
LOCATE_TOLERANCE = 1e-7
LOCATE_ITERATIONS = 30


@dataclass(frozen=True)
class CorrectorSettings:
    """Correction threshold (relative closure), Newton updates per member and integrator
    tolerances of every corrector step (validated by the caller)."""

    tol: float
    max_iterations: int
    rtol: float
    atol: float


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


def tangent(orbit, previous=None, away_from=None, flow=None):
    """Unit null vector of ``[[Phi - I, f], [f^T / |f|, 0]]`` in (X0, T) space.

    Oriented along ``previous`` (the last tangent) or, for the first step, so that X0 moves
    away from the state ``away_from`` (default L4 of the planar problem).  ``flow(state,
    mass_ratio)`` is the vector field (default the planar :func:`orbits.model.cr3bp.acceleration`).
    """
    n = orbit.state.size
    f = (cr3bp.acceleration if flow is None else flow)(orbit.state, orbit.mass_ratio)
    top = np.column_stack([orbit.monodromy - np.eye(n), f])
    mat = np.vstack([top, np.append(f / np.linalg.norm(f), 0.0)])
    tau = np.linalg.svd(mat)[2][-1]
    if previous is not None:
        if tau @ previous < 0.0:
            tau = -tau
    else:
        origin = cr3bp.l4_state(orbit.mass_ratio) if away_from is None else away_from
        if tau[:n] @ (orbit.state - origin) < 0.0:
            tau = -tau
    return tau


def jacobi_rate(orbit, previous):
    """``dC/ds``, the rate of change of the Jacobi constant along the family at ``orbit``: the
    gradient of C dotted with the unit tangent (oriented along ``previous``).

    It changes sign at a turning point of the Jacobi constant (a fold, or the pitchfork where a
    family meets its mirror image), where the family's tangent is tangent to the energy level.
    C is constant along the orbit, so the phase along the orbit does not enter.
    """
    return jacobi_slope(orbit, tangent(orbit, previous))


def jacobi_slope(orbit, tau):
    """``dC/ds`` at ``orbit`` along the unit tangent ``tau`` (X0, T) of its family."""
    n = orbit.state.size
    return float(periodic.jacobi_gradient(orbit.state, orbit.mass_ratio) @ tau[:n])


def corrector_step(orbit, tau, ds, settings):
    """Predict ``z + ds tau`` from ``orbit`` and correct with the phase and pseudo-arclength
    conditions; return the corrected :class:`orbits.periodic.PeriodicOrbit`."""
    mu = orbit.mass_ratio
    n = orbit.state.size
    z_prev = unknowns(orbit)
    amp_prev = orbit.amplitude
    phase = periodic.section_conditions(orbit.state, mu)

    def conditions(x, t, amp):
        rows, grads = phase(x, t, amp)
        z = np.append(x, t)
        # the arclength row in units of the previous amplitude, like the other rows
        return (np.append(rows, (tau @ (z - z_prev) - ds) / amp_prev),
                np.vstack([grads, tau / amp_prev]))

    guess = z_prev + ds * tau
    return periodic.newton_periodic(guess[:n], guess[n], mu, conditions, free_period=True,
                                    tol=settings.tol, max_iterations=settings.max_iterations,
                                    rtol=settings.rtol, atol=settings.atol,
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


def locate_crossing(orbit, new, ds, g, step_to, tolerance=LOCATE_TOLERANCE,
                    max_iterations=LOCATE_ITERATIONS):
    """Regula falsi (Illinois) on the arclength s in (0, ds) for ``g(orbit(s)) = 0``.

    Parameters
    ----------
    orbit, new : the members at s = 0 and s = ds, with ``g`` of opposite signs (or zero).
    g : callable, orbit -> float
    step_to : callable, s -> orbit (the corrector from ``orbit`` by s); may raise
        :class:`NumericalFailure`, which ends the search with the best orbit so far.
    tolerance : float
        Accept an orbit with ``|g| <= tolerance``.
    max_iterations : int
        Largest number of corrector calls.

    Returns
    -------
    (orbit, s)
        The orbit found nearest the crossing and its arclength from ``orbit``.
    """
    lo, g_lo = 0.0, g(orbit)
    hi, g_hi = ds, g(new)
    best, best_g = (new, ds), abs(g_hi)
    if abs(g_lo) <= tolerance:
        return orbit, 0.0
    side = 0
    for _ in range(max_iterations):
        if abs(g_hi) <= tolerance:
            break
        s = (lo * g_hi - hi * g_lo) / (g_hi - g_lo) if g_hi != g_lo else 0.5 * (lo + hi)
        if not lo < s < hi:
            s = 0.5 * (lo + hi)
        try:
            trial = step_to(s)
        except NumericalFailure:
            break
        value = g(trial)
        if abs(value) < best_g:
            best, best_g = (trial, s), abs(value)
        if abs(value) <= tolerance:
            break
        if value * g_lo > 0.0:
            lo, g_lo = s, value
            if side == -1:
                g_hi *= 0.5  # Illinois: halve the stale end's value
            side = -1
        else:
            hi, g_hi = s, value
            if side == 1:
                g_lo *= 0.5
            side = 1
    return best
