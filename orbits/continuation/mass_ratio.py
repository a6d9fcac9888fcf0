"""Continuation of one periodic orbit in the mass ratio, across Routh's value if asked.

Synodic barycentric frame of each mass ratio, nondimensional (see :mod:`orbits.model.cr3bp`).

Routh physics
-------------
Below Routh's value ``mu_R = (1 - sqrt(23/27)) / 2 = 0.0385209`` L4 is linearly stable with
the two frequencies ``omega^2 = (1 +- sqrt(1 - 27 mu (1 - mu))) / 2`` of the long- and
short-period families; at ``mu_R`` they meet at ``sqrt(1/2)`` and above it the eigenvalues of
L4 form a complex quartet.  The periods along a path in mu are scaled by a linear frequency that
is continuous across ``mu_R`` (:func:`frequency_scale`).
"""

import math

import numpy as np

from ..model import cr3bp
from .. import periodic
from ..model.problem import CR3BP
from ..periodic import PeriodicOrbit
from ..periodic.newton import newton
from ..periodic.conditions import combine, jacobi_condition, phase_condition
from ..plumbing import checks
from ..plumbing.errors import InputError, NumericalFailure

#: What identifies "the same orbit" along a mass-ratio path (``fix`` of
#: :func:`continue_in_mass_ratio`).
MASS_RATIO_FIXES = ("jacobi", "distance")


def frequency_scale(mass_ratio, family):
    """The linear frequency that scales the periods near L4, continuous in mu across Routh's
    value mu_R.

    Below mu_R it is the family's frequency omega(mu) (:func:`orbits.model.cr3bp.l4_linearization`).  At
    and above mu_R the eigenvalues of L4 are a complex quartet ``+-a +-i b`` (roots of
    ``lambda^4 + lambda^2 + 27 mu (1 - mu) / 4``) and the scale is their oscillation frequency
    ``b = sqrt((1 + sqrt(27 mu (1 - mu))) / 4)``.  Both linear frequencies tend to sqrt(1/2) at
    mu_R, and so does b, so ``period * scale`` has no jump where a path crosses mu_R.
    """
    if mass_ratio < cr3bp.ROUTH_MASS_RATIO:
        return cr3bp.l4_linearization(mass_ratio).frequency(family)
    return math.sqrt((1.0 + math.sqrt(27.0 * mass_ratio * (1.0 - mass_ratio))) / 4.0)


def nearest_family(orbit):
    """The family whose linear period is nearest the orbit's (above Routh's value, where the
    two coincide, 'long' for a period beyond the linear one)."""
    mu = orbit.mass_ratio
    if mu < cr3bp.ROUTH_MASS_RATIO:
        modes = cr3bp.l4_linearization(mu)
        return min(cr3bp.FAMILIES, key=lambda f: abs(math.log(orbit.period * modes.frequency(f)
                                                                / (2.0 * math.pi))))
    return "long" if orbit.period * frequency_scale(mu, "long") > 2.0 * math.pi else "short"


def continue_in_mass_ratio(orbit, mass_ratio, steps=10, fix="distance", tol=1e-11,
                           max_iterations=25, rtol=1e-13, atol=1e-13):
    """Follow one periodic orbit as the mass ratio changes.

    Parameters
    ----------
    orbit : PeriodicOrbit
        A corrected orbit at ``orbit.mass_ratio`` (e.g. from :func:`orbits.periodic.correct_orbit`).
    mass_ratio : float
        Target mass ratio (0 < mu <= 1/2, different from ``orbit.mass_ratio``).  The path may
        cross Routh's value 0.0385209.
    steps : int
        Number of steps (>= 1), equal in log(mu) (the linear frequencies near L4 vary like
        powers of mu).  Each step predicts by moving the orbit with L4 and extrapolating the
        displacement and the period in units of the linear period ``2 pi / omega(mu)`` of the
        orbit's family (beyond Routh's value, of the oscillation frequency of L4's complex
        eigenvalues; the scale is continuous across it, see :func:`_frequency_scale`) from the
        last two steps, then corrects at the new mu.
    fix : {'distance', 'jacobi'}
        What identifies "the same orbit" along the way: ``'distance'`` keeps the distance of
        the initial position from L4; ``'jacobi'`` keeps the Jacobi constant relative to L4's,
        ``C_L4(mu) - C`` (an energy, so the long-period orbits grow roughly like
        ``mu^(-1/2)`` as mu decreases).  A phase condition
        (Poincare section through the prediction normal to the flow) fixes the phase.  Near
        and past Routh's value the small orbits cease to exist: at a fixed distance the long
        and short orbits meet (nontrivial multipliers at +1; for distance 0.02 near
        mu = 0.03853) and the continuation fails there, while at a fixed ``'jacobi'`` excess
        the orbits grow and go on.
    tol, max_iterations, rtol, atol
        As for :func:`orbits.periodic.correct_orbit`: 0 < tol < 1, max_iterations >= 1,
        rtol and atol in (0, 1e-8].

    Returns
    -------
    tuple of PeriodicOrbit
        One orbit per step, the last at ``mass_ratio`` (each in the synodic frame of its mu).

    Raises
    ------
    InputError
        Bad parameters.
    NumericalFailure
        A step does not correct; ``reached`` holds ``mass_ratio`` (where it failed),
        ``last_mass_ratio`` and ``last_orbit`` (the last orbit reached), besides the
        correction's ``state``, ``period``, ``iterations`` and ``residual``.
    """
    if not isinstance(orbit, PeriodicOrbit):
        raise InputError(f"orbit must be a PeriodicOrbit, got {type(orbit).__name__}")
    mu_to = cr3bp.check_mass_ratio(mass_ratio)
    mu0 = orbit.mass_ratio
    if mu_to == mu0:
        raise InputError(f"mass_ratio must differ from orbit.mass_ratio = {mu0!r} (nothing to "
                         "continue), got the same value")
    steps = checks.check_integer("steps", steps, low=1)
    if fix not in MASS_RATIO_FIXES:
        raise InputError(f"fix must be 'jacobi' or 'distance', got {fix!r}")
    tol = checks.check_tolerance("tol", tol)
    max_iterations = checks.check_integer("max_iterations", max_iterations, low=1)
    rtol, atol = periodic.check_correction_tolerances(rtol, atol)

    family = nearest_family(orbit)
    excess = CR3BP(mu0, 2).integral_at_equilibrium - orbit.jacobi_constant
    distance = float(np.linalg.norm(orbit.state[:2] - cr3bp.l4_position(mu0)))
    path = []
    history = [(math.log(mu0), orbit.state - cr3bp.l4_state(mu0),
                orbit.period * frequency_scale(mu0, family))]
    for k in range(1, steps + 1):
        mu = mu_to if k == steps else \
            math.exp(math.log(mu0) + (math.log(mu_to) - math.log(mu0)) * k / steps)
        guess, period = _predict(history, mu, family)
        model = CR3BP(mu, 2)
        conditions = _conditions(model, guess, fix, excess, distance)
        try:
            current = newton(model, guess, period, conditions, free_period=True, tol=tol,
                             max_iterations=max_iterations, rtol=rtol, atol=atol)
        except NumericalFailure as exc:
            raise NumericalFailure(f"mass-ratio continuation failed at mu = {mu:.12g} "
                                   f"(step {k} of {steps}): {exc}", mass_ratio=mu,
                                   last_mass_ratio=path[-1].mass_ratio if path else mu0,
                                   last_orbit=path[-1] if path else orbit, **exc.reached) from exc
        path.append(current)
        history.append((math.log(mu), current.state - cr3bp.l4_state(mu),
                        current.period * frequency_scale(mu, family)))
    return tuple(path)


def _predict(history, mu, family):
    """Guess state and period at ``mu``: the displacement from L4 and ``period * scale``
    extrapolated linearly in log(mu) from the last two steps (held from a single one)."""
    if len(history) >= 2:
        (m1, d1, t1), (m2, d2, t2) = history[-2], history[-1]
        w = (math.log(mu) - m2) / (m2 - m1)
        disp, scaled = d2 + w * (d2 - d1), t2 + w * (t2 - t1)
    else:
        disp, scaled = history[-1][1], history[-1][2]
    return cr3bp.l4_state(mu) + disp, scaled / frequency_scale(mu, family)


def _conditions(model, guess, fix, excess, distance):
    """The extra rows of the correction at ``mu``: the phase section through the guess and
    either ``C = C_L4(mu) - excess`` ('jacobi') or ``|r - r_L4| = distance`` ('distance')."""
    phase = phase_condition(model, guess, name="the predicted state")
    if fix == "jacobi":
        return combine(phase, jacobi_condition(model, guess,
                                               model.integral_at_equilibrium - excess))
    pos_l4 = model.equilibrium[:2]

    def radius(x, _t, amp):
        rel = x[:2] - pos_l4
        r = np.linalg.norm(rel)
        return (np.array([(r - distance) / amp]),
                np.concatenate([rel / r, [0.0, 0.0, 0.0]])[None, :] / amp)

    radius.rounding = lambda amp: 0.0
    return combine(phase, radius)
