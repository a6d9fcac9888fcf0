"""Invariant relations of several L4 modes at once: the 2m-dimensional invariant manifold of m
master modes, and the reduced m-DOF equations on it.

Equations.  In the principal-axis frame at L4 (:mod:`orbits.series.expansion`) the state
``X = (q, q')`` (q = (xi, eta) in the plane z = 0, (xi, eta, zeta) in space) obeys
``X' = A X + N(q)`` (:func:`orbits.series.modes.linear_matrix`; N of degree >= 2 on the
velocity rows).

Masters and slaves.  The masters are m of the linear modes {long, short, vertical}; their
*state coordinates* are the coordinates ``xi`` (when a planar mode is a master), ``eta`` (when
both are) and ``zeta`` (the vertical mode), with their velocities: the master state Y, of
dimension 2m.  The slaves S are the other components of X (``eta, eta'`` for {long, vertical}
or {short, vertical}; ``eta, eta'`` for one planar mode; ``xi, eta, xi', eta'`` for the vertical
mode alone; none for {long, short} -- the planar problem itself -- or all three).  The invariant
manifold tangent to the masters' eigenspace is the graph ``S = L Y + H(Y)`` (Shaw and Pierre's
multi-mode manifold; the paper's Eq. 41 with m masters), and Y obeys the reduced equations::

    Y' = B Y + dY(Y),   dY = A_MS H + N_M(q),   B = A_MM + A_MS L,

the velocity rows of which are the m coupled second-order equations ``u_j'' = g_j(u, u')`` of
the master coordinates (the paper's Eq. 42 for m masters, every term kept).

Basis.  The master linear flow B has the eigenvalues ``+-i w_j`` of the master modes; with the
eigenvectors ``v_j`` of A normalised so that the *amplitude coordinate* of mode j (xi for a
planar mode, zeta for the vertical one) is 1/2, the master state is ``Y = P zeta``,
``P = [V_M, conj(V_M)]``, in the modal coordinates ``zeta = (z_1..z_m, conj(z_1)..conj(z_m))``
with ``z_j' = i w_j z_j + ...``.  For one master this is the basis ``z = u - i u'/w`` of
:mod:`orbits.series.reduced`.  H and the reduced field ``Gamma = P^-1 dY`` are complex
polynomials in zeta (:mod:`orbits.series.graded`), real functions.

Degree by degree.  ``L = V_S V_M^-1`` (the linear manifold), and at degree n >= 2, with
``M = A_SS - L A_MS`` (eigenvalues ``+-i w_o`` of the other modes o)::

    (i k.w - M) H_{p,q} = [N_S - L N_M - sum_l dH/dzeta_l Gamma_l]_{p,q},   k = p - q,

one small linear system per monomial ``z^p conj(z)^q``, the right side known from the
degrees below n.  It is singular where ``k.w = +-w_o``: an internal resonance between the
masters and a slave mode, refused (:class:`~orbits.plumbing.errors.NumericalFailure`) below a
relative divisor 1e-9 and warned about below 1e-2 (0.1 for the resonances of order <= 4,
which reach the fourth-order normal form); every divisor met is listed.

Symmetry.  ``z -> -z`` maps the vertical master coordinate to its negative: the in-plane
components are even and zeta, zeta' odd in the vertical mode's variables, so the monomials of
the other parity vanish exactly and are not solved (nor their divisors listed).

With one master this is the construction of :func:`orbits.series.relations.build_relations`,
in monomials of ``(z, conj z)`` instead of on the circle; the two agree to rounding at the
orders it allows (:data:`MAX_ORDERS`).
"""

import dataclasses
from dataclasses import dataclass
import numpy as np

from ..model.cr3bp import slave_ratio
from ..plumbing.checks import check_integer
from ..plumbing.errors import InputError, NumericalFailure
from .expansion import COORDINATES
from .graded import PowerTable, graded_basis, product_degree, substitute_linear
from .modes import linear_frequencies, linear_matrix
from .small_divisors import DivisorLog

#: The modes, in the order in which they are named.
MODE_NAMES = ("long", "short", "vertical")
#: Coordinate (index in (xi, eta, zeta)) whose first harmonic is each mode's amplitude.
AMPLITUDE_COORDINATE = {"long": 0, "short": 0, "vertical": 2}
#: Highest order per number of masters, and for two masters with a slave (a planar mode with
#: the vertical one): the tables of monomial pairs grow like C(N + 4m, 4m) (3.1 million pairs,
#: 40 MB, for m = 2 at order 20; 1.4 million for m = 3 at order 11), and composing the slave
#: relations along a torus (:mod:`orbits.series.torus_lindstedt`) keeps every power of the
#: 2m modal series, the square of the number of monomials (53 MB for m = 2 at order 12).
MAX_ORDERS = {1: 40, 2: 20, 3: 11}
MAX_ORDER_WITH_SLAVES = {1: 40, 2: 12, 3: 11}


def max_order(masters):
    """Highest order allowed for a :class:`MasterSet` (:data:`MAX_ORDERS`)."""
    m = len(masters.modes)
    return (MAX_ORDER_WITH_SLAVES if masters.slave_coordinates else MAX_ORDERS)[m]
def check_modes(modes):
    """The master modes as a tuple of names, in the order given, or InputError.

    ``modes`` is a non-empty sequence of distinct names from 'long', 'short', 'vertical', or
    one string of them separated by commas.
    """
    given = modes
    if isinstance(modes, str):
        modes = [m.strip() for m in modes.split(",")]
    try:
        modes = tuple(modes)
    except TypeError:
        modes = None
    rule = ("modes must be a non-empty subset of 'long', 'short', 'vertical' without repeats, "
            f"got {given!r}")
    if not modes or any(not isinstance(m, str) or m not in MODE_NAMES for m in modes):
        raise InputError(rule)
    if len(set(modes)) != len(modes):
        raise InputError(rule)
    return modes


@dataclass(frozen=True)
class MasterSet:
    """The master modes and the coordinates they use.

    Attributes
    ----------
    modes : tuple of str
        The masters, in the order given.
    dimension : int
        2 for planar masters only, 3 when the vertical mode is one.
    coordinates : tuple of int
        The master state coordinates (indices in (xi, eta, zeta)), ascending.
    slave_coordinates : tuple of int
        The others: the slaves are their positions, then their velocities.
    others : tuple of str
        The modes of the dimension that are not masters.
    """

    modes: tuple
    dimension: int
    coordinates: tuple
    slave_coordinates: tuple
    others: tuple

    @classmethod
    def of(cls, modes):
        modes = check_modes(modes)
        d = 3 if "vertical" in modes else 2
        planar = [m for m in modes if m != "vertical"]
        coords = ([0] if planar else []) + ([1] if len(planar) == 2 else []) + (
            [2] if d == 3 else [])
        slaves = [c for c in range(d) if c not in coords]
        others = [m for m in MODE_NAMES[:d] if m not in modes]
        return cls(modes, d, tuple(coords), tuple(slaves), tuple(others))

    @property
    def state_indices(self):
        """Indices of the master state Y in X = (q, q')."""
        d = self.dimension
        return [*self.coordinates, *(d + c for c in self.coordinates)]

    @property
    def slave_indices(self):
        d = self.dimension
        return [*self.slave_coordinates, *(d + c for c in self.slave_coordinates)]

    @property
    def master_names(self):
        names = [COORDINATES[c] for c in self.coordinates]
        return tuple(names + [n + "'" for n in names])

    @property
    def slave_names(self):
        names = [COORDINATES[c] for c in self.slave_coordinates]
        return tuple(names + [n + "'" for n in names])

    def parity(self, exponents):
        """Parity (0 even, 1 odd) of the monomials ``exponents (count, 2m)`` in the vertical
        mode's variables (all 0 without it)."""
        if "vertical" not in self.modes:
            return np.zeros(len(exponents), dtype=np.int64)
        j, m = self.modes.index("vertical"), len(self.modes)
        return (exponents[:, j] + exponents[:, m + j]) % 2


def mode_vector(name, stiffnesses, frequency):
    """Eigenvector ``v`` of A (:func:`orbits.series.modes.linear_matrix`) at ``i w`` for mode
    ``name``, its amplitude coordinate 1/2: ``Re(2 eps v e^(i w t))`` has that coordinate
    ``eps cos w t``.  Planar: ``eta = a xi'`` with ``a`` of
    :func:`orbits.model.cr3bp.slave_ratio`; vertical: zeta alone."""
    d = len(stiffnesses)
    v = np.zeros(2 * d, dtype=complex)
    if name == "vertical":
        v[2] = 0.5
    else:
        v[0] = 0.5
        v[1] = 0.5j * frequency * slave_ratio(frequency, stiffnesses[0])
    v[d:] = 1j * frequency * v[:d]
    return v


@dataclass(frozen=True)
class LinearPart:
    """The linear part of the m-master problem (module docs): frequencies, modal basis P,
    linear manifold L and the slaves' flow M."""

    frequencies: np.ndarray
    other_frequencies: np.ndarray
    a: np.ndarray
    p: np.ndarray
    p_inv: np.ndarray
    l: np.ndarray
    m: np.ndarray
    a_ms: np.ndarray
    b: np.ndarray


def linear_part(masters, expansion):
    """:class:`LinearPart` of the master set on ``expansion``."""
    freqs = linear_frequencies(expansion)
    k = expansion.stiffnesses
    w = np.array([freqs[n] for n in masters.modes])
    vecs = np.array([mode_vector(n, k, freqs[n]) for n in masters.modes]).T
    full = np.concatenate([vecs, np.conj(vecs)], axis=1)
    mi, si = masters.state_indices, masters.slave_indices
    p = full[mi]
    p_inv = np.linalg.inv(p)
    a = linear_matrix(k)
    l = (full[si] @ p_inv).real
    a_ms = a[np.ix_(mi, si)]
    mat = a[np.ix_(si, si)] - l @ a_ms
    b = a[np.ix_(mi, mi)] + a_ms @ l
    others = np.array([freqs[n] for n in masters.others])
    return LinearPart(w, others, a, p, p_inv, l, mat, a_ms, b)


class ForceCoefficients:
    """The force expansion as ``c[a, k]``: coefficient of ``q^alphas[k]`` in ``N_a``, over the
    position monomials of a :class:`~orbits.series.graded.PowerTable` (orders 2..N)."""

    def __init__(self, expansion, degree):
        d = expansion.dimension
        self.table = PowerTable(d, degree)
        self.c = np.zeros((d, len(self.table.alphas)))
        for k, alpha in enumerate(self.table.alphas):
            if 2 <= sum(alpha) <= degree:
                for a, n in enumerate(expansion.forces):
                    self.c[a, k] = n[alpha]

    def degree_part(self, powers, block):
        """The degree-n parts ``(d, block)`` of the forces from the powers' blocks."""
        return self.c @ powers[:, block]


@dataclass(frozen=True)
class TorusRelations:
    """The invariant relations of m master modes and their reduced equations.

    Attributes
    ----------
    masters : MasterSet
    degree : int
        Total degree N.
    linear : LinearPart
    slaves : ndarray (n_slaves, n_monomials), complex
        H of ``S = L Y + H``: each slave's nonlinear part as a polynomial in the modal
        coordinates zeta (:mod:`orbits.series.graded` basis of 2m variables, degree N).
    field : ndarray (2m, n_monomials), complex
        The reduced field ``Gamma(zeta)`` of ``zeta' = i diag(w, -w) zeta + Gamma``.
    expansion : ForceExpansion
    divisors : tuple of SmallDivisor
        Every divisor ``|k.w - w_o|`` met, smallest first.
    warnings : tuple of str
    """

    masters: MasterSet
    degree: int
    linear: LinearPart = dataclasses.field(repr=False)
    slaves: np.ndarray = dataclasses.field(repr=False)
    field: np.ndarray = dataclasses.field(repr=False)
    expansion: object = dataclasses.field(repr=False)
    divisors: tuple = dataclasses.field(repr=False)
    warnings: tuple

    @property
    def basis(self):
        return graded_basis(2 * len(self.masters.modes), self.degree)

    @property
    def frequencies(self):
        """Linear frequencies of the masters, in their order."""
        return self.linear.frequencies

    def slaves_in_state(self):
        """The slave relations ``S(Y)`` as real polynomials of the master state Y (basis of
        2m variables: the master coordinates, then their velocities, names in
        ``masters.master_names``); ``(n_slaves, n_monomials)``, degree 1 included."""
        lin = np.zeros((self.linear.l.shape[0], self.basis.size))
        lin[:, self.basis.block(1)] = self.linear.l
        if not self.linear.l.size:
            return lin
        return lin + substitute_linear(self.slaves, self.linear.p_inv, self.basis).real

    def reduced_in_state(self):
        """``Y' = B Y + dY(Y)`` as real polynomials of Y ``(2m, n_monomials)``: rows are the
        master coordinates' rates (the velocities) then the accelerations ``g_j(u, u')``."""
        basis = self.basis
        lin = np.zeros((2 * len(self.masters.modes), basis.size))
        lin[:, basis.block(1)] = self.linear.b
        nonlinear = substitute_linear(self.linear.p @ self.field, self.linear.p_inv, basis)
        return lin + nonlinear.real

    def reduced_coefficients(self):
        """The reduced equations ``u_j'' = g_j(u, u')`` as ``{coordinate: {exponents: c}}``.

        Keys are the master coordinates' names (``"xi"``, ``"eta"``, ``"zeta"``); exponents are
        tuples over ``masters.master_names`` (coordinates, then velocities); degree >= 1, zero
        terms omitted.  With one master the entries equal
        :meth:`orbits.series.relations.Relations.reduced_coefficients` (to rounding).
        """
        rows = self.reduced_in_state()
        m = len(self.masters.modes)
        exps = self.basis.exponents
        out = {}
        for j, c in enumerate(self.masters.coordinates):
            row = rows[m + j]
            out[COORDINATES[c]] = {tuple(int(x) for x in exps[i]): float(row[i])
                                   for i in range(1, self.basis.size) if row[i] != 0.0}
        return out


def build_torus_relations(expansion, modes, degree=None):
    """Solve the invariance conditions of m master modes degree by degree (module docs).

    Parameters
    ----------
    expansion : ForceExpansion
        Spatial when the vertical mode is a master; a spatial one is restricted to the plane
        for planar masters.
    modes : sequence of str
        Distinct names among 'long', 'short', 'vertical' (:func:`check_modes`).
    degree : int, optional
        Total degree N, 1 <= N <= min(expansion.degree, max_order(masters)).

    Returns
    -------
    TorusRelations

    Raises
    ------
    InputError
        Bad modes or degree, or a planar expansion for the vertical mode.
    NumericalFailure
        At an internal resonance ``k.w = w_o`` (relative divisor below 1e-9), or on overflow.
    """
    masters = MasterSet.of(modes)
    if expansion.dimension > masters.dimension:
        expansion = expansion.planar()
    if expansion.dimension < masters.dimension:
        raise InputError(f"the relations of {', '.join(masters.modes)} need a "
                         f"{masters.dimension}-D force expansion, got a "
                         f"{expansion.dimension}-D one")
    m = len(masters.modes)
    top = min(expansion.degree, max_order(masters))
    degree = top if degree is None else check_integer("degree", degree, 1, top)
    lin = linear_part(masters, expansion)
    basis = graded_basis(2 * m, degree)
    d = masters.dimension
    mi, si = masters.state_indices, masters.slave_indices
    ns = len(si)
    scale = max(np.max(lin.frequencies), *(lin.other_frequencies if ns else [0.0]))
    log = DivisorLog(masters.modes, lin.frequencies, scale)
    # the state as polynomials of zeta: masters P zeta, slaves L P zeta + H
    state = np.zeros((2 * d, basis.size), dtype=complex)
    unit = basis.block(1)
    state[mi, unit] = lin.p
    state[si, unit] = lin.l @ lin.p
    forces = ForceCoefficients(expansion, degree)
    table = forces.table
    powers = table.allocate(basis.size)
    table.set_units(powers, state[:d], unit)
    slaves = np.zeros((ns, basis.size), dtype=complex)
    dslaves = np.zeros((2 * m, ns, basis.size), dtype=complex)
    gamma = np.zeros((2 * m, basis.size), dtype=complex)
    exps = basis.exponents
    harmonics = exps[:, :m] - exps[:, m:]
    parity = masters.parity(exps)
    with np.errstate(over="ignore", invalid="ignore"):
        for n in range(2, degree + 1):
            blk = basis.block(n)
            table.advance(powers, state[:d], n, 1, basis)
            nforce = forces.degree_part(powers, blk)
            nx = np.zeros((2 * d, blk.stop - blk.start), dtype=complex)
            nx[d:] = nforce
            nm = nx[mi]
            if ns:
                dot = np.zeros((ns, basis.size), dtype=complex)
                for s in range(ns):
                    for v in range(2 * m):
                        product_degree(dot[s], dslaves[v, s], gamma[v], n, 1, n - 2, 2,
                                       basis.left, basis.right, basis.target, basis.start,
                                       basis.stop)
                rhs = nx[si] - lin.l @ nm - dot[:, blk]
                keep = parity[blk] == 0   # the slaves are in-plane: even in the vertical mode
                lam = 1j * (harmonics[blk] @ lin.frequencies)
                for o, w_o in zip(masters.others, lin.other_frequencies):
                    log.add("relations", harmonics[blk][keep], o, w_o, n)
                sysm = lam[:, None, None] * np.eye(ns)[None] - lin.m[None]
                sol = np.linalg.solve(sysm, rhs.T[:, :, None])[:, :, 0].T
                sol[:, ~keep] = 0.0
                slaves[:, blk] = sol
                # real functions: the coefficients of z^p zbar^q and z^q zbar^p conjugate
                slaves[:, blk] = 0.5 * (slaves[:, blk] + basis.conj_swap(slaves)[:, blk])
                for v in range(2 * m):
                    dslaves[v] = basis.derivative(slaves, v)
                state[si, blk] = slaves[:, blk]
                table.set_units(powers, state[:d], blk)
                gamma[:, blk] = lin.p_inv @ (lin.a_ms @ slaves[:, blk] + nm)
            else:
                gamma[:, blk] = lin.p_inv @ nm
    if not (np.all(np.isfinite(slaves)) and np.all(np.isfinite(gamma))):
        raise NumericalFailure("the relation coefficients overflowed", degree=degree)
    warnings = tuple(log.warnings())
    return TorusRelations(masters, degree, lin, slaves, gamma, expansion, log.entries(),
                          warnings)


def relations_state(relations, zeta):
    """Full principal-axis states X (..., 2d) at modal master coordinates ``zeta`` (..., 2m)
    (complex, conjugate pairs): the relations evaluated pointwise."""
    basis, masters, lin = relations.basis, relations.masters, relations.linear
    d = masters.dimension
    zeta = np.asarray(zeta, dtype=complex)
    out = np.zeros(zeta.shape[:-1] + (2 * d,))
    y = (zeta @ lin.p.T).real
    out[..., masters.state_indices] = y
    if masters.slave_indices:
        s = y @ lin.l.T + basis.evaluate(relations.slaves, zeta).real
        out[..., masters.slave_indices] = s
    return out

