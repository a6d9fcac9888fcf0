"""The events of a family continuation: the critical stability indices, the
:class:`EventClassifier` of the one loop (:mod:`.follow`), and the machine-readable names of
the stops and bifurcations.

The classifier works on the vector of nontrivial stability indices of a member (two for a
6-state orbit: the in-plane and the out-of-plane pair of a planar one), so every test below is
applied to each index in turn.

Critical values
---------------
A nontrivial multiplier pair ``exp(+-i theta)`` on the unit circle has the stability index
``nu = cos theta``.  The continuation locates every crossing of ``theta / 2 pi = p / q`` with
``q <= max_resonance_order``, i.e. of ``nu = cos(2 pi p / q)``: ``q = 1``
(``nu = +1``: fold or branch point), ``q = 2`` (``nu = -1``: period doubling), ``q >= 3``
(a resonance where q-fold orbits bifurcate).
"""
from dataclasses import dataclass
import math

#: The kinds of ending of a continuation (``Family.stop_kind``).
STOP_KINDS = ("count", "max_distance", "jacobi_range", "collision", "turning", "bifurcation",
              "resonance", "reached_family", "failure")
#: The machine-readable events that end a family or that it passes (``stop_event`` of a
#: family, ``event`` of a located bifurcation), the same for every family; a resonance is
#: written ``resonance p/q``.
EVENTS = ("count", "max-distance", "jacobi-range", "collision", "fold", "pitchfork",
          "branch-point", "period-doubling", "resonance p/q", "reached-family", "failure")
#: The event of each stop kind, where the kind decides it.
STOP_EVENTS = {"count": "count", "max_distance": "max-distance", "jacobi_range": "jacobi-range",
               "collision": "collision", "turning": "fold", "reached_family": "reached-family",
               "failure": "failure"}

#: Resonance orders whose crossing is a bifurcation of the family itself (multipliers +1, -1);
#: higher orders are resonances.
BIFURCATION_ORDER = 2
#: A stability index this close to a critical value sits on it (a located crossing): the gap
#: to that value does not hold the next step back.
TOUCH_DISTANCE = 1e-4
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


def resonance_values(max_order):
    """Every critical value ``cos(2 pi p / q)`` for reduced p/q in [0, 1/2], q <= max_order,
    ordered by q (so the multipliers +1 and -1 come first)."""
    out = []
    for q in range(1, max_order + 1):
        for p in range(0, q // 2 + 1):
            if math.gcd(p, q) == 1:
                out.append(Critical(math.cos(2.0 * math.pi * p / q), p, q))
    return tuple(out)



def kind_of(critical):
    """The label of a bifurcation: 'branch point' (+1), 'period doubling' (-1) or
    'resonance p/q'."""
    if critical.q == 1:
        return "branch point"
    if critical.q == 2:
        return "period doubling"
    return f"resonance {critical.p}/{critical.q}"


class EventClassifier:
    """What the continuation loop asks of each step: the critical values crossed (each to be
    located), and whether a step changes an index too much to be trusted.

    Parameters
    ----------
    max_resonance_order : int
        Critical values ``cos(2 pi p / q)`` with ``q <= max_resonance_order``.
    last_step : float
        The last step the step controller tries before it gives up: a step below it is not
        held back by the change of an index (see :meth:`step_problem`).
    """

    def __init__(self, max_resonance_order, last_step=0.0):
        self.critical = resonance_values(max_resonance_order)
        self.last_step = last_step

    def crossings(self, indices_old, indices_new):
        """The critical values crossed by each index component between two members:
        list of (distance from the old value, component, Critical), nearest first."""
        out = []
        for j, (a, b) in enumerate(zip(indices_old, indices_new)):
            for c in self.critical:
                if (a - c.value) * (b - c.value) < 0.0:
                    out.append((abs(a - c.value), j, c))
        return sorted(out, key=lambda item: item[0])

    def step_problem(self, old, new, ds):
        """Why the step from ``old`` to ``new`` (of length ``ds``) must be shortened, or None
        (a step check of :class:`.arclength.StepController`).

        A step may cross a critical value (it is located afterwards) but must not change an
        index by more than :data:`MAX_INDEX_CHANGE` or :data:`GAP_FRACTION` of its distance to
        the nearest critical value (a large step past a close approach could slide onto a
        crossing family unseen); for |index| > 2 a relative change suffices.

        A step below ``last_step`` is not held back at all (the neighbourhood check still
        applies): an index moving at a rate above about ``TOUCH_DISTANCE / last_step`` near a
        critical value (one it has just crossed, or one it approaches) would otherwise be
        limited to half its tiny gap, and one changing as a square root (at a Krein collision
        of the two pairs) by more than MAX_INDEX_CHANGE in any step; either way the steps would
        fall below the smallest (the Earth-Moon L1 halo family: at its fold C = 2.997843, near
        its 1/4 resonance and at the Krein collision at C = 2.940684).  A crossing such a step
        makes is still located; a close approach within it goes unresolved.
        """
        values = [c.value for c in self.critical]
        for a, b in zip(old.stability.indices, new.stability.indices):
            # a critical value the member sits on (a located crossing) does not hold it back
            gap = min((abs(a - v) for v in values if abs(a - v) > TOUCH_DISTANCE), default=1.0)
            crosses = any((a - v) * (b - v) < 0.0 for v in values)
            allowed = max(min(MAX_INDEX_CHANGE, GAP_FRACTION * gap), TOUCH_DISTANCE)
            if ds < self.last_step:
                allowed = math.inf
            if abs(a) > 2.0:  # far from every critical value: a relative change suffices
                allowed = max(allowed, MAX_INDEX_CHANGE * abs(a))
            if not crosses and abs(b - a) > allowed:
                return f"stability index changed by {abs(b - a):.3g}"
        return None
