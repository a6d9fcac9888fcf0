"""The fourth-order Birkhoff normal form about L4, by a Lie-series normalisation written here,
and the classical closed forms of its planar coefficients.

Hamiltonian.  In the principal-axis coordinates about L4 (tangential axis xi, eta it turned
+90 degrees, zeta = z) with canonical momenta ``p = q' + (-eta, xi, 0)`` (the rotating frame's
``p = v + w x r``, shifted to L4)::

    H = |p|^2 / 2 + eta p_xi - xi p_eta + (xi^2 + eta^2) / 2 - Omega(xi, eta, zeta),

Omega the effective potential about L4 (the coefficients of :mod:`reference.l4_expansion`, by
sympy from the written-out potential, degrees 2..4).  Its equations are those of the README's
synodic frame (``xi'' - 2 eta' = dOmega/dxi``, ...).

Normalisation.  The quadratic part is brought to ``sum_j s_j w_j (Q_j^2 + P_j^2) / 2`` by a
symplectic matrix built from the eigenvectors of ``J S`` (``s_j = +-1``: the long-period mode
of L4 has negative energy), then ``x_j = (Q_j + i P_j)/sqrt 2``, ``y_j = (Q_j - i P_j)/sqrt 2``
(``{x_j, y_j} = -i``, ``I_j = x_j y_j``).  One Lie step with ``{H2, W3} = -H3`` removes the
cubic terms and leaves ``H4' = H4 + {H3, W3} / 2`` at degree 4, whose terms ``prod (x_j
y_j)^k`` form the normal form ``Z4 = sum_{j<=k} a_jk I_j I_k``.  Then the frequencies are
``omega_j = w_j + s_j dZ4/dI_j`` and, with ``c_j`` the linear mode's amplitude of its
amplitude coordinate (xi for a planar mode, zeta for the vertical one) per ``sqrt(2 I_j)``,
``d omega_j / d(eps_k^2) = s_j d^2 Z4/(dI_j dI_k) / (2 c_k^2)``.

Closed forms.  Deprit and Deprit-Bartholome (1967), as given by Meyer, Hall and Offin
(*Introduction to Hamiltonian Dynamical Systems and the N-Body Problem*, 2nd ed., 2009,
sec. 13.x) for the planar problem, ``H = w1 I1 - w2 I2 + (A I1^2 + 2 B I1 I2 + C I2^2) / 2``
with ``w1 > w2`` (w1 the short-period frequency), ``w1^2 + w2^2 = 1``,
``w1^2 w2^2 = 27 mu (1 - mu) / 4``: :func:`deprit_coefficients`.  The Deprit determinant
``D = A w2^2 + 2 B w1 w2 + C w1^2`` vanishes at mu = 0.010913667 (checked in the tests).

Nothing here imports the package.
"""


import math

import numpy as np

from .l4_expansion import potential_coefficients

#: Names of the modes, by the coordinate their eigenvector lives in and its frequency.
PLANAR_MODES = ("long", "short")


class Poly:
    """A polynomial as ``{exponent tuple: complex}`` (small: degree <= 4 in <= 6 variables)."""

    def __init__(self, n, terms=None):
        self.n = n
        self.terms = {k: v for k, v in (terms or {}).items() if v != 0}

    def __add__(self, other):
        out = dict(self.terms)
        for k, v in other.terms.items():
            out[k] = out.get(k, 0) + v
        return Poly(self.n, out)

    def scale(self, c):
        return Poly(self.n, {k: c * v for k, v in self.terms.items()})

    def __mul__(self, other):
        out = {}
        for k1, v1 in self.terms.items():
            for k2, v2 in other.terms.items():
                k = tuple(a + b for a, b in zip(k1, k2))
                out[k] = out.get(k, 0) + v1 * v2
        return Poly(self.n, out)

    def diff(self, i):
        out = {}
        for k, v in self.terms.items():
            if k[i]:
                kk = list(k)
                kk[i] -= 1
                out[tuple(kk)] = out.get(tuple(kk), 0) + v * k[i]
        return Poly(self.n, out)

    def degree_part(self, d):
        return Poly(self.n, {k: v for k, v in self.terms.items() if sum(k) == d})

    @classmethod
    def linear(cls, coeffs):
        n = len(coeffs)
        return cls(n, {tuple(int(i == j) for i in range(n)): c for j, c in enumerate(coeffs)})

    @classmethod
    def one(cls, n):
        return cls(n, {(0,) * n: 1.0})


def substitute(poly, forms):
    """poly(x) with x_i = forms[i] (Polys in the new variables)."""
    n_new = forms[0].n
    out = Poly(n_new)
    for k, v in poly.terms.items():
        term = Poly.one(n_new).scale(v)
        for i, e in enumerate(k):
            for _ in range(e):
                term = term * forms[i]
        out = out + term
    return out


def bracket(f, g, dof):
    """{f, g} in the complex variables (x_1..x_n, y_1..y_n), {x_j, y_j} = -i."""
    out = Poly(f.n)
    for j in range(dof):
        out = out + (f.diff(j) * g.diff(dof + j) + (f.diff(dof + j) * g.diff(j)).scale(-1.0))
    return out.scale(-1j)


def hamiltonian(mu, spatial=False):
    """H of the module docs as a Poly in (xi, eta[, zeta], p_xi, p_eta[, p_zeta])."""
    d = 3 if spatial else 2
    coeffs = potential_coefficients(mu, "tangential", 4, spatial)
    n = 2 * d
    terms = {}

    def add(key, value):
        terms[key] = terms.get(key, 0.0) + value

    for (i, j, k), c in coeffs.items():
        key = (i, j, k)[:d] + (0,) * d
        if not spatial and k:
            continue
        add(key, -float(c))
    unit = np.eye(n, dtype=int)
    for a in range(d):
        add(tuple(2 * unit[d + a]), 0.5)           # p^2 / 2
    add(tuple(unit[1] + unit[d]), 1.0)             # eta p_xi
    add(tuple(unit[0] + unit[d + 1]), -1.0)        # -xi p_eta
    add(tuple(2 * unit[0]), 0.5)
    add(tuple(2 * unit[1]), 0.5)
    return Poly(n, terms), d


def normal_form(mu, spatial=False):
    """The fourth-order normal form about L4.

    Returns
    -------
    dict with
        ``names`` (modes in the order of the other entries: 'long', 'short'[, 'vertical']),
        ``frequencies`` (w_j), ``signs`` (s_j), ``second`` (the matrix d^2 Z4 / dI_j dI_k),
        ``amplitude_factors`` (c_j), ``torsion`` (d omega_j / d eps_k^2).
    """
    h, d = hamiltonian(mu, spatial)
    n = 2 * d
    s = np.zeros((n, n))
    for k, v in h.degree_part(2).terms.items():
        idx = [i for i, e in enumerate(k) for _ in range(e)]
        if idx[0] == idx[1]:
            s[idx[0], idx[0]] = 2.0 * v.real
        else:
            s[idx[0], idx[1]] = s[idx[1], idx[0]] = v.real
    jmat = np.block([[np.zeros((d, d)), np.eye(d)], [-np.eye(d), np.zeros((d, d))]])
    vals, vecs = np.linalg.eig(jmat @ s)
    pos = [i for i in range(n) if vals[i].imag > 0]
    modes = []
    for i in pos:
        u = vecs[:, i]
        vertical = spatial and abs(u[2]) + abs(u[d + 2]) > 1e-8 * np.abs(u).max()
        modes.append((vertical, vals[i].imag, u))
    modes.sort(key=lambda t: (t[0], t[1]))   # long, short, then vertical
    names = list(PLANAR_MODES) + (["vertical"] if spatial else [])
    cols_q, cols_p, freqs = [], [], []
    for _, w, u in modes:
        e, f = u.real, u.imag
        sigma = e @ jmat @ f
        e, f = e / math.sqrt(abs(sigma)), f / math.sqrt(abs(sigma))
        if sigma < 0:
            f = -f
        cols_q.append(e)
        cols_p.append(f)
        freqs.append(w)
    c = np.column_stack(cols_q + cols_p)
    if not np.allclose(c.T @ jmat @ c, jmat, atol=1e-12):
        raise RuntimeError("the normal basis is not symplectic")
    h2 = c.T @ s @ c
    signs = np.sign(np.diag(h2)[:d])
    if not np.allclose(np.diag(h2), np.concatenate([signs * freqs] * 2), rtol=1e-12):
        raise RuntimeError("the quadratic part is not diagonal in the normal basis")
    # physical z = C (Q, P); Q = (x + y)/sqrt2, P = -i (x - y)/sqrt2
    r2 = math.sqrt(2.0)
    qp = []
    for j in range(d):
        qp.append(Poly(n, {tuple(int(i == j) for i in range(n)): 1 / r2,
                           tuple(int(i == d + j) for i in range(n)): 1 / r2}))
    for j in range(d):
        qp.append(Poly(n, {tuple(int(i == j) for i in range(n)): -1j / r2,
                           tuple(int(i == d + j) for i in range(n)): 1j / r2}))
    forms = []
    for row in range(n):
        total = Poly(n)
        for col in range(n):
            if c[row, col] != 0.0:
                total = total + qp[col].scale(c[row, col])
        forms.append(total)
    h3 = substitute(h.degree_part(3), forms)
    h4 = substitute(h.degree_part(4), forms)
    sw = np.asarray(signs) * np.asarray(freqs)
    w3 = {}
    for k, v in h3.terms.items():
        alpha, beta = np.array(k[:d]), np.array(k[d:])
        w3[k] = -v / (1j * (sw @ (alpha - beta)))
    h4n = h4 + bracket(h3, Poly(n, w3), d).scale(0.5)
    second = np.zeros((d, d))
    for k, v in h4n.terms.items():
        alpha, beta = k[:d], k[d:]
        if alpha != beta:
            continue
        idx = [j for j in range(d) for _ in range(alpha[j])]
        if idx[0] == idx[1]:
            second[idx[0], idx[0]] = 2.0 * v.real
        else:
            second[idx[0], idx[1]] = second[idx[1], idx[0]] = v.real
    amp_rows = [0, 0, 2][:d]
    factors = np.array([math.hypot(c[amp_rows[j], j], c[amp_rows[j], d + j])
                        for j in range(d)])
    torsion = signs[:, None] * second / (2.0 * factors[None, :] ** 2)
    return {"names": tuple(names), "frequencies": np.array(freqs), "signs": signs,
            "second": second, "amplitude_factors": factors, "torsion": torsion}


def deprit_coefficients(mu):
    """(w1, w2, A, B, C, D) of the planar closed forms (module docs): w1 short, w2 long."""
    p = 27.0 * mu * (1.0 - mu) / 4.0
    w1 = math.sqrt((1.0 + math.sqrt(1.0 - 4.0 * p)) / 2.0)
    w2 = math.sqrt(p) / w1
    a = w2 ** 2 * (81 - 696 * w1 ** 2 + 124 * w1 ** 4) / (
        72 * (1 - 2 * w1 ** 2) ** 2 * (1 - 5 * w1 ** 2))
    b = -w1 * w2 * (43 + 64 * w1 ** 2 * w2 ** 2) / (
        6 * (4 * w1 ** 2 * w2 ** 2 - 1) * (25 * w1 ** 2 * w2 ** 2 - 4))
    c = w1 ** 2 * (81 - 696 * w2 ** 2 + 124 * w2 ** 4) / (
        72 * (1 - 2 * w2 ** 2) ** 2 * (1 - 5 * w2 ** 2))
    dd = a * w2 ** 2 + 2 * b * w1 * w2 + c * w1 ** 2
    return w1, w2, a, b, c, dd



