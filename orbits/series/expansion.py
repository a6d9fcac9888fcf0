"""Taylor expansion of the CR3BP forces about L4 in a principal-axis frame.

In the principal-axis frame (see :mod:`orbits.model.cr3bp`) the planar equations are::

    xi'' - 2 eta' + k1 xi = N1(xi, eta),     eta'' + 2 xi' + k2 eta = N2(xi, eta),

where ``N1 = dOmega/dxi - (linear part)`` and ``N2 = dOmega/deta - (linear part)`` start at
degree 2 (the paper's Eq. 40, whose ``alpha_ijk``, ``beta_ijk`` are these coefficients; the
paper's third variable zeta is the out-of-plane coordinate, zero here).

Both primaries are at distance exactly 1 from L4, so with ``d`` the displacement from L4 and
``d0`` the unit vector from a primary to L4::

    1 / |d0 + d| = sum_n T_n(d),   (n + 1) T_{n+1} = (2n + 1) X T_n - n rho^2 T_{n-1},

with ``X = -d . d0``, ``rho^2 = |d|^2``, ``T_0 = 1``, ``T_1 = X``: the Legendre recursion
``T_n = rho^n P_n(X / rho)``, exact in floating point with no symbolic algebra.
"""

from dataclasses import dataclass

import numpy as np

from ..model import cr3bp
from . import polynomials as poly
from ..plumbing.checks import check_integer


@dataclass(frozen=True)
class ForceExpansion:
    """Force Taylor coefficients about L4 in a principal-axis frame.

    Attributes
    ----------
    mass_ratio : float
    master : {'tangential', 'radial'}
        The axis of ``xi``; ``eta`` is it rotated by +90 degrees.
    degree : int
        Highest total degree kept in ``n1`` and ``n2``.
    k1, k2 : float
        Linear stiffnesses (negative at L4): minus the Hessian eigenvalues along xi and eta.
    n1, n2 : ndarray (degree + 1, degree + 1)
        ``n1[i, j]`` is the coefficient of ``xi**i eta**j`` in N1 (likewise n2); degrees 2..degree.
    rotation : ndarray (2, 2)
        Columns are the synodic unit vectors of the xi and eta axes.
    """

    mass_ratio: float
    master: str
    degree: int
    k1: float
    k2: float
    n1: np.ndarray
    n2: np.ndarray
    rotation: np.ndarray

    #: Number of coordinates (xi, eta).
    dimension = 2

    @property
    def stiffnesses(self):
        """(k1, k2), in the order of the coordinates."""
        return (self.k1, self.k2)

    @property
    def forces(self):
        """(N1, N2): the force polynomials acting on (xi'', eta''), indexed [i, j] by powers."""
        return (self.n1, self.n2)


def _inverse_distance(d0_dot_axes, degree):
    """Coefficients of 1/|d0 + xi e1 + eta e2| to ``degree`` >= 2 (``d0_dot_axes = (d0.e1, d0.e2)``)."""
    x_lin = poly.zeros(degree)
    x_lin[1, 0], x_lin[0, 1] = -d0_dot_axes[0], -d0_dot_axes[1]
    rho2 = poly.zeros(degree)
    rho2[2, 0] = rho2[0, 2] = 1.0
    prev, cur = poly.zeros(degree), x_lin.copy()
    prev[0, 0] = 1.0
    total = prev + cur
    for n in range(1, degree):
        nxt = ((2 * n + 1) * poly.multiply(x_lin, cur) - n * poly.multiply(rho2, prev)) / (n + 1)
        total += nxt
        prev, cur = cur, nxt
    return total


def potential_about_l4(mass_ratio, degree, master, dimension, inverse_distance):
    """Omega about L4 in a principal-axis frame to total ``degree`` (>= 2), as a dense array with
    ``dimension`` axes (xi, eta[, zeta]): the centrifugal term ``(x^2 + y^2) / 2`` (no zeta part)
    plus the primaries' ``mass * inverse_distance(d0 . (e1, e2), degree)``, ``d0`` the unit
    vector from each primary to L4 (module docs).  Shared by the planar and spatial
    expansions, each with its own layout of ``1/|d0 + d|``."""
    mu = cr3bp.check_mass_ratio(mass_ratio)
    degree = check_integer("degree", degree, 2)
    rot, _, _ = cr3bp.principal_frame(mu, master)
    l4 = cr3bp.l4_position(mu)
    omega = np.zeros((degree + 1,) * dimension)
    unit = np.eye(dimension, dtype=int)
    omega[(0,) * dimension] = 0.5 * l4 @ l4
    omega[tuple(unit[0])], omega[tuple(unit[1])] = l4 @ rot[:, 0], l4 @ rot[:, 1]
    omega[tuple(2 * unit[0])] = omega[tuple(2 * unit[1])] = 0.5
    for mass, primary in ((1.0 - mu, np.array([-mu, 0.0])), (mu, np.array([1.0 - mu, 0.0]))):
        d0 = l4 - primary
        d0 = d0 / np.linalg.norm(d0)  # |d0| = 1 exactly in theory; normalise away rounding
        omega = omega + mass * inverse_distance(d0 @ rot, degree)
    return omega


def effective_potential_expansion(mass_ratio, degree, master="tangential"):
    """Coefficients of Omega(xi, eta) about L4 to total ``degree`` (>= 2) in the principal-axis
    frame (layout of :mod:`orbits.series.polynomials`)."""
    return potential_about_l4(mass_ratio, degree, master, 2, _inverse_distance)


def force_expansion(mass_ratio, degree, master="tangential"):
    """Expand the CR3BP forces about L4 to total ``degree`` (>= 1) in a principal-axis frame.

    Parameters
    ----------
    mass_ratio : float
        0 < mu < Routh's value 0.0385209.
    degree : int
        Highest total degree of N1 and N2 (>= 1; degree 1 gives N1 = N2 = 0).
    master : {'tangential', 'radial'}
        Principal axis taken as xi.

    Returns
    -------
    ForceExpansion
    """
    mu = cr3bp.check_mass_ratio(mass_ratio, l4=True)
    cr3bp.check_master(master)
    degree = check_integer("degree", degree)
    omega = effective_potential_expansion(mu, degree + 1, master)
    d_xi = poly.derivative(omega, 0)[: degree + 1, : degree + 1]
    d_eta = poly.derivative(omega, 1)[: degree + 1, : degree + 1]
    # The constant terms vanish (L4 is an equilibrium) and the cross terms vanish (principal axes);
    # both to rounding, so they are dropped and the diagonal stiffnesses kept.
    k1, k2 = -d_xi[1, 0], -d_eta[0, 1]
    n1, n2 = poly.truncate(d_xi, degree), poly.truncate(d_eta, degree)
    for arr in (n1, n2):
        arr[0, 0] = arr[1, 0] = arr[0, 1] = 0.0
    rot, _, _ = cr3bp.principal_frame(mu, master)
    return ForceExpansion(mu, master, degree, float(k1), float(k2), n1, n2, rot)
