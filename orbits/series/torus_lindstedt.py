"""Lindstedt-Poincare series in m frequencies: the invariant tori of the reduced m-DOF equations.

Equations.  On the invariant manifold of m master modes (:mod:`orbits.series.torus_relations`)
the modal master coordinates ``zeta = (z, conj z)`` obey ``z_j' = i w_j z_j + Gamma_j(zeta)``.
A torus with angles ``theta_j`` (``theta_j' = omega_j``) and amplitudes ``eps_j`` is sought as

    z_j = Z_j(a, b),   a_j = eps_j e^(i theta_j),   b_j = eps_j e^(-i theta_j),

a polynomial in the 2m variables (a, b): its coefficient of ``a^p b^q`` is the Fourier-Taylor
coefficient of ``eps^(p + q) e^(i (p - q) . theta)``, so a polynomial of degree N in (a, b) is
the Fourier-Taylor series to eps^N, harmonics ``|k_j| <= p_j + q_j`` of the parity of
``p_j + q_j``.  The frequencies are power series in the squared amplitudes, which on the torus
are the products ``a_j b_j``::

    omega_j = w_j + sum_{r != 0} Omega_{j, r} (a b)^r,   (a b)^r = eps^(2 r).

Along the torus ``d/dt = sum_l omega_l (a_l d/da_l - b_l d/db_l)``, i.e. ``i omega . k`` on
the monomial ``a^p b^q`` (k = p - q), so the invariance equation of Z_j at degree n reads::

    i (w . k - w_j) Z_j[p, q] = [Gamma_j(zeta)]_n[p, q] - K_j[p, q] - i Omega_{j, r} [p, q == r + e_j, r]
    K_j = sum_{r != 0, known} sum_l i Omega_{l, r} (a b)^r (k_l Z_j)_{n - 2|r|},

with ``[Gamma_j(zeta)]_n`` needing Z below degree n only.  Where ``k = e_j`` (``p = r + e_j``,
``q = r``) the left side vanishes: that equation fixes ``Omega_{j, r}`` (its imaginary part,
zero on a true torus, is kept as ``frequency_residual``), and ``Z_j[r + e_j, r]`` is free; it is
chosen so that the amplitude coordinate of mode j (xi for a planar mode, zeta for the vertical
one) has no term in that monomial: ``eps_j`` is exactly the first-harmonic amplitude of
``theta_j`` in it and the phase ``theta_j = 0`` is that harmonic's maximum, the package's
convention for the periodic families, which are the case m = 1.  Elsewhere ``k . w - w_j``
divides: the small divisors, every one listed with its smallest value (a relative divisor
below 1e-9 is refused, near-resonances warned about, as for the relations).
``conj(z_j) = conj(Z_j(b, a))`` (the torus is real), so only the Z_j are solved.

The reduced field is evaluated through its definition, ``Gamma = P^-1 (A_MS H + N_M(q))``
with the slaves ``H`` of the relations composed along the torus and the forces at the
positions, rather than from its monomial table ``TorusRelations.field``: the same truncation
(Z starts at degree 1), one composition of the slaves and one of the forces per build.

Departures from the paper: the seed paper's Lindstedt-Poincare series has one frequency and
works with a real second-order equation; here the reduced equations are taken in first-order
modal form, which makes the linear operator diagonal and the divisors explicit, and with one
master it reproduces the periodic families' series (:mod:`orbits.series.lindstedt`).
"""

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..plumbing.checks import check_integer
from ..plumbing.errors import NumericalFailure
from .graded import PowerTable, graded_basis
from .small_divisors import DivisorLog
from .torus_relations import AMPLITUDE_COORDINATE, ForceCoefficients


@dataclass(frozen=True)
class TorusSeries:
    """A Lindstedt-Poincare torus series of m master modes.

    Attributes
    ----------
    modes : tuple of str
    order : int
        N: the state to degree N in the amplitudes, the frequencies to eps^(N - 1).
    linear_frequencies : ndarray (m,)
    state : ndarray (2d, n_monomials), complex
        Principal-axis state (positions, then velocities; (xi, eta[, zeta])) as polynomials
        in (a, b) (:mod:`orbits.series.graded` basis of 2m variables, degree N).
    frequency_exponents : ndarray (n_r, m) of int
        The multi-indices r of the frequency terms ``eps^(2 r)``, r = 0 first.
    frequency_coefficients : ndarray (n_r, m)
        ``Omega_{j, r}``: omega_j = sum_r coefficients[r, j] eps^(2 r) (row 0: the linear
        frequencies).
    frequency_residual : float
        Largest imaginary part of an Omega relative to its equation's scale: zero on a true
        torus, rounding here.
    divisors : tuple of SmallDivisor
        Every divisor ``|k.w - w_j|`` of the series, smallest first.
    warnings : tuple of str
    """

    modes: tuple
    order: int
    linear_frequencies: np.ndarray
    state: np.ndarray = dataclasses.field(repr=False)
    frequency_exponents: np.ndarray = dataclasses.field(repr=False)
    frequency_coefficients: np.ndarray = dataclasses.field(repr=False)
    frequency_residual: float
    divisors: tuple = dataclasses.field(repr=False)
    warnings: tuple

    @property
    def basis(self):
        return graded_basis(2 * len(self.modes), self.order)

    def frequencies(self, amplitudes):
        """omega_j(eps) (synodic angular frequencies), truncated at eps^(N - 1)."""
        return frequency_series(self.frequency_exponents, self.frequency_coefficients,
                                np.asarray(amplitudes, dtype=float))

    def torsion(self):
        """``T[j, k] = d omega_j / d(eps_k^2)`` at the origin (the eps^2 terms), (m, m)."""
        return torsion_matrix(self.frequency_exponents, self.frequency_coefficients)

    def principal_state(self, amplitudes, angles):
        """Principal-axis states (..., 2d) at angles ``theta`` (..., m) (radians)."""
        terms, _ = fourier_terms(self.basis.exponents, np.asarray(amplitudes, dtype=float),
                                 np.asarray(angles, dtype=float))
        return (terms @ self.state.T).real

    def principal_rates(self, amplitudes, angles):
        """d/dt of :meth:`principal_state` along the torus: ``sum_j omega_j d/dtheta_j``."""
        eps = np.asarray(amplitudes, dtype=float)
        terms, k = fourier_terms(self.basis.exponents, eps, np.asarray(angles, dtype=float))
        return ((terms * (1j * (k @ self.frequencies(eps)))) @ self.state.T).real


def frequency_series(exponents, coefficients, eps):
    """``omega_j(eps) = sum_r coefficients[r, j] eps^(2 exponents[r])`` (m,)."""
    terms = np.prod((eps ** 2)[None, :] ** exponents, axis=1)
    return terms @ coefficients


def torsion_matrix(exponents, coefficients):
    """``T[j, k] = d omega_j / d(eps_k^2)`` at eps = 0 from the frequency series, (m, m): the
    frequency-amplitude coefficients of the fourth-order normal form, in amplitudes."""
    m = exponents.shape[1]
    out = np.zeros((m, m))
    for row, r in enumerate(exponents):
        if r.sum() == 1:
            out[:, int(np.argmax(r))] = coefficients[row]
    return out


def fourier_terms(exponents, eps, theta):
    """The Fourier-Taylor terms ``eps^(p + q) e^(i (p - q) . theta)`` of the monomials
    ``a^p b^q`` (``exponents`` (n_monomials, 2m)) at angles ``theta`` (..., m), and the wave
    vectors ``k = p - q`` (n_monomials, m)."""
    m = exponents.shape[1] // 2
    p, q = exponents[:, :m], exponents[:, m:]
    mag = np.prod(eps[None, :] ** (p + q), axis=1)
    return np.exp(1j * (theta @ (p - q).T)) * mag, p - q


def torus_lindstedt(relations, order=None):
    """Solve the torus series of the reduced equations of ``relations`` (module docs).

    Parameters
    ----------
    relations : TorusRelations
        From :func:`orbits.series.torus_relations.build_torus_relations`.
    order : int, optional
        1 <= N <= relations.degree (default).

    Returns
    -------
    TorusSeries

    Raises
    ------
    NumericalFailure
        At a resonance ``k.w = w_j`` of the masters (relative divisor below 1e-9), or when
        the coefficients overflow.
    """
    masters, lin = relations.masters, relations.linear
    order = relations.degree if order is None else check_integer("order", order, 1,
                                                                 relations.degree)
    m, d = len(masters.modes), masters.dimension
    basis = graded_basis(2 * m, order)
    mi, si = masters.state_indices, masters.slave_indices
    ns = len(si)
    w = lin.frequencies
    scale = max(float(np.max(w)), *(lin.other_frequencies if ns else [0.0]))
    log = DivisorLog(masters.modes, w, scale)
    exps = basis.exponents
    harm = exps[:, :m] - exps[:, m:]
    parity = masters.parity(exps)
    mode_parity = np.array([int(n == "vertical") for n in masters.modes])
    # row of each mode's amplitude coordinate in the master state Y
    amp_rows = [masters.coordinates.index(AMPLITUDE_COORDINATE[n]) for n in masters.modes]
    rbasis = graded_basis(m, max(0, (order - 1) // 2))
    omega = np.zeros((rbasis.size, m))
    omega[0] = w
    residual = 0.0
    zeta = np.zeros((2 * m, basis.size), dtype=complex)
    unit = basis.block(1)
    for j in range(m):
        zeta[j, basis.offsets[1] + j] = 1.0
        zeta[m + j, basis.offsets[1] + m + j] = 1.0
    state = np.zeros((2 * d, basis.size), dtype=complex)
    state[mi, unit] = lin.p
    state[si, unit] = lin.l @ lin.p
    forces = ForceCoefficients(relations.expansion, order)
    ftable = forces.table
    fpowers = ftable.allocate(basis.size)
    ftable.set_units(fpowers, state[:d], unit)
    if ns:
        htable = PowerTable(2 * m, order)
        hpowers = htable.allocate(basis.size)
        htable.set_units(hpowers, zeta, unit)
        slaves = relations.slaves[:, :basis.size]   # the degrees <= N: a prefix
    with np.errstate(over="ignore", invalid="ignore"):
        for n in range(2, order + 1):
            blk = basis.block(n)
            nb = blk.stop - blk.start
            ftable.advance(fpowers, state[:d], n, 1, basis)
            nm = np.zeros((2 * d, nb), dtype=complex)
            nm[d:] = forces.degree_part(fpowers, blk)
            dy = nm[mi]
            if ns:
                htable.advance(hpowers, zeta, n, 1, basis)
                s_h = slaves @ hpowers[:, blk]
                dy = dy + lin.a_ms @ s_h
            rhs = (lin.p_inv @ dy)[:m]
            # the frequency corrections already known, applied to Z below degree n
            for ri in range(1, rbasis.size):
                r = rbasis.exponents[ri]
                src = n - 2 * int(r.sum())
                if src < 2:
                    continue
                sblk = basis.block(src)
                idx = np.arange(sblk.start, sblk.stop)
                weight = harm[idx] @ omega[ri]
                tgt = basis.shifted(idx, np.concatenate([r, r])) - blk.start
                np.add.at(rhs, (slice(None), tgt), -1j * weight * zeta[:m, idx])
            rhs_k = rhs   # Gamma - K
            z = np.zeros((m, nb), dtype=complex)
            hb = harm[blk]
            for j in range(m):
                unit_j = np.zeros(m, dtype=np.int64)
                unit_j[j] = 1
                resonant = np.all(hb == unit_j, axis=1)
                allowed = parity[blk] == mode_parity[j]
                solve = allowed & ~resonant
                log.add("lindstedt", hb[solve], masters.modes[j], float(w[j]), n)
                z[j, solve] = rhs_k[j, solve] / (1j * (hb[solve] @ w - w[j]))
                for k in np.nonzero(resonant & allowed)[0]:
                    r = exps[blk.start + k, m:]
                    value = -1j * rhs_k[j, k]
                    ref = np.max(np.abs(rhs_k[j])) or 1.0
                    residual = max(residual, abs(value.imag) / ref)
                    omega[rbasis.index(r), j] = value.real
            zeta[:m, blk] = z
            zeta[m:, blk] = basis.conj_swap(zeta[:m])[:, blk]
            # the free resonant terms: no first harmonic of theta_j in mode j's amplitude
            # coordinate beyond eps_j cos(theta_j)
            for j in range(m):
                unit_j = np.zeros(m, dtype=np.int64)
                unit_j[j] = 1
                resonant = np.nonzero(np.all(hb == unit_j, axis=1))[0]
                if not len(resonant):
                    continue
                row = lin.p[amp_rows[j]]
                cols = blk.start + resonant
                others = row @ zeta[:, cols] - row[j] * zeta[j, cols]
                zeta[j, cols] = -others / row[j]
            zeta[m:, blk] = basis.conj_swap(zeta[:m])[:, blk]
            y = lin.p @ zeta[:, blk]
            state[mi, blk] = y
            if ns:
                htable.set_units(hpowers, zeta, blk)
                state[si, blk] = lin.l @ y + s_h
            ftable.set_units(fpowers, state[:d], blk)
    if not (np.all(np.isfinite(state)) and np.all(np.isfinite(omega))):
        raise NumericalFailure("the torus series overflowed", order=order)
    state[:, 0] = 0.0
    return TorusSeries(masters.modes, order, w.copy(), state, rbasis.exponents.copy(), omega,
                       float(residual), log.entries(), tuple(log.warnings()))
