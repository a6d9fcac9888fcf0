"""The single-state adaptive Taylor stepper written in numba by hand: the reference that the
generated stepper (:mod:`orbits.core.generated.stepper`) is tested against, bit for bit, kept
once in the tests.  The method: :mod:`orbits.core.taylor`.
"""

import math

import numpy as np
from numba import njit

from orbits.core.fields import INNER, JIT, call_address, distance2_min, positions
from orbits.core.status import (COLLISION, INTERRUPTED, MAX_STEPS, NON_FINITE, STEP_UNDERFLOW,
                                SUCCESS)
from orbits.core.lanes import _shift_out, _two_sum, radius

_EPS = 2.220446049250313e-16


@njit(**INNER)
def order_for(tol):
    """Jorba-Zou order for a tolerance: ceil(-ln(tol) / 2 + 1), at least 2."""
    return max(2, int(math.ceil(-math.log(tol) / 2.0 + 1.0)))


@njit(**INNER)
def coefficients(X, p, args):
    """Columns 1..p of ``X`` by the generated kernel of order p, ``args = (kernels, params)``."""
    kernels, params = args
    call_address(kernels[0] if p == kernels[1] else kernels[2], X, params)

@njit(**INNER)
def _increment(X, i, p, tau):
    """sum_{k=1..p} X[i, k] tau^k (Horner)."""
    acc = X[i, p]
    for k in range(p - 1, 0, -1):
        acc = acc * tau + X[i, k]
    return acc * tau


@njit(**INNER)
def _poly_and_slope(X, c, p, tau):
    """Value increment and time derivative of row c of the step polynomial at tau."""
    v = X[c, p]
    d = 0.0
    for k in range(p - 1, -1, -1):
        d = d * tau + v
        v = v * tau + X[c, k]
    return v - X[c, 0], d


@njit(**INNER)
def _locate(X, c, p, h, g0, g1, offset):
    """Root in (0, h] of ``g(tau) = offset + increment_c(tau)`` with g(0) = g0, g(h) = g1 of
    opposite signs (or g1 = 0): Newton steps in s = tau / h, kept inside a shrinking bracket."""
    if g1 == 0.0:
        return h
    lo, hi = 0.0, 1.0
    glo = g0
    s = g0 / (g0 - g1)  # secant start
    for _ in range(100):
        inc, slope = _poly_and_slope(X, c, p, s * h)
        g = offset + inc
        if g == 0.0:
            return s * h
        if (g < 0.0) == (glo < 0.0):
            lo, glo = s, g
        else:
            hi = s
        ds = g / (slope * h) if slope != 0.0 else math.inf
        s_new = s - ds
        if not (lo < s_new < hi):
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) <= 2.0 * _EPS * max(abs(s), 1e-300) or hi - lo <= 2.0 * _EPS * hi:
            s = s_new
            break
        s = s_new
    return s * h


@njit(**INNER)
def _step_size(X, n, p, scale, factor):
    """Jorba-Zou step ``(h, rho, |X[:, p]|)`` from the last two coefficients, ``h = rho
    factor`` (``factor = exp(-2 - 0.7 / (p - 1))``); the norm is NaN or inf when a coefficient
    is (the max is written so that a NaN propagates)."""
    n1 = 0.0
    n2 = 0.0
    for i in range(n):
        a1 = abs(X[i, p - 1])
        a2 = abs(X[i, p])
        if not a1 <= n1:
            n1 = a1
        if not a2 <= n2:
            n2 = a2
    if not math.isfinite(n1):
        n2 = n1
    rho = radius(n1, n2, scale, p)
    return rho * factor, rho, n2


@njit(**INNER)
def _crossing(X, y, comp, p, h, direction, t, ct, c, value, value_lo, want, ev_t, ev_y, k):
    """Record in row k of ``ev_t`` / ``ev_y`` a kept crossing of ``y[c] = value + value_lo``
    (a double-double, like ``y + comp``) inside the step (sign change between its ends,
    direction ``want``); True when there is one."""
    off = (y[c] - value) + (comp[c] - value_lo)
    g1 = off + _increment(X, c, p, h)
    if off == 0.0 or not (g1 == 0.0 or (off < 0.0) != (g1 < 0.0)):
        return False
    if want != 0 and (g1 - off) * direction * want <= 0.0:
        return False
    tau = _locate(X, c, p, h, off, g1, off)
    ev_t[k] = t + (tau + ct)
    for i in range(y.shape[0]):
        ev_y[k, i] = y[i] + (_increment(X, i, p, tau) + comp[i])  # centred; shifted at the end
    return True


@njit(**INNER)
def taylor(field_args, npos, origin, y0, t_end, mu, rtol, atol, times, max_steps,
           min_radius, y_out, y_move, samples, ev_comp, ev_value, ev_dir, ev_max, ev_t, ev_y,
           abort):
    """Integrate from t = 0 to ``t_end`` (either sign); see the module docstring.

    The field (``field_args``, :func:`coefficients`) works in coordinates centred on
    ``origin`` (a double-double, shape (2, n), see
    :meth:`orbits.model.problem.CR3BP.taylor_origin`); every input and output here is in the
    caller's coordinates, ``origin + centred``.  Writes the last state reached into ``y_out``, its
    difference from ``y0`` (formed in the centred coordinates, before rounding to the
    caller's) into ``y_move``, the states at ``times`` (sorted in the direction of
    integration) into ``samples`` and the first ``ev_max`` kept crossings into ``ev_t`` /
    ``ev_y`` (``ev_max = 0``: no events).  A nonzero ``abort[0]``, read before every step
    (another thread sets it), ends the run with status INTERRUPTED.  Returns ``(status, t,
    steps, error_estimate, n_sampled, n_events, max_order)``.
    """
    n = y0.shape[0]
    p_max = order_for(min(rtol, atol))
    # np.empty and loops only (np.zeros and .copy() would each compile an overload of their own)
    X = np.empty((n, p_max + 1))
    vectors = np.empty((5, n))
    y = vectors[0]  # centred state: y + comp (compensated sum)
    comp = vectors[1]
    pos = vectors[2]  # the caller's position, for the collision guard
    start = vectors[3]  # the centred initial state, y + comp
    start_lo = vectors[4]
    for i in range(n):
        s, e = _two_sum(y0[i], -origin[0, i])
        y[i], comp[i] = _two_sum(s, e - origin[1, i])
        start[i] = y[i]
        start_lo[i] = comp[i]
    # the plane, centred as the state is (a plane through y0 passes exactly through it)
    s, e = _two_sum(ev_value, -origin[0, ev_comp])
    ev_hi, ev_lo = _two_sum(s, e - origin[1, ev_comp])
    t = 0.0
    ct = 0.0
    steps = 0
    err = 0.0
    isample = 0
    n_events = np.int64(0)  # not the literal 0: that would compile _crossing twice
    order_used = 0
    n_times = times.shape[0]
    status = SUCCESS
    direction = 1.0 if t_end >= 0.0 else -1.0
    r2min = min_radius * min_radius
    # the orders of the two modes once, and the step factor whenever the order changes
    p_abs = order_for(atol)
    p_rel = order_for(rtol)
    p_factor = 0
    factor = 0.0
    done = t_end == 0.0
    if _distance2(y, comp, origin, pos, mu, npos) < r2min:
        status = COLLISION
        done = True
    while not done:
        if steps >= max_steps:
            status = MAX_STEPS
            break
        if abort[0] != 0:
            status = INTERRUPTED
            break
        xnorm = 0.0  # of the centred state: rtol is relative to the distance from the origin
        for i in range(n):
            xnorm = max(xnorm, abs(y[i]))
        if rtol * xnorm <= atol:
            p = p_abs
            scale = 1.0
        else:
            p = p_rel
            scale = xnorm
        if p != p_factor:
            p_factor = p
            factor = math.exp(-2.0 - 0.7 / (p - 1))
        order_used = max(order_used, p)
        for i in range(n):
            X[i, 0] = y[i]
        coefficients(X, p, field_args)
        h_abs, rho, n2 = _step_size(X, n, p, scale, factor)
        if not math.isfinite(n2):
            status = NON_FINITE
            break
        remaining = direction * ((t_end - t) - ct)
        last = h_abs >= remaining
        if last:
            h_abs = remaining
        elif h_abs < 10.0 * abs(np.nextafter(t, direction * np.inf) - t):
            status = STEP_UNDERFLOW
            break
        h = direction * h_abs

        # samples in (t, t + h] (and t = 0 before the first step)
        while isample < n_times and (last or direction * ((times[isample] - t) - ct - h) <= 0.0):
            tau = (times[isample] - t) - ct
            if last and direction * (tau - h) > 0.0:
                tau = h
            for i in range(n):
                samples[isample, i] = _shift_out(y[i], _increment(X, i, p, tau) + comp[i],
                                                 origin, i)
            isample += 1

        # event: sign change of y[c] - value over the step
        if ev_max > 0:
            found = _crossing(X, y, comp, p, h, direction, t, ct, ev_comp, ev_hi, ev_lo,
                              ev_dir, ev_t, ev_y, n_events)
            if found:
                n_events += 1
                if n_events == ev_max:  # terminal: the crossing is the end point
                    t = ev_t[n_events - 1]
                    ct = 0.0
                    for i in range(n):
                        y[i] = ev_y[n_events - 1, i]
                        comp[i] = 0.0
                    steps += 1
                    err += n2 * h_abs ** p * min(1.0, h_abs / rho) + 6.0 * _EPS * xnorm
                    break

        # compensated update of state and time
        dnorm = 0.0
        for i in range(n):
            d = _increment(X, i, p, h)
            dnorm = max(dnorm, abs(d))
            y[i], comp[i] = _two_sum(y[i], d + comp[i])
        if last:
            t = t_end
            ct = 0.0
            done = True
        else:
            t, low = _two_sum(t, h)
            ct += low
        steps += 1
        err += n2 * h_abs ** p * min(1.0, h_abs / rho) + _EPS * (4.0 * dnorm + 2.0 * xnorm)
        if _distance2(y, comp, origin, pos, mu, npos) < r2min:
            status = COLLISION
            break
    if t_end == 0.0:
        while isample < n_times:
            for i in range(n):
                samples[isample, i] = _shift_out(y[i], comp[i], origin, i)
            isample += 1
    for k in range(n_events):
        for i in range(n):
            ev_y[k, i] = _shift_out(ev_y[k, i], 0.0, origin, i)
    ynorm = 0.0
    for i in range(n):
        y_out[i] = _shift_out(y[i], comp[i], origin, i)
        y_move[i] = (y[i] - start[i]) + (comp[i] - start_lo[i])
        ynorm = max(ynorm, abs(y_out[i]))
    err += _EPS * ynorm
    return status, t, steps, err, isample, n_events, order_used


@njit(**INNER)
def _distance2(y, comp, origin, pos, mu, npos):
    """Squared distance to the nearer primary of the caller's position origin + y + comp."""
    for i in range(npos):
        pos[i] = _shift_out(y[i], comp[i], origin, i)
    return distance2_min(pos, mu, npos)


@njit(nogil=True, **JIT)
def taylor_run(y0, t_end, mu, rtol, atol, times, max_steps, min_radius, y_out, y_move,
               samples, ev_comp, ev_value, ev_dir, ev_max, ev_t, ev_y, kernels, params, origin,
               abort):
    """One run of :func:`taylor` on the generated field (``kernels, params, origin`` of
    :func:`orbits.integrate.arguments.field_arguments`); the state reached and its move from ``y0``
    are written into ``y_out`` and ``y_move``."""
    n = y0.shape[0]
    return taylor((kernels, params), positions(n), origin, y0, t_end, mu, rtol, atol,
                  times, max_steps, min_radius, y_out, y_move, samples, ev_comp, ev_value,
                  ev_dir, ev_max, ev_t, ev_y, abort)
