"""The conditions of a differential correction beside periodicity, and the integration noise
that sets its convergence floor.

A condition is a callable ``conditions(X0, T, amp) -> (rows (k,), gradients (k, n + 1))`` in
the relative units of the closure (divided by ``amp = |X0 - X_L4|``), with gradients with
respect to (X0, T), and an attribute ``rounding(amp)``: the rounding error of its rows, added
to the integration noise.  :func:`combine` stacks several.

Every state is synodic barycentric and nondimensional; the model (:class:`orbits.model.problem.
CR3BP`) gives the field, the Jacobi integral and its gradient, whatever the dimension.
"""

import math

import numpy as np

from ..integrate.flow import flow, rtol_floor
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


def _no_rounding(amp):
    return 0.0


def phase_condition(model, reference, name="reference"):
    """Row ``n . (X0 - X_ref) / amp`` with ``n = f(X_ref) / |f(X_ref)|``: X0 stays on the
    Poincare section through ``reference`` normal to the flow.

    Raises
    ------
    InputError
        If ``reference`` is an equilibrium (``|f| <= 1e-9``: the flow defines no section there).
    """
    x_ref = np.array(reference, dtype=float)
    f_ref = model.field(x_ref)
    f_norm = np.linalg.norm(f_ref)
    if not f_norm > EQUILIBRIUM_DISTANCE:  # the flow's size is about the distance from L4
        raise InputError(f"{name} must not be an equilibrium (the flow defines the phase "
                         f"section), got a state where |f| = {f_norm:.3g} <= "
                         f"{EQUILIBRIUM_DISTANCE:g}")
    n_ref = f_ref / f_norm
    grad = np.append(n_ref, 0.0)

    def conditions(x, _t, amp):
        return np.array([n_ref @ (x - x_ref) / amp]), grad[None, :] / amp

    conditions.rounding = lambda amp: 4.0 * _EPS * np.linalg.norm(x_ref) / amp
    return conditions


def jacobi_condition(model, reference, jacobi_constant=None, jacobi_state=None):
    """Row ``(C(X0) - C*) / (|grad C(X_ref)| amp)``, formed as excesses over C(L4)
    (:meth:`~orbits.model.problem.CR3BP.integral_excess`), where rounding is relative to
    ``C - C_L4``, not to C.

    Parameters
    ----------
    model : CR3BP
    reference : ndarray (n,)
        State whose Jacobi gradient scales the row.
    jacobi_constant : float, optional
        Target ``C*``.
    jacobi_state : ndarray (n,), optional
        Instead of ``jacobi_constant``: the target is this state's C, kept below ulp(C).
    """
    x_ref = np.asarray(reference, dtype=float)
    g_scale = np.linalg.norm(model.first_integral_gradient(x_ref))
    if jacobi_state is not None:
        target, size = model.integral_excess(jacobi_state)
    else:
        target = jacobi_constant - model.integral_at_equilibrium
        size = abs(jacobi_constant) * 1e-16
    size = max(size, model.integral_excess(x_ref)[1])

    def conditions(x, _t, amp):
        row = (model.integral_excess(x)[0] - target) / (g_scale * amp)
        grad = np.append(model.first_integral_gradient(x) / g_scale, 0.0) / amp
        return np.array([row]), grad[None, :]

    conditions.rounding = lambda amp: 8.0 * _EPS * size / (g_scale * amp)
    return conditions


def velocity_phase_condition(component, size):
    """Row ``X0[component] / amp``: e.g. vz(0) = 0, the phase of a z-symmetric orbit (t = 0 at
    an extremum of z)."""
    grad = np.zeros((1, size + 1))
    grad[0, component] = 1.0

    def conditions(x, _t, amp):
        return np.array([x[component] / amp]), grad / amp

    conditions.rounding = _no_rounding
    return conditions


def arclength_condition(tau, z_prev, ds, scale):
    """Row ``(tau . (z - z_prev) - ds) / scale`` in (X0, T) space: the pseudo-arclength."""
    def conditions(x, t, _amp):
        return np.array([(tau @ (np.append(x, t) - z_prev) - ds) / scale]), tau[None, :] / scale

    conditions.rounding = _no_rounding
    return conditions


def combine(*conditions):
    """One condition stacking the rows of several (their roundings added in quadrature); with
    none, no rows."""
    def stacked(x, t, amp):
        if not conditions:
            return np.zeros(0), np.zeros((0, x.size + 1))
        parts = [c(x, t, amp) for c in conditions]
        return np.concatenate([p[0] for p in parts]), np.vstack([p[1] for p in parts])

    stacked.rounding = lambda amp: math.hypot(0.0, *(c.rounding(amp) for c in conditions))
    return stacked


def closure_noise(model, state, time, rtol, atol, final=None):
    """Measured integration noise of ``X(time)``: the largest distance between final states
    integrated at different tolerances (absolute, state-space 2-norm).

    Over long arcs the error of a double-precision integration is rounding, not truncation, and
    its estimate summed over the steps misses how it grows along the arc.  Rounding depends
    chaotically on the step sequence, so runs at rtol and rtol / 4 (at the floor: rtol and
    2 rtol) and ``final`` (e.g. the STM run) are independent samples of it, and the tighter run
    bounds the truncation part; their spread estimates the error of the rtol run to within a
    small factor (checked against an extended-precision reference in ``tests/periodic``).

    Parameters
    ----------
    model : CR3BP
    state, time, rtol, atol
        As for :func:`orbits.integrate.flow.flow` (already validated).
    final : array_like (n,), optional
        A further sample of ``X(time)`` (another integration of the same arc).

    Returns
    -------
    float
    """
    finals = [] if final is None else [np.asarray(final, float)]
    floor = rtol_floor(model)
    for scale in (1.0, 0.25) if 0.25 * rtol >= floor else (1.0, 2.0):
        r = max(rtol * scale, floor)
        finals.append(flow(model, state, time, r, atol * scale).state)
    return max(float(np.linalg.norm(a - b)) for i, a in enumerate(finals) for b in finals[:i])
