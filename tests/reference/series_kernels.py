"""The series engine's numba kernels written by hand: the reference that the generated kernels
(:mod:`orbits.series.kernels`) are tested against, bit for bit, kept once in the tests.
"""

import math

import numba
import numpy as np

from orbits.series import lindstedt


@numba.njit(cache=True, no_cpython_wrapper=True)  # called from compiled code only
def _pair(zp, p, q, k, out):
    """out = order-k coefficient of z^p conj(z)^q from the eps series zp[p, l] = [z^p]_l."""
    m = out.shape[0]
    for s in range(m):
        out[s] = 0.0
    for ell in range(p, k - q + 1):   # [z^0]_l vanishes unless l = 0, and zp[0, 0] = 1
        for s in range(m):
            b = zp[q, k - ell, s]
            out[s] += zp[p, ell, s] * complex(b.real, -b.imag)


@numba.njit(cache=True, no_cpython_wrapper=True)  # called from compiled code only
def _compose(c, zp, k, lowest, acc, out):
    """out = order-k coefficient of sum_{n >= lowest} c[n, p] z^p conj(z)^(n-p) (real)."""
    out[:] = 0.0
    for n in range(lowest, k + 1):
        for p in range(n + 1):
            q = n - p
            if p < q or c[n, p] == 0.0:
                continue
            _pair(zp, p, q, k, acc)
            weight = 1.0 if p == q else 2.0   # the (q, p) term is the conjugate
            for s in range(out.shape[0]):
                out[s] += weight * (c[n, p] * acc[s]).real


@numba.njit(cache=True, no_cpython_wrapper=True)  # called from compiled code only
def _analyse(f, ct, st, top, cos_out, sin_out):
    """Fourier coefficients 0..top of samples f: cos_out[0] is the mean."""
    m = f.shape[0]
    for h in range(top + 1):
        a, b = 0.0, 0.0
        for s in range(m):
            a += f[s] * ct[s, h]
            b += f[s] * st[s, h]
        cos_out[h], sin_out[h] = 2.0 * a / m, 2.0 * b / m
    cos_out[0] *= 0.5


@numba.njit(cache=True)
def _recursion(c, w0, ct, st, x, dx, ddx, zp, w, wsq, cos_c, sin_c, sine_res, rhs_norms,
               real_work, acc):
    n1, m = x.shape
    rhs, spec_c, spec_s = real_work[0], real_work[1, :n1], real_work[2, :n1]
    for k in range(2, n1):
        for p in range(2, k + 1):        # [z^p]_k needs z up to order k - 1 only
            for ell in range(1, k - p + 2):
                for s in range(m):
                    zp[p, k, s] += zp[1, ell, s] * zp[p - 1, k - ell, s]
        _compose(c, zp, k, 2, acc, rhs)
        for j in range(1, k - 1):
            for s in range(m):
                rhs[s] -= wsq[j] * ddx[k - j, s]
        _analyse(rhs, ct, st, k, spec_c, spec_s)
        spec_c[0] *= 2.0                  # the norm counts the mean as rfft / (m / 2) does
        norm = 0.0
        for h in range(k + 1):
            norm += spec_c[h] ** 2 + spec_s[h] ** 2
        rhs_norms[k], sine_res[k] = math.sqrt(norm), spec_s[1]
        # secular cos: c1 + W_(k-1) = 0, then w_(k-1) from W = w^2
        wsq[k - 1] = -spec_c[1]
        tot = wsq[k - 1]
        for a in range(1, k - 1):
            tot -= w[a] * w[k - 1 - a]
        w[k - 1] = tot / (2.0 * w[0])
        for h in range(k + 1):
            if h != 1:
                d = wsq[0] * (1.0 - h * h)
                cos_c[k, h] = spec_c[h] / d
                sin_c[k, h] = spec_s[h] / d
        cos_c[k, 0] *= 0.5
        for s in range(m):
            a0, a1, a2 = 0.0, 0.0, 0.0
            for h in range(k + 1):
                cc, ss = cos_c[k, h], sin_c[k, h]
                a0 += ct[s, h] * cc + st[s, h] * ss
                a1 += h * (ct[s, h] * ss - st[s, h] * cc)
                a2 -= h * h * (ct[s, h] * cc + st[s, h] * ss)
            x[k, s] = a0
            dx[k, s] = a1
            ddx[k, s] = a2
        for s in range(m):
            y = 0.0
            for ell in range(k):
                y += w[ell] * dx[k - ell, s]
            zp[1, k, s] = complex(x[k, s], -y / w0)


@numba.njit(cache=True)
def _expand(p, zp, ct, st, pcos, psin, real_work, acc):
    """Fourier coefficients of [P(z)]_k, k = 1..N, into pcos[k], psin[k]."""
    rhs = real_work[0]
    for k in range(1, pcos.shape[0]):
        _compose(p, zp, k, 1, acc, rhs)
        _analyse(rhs, ct, st, k, pcos[k], psin[k])



def _kernel(c, w0, n_ord, extra):
    """The recursion and the compositions (numba) on the package's arrays
    (:func:`orbits.series.lindstedt._workspace`)."""
    arrays, (ecos, esin) = lindstedt._workspace(w0, n_ord, extra.shape[0])
    ct, st, _, _, _, zp, w, _, cos_c, sin_c, sine_res, rhs_norms, real_work, acc = arrays
    _recursion(c, w0, *arrays)
    w[n_ord] = 0.0
    for e in range(extra.shape[0]):
        _expand(extra[e], zp, ct, st, ecos[e], esin[e], real_work, acc)
    return w, cos_c, sin_c, sine_res, rhs_norms, ecos, esin


@numba.njit(cache=True)
def _inverse_distance(a0, a1, degree, zeta_degree):
    """1/|d0 + xi e1 + eta e2 + zeta e3| to total ``degree`` and to ``zeta_degree`` in zeta, as
    an array ``c[i, j, k]`` of shape ``(degree + 1, degree + 1, zeta_degree + 1)``, for a unit
    in-plane ``d0`` with ``(a0, a1) = (d0.e1, d0.e2)``.

    Legendre recursion (module docs) on homogeneous parts, which occupy disjoint entries
    (``i + j + k = n``), so they are summed in place.  An entry reads only entries of the same
    or lower power of zeta, so a smaller ``zeta_degree`` (0: the plane z = 0) leaves the
    entries kept unchanged.
    """
    c = np.zeros((degree + 1, degree + 1, zeta_degree + 1))
    c[0, 0, 0] = 1.0
    if degree >= 1:
        c[1, 0, 0], c[0, 1, 0] = -a0, -a1
    for n in range(1, degree):
        for i in range(n + 2):
            for j in range(max(0, n + 1 - i - zeta_degree), n + 2 - i):
                k = n + 1 - i - j
                x_t = 0.0
                if i > 0:
                    x_t -= a0 * c[i - 1, j, k]
                if j > 0:
                    x_t -= a1 * c[i, j - 1, k]
                rho_t = 0.0
                if i > 1:
                    rho_t += c[i - 2, j, k]
                if j > 1:
                    rho_t += c[i, j - 2, k]
                if k > 1:
                    rho_t += c[i, j, k - 2]
                c[i, j, k] = ((2 * n + 1) * x_t - n * rho_t) / (n + 1)
    return c



@numba.njit(cache=True)
def _multiply(a, b, degree):
    out = np.zeros_like(a)
    n = a.shape[0]
    for i1 in range(n):
        for j1 in range(n - i1):
            c = a[i1, j1]
            if c == 0.0:
                continue
            rem = degree - i1 - j1
            if rem < 0:
                continue
            for i2 in range(rem + 1):
                for j2 in range(rem - i2 + 1):
                    out[i1 + i2, j1 + j2] += c * b[i2, j2]
    return out
