"""Differential correction of periodic orbits about L4.

Frame and units
---------------
Every state is synodic barycentric and nondimensional (see :mod:`orbits.model.cr3bp`): (x, y, vx, vy)
with the primaries at (-mu, 0) and (1 - mu, 0), L4 at (1/2 - mu, sqrt(3)/2); times are in
synodic units (one revolution of the primaries is 2 pi).

Differential correction
-----------------------
The unknowns are the initial state X0 (4) and the period T.  The equations are

* periodicity ``X(T; X0) - X0 = 0`` (4 equations, Jacobian ``[Phi(T) - I, f(X(T))]``),
* a phase condition ``(X0 - X_ref) . f(X_ref) = 0``: X0 stays on the Poincare section through
  the reference state (the guess) normal to the flow, which removes the shift along the orbit,
* either the Jacobi constant ``C(X0) = C*`` or the period ``T = T*`` (then T is not an unknown).

The Jacobi integral makes the periodicity equations redundant by one (the component of
``X(T) - X0`` along grad C vanishes to first order whenever ``C(X(T)) = C(X0)``), so the system is
over-determined by one but consistent; it is solved by Gauss-Newton steps with a least-squares
solve by the SVD, which converges quadratically on a zero-residual problem.  The steps are
rank-aware: a singular direction whose residual component is within the measured integration
noise is left out (:func:`_rank_aware_step`), and convergence is judged against that noise
(:func:`closure_noise`), not a fixed threshold.  The
phase and Jacobi rows are built by :func:`section_conditions` (shared with the continuations of
:mod:`orbits.continuation`).  The variational integration must be accurate: rtol and atol are
at most 1e-8 (:func:`check_correction_tolerances`), and the accepted residual is never above
1e-8 whatever the tolerances.
"""

from dataclasses import dataclass
import math

import numpy as np

from ..model import cr3bp
from .. import integrate
from ..plumbing import checks
from ..plumbing.errors import InputError, NumericalFailure
from ..plumbing.results import Result
from .conditions import (COLLAPSE_FRACTION, EQUILIBRIUM_DISTANCE, MAX_NOISE_THRESHOLD,
                         closure_noise, section_conditions)
from .stability import stability

FIXES = ("jacobi", "period")

# Relative closure below which the orbit already closes at T/k, i.e. T is a k-fold multiple.
_MULTIPLE_TOLERANCE = 1e-6
_MAX_MULTIPLE = 6
# A residual within this multiple of the measured integration noise counts as converged (but
# never above MAX_NOISE_THRESHOLD).
_NOISE_FACTOR = 4.0
#: Loosest integrator tolerance (rtol and atol) of a differential correction: the Newton steps
#: and the convergence test need the flow and its STM to better than this.
MAX_CORRECTION_TOLERANCE = 1e-8
#: Most Newton updates of a correction: Newton converges in a handful or not at all.
MAX_ITERATIONS = 1000


@dataclass(frozen=True)
class PeriodicOrbit(Result):
    """A corrected periodic orbit of the planar CR3BP.

    Attributes
    ----------
    state : ndarray (4,)
        Initial state (x, y, vx, vy), synodic barycentric frame, nondimensional.
    period : float
        Period in synodic time units (2 pi = one revolution of the primaries).
    jacobi_constant : float
        ``C = 2 Omega - v^2`` of ``state``.
    closure_error : float
        ``|X(T) - X0| / |X0 - X_L4|`` at the returned state (relative closure).
    iterations : int
        Newton (Gauss-Newton) updates that were applied to the guess.
    monodromy : ndarray (4, 4)
        State transition matrix over one period from ``state``.
    monodromy_eigenvalues : ndarray (4,) complex
        Eigenvalues of ``monodromy``, ordered by distance from 1 (the trivial pair first).
    mass_ratio : float
    residuals : tuple of float
        Scaled residual norm before each update and at the end (shows the quadratic convergence).
    closure_noise : float
        Measured integration noise of the relative closure (:func:`closure_noise` / amplitude,
        the largest seen along the correction): a ``closure_error`` below a few times this is
        integration noise, not the orbit's.
    smallest_singular_value : float
        Smallest singular value of the last (column-equilibrated) correction Jacobian: small
        (e.g. 1e-7) near a resonance, where the state is fixed only to about
        ``closure_noise / smallest_singular_value`` along the near-null direction.
    """

    state: np.ndarray
    period: float
    jacobi_constant: float
    closure_error: float
    iterations: int
    monodromy: np.ndarray
    monodromy_eigenvalues: np.ndarray
    mass_ratio: float
    residuals: tuple = ()
    closure_noise: float = math.nan
    smallest_singular_value: float = math.nan

    @property
    def stability(self):
        """:class:`Stability` of the orbit (from the monodromy trace)."""
        return stability(self.monodromy)

    @property
    def amplitude(self):
        """``|X0 - X_L4|``: distance of the initial state from the equilibrium (state norm)."""
        return float(np.linalg.norm(self.state - cr3bp.l4_state(self.mass_ratio)))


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


def _sorted_eigenvalues(monodromy):
    vals = np.linalg.eigvals(monodromy)
    return vals[np.argsort(np.abs(vals - 1.0), kind="stable")]


def correct_orbit(state, period, mass_ratio, fix="jacobi", jacobi_constant=None, tol=1e-11,
                  max_iterations=25, rtol=1e-13, atol=1e-13, reference=None, min_iterations=0):
    """Correct a guess into a periodic orbit by differential correction (Gauss-Newton).

    Parameters
    ----------
    state : array_like (4,)
        Initial guess (x, y, vx, vy), synodic barycentric frame, nondimensional; e.g.
        :func:`orbits.model.cr3bp.linear_orbit_state`.
    period : float
        Guess of the period (synodic time units); with ``fix='period'`` the period kept.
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
        integration noise of the relative closure (:func:`closure_noise`; e.g. 2e-10 for a
        Sun-Earth long-period orbit 0.005 from L4), but never above 1e-8; the attained value is
        ``closure_error``, the noise ``closure_noise``.
    max_iterations : int
        Maximum number of Newton updates, >= 1.
    rtol, atol : float
        Tolerances of the variational integration (:func:`orbits.integrate.propagate_stm`),
        each in (0, 1e-8] (:func:`check_correction_tolerances`).
    reference : array_like (4,), optional
        State defining the phase condition's Poincare section (default: the guess); not an
        equilibrium.
    min_iterations : int
        Newton updates applied even when the guess already meets ``tol``, 0 <= min_iterations
        <= max_iterations: a guess that is good to 1e-12 still differs from the true orbit,
        and measuring that difference needs the orbit resolved to the integration's accuracy.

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
    x0 = checks.check_state(state).copy()
    t = checks.check_positive("period", period)
    if fix not in FIXES:
        raise InputError(f"fix must be 'jacobi' or 'period', got {fix!r}")
    tol = checks.check_tolerance("tol", tol)
    max_iterations = checks.check_integer("max_iterations", max_iterations, low=1,
                                          high=MAX_ITERATIONS)
    min_iterations = checks.check_integer("min_iterations", min_iterations, low=0,
                                          high=max_iterations)
    rtol, atol = check_correction_tolerances(rtol, atol)
    x_ref = x0.copy() if reference is None else checks.check_state(reference, "reference")
    amp_guess = np.linalg.norm(x0 - cr3bp.l4_state(mu))
    if amp_guess < EQUILIBRIUM_DISTANCE:
        raise InputError(f"state must differ from L4 by more than {EQUILIBRIUM_DISTANCE:g} "
                         f"(the guess is the equilibrium), got distance {amp_guess:.3g}")
    c_target = None
    if fix == "jacobi":
        c_target = cr3bp.jacobi_constant(x0, mu) if jacobi_constant is None else \
            checks.check_number("jacobi_constant", jacobi_constant)
    elif jacobi_constant is not None:
        raise InputError("jacobi_constant is only used with fix='jacobi', got fix='period'")

    conditions = section_conditions(
        x_ref, mu, jacobi_constant=None if jacobi_constant is None else c_target,
        name="reference", jacobi_state=x0 if fix == "jacobi" and jacobi_constant is None else None)
    return newton_periodic(x0, t, mu, conditions, free_period=(fix == "jacobi"), tol=tol,
                           max_iterations=max_iterations, rtol=rtol, atol=atol,
                           min_iterations=min_iterations)


def newton_periodic(state, period, mass_ratio, conditions, free_period=True, tol=1e-11,
                    max_iterations=25, rtol=1e-13, atol=1e-13, collapse_distance=None,
                    min_iterations=0):
    """Gauss-Newton solve of ``X(T) - X0 = 0`` plus extra scalar conditions (building block).

    Parameters
    ----------
    state, period : initial guess (synodic frame) and period guess (kept if not ``free_period``).
    mass_ratio : float, already validated.
    conditions : callable ``(X0, T, amp) -> (residuals (k,), gradients (k, 5))``
        Extra conditions (phase, Jacobi constant, pseudo-arclength, ...) in the relative units
        of the closure (divide by ``amp = |X0 - X_L4|``); gradients with respect to (X0, T).
        An attribute ``rounding(amp)``, if present, is the rounding error of the rows; it is
        added to the integration noise.
    free_period : bool
        Whether T is an unknown.
    tol, max_iterations, rtol, atol
        As in :func:`correct_orbit` (validated by the caller).  The residual is accepted below
        ``max(tol, min(4 noise, 1e-8))`` with ``noise`` the measured integration noise of the
        relative closure (:func:`closure_noise`, the largest seen along the correction).
    collapse_distance : float, optional
        Raise once ``|X0 - X_L4|`` falls below it (default 1e-3 of the guess's distance).
    min_iterations : int
        Updates applied even when the residual already meets the threshold.

    Returns
    -------
    PeriodicOrbit
        With ``closure_noise`` and ``smallest_singular_value`` of the last Jacobian.
    """
    mu = mass_ratio
    x0 = np.array(state, dtype=float)
    t = float(period)
    xl4 = cr3bp.l4_state(mu)
    amp_guess = np.linalg.norm(x0 - xl4)
    floor = max(EQUILIBRIUM_DISTANCE, COLLAPSE_FRACTION * amp_guess) \
        if collapse_distance is None else collapse_distance
    residuals = []
    iterations = 0
    noise = 0.0
    base, lam, sigma_min = None, 1.0, math.nan
    rounding = getattr(conditions, "rounding", lambda amp: 0.0)

    def failure(message, residual):
        return NumericalFailure(message, state=x0.copy(), period=t, iterations=iterations,
                                residual=residual, closure_noise=noise)

    while True:
        amp = np.linalg.norm(x0 - xl4)
        if amp < floor:
            raise failure(f"the correction collapsed onto the equilibrium L4 (distance {amp:.3g} "
                          f"from L4 after {iterations} iterations; guess distance {amp_guess:.3g})",
                          residuals[-1] if residuals else math.nan)
        try:
            prop = integrate.propagate_stm(x0, t, mu, rtol=rtol, atol=atol)
            xt, phi = np.asarray(prop.state, float), np.asarray(prop.stm, float)
            noise = max(noise, math.hypot(closure_noise(x0, t, mu, rtol, atol, xt) / amp,
                                          rounding(amp)))
        except NumericalFailure as exc:
            raise failure(f"integration failed during the correction after {iterations} "
                          f"iterations: {exc}", residuals[-1] if residuals else math.nan) from exc
        res, jmat = _linearisation(x0, t, mu, amp, xt, phi, conditions, free_period)
        norm = float(np.linalg.norm(res))
        residuals.append(norm)
        if not math.isfinite(norm):
            raise failure(f"the correction diverged (non-finite residual after {iterations} "
                          "iterations)", norm)
        # a residual within a few times the integration noise is as periodic as this
        # integration can tell; a "floor" above MAX_NOISE_THRESHOLD would pass non-orbits
        threshold = max(tol, min(_NOISE_FACTOR * noise, MAX_NOISE_THRESHOLD))
        if base is not None and norm > threshold and norm >= base[0] and lam > 1.0 / 64:
            # no decrease: back along the last step (the flow map is strongly nonlinear along
            # the orbit at small mu, where a full step can overshoot back and forth)
            lam *= 0.5
            x0, t = base[1] + lam * base[3][:4], base[2] + (lam * base[3][4] if free_period
                                                            else 0.0)
            iterations += 1
            continue
        # forced updates (min_iterations) take the full least-squares step
        forced = iterations < min_iterations
        step, sigma_min = _rank_aware_step(
            jmat, res, 0.0 if forced else min(_NOISE_FACTOR * noise, threshold))
        if norm <= threshold and not forced:
            break
        if iterations >= max_iterations:
            raise failure(f"differential correction did not converge in {max_iterations} "
                          f"iterations (scaled residual {norm:.3g} > threshold {threshold:.3g}; "
                          f"integration noise {noise:.3g}, smallest singular value "
                          f"{sigma_min:.3g})", norm)
        if len(residuals) > 4 and norm > 1e3 * max(min(residuals), threshold):
            raise failure(f"differential correction diverged (scaled residual grew from "
                          f"{min(residuals):.3g} to {norm:.3g} in {iterations} iterations; "
                          f"integration noise {noise:.3g})", norm)
        if not np.any(step):
            raise failure(f"differential correction stalled: the scaled residual {norm:.3g} > "
                          f"threshold {threshold:.3g} has no component the Jacobian resolves "
                          f"above the integration noise {noise:.3g}", norm)
        base, lam = (norm, x0, t, step), 1.0
        x0 = x0 + step[:4]
        if free_period:
            t = t + step[4]
            if not t > 0.0:
                raise failure(f"differential correction drove the period to {t:.3g} <= 0", norm)
        iterations += 1

    _check_not_multiple(x0, t, mu, amp, rtol, atol, iterations, residuals[-1])
    return PeriodicOrbit(
        state=x0, period=float(t), jacobi_constant=float(cr3bp.jacobi_constant(x0, mu)),
        closure_error=float(np.linalg.norm(xt - x0) / amp), iterations=iterations,
        monodromy=phi, monodromy_eigenvalues=_sorted_eigenvalues(phi), mass_ratio=mu,
        residuals=tuple(residuals), closure_noise=float(noise),
        smallest_singular_value=float(sigma_min))


def _linearisation(x0, t, mu, amp, xt, phi, conditions, free_period):
    """Residual rows and their Jacobian with respect to (X0, T) (or X0 alone): periodicity and
    the extra conditions, every row a relative displacement (units of ``amp``), so that one
    tolerance fits all."""
    extra_res, extra_jac = conditions(x0, t, amp)
    res = np.concatenate([(xt - x0) / amp, np.atleast_1d(extra_res)])
    jmat = np.vstack([np.column_stack([phi - np.eye(4), cr3bp.acceleration(xt, mu)]) / amp,
                      np.atleast_2d(extra_jac)])
    return res, (jmat if free_period else jmat[:, :4])


def _rank_aware_step(jmat, res, noise):
    """Least-squares Gauss-Newton step by the SVD of the column-equilibrated Jacobian, and its
    smallest singular value.

    A singular direction whose residual component ``|u_i . res|`` is within ``noise`` carries
    nothing the integration can resolve: stepping along it would only amplify noise by
    ``1 / sigma_i`` (near a resonance of the long-period family at small mu sigma_min ~ 1e-7,
    which turned a 1e-10 noise into a 1e-6 jump).  Such directions, and those below the
    numerical rank, are left out of the step.
    """
    scale = np.linalg.norm(jmat, axis=0)
    scale[scale == 0.0] = 1.0
    u, sig, vt = np.linalg.svd(jmat / scale, full_matrices=False)
    coeff = u.T @ -res
    keep = (sig > sig[0] * 1e-14) & (np.abs(coeff) > noise)
    step = vt.T[:, keep] @ (coeff[keep] / sig[keep])
    return step / scale, float(sig[-1])


def _check_not_multiple(x0, t, mu, amp, rtol, atol, iterations, residual):
    """Raise if the orbit already closes at T/k (k = 2.._MAX_MULTIPLE): T is then a multiple."""
    ks = np.arange(_MAX_MULTIPLE, 1, -1)
    prop = integrate.propagate(x0, t, mu, rtol=rtol, atol=atol, times=t / ks)
    gaps = np.linalg.norm(np.asarray(prop.trajectory) - x0, axis=1) / amp
    hits = ks[gaps < _MULTIPLE_TOLERANCE]
    if hits.size:
        k = int(hits.max())
        raise NumericalFailure(
            f"the correction converged onto a {k}-fold multiple of a periodic orbit of period "
            f"{t / k:.12g} (asked for period near {t:.12g}); correct with period {t / k:.12g}",
            state=x0.copy(), period=t, iterations=iterations, residual=residual, multiple=k,
            minimal_period=t / k)
