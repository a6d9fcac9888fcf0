"""The spatial circular restricted three-body problem about L4.

Frame and units as in :mod:`orbits.model.cr3bp` (synodic barycentric, nondimensional), with the
out-of-plane axis z completing a right-handed frame; a state is (x, y, z, vx, vy, vz)::

    x'' - 2 y' = dOmega/dx,   y'' + 2 x' = dOmega/dy,   z'' = dOmega/dz,
    Omega = (x^2 + y^2) / 2 + (1 - mu) / r1 + mu / r2,   r1^2 = (x + mu)^2 + y^2 + z^2, ...

and ``C = 2 Omega - |v|^2`` (the planar convention, so ``C(L4) = 3 - mu (1 - mu)``).

Principal-axis frame at L4: the planar principal axes of :func:`orbits.model.cr3bp.principal_frame`
(tangential ``e1`` by default, ``e2 = R(+90 deg) e1``) and ``zeta = z``.  Since both primaries are
at distance 1 from L4 and ``dOmega/dz = -z ((1 - mu)/r1^3 + mu/r2^3)``, the linearised vertical
equation is ``zeta'' + zeta = 0``: the vertical frequency is exactly 1, for every mu.  The
equations read::

    xi'' - 2 eta' + k1 xi = N1,   eta'' + 2 xi' + k2 eta = N2,   zeta'' + zeta = N3,

with ``N1, N2, N3`` (degree >= 2) functions of (xi, eta, zeta); Omega is even in zeta, so
N1, N2 are even and N3 is odd in zeta (the paper's Eq. 40 with its third variable kept).
"""

from dataclasses import dataclass

import numpy as np

from . import cr3bp
from .problem import CR3BP
from ..plumbing.checks import check_finite
from ..plumbing.errors import InputError


def check_spatial_states(states, name="state"):
    """Finite spatial states of shape (..., 6) as a float array."""
    arr = check_finite(name, states)
    if arr.ndim == 0 or arr.shape[-1] != 6:
        raise InputError(f"{name} must have shape (..., 6) for (x, y, z, vx, vy, vz), "
                         f"got shape {arr.shape}")
    return arr


def l4_state(mass_ratio):
    """The equilibrium state (x, y, z, vx, vy, vz) of L4: (1/2 - mu, sqrt(3)/2, 0, 0, 0, 0)."""
    return CR3BP(cr3bp.check_mass_ratio(mass_ratio), 3).equilibrium


def l4_jacobian(mass_ratio):
    """6x6 Jacobian of the synodic field at L4 (closed form; z decouples with z'' = -z)."""
    hess = cr3bp.l4_hessian(mass_ratio)
    jac = np.zeros((6, 6))
    jac[:3, 3:] = np.eye(3)
    jac[3:5, :2] = hess
    jac[5, 2] = -1.0
    jac[3, 4], jac[4, 3] = 2.0, -2.0
    return jac


def synodic_to_principal(state, mass_ratio, master="tangential"):
    """Synodic states ``(..., 6)`` to principal-axis states (xi, eta, zeta, xi', eta', zeta')."""
    return cr3bp.principal_transform(check_spatial_states(state),
                                     cr3bp.check_mass_ratio(mass_ratio), master)


def principal_to_synodic(state, mass_ratio, master="tangential"):
    """Principal-axis states (xi, eta, zeta, xi', eta', zeta') about L4 to synodic ``(..., 6)``."""
    return cr3bp.principal_transform(check_spatial_states(state),
                                     cr3bp.check_mass_ratio(mass_ratio), master, inverse=True)


@dataclass(frozen=True)
class SpatialModes:
    """Linearisation of the spatial problem at L4.

    Attributes
    ----------
    frequency_long, frequency_short : float
        In-plane angular frequencies (as :class:`orbits.model.cr3bp.LinearModes`).
    frequency_vertical : float
        Out-of-plane frequency, exactly 1 (one synodic period 2 pi).
    shape_long, shape_short, shape_vertical : ndarray (6,) complex
        Synodic mode shapes ``v`` with ``Re(v exp(i w t))`` a solution of the linearised
        equations; in-plane shapes normalised to unit tangential amplitude, the vertical one
        to unit z amplitude (``(0, 0, 1, 0, 0, i)``).
    """

    frequency_long: float
    frequency_short: float
    frequency_vertical: float
    shape_long: np.ndarray
    shape_short: np.ndarray
    shape_vertical: np.ndarray


def l4_linearization(mass_ratio):
    """Frequencies and mode shapes of the linearised spatial motion about L4 (mu < Routh)."""
    planar = cr3bp.l4_linearization(mass_ratio)

    def lift(shape):
        return np.array([shape[0], shape[1], 0.0, shape[2], shape[3], 0.0], dtype=complex)

    vertical = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 1j])
    return SpatialModes(planar.frequency_long, planar.frequency_short, 1.0,
                        lift(planar.shape_long), lift(planar.shape_short), vertical)
