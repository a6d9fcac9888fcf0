"""Periodic orbits about L4, planar or spatial: one differential corrector, monodromy and
stability, verification.

Modules
-------
conditions
    The phase, Jacobi, velocity-phase and pseudo-arclength conditions, and the integration
    noise that sets the convergence floor.
shooting
    The shooting equations: the full period, or half of it under a symmetry of the model.
newton
    The one Gauss-Newton engine (:func:`newton`) and its result :class:`PeriodicOrbit`.
correction
    :func:`correct_orbit`, the public entry: the Jacobi constant or the period held fixed, the
    full period or a symmetry.
stability, spatial_stability
    The stability indices of a 4x4 and a 6x6 monodromy.
symmetric, reversible
    Distances of an orbit from its symmetric images; guesses on the fixed set of a reversing
    symmetry (the pitchforks where the axial and planar families end).
verification
    Closure of an approximate orbit and its errors against the true orbit (:func:`verify_orbit`).
"""

from .conditions import EQUILIBRIUM_DISTANCE, closure_noise
from .correction import (FIXES, MAX_CORRECTION_TOLERANCE, MAX_ITERATIONS,
                         check_correction_tolerances, correct_orbit)
from .newton import PeriodicOrbit
from .stability import Stability, stability
from .verification import Verification, closure_error, verify_orbit

__all__ = ["EQUILIBRIUM_DISTANCE", "FIXES", "MAX_CORRECTION_TOLERANCE", "MAX_ITERATIONS",
           "PeriodicOrbit", "Stability", "Verification", "check_correction_tolerances",
           "closure_error", "closure_noise", "correct_orbit", "stability",
           "verify_orbit"]
