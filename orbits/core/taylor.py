"""Adaptive-order Taylor stepper (Jorba & Zou 2005), generic in the field.

Method
------
At each step the Taylor coefficients ``X[:, k] = x^(k)(t) / k!`` of the solution through the
current state are computed to order ``p`` by automatic differentiation (the kernel generated
from the model's equations, :func:`orbits.core.fields.coefficients`; :mod:`orbits.core.generated`).  Order and step follow Jorba & Zou (Experiment. Math. 14,
2005, Sec. 3.2), with heyoka's safety factor:

* ``eps = atol`` if ``rtol * |x|_inf <= atol`` (absolute mode, scale 1), else ``eps = rtol``
  (relative mode, scale ``|x|_inf``); order ``p = ceil(-ln(eps) / 2 + 1)``.  Here ``x`` is the
  vector in the field's coordinates (centred on ``origin``: for the CR3BP, on L4), so ``rtol``
  is relative to the distance from L4;
* radius ``rho = min((scale / |X[:, p-1]|_inf)^(1/(p-1)), (scale / |X[:, p]|_inf)^(1/p))`` and
  step ``h = rho exp(-2 - 0.7 / (p - 1))``, so the terms decay like ``e^{-2k}`` and the first
  neglected one is about ``eps * scale``.  Every step is accepted (no rejections).

All components (the STM included) enter the norms.  The step ends are summed with
compensated (TwoSum) addition for both the time and the state: the low parts are carried in
``ct`` and ``comp`` so that rounding does not accumulate over long arcs; the field is
evaluated at the rounded state.

Coordinates: the field works in coordinates centred on ``origin`` (a double-double), which the
stepper subtracts from the initial state and the event plane, and adds back to every output
(samples, crossings, final state) with one rounding; the collision guard uses the caller's
coordinates.  Centred on L4, the state near L4 is held to ulp(|d|), not ulp(0.5), and the
field's rounding is relative to |d| (:mod:`orbits.model.equations`).

Dense output and events
-----------------------
Samples inside a step are the Taylor polynomial of that step evaluated at ``tau = t_s - t``.
An event is a crossing of ``y[c] = value`` (``c = ev_comp``) with sign change between the
ends of a step; its time is the root of the step's polynomial, found by safeguarded Newton
iteration to a relative width of a few ulp in ``tau``.  Two crossings inside one step (a
graze) are not detected.  ``ev_dir`` = +1 / -1 keeps only crossings where ``y[c]`` increases /
decreases with time, 0 keeps both; the run stops (status SUCCESS) at the ``ev_max``-th kept
crossing, whose time and state become the result.

Error estimate
--------------
The kernel returns ``sum over steps of (|X[:, p]| |h|^p (|h| / rho) + eps_mach (4 |delta| +
2 |x|))`` plus ``eps_mach |x_end|`` (caller's coordinates): per step the estimated next Taylor
term (truncation), the rounding of the increment ``delta`` and that of the field evaluated at
the rounded (centred) state ``x``, summed linearly.  The linear sum stands for the linear
growth of rounding errors along the track of a stable orbit (an energy error becomes a phase
drift): measured against heyoka in quadruple precision on L4 orbits (Earth-Moon to Sun-Earth,
T from 6 to 1400, ``python benchmarks/bench_honesty.py``), it is 0.4 to 34 times the true
error (the large ratios on short arcs, where the truncation term dominates and is
pessimistic; the smallest on T ~ 1400).  Without the ``2 |x|`` term it would underestimate
the error of long arcs.  It does not model exponential growth: on unstable arcs or close
approaches the error can be larger.
"""

import math

import numpy as np
from numba import njit

from .fields import INNER, JIT, coefficients, distance2_min
from .status import COLLISION, INTERRUPTED, MAX_STEPS, NON_FINITE, STEP_UNDERFLOW, SUCCESS

_EPS = 2.220446049250313e-16


@njit(**JIT)
def order_for(tol):
    """Jorba-Zou order for a tolerance: ceil(-ln(tol) / 2 + 1), at least 2."""
    return max(2, int(math.ceil(-math.log(tol) / 2.0 + 1.0)))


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
def _two_sum(a, b):
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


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
def radius(n1, n2, scale, p):
    """The Jorba-Zou radius ``min((scale / n1)^(1/(p-1)), (scale / n2)^(1/p))`` from the
    norms of the last two coefficients (through logarithms: two logs and one exp instead of
    two pows)."""
    log_rho = math.inf
    if n1 > 0.0:
        log_rho = math.log(scale / n1) / (p - 1)
    if n2 > 0.0:
        log_rho = min(log_rho, math.log(scale / n2) / p)
    return math.exp(log_rho)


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
def _shift_out(hi, lo, origin, i):
    """``origin[:, i] + (hi + lo)`` rounded once (the coordinate of the field back to the
    caller's; ``|hi + lo|`` small against the origin, so TwoSum keeps its low part)."""
    s, e = _two_sum(origin[0, i], hi)
    return s + (e + (lo + origin[1, i]))


@njit(inline="always", **JIT)
def taylor(field_args, npos, origin, y0, t_end, mu, rtol, atol, times, max_steps,
           min_radius, y_out, y_move, samples, ev_comp, ev_value, ev_dir, ev_max, ev_t, ev_y,
           abort):
    """Integrate from t = 0 to ``t_end`` (either sign); see the module docstring.

    The field (``field_args``, :func:`orbits.core.fields.coefficients`) works in coordinates
    centred on ``origin`` (a double-double, shape (2, n), see
    :meth:`orbits.model.problem.CR3BP.taylor_origin`); every input and output here is in the caller's
    coordinates, ``origin + centred``.  Writes the last state reached into ``y_out``, its
    difference from ``y0`` (formed in the centred coordinates, before rounding to the
    caller's) into ``y_move``, the states at ``times`` (sorted in the direction of
    integration) into ``samples`` and the first ``ev_max`` kept crossings into ``ev_t`` /
    ``ev_y`` (``ev_max = 0``: no events).  A nonzero ``abort[0]``, read before every step
    (another thread sets it), ends the run with status INTERRUPTED.  Returns ``(status, t,
    steps, error_estimate, n_sampled, n_events, max_order)``.  Inlined into the entry point
    that fixes the field (:mod:`orbits.core.kernels`), which spares a compile of its own.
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
