"""The Taylor stepper on SIMD lanes: a batch of independent states, ``w`` at a time.

The rows of a batch are taken in groups of ``w`` (the lane width of the generated kernel,
:func:`orbits.core.generated.llvm.simd_width`), and one call of the lane kernel gives the Taylor
coefficients of all ``w`` states at once (``X`` of shape ``(n, p + 1, w)``, the lane
innermost).  Everything else is the single-state method of :mod:`orbits.core.taylor`, lane by
lane: the L4-centred coordinates and the compensated sums of state and time, the Jorba-Zou
step from the lane's own last two coefficients, the last step clamped to the lane's end, the
collision guard and the error estimate.  One order serves the group at each step: the larger
of the lanes' own (``p_abs`` or ``p_rel``, by each lane's absolute or relative mode), so a lane
never gets a lower order than it would alone; when all lanes agree (a batch of similar states)
every lane's steps are those of a single run, bit for bit.  A lane that has finished keeps its
last state in the kernel's input (finite, so the group's evaluation stays finite) and is not
updated.  No samples, no events.
"""

import math

import numpy as np
from numba import njit

from .fields import INNER, call_address, distance2_min, positions
from .status import COLLISION, INTERRUPTED, MAX_STEPS, NON_FINITE, STEP_UNDERFLOW, SUCCESS

_EPS = 2.220446049250313e-16


@njit(**INNER)
def _two_sum(a, b):
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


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
def _shift_out(hi, lo, origin, i):
    """``origin[:, i] + (hi + lo)`` rounded once (the coordinate of the field back to the
    caller's; ``|hi + lo|`` small against the origin, so TwoSum keeps its low part)."""
    s, e = _two_sum(origin[0, i], hi)
    return s + (e + (lo + origin[1, i]))


@njit(**INNER)
def _distance2(y, comp, origin, pos, mu, npos, lane):
    """Squared distance to the nearer primary of lane ``lane``'s position."""
    for i in range(npos):
        pos[i] = _shift_out(y[i, lane], comp[i, lane], origin, i)
    return distance2_min(pos, mu, npos)


@njit(**INNER)
def taylor_lanes(y0s, t_ends, mu, rtol, atol, max_steps, min_radius, y_outs, stats, t_out,
                 err_out, kernels, params, origin, abort):
    """Integrate every row of ``y0s`` from t = 0 to ``t_ends[row]`` (see the module notes).

    ``kernels`` is int64 ``[address at p_abs, p_abs, address at p_rel, p_rel]`` of lane kernels
    (``X`` of ``max(p_abs, p_rel) + 1`` columns), ``params`` the parameters per lane
    ``(n_params, w)``, ``origin`` the double-double origin (2, n).  Outputs as the batch entry
    points of :mod:`orbits.core.kernels`: ``stats[row] = (status, steps, 0, steps)``.
    """
    rows, n = y0s.shape
    w = params.shape[1]
    npos = positions(n)
    p_abs, p_rel = kernels[1], kernels[3]
    p_max = max(p_abs, p_rel)
    X = np.empty((n, p_max + 1, w))
    y = np.empty((n, w))
    comp = np.empty((n, w))
    pos = np.empty(3)
    t = np.empty(w)
    ct = np.empty(w)
    err = np.empty(w)
    steps = np.empty(w, dtype=np.int64)
    status = np.empty(w, dtype=np.int64)
    active = np.empty(w, dtype=np.bool_)
    factors = np.empty(p_max + 1)
    for p in range(2, p_max + 1):
        factors[p] = math.exp(-2.0 - 0.7 / (p - 1))
    r2min = min_radius * min_radius
    for g0 in range(0, rows, w):
        m = min(w, rows - g0)
        for lane in range(w):
            row = g0 + (lane if lane < m else 0)  # idle lanes carry a copy of the first
            for i in range(n):
                s, e = _two_sum(y0s[row, i], -origin[0, i])
                y[i, lane], comp[i, lane] = _two_sum(s, e - origin[1, i])
            t[lane] = 0.0
            ct[lane] = 0.0
            err[lane] = 0.0
            steps[lane] = 0
            status[lane] = SUCCESS
            active[lane] = lane < m and t_ends[row] != 0.0
            if lane < m and _distance2(y, comp, origin, pos, mu, npos, lane) < r2min:
                status[lane] = COLLISION
                active[lane] = False
        while True:
            p = 0
            for lane in range(w):
                if active[lane]:
                    if steps[lane] >= max_steps:
                        status[lane] = MAX_STEPS
                        active[lane] = False
                        continue
                    xnorm = 0.0
                    for i in range(n):
                        xnorm = max(xnorm, abs(y[i, lane]))
                    p = max(p, p_abs if rtol * xnorm <= atol else p_rel)
            if p == 0:
                break  # every lane has finished
            if abort[0] != 0:
                for lane in range(w):
                    if active[lane]:
                        status[lane] = INTERRUPTED
                        active[lane] = False
                break
            for i in range(n):
                for lane in range(w):
                    X[i, 0, lane] = y[i, lane]
            call_address(kernels[0] if p == kernels[1] else kernels[2], X, params)
            factor = factors[p]
            for lane in range(w):
                if not active[lane]:
                    continue
                row = g0 + lane
                xnorm = 0.0
                for i in range(n):
                    xnorm = max(xnorm, abs(y[i, lane]))
                scale = 1.0 if rtol * xnorm <= atol else xnorm
                n1 = 0.0
                n2 = 0.0
                for i in range(n):
                    a1 = abs(X[i, p - 1, lane])
                    a2 = abs(X[i, p, lane])
                    if not a1 <= n1:
                        n1 = a1
                    if not a2 <= n2:
                        n2 = a2
                if not (math.isfinite(n1) and math.isfinite(n2)):
                    status[lane] = NON_FINITE
                    active[lane] = False
                    continue
                rho = radius(n1, n2, scale, p)
                h_abs = rho * factor
                direction = 1.0 if t_ends[row] >= 0.0 else -1.0
                remaining = direction * ((t_ends[row] - t[lane]) - ct[lane])
                last = h_abs >= remaining
                if last:
                    h_abs = remaining
                elif h_abs < 10.0 * abs(np.nextafter(t[lane], direction * np.inf) - t[lane]):
                    status[lane] = STEP_UNDERFLOW
                    active[lane] = False
                    continue
                h = direction * h_abs
                dnorm = 0.0
                for i in range(n):
                    acc = X[i, p, lane]
                    for k in range(p - 1, 0, -1):
                        acc = acc * h + X[i, k, lane]
                    d = acc * h
                    dnorm = max(dnorm, abs(d))
                    y[i, lane], comp[i, lane] = _two_sum(y[i, lane], d + comp[i, lane])
                if last:
                    t[lane] = t_ends[row]
                    ct[lane] = 0.0
                    active[lane] = False
                else:
                    tt, low = _two_sum(t[lane], h)
                    t[lane] = tt
                    ct[lane] += low
                steps[lane] += 1
                err[lane] += n2 * h_abs ** p * min(1.0, h_abs / rho) + _EPS * (4.0 * dnorm
                                                                            + 2.0 * xnorm)
                if _distance2(y, comp, origin, pos, mu, npos, lane) < r2min:
                    status[lane] = COLLISION
                    active[lane] = False
        for lane in range(m):
            row = g0 + lane
            ynorm = 0.0
            for i in range(n):
                y_outs[row, i] = _shift_out(y[i, lane], comp[i, lane], origin, i)
                ynorm = max(ynorm, abs(y_outs[row, i]))
            stats[row, 0] = status[lane]
            stats[row, 1] = steps[lane]
            stats[row, 2] = 0
            stats[row, 3] = steps[lane]
            t_out[row] = t[lane]
            err_out[row] = err[lane] + _EPS * ynorm
