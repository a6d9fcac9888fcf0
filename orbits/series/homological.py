"""The degree-by-degree solve of the invariance conditions of one master mode, on the circle.

With the master mode, its slaves ``X_S = F(u, v)`` and the linear part of :mod:`orbits.series.modes`,
substituting the slaves into the master's equation gives the reduced equation (the paper's
Eq. 42, every term kept)::

    u'' = g(u, v) = A_c X + N_c(q),

and the relations are invariant under the flow when, along ``u' = v, v' = g``::

    F_u v + F_v g = A_S X + N_S(q)           (N_S: the force on the coordinate of each
                                               velocity slave, zero on the position slaves).

Degree by degree.  Degree 1 is the linear mode, ``g_1 = -w^2 u``.  At degree ``n >= 2``, with
``D P = P_u v - w^2 u P_v`` the linear flow's derivative on degree-n forms, ``M`` and ``b`` of
:func:`orbits.series.modes.slave_matrix` and ``g_n = b . F_n + N_c,n``, the unknown homogeneous
part ``F_n`` solves::

    D F_n - M F_n = -R_n,
    R_n = sum_{k=2}^{n-1} (F_k)_v g_{n+1-k} + G N_c,n - N_S,n,

where ``N_c,n``, ``N_S,n`` are the degree-n parts of the forces with the slaves known to degree
n - 1.  On the form ``z^p conj(z)^q`` (``z = u - i v / w``) D acts as ``i w (p - q)``, so the
degree-n system is singular where ``h w = w_j`` for a harmonic ``h = n, n - 2, ...`` and an
eigenvalue ``+-i w_j`` of M: the internal resonances, whose smallest ``|h w - w_j|`` is the
small divisor reported.

How it is solved: on the circle ``u = cos theta, v = -w sin theta`` (``z = e^(i theta)``,
:mod:`orbits.series.reduced`) a degree-n form is a trigonometric polynomial of degree n, D is
``i w h`` on its harmonic h, and every product of the recursion is a product of samples.  So
each degree costs a few FFTs and sums of sampled products, and each harmonic is one linear
system ``(i w h - M) x = -r`` over the slave dimension (2 x 2 in the plane, 4 x 4 for the
vertical mode), solved by its adjugate and determinant, formed once per build.  Nothing
cancels: the same system in monomials (:func:`homological_matrix`) has condition number 5e17
at degree 40 on the Earth-Moon long family (from the basis, not from the divisors), and the
monomial coefficients of the planar F1 and g, summed in absolute value on that circle, exceed
the forms' values there by 1e9.

Symmetry.  The vertical mode's equations are invariant under ``z -> -z`` (N1, N2 even and N3
odd in zeta), so its slaves are even and its g odd in (u, v); only even degrees of the slaves
and odd degrees of g are formed (the others are zero exactly), and the small divisors are those
of the even harmonics that occur.  The planar modes have no such symmetry.

The forces ``N(q)`` at degree n are ``sum_(i, alpha) c[i, alpha] u^i [y^alpha]_(n - i)`` over
the monomials ``y^alpha`` of the slave coordinates (:class:`ForceTable`), whose graded parts
``[y^alpha]_k`` are kept on the circle degree by degree (Cauchy products of samples, exact
since every product has degree <= N < m / 2 for the m = 2N + 2 samples).

Several masters (invariant tori) would make the harmonics vectors ``h`` and ``D`` the sum
``i sum_j h_j w_j``; the per-harmonic system stays one linear solve over the slave dimension.
"""

import numpy as np

from . import reduced


def homological_matrix(n, w2, a, k2):
    """Matrix of the planar degree-n system on (F1_n, F2_n), each in the basis u^(n-j) v^j:
    ``D - M`` with ``M = [[0, 1 - 2a], [-k2, 0]]`` (module docs); the monomial statement of the
    system the circle solves, kept for its condition number."""
    dmat = _linear_flow_matrix(n, w2)
    eye = np.eye(n + 1)
    return np.block([[dmat, (2.0 * a - 1.0) * eye], [k2 * eye, dmat]])


def _linear_flow_matrix(n, w2):
    """Matrix of D P = P_u v - w^2 u P_v on degree-n forms, basis u^(n-j) v^j, j = 0..n."""
    d = np.zeros((n + 1, n + 1))
    for j in range(n + 1):
        i = n - j
        if i > 0:      # i u^(i-1) v^(j+1)
            d[j + 1, j] += i
        if j > 0:      # -w^2 j u^(i+1) v^(j-1)
            d[j - 1, j] -= w2 * j
    return d


def _graded_indices(count, top):
    """Exponent tuples of ``count`` variables with total degree <= top, by degree (then
    descending lexicographically): ``(0,), (1,), ...`` for one variable."""
    out = [()]
    for _ in range(count):
        out = [t + (k,) for t in out for k in range(top + 1)]
    out = [t for t in out if sum(t) <= top]
    return sorted(out, key=lambda t: (sum(t), tuple(-k for k in t)))


class ForceTable:
    """The forces as ``c[a, i, alpha]``: coefficient of ``u^i y^alpha`` in ``N_a``, for the
    master coordinate ``u`` and the monomials ``y^alpha`` of the slave coordinates, and the
    bookkeeping of the graded powers ``[y^alpha]_n`` (module docs).

    ``lowest`` is the lowest degree of the slave coordinates (1 when the linear mode moves
    them, else 2), so ``[y^alpha]_n`` vanishes for ``lowest |alpha| > n``.
    """

    def __init__(self, expansion, mode, degree, lowest):
        size = degree + 1
        self.lowest = lowest
        self.alphas = _graded_indices(mode.dimension - 1, max(1, degree // lowest))
        self.norders = np.array([sum(a) for a in self.alphas])
        index = {a: k for k, a in enumerate(self.alphas)}
        self.units = [index[tuple(int(k == p) for k in range(mode.dimension - 1))]
                      for p in range(mode.dimension - 1)]
        # the table, master power first; terms above total degree N dropped
        i = np.arange(size)[:, None]
        exps = np.array(self.alphas, dtype=int).reshape(len(self.alphas), -1)
        keep = i + self.norders[None, :] <= degree
        self.c = np.zeros((mode.dimension, size, len(self.alphas)))
        for a, n in enumerate(expansion.forces):
            n = np.moveaxis(n, mode.coordinate, 0)
            self.c[a] = np.where(keep, n[(i, *(exps[None, :, p] for p in range(exps.shape[1])))],
                                 0.0)
        # the powers of u each force has (by the symmetry, only even or only odd ones)
        self.rows = self.c.any(axis=2)
        self.counts = np.searchsorted(self.norders, np.arange(size) // lowest, side="right")
        # y^alpha = y_f y^parent with f its first nonzero exponent: grouped by f, by degree
        self.groups = []
        for f in range(mode.dimension - 1):
            members = [k for k, a in enumerate(self.alphas)
                       if sum(a) >= 2 and next(i for i, x in enumerate(a) if x) == f]
            parents = [index[tuple(x - (i == f) for i, x in enumerate(self.alphas[k]))]
                       for k in members]
            self.groups.append((f, np.array(members, dtype=int), np.array(parents, dtype=int),
                                self.norders[members]))


def _as_slice(idx):
    """A contiguous index array as a slice (a view, not a copy), else the array."""
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return idx


def _det(a):
    """Determinants of the stacked square matrices ``a[..., i, j, bins]`` (Laplace expansion
    along the first row; at most 3 x 3 here, the minors of a 4 x 4 system)."""
    k = a.shape[-2]
    if k == 1:
        return a[..., 0, 0, :]
    total = None
    for j in range(k):
        term = a[..., 0, j, :] * _det(a[..., 1:, [c for c in range(k) if c != j], :])
        total = term if total is None else (total - term if j % 2 else total + term)
    return total


def _resolvent(mat, lam):
    """Adjugate ``(k, k, bins)`` and determinant ``(bins,)`` of ``lam I - mat`` at each bin:
    the per-harmonic systems are solved as ``x = adj r / det`` (at most 4 x 4)."""
    k = mat.shape[0]
    a = lam * np.eye(k)[:, :, None] - mat[:, :, None]
    # adj[i, j] = (-1)^(i + j) det(a without row j and column i)
    others = np.array([[c for c in range(k) if c != i] for i in range(k)])
    sign = (-1.0) ** np.add.outer(np.arange(k), np.arange(k))
    adj = _det(a[others[None, :, :, None], others[:, None, None, :]]) * sign[:, :, None]
    # Laplace along the first row, with the cofactors above
    return adj, (a[0] * adj[:, 0]).sum(axis=0)


def solve_circle(table, mode, w, e, g_lin, mat, b, degree):
    """Samples on the unit circle (module docs) of the slaves and g at degrees 0..degree.

    Returns ``(slaves (n_slaves, N + 1, m), g (N + 1, m))``.  Degree by degree: the degree-n
    parts of the residuals need the relations to degree n - 1 only; the unknowns enter through
    ``D`` and ``M``, and ``D`` is diagonal (``i w h`` on harmonic h) in the circle's Fourier
    basis, so each harmonic is one small system.
    """
    m, theta = reduced.circle_samples(degree)
    size = degree + 1
    npos = mode.dimension - 1
    ns, master = 2 * npos, mode.coordinate
    harm = np.fft.fftfreq(m, 1.0 / m)
    keep = _harmonic_masks(degree, harm)
    cos_t, sin_t = np.cos(theta), np.sin(theta)
    cos_pow = cos_t[None, :] ** np.arange(size)[:, None]   # u^i on the circle
    slaves, dv = np.zeros((ns, size, m)), np.zeros((ns, size, m))   # F and dF/dv by degree
    g = np.zeros((size, m))
    for s in range(ns):   # degree 1: E u + G v with u = cos, v = -w sin
        val = e[s] * cos_t if e[s] else 0.0
        if g_lin[s]:
            val = val + -g_lin[s] * w * sin_t
        slaves[s, 1], dv[s, 1] = val, g_lin[s]
    g[1] = -w * w * cos_t
    powers = np.zeros((len(table.alphas), size, m))                 # [y^alpha]_d
    powers[0, 0] = 1.0
    for p in range(npos):
        powers[table.units[p], 1] = slaves[p, 1]
    coupled = [s for s in range(ns) if b[s]]
    moved = [s for s in range(ns) if g_lin[s]]
    adj, det = _resolvent(mat, 1j * w * harm)
    # by the symmetry, only the slaves' forces at even n and the master's at odd n are nonzero,
    # and the slaves have even degrees only
    comps_all = np.arange(mode.dimension)
    slave_comps = np.array(mode.slave_coordinates)
    step = 2 if mode.symmetric else 1
    low = table.lowest
    for n in range(2, degree + 1):
        solve = not mode.symmetric or n % 2 == 0
        if solve:
            top = n // low
            for f, members, parents, orders in table.groups:
                count = int(np.searchsorted(orders, top, side="right"))
                if count:
                    # [y^alpha]_n = sum_k [y_f]_k [y^parent]_(n - k), k = low, low + step, ...
                    tgt, par = _as_slice(members[:count]), _as_slice(parents[:count])
                    powers[tgt, n] = np.einsum(
                        "mk,jmk->jk", slaves[f, low:n - low + 1:step],
                        powers[par, n - low:low - step:-step])
        # forces at degree n: N_a = sum_i u^i sum_alpha c[a, i, alpha] [y^alpha]_(n - i)
        comps = (comps_all if not mode.symmetric else
                 slave_comps if solve else np.array([master]))
        table_n = table.c[_as_slice(comps)]
        rows = table.rows[comps].any(axis=0)
        total = None
        for i in range(n + 1):
            count = table.counts[n - i]
            if rows[i] and count:
                term = np.matmul(table_n[:, i, :count], powers[:count, n - i]) * cos_pow[i]
                total = term if total is None else total + term
        forces = dict(zip(comps.tolist(), np.zeros((len(comps), m)) if total is None else total))
        if not solve:
            g[n] = forces[master]
            continue
        # the cross terms F_v g without their linear pieces (those are in D and M)
        r = np.einsum("smk,mk->sk", dv[:, 2:n], g[n - 1:1:-1])
        for s in moved:
            r[s] = r[s] + g_lin[s] * forces[master]
        for s in range(npos, ns):
            r[s] = r[s] - forces[mode.slave_coordinates[s - npos]]
        x = (adj * -np.fft.fft(r, axis=-1)[None]).sum(axis=1) / det
        x[:, ~keep[n]] = 0.0
        slaves[:, n] = np.fft.ifft(x, axis=-1).real
        # dF/dv = (1/w) dF/dV on z = u - iV: d/dV = -i d/dz + i d/dzbar sends harmonic h
        # (p = (n + h)/2 factors of z, q = (n - h)/2 of zbar) to h - 1 with weight -i p and to
        # h + 1 with weight i q
        out = (-0.5j * (n + harm + 1.0) * np.roll(x, -1, axis=-1)
               + 0.5j * (n - harm + 1.0) * np.roll(x, 1, axis=-1))
        out[:, ~keep[n - 1]] = 0.0
        dv[:, n] = np.fft.ifft(out, axis=-1).real / w
        for p in range(npos):
            powers[table.units[p], n] = slaves[p, n]
        if not mode.symmetric:
            total = None
            for s in coupled:
                term = b[s] * slaves[s, n]
                total = term if total is None else total + term
            g[n] = forces[master] if total is None else total + forces[master]
    return slaves, g


def _harmonic_masks(degree, harm):
    """Masks ``(degree + 1, m)`` of the FFT bins (harmonics ``harm``) holding the harmonics of a
    degree-n form: |h| <= n, h = n mod 2."""
    h = harm.astype(int)
    n = np.arange(degree + 1)[:, None]
    return (np.abs(h) <= n) & ((h - n) % 2 == 0)
