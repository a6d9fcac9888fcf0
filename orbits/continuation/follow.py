"""The L4 families on the one continuation loop: every family about L4 (long, short, vertical,
the branch from the vertical family or another branch) followed by pseudo-arclength
continuation, with both stability indices of every member and its bifurcations located, and
the CR3BP's own stops.

Planar families (long, short) are continued as 6-states with z = vz = 0, the invariant plane of
the spatial problem, so that their members carry the out-of-plane index as well
(:func:`.planar.follow_family` is that run with the stops of a planar family); branch
switching is :mod:`.branches`.

The loop is :mod:`.loop` (:mod:`.arclength`'s step controller and corrector (symmetric half-period shooting
for z-symmetric families, general shooting otherwise, with the
:class:`~.events.EventClassifier`).  Every crossing of a critical stability index (multiplier
+1, -1, or ``exp(+-2 pi i p/q)`` with ``q <= max_resonance_order``) between two members is
located to 1e-10 in arclength and recorded as a :class:`~.family.Bifurcation`; the family goes
on through it unless its kind is in ``stop_at``.  Steps are shortened while an index would
change by more than 0.05 (or half its distance to the next critical value) without crossing it
(:meth:`.events.EventClassifier.step_problem`), so that close approaches are resolved.

Stop kinds (:data:`.events.STOP_KINDS`): 'count', 'max_distance', 'jacobi_range', 'collision'
(a member passes within ``collision_radius`` of a primary), 'turning' (C turns back: for a
planar family, by default for 'long' and 'short', a sign change of dC/ds located on the step;
otherwise only with 'turning' in ``stop_at``), 'bifurcation'/'resonance' (with that kind in
``stop_at``), 'reached_family' (:mod:`.reach`: a branch passes through an orbit with one of the
CR3BP's symmetries, a planar, z-symmetric or xz-plane/x-axis-symmetric family, located to 1e-10
in arclength and named; a family of reversible orbits crosses the plane; or a planar family
turns back at an orbit symmetric about the x-axis, a pitchfork where it meets its mirror image
about L5: the end of the short family at small mu) and 'failure' (no correction down to the
smallest step).  Each stop has its machine-readable ``stop_event`` (:data:`.events.EVENTS`).
"""

import math

import numpy as np

from ..model import cr3bp
from ..periodic.reversible import check_reversing
from ..periodic.correction import MIN_PERIOD, correct_orbit
from ..periodic.shooting import shooting_of
from ..periodic.symmetric import image_distance
from ..plumbing import checks
from ..plumbing.errors import ContinuationWarning, InputError
from ..plumbing.results import issue_warnings
from . import arclength
from . import bifurcation as bif
from . import loop, reach
from .arclength import MIN_STEP_FRACTION, StepController, StepUnderflow
from .events import STOP_EVENTS, EventClassifier, kind_of
from .families import FAMILIES
from .family import Bifurcation, Family, Member

def follow_spatial_family(mass_ratio, family, seed_state, seed_period, count=60, step=0.05,
                          symmetric=None, max_resonance_order=4, stop_at=(),
                          max_distance=None, jacobi_range=None, collision_radius=1e-3,
                          start=None, tol=1e-11, max_iterations=10, rtol=1e-13, atol=1e-13,
                          progress=None, known=None, reach_family=None, turning=None,
                          max_jacobi_change=None, *, _stacklevel=5):
    """Follow a spatial family of periodic orbits about L4.

    Parameters
    ----------
    mass_ratio : float
        0 < mu < Routh's value.
    family : str
        Label of the family ('long', 'short', 'vertical', 'axial', ...): any non-empty string.
    seed_state, seed_period : array_like (6,), float
        Guess of the first member (corrected at fixed Jacobi constant); e.g. the series orbit
        of :func:`orbits.series.models.build_vertical_model` or a planar series orbit with z = 0.
        The period is at least :data:`orbits.periodic.correction.MIN_PERIOD`.  Not read when
        ``start`` is given.
    count : int
        Maximum number of members.
    step : float
        Initial and largest pseudo-arclength step in (X0, T) (halved on failure down to 1/1024
        of it, grown by 1.5 after easy corrections; see :meth:`.events.EventClassifier.step_problem`).
    symmetric : bool or {'xz-plane', 'x-axis'}, optional
        Use the half-period z-symmetric corrector (default: the family's in
        :data:`.families.FAMILIES`, True for 'vertical'), or follow a
        family of orbits with that reversing symmetry (:mod:`orbits.periodic.reversible`; the
        seed must lie near the symmetry's fixed set).
    max_resonance_order : int
        Critical values ``cos(2 pi p / q)`` with ``q <= max_resonance_order`` are located.
    stop_at : iterable of {'bifurcation', 'resonance', 'turning'}
        Kinds that end the family (the others are recorded and passed; see ``turning`` for
        the planar families).
    max_distance : float, optional
        Stop after the first member reaching this distance from L4.
    jacobi_range : (float, float), optional
        Stop after the first member outside [low, high].
    collision_radius : float
        Stop at a member passing closer than this to a primary (nondimensional).
    start : (PeriodicOrbit, ndarray (7,)), optional
        Start from this corrected orbit and tangent instead of correcting the seed (branch
        switching, :func:`.branches.switch_branch`; then ``reach_family`` defaults to True).
    tol, max_iterations, rtol, atol
        Corrector threshold and updates, integrator tolerances ((0, 1e-8]).
    progress : callable, optional
        Called with each new :class:`Member`.
    known : dict, optional
        ``{label: [(state, period), ...]}``: orbits of known families that a branch reaching a
        z-symmetric family is matched against (up to a phase shift) to name it.
    reach_family : bool, optional
        Watch for 'reached_family' (default: when ``start`` is given, i.e. for a branch); for
        a family of reversible orbits, its crossing of the plane (z = 0).
    turning : bool, optional
        For a planar family (a seed with z = vz = 0, general corrector): end where ``dC/ds``
        changes sign, located on the step (default: for the families of
        :data:`.families.FAMILIES` that say so, 'long' and 'short', and with 'turning' in
        ``stop_at``): 'reached_family' at an orbit symmetric about the x-axis (a pitchfork
        where the family meets its mirror image about L5, :func:`.reach.planar_turning`; the
        end of the short family at small mu), elsewhere a fold: 'turning'.
    max_jacobi_change : float, optional
        Largest change of the Jacobi constant between two members (> 0): a longer step is
        shortened.

    Returns
    -------
    Family
    """
    mu = cr3bp.check_mass_ratio(mass_ratio, l4=True)
    if not isinstance(family, str) or not family:
        raise InputError(f"family must be a non-empty string (a label: 'long', 'short', "
                         f"'vertical', 'axial', ...), got {checks.shown(family)}")
    if start is None:  # the seed is only read without a start
        seed_state = checks.check_finite("seed_state", seed_state)
        if seed_state.shape != (6,):
            raise InputError(f"seed_state must be six numbers (x, y, z, vx, vy, vz), got "
                             f"shape {seed_state.shape}")
        seed_period = checks.check_number("seed_period", seed_period, low=MIN_PERIOD)
    count = checks.check_integer("count", count, low=1)
    step = checks.check_positive("step", step)
    max_resonance_order = checks.check_integer("max_resonance_order", max_resonance_order, low=2)
    stop_at = tuple(stop_at)
    for kind in stop_at:
        if kind not in ("bifurcation", "resonance", "turning"):
            raise InputError(f"stop_at must hold 'bifurcation', 'resonance' or 'turning', got "
                             f"{kind!r}")
    if jacobi_range is not None:
        low, high = (checks.check_number("jacobi_range", v) for v in jacobi_range)
        if not low < high:
            raise InputError(f"jacobi_range must be (low, high) with low < high, got "
                             f"{jacobi_range!r}")
        jacobi_range = (low, high)
    collision_radius = checks.check_number("collision_radius", collision_radius, low=0.0)
    if max_jacobi_change is not None:
        max_jacobi_change = checks.check_positive("max_jacobi_change", max_jacobi_change)
    spec = FAMILIES.get(family)  # None for a branch or a family of the caller's
    if symmetric is None:
        symmetric = spec is not None and spec.symmetric
    elif isinstance(symmetric, str):
        symmetric = check_reversing(symmetric)
    else:
        symmetric = bool(symmetric)
    settings = arclength.CorrectorSettings(checks.check_tolerance("tol", tol),
                                     checks.check_integer("max_iterations", max_iterations),
                                     rtol, atol, symmetric)
    params = dict(mass_ratio=mu, family=family, count=count, step=step, symmetric=symmetric,
                  max_resonance_order=max_resonance_order, stop_at="+".join(stop_at) or "none",
                  max_distance=max_distance, jacobi_range=jacobi_range,
                  collision_radius=collision_radius, tol=tol, rtol=rtol, atol=atol,
                  max_jacobi_change=max_jacobi_change)
    if start is None:
        params["seed_state"] = [float(v) for v in seed_state]
        params["seed_period"] = float(seed_period)
        shooting = shooting_of(symmetric)
        orbit = correct_orbit(seed_state, seed_period, mu, tol=tol, rtol=rtol, atol=atol,
                              symmetry=None if shooting == "full" else shooting)
        tau = arclength.tangent(orbit, symmetric)
    else:
        orbit, tau = start
    run = _Run(mu, family, params, settings, max_resonance_order, stop_at, progress, known,
               max_jacobi_change)
    run.stacklevel = _stacklevel  # a 'failure' warning points at the caller
    # a planar family: a seed in the plane z = vz = 0 (its correction may leave rounding noise
    # in z and vz, 1e-23 for the linear seed of the Sun-Jupiter short family)
    run.planar = start is None and symmetric is False and \
        not np.any(np.asarray(seed_state, dtype=float)[[2, 5]])
    if run.planar and ((spec is not None and spec.turning) or "turning" in stop_at
                       if turning is None else bool(turning)):
        run.turning = True
        params["turning"] = True
    return run.go(orbit, tau, step, count, max_distance, jacobi_range, collision_radius,
                  branch=start is not None if reach_family is None else bool(reach_family))


class _Run:
    """State of one continuation: members, bifurcations and the stop."""

    def __init__(self, mu, family, params, settings, max_order, stop_at, progress, known,
                 max_jacobi_change=None):
        self.mu, self.family, self.params = mu, family, params
        self.max_jacobi_change = max_jacobi_change
        self.settings, self.max_order, self.stop_at = settings, max_order, stop_at
        self.progress, self.known = progress, known
        self.members, self.bifurcations = [], []
        self.defects, self.reached = None, ""
        self.planar = self.turning = False
        self.stacklevel = 5

    def add(self, orbit, s):
        self.members.append(Member.from_orbit(orbit, s))
        if self.progress:
            self.progress(self.members[-1])
        return self.members[-1]

    def finish(self, kind, reason, event=None):
        warnings = (f"{self.family} family, mu = {self.mu!r}: {reason}",) \
            if kind == "failure" else ()
        issue_warnings(warnings, ContinuationWarning, stacklevel=self.stacklevel)
        return Family(self.mu, self.family, tuple(self.members), tuple(self.bifurcations),
                      kind, reason, self.params, warnings, self.reached,
                      STOP_EVENTS.get(kind) if event is None else event)

    def corrector(self, orbit, tau, ds):
        return arclength.corrector_step(orbit, tau, ds, self.settings)

    def go(self, orbit, tau, step, count, max_distance, jacobi_range, radius, branch):
        # the last step the controller tries before it fails is not held back by the indices
        self.classifier = EventClassifier(self.max_order, 2.0 * MIN_STEP_FRACTION * step)
        checks_ = [arclength.neighbourhood_problem, self.classifier.step_problem]
        if self.max_jacobi_change is not None:
            checks_.insert(0, arclength.jacobi_change_problem(self.max_jacobi_change))
        controller = StepController(step, self.corrector, checks_)
        jacobi_sign = 0.0
        rate = arclength.jacobi_slope(orbit, tau) if self.turning else 0.0
        self.add(orbit, 0.0)
        walk = loop.steps(orbit, tau, controller, self.settings.symmetric)
        while len(self.members) < count:
            try:
                step_ = next(walk)
            except StepUnderflow as exc:
                return self.finish("failure", f"the correction failed at the smallest step "
                                              f"{exc.step:.3g} after {len(self.members)} members "
                                              f"(C = {self.members[-1].jacobi_constant:.12g}): "
                                              f"{exc.cause}")
            orbit, new, tau, ds, s = (step_.old, step_.new, step_.tangent, step_.length,
                                      step_.arclength)
            if self.turning:
                rate_new = arclength.jacobi_slope(new, step_.new_tangent)
                # the turning point ends the family (first): dC/ds changes sign on the step,
                # or C itself turns back (near a pitchfork the tangent, ill-conditioned, can
                # swing round so that dC/ds keeps its sign)
                back = jacobi_sign * (new.jacobi_constant - orbit.jacobi_constant) < 0.0
                if rate * rate_new < 0.0 or back:
                    return self.turn(orbit, new, tau, ds, s)
                rate = rate_new
            stop = self.record_crossings(step_)
            if stop:  # the located orbit is the last member
                self.add(stop[2].orbit, stop[2].member.arclength)
                return self.finish(*stop[:2], stop[2].event)
            stop = self.reach(orbit, new, tau, ds, s) if branch else None
            if stop:
                self.add(*stop[2:])
                return self.finish(*stop[:2])
            change = new.jacobi_constant - orbit.jacobi_constant
            member = self.add(new, s + ds)
            if jacobi_sign and change * jacobi_sign < 0.0 and "turning" in self.stop_at \
                    and not self.turning:  # (a planar family's turning is located above)
                return self.finish("turning", f"the Jacobi constant turns back at member "
                                              f"{len(self.members) - 2} (C = "
                                              f"{orbit.jacobi_constant:.12g})")
            jacobi_sign = math.copysign(1.0, change) if change else jacobi_sign
            stop = self.limits(member, new, max_distance, jacobi_range, radius, branch)
            if stop:
                return self.finish(*stop)
        last = self.members[-1]
        return self.finish("count", f"{count} members computed (the last at C = "
                                    f"{last.jacobi_constant:.12g}, z amplitude "
                                    f"{last.z_amplitude:.6g})")

    def record_crossings(self, step_):
        """Record every critical value crossed on the step (:func:`.loop.crossings`); the stop
        (kind, reason, the Bifurcation) if one of their kinds is in ``stop_at``."""
        orbit, new, tau = step_.old, step_.new, step_.tangent
        for crossing in loop.crossings(step_, self.classifier, self.corrector):
            located, c, j = crossing.orbit, crossing.critical, crossing.component
            member = Member.from_orbit(located, step_.arclength + crossing.arclength)
            kind = kind_of(c)
            c_old, c_loc = orbit.jacobi_constant, located.jacobi_constant
            if c.q == 1 and (c_loc - c_old) * (new.jacobi_constant - c_loc) < 0.0:
                kind = "turning point (+1 at an extremum of C)"  # a fold, no new family
            elif c.q == 1 and isinstance(self.settings.symmetric, str):
                kind = bif.reversible_kind(located, tau, self.settings.symmetric)
            self.bifurcations.append(Bifurcation(kind, c.p, c.q, j, member, len(self.members),
                                                 crossing.bracket, tau, located))
            group = "bifurcation" if c.q <= 2 else "resonance"
            if group in self.stop_at:  # crossings further along the step lie beyond the end
                return (group, f"{kind} (index {j + 1} = {member.indices[j]:.10g}) at C = "
                               f"{member.jacobi_constant:.12g}, T = {member.period:.12g}, "
                               f"z amplitude {member.z_amplitude:.6g}; stopped there",
                        self.bifurcations[-1])
        return None

    def reach(self, orbit, new, tau, ds, s):
        """The 'reached_family' stop (kind, reason, located orbit, arclength) if the step
        passes through an orbit with one of the CR3BP's symmetries (:mod:`.reach`), or if a
        family of reversible orbits crosses the plane (:func:`.reach.plane_stop`)."""
        if isinstance(self.settings.symmetric, str):
            stop = reach.plane_stop(orbit, new, tau, ds, s, self.settings, len(self.members))
            self.reached = stop[0] if stop else ""
            return ("reached_family", *stop[1:]) if stop else None
        old = reach.defects(orbit) if self.defects is None else self.defects
        self.defects = reach.defects(new)
        if len(self.members) < reach.REACH_GRACE:
            return None
        for g in reach.sign_changes(old, self.defects):
            if g == "z" and self.planar:
                continue  # every planar orbit is z-symmetric: the defect is rounding noise
            d_old, d_new = old[g].distance, self.defects[g].distance
            s_loc = ds * d_old / (d_old + d_new)  # where the defect vanishes, interpolated
            fork = None if g == "z" else reach.locate_pitchfork(
                orbit if d_old <= d_new else new, g, self.settings)
            if fork is not None:  # located on the symmetric family, which is regular there
                located, bracket, fork_tangent, j = fork
                where = (f"the pitchfork located on the symmetric family to an arclength "
                         f"bracket of {bracket:.1e}, index {j + 1} = "
                         f"{located.stability.indices[j]:.12g}")
            else:
                ref = old[g].defect
                located, s_loc, bracket = arclength.locate(
                    orbit, new, ds,
                    lambda o, g=g, ref=ref: float(image_distance(o.state, o.period, self.mu,
                                                                 g).defect @ ref),
                    lambda trial: self.corrector(orbit, tau, trial))
                where = f"branch arclength bracket {bracket:.1e}"
            symmetric = image_distance(located.state, located.period, self.mu, g).distance
            if symmetric > reach.SYMMETRIC_TOLERANCE:
                continue  # a sign change of a defect that does not vanish: not a family
            member = Member.from_orbit(located, s + s_loc)
            if fork is not None:
                self.bifurcations.append(Bifurcation(
                    f"pitchfork ({g})", 0, 1, j, member, len(self.members), bracket,
                    fork_tangent, located))
            label, known, err = reach.name(located, g, member.z_amplitude, self.known)
            self.reached = label
            match = f" (matches a known orbit to {err:.1e})" if known else ""
            return ("reached_family",
                    f"the branch reaches {label}{match} at C = {member.jacobi_constant:.12g}, "
                    f"T = {member.period:.12g}, z amplitude {member.z_amplitude:.6g} (member "
                    f"{len(self.members)}: symmetric to {symmetric:.1e}, {where}); stopped "
                    f"there", located, s + s_loc)
        return None

    def turn(self, orbit, new, tau, ds, s):
        """The stop of a planar family at the turning point of C on the step (see
        :func:`.reach.planar_turning`); the located orbit is the last member."""
        located, s_loc, bracket, fork, symmetric = reach.planar_turning(orbit, new, tau, ds,
                                                                        self.settings)
        n = len(self.members)
        member = self.add(located, s + s_loc)
        where = (f"C = {member.jacobi_constant:.12g}, T = {member.period:.12g}, in-plane index "
                 f"{member.in_plane_index:.12g}, out-of-plane index "
                 f"{member.out_of_plane_index:.12g}")
        if fork is None:
            return self.finish("turning", f"the Jacobi constant turns back at member {n} "
                                          f"({where}; located on the step to an arclength "
                                          f"bracket of {bracket:.1e}): a fold, where the "
                                          f"nontrivial multipliers meet +1 (not symmetric: "
                                          f"{symmetric:.1e} from its mirror image); stopped "
                                          f"there")
        self.bifurcations.append(Bifurcation("pitchfork (x-axis)", 0, 1, fork[1], member, n,
                                             bracket, fork[0], located))
        self.reached = (f"the {self.family} family of L5 (the mirror image of L4's), at a "
                        f"pitchfork of a family of orbits symmetric about the x-axis")
        return self.finish("reached_family",
                           f"the Jacobi constant turns back at an orbit symmetric about the "
                           f"x-axis (member {n}: symmetric to {symmetric:.1e}): the family "
                           f"meets {self.reached}, at {where} (the pitchfork located on the "
                           f"symmetric family to an arclength bracket of {bracket:.1e}, where "
                           f"the in-plane multipliers meet +1); stopped there", "pitchfork")

    def limits(self, member, orbit, max_distance, jacobi_range, radius, branch):
        n = len(self.members) - 1
        if member.min_distance < radius:
            return ("collision", f"member {n} passes {member.min_distance:.3g} from a "
                                 f"primary (< collision radius {radius:g})")
        if max_distance is not None and member.max_distance >= max_distance:
            return ("max_distance", f"member {n} reaches distance {member.max_distance:.6g} "
                                    f">= {max_distance:g} from L4")
        if jacobi_range is not None and not jacobi_range[0] <= member.jacobi_constant \
                <= jacobi_range[1]:
            return ("jacobi_range", f"member {n} has C = {member.jacobi_constant:.12g} outside "
                                    f"[{jacobi_range[0]:g}, {jacobi_range[1]:g}]")
        return None
