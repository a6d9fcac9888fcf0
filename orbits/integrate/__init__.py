"""Propagation of CR3BP states (planar or spatial), with STMs, samples, batches and events.

Frame and units
---------------
Synodic barycentric frame, nondimensional units (see :mod:`orbits.model.cr3bp`): primaries of masses
1 - mu and mu at (-mu, 0, 0) and (1 - mu, 0, 0), time in synodic units (2 pi per revolution
of the primaries).  A state of length 4 is planar, (x, y, vx, vy); of length 6 spatial,
(x, y, z, vx, vy, vz); the field is chosen by the length.  Equations::

    x'' - 2 y' = Omega_x,  y'' + 2 x' = Omega_y,  z'' = Omega_z,
    Omega = (x^2 + y^2) / 2 + (1 - mu) / r1 + mu / r2.

The state transition matrix (STM) is d state(t) / d state(0), 4x4 or 6x6, from the
variational equations integrated with the state (all its entries enter the step control).

Methods
-------
``method="taylor"`` (default): the adaptive-order Taylor method of Jorba & Zou (2005) with
Taylor coefficients by automatic differentiation, dense output from the step polynomial,
compensated summation of time and state, event location on the polynomial and an estimate
of the accumulated local error (see :mod:`orbits.core.taylor`).  ``method="DOP853"``: scipy's
``solve_ivp(method="DOP853")`` algorithm compiled, with its step sequence (see
:mod:`orbits.core.dop853`); no error estimate, no events.

Tolerances
----------
One package-wide default, :data:`DEFAULT_RTOL` = :data:`DEFAULT_ATOL` = 1e-15 (verification at
the double-precision floor: Taylor order 19 against 16 at 1e-13, a modest extra cost; other
modules import it).  ``rtol`` and ``atol`` must lie in (0, 1e-3): looser values are refused
(nothing in this package verifies anything at 1e-3).  ``rtol`` below the method's floor
(:data:`TAYLOR_RTOL_FLOOR` = eps = 2.2e-16; :data:`RTOL_FLOOR` = 100 eps for DOP853, scipy's
rule) is raised to it; the result's ``rtol`` is the value used and its ``message`` says so.

Guards
------
A run stops with a status code (:data:`STATUS_MESSAGES`) and the functions raise
:class:`~orbits.plumbing.errors.NumericalFailure` whose ``reached`` holds the last time, state,
step counts and status: ``MAX_STEPS`` (more than ``max_steps`` steps needed),
``STEP_UNDERFLOW`` (step below 10 spacing(t)), ``COLLISION`` (a step end, or the initial state,
closer than ``min_radius`` to a primary: a numerical guard against the 1/r singularity, default
1e-6, far below the physical radii of the named systems' bodies; pass a physical radius to
detect impacts), ``NON_FINITE`` (overflow or NaN; the reached state is the last finite one).

Ctrl-C, SIGTERM and SIGHUP stop a compiled run within a step (status ``INTERRUPTED``, never
returned: the signal's exception is raised, see :mod:`.interrupt`).

The field is compiled from the model's equations (:mod:`orbits.core.generated`); a batch runs
on SIMD lanes, :data:`LANES` states per evaluation (:mod:`orbits.core.lanes`).  The first call
of a process that has to compile kernels (no valid on-disk cache) says so in one line on
stderr.

Modules
-------
:mod:`.api`
    :func:`propagate`, :func:`propagate_stm`, :func:`propagate_batch`,
    :func:`propagate_to_event` (the Taylor method's single runs need no numba; DOP853 and the
    batches load it).
:mod:`.propagator`
    :class:`Propagator`: single-state propagations whose settings are validated once, what
    :func:`propagate` and :func:`propagate_stm` run.
:mod:`.arguments`
    The kernels a propagation calls and their arguments per model and tolerances.
:mod:`.results`
    :class:`Propagation`, :class:`BatchPropagation`, :class:`Crossings`.
:mod:`.interrupt`
    The abort flag of the kernels and the thread that sets it on a stopping signal.
:mod:`.limits`, :mod:`.validation`
    Defaults, limits, status codes; argument checks (no numba).
"""

from ..plumbing.lazy import lazy_exports

_EXPORTS = {
    **dict.fromkeys(("propagate", "propagate_stm", "propagate_batch", "propagate_to_event"),
                    "api"),
    "LANES": "arguments", "Propagator": "propagator",
    **dict.fromkeys(("Propagation", "BatchPropagation", "Crossings"), "results"),
    **dict.fromkeys(("STATUS_MESSAGES", "SUCCESS", "MAX_STEPS", "STEP_UNDERFLOW", "COLLISION",
                     "NON_FINITE", "INTERRUPTED", "DEFAULT_RTOL", "DEFAULT_ATOL",
                     "DEFAULT_MAX_STEPS", "DEFAULT_MIN_RADIUS", "RTOL_FLOOR", "TAYLOR_RTOL_FLOOR",
                     "MAX_TOLERANCE", "METHODS", "COMPONENTS"), "limits"),
}
__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, ("api", "interrupt", "limits",
                                                         "propagator", "results", "validation"))
