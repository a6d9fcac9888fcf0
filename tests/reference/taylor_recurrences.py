"""Hand-written Taylor recurrences of the CR3BP in L4-centred coordinates: the reference that
the kernels generated from the model's equations (:mod:`orbits.core.generated`) are tested
against, derived and written by hand, kept once in the tests.

The field is ``cr3bp(X, W, p, mu)``: given the state in column 0 of ``X`` (rows = components,
columns = normalised Taylor coefficients ``x_k = x^(k)(t) / k!``) it fills columns 1..p with the
coefficients of the solution through ``X[:, 0]``.  ``W`` is scratch space of shape
``(N_AUX, p + 1)``.  Rows of ``X``, chosen by their number:

* 4, planar: dx, dy, vx, vy;  20: those, then the 4x4 STM row-major;
* 6, spatial: dx, dy, dz, vx, vy, vz;  42: those, then the 6x6 STM row-major.

Frame: synodic, but centred on L4: ``d = X - X_L4`` with ``X_L4 = (1/2 - mu, sqrt(3)/2, 0)``
(the velocities and the STM are unchanged by the shift; :func:`origin` gives ``X_L4`` as a
double-double for the shift in and out, done by the stepper).  Why: in barycentric
coordinates the field sums O(1) terms that cancel near L4 (``x - g1 (x + mu) - g2 (x - 1 +
mu)``), so every evaluation carries an absolute rounding noise of about 1e-16 while the
accelerations are only ``~ omega^2 |d|``, and the state itself is rounded to ulp(0.5) at every
evaluation point; over the long periods of small mass ratios (T ~ 1390 at Sun-Earth) that noise
drives a phase drift far larger than the true closure of the orbits being verified.  Centred,
every term below is O(|d|) near L4 and rounds relative to |d|.

Field (derived here).  The primaries are at distance 1 from L4: with offsets
``D1 = 1/2 + dx``, ``D2 = dx - 1/2``, ``Y = sqrt(3)/2 + dy``, ``Z = dz`` (primary-to-body),
``u_i = r_i^2 = 1 + s_i``, ``s_{1,2} = +-dx + sqrt(3) dy + |d|^2``, and ``c_1 = 1 - mu``,
``c_2 = mu``, ``E_i = c_i (r_i^-3 - 1)``, ``E = E1 + E2``, the constant and linear terms of
the barycentric field cancel identically (``(1 - mu) D1 + mu D2 = x`` and ``c_1 + c_2 = 1``):

* ``ax = 2 vy - E1 D1 - E2 D2``,  ``ay = -2 vx - E Y``,  ``az = -dz - E Z``,

evaluated as ``E1 D1 + E2 D2 = (E1 - E2) / 2 + E dx`` and ``E Y = (sqrt(3)/2) E + E dy``
(sqrt(3)/2 as a double-double): the rounding of the O(1) offsets ``1/2 + dx`` and
``sqrt(3)/2 + dy`` (5.5e-17 each) would otherwise enter every force term as an absolute error
``~ 5e-17 |E|``, large against the net acceleration ``~ omega_long^2 |d|`` of a long-period
orbit at small mu (the offsets are kept for r^2 and the Hessian, which are O(1)).  Within
``r^2 <= 1/2`` of a primary the split parts are large and cancel (``E ~ r^-3``, ``Y ~ r``),
so there, chosen once per step, the forces use the offsets ``D1, D2, Y`` themselves.

Recurrences (``(a b)_k = sum_{j<=k} a_j b_{k-j}``): the squares ``(D D)_k`` etc. give
``u_k``; ``g_i = c_i u_i^alpha`` from ``u g' = alpha u' g``:
``g_k = sum_{j<k} (alpha (k - j) - j) u_{k-j} g_j / (k u_0)`` for ``k >= 1``, with ``g_j = E_j``
for ``j >= 1`` and ``g_0 = c + E_0`` (so ``E_k = g_k`` for ``k >= 1``: only the zeroth
coefficient needs care, see :func:`_inverse_cube`), ``alpha = -3/2``; then
``q_{k+1} = q'_k / (k + 1)`` for each component.

Hessian of Omega for the STM, with ``a_i = c_i u_i^{-5/2}`` (same recurrence, alpha = -5/2),
``H = a1 + a2``, ``Q = a1 D1 + a2 D2``, and ``1 - G = -E`` (``G = g1 + g2``), the only
cancelling piece: ``Oxx = -E + 3 (a1 D1^2 + a2 D2^2)``, ``Oyy = -E + 3 H Y^2``,
``Ozz = -1 - E + 3 H Z^2``, ``Oxy = 3 Q Y``, ``Oxz = 3 Q Z``, ``Oyz = 3 H Y Z``; then
``Phi' = A Phi`` coefficient by coefficient, ``A = [[0, I], [Hess, C]]``,
``C = [[0, 2, 0], [-2, 0, 0], [0, 0, 0]]`` (the STM is invariant under the shift).

The STM coefficients thus come from the same recurrences as the state, order by order.
"""

import math

import numpy as np
from numba import njit

# numba options: cached, IEEE arithmetic, numpy's error model (inf, not an exception)
JIT = dict(cache=True, fastmath=False, error_model="numpy")

# fused multiply-add allowed (one rounding instead of two; no reassociation, NaN and inf kept)
_SERIES_JIT = dict(JIT, fastmath={"contract"})

# sqrt(3) / 2 as a double-double (hi + lo, |lo| < ulp(hi) / 2), and sqrt(3) to a double
_S3_HI = 0.8660254037844386
_S3_LO = 5.0175421109034514e-17
_SQRT3 = 1.7320508075688772

# scratch rows
_D1, _D2, _S1, _S2, _SY, _SZ, _U1, _U2, _E1, _E2, _E, _Y = range(12)
_A1, _A2, _H, _Q, _HY, _OXX, _OYY, _OZZ, _OXY, _OXZ, _OYZ = range(12, 23)
_NEAR = 23  # column 0: 1.0 when within r^2 <= 1/2 of a primary (the offset form of the forces)


@njit(**JIT)
def origin(mu, n):
    """L4 (the origin of the coordinates of :func:`cr3bp`) for a vector of length n, as a
    double-double: row 0 the high parts, row 1 the low parts (zeros past the position)."""
    o = np.empty((2, n))
    for i in range(n):
        o[0, i] = 0.0
        o[1, i] = 0.0
    hi = 0.5 - mu
    b = hi - 0.5
    o[0, 0] = hi
    o[1, 0] = (0.5 - (hi - b)) + (-mu - b)  # TwoSum(0.5, -mu): hi + lo = 1/2 - mu exactly
    o[0, 1] = _S3_HI
    o[1, 1] = _S3_LO
    return o


@njit(**_SERIES_JIT)
def _inverse_cube(s, u_offsets):
    """``(u, r^-3 - 1)`` at ``u = r^2 = 1 + s`` without cancellation.

    Far from the primary (``s > -1/2``, i.e. r^2 > 1/2) the L4-centred ``s`` is accurate
    relative to |d| but ``1 + s`` is rounded to ulp(1): ``r^-3 - 1`` from ``1 / (u sqrt(u))``
    would carry an absolute error of ~2e-16 whatever |d|, the noise this frame removes.  So
    ``r^-3 - 1 = (1 - u^3) / (u^{3/2} (1 + u^{3/2}))`` with ``1 - u^3 = -s (3 + 3 s + s^2)``
    exactly: relative accuracy a few ulp for every s.  Near the primary (s -> -1) ``1 + s``
    cancels instead, so u is taken from the primary-to-body offsets (``u_offsets``, whose
    x part ``1/2 + dx`` is exact there by Sterbenz's lemma), and ``r^-3 - 1`` is large, so
    the direct form is accurate.  The threshold 1/2 is where neither choice loses anything.
    """
    if s > -0.5:
        u = 1.0 + s
        q = u * math.sqrt(u)
        return u, -s * (3.0 + s * (3.0 + s)) / (q * (1.0 + q))
    return u_offsets, 1.0 / (u_offsets * math.sqrt(u_offsets)) - 1.0


# The loops index the 2-D arrays directly (``A[i, j]``; a row view costs a reference-count
# update) and each computes several independent sums at once, for instruction-level
# parallelism.  Each function runs all the levels k of its part in one call: a call of a
# compiled function with array arguments costs two atomic reference-count updates per array,
# which one call per level would pay at every level.  (The state rows need
# nothing of the STM, and level k of the Hessian and the STM only levels <= k of the state,
# so the parts run one after the other.)
@njit(**_SERIES_JIT)
def _forces(X, W, p, mu, npos):
    """Levels k = 0..p-1 of the state recurrences (position rows 0..npos-1, velocities after
    them): fills W[:, k] (offsets, squares, r^2, E = c (r^-3 - 1)) and X[:, k + 1] of the
    state rows."""
    for k in range(p):
        if k == 0:
            W[_D1, 0] = 0.5 + X[0, 0]
            W[_D2, 0] = X[0, 0] - 0.5
            W[_Y, 0] = (X[1, 0] + _S3_HI) + _S3_LO
        else:
            W[_D1, k] = X[0, k]
            W[_D2, k] = X[0, k]
            W[_Y, k] = X[1, k]
        # squares (a a)_k = 2 a_0 a_k + sum_{0<j<k} a_j a_{k-j} (k >= 1); D1 and D2 share
        # every coefficient but the zeroth, so their sums share the middle terms
        if k == 0:
            s1 = W[_D1, 0] * W[_D1, 0]
            s2 = W[_D2, 0] * W[_D2, 0]
            sy = W[_Y, 0] * W[_Y, 0]
            sz = X[2, 0] * X[2, 0] if npos == 3 else 0.0
        else:
            sx = 0.0
            sy = 0.0
            sz = 0.0
            for j in range(1, (k + 1) // 2):
                sx += X[0, j] * X[0, k - j]
                sy += X[1, j] * X[1, k - j]
            if npos == 3:  # z terms in a loop of their own: no branch in the planar loop
                for j in range(1, (k + 1) // 2):
                    sz += X[2, j] * X[2, k - j]
            sx *= 2.0
            sy *= 2.0
            sz *= 2.0
            if k % 2 == 0:
                h = k // 2
                sx += X[0, h] * X[0, h]
                sy += X[1, h] * X[1, h]
                if npos == 3:
                    sz += X[2, h] * X[2, h]
            xk2 = 2.0 * X[0, k]
            s1 = sx + W[_D1, 0] * xk2
            s2 = sx + W[_D2, 0] * xk2
            sy += 2.0 * W[_Y, 0] * X[1, k]
            if npos == 3:
                sz += 2.0 * X[2, 0] * X[2, k]
        W[_S1, k] = s1
        W[_S2, k] = s2
        W[_SY, k] = sy
        W[_SZ, k] = sz
        W[_U1, k] = s1 + sy + sz
        W[_U2, k] = s2 + sy + sz
        # E = c (u^(-3/2) - 1), and in the same loop (they read the same E_j) the terms j < k
        # of the force sums of the far field
        fx = 0.0
        fy = 0.0
        fz = 0.0
        if k == 0:
            dx = X[0, 0]
            dy = X[1, 0]
            dd = dx * dx + dy * dy + (X[2, 0] * X[2, 0] if npos == 3 else 0.0)
            common = _SQRT3 * dy + dd
            u1, e1 = _inverse_cube(common + dx, W[_U1, 0])
            u2, e2 = _inverse_cube(common - dx, W[_U2, 0])
            W[_U1, 0] = u1
            W[_U2, 0] = u2
            W[_E1, 0] = (1.0 - mu) * e1
            W[_E2, 0] = mu * e2
            W[_NEAR, 0] = 1.0 if min(common + dx, common - dx) <= -0.5 else 0.0
        else:
            g1 = -1.5 * k * W[_U1, k] * (1.0 - mu)  # the constant c of g_0 = c + E_0
            g2 = -1.5 * k * W[_U2, k] * mu
            # the weight -1.5 (k - j) - j as a float counter (exact: multiples of 1/2), which
            # spares two int-to-float conversions per term
            w = -1.5 * k
            for j in range(k):
                g1 += w * W[_U1, k - j] * W[_E1, j]
                g2 += w * W[_U2, k - j] * W[_E2, j]
                w += 0.5
                e = W[_E, j]
                fx += e * X[0, k - j]
                fy += e * X[1, k - j]
                if npos == 3:
                    fz += e * X[2, k - j]
            W[_E1, k] = g1 / (k * W[_U1, 0])
            W[_E2, k] = g2 / (k * W[_U2, 0])
        e = W[_E1, k] + W[_E2, k]
        W[_E, k] = e
        if npos == 3:
            fz += e * X[2, 0]
        # forces: far from the primaries with the O(1) parts of the offsets D1, D2, Y split off,
        # near one with the offsets themselves (the split parts would cancel there; module notes)
        if W[_NEAR, 0] == 0.0:
            fx += e * X[0, 0]
            fy += e * X[1, 0]
            fx += 0.5 * (W[_E1, k] - W[_E2, k])
            fy += _S3_HI * e + _S3_LO * e
        else:
            fx = 0.0
            fy = 0.0
            for j in range(k + 1):
                fx += W[_E1, j] * W[_D1, k - j] + W[_E2, j] * W[_D2, k - j]
                fy += W[_E, j] * W[_Y, k - j]
        inv = 1.0 / (k + 1)
        for i in range(npos):
            X[i, k + 1] = X[npos + i, k] * inv
        X[npos, k + 1] = (2.0 * X[npos + 1, k] - fx) * inv
        X[npos + 1, k + 1] = (-2.0 * X[npos, k] - fy) * inv
        if npos == 3:
            X[5, k + 1] = (-X[2, k] - fz) * inv


@njit(**_SERIES_JIT)
def _hessian(X, W, p, mu, npos):
    """Levels 0..p-1 of the Hessian entries of Omega along the solution (needs W of
    _forces).  One loop per level: the terms j < k of every sum need only levels < k, so
    they run in the loop of the a_i recurrence and the terms j = k follow it."""
    for k in range(p):
        q = 0.0
        pxx = 0.0
        hyy = 0.0
        hzz = 0.0
        hy = 0.0
        oxy = 0.0
        oxz = 0.0
        oyz = 0.0
        hyy3 = 0.0
        if k == 0:
            u1 = W[_U1, 0]
            u2 = W[_U2, 0]
            W[_A1, 0] = (1.0 - mu) / (u1 * u1 * math.sqrt(u1))
            W[_A2, 0] = mu / (u2 * u2 * math.sqrt(u2))
        else:
            a1 = 0.0
            a2 = 0.0
            w = -2.5 * k  # -2.5 (k - j) - j
            for j in range(k):
                a1 += w * W[_U1, k - j] * W[_A1, j]
                a2 += w * W[_U2, k - j] * W[_A2, j]
                w += 1.5
                i = k - j
                q += W[_H, j] * X[0, i]  # D1_i = D2_i = dx_i for i >= 1
                pxx += W[_A1, j] * W[_S1, i] + W[_A2, j] * W[_S2, i]
                oxy += W[_Q, j] * W[_Y, i]
                if npos == 2:
                    hyy += W[_H, j] * W[_SY, i]
                else:
                    hzz += W[_H, j] * W[_SZ, i]
                    hy += W[_H, j] * W[_Y, i]
                    oxz += W[_Q, j] * X[2, i]
                    oyz += W[_HY, j] * X[2, i]
                    hyy3 += W[_HY, j] * W[_Y, i]
            W[_A1, k] = a1 / (k * W[_U1, 0])
            W[_A2, k] = a2 / (k * W[_U2, 0])
        h = W[_A1, k] + W[_A2, k]
        W[_H, k] = h
        q += W[_A1, k] * W[_D1, 0] + W[_A2, k] * W[_D2, 0]
        pxx += W[_A1, k] * W[_S1, 0] + W[_A2, k] * W[_S2, 0]
        if npos == 2:
            hyy += h * W[_SY, 0]
        else:
            hzz += h * W[_SZ, 0]
            hy += h * W[_Y, 0]
        W[_Q, k] = q
        W[_HY, k] = hy
        oxy += q * W[_Y, 0]
        W[_OXX, k] = -W[_E, k] + 3.0 * pxx
        W[_OXY, k] = 3.0 * oxy
        if npos == 2:
            W[_OYY, k] = -W[_E, k] + 3.0 * hyy
        else:
            oxz += q * X[2, 0]
            oyz += hy * X[2, 0]
            hyy3 += hy * W[_Y, 0]
            one = 1.0 if k == 0 else 0.0
            W[_OYY, k] = -W[_E, k] + 3.0 * hyy3
            W[_OZZ, k] = -one - W[_E, k] + 3.0 * hzz
            W[_OXZ, k] = 3.0 * oxz
            W[_OYZ, k] = 3.0 * oyz

@njit(**_SERIES_JIT)
def _stm_planar(X, W, p):
    """Levels 0..p-1 of Phi' = A Phi (planar; Phi row-major in rows 4..19), the four
    columns at once."""
    for k in range(p):
        inv = 1.0 / (k + 1)
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        a3 = 0.0
        b0 = 0.0
        b1 = 0.0
        b2 = 0.0
        b3 = 0.0
        for m in range(k + 1):
            oxx = W[_OXX, m]
            oxy = W[_OXY, m]
            oyy = W[_OYY, m]
            i = k - m
            x0 = X[4, i]
            x1 = X[5, i]
            x2 = X[6, i]
            x3 = X[7, i]
            y0 = X[8, i]
            y1 = X[9, i]
            y2 = X[10, i]
            y3 = X[11, i]
            a0 += oxx * x0 + oxy * y0
            a1 += oxx * x1 + oxy * y1
            a2 += oxx * x2 + oxy * y2
            a3 += oxx * x3 + oxy * y3
            b0 += oxy * x0 + oyy * y0
            b1 += oxy * x1 + oyy * y1
            b2 += oxy * x2 + oyy * y2
            b3 += oxy * x3 + oyy * y3
        X[12, k + 1] = (a0 + 2.0 * X[16, k]) * inv
        X[13, k + 1] = (a1 + 2.0 * X[17, k]) * inv
        X[14, k + 1] = (a2 + 2.0 * X[18, k]) * inv
        X[15, k + 1] = (a3 + 2.0 * X[19, k]) * inv
        X[16, k + 1] = (b0 - 2.0 * X[12, k]) * inv
        X[17, k + 1] = (b1 - 2.0 * X[13, k]) * inv
        X[18, k + 1] = (b2 - 2.0 * X[14, k]) * inv
        X[19, k + 1] = (b3 - 2.0 * X[15, k]) * inv
        for j in range(4):
            X[4 + j, k + 1] = X[12 + j, k] * inv
            X[8 + j, k + 1] = X[16 + j, k] * inv


@njit(**_SERIES_JIT)
def _stm_spatial(X, W, p):
    """Levels 0..p-1 of Phi' = A Phi (spatial; Phi row-major in rows 6..41), two columns at
    a time."""
    for k in range(p):
        inv = 1.0 / (k + 1)
        for j in range(0, 6, 2):
            a0 = 0.0
            a1 = 0.0
            a2 = 0.0
            b0 = 0.0
            b1 = 0.0
            b2 = 0.0
            for m in range(k + 1):
                oxx = W[_OXX, m]
                oyy = W[_OYY, m]
                ozz = W[_OZZ, m]
                oxy = W[_OXY, m]
                oxz = W[_OXZ, m]
                oyz = W[_OYZ, m]
                i = k - m
                q0 = X[6 + j, i]
                q1 = X[12 + j, i]
                q2 = X[18 + j, i]
                r0 = X[7 + j, i]
                r1 = X[13 + j, i]
                r2 = X[19 + j, i]
                a0 += oxx * q0 + oxy * q1 + oxz * q2
                a1 += oxy * q0 + oyy * q1 + oyz * q2
                a2 += oxz * q0 + oyz * q1 + ozz * q2
                b0 += oxx * r0 + oxy * r1 + oxz * r2
                b1 += oxy * r0 + oyy * r1 + oyz * r2
                b2 += oxz * r0 + oyz * r1 + ozz * r2
            X[24 + j, k + 1] = (a0 + 2.0 * X[30 + j, k]) * inv
            X[30 + j, k + 1] = (a1 - 2.0 * X[24 + j, k]) * inv
            X[36 + j, k + 1] = a2 * inv
            X[25 + j, k + 1] = (b0 + 2.0 * X[31 + j, k]) * inv
            X[31 + j, k + 1] = (b1 - 2.0 * X[25 + j, k]) * inv
            X[37 + j, k + 1] = b2 * inv
        for j in range(6):
            X[6 + j, k + 1] = X[24 + j, k] * inv
            X[12 + j, k + 1] = X[30 + j, k] * inv
            X[18 + j, k + 1] = X[36 + j, k] * inv


N_AUX = 24  # scratch rows


@njit(inline="always", **_SERIES_JIT)
def cr3bp(X, W, p, mu):
    """The CR3BP field (L4-centred) chosen by the number of rows of ``X``: 4 planar, 20 planar
    + STM, 6 spatial, 42 spatial + STM (one function, not four: each compiled function costs
    compile time; the literal ``npos`` still gives each dimension its own specialisation).
    Inlined into its caller (numba IR): compiled on its own, it and everything it calls were
    optimised once more as a library of their own."""
    n = X.shape[0]
    if n == 4 or n == 20:
        _forces(X, W, p, mu, 2)
        if n == 20:
            _hessian(X, W, p, mu, 2)
            _stm_planar(X, W, p)
    else:
        _forces(X, W, p, mu, 3)
        if n == 42:
            _hessian(X, W, p, mu, 3)
            _stm_spatial(X, W, p)
