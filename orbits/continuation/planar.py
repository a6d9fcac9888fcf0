"""The planar families (long, short) as the one loop's planar face: :func:`follow_family`.

A planar family is continued as 6-states with z = vz = 0, the invariant plane of the spatial
problem (:func:`.follow.follow_spatial_family`), so that its members carry the out-of-plane
index as well; the run stops at the family's first bifurcation or resonance or at its turning
point (the stops of its row in :data:`.families.FAMILIES`).
"""

import numpy as np

from ..model import cr3bp
from .. import periodic
from ..plumbing import checks
from ..plumbing.errors import InputError
from .families import FAMILIES
from .follow import follow_spatial_family
from .seed import linear_seed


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
        Initial and largest pseudo-arclength step in (X0, T) space (nondimensional; z = vz = 0
        along a planar family).  The step is halved when a correction fails, exceeds
        ``max_jacobi_change``, jumps farther than twice the step or changes a stability index
        by more than 0.05 (or half its distance to the nearest critical value, unless it
        crosses it), down to ``step / 1024``, and grows back by 1.5 after easy corrections (at
        most 3 updates).
    max_jacobi_change : float, optional
        Largest allowed change of the Jacobi constant between consecutive members.
    seed_state, seed_period : array_like (4,) or (6,) with z = vz = 0, float, optional
        Initial guess of the first member (synodic frame); default the linear orbit
        :func:`orbits.model.cr3bp.linear_orbit_state` of tangential amplitude ``seed_amplitude`` and
        period ``2 pi / omega``.  Give both or neither.
    seed_amplitude : float
        Tangential amplitude of the default linear seed.
    max_resonance_order : int
        Stop where ``theta / 2 pi`` of the in-plane or the out-of-plane pair crosses ``p / q``
        for some ``q <= max_resonance_order`` (>= 2: the multipliers +1 and -1 always stop the
        family), located to 1e-10 in arclength.
    max_distance : float, optional
        Stop after the first member whose maximum distance from L4 reaches this.
    tol, max_iterations, rtol, atol : float, int, float, float
        Correction threshold (relative closure units, 0 < tol < 1), Newton updates per member
        (>= 1; the seed gets at least 25), integrator tolerances (each in (0, 1e-8], see
        :func:`orbits.periodic.check_correction_tolerances`).
    progress : callable, optional
        Called with each new :class:`~.family.Member`.

    Returns
    -------
    Family
        Of 6-state members with z = vz = 0, both indices (in-plane, out-of-plane), the located
        stop among the ``bifurcations``, and ``stop_kind``, ``stop_event`` and ``stop_reason``
        saying where and why the continuation ended: 'resonance' or 'bifurcation' (the first
        crossing), 'turning' (a fold: dC/ds changes sign, located on the step),
        'reached_family' (the turning point is an orbit symmetric about the x-axis: the
        pitchfork where the family meets its mirror image about L5, event 'pitchfork'),
        'max_distance', 'count', 'collision' (within 1e-3 of a primary) or 'failure' (no
        correction down to the smallest step; also issued as a
        :class:`~orbits.plumbing.errors.ContinuationWarning` and kept in ``warnings``).
        This is :func:`follow_spatial_family` with ``stop_at=('bifurcation', 'resonance')``
        and ``turning=True``.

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
    state = np.asarray(params["seed_state"], dtype=float)
    if state.size == 4:  # lifted to the invariant plane z = vz = 0
        state = np.array([state[0], state[1], 0.0, state[2], state[3], 0.0])
    elif np.any(state[[2, 5]]):
        raise InputError(f"seed_state must be planar (z = vz = 0) for the {family} family, got "
                         f"z = {state[2]!r}, vz = {state[5]!r}")
    return follow_spatial_family(
        params["mass_ratio"], family, state, params["seed_period"], count=params["count"],
        step=params["step"], symmetric=False, max_resonance_order=max_resonance_order,
        stop_at=FAMILIES[family].stop_at, max_distance=params["max_distance"],
        tol=params["tol"],
        max_iterations=max_iterations, rtol=params["rtol"], atol=params["atol"],
        progress=progress, turning=True, max_jacobi_change=params["max_jacobi_change"],
        _stacklevel=6)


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
    seed_state = checks.check_finite("seed_state", seed_state)
    if seed_state.shape not in ((4,), (6,)):
        raise InputError(f"seed_state must be four numbers (x, y, vx, vy) or six with "
                         f"z = vz = 0, got shape {seed_state.shape}")
    seed_period = checks.check_positive("seed_period", seed_period)
    return dict(mass_ratio=mu, family=family, count=count, step=step,
                max_jacobi_change=max_jacobi_change, max_resonance_order=max_resonance_order,
                max_distance=max_distance, tol=tol, rtol=rtol, atol=atol,
                seed_state=[float(v) for v in seed_state], seed_period=seed_period), \
        max_iterations
