"""One Gauss-Newton engine for periodic orbits of any dimension and shooting kind.

Unknowns ``(X0, T)`` (or X0 alone when the period is held).  Equations: the shooting residual
(:mod:`.shooting`: the full period or half of it under a symmetry) and scalar conditions
(:mod:`.conditions`: phase, Jacobi constant, pseudo-arclength), every row a relative
displacement (units of ``amp = |X0 - X_L4|``) so that one tolerance fits all.

The Jacobi integral makes the periodicity equations redundant by one, so the system is
over-determined by one but consistent; it is solved by Gauss-Newton steps with a least-squares
solve by the SVD of the column-equilibrated Jacobian, which converges quadratically on a
zero-residual problem.  The steps are rank-aware (:func:`rank_aware_step`), convergence is
judged against the measured integration noise (:func:`~.conditions.closure_noise`, the rows'
rounding, and the drift of the Jacobi integral, which bounds how consistent the redundant
equations can be), not a fixed threshold, and a step that does not decrease the residual is halved (the flow map is
strongly nonlinear along the orbit at small mu, where a full step can overshoot back and
forth).  A half-period solution is accepted on its full-period closure.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from ..integrate.flow import flow
from ..model.problem import CR3BP
from ..plumbing.errors import InputError, NumericalFailure
from ..plumbing.results import Result, array_field, jsonable
from .conditions import COLLAPSE_FRACTION, EQUILIBRIUM_DISTANCE, MAX_NOISE_THRESHOLD, closure_noise
from .shooting import onto_fixed_set, shoot, shooting_time
from .spatial_stability import spatial_stability
from .stability import stability

# Relative closure below which the orbit already closes at T/k, i.e. T is a k-fold multiple.
_MULTIPLE_TOLERANCE = 1e-6
_MAX_MULTIPLE = 6
# A residual within this multiple of the measured integration noise counts as converged (but
# never above MAX_NOISE_THRESHOLD).
_NOISE_FACTOR = 4.0
# A half-period solution is accepted when its full-period closure is within this multiple of
# the threshold (the half-period residual grows over the second half).
_FULL_CLOSURE_FACTOR = 10.0
# Singular values below this times the largest amplify the integration noise in a step.
_AMPLIFYING = 1e-3
#: Relative singular-value cut-off of the Gauss-Newton solve (near a branch point the Jacobian
#: loses rank).
RCOND = 1e-11


@dataclass(frozen=True)
class PeriodicOrbit(Result):
    """A corrected periodic orbit of the CR3BP, planar or spatial.

    Attributes
    ----------
    state : ndarray (4,) or (6,)
        Initial state, synodic barycentric frame, nondimensional.
    period : float
        Period in synodic time units (2 pi = one revolution of the primaries).
    jacobi_constant : float
        ``C = 2 Omega - |v|^2`` of ``state`` (the model's first integral; NaN for a model
        without one).
    closure_error : float
        ``|X(T) - X0| / |X0 - X_L4|`` over the full period at the returned state.
    iterations : int
        Gauss-Newton updates applied to the guess.
    monodromy : ndarray (n, n)
        State transition matrix over one period from ``state``.
    monodromy_eigenvalues : ndarray (n,)
        Eigenvalues of ``monodromy``, ordered by distance from 1 (the trivial pair first):
        complex, or real when every computed eigenvalue is real (numpy's ``eigvals``).
    model : CR3BP
        The problem the orbit belongs to (:mod:`orbits.model.problem`).
    shooting : {'full', 'z', 'xz-plane', 'x-axis'}
        The shooting equations solved (:mod:`orbits.periodic.shooting`).
    residuals : tuple of float
        Scaled residual norm before each update and at the end (shows the quadratic convergence).
    closure_noise : float
        Measured integration noise of the relative closure (the largest seen along the
        correction): a ``closure_error`` below a few times this is integration noise.
    threshold : float
        The residual threshold the correction met: ``max(tol, min(4 closure_noise, 1e-8))``.
    smallest_singular_value : float
        Smallest singular value of the last (column-equilibrated) Jacobian: small (e.g. 1e-7)
        near a resonance or a branch point, where the state is fixed only to about
        ``closure_noise / smallest_singular_value`` along the near-null direction.
    rank : int
        Numerical rank of the last Jacobian.
    """

    state: np.ndarray
    period: float
    jacobi_constant: float
    closure_error: float
    iterations: int
    monodromy: np.ndarray
    monodromy_eigenvalues: np.ndarray = array_field(None, ndim=1)
    model: object = field(repr=False)
    shooting: str = "full"
    residuals: tuple[float, ...] = ()
    closure_noise: float = math.nan
    threshold: float = math.nan
    smallest_singular_value: float = math.nan
    rank: int = 0

    @property
    def stability(self):
        """Stability indices of the monodromy: :class:`~orbits.periodic.Stability` (planar) or
        :class:`~orbits.periodic.spatial_stability.SpatialStability` (spatial)."""
        m = np.asarray(self.monodromy)
        return stability(m) if m.shape == (4, 4) else spatial_stability(m)

    @property
    def mass_ratio(self):
        """mu of the CR3BP model."""
        return self.model.mass_ratio

    @property
    def amplitude(self):
        """``|X0 - X_L4|``: distance of the initial state from the equilibrium (state norm)."""
        return self.model.distance_from_equilibrium(self.state)

    def to_dict(self):
        """The fields as JSON-safe data, with the model's parameters (e.g. ``mass_ratio``)."""
        return {**super().to_dict(), **jsonable(self.model.parameters)}

    @classmethod
    def from_dict(cls, data):
        """The orbit rebuilt from :meth:`to_dict` output, with the model
        ``CR3BP(mass_ratio, len(state) // 2)``.

        Raises
        ------
        InputError
            If ``data`` has no ``mass_ratio`` (an orbit of another model, e.g. one passed to
            :func:`newton` directly, cannot be rebuilt from its parameters alone).
        """
        if "mass_ratio" not in data:
            raise InputError("PeriodicOrbit.from_dict needs the mass_ratio of the CR3BP model")
        model = CR3BP(float(data["mass_ratio"]), len(data["state"]) // 2)
        return cls(model=model, **cls.fields_from_dict(data))


def sorted_eigenvalues(monodromy):
    """Eigenvalues ordered by distance from 1 (the trivial pair first)."""
    vals = np.linalg.eigvals(monodromy)
    return vals[np.argsort(np.abs(vals - 1.0), kind="stable")]


def newton(model, state, period, conditions, shooting="full", free_period=True, tol=1e-11,
           max_iterations=25, rtol=1e-13, atol=1e-13, collapse_distance=None,
           min_iterations=0):
    """Gauss-Newton solve of the shooting equations plus scalar conditions.

    Parameters
    ----------
    model : CR3BP
        The problem (field, Jacobi integral, symmetries, equilibrium).
    state, period
        Guess (synodic) and period guess (kept if not ``free_period``), already validated.
    conditions : callable ``(X0, T, amp) -> (rows (k,), gradients (k, n + 1))``
        Extra conditions (:mod:`.conditions`) in the relative units of the closure; its
        ``rounding(amp)`` is added to the integration noise.
    shooting : {'full', 'z', 'xz-plane', 'x-axis'}
        The shooting equations (:mod:`.shooting`).
    free_period : bool
        Whether T is an unknown.
    tol : float
        Threshold on the scaled residual; the residual is accepted below
        ``max(tol, min(4 noise, 1e-8))`` with ``noise`` the measured integration noise of the
        relative residual (the largest seen along the correction).
    max_iterations, rtol, atol
        Updates; tolerances of the variational integration.
    collapse_distance : float, optional
        Raise once ``|X0 - X_L4|`` falls below it (default 1e-3 of the guess's distance).
    min_iterations : int
        Updates applied even when the residual already meets the threshold (a guess good to
        1e-12 still differs from the true orbit; measuring that needs the orbit resolved).

    Returns
    -------
    PeriodicOrbit

    Raises
    ------
    NumericalFailure
        No convergence, divergence, stall, integration failure, collapse onto L4, the period
        driven to zero, or convergence onto a k-fold multiple of a shorter orbit.  ``reached``
        holds ``state``, ``period``, ``iterations``, ``residual`` and ``closure_noise``.
    """
    n = model.size
    x0 = onto_fixed_set(model, shooting, np.array(state, dtype=float))
    t = t_guess = float(period)
    xl4 = model.equilibrium
    amp_guess = np.linalg.norm(x0 - xl4)
    floor = max(EQUILIBRIUM_DISTANCE, COLLAPSE_FRACTION * amp_guess) \
        if collapse_distance is None else collapse_distance
    residuals = []
    iterations = 0
    noise = 0.0
    base, lam, sigma_min, rank = None, 1.0, math.nan, 0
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
            res_abs, jac_abs, end, mono = shoot(model, shooting, x0, t, rtol, atol)
            noise = max(noise, math.hypot(
                closure_noise(model, x0, shooting_time(shooting, t), rtol, atol, end) / amp,
                rounding(amp), _integral_drift(model, x0, end, amp)))
        except NumericalFailure as exc:
            raise failure(f"integration failed during the correction after {iterations} "
                          f"iterations: {exc}", residuals[-1] if residuals else math.nan) from exc
        rows, grads = conditions(x0, t, amp)
        res = np.concatenate([res_abs / amp, np.atleast_1d(rows)])
        jmat = np.vstack([jac_abs / amp, np.atleast_2d(grads)])
        if not free_period:
            jmat = jmat[:, :n]
        norm = float(np.linalg.norm(res))
        residuals.append(norm)
        if not math.isfinite(norm):
            raise failure(f"the correction diverged (non-finite residual after {iterations} "
                          "iterations)", norm)
        # a residual within a few times the integration noise is as periodic as this
        # integration can tell; a "floor" above MAX_NOISE_THRESHOLD would pass non-orbits
        threshold = max(tol, min(_NOISE_FACTOR * noise, MAX_NOISE_THRESHOLD))
        if base is not None and norm > threshold and norm >= base[0] and lam > 1.0 / 64:
            lam *= 0.5  # no decrease: back along the last step
            x0 = onto_fixed_set(model, shooting, base[1] + lam * base[3][:n])
            t = base[2] + (lam * base[3][n] if free_period else 0.0)
            iterations += 1
            continue
        # forced updates (min_iterations) take the full least-squares step
        forced = iterations < min_iterations
        step, sigma_min, rank = rank_aware_step(
            jmat, res, 0.0 if forced else noise)
        if norm <= threshold and not forced:
            closure, mono = _full_period(model, shooting, x0, t, res_abs, mono, amp, rtol,
                                         atol)
            # a half-period residual grows over the second half: step on while that helps
            if (shooting == "full" or closure <= _FULL_CLOSURE_FACTOR * threshold
                    or iterations >= max_iterations or not np.any(step)):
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
        x0 = onto_fixed_set(model, shooting, x0 + step[:n])
        if free_period:
            t = t + step[n]
            if not t > COLLAPSE_FRACTION * t_guess:
                # T -> 0 solves every half-period system trivially (X(0) = X(T/2))
                raise failure(f"the correction drove the period to {t:.3g}, below "
                              f"{COLLAPSE_FRACTION:g} of the guess's {t_guess:.6g}", norm)
        iterations += 1

    _check_not_multiple(model, x0, t, amp, rtol, atol, iterations, residuals[-1])
    return PeriodicOrbit(
        state=x0, period=float(t), jacobi_constant=(float(model.first_integral(x0)) if hasattr(
            model, "first_integral") else math.nan),
        closure_error=closure, iterations=iterations, monodromy=mono,
        monodromy_eigenvalues=sorted_eigenvalues(mono), model=model,
        shooting=shooting, residuals=tuple(residuals), closure_noise=float(noise),
        threshold=float(threshold), smallest_singular_value=float(sigma_min), rank=rank)


def _integral_drift(model, x0, end, amp):
    """``|C(end) - C(X0)| / (|grad C(X0)| amp)``: how far the integration moved the first
    integral, in the units of the rows.  The shooting equations are redundant by one through
    C, so this drift is the least residual the over-determined system can reach.  0 for a
    model without a first integral (no ``integral_excess``)."""
    if not hasattr(model, "integral_excess"):
        return 0.0
    change = model.integral_excess(end)[0] - model.integral_excess(x0)[0]
    return abs(change) / (np.linalg.norm(model.first_integral_gradient(x0)) * amp)


def _full_period(model, shooting, x0, t, move, mono, amp, rtol, atol):
    """Relative full-period closure and the monodromy at a solution of ``shooting``
    (``move``: the shooting's own X(T) - X0 when it integrated the full period)."""
    if shooting != "full":
        if mono is None:  # reversible: the monodromy over the full period, once
            run = flow(model, x0, t, rtol, atol, stm=True)
            mono = np.asarray(run.stm, float)
        else:
            run = flow(model, x0, t, rtol, atol)
        move = run.displacement
    return float(np.linalg.norm(move) / amp), mono


def rank_aware_step(jmat, res, noise, rcond=RCOND):
    """Least-squares Gauss-Newton step by the SVD of the column-equilibrated Jacobian, its
    smallest singular value and its numerical rank.

    A singular direction whose residual component ``|u_i . res|`` is within ``noise`` carries
    nothing the integration can resolve: stepping along it would only amplify noise by
    ``1 / sigma_i`` (near a resonance of the long-period family at small mu sigma_min ~ 1e-7,
    which turns a 1e-10 noise into a 1e-6 jump).  Such directions with ``sigma_i`` below 1e-3
    of the largest, and all those below ``rcond * sigma_max``, are left out of the step.
    """
    scale = np.linalg.norm(jmat, axis=0)
    scale[scale == 0.0] = 1.0
    u, sig, vt = np.linalg.svd(jmat / scale, full_matrices=False)
    coeff = u.T @ -res
    resolved = sig > sig[0] * rcond
    # only an ill-conditioned direction amplifies noise; cutting well-conditioned ones would
    # mix invariant subspaces whose singular values coincide (z = 0 of a planar orbit)
    keep = resolved & ((np.abs(coeff) > noise) | (sig > _AMPLIFYING * sig[0]))
    step = vt.T[:, keep] @ (coeff[keep] / sig[keep])
    return step / scale, float(sig[-1]), int(np.count_nonzero(resolved))


def _check_not_multiple(model, x0, t, amp, rtol, atol, iterations, residual):
    """Raise if the orbit already closes at T/k (k = 2.._MAX_MULTIPLE): T is then a multiple."""
    ks = np.arange(_MAX_MULTIPLE, 1, -1)
    prop = flow(model, x0, t, rtol, atol, times=t / ks)
    gaps = np.linalg.norm(np.asarray(prop.trajectory) - x0, axis=1) / amp
    hits = ks[gaps < _MULTIPLE_TOLERANCE]
    if hits.size:
        k = int(hits.max())
        raise NumericalFailure(
            f"the correction converged onto a {k}-fold multiple of a periodic orbit of period "
            f"{t / k:.12g} (asked for period near {t:.12g}); correct with period {t / k:.12g}",
            state=x0.copy(), period=t, iterations=iterations, residual=residual, multiple=k,
            minimal_period=t / k)
