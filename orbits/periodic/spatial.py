"""Periodic orbits of the spatial CR3BP: a general Newton correction (the 6x6 monodromy
stability is in :mod:`orbits.periodic.spatial_stability`).

Frame and units as in :mod:`orbits.model.spatial` (synodic barycentric, nondimensional; states
(x, y, z, vx, vy, vz); time in synodic units).

Correction
----------
Unknowns ``(X0, T)`` (7).  Equations: periodicity ``X(T; X0) - X0 = 0`` (6, one redundant by
the Jacobi integral) plus scalar conditions (phase, Jacobi constant, pseudo-arclength, built by
the helpers below), all in units of ``amp = |X0 - X_L4|``.  The Gauss-Newton step is the
minimum-norm least-squares solution by SVD with singular values below ``RCOND`` times the
largest dropped (rank-aware: near a branch point the Jacobian loses rank).
"""

from dataclasses import dataclass
import math

import numpy as np

from ..model import cr3bp, spatial
from .. import integrate
from ..plumbing import checks
from ..plumbing.errors import InputError, NumericalFailure
from ..plumbing.results import Result
from .conditions import COLLAPSE_FRACTION, MAX_NOISE_THRESHOLD
from .spatial_stability import (DECOUPLED_TOLERANCE, DOUBLE_PAIR_TOLERANCE,  # noqa: F401
                                IN_PLANE, OUT_OF_PLANE, SpatialStability, decoupled_indices,
                                index_pair, spatial_stability)

#: Relative singular-value cut-off of the Gauss-Newton solve.
RCOND = 1e-11
# The residual is converged within this multiple of the integration's rounding, rtol |X0| / amp
# (a bound of its own, not the measured noise of orbits.periodic.correction), and never above
# MAX_NOISE_THRESHOLD.
_NOISE_FACTOR = 10.0
#: The reflection z -> -z on states.
Z_REFLECTION = np.diag([1.0, 1.0, -1.0, 1.0, 1.0, -1.0])


@dataclass(frozen=True)
class SpatialOrbit(Result):
    """A corrected periodic orbit of the spatial CR3BP.

    Attributes
    ----------
    state : ndarray (6,)
        Initial synodic state (x, y, z, vx, vy, vz).
    period : float
        Synodic time units.
    jacobi_constant : float
    closure_error : float
        ``|X(T) - X0| / |X0 - X_L4|`` from a propagation over the full period.
    iterations : int
        Gauss-Newton updates applied.
    monodromy : ndarray (6, 6)
        STM over one period from ``state`` (for a symmetric correction ``(S Phi(T/2))^2``).
    mass_ratio : float
    symmetric : bool
        Corrected with the half-period z-symmetry (:mod:`orbits.periodic.symmetric`), or the
        name of the reversing symmetry it was corrected with (:mod:`.reversible`).
    residuals : tuple of float
        Scaled residual norm before each update and at the end.
    rank : int
        Numerical rank of the last Gauss-Newton matrix.
    """

    state: np.ndarray
    period: float
    jacobi_constant: float
    closure_error: float
    iterations: int
    monodromy: np.ndarray
    mass_ratio: float
    symmetric: bool = False
    residuals: tuple = ()
    rank: int = 0

    @property
    def stability(self):
        """:class:`SpatialStability` of the monodromy."""
        return spatial_stability(self.monodromy)

    @property
    def amplitude(self):
        """``|X0 - X_L4|`` (state norm)."""
        return float(np.linalg.norm(self.state - spatial.l4_state(self.mass_ratio)))


def jacobi_gradient(state, mass_ratio):
    """dC/dX = (2 Omega_x, 2 Omega_y, 2 Omega_z, -2 vx, -2 vy, -2 vz) (synodic)."""
    s = np.asarray(state, dtype=float)
    acc = spatial.acceleration(s, mass_ratio)[3:]
    grad_omega = acc - np.array([2.0 * s[4], -2.0 * s[3], 0.0])
    return np.concatenate([2.0 * grad_omega, -2.0 * s[3:]])


def phase_condition(reference, mass_ratio):
    """Row ``n . (X0 - X_ref) / amp``, ``n = f(X_ref) / |f|``: X0 on the section through
    ``reference`` normal to the flow.  Returns ``conditions(x, t, amp) -> (rows, grads)``."""
    x_ref = np.array(reference, dtype=float)
    f = spatial.acceleration(x_ref, mass_ratio)
    norm = np.linalg.norm(f)
    if not norm > 1e-9:
        raise InputError(f"reference must not be an equilibrium (|f| = {norm:.3g})")
    n = f / norm
    grad = np.append(n, 0.0)
    return lambda x, t, amp: (np.array([n @ (x - x_ref) / amp]), grad[None, :] / amp)


def jacobi_condition(target, reference, mass_ratio):
    """Row ``(C(X0) - C*) / (|grad C(X_ref)| amp)``."""
    scale = np.linalg.norm(jacobi_gradient(reference, mass_ratio))

    def conditions(x, t, amp):
        row = (spatial.jacobi_constant(x, mass_ratio) - target) / (scale * amp)
        grad = np.append(jacobi_gradient(x, mass_ratio) / scale, 0.0) / amp
        return np.array([row]), grad[None, :]
    return conditions


def arclength_condition(tau, z_prev, ds, scale):
    """Row ``(tau . (z - z_prev) - ds) / scale`` in (X0, T) space."""
    return lambda x, t, amp: (np.array([(tau @ (np.append(x, t) - z_prev) - ds) / scale]),
                              tau[None, :] / scale)


def combine(*conditions):
    """One conditions callable stacking the rows of several."""
    def stacked(x, t, amp):
        parts = [c(x, t, amp) for c in conditions]
        return np.concatenate([p[0] for p in parts]), np.vstack([p[1] for p in parts])
    return stacked


def _shoot(x0, t, mu, symmetric, rtol, atol):
    """Residual (6,), Jacobian (6, 7) of the periodicity (or half-period symmetry) equations and
    the monodromy (None for a reversing symmetry: computed once at the solution)."""
    if isinstance(symmetric, str):
        from .reversible import shoot
        return (*shoot(x0, t, mu, symmetric, rtol, atol), None)
    if symmetric:
        run = integrate.propagate_stm(x0, 0.5 * t, mu, rtol=rtol, atol=atol)
        half = Z_REFLECTION @ run.stm
        jac = np.column_stack([run.stm - Z_REFLECTION, 0.5 * spatial.acceleration(run.state, mu)])
        return run.state - Z_REFLECTION @ x0, jac, half @ half
    run = integrate.propagate_stm(x0, t, mu, rtol=rtol, atol=atol)
    jac = np.column_stack([run.stm - np.eye(6), spatial.acceleration(run.state, mu)])
    return run.state - x0, jac, run.stm


def solve_rank_aware(jac, rhs, rcond=RCOND):
    """Minimum-norm least-squares solution by SVD (singular values below ``rcond * s_max``
    dropped) and the numerical rank."""
    u, sv, vt = np.linalg.svd(jac, full_matrices=False)
    keep = sv > rcond * sv[0]
    return vt[keep].T @ ((u[:, keep].T @ rhs) / sv[keep]), int(np.count_nonzero(keep))


def newton_spatial(state, period, mass_ratio, conditions, symmetric=False, tol=1e-11,
                   max_iterations=25, rtol=1e-13, atol=1e-13, collapse_distance=None):
    """Gauss-Newton on the 6-state periodicity equations plus scalar ``conditions``.

    Parameters
    ----------
    state, period : guess (synodic) and period guess.
    mass_ratio : float (validated by the caller).
    conditions : callable ``(X0, T, amp) -> (rows (k,), grads (k, 7))``
        Extra conditions in the units of ``amp = |X0 - X_L4|`` (see :func:`phase_condition`,
        :func:`jacobi_condition`, :func:`arclength_condition`, :func:`combine`).
    symmetric : bool or {'xz-plane', 'x-axis'}
        True: solve ``X(T/2) - S X0 = 0`` (S: z -> -z) instead of ``X(T) - X0 = 0``: half the
        integration, for orbits with that symmetry (the vertical family).  A reversing
        symmetry's name: X0 and X(T/2) on its fixed set (:mod:`.reversible`; no phase
        condition is needed).
    tol, max_iterations, rtol, atol
        Threshold on the scaled residual (raised to the noise floor ``10 rtol |X0| / amp`` for
        small orbits, never above 1e-8), updates, integrator tolerances.
    collapse_distance : float, optional
        Raise once ``amp`` falls below it (default 1e-3 of the guess's).

    Returns
    -------
    SpatialOrbit

    Raises
    ------
    NumericalFailure
        No convergence, divergence, integration failure or collapse onto L4.
    """
    mu = mass_ratio
    x0, t = np.array(state, dtype=float), float(period)
    xl4 = spatial.l4_state(mu)
    floor = COLLAPSE_FRACTION * np.linalg.norm(x0 - xl4) if collapse_distance is None \
        else collapse_distance
    residuals, it, rank = [], 0, 0

    def failure(message):
        return NumericalFailure(message, state=x0.copy(), period=t, iterations=it,
                                residual=residuals[-1] if residuals else math.nan)

    while True:
        amp = np.linalg.norm(x0 - xl4)
        if amp < floor:
            raise failure(f"the correction collapsed onto L4 (distance {amp:.3g})")
        try:
            res6, jac6, mono = _shoot(x0, t, mu, symmetric, rtol, atol)
        except NumericalFailure as exc:
            raise failure(f"integration failed during the correction after {it} "
                          f"iterations: {exc}") from exc
        rows, grads = conditions(x0, t, amp)
        res = np.concatenate([res6 / amp, rows])
        norm = float(np.linalg.norm(res))
        residuals.append(norm)
        threshold = max(tol, min(_NOISE_FACTOR * rtol * np.linalg.norm(x0) / amp,
                                 MAX_NOISE_THRESHOLD))
        if not math.isfinite(norm):
            raise failure("the correction diverged (non-finite residual)")
        if norm <= threshold:
            # a half-period residual grows over the second half: accept on the full closure
            if mono is None:  # reversible: the monodromy over the full period, once
                full = integrate.propagate_stm(x0, t, mu, rtol=rtol, atol=atol)
                end, mono = full.state, full.stm
            else:
                end = integrate.propagate(x0, t, mu, rtol=rtol, atol=atol).state
            closure = float(np.linalg.norm(end - x0) / amp)
            if not symmetric or closure <= _NOISE_FACTOR * threshold or it >= max_iterations:
                break
        if it >= max_iterations or (len(residuals) > 4 and norm > 1e3 * min(residuals)):
            raise failure(f"spatial correction did not converge in {it} iterations (scaled "
                          f"residual {norm:.3g} > {threshold:.3g})")
        step, rank = solve_rank_aware(np.vstack([jac6 / amp, grads]), -res)
        x0, t = x0 + step[:6], t + step[6]
        if not t > COLLAPSE_FRACTION * period:
            # T -> 0 solves every half-period system trivially (X(0) = X(T/2))
            raise failure(f"the correction drove the period to {t:.3g}, below "
                          f"{COLLAPSE_FRACTION:g} of the guess's {period:.6g}")
        it += 1
    return SpatialOrbit(x0, t, float(spatial.jacobi_constant(x0, mu)), closure, it, mono,
                        mu, symmetric,
                        tuple(residuals), rank)


def correct_spatial(state, period, mass_ratio, jacobi_constant=None, symmetric=False, tol=1e-11,
                    max_iterations=25, rtol=1e-13, atol=1e-13):
    """Correct a guess into a periodic orbit of the spatial CR3BP at fixed Jacobi constant.

    Phase: ``vz(0) = 0`` with ``symmetric=True`` (the z-extremum of a z-symmetric orbit),
    otherwise the section through the guess normal to the flow.  See :func:`newton_spatial`.

    Parameters
    ----------
    state : array_like (6,)
        Synodic guess.
    period : float
        Period guess (> 0).
    mass_ratio : float
    jacobi_constant : float, optional
        Target C (default the guess's).
    symmetric : bool or {'xz-plane', 'x-axis'}
        Use the half-period z-symmetry (vertical orbits) or a reversing symmetry (the guess
        must lie near the symmetry's fixed set, e.g. from
        :func:`orbits.periodic.reversible.crossing_guess`).
    tol, max_iterations, rtol, atol
        As in :func:`newton_spatial`; rtol and atol in (0, 1e-8].

    Returns
    -------
    SpatialOrbit
    """
    from .correction import check_correction_tolerances

    mu = cr3bp.check_mass_ratio(mass_ratio)
    x0 = spatial.check_spatial_states(state).reshape(-1)
    if x0.shape != (6,):
        raise InputError(f"state must be six numbers (x, y, z, vx, vy, vz), got {x0.size}")
    t = checks.check_positive("period", period)
    c = float(spatial.jacobi_constant(x0, mu)) if jacobi_constant is None \
        else checks.check_number("jacobi_constant", jacobi_constant)
    tol = checks.check_tolerance("tol", tol)
    max_iterations = checks.check_integer("max_iterations", max_iterations)
    rtol, atol = check_correction_tolerances(rtol, atol)
    if isinstance(symmetric, str):  # a reversing symmetry: Fix(G) fixes the phase
        from .reversible import check_reversing
        check_reversing(symmetric)
        conditions = jacobi_condition(c, x0, mu)
    else:
        phase = symmetric_phase_condition() if symmetric else phase_condition(x0, mu)
        conditions = combine(phase, jacobi_condition(c, x0, mu))
    return newton_spatial(x0, t, mu, conditions, symmetric, tol, max_iterations, rtol, atol)


def symmetric_phase_condition():
    """Row ``vz(0) / amp``: the phase of a z-symmetric orbit (t = 0 at an extremum of z)."""
    grad = np.zeros((1, 7))
    grad[0, 5] = 1.0
    return lambda x, t, amp: (np.array([x[5] / amp]), grad / amp)
