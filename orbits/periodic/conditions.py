"""The conditions of a differential correction beside periodicity: the phase (Poincare
section) and Jacobi rows, the cancellation-free Jacobi excess they use, and the integration
noise that sets the convergence floor.

Every state is synodic barycentric and nondimensional (see :mod:`orbits.model.cr3bp`).
"""

import math

import numpy as np

from ..model import cr3bp
from .. import integrate
from ..plumbing.errors import InputError

_EPS = float(np.finfo(float).eps)
#: A state closer to L4 than this (nondimensional length and velocity) is the equilibrium
#: itself for every purpose of the corrections: its relative closure is pure integration noise.
EQUILIBRIUM_DISTANCE = 1e-9
#: A correction counts as collapsed onto L4 when the amplitude drops below this fraction of
#: the guess's (an orbit family does not shrink 1000-fold in a Newton correction).
COLLAPSE_FRACTION = 1e-3
#: A converged residual is never above this, whatever the measured integration noise: a
#: residual larger than it is not an orbit, whatever the tolerances.
MAX_NOISE_THRESHOLD = 1e-8


def jacobi_gradient(state, mass_ratio):
    """Gradient of the Jacobi constant, ``(2 Omega_x, 2 Omega_y, -2 vx, -2 vy)``, synodic frame."""
    s = np.asarray(state, dtype=float)
    acc = cr3bp.acceleration(s, mass_ratio)
    # acceleration = (vx, vy, Omega_x + 2 vy, Omega_y - 2 vx)
    return 2.0 * np.array([acc[2] - 2.0 * s[3], acc[3] + 2.0 * s[2], -s[2], -s[3]])


def jacobi_excess(state, mass_ratio):
    """``C(X) - C(L4)`` without cancellation, and the size of its terms (for its rounding).

    With ``xi = x - x_L4``, ``eta = y - y_L4`` (exact differences) and
    ``s = r^2 - 1 = +-xi + 2 y_L4 eta + xi^2 + eta^2`` for each primary, the linear and
    quadratic parts of ``2 Omega`` cancel identically (L4 is an equilibrium and
    ``(1 - mu) + mu = 1``), leaving ``C - C_L4 = 2 (1 - mu) q(s1) + 2 mu q(s2) - v^2`` with
    ``q(s) = 1 / r - 1 + s / 2 = s^2 (2 + r) / (2 r (1 + r)^2)``.  Evaluated naively, ``C``
    (about 3) loses everything below ulp(3) = 4e-16, while ``C - C_L4`` of a long-period orbit
    at small mu is about ``mu amp^2`` (7e-11 for Sun-Earth at amplitude 0.005).
    """
    mu = mass_ratio
    x = np.asarray(state, dtype=float)
    xl4 = cr3bp.l4_state(mu)
    xi, eta = x[0] - xl4[0], x[1] - xl4[1]
    common = 2.0 * xl4[1] * eta + xi * xi + eta * eta
    total, size = -(x[2] * x[2] + x[3] * x[3]), x[2] * x[2] + x[3] * x[3]
    for weight, s in ((1.0 - mu, common + xi), (mu, common - xi)):
        r = math.sqrt(1.0 + s)
        term = 2.0 * weight * s * s * (2.0 + r) / (2.0 * r * (1.0 + r) ** 2)
        total += term
        size += abs(term)
    return total, size


def section_conditions(reference, mass_ratio, jacobi_constant=None, name="reference",
                       jacobi_state=None):
    """The phase condition and, optionally, the Jacobi-constant condition of a correction.

    The rows, in the relative units of the closure (divided by ``amp = |X0 - X_L4|``), are

    * phase: ``n . (X0 - X_ref) / amp`` with ``n = f(X_ref) / |f(X_ref)|``: X0 stays on the
      Poincare section through ``reference`` normal to the flow;
    * Jacobi (with ``jacobi_constant``): ``(C(X0) - C*) / (|grad C(X_ref)| amp)``.

    Parameters
    ----------
    reference : array_like (4,)
        Synodic state through which the section passes (already validated).
    mass_ratio : float
        Already validated.
    jacobi_constant : float, optional
        Target ``C*``; None for the phase row alone (unless ``jacobi_state``).
    jacobi_state : array_like (4,), optional
        Instead of ``jacobi_constant``: the target is this state's Jacobi constant, kept below
        ulp(C) (:func:`jacobi_excess`).
    name : str
        What ``reference`` is called in the error message.

    Returns
    -------
    callable
        ``conditions(X0, T, amp) -> (rows (k,), gradients (k, 5))`` for
        :func:`newton_periodic` (gradients with respect to (X0, T)); its attribute
        ``rounding(amp)`` is the rounding error of the rows (part of the correction's noise).

    Raises
    ------
    InputError
        If ``reference`` is an equilibrium (``|f| <= 1e-9``: the flow does not define a section
        there).
    """
    mu = mass_ratio
    x_ref = np.array(reference, dtype=float)
    f_ref = cr3bp.acceleration(x_ref, mu)
    f_norm = np.linalg.norm(f_ref)
    if not f_norm > EQUILIBRIUM_DISTANCE:  # the flow's size is about the distance from L4
        raise InputError(f"{name} must not be an equilibrium (the flow defines the phase "
                         f"section), got a state where |f| = {f_norm:.3g} <= "
                         f"{EQUILIBRIUM_DISTANCE:g}")
    n_ref = f_ref / f_norm
    phase_grad = np.concatenate([n_ref, [0.0]])
    g_scale = np.linalg.norm(jacobi_gradient(x_ref, mu))

    # the Jacobi row as excesses over C(L4), where rounding is relative to C - C_L4, not to C
    has_jacobi = jacobi_constant is not None or jacobi_state is not None
    if jacobi_state is not None:
        target, size = jacobi_excess(jacobi_state, mu)
    elif has_jacobi:
        target, size = jacobi_constant - (3.0 - mu * (1.0 - mu)), abs(jacobi_constant) * 1e-16
    if has_jacobi:
        size = max(size, jacobi_excess(x_ref, mu)[1])

    def conditions(x, _t, amp):
        rows = [n_ref @ (x - x_ref) / amp]
        grads = [phase_grad / amp]
        if has_jacobi:
            rows.append((jacobi_excess(x, mu)[0] - target) / (g_scale * amp))
            grads.append(np.concatenate([jacobi_gradient(x, mu) / g_scale, [0.0]]) / amp)
        return np.array(rows), np.array(grads)

    def rounding(amp):
        """Rounding of the rows (the Jacobi row from its terms' sizes, see jacobi_excess)."""
        out = 4.0 * _EPS * np.linalg.norm(x_ref) / amp
        if has_jacobi:
            out = math.hypot(out, 8.0 * _EPS * size / (g_scale * amp))
        return out

    conditions.rounding = rounding
    return conditions


def closure_noise(state, period, mass_ratio, rtol, atol, final=None):
    """Measured integration noise of ``X(T)``: the largest distance between final states
    integrated at different tolerances (absolute, state-space 2-norm).

    Over long arcs the error of a double-precision integration is rounding, not truncation
    (e.g. about 1e-12 absolute over a Sun-Earth long-period orbit, T ~ 1390, at every rtol from
    1e-13 to 1e-15), and its estimate summed over the steps misses how it grows along the arc.
    Rounding depends chaotically on the step sequence, so runs at rtol and rtol / 4 (at the
    floor: rtol and 2 rtol) and ``final`` (e.g. the STM run) are independent samples of it, and
    the tighter run bounds the truncation part; their spread estimates the error of the rtol run
    to within a small factor (0.8 to 5 against heyoka in long double on long-period orbits at
    mu = 3e-6 to 0.012; ``tests/test_periodic.py``).

    Parameters
    ----------
    state, period, mass_ratio, rtol, atol
        As for :func:`orbits.integrate.propagate` (already validated).
    final : array_like (4,), optional
        A further sample of ``X(T)`` (another integration of the same arc).

    Returns
    -------
    float
    """
    finals = [] if final is None else [np.asarray(final, float)]
    floor = integrate.TAYLOR_RTOL_FLOOR
    for scale in (1.0, 0.25) if 0.25 * rtol >= floor else (1.0, 2.0):
        r = max(rtol * scale, floor)
        finals.append(integrate.propagate(state, period, mass_ratio, rtol=r,
                                          atol=atol * scale).state)
    return max(float(np.linalg.norm(a - b)) for i, a in enumerate(finals) for b in finals[:i])
