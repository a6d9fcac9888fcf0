"""The one pseudo-arclength loop, for any model: accepted steps along a family and the critical
stability indices crossed on each, located.

Nothing here assumes the CR3BP: the orbits are :class:`~orbits.periodic.PeriodicOrbit` of any
model (the monodromy gives one stability index per nontrivial multiplier pair,
``orbit.stability.indices``), the steps come from :class:`.arclength.StepController` and the
tangents from :func:`.arclength.tangent`.  The L4 families (:mod:`.follow`) add the CR3BP's own
stops (distances, symmetric orbits, the turning point of a planar family) on top of these two
functions; a model of its own (the Henon-Heiles system of the tests) uses them as they are.
"""

from dataclasses import dataclass

import numpy as np

from . import arclength
from .arclength import unknowns
from .events import Critical


@dataclass(frozen=True)
class Step:
    """One accepted pseudo-arclength step from ``old`` to ``new``.

    Attributes
    ----------
    old, new : PeriodicOrbit
        The members at both ends.
    tangent, new_tangent : ndarray (n + 1,)
        Unit tangents in (X0, T) at ``old`` and ``new`` (``new_tangent`` oriented along
        ``tangent``).
    length : float
        Pseudo-arclength of the step.
    arclength : float
        Pseudo-arclength of ``old`` from the first member.
    """

    old: object
    new: object
    tangent: np.ndarray
    new_tangent: np.ndarray
    length: float
    arclength: float


def steps(orbit, tangent, controller, symmetric=False):
    """The accepted steps of a family from the corrected member ``orbit`` along ``tangent``.

    Parameters
    ----------
    orbit : PeriodicOrbit
        The first member.
    tangent : ndarray (n + 1,)
        Its unit tangent in (X0, T), pointing the way to go.
    controller : StepController
        Predictor-corrector with its step checks (:class:`.arclength.StepController`).
    symmetric : bool or str
        The shooting of the corrector (:class:`.arclength.CorrectorSettings`), for the
        tangents.

    Yields
    ------
    Step
        One per accepted member, endlessly: the caller stops when its own conditions are met.

    Raises
    ------
    StepUnderflow
        No acceptable member down to the controller's smallest step.
    """
    s = 0.0
    while True:
        new, ds = controller.advance(orbit, tangent)
        new_tangent = arclength.tangent(new, symmetric, tangent)
        yield Step(orbit, new, tangent, new_tangent, ds, s)
        s += ds
        controller.accepted(new)
        orbit, tangent = new, new_tangent


@dataclass(frozen=True)
class Crossing:
    """A critical stability index crossed on a step, located.

    Attributes
    ----------
    critical : Critical
        The critical value ``cos(2 pi p / q)``.
    component : int
        Which index of ``orbit.stability.indices`` crosses it.
    orbit : PeriodicOrbit
        The located orbit.
    arclength : float
        Its pseudo-arclength from the start of the step.
    bracket : float
        Width of the final arclength bracket (below 1e-10 when located).
    """

    critical: Critical
    component: int
    orbit: object
    arclength: float
    bracket: float


def crossings(step, classifier, corrector):
    """Every critical value crossed on ``step`` by a stability index, located on the
    arclength (:func:`.arclength.locate`), nearest to ``step.old`` first.

    Parameters
    ----------
    step : Step
    classifier : EventClassifier
        The critical values watched.
    corrector : callable
        ``corrector(orbit, tangent, ds)``: the member at arclength ``ds`` from ``orbit``.

    Yields
    ------
    Crossing
        Lazily: a caller that stops at a crossing does not locate the ones beyond it.
    """
    old, new = step.old, step.new
    if old.stability.complex_quadruplet and new.stability.complex_quadruplet:
        return  # the real part of a complex quadruplet: no multiplier on the circle
    for _, j, c in classifier.crossings(old.stability.indices, new.stability.indices):
        located, s_loc, bracket = arclength.locate(
            old, new, step.length, lambda o, j=j, c=c: o.stability.indices[j] - c.value,
            lambda trial: corrector(old, step.tangent, trial),
            refuse=off_family(old, new, step.length, j))
        yield Crossing(c, j, located, s_loc, bracket)


def off_family(orbit, new, ds, component):
    """``refuse(trial)`` for :func:`.arclength.locate` on the step ``orbit`` -> ``new`` (length
    ``ds``) where index ``component`` crosses: True for a trial orbit that left the family
    followed, i.e. farther than twice the step from ``orbit`` in (X0, T), or whose other index
    lies on the other side of +1 than at both ends of the step (the trial slid onto a crossing
    family, as near the pitchfork where the L4 short family meets the L5 one)."""
    others = [k for k in range(len(orbit.stability.indices)) if k != component]
    sides = [(k, orbit.stability.indices[k] - 1.0) for k in others
             if (orbit.stability.indices[k] - 1.0) * (new.stability.indices[k] - 1.0) > 0.0]

    def refuse(trial):
        if np.linalg.norm(unknowns(trial) - unknowns(orbit)) > 2.0 * abs(ds):
            return True
        return any(a * (trial.stability.indices[k] - 1.0) < 0.0 for k, a in sides)
    return refuse
