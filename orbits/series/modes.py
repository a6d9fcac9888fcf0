"""The master modes of L4 and the linear part of their relations.

Equations.  In the principal-axis frame at L4 (:mod:`orbits.series.expansion`), with
``q = (xi, eta)`` in the plane z = 0 or ``(xi, eta, zeta)`` in space::

    xi'' - 2 eta' + k1 xi = N1(q),   eta'' + 2 xi' + k2 eta = N2(q),   zeta'' + k3 zeta = N3(q),

with ``N`` of degree >= 2 (the paper's Eq. 40).  As a first-order system in ``X = (q, q')``::

    X' = A X + (0, N(q)),

``A`` holding the stiffnesses and the Coriolis terms (:func:`linear_matrix`).

Master and slaves.  The master is one coordinate ``q_c`` of one linear mode of frequency ``w``
(a row of :data:`MODES`: xi for the long and short modes, zeta for the vertical one); write its
state ``(u, v) = (q_c, q_c')``.  The slaves are all the other components ``X_S`` of the state
(the other coordinates, then their velocities: ``(eta, eta')`` in the plane, ``(xi, eta, xi',
eta')`` for the vertical mode), written as polynomials ``X_S = F(u, v)`` of the master state
(the paper's Eq. 41).  At degree 1 they are the linear mode, ``F_1 = E u + G v``
(:func:`linear_slaves`), and ``u'' = -w^2 u``.

With the master fixed on its mode, the slaves' linear flow is ``M = A_SS - G b^T``
(:func:`slave_matrix`), ``b`` the row of ``A`` giving the master's acceleration on the slaves
(the Coriolis coupling ``2 eta'`` of the xi equation; zero for zeta).  Its eigenvalues are
``+-i w_j``, the other modes' frequencies (in the plane ``M = [[0, 1 - 2a], [-k2, 0]]``,
``(1 - 2a) k2 = k1 k2 / w^2 = w_other^2``): the small divisors of the higher degrees
(:mod:`orbits.series.homological`) come from them.
"""

from dataclasses import dataclass
import math

import numpy as np

from ..model.cr3bp import mode_frequencies, slave_ratio
from ..plumbing.errors import InputError
from .expansion import COORDINATES


@dataclass(frozen=True)
class MasterMode:
    """One linear mode of L4 taken as the master: a row of :data:`MODES`.

    Attributes
    ----------
    family : str
        The mode's name, also the key of its linear frequency (:func:`linear_frequencies`).
    dimension : int
        Coordinates of the force expansion it needs: 2 (xi, eta) or 3 (xi, eta, zeta).
    coordinate : int
        Index of the master coordinate in (xi, eta, zeta).
    symmetric : bool
        The z -> -z symmetry applies: the slaves are even and g odd in (u, v).
    """

    family: str
    dimension: int
    coordinate: int
    symmetric: bool

    @property
    def slave_coordinates(self):
        """Indices of the coordinates that are slaves (the slaves are these, then their
        velocities)."""
        return tuple(k for k in range(self.dimension) if k != self.coordinate)

    @property
    def slave_names(self):
        """Names of the slaves, e.g. ``("eta", "eta'")``."""
        names = [COORDINATES[k] for k in self.slave_coordinates]
        return tuple(names + [n + "'" for n in names])


#: The master modes: the long- and short-period planar modes with master xi, and the vertical
#: mode with master zeta.
MODES = {
    "long": MasterMode("long", 2, 0, False),
    "short": MasterMode("short", 2, 0, False),
    "vertical": MasterMode("vertical", 3, 2, True),
}


def check_mode(family):
    """The :class:`MasterMode` of ``family``, or InputError."""
    if family not in MODES:
        raise InputError(f"family must be 'long', 'short' or 'vertical', got {family!r}")
    return MODES[family]


def linear_frequencies(expansion):
    """Linear frequencies of the modes of ``expansion``'s problem: ``{"long": w_long,
    "short": w_short}``, and ``"vertical": sqrt(k3)`` in space."""
    k = expansion.stiffnesses
    w_long, w_short = mode_frequencies(k[0], k[1])
    out = {"long": w_long, "short": w_short}
    if expansion.dimension == 3:
        out["vertical"] = math.sqrt(k[2])
    return out


def linear_matrix(stiffnesses):
    """``A`` of ``X' = A X + ...`` in the principal-axis frame, ``X = (q, q')``: the
    stiffnesses ``-k_i`` and the Coriolis terms ``+2 eta'`` (xi equation), ``-2 xi'`` (eta)."""
    d = len(stiffnesses)
    a = np.zeros((2 * d, 2 * d))
    a[:d, d:] = np.eye(d)
    for i, k in enumerate(stiffnesses):
        a[d + i, i] = -k
    a[d, d + 1], a[d + 1, d] = 2.0, -2.0
    return a


def linear_slaves(mode, stiffnesses, w):
    """``(E, G)``: the degree-1 slaves ``F_1 = E u + G v`` of the linear mode at frequency w.

    Master xi: ``eta = a xi'`` with ``a = (w^2 - k1) / (2 w^2)`` (the xi equation with
    ``xi = cos wt``), so ``eta' = -w^2 a xi``; zeta, when present, is not excited.  Master zeta:
    the in-plane motion is not excited at linear order (the vertical equation decouples).
    """
    npos = mode.dimension - 1
    e, g = np.zeros(2 * npos), np.zeros(2 * npos)
    if mode.coordinate == 0:
        a = slave_ratio(w, stiffnesses[0])
        eta = mode.slave_coordinates.index(1)
        g[eta], e[npos + eta] = a, -w * w * a
    return e, g


def slave_matrix(mode, stiffnesses, w):
    """``(M, b)``: the slaves' linear flow ``M = A_SS - G b^T`` with the master on its mode,
    and the row ``b`` of the master's acceleration on the slaves (module docs)."""
    d = mode.dimension
    a = linear_matrix(stiffnesses)
    s = [*mode.slave_coordinates, *(d + k for k in mode.slave_coordinates)]
    b = a[d + mode.coordinate, s]
    _, g = linear_slaves(mode, stiffnesses, w)
    return a[np.ix_(s, s)] - np.outer(g, b), b
