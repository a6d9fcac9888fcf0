"""Force expansion of the spatial CR3BP about L4 in the principal-axis frame (xi, eta, zeta).

Trivariate polynomials are dense cubes ``c[i, j, k]`` of ``xi^i eta^j zeta^k``
(:mod:`orbits.series.trivariate`); the frame is that of :mod:`orbits.model.spatial`.
"""

from dataclasses import dataclass

import numba
import numpy as np

from ..model import cr3bp
from ..plumbing.checks import check_integer
from . import trivariate
from .expansion import potential_about_l4

@dataclass(frozen=True)
class SpatialForceExpansion:
    """Force Taylor coefficients about L4 in the principal-axis frame (xi, eta, zeta).

    Attributes
    ----------
    mass_ratio : float
    master : {'tangential', 'radial'}
        The in-plane axis of ``xi`` (``eta`` is it rotated by +90 degrees, ``zeta = z``).
    degree : int
        Highest total degree kept in n1, n2, n3.
    k1, k2 : float
        In-plane stiffnesses (minus the Hessian eigenvalues along xi and eta).
    k3 : float
        Vertical stiffness, 1 to rounding (``(1 - mu) + mu``).
    n1, n2, n3 : ndarray (degree + 1,) * 3
        ``n1[i, j, k]`` is the coefficient of ``xi^i eta^j zeta^k`` in N1 (degrees 2..degree);
        n1, n2 hold only even k, n3 only odd k.
    rotation : ndarray (2, 2)
        Columns are the synodic unit vectors of the xi and eta axes.
    """

    mass_ratio: float
    master: str
    degree: int
    k1: float
    k2: float
    k3: float
    n1: np.ndarray
    n2: np.ndarray
    n3: np.ndarray
    rotation: np.ndarray

    #: Number of coordinates (xi, eta, zeta).
    dimension = 3

    @property
    def stiffnesses(self):
        """(k1, k2, k3), in the order of the coordinates."""
        return (self.k1, self.k2, self.k3)

    @property
    def forces(self):
        """(N1, N2, N3): the force polynomials acting on (xi'', eta'', zeta''), indexed
        [i, j, k] by powers."""
        return (self.n1, self.n2, self.n3)


@numba.njit(cache=True)
def _inverse_distance(a0, a1, degree):
    """1/|d0 + xi e1 + eta e2 + zeta e3| to ``degree`` for a unit in-plane ``d0``, with
    ``(a0, a1) = (d0.e1, d0.e2)``.

    Legendre recursion on homogeneous parts, ``(n + 1) T_{n+1} = (2n + 1) X T_n - n rho^2 T_{n-1}``
    with ``X = -d0 . d`` (no zeta part) and ``rho^2 = xi^2 + eta^2 + zeta^2``.  The parts occupy
    disjoint entries of one cube (``i + j + k = n``), so they are summed in place.
    """
    c = np.zeros((degree + 1, degree + 1, degree + 1))
    c[0, 0, 0] = 1.0
    if degree >= 1:
        c[1, 0, 0], c[0, 1, 0] = -a0, -a1
    for n in range(1, degree):
        for i in range(n + 2):
            for j in range(n + 2 - i):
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


def effective_potential_expansion(mass_ratio, degree, master="tangential"):
    """Omega(xi, eta, zeta) about L4 to total ``degree`` (>= 2) as a cube ``c[i, j, k]``."""
    return potential_about_l4(mass_ratio, degree, master, 3,
                              lambda axes, n: _inverse_distance(axes[0], axes[1], n))


def force_expansion(mass_ratio, degree, master="tangential"):
    """Expand the spatial CR3BP forces about L4 to total ``degree`` (>= 1).

    Parameters
    ----------
    mass_ratio : float
        0 < mu < Routh's value 0.0385209.
    degree : int
        Highest total degree of N1, N2, N3 (degree 1 gives zero nonlinear forces).
    master : {'tangential', 'radial'}
        Planar principal axis taken as xi.

    Returns
    -------
    SpatialForceExpansion
    """
    mu = cr3bp.check_mass_ratio(mass_ratio, l4=True)
    cr3bp.check_master(master)
    degree = check_integer("degree", degree)
    omega = effective_potential_expansion(mu, degree + 1, master)
    d = [trivariate.derivative(omega, axis, degree) for axis in range(3)]
    # constant terms vanish (equilibrium) and cross terms vanish (principal axes), to rounding
    k1, k2, k3 = -d[0][1, 0, 0], -d[1][0, 1, 0], -d[2][0, 0, 1]
    for arr in d:
        arr[0, 0, 0] = arr[1, 0, 0] = arr[0, 1, 0] = arr[0, 0, 1] = 0.0
    rot, _, _ = cr3bp.principal_frame(mu, master)
    return SpatialForceExpansion(mu, master, degree, float(k1), float(k2), float(k3),
                                 d[0], d[1], d[2], rot)

