"""Taylor expansion of the CR3BP forces about L4 in a principal-axis frame, in space and in the
invariant plane z = 0.

In the principal-axis frame (xi, eta, zeta) of :mod:`orbits.model.cr3bp` (``zeta = z``) the
equations of motion are::

    xi'' - 2 eta' + k1 xi = N1,   eta'' + 2 xi' + k2 eta = N2,   zeta'' + k3 zeta = N3,

where each ``N_a = dOmega/dq_a - (linear part)`` starts at degree 2 (the paper's Eq. 40, whose
``alpha_ijk``, ``beta_ijk`` are these coefficients and whose third variable is zeta).

The plane z = 0 is invariant: N1, N2 are even in zeta and N3 odd, so the planar problem is the
spatial one with no power of zeta and no N3.  :func:`force_expansion` takes that as its
``dimension``: 3 keeps every power of zeta (cubes ``c[i, j, k]`` of ``xi^i eta^j zeta^k``,
:mod:`orbits.series.trivariate`), 2 runs the same recursion on the zeta^0 entries only
(arrays ``c[i, j]`` of ``xi^i eta^j``, :mod:`orbits.series.polynomials`).

Both primaries are at distance exactly 1 from L4, so with ``d`` the displacement from L4 and
``d0`` the unit vector from a primary to L4::

    1 / |d0 + d| = sum_n T_n(d),   (n + 1) T_{n+1} = (2n + 1) X T_n - n rho^2 T_{n-1},

with ``X = -d . d0`` (no zeta part, ``d0`` lies in the plane), ``rho^2 = |d|^2``, ``T_0 = 1``,
``T_1 = X``: the Legendre recursion ``T_n = rho^n P_n(X / rho)``, exact in floating point with
no symbolic algebra.
"""

from dataclasses import dataclass

import numpy as np

from ..model import cr3bp
from ..plumbing.checks import check_integer
from . import kernels, trivariate

#: Names of the principal-axis coordinates, in their order.
COORDINATES = ("xi", "eta", "zeta")


def _component(kind, index):
    """Property ``k<index+1>`` (a stiffness) or ``n<index+1>`` (a force) of an expansion."""
    name = f"{kind}{index + 1}"

    def get(self):
        values = self.stiffnesses if kind == "k" else self.forces
        if index >= len(values):
            raise AttributeError(f"a {self.dimension}-D force expansion has no {name}")
        return values[index]

    what = "stiffness" if kind == "k" else "force polynomial"
    return property(get, doc=f"The {what} of the {COORDINATES[index]} equation.")


@dataclass(frozen=True)
class ForceExpansion:
    """Force Taylor coefficients about L4 in a principal-axis frame.

    Attributes
    ----------
    mass_ratio : float
    master : {'tangential', 'radial'}
        The in-plane axis of ``xi``; ``eta`` is it rotated by +90 degrees, ``zeta = z``.
    degree : int
        Highest total degree kept in the forces.
    stiffnesses : tuple of float
        ``(k1, k2)`` in the plane, ``(k1, k2, k3)`` in space: minus the Hessian eigenvalues
        along xi and eta (negative at L4), and the vertical stiffness, 1 to rounding
        (``(1 - mu) + mu``).
    forces : tuple of ndarray
        ``(N1, N2)`` in the plane, arrays ``(degree + 1,) * 2`` indexed ``[i, j]`` by the powers
        of ``xi^i eta^j``; ``(N1, N2, N3)`` in space, cubes ``(degree + 1,) * 3`` indexed
        ``[i, j, k]`` by the powers of ``xi^i eta^j zeta^k`` (N1, N2 hold only even k, N3 only
        odd k).  Degrees 2..degree; nondimensional acceleration.
    rotation : ndarray (2, 2)
        Columns are the synodic unit vectors of the xi and eta axes.

    ``k1``, ``k2``, ``k3`` and ``n1``, ``n2``, ``n3`` name the entries of ``stiffnesses`` and
    ``forces``.
    """

    mass_ratio: float
    master: str
    degree: int
    stiffnesses: tuple
    forces: tuple
    rotation: np.ndarray

    k1, k2, k3 = (_component("k", i) for i in range(3))
    n1, n2, n3 = (_component("n", i) for i in range(3))

    @property
    def dimension(self):
        """Number of coordinates: 2 (xi, eta) or 3 (xi, eta, zeta)."""
        return len(self.stiffnesses)

    def planar(self):
        """The expansion on the invariant plane z = 0: the zeta^0 parts of N1 and N2, the same
        numbers as ``force_expansion(..., dimension=2)``."""
        if self.dimension == 2:
            return self
        forces = tuple(np.ascontiguousarray(n[:, :, 0]) for n in self.forces[:2])
        return ForceExpansion(self.mass_ratio, self.master, self.degree, self.stiffnesses[:2],
                              forces, self.rotation)


def _inverse_distance(a0, a1, degree, zeta_degree):
    """1/|d0 + xi e1 + eta e2 + zeta e3| to total ``degree`` and to ``zeta_degree`` in zeta, as
    an array ``c[i, j, k]`` of shape ``(degree + 1, degree + 1, zeta_degree + 1)``, for a unit
    in-plane ``d0`` with ``(a0, a1) = (d0.e1, d0.e2)``.

    Legendre recursion (module docs) on homogeneous parts, which occupy disjoint entries
    (``i + j + k = n``), so they are summed in place: generated code
    (:mod:`orbits.series.kernels`).  An entry reads only entries of the same or lower power of
    zeta, so a smaller ``zeta_degree`` (0: the plane z = 0) leaves the entries kept unchanged.
    """
    c = np.zeros((degree + 1, degree + 1, zeta_degree + 1))
    kernels.functions()[2](c.ctypes.data, float(a0), float(a1), degree, zeta_degree)
    return c


def _potential(mu, degree, rot, zeta_degree):
    """Omega about L4 to total ``degree`` (>= 2) and ``zeta_degree`` in zeta, as an array
    ``c[i, j, k]``: the centrifugal term ``(x^2 + y^2) / 2`` (no zeta part) plus each primary's
    ``mass / |d0 + d|``.  Inputs trusted."""
    l4 = cr3bp.l4_position(mu)
    omega = np.zeros((degree + 1, degree + 1, zeta_degree + 1))
    omega[0, 0, 0] = 0.5 * l4 @ l4
    omega[1, 0, 0], omega[0, 1, 0] = l4 @ rot[:, 0], l4 @ rot[:, 1]
    omega[2, 0, 0] = omega[0, 2, 0] = 0.5
    for mass, primary in ((1.0 - mu, np.array([-mu, 0.0])), (mu, np.array([1.0 - mu, 0.0]))):
        d0 = l4 - primary
        d0 = d0 / np.linalg.norm(d0)  # |d0| = 1 exactly in theory; normalise away rounding
        axes = d0 @ rot
        omega = omega + mass * _inverse_distance(axes[0], axes[1], degree, zeta_degree)
    return omega


def _check_dimension(dimension):
    return check_integer("dimension", dimension, 2, 3)


def effective_potential_expansion(mass_ratio, degree, master="tangential", dimension=2):
    """Coefficients of Omega about L4 to total ``degree`` (>= 2) in a principal-axis frame.

    Returns an array ``c[i, j]`` of ``xi^i eta^j`` for ``dimension=2`` (the plane z = 0), a
    cube ``c[i, j, k]`` of ``xi^i eta^j zeta^k`` for ``dimension=3``.
    """
    mu = cr3bp.check_mass_ratio(mass_ratio)
    degree = check_integer("degree", degree, 2)
    dimension = _check_dimension(dimension)
    rot, _, _ = cr3bp.principal_frame(mu, master)
    omega = _potential(mu, degree, rot, degree if dimension == 3 else 0)
    return omega if dimension == 3 else omega[:, :, 0]


def force_expansion(mass_ratio, degree, master="tangential", dimension=2):
    """Expand the CR3BP forces about L4 to total ``degree`` (>= 1) in a principal-axis frame.

    Parameters
    ----------
    mass_ratio : float
        0 < mu < Routh's value 0.0385209.
    degree : int
        Highest total degree of the forces (>= 1; degree 1 gives zero nonlinear forces).
    master : {'tangential', 'radial'}
        Principal axis taken as xi.
    dimension : {2, 3}
        2: the invariant plane z = 0 (coordinates xi, eta); 3: space (xi, eta, zeta).

    Returns
    -------
    ForceExpansion
    """
    mu = cr3bp.check_mass_ratio(mass_ratio, l4=True)
    cr3bp.check_master(master)
    degree = check_integer("degree", degree)
    dimension = _check_dimension(dimension)
    rot, _, _ = cr3bp.principal_frame(mu, master)
    omega = _potential(mu, degree + 1, rot, degree + 1 if dimension == 3 else 0)
    d = [trivariate.derivative(omega, axis, degree) for axis in range(dimension)]
    # The constant terms vanish (L4 is an equilibrium) and the cross terms vanish (principal
    # axes), both to rounding, so they are dropped and the diagonal stiffnesses kept.
    unit = np.eye(3, dtype=int)
    stiffnesses = tuple(float(-arr[tuple(unit[a])]) for a, arr in enumerate(d))
    for arr in d:
        arr[0, 0, 0] = arr[1, 0, 0] = arr[0, 1, 0] = 0.0
        arr[0, 0, 1:2] = 0.0  # the zeta term, in space
    forces = tuple(arr if dimension == 3 else arr[:, :, 0] for arr in d)
    return ForceExpansion(mu, master, degree, stiffnesses, forces, rot)
