"""Bifurcations along a spatial family: tangent, location on the arclength, branch switching.

Critical values
---------------
A nontrivial pair of the 6x6 monodromy with stability index ``nu`` (see
:mod:`orbits.periodic.spatial`) meets the unit circle at ``exp(+-2 pi i p / q)`` where
``nu = cos(2 pi p / q)``: ``q = 1`` (``nu = +1``, a branch point: a family of the same period
emanates), ``q = 2`` (``nu = -1``, period doubling), ``q >= 3`` (q-fold orbits bifurcate).  A
crossing between two members is located by bisection (Illinois regula falsi) on the
pseudo-arclength until the bracket is below :data:`LOCATE_ARCLENGTH` = 1e-10.

Branch switching
----------------
At a branch point the Jacobian of the general periodicity system, bordered by the phase row,
``G = [[M - I, f], [f^T / |f|, 0]]`` (7x7; the Jacobi integral takes one rank away) has a
two-dimensional null space: the family's tangent and the direction of the emanating family.
The new direction is the null-space vector orthogonal to the family's tangent (the null vector
of (M - I) restricted to the complement of the flow and of the family).  The first member of
the branch is predicted along it and corrected with the general (non-symmetric) corrector.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..model import spatial
from ..periodic.spatial import Z_REFLECTION, arclength_condition, combine, newton_spatial, \
    phase_condition, symmetric_phase_condition
from ..plumbing.errors import NumericalFailure
from ..periodic.reversible import fixed_set_distance
from ..periodic.symmetric import image_distance, symmetry_error
from .events import GAP_FRACTION, MAX_INDEX_CHANGE, TOUCH_DISTANCE, resonance_values

#: Bracket width (pseudo-arclength, nondimensional) at which a crossing counts as located.
LOCATE_ARCLENGTH = 1e-10
#: Most corrector calls spent locating one crossing.
LOCATE_ITERATIONS = 80
#: A first branch member closer than this (relative half-period error) to z-symmetric has
#: fallen back onto the z-symmetric family it left.
SYMMETRY_REACHED = 1e-8


@dataclass(frozen=True)
class CorrectorSettings:
    """Threshold, Newton updates, integrator tolerances and symmetry of a spatial corrector
    (``symmetric``: False, True for z -> -z with a half-period shift, or 'xz-plane'/'x-axis'
    for a reversing symmetry, :mod:`orbits.periodic.reversible`)."""

    tol: float
    max_iterations: int
    rtol: float
    atol: float
    symmetric: bool


def kind_of(critical):
    """'branch point' (+1), 'period doubling' (-1) or 'resonance p/q'."""
    if critical.q == 1:
        return "branch point"
    if critical.q == 2:
        return "period doubling"
    return f"resonance {critical.p}/{critical.q}"


def unknowns(orbit):
    return np.append(orbit.state, orbit.period)


def system_matrix(orbit, symmetric):
    """The 7x7 Jacobian (periodicity or half-period rows, phase row) at ``orbit``: its null
    vector is the tangent of the family."""
    mu, x0, t = orbit.mass_ratio, orbit.state, orbit.period
    if isinstance(symmetric, str):  # a reversing symmetry: its 6 rows, no phase row needed
        from ..periodic.reversible import system_matrix as reversible_matrix
        return reversible_matrix(orbit, symmetric)
    if symmetric:
        from ..integrate import propagate_stm
        run = propagate_stm(x0, 0.5 * t, mu)
        top = np.column_stack([run.stm - Z_REFLECTION, 0.5 * spatial.acceleration(run.state, mu)])
        phase = np.zeros(7)
        phase[5] = 1.0
    else:
        f = spatial.acceleration(x0, mu)
        top = np.column_stack([orbit.monodromy - np.eye(6), f])
        phase = np.append(f / np.linalg.norm(f), 0.0)
    return np.vstack([top, phase])


def tangent(orbit, symmetric, previous=None, away_from=None):
    """Unit tangent of the family at ``orbit`` in (X0, T), oriented along ``previous`` or, for
    the first member, so that X0 moves away from ``away_from`` (default L4)."""
    tau = np.linalg.svd(system_matrix(orbit, symmetric))[2][-1]
    if previous is not None:
        return tau if tau @ previous >= 0.0 else -tau
    origin = spatial.l4_state(orbit.mass_ratio) if away_from is None else away_from
    return tau if tau[:6] @ (orbit.state - origin) >= 0.0 else -tau


def corrector_step(orbit, tau, ds, settings):
    """Member at pseudo-arclength ``ds`` along ``tau`` from ``orbit`` (phase and arclength
    conditions; symmetric or general per ``settings``)."""
    z_prev = unknowns(orbit)
    amp = orbit.amplitude
    arclength = arclength_condition(tau, z_prev, ds, amp)
    if isinstance(settings.symmetric, str):  # a reversing symmetry fixes the phase itself
        conditions = arclength
    else:
        conditions = combine(symmetric_phase_condition() if settings.symmetric
                             else phase_condition(orbit.state, orbit.mass_ratio), arclength)
    guess = z_prev + ds * tau
    return newton_spatial(guess[:6], guess[6], orbit.mass_ratio, conditions,
                          settings.symmetric, settings.tol, settings.max_iterations,
                          settings.rtol, settings.atol, collapse_distance=1e-3 * amp)


def crossings(indices_old, indices_new, max_order):
    """The critical values crossed by each index component between two members:
    list of (distance from the old value, component, Critical), nearest first."""
    out = []
    for j, (a, b) in enumerate(zip(indices_old, indices_new)):
        for c in resonance_values(max_order):
            if (a - c.value) * (b - c.value) < 0.0:
                out.append((abs(a - c.value), j, c))
    return sorted(out, key=lambda item: item[0])


def locate(orbit, new, ds, g, step_to, width=LOCATE_ARCLENGTH, max_iterations=LOCATE_ITERATIONS,
           refuse=None):
    """Illinois bisection on s in (0, ds) for ``g(orbit(s)) = 0``, to a bracket below ``width``.

    Returns ``(orbit, s, bracket)``: the member at the end of the final bracket with the smaller
    ``|g|``, its arclength from ``orbit`` and the final bracket width.  A corrector failure, or
    a trial orbit that ``refuse(trial)`` (optional) rejects as not on the family followed, ends
    the search with the bracket reached.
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
        if value * g_lo > 0.0:
            lo, g_lo, o_lo = s, value, trial
            if side == -1:
                g_hi *= 0.5
            side = -1
        else:
            hi, g_hi, o_hi = s, value, trial
            if side == 1:
                g_lo *= 0.5
            side = 1
    if abs(g(o_lo)) <= abs(g(o_hi)):
        return o_lo, lo, hi - lo
    return o_hi, hi, hi - lo


def off_family(orbit, new, ds, component):
    """``refuse(trial)`` for :func:`locate` on the step ``orbit`` -> ``new`` (length ``ds``)
    where index ``component`` crosses: True for a trial orbit that left the family followed,
    i.e. farther than twice the step from ``orbit`` in (X0, T), or whose other index lies on
    the other side of +1 than at both ends of the step (the trial slid onto a crossing family,
    as near the pitchfork where the L4 short family meets the L5 one)."""
    k = 1 - component
    a, b = (o.stability.indices[k] - 1.0 for o in (orbit, new))

    def refuse(trial):
        if np.linalg.norm(unknowns(trial) - unknowns(orbit)) > 2.0 * abs(ds):
            return True
        return a * b > 0.0 and a * (trial.stability.indices[k] - 1.0) < 0.0
    return refuse


def branch_direction(orbit, family_tangent):
    """Unit direction of the emanating family at a branch point: the vector of the
    two-dimensional (near-)null space of the general system matrix orthogonal to
    ``family_tangent``, with its smallest singular value ratio (the null-space quality)."""
    mat = system_matrix(orbit, symmetric=False)
    _, sv, vt = np.linalg.svd(mat)
    span = vt[-2:]
    t = span.T @ (span @ family_tangent)  # the family tangent projected on the span
    t = t / np.linalg.norm(t)
    v = span[0] - (span[0] @ t) * t
    if np.linalg.norm(v) < 1e-3:
        v = span[1] - (span[1] @ t) * t
    return v / np.linalg.norm(v), float(sv[-2] / sv[0])


def first_branch_member(orbit, direction, ds, settings):
    """Predict ``z + ds v`` and correct with the general corrector along ``v``."""
    general = CorrectorSettings(settings.tol, settings.max_iterations, settings.rtol,
                                settings.atol, False)
    return corrector_step(orbit, direction, ds, general)


# -- step checks of the spatial follower ------------------------------------------------

def index_problem(critical, last_step=0.0):
    """A step check refusing a change of a stability index larger than MAX_INDEX_CHANGE (or
    half its distance to the nearest of the ``critical`` values), unless the step crosses one;
    for |index| > 2 a relative change suffices.

    A step below ``last_step`` (the last one the step controller tries before it gives up) is
    not held back at all (the neighbourhood check still applies): an index moving at a rate
    above about ``TOUCH_DISTANCE / last_step`` near a critical value (one it has just crossed,
    or one it approaches) would otherwise be limited to half its tiny gap, and one changing
    as a square root (at a Krein collision of the two pairs) by more than MAX_INDEX_CHANGE
    in any step; either way the steps would fall below the smallest (the Earth-Moon L1 halo
    family: at its fold C = 2.997843, near its 1/4 resonance and at the Krein collision at
    C = 2.940684).  A crossing such a step makes is still located; a close approach within it
    goes unresolved."""
    values = [c.value for c in critical]

    def problem(old, new, ds):
        for a, b in zip(old.stability.indices, new.stability.indices):
            # a critical value the member sits on (a located crossing) does not hold it back
            gap = min((abs(a - v) for v in values
                       if abs(a - v) > TOUCH_DISTANCE), default=1.0)
            crosses = any((a - v) * (b - v) < 0.0 for v in values)
            allowed = max(min(MAX_INDEX_CHANGE, GAP_FRACTION * gap), TOUCH_DISTANCE)
            if ds < last_step:
                allowed = math.inf
            if abs(a) > 2.0:  # far from every critical value: a relative change suffices
                allowed = max(allowed, MAX_INDEX_CHANGE * abs(a))
            if not crosses and abs(b - a) > allowed:
                return f"stability index changed by {abs(b - a):.3g}"
        return None
    return problem


def neighbourhood_problem(old, new, ds):
    """A step check refusing a member farther than twice the step from the previous one
    in (X0, T): the corrector jumped to another branch."""
    if np.linalg.norm(unknowns(new) - unknowns(old)) > 2.0 * ds:
        return "corrector left the predictor's neighbourhood"
    return None


def reversible_kind(orbit, tau, symmetry):
    """'pitchfork (G)' when the new direction at a +1 crossing of a G-symmetric family leaves
    the fixed set of G (a symmetry-breaking pitchfork: the branch and its G-image emanate),
    'branch point (G-symmetric)' when it keeps the symmetry."""
    direction = branch_direction(orbit, tau)[0][:6]
    leaves = fixed_set_distance(direction, symmetry) > 0.5 * np.linalg.norm(direction)
    return f"pitchfork ({symmetry})" if leaves else f"branch point ({symmetry}-symmetric)"


def first_member(orbit, direction, step, settings):
    """The first member of a branch: the step along ``direction`` halved (to 1/64) until the
    corrector converges onto an orbit that is not z-symmetric when the parent family is."""
    ds, cause = step, None
    for _ in range(7):
        try:
            first = first_branch_member(orbit, direction, ds, settings)
            if not fell_back(orbit, first):
                return first
            cause = "the corrector fell back onto the symmetric family"
        except NumericalFailure as exc:
            cause = str(exc)
        ds *= 0.5
    raise NumericalFailure(f"no first member of the branch down to the step {2 * ds:.3g}: "
                           f"{cause}", step=2 * ds)


def fell_back(parent, first):
    """A first branch member as symmetric as its (symmetric) parent family's."""
    if isinstance(parent.symmetric, str):
        return image_distance(first.state, first.period, first.mass_ratio,
                              parent.symmetric).distance < SYMMETRY_REACHED
    return bool(parent.symmetric) and symmetry_error(first.state, first.period,
                                                     first.mass_ratio) < SYMMETRY_REACHED
