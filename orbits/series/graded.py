"""Truncated complex polynomials in several variables, stored degree by degree.

A polynomial of total degree at most ``N`` in ``V`` variables is a complex vector ``c`` over
the monomials of :class:`GradedBasis`: ordered by total degree, then descending
lexicographically, so the homogeneous part of degree n is the contiguous block
``c[offsets[n]:offsets[n + 1]]``.  The torus engine (:mod:`orbits.series.torus_relations`,
:mod:`orbits.series.torus_lindstedt`) solves its equations one degree at a time, and every
product it needs is the degree-n block of a product of two polynomials known below degree n:
:func:`product_degree` forms exactly that block from a precomputed table of monomial pairs, so
a whole degree-by-degree recursion costs one truncated product per polynomial, not one per
degree.

Variables are in pairs: the first ``V / 2`` are ``z_j`` (or the torus' ``a_j = eps_j e^(i
theta_j)``) and the last ``V / 2`` their conjugates ``conj(z_j)`` (``b_j = eps_j e^(-i
theta_j)``).  A real function is a polynomial whose coefficient of ``z^p conj(z)^q`` is the
conjugate of that of ``z^q conj(z)^p`` (:meth:`GradedBasis.conj_swap`).
"""

from functools import lru_cache

import numba
import numpy as np


class GradedBasis:
    """The monomials of ``nvars`` variables to total degree ``degree`` and their tables.

    Attributes
    ----------
    nvars, degree : int
    exponents : ndarray (n, nvars) of int64
        Exponents of each monomial, by degree, then descending lexicographically.
    degrees : ndarray (n,)
        Total degree of each.
    offsets : ndarray (degree + 2,)
        Start of each degree's block.
    radix : ndarray (nvars,)
        ``(degree + 1)^v``: the code ``exponents @ radix`` of a monomial is additive under
        multiplication (no digit exceeds ``degree`` below the truncation).
    lookup : ndarray
        Code -> monomial index (-1 where no monomial of degree <= N has that code).
    left, right, target : ndarray of int64
        All pairs of monomials whose product has degree <= N, grouped by the degrees
        (d1, d2) of the factors, with the index of the product; ``start[d1, d2]``,
        ``stop[d1, d2]`` delimit each group.
    """

    def __init__(self, nvars, degree):
        self.nvars, self.degree = int(nvars), int(degree)
        exps = []
        for n in range(degree + 1):
            exps.extend(_compositions(n, nvars))
        self.exponents = np.array(exps, dtype=np.int64).reshape(-1, nvars)
        self.degrees = self.exponents.sum(axis=1)
        self.offsets = np.searchsorted(self.degrees, np.arange(degree + 2))
        self.radix = (degree + 1) ** np.arange(nvars, dtype=np.int64)
        self.codes = self.exponents @ self.radix
        self.lookup = np.full((degree + 1) ** nvars, -1, dtype=np.int64)
        self.lookup[self.codes] = np.arange(len(self.codes))
        half = nvars // 2
        swapped = np.concatenate([self.exponents[:, half:], self.exponents[:, :half]], axis=1)
        self.swap = self.lookup[swapped @ self.radix]
        lefts, rights, targets = [], [], []
        self.start = np.zeros((degree + 1, degree + 1), dtype=np.int64)
        self.stop = np.zeros((degree + 1, degree + 1), dtype=np.int64)
        count = 0
        for d1 in range(degree + 1):
            i1 = np.arange(self.offsets[d1], self.offsets[d1 + 1])
            for d2 in range(degree + 1 - d1):
                i2 = np.arange(self.offsets[d2], self.offsets[d2 + 1])
                l, r = np.meshgrid(i1, i2, indexing="ij")
                lefts.append(l.ravel())
                rights.append(r.ravel())
                targets.append(self.lookup[self.codes[l.ravel()] + self.codes[r.ravel()]])
                self.start[d1, d2] = count
                count += l.size
                self.stop[d1, d2] = count
        self.left = np.concatenate(lefts)
        self.right = np.concatenate(rights)
        self.target = np.concatenate(targets)
        for arr in (self.exponents, self.degrees, self.offsets, self.lookup, self.swap,
                    self.left, self.right, self.target, self.start, self.stop):
            arr.setflags(write=False)

    @property
    def size(self):
        """Number of monomials."""
        return len(self.codes)

    def block(self, n):
        """The slice of the degree-n monomials."""
        return slice(int(self.offsets[n]), int(self.offsets[n + 1]))

    def index(self, exponent):
        """Index of the monomial with ``exponent`` (a sequence of nvars ints)."""
        e = np.asarray(exponent, dtype=np.int64)
        if e.sum() > self.degree or np.any(e < 0):
            raise KeyError(tuple(exponent))
        return int(self.lookup[e @ self.radix])

    def shifted(self, indices, exponent):
        """Indices of the monomials ``indices`` multiplied by the monomial ``exponent``."""
        return self.lookup[self.codes[indices] + np.asarray(exponent, dtype=np.int64)
                           @ self.radix]

    def conj_swap(self, c):
        """The conjugate function: coefficients ``conj(c)`` with each ``z`` exchanged for
        ``conj(z)`` (the last axis indexes the monomials)."""
        return np.conj(c[..., self.swap])

    def derivative(self, c, variable):
        """d/d(variable) of polynomials ``c[..., n]`` (truncated at the same degree)."""
        out = np.zeros_like(c)
        e = self.exponents[:, variable]
        has = np.nonzero(e)[0]
        unit = np.zeros(self.nvars, dtype=np.int64)
        unit[variable] = 1
        lower = self.lookup[self.codes[has] - unit @ self.radix]
        out[..., lower] = c[..., has] * e[has]
        return out

    def product(self, a, b, degree=None):
        """The product ``a * b`` truncated at ``degree`` (default the basis' degree)."""
        top = self.degree if degree is None else degree
        out = np.zeros(self.size, dtype=complex)
        for n in range(top + 1):
            product_degree(out, np.asarray(a, dtype=complex), np.asarray(b, dtype=complex), n,
                           0, n, 0, self.left, self.right, self.target, self.start, self.stop)
        return out

    def evaluate(self, c, values):
        """Value of polynomials ``c[..., n]`` at points ``values`` (..., nvars) (complex)."""
        v = np.asarray(values, dtype=complex)
        mono = np.prod(v[..., None, :] ** self.exponents, axis=-1)
        return np.tensordot(mono, c, axes=([-1], [-1]))


def _compositions(n, nvars):
    """Exponent tuples of ``nvars`` entries summing to n, descending lexicographically."""
    if nvars == 1:
        return [(n,)]
    return [(first,) + rest for first in range(n, -1, -1)
            for rest in _compositions(n - first, nvars - 1)]


@lru_cache(maxsize=4)
def graded_basis(nvars, degree):
    """The (cached, read-only) :class:`GradedBasis` of ``nvars`` variables to ``degree``."""
    return GradedBasis(nvars, degree)


@numba.njit(cache=True)
def product_degree(out, a, b, n, lo_a, hi_a, lo_b, left, right, target, start, stop):
    """``out += `` the degree-n block of ``a * b`` from the degrees ``lo_a..hi_a`` of ``a`` and
    ``>= lo_b`` of ``b`` (the lower degrees are zero or not wanted)."""
    for d1 in range(lo_a, min(hi_a, n - lo_b) + 1):
        d2 = n - d1
        for t in range(start[d1, d2], stop[d1, d2]):
            out[target[t]] += a[left[t]] * b[right[t]]


@numba.njit(cache=True)
def powers_degree(powers, factors, members, which, parents, lows, n, low, left, right, target,
                  start, stop):
    """The degree-n blocks of products ``powers[members[e]] = factors[which[e]] *
    powers[parents[e]]``, factor degrees ``low..`` and parent degrees ``lows[e]..`` (the
    powers of series whose lowest degree is ``low``: graded Cauchy products)."""
    for e in range(members.shape[0]):
        product_degree(powers[members[e]], factors[which[e]], powers[parents[e]], n, low,
                       n - lows[e], lows[e], left, right, target, start, stop)


class PowerTable:
    """The monomials ``y^alpha`` (``1 <= |alpha| <= top``) of ``count`` series ``y`` as
    products ``y_f y^parent`` (f the first nonzero exponent), ordered by degree: the
    bookkeeping of a composition ``P(y(x)) = sum_alpha c_alpha y^alpha``.

    ``powers[k]`` of :meth:`allocate` is ``y^alphas[k]``; ``alphas[0]`` is the empty power.
    """

    def __init__(self, count, top):
        self.alphas = [()] if count == 0 else []
        if count:
            for n in range(top + 1):
                self.alphas.extend(_compositions(n, count))
        self.index = {a: k for k, a in enumerate(self.alphas)}
        self.orders = np.array([sum(a) for a in self.alphas], dtype=np.int64)
        members, which, parents = [], [], []
        for k, a in enumerate(self.alphas):
            if sum(a) >= 2:
                f = next(i for i, x in enumerate(a) if x)
                members.append(k)
                which.append(f)
                parents.append(self.index[tuple(x - (i == f) for i, x in enumerate(a))])
        #: index of the order-1 power of each series (the series itself)
        self.units = [self.index[tuple(int(i == f) for i in range(count))] for f in range(count)]
        self.members = np.array(members, dtype=np.int64)
        self.which = np.array(which, dtype=np.int64)
        self.parents = np.array(parents, dtype=np.int64)

    def allocate(self, size):
        """Zeroed powers (len(alphas), size) with the empty power 1."""
        powers = np.zeros((len(self.alphas), size), dtype=complex)
        powers[0, 0] = 1.0
        return powers

    def advance(self, powers, factors, n, low, basis):
        """Fill the degree-n blocks of the powers of order >= 2 from the factors below degree
        n (``factors`` (count, size), lowest degree ``low``) and the powers below degree n.
        The order-1 powers are the factors themselves (:meth:`set_units`)."""
        lows = low * self.orders[self.parents]
        keep = low * self.orders[self.members] <= n
        powers_degree(powers, factors, self.members[keep], self.which[keep],
                      self.parents[keep], lows[keep], n, low, basis.left, basis.right,
                      basis.target, basis.start, basis.stop)

    def set_units(self, powers, factors, block):
        """Copy the factors' coefficients in ``block`` into their order-1 powers."""
        for f, k in enumerate(self.units):
            powers[k, block] = factors[f, block]


@numba.njit(cache=True)
def linear_powers(forms, prev, parents, which, n, left, right, target, start, stop, first_prev,
                  first_out, out):
    """Homogeneous powers of linear forms, one degree up: ``out[e] = forms[which[e]] *
    prev[parents[e]]`` on the degree-n block, with the powers of degree n - 1 in ``prev``
    (columns from monomial ``first_prev``) and ``out``'s columns from ``first_out``."""
    for e in range(out.shape[0]):
        for t in range(start[1, n - 1], stop[1, n - 1]):
            out[e, target[t] - first_out] += (forms[which[e], left[t]]
                                              * prev[parents[e], right[t] - first_prev])


def substitute_linear(c, forms, basis):
    """Polynomials ``c[..., n]`` in variables x rewritten in variables y, where
    ``x_l = sum_r forms[l, r] y_r`` (a linear change of variables, so each degree maps to
    itself: the degree-n powers of the forms are built one degree up from the last)."""
    c = np.asarray(c, dtype=complex)
    out = np.zeros(c.shape, dtype=complex)
    out[..., 0] = c[..., 0]
    if basis.degree == 0:
        return out
    forms = np.asarray(forms, dtype=complex)
    unit = basis.block(1)
    full = np.zeros((basis.nvars, basis.size), dtype=complex)
    full[:, unit] = forms
    prev = forms.copy()
    out[..., unit] = c[..., unit] @ prev
    for n in range(2, basis.degree + 1):
        blk, below = basis.block(n), basis.block(n - 1)
        exps = basis.exponents[blk]
        which = np.argmax(exps > 0, axis=1)
        parents = _parents(basis, exps, which)
        cur = np.zeros((blk.stop - blk.start, blk.stop - blk.start), dtype=complex)
        linear_powers(full, prev, parents - below.start, which, n, basis.left, basis.right,
                      basis.target, basis.start, basis.stop, below.start, blk.start, cur)
        out[..., blk] = c[..., blk] @ cur
        prev = cur
    return out


def _parents(basis, exps, which):
    """Indices of the monomials ``exps`` divided by their variable ``which``."""
    lower = exps.copy()
    lower[np.arange(len(which)), which] -= 1
    return basis.lookup[lower @ basis.radix]
