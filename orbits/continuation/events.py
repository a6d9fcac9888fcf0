"""Stop events of a family continuation: resonances, bifurcations, turning points, distance,
count and failure, each a named :class:`Stop` with a sentence saying where and why.

The classifier works on the vector of stability indices of a member (one index for a planar
orbit; a spatial orbit would give one per nontrivial multiplier pair), so every test below is
applied to each index in turn.

Critical values
---------------
A nontrivial multiplier pair ``exp(+-i theta)`` on the unit circle has the stability index
``nu = cos theta``.  The continuation stops where ``theta / 2 pi`` crosses ``p / q`` with
``q <= max_resonance_order``, i.e. where ``nu`` crosses ``cos(2 pi p / q)``: ``q = 1``
(``nu = +1``: fold or branch point), ``q = 2`` (``nu = -1``: period doubling), ``q >= 3``
(a resonance where q-fold orbits bifurcate).
"""

from dataclasses import dataclass
import math

import numpy as np

#: The kinds of ending of :func:`orbits.continuation.follow_family` (``Family.stop_kind``).
STOP_KINDS = ("count", "max_distance", "bifurcation", "resonance", "turning", "failure")
#: The machine-readable events that end a family or that it passes (``stop_event`` of a
#: family, ``event`` of a located bifurcation), the same for planar and spatial runs; a
#: resonance is written ``resonance p/q``.
EVENTS = ("count", "max-distance", "jacobi-range", "collision", "fold", "pitchfork",
          "branch-point", "period-doubling", "resonance p/q", "reached-family", "failure")

#: Resonance orders whose crossing is a bifurcation of the family itself (multipliers +1, -1);
#: higher orders are resonances.
BIFURCATION_ORDER = 2
#: A first member whose index is this close to a critical value already sits on it.
ON_CRITICAL_TOLERANCE = 1e-9
#: A stability index this close to +-1 is a bifurcation reached (the step is not allowed to
#: skip past it, so the family ends there).
TOUCH_DISTANCE = 1e-4
#: Members allowed within :data:`TOUCH_DISTANCE` of +1 while the continuation looks for the
#: turning point (or crossing) that a close approach to +1 announces; then the touch ends it.
#: An index tangent to +1 does not change sign: where a family meets its mirror image at a
#: pitchfork (the L4 short family at small mu, which joins the L5 one at an x-axis-symmetric
#: orbit) only the turning of the Jacobi constant marks the end.
TOUCH_MEMBERS = 40
#: A located turning point this close (relative distance, see
#: :func:`orbits.periodic.symmetric.image_distance`) to its own mirror image is symmetric.  At
#: the pitchfork the corrector's system is nearly singular (the symmetric family crosses), so
#: the located orbit is symmetric only to a few 1e-6 (Sun-Jupiter short family: 4.6e-6), while
#: the members one step before it are 5e-3 away (the defect grows by 0.84 per unit arclength).
MIRROR_TOLERANCE = 1e-4
#: Largest change of a stability index per step, unless the step crosses a critical value.
MAX_INDEX_CHANGE = 0.05
#: ... and at most this fraction of the index's distance to the nearest critical value.
GAP_FRACTION = 0.5


@dataclass(frozen=True)
class Critical:
    """A critical stability index ``value = cos(2 pi p / q)`` (``theta / 2 pi = p / q``)."""

    value: float
    p: int
    q: int

    @property
    def kind(self):
        """'bifurcation' for the multipliers +1 and -1, 'resonance' for q >= 3."""
        return "bifurcation" if self.q <= BIFURCATION_ORDER else "resonance"


def critical_event(critical):
    """The event (:data:`EVENTS`) of crossing a critical value: 'branch-point' (+1),
    'period-doubling' (-1) or 'resonance p/q'."""
    if critical.q == 1:
        return "branch-point"
    if critical.q == 2:
        return "period-doubling"
    return f"resonance {critical.p}/{critical.q}"


def event_of(label):
    """The event (:data:`EVENTS`) of a bifurcation's label ('branch point', 'pitchfork
    (xz-plane)', 'turning point (+1 at an extremum of C)', 'resonance 1/3', ...)."""
    for start, event in (("branch point", "branch-point"), ("period doubling", "period-doubling"),
                         ("pitchfork", "pitchfork"), ("turning point", "fold")):
        if label.startswith(start):
            return event
    return label  # 'resonance p/q'


@dataclass(frozen=True)
class Stop:
    """Why a continuation ended: ``kind`` (one of :data:`STOP_KINDS`), a sentence, the
    crossed ``(p, q)`` for a bifurcation or resonance, and the event (:data:`EVENTS`)."""

    kind: str
    reason: str
    resonance: tuple = None
    event: str = ""


@dataclass(frozen=True)
class Event:
    """A step that ends the family: ``kind`` is 'crossing' (a critical value crossed between
    the two members, to be located), 'turning' (the Jacobi constant turns back) or 'touch' (an
    index within :data:`TOUCH_DISTANCE` of +-1); ``component`` is the index concerned."""

    kind: str
    critical: Critical = None
    component: int = 0


def resonance_values(max_order):
    """Every critical value ``cos(2 pi p / q)`` for reduced p/q in [0, 1/2], q <= max_order,
    ordered by q (so the multipliers +1 and -1 come first)."""
    out = []
    for q in range(1, max_order + 1):
        for p in range(0, q // 2 + 1):
            if math.gcd(p, q) == 1:
                out.append(Critical(math.cos(2.0 * math.pi * p / q), p, q))
    return tuple(out)


def planar_indices(orbit):
    """The stability indices of a planar orbit: ``[nu]``, ``nu = (trace M - 2) / 2``."""
    return np.array([orbit.stability.index])


def _crossing_text(critical):
    if critical.q == 1:
        return "the nontrivial multipliers reach +1 (fold or branch point of the family)"
    if critical.q == 2:
        return "the nontrivial multipliers reach -1 (period-doubling bifurcation)"
    return (f"theta/2pi crosses the resonance {critical.p}/{critical.q} "
            f"({critical.q}-fold orbits bifurcate)")


class EventClassifier:
    """Classifies each accepted step of a continuation (stateful: it remembers the direction
    in which the Jacobi constant moves).

    Parameters
    ----------
    max_resonance_order : int
        Critical values ``cos(2 pi p / q)`` with ``q <= max_resonance_order`` stop the family.
    max_distance : float or None
        A member reaching this maximum distance from L4 ends the family.
    indices : callable
        ``indices(orbit) -> ndarray (k,)``, the stability indices followed
        (default :func:`planar_indices`).
    """

    def __init__(self, max_resonance_order, max_distance=None, indices=planar_indices):
        self.critical = resonance_values(max_resonance_order)
        self.multipliers = tuple(c for c in self.critical if c.q <= BIFURCATION_ORDER)
        self.max_distance = max_distance
        self.indices = indices
        self._jacobi_sign = 0.0
        self._touches = 0

    def first_member(self, orbit):
        """A :class:`Stop` if the first (corrected) orbit already sits on a critical value (or
        has left the unit circle), else None."""
        for nu in self.indices(orbit):
            for c in self.critical:
                if abs(nu - c.value) < ON_CRITICAL_TOLERANCE or \
                        (c.q <= BIFURCATION_ORDER and abs(nu) > 1.0):
                    return Stop(c.kind, f"the first member already sits on theta/2pi = "
                                        f"{c.p}/{c.q} (stability index {nu:.6g})", (c.p, c.q),
                                critical_event(c))
        return None

    def step_problem(self, old, new, ds=None):
        """Why the step from ``old`` to ``new`` (of length ``ds``, unused) must be shortened, or
        None.

        A step may cross a critical value (it is located afterwards) but must not change an
        index by more than :data:`MAX_INDEX_CHANGE` or half its distance to the nearest
        critical value: a large step past a close approach could slide onto a crossing family
        unseen.
        """
        for nu_old, nu_new in zip(self.indices(old), self.indices(new)):
            gap = min(abs(nu_old - c.value) for c in self.critical)
            crosses = any((nu_old - c.value) * (nu_new - c.value) <= 0.0 for c in self.critical)
            allowed = max(min(MAX_INDEX_CHANGE, GAP_FRACTION * gap), TOUCH_DISTANCE)
            if not crosses and abs(nu_new - nu_old) > allowed:
                return f"stability index changed by {abs(nu_new - nu_old):.3g}"
        return None

    def classify(self, old, new, rates=None):
        """The :class:`Event` that ends the family at this accepted step, or None.

        ``rates`` = (dC/ds at ``old``, dC/ds at ``new``) (see
        :func:`orbits.continuation.arclength.jacobi_rate`): a turning point is then a sign
        change of dC/ds, which lies between the two members and can be located; without it,
        the Jacobi constant turning back between steps.  An index within
        :data:`TOUCH_DISTANCE` of -1 ends the family; of +1, only after
        :data:`TOUCH_MEMBERS` members there without a crossing or a turning point.
        """
        nu_old, nu_new = self.indices(old), self.indices(new)
        crossed = [(abs(a - c.value), j, c) for j, (a, b) in enumerate(zip(nu_old, nu_new))
                   for c in self.critical if (a - c.value) * (b - c.value) <= 0.0]
        if crossed:
            # the crossing nearest to the previous member is met first
            _, j, c = min(crossed, key=lambda item: item[0])
            return Event("crossing", c, j)
        change = new.jacobi_constant - old.jacobi_constant
        if rates is not None:
            if rates[0] * rates[1] < 0.0:
                return Event("turning")
        elif self._jacobi_sign and change * self._jacobi_sign < 0.0:
            return Event("turning")
        for j, nu in enumerate(nu_new):
            for c in self.multipliers:
                if abs(nu - c.value) < TOUCH_DISTANCE:
                    self._touches += c.q == 1
                    if c.q != 1 or self._touches > TOUCH_MEMBERS:
                        return Event("touch", c, j)
        if change != 0.0:
            self._jacobi_sign = math.copysign(1.0, change)
        return None

    # -- the stops, with the sentences of the family's stop_reason ---------------------------

    @staticmethod
    def crossing_stop(critical, index, member):
        """The located member ``member`` (number ``index``) sits on ``critical``."""
        return Stop(critical.kind,
                    f"{_crossing_text(critical)} at member {index}: "
                    f"C = {member.jacobi_constant:.12g}, T = {member.period:.12g}, max distance "
                    f"from L4 {member.max_distance:.6g}, stability index "
                    f"{member.stability_index:.9g}; stopped there", (critical.p, critical.q),
                    critical_event(critical))

    @staticmethod
    def turning_stop(index, orbit, mirror_distance=None):
        """The Jacobi constant turns back at member ``index`` (the orbit ``orbit``, located on
        the turning point when ``mirror_distance``, its relative distance from its mirror
        image about the x-axis, is given)."""
        where = (f"member {index} (C = {orbit.jacobi_constant:.12g}, T = {orbit.period:.12g}, "
                 f"stability index {orbit.stability.index:.9g}")
        if mirror_distance is None:
            return Stop("turning", f"the Jacobi constant turns back at {where}: a fold, where "
                                   "the nontrivial multipliers meet +1); stopped there",
                        event="fold")
        if mirror_distance < MIRROR_TOLERANCE:
            return Stop("turning", f"the Jacobi constant turns back at {where}, located on the "
                                   "turning point): the orbit is symmetric about the x-axis "
                                   f"(relative distance {mirror_distance:.1e} from its mirror "
                                   "image), so the family meets its mirror image, the "
                                   "corresponding family of L5, at a pitchfork of a family of "
                                   "x-axis-symmetric orbits, where the nontrivial multipliers "
                                   "meet +1; stopped there", event="pitchfork")
        return Stop("turning", f"the Jacobi constant turns back at {where}, located on the "
                               f"turning point): a fold, where the nontrivial multipliers meet "
                               f"+1 (not symmetric: {mirror_distance:.1e} from its mirror "
                               "image); stopped there", event="fold")

    def touch_stop(self, event, index, orbit):
        """Member ``index`` (the orbit ``orbit``) has an index within reach of +-1."""
        c = event.critical
        nu = self.indices(orbit)[event.component]
        return Stop("bifurcation", f"the nontrivial multipliers reach {'+1' if c.q == 1 else '-1'} "
                                   f"(stability index {nu:.9g}) at member {index}: "
                                   f"C = {orbit.jacobi_constant:.12g}, T = {orbit.period:.12g}; "
                                   "stopped there", (c.p, c.q), critical_event(c))

    def distance_stop(self, index, member):
        """A :class:`Stop` if member ``index`` reaches the maximum distance, else None."""
        if self.max_distance is not None and member.max_distance >= self.max_distance:
            return Stop("max_distance", f"member {index} reaches distance "
                                        f"{member.max_distance:.6g} >= {self.max_distance:g} "
                                        "from L4", event="max-distance")
        return None

    @staticmethod
    def count_stop(count, member):
        return Stop("count", f"{count} members computed (the last at C = "
                             f"{member.jacobi_constant:.12g}, max distance from L4 "
                             f"{member.max_distance:.6g})", event="count")

    @staticmethod
    def failure_stop(step, count, orbit, cause):
        """No correction at the smallest step ``step`` after ``count`` members."""
        return Stop("failure", f"the correction failed at the smallest step {step:.3g} after "
                               f"{count} members (C = {orbit.jacobi_constant:.12g}, "
                               f"T = {orbit.period:.12g}): {cause}", event="failure")
