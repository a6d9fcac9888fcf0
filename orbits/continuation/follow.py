"""Following an L4 family by pseudo-arclength continuation: a short loop over the step
controller (:mod:`.arclength`) and the event classifier (:mod:`.events`).

Stability and stopping
----------------------
For a planar L4 orbit the monodromy matrix has a double eigenvalue 1 and a nontrivial pair,
on the unit circle ``exp(+-i theta)`` while the orbit is stable.  The stability index
``nu = cos theta = (trace M - 2) / 2`` is followed along the family; the continuation stops, and
says so, where ``nu`` crosses ``cos(2 pi p / q)`` for ``q <= max_resonance_order``.  The
crossing is located by regula falsi along the arclength and the member on it is the last one of
the family.  The step is limited so that ``nu`` changes by at most 0.05 (and by at most half its
distance to the nearest critical value unless the step crosses it), so that a close approach to
+-1 is resolved: a member within 1e-4 of -1 ends the family as well, and so does a turning point
of the Jacobi constant (a fold, where the multipliers meet +1), a sign change of dC/ds located
on the arclength like a crossing.  An index tangent to +1 never changes sign: where a family meets
its mirror image at a pitchfork (the L4 short family at small mu meets the L5 one at an
x-axis-symmetric orbit) the turning point is the only mark, so a member within 1e-4 of +1 ends
the family only after 40 such members without a crossing or a turning point.  A different family
is never entered silently.
"""

import functools

from ..model import cr3bp
from .. import periodic
from ..periodic import correct_orbit
from ..plumbing import checks
from ..plumbing.errors import ContinuationWarning, InputError
from ..plumbing.results import issue_warnings
from . import arclength
from .arclength import CorrectorSettings, StepController, StepUnderflow
from .events import EventClassifier
from .family import Family, FamilyMember
from .seed import linear_seed

#: Newton updates allowed to the seed's correction at least (a seed is a rougher guess than a
#: predicted member).
SEED_MAX_ITERATIONS = 25
#: A signed mirror defect this small ends the location of a pitchfork (see :func:`_end_at`).
MIRROR_TOLERANCE = 1e-7


def _check_parameters(mu, family, count, step, max_jacobi_change, seed_state, seed_period,
                      seed_amplitude, max_resonance_order, max_distance, tol, max_iterations,
                      rtol, atol):
    """Validated parameters of :func:`follow_family`: the provenance record (a dict) and
    ``max_iterations``."""
    mu = cr3bp.check_mass_ratio(mu, l4=True)
    cr3bp.check_family(family)
    count = checks.check_integer("count", count, low=1)
    step = checks.check_positive("step", step)
    if max_jacobi_change is not None:
        max_jacobi_change = checks.check_positive("max_jacobi_change", max_jacobi_change)
    if max_distance is not None:
        max_distance = checks.check_positive("max_distance", max_distance)
    max_resonance_order = checks.check_integer("max_resonance_order", max_resonance_order, low=2)
    tol = checks.check_tolerance("tol", tol)
    max_iterations = checks.check_integer("max_iterations", max_iterations, low=1)
    rtol, atol = periodic.check_correction_tolerances(rtol, atol)
    if (seed_state is None) != (seed_period is None):
        raise InputError("seed_state and seed_period must be given together (or neither)")
    if seed_state is None:
        seed_state, seed_period = linear_seed(
            mu, family, checks.check_positive("seed_amplitude", seed_amplitude))
    seed_state = checks.check_state(seed_state, "seed_state")
    seed_period = checks.check_positive("seed_period", seed_period)
    return dict(mass_ratio=mu, family=family, count=count, step=step,
                max_jacobi_change=max_jacobi_change, max_resonance_order=max_resonance_order,
                max_distance=max_distance, tol=tol, rtol=rtol, atol=atol,
                seed_state=[float(v) for v in seed_state], seed_period=seed_period), \
        max_iterations


def follow_family(mass_ratio, family, count=40, step=0.02, max_jacobi_change=None,
                  seed_state=None, seed_period=None, seed_amplitude=0.01, max_resonance_order=4,
                  max_distance=None, tol=1e-10, max_iterations=12, rtol=1e-12, atol=1e-12,
                  progress=None):
    """Follow an L4 family of periodic orbits by pseudo-arclength continuation.

    Parameters
    ----------
    mass_ratio : float
        0 < mu < Routh's value 0.0385209 (L4 linearly stable).
    family : {'long', 'short'}
    count : int
        Maximum number of members (the corrected seed included).
    step : float
        Initial and largest pseudo-arclength step in (x, y, vx, vy, T) space (nondimensional).
        The step is halved when a correction fails, exceeds ``max_jacobi_change``, jumps
        farther than twice the step or changes the stability index by more than 0.05 (or half
        its distance to the nearest critical value, unless it crosses it), down to
        ``step / 1024``, and grows back by 1.5 after easy corrections (at most 3 updates).
    max_jacobi_change : float, optional
        Largest allowed change of the Jacobi constant between consecutive members.
    seed_state, seed_period : array_like (4,), float, optional
        Initial guess of the first member (synodic frame); default the linear orbit
        :func:`orbits.model.cr3bp.linear_orbit_state` of tangential amplitude ``seed_amplitude`` and
        period ``2 pi / omega``.  Give both or neither.
    seed_amplitude : float
        Tangential amplitude of the default linear seed.
    max_resonance_order : int
        Stop where ``theta / 2 pi`` crosses ``p / q`` for some ``q <= max_resonance_order``
        (>= 2: the multipliers +1 and -1 always stop the family).
    max_distance : float, optional
        Stop after the first member whose maximum distance from L4 reaches this.
    tol, max_iterations, rtol, atol : float, int, float, float
        Correction threshold (relative closure units, 0 < tol < 1), Newton updates per member
        (>= 1; the seed gets at least 25), integrator tolerances (each in (0, 1e-8], see
        :func:`orbits.periodic.check_correction_tolerances`).
    progress : callable, optional
        Called with each new :class:`FamilyMember`.

    Returns
    -------
    Family
        With ``stop_kind`` and ``stop_reason`` saying where and why the continuation ended.  A
        'failure' stop (no correction down to the smallest step) is also issued as a
        :class:`~orbits.plumbing.errors.ContinuationWarning` and kept in ``warnings``.

    Raises
    ------
    InputError
        Bad parameters.
    NumericalFailure
        The seed itself does not correct.
    """
    params, max_iterations = _check_parameters(
        mass_ratio, family, count, step, max_jacobi_change, seed_state, seed_period,
        seed_amplitude, max_resonance_order, max_distance, tol, max_iterations, rtol, atol)
    return _follow(params, max_iterations, progress)


def _follow(params, max_iterations, progress):
    """The continuation of :func:`follow_family` from validated parameters."""
    mu, family = params["mass_ratio"], params["family"]
    rtol, atol = params["rtol"], params["atol"]
    settings = CorrectorSettings(params["tol"], max_iterations, rtol, atol)
    classifier = EventClassifier(params["max_resonance_order"], params["max_distance"])
    members = []

    def add(orbit, s):
        members.append(FamilyMember.from_orbit(orbit, s, rtol, atol))
        if progress:
            progress(members[-1])
        return members[-1]

    def finish(stop):
        warnings = (f"{family}-period family, mu = {mu!r}: {stop.reason}",) \
            if stop.kind == "failure" else ()
        issue_warnings(warnings, ContinuationWarning, stacklevel=5)
        return Family(mu, family, tuple(members), stop.kind, stop.reason, stop.resonance,
                      params, warnings, stop.event)

    orbit = correct_orbit(params["seed_state"], params["seed_period"], mu, fix="jacobi",
                          tol=settings.tol, rtol=rtol, atol=atol,
                          max_iterations=max(settings.max_iterations, SEED_MAX_ITERATIONS))
    add(orbit, 0.0)
    stop = classifier.first_member(orbit)
    if stop:
        return finish(stop)
    corrector = functools.partial(_corrector, settings=settings)
    step_checks = [arclength.neighbourhood_problem, classifier.step_problem]
    if params["max_jacobi_change"] is not None:
        step_checks.insert(0, arclength.jacobi_change_problem(params["max_jacobi_change"]))
    controller = StepController(params["step"], corrector, step_checks)
    tau, s = arclength.tangent(orbit), 0.0
    rate = arclength.jacobi_slope(orbit, tau)
    while len(members) < params["count"]:
        try:
            new, ds = controller.advance(orbit, tau)
        except StepUnderflow as exc:
            return finish(classifier.failure_stop(exc.step, len(members), orbit, exc.cause))
        tau_new = arclength.tangent(new, previous=tau)
        rate_new = arclength.jacobi_slope(new, tau_new)
        event = classifier.classify(orbit, new, (rate, rate_new))
        if event is not None:
            return finish(_end_at(event, classifier, orbit, new, tau, s, ds, corrector, add,
                                  len(members)))
        s += ds
        stop = classifier.distance_stop(len(members), add(new, s))
        if stop:
            return finish(stop)
        tau, orbit, rate = tau_new, new, rate_new
        controller.accepted(new)
    return finish(classifier.count_stop(params["count"], members[-1]))


def _corrector(orbit, tau, ds, settings):
    # looked up at call time, so that a test can replace the corrector
    return arclength.corrector_step(orbit, tau, ds, settings)


def _mirror_image(orbit):
    """How far a planar orbit is from its mirror image under the reflection
    (x, y, vx, vy, t) -> (x, -y, -vx, vy, -t) (L4 <-> L5): the
    :class:`~orbits.periodic.symmetric.OrbitMatch` of
    :func:`~orbits.periodic.symmetric.image_distance` on the orbit lifted to z = 0 (distance 0
    for an orbit crossing the x-axis perpendicularly; the defect vector changes sign as a
    family passes through such an orbit)."""
    from ..periodic.symmetric import image_distance

    x, y, vx, vy = orbit.state
    return image_distance([x, y, 0.0, vx, vy, 0.0], orbit.period, orbit.mass_ratio, "xz-plane")


def _end_at(event, classifier, orbit, new, tau, s, ds, corrector, add, count):
    """Append the last member of a family ended by ``event`` on the step ``orbit`` -> ``new``
    (``count`` members so far, ``orbit`` at arclength ``s``, step ``ds``) and return the stop."""
    if event.kind == "crossing":
        target = event.critical.value
        located, s_located, _ = arclength.locate(
            orbit, new, ds, lambda o: classifier.indices(o)[event.component] - target,
            lambda s_trial: corrector(orbit, tau, s_trial))
        return classifier.crossing_stop(event.critical, count, add(located, s + s_located))
    if event.kind == "turning":
        # dC/ds changes sign on this step: the turning point is located on it like a crossing,
        # by the signed mirror defect when the step passes through an x-axis-symmetric orbit
        # (a pitchfork: there the null space of the tangent system is two-dimensional and
        # dC/ds is ill-conditioned), else by dC/ds itself (a fold)
        reference = _mirror_image(orbit).defect
        tolerance = 0.0
        if float(_mirror_image(new).defect @ reference) < 0.0:
            def g(o):
                return float(_mirror_image(o).defect @ reference)
            # the defect vanishes along the whole symmetric family crossing there: the first
            # trial that reaches it is the pitchfork
            tolerance = MIRROR_TOLERANCE
        else:
            def g(o):
                return arclength.jacobi_rate(o, tau)
        located, s_located, _ = arclength.locate(
            orbit, new, ds, g, lambda s_trial: corrector(orbit, tau, s_trial),
            tolerance=tolerance)
        add(located, s + s_located)
        return classifier.turning_stop(count, located, _mirror_image(located).distance)
    add(new, s + ds)
    return classifier.touch_stop(event, count, new)
