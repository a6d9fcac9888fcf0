"""Differential correction of periodic orbits about L4, planar or spatial: the public entry.

Frame and units
---------------
Every state is synodic barycentric and nondimensional (see :mod:`orbits.model.cr3bp`): planar
(x, y, vx, vy) or spatial (x, y, z, vx, vy, vz), with the primaries at (-mu, 0, 0) and
(1 - mu, 0, 0), L4 at (1/2 - mu, sqrt(3)/2, 0); times are in synodic units (one revolution of
the primaries is 2 pi).

Differential correction
-----------------------
The unknowns are the initial state X0 and the period T.  The equations are

* the shooting equations (:mod:`.shooting`): periodicity ``X(T; X0) - X0 = 0``, or half of it
  under a symmetry (``symmetry='z'``: ``X(T/2) = S X0`` with S: z -> -z; ``'xz-plane'`` or
  ``'x-axis'``: X0 and X(T/2) on the fixed set of a reversing symmetry);
* a phase condition: X0 on the Poincare section through the reference state normal to the flow
  (``vz(0) = 0`` for ``symmetry='z'``; none for a reversing symmetry, whose fixed set fixes
  the phase);
* either the Jacobi constant ``C(X0) = C*`` or the period ``T = T*`` (then T is not an unknown).

They are solved by the one Gauss-Newton engine of :mod:`.newton` (rank-aware steps,
convergence against the measured integration noise).  The variational integration must be
accurate: rtol and atol are at most 1e-8 (:func:`check_correction_tolerances`), and the
accepted residual is never above 1e-8 whatever the tolerances.
"""


from ..model import cr3bp
from ..model.problem import CR3BP
from ..plumbing import checks
from ..plumbing.errors import InputError
from .conditions import (EQUILIBRIUM_DISTANCE, combine, jacobi_condition, phase_condition,
                         velocity_phase_condition)
from .newton import newton
from .shooting import check_shooting

FIXES = ("jacobi", "period")
#: Loosest integrator tolerance (rtol and atol) of a differential correction: the Newton steps
#: and the convergence test need the flow and its STM to better than this.
MAX_CORRECTION_TOLERANCE = 1e-8
#: Most Newton updates of a correction: Newton converges in a handful or not at all.
MAX_ITERATIONS = 1000
#: Shortest period guess (synodic time units): a Kepler orbit of the collision radius 1e-3
#: about the larger primary has T = 2 pi 1e-4.5 = 2e-4, so no orbit the integrator follows is
#: shorter; over a far shorter T every state "closes" to rounding.
MIN_PERIOD = 1e-6


def check_correction_tolerances(rtol, atol):
    """The integrator tolerances of a differential correction, as floats.

    Parameters
    ----------
    rtol, atol : float
        Each in (0, :data:`MAX_CORRECTION_TOLERANCE`] = (0, 1e-8].

    Returns
    -------
    (float, float)

    Raises
    ------
    InputError
        Naming the parameter and the range: a looser integration cannot resolve a periodic
        orbit (its noise would pass for convergence).
    """
    out = []
    for name, value in (("rtol", rtol), ("atol", atol)):
        try:
            out.append(checks.check_number(name, value, low=0.0, low_open=True,
                                           high=MAX_CORRECTION_TOLERANCE))
        except InputError as exc:
            raise InputError(f"{exc} (differential correction needs an accurate "
                             "integration)") from None
    return tuple(out)


def check_orbit_state(state, name="state"):
    """A finite planar (4,) or spatial (6,) state as a float array."""
    arr = checks.check_finite(name, state)
    if arr.shape not in ((4,), (6,)):
        raise InputError(f"{name} must be four numbers (x, y, vx, vy) or six (x, y, z, vx, vy, "
                         f"vz), got shape {arr.shape}")
    return arr


def correct_orbit(state, period, mass_ratio, fix="jacobi", jacobi_constant=None, tol=1e-11,
                  max_iterations=25, rtol=1e-13, atol=1e-13, reference=None, min_iterations=0,
                  symmetry=None):
    """Correct a guess into a periodic orbit by differential correction (Gauss-Newton).

    Parameters
    ----------
    state : array_like (4,) or (6,)
        Initial guess (x, y, vx, vy) or (x, y, z, vx, vy, vz), synodic barycentric frame,
        nondimensional; e.g. :func:`orbits.model.cr3bp.linear_orbit_state`.
    period : float
        Guess of the period (synodic time units), at least :data:`MIN_PERIOD` = 1e-6; with
        ``fix='period'`` the period kept.
    mass_ratio : float
        0 < mu <= 1/2.
    fix : {'jacobi', 'period'}
        Quantity held fixed: the Jacobi constant (``jacobi_constant``, default the guess's) or
        the period (``period``).  Near L4 the period varies only quadratically with amplitude,
        so ``'jacobi'`` is much better conditioned for small orbits.
    jacobi_constant : float, optional
        Target Jacobi constant for ``fix='jacobi'`` (default ``C(state)``).
    tol : float
        Convergence threshold on the scaled residual: the relative closure
        ``|X(T) - X0| / |X0 - X_L4|`` together with the phase and Jacobi conditions measured
        in the same relative units.  0 < tol < 1.  It is raised to four times the measured
        integration noise of the relative closure (:func:`~.conditions.closure_noise`), but
        never above 1e-8; the threshold met is ``threshold``, the attained value
        ``closure_error``, the noise ``closure_noise``.
    max_iterations : int
        Maximum number of Newton updates, 1 to 1000.
    rtol, atol : float
        Tolerances of the variational integration (:func:`orbits.integrate.propagate_stm`),
        each in (0, 1e-8] (:func:`check_correction_tolerances`).
    reference : array_like, optional
        State defining the phase condition's Poincare section (default: the guess); not an
        equilibrium.  Only with ``symmetry=None``.
    min_iterations : int
        Newton updates applied even when the guess already meets ``tol``, 0 <= min_iterations
        <= max_iterations: a guess that is good to 1e-12 still differs from the true orbit,
        and measuring that difference needs the orbit resolved to the integration's accuracy.
    symmetry : {None, 'z', 'xz-plane', 'x-axis'}
        Shoot over half the period under a symmetry of the model (:mod:`.shooting`): ``'z'``
        (spatial; S X(t + T/2) = X(t) with S: z -> -z, phase vz(0) = 0) or a reversing
        symmetry (the guess must lie near its fixed set, e.g. from
        :func:`orbits.periodic.reversible.crossing_guess`; ``'xz-plane'`` also in the plane).
        None: the full period.

    Returns
    -------
    PeriodicOrbit

    Raises
    ------
    InputError
        Bad parameters.
    NumericalFailure
        No convergence within ``max_iterations``, divergence (integration failure), collapse
        onto the equilibrium L4, or convergence onto a k-fold multiple of a shorter orbit.
        ``reached`` holds ``state``, ``period``, ``iterations`` and ``residual``.
    """
    mu = cr3bp.check_mass_ratio(mass_ratio)
    x0 = check_orbit_state(state).copy()
    model = CR3BP(mu, x0.size // 2)
    t = checks.check_number("period", period, low=MIN_PERIOD)
    if fix not in FIXES:
        raise InputError(f"fix must be 'jacobi' or 'period', got {fix!r}")
    shooting = check_shooting(model, "full" if symmetry is None else symmetry)
    tol = checks.check_tolerance("tol", tol)
    max_iterations = checks.check_integer("max_iterations", max_iterations, low=1,
                                          high=MAX_ITERATIONS)
    min_iterations = checks.check_integer("min_iterations", min_iterations, low=0,
                                          high=max_iterations)
    rtol, atol = check_correction_tolerances(rtol, atol)
    if reference is not None and shooting != "full":
        raise InputError(f"reference is only used with symmetry=None (the phase of "
                         f"symmetry={symmetry!r} is fixed by the symmetry)")
    x_ref = x0.copy() if reference is None else check_orbit_state(reference, "reference")
    if x_ref.shape != x0.shape:
        raise InputError(f"reference must have the shape of state {x0.shape}, got {x_ref.shape}")
    amp_guess = model.distance_from_equilibrium(x0)
    if amp_guess < EQUILIBRIUM_DISTANCE:
        raise InputError(f"state must differ from L4 by more than {EQUILIBRIUM_DISTANCE:g} "
                         f"(the guess is the equilibrium), got distance {amp_guess:.3g}")
    parts = []
    if shooting == "full":
        parts.append(phase_condition(model, x_ref))
    elif not model.symmetries[shooting].reverses_time:
        parts.append(velocity_phase_condition(model.size - 1, model.size))  # vz(0) = 0
    if fix == "jacobi":
        if jacobi_constant is None:
            parts.append(jacobi_condition(model, x_ref, jacobi_state=x0))
        else:
            parts.append(jacobi_condition(
                model, x_ref, checks.check_number("jacobi_constant", jacobi_constant)))
    elif jacobi_constant is not None:
        raise InputError("jacobi_constant is only used with fix='jacobi', got fix='period'")
    return newton(model, x0, t, combine(*parts), shooting=shooting,
                  free_period=(fix == "jacobi"), tol=tol, max_iterations=max_iterations,
                  rtol=rtol, atol=atol, min_iterations=min_iterations)
