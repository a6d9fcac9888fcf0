"""The planar circular restricted three-body problem (CR3BP) and its L4 point.

Frame and units
---------------
Synodic barycentric frame, rotating with the primaries, nondimensional units: the distance
between the primaries is 1, their mean motion is 1 (so the synodic period is 2 pi) and their
total mass is 1.  The larger primary (mass 1 - mu) sits at (-mu, 0), the smaller (mass mu) at
(1 - mu, 0) and L4 at (1/2 - mu, sqrt(3)/2).  A state is (x, y, vx, vy), velocities relative
to the rotating frame.

Equations of motion::

    x'' - 2 y' = dOmega/dx,     y'' + 2 x' = dOmega/dy,
    Omega = (x^2 + y^2) / 2 + (1 - mu) / r1 + mu / r2,

and the Jacobi constant is ``C = 2 Omega - (vx^2 + vy^2)`` (no mu (1 - mu) / 2 term, so
``C(L4) = 3 - mu (1 - mu)``).

Principal-axis frame at L4
--------------------------
The Hessian of Omega at L4 has eigenvalues ``lambda_t < lambda_r`` (sum 3, product
27 mu (1 - mu) / 4).  Its eigenvectors are the *radial* axis ``e_r`` (large eigenvalue; for small
mu it points from the larger primary through L4, and that is its sign) and the *tangential*
axis ``e_t = R(+90 deg) e_r`` (small eigenvalue).  A principal-axis frame is centred on L4
with a master axis ``e1`` (``e_t`` or ``e_r``) and ``e2 = R(+90 deg) e1``; being a proper
rotation of the synodic frame it keeps the Coriolis terms, so the equations read::

    xi'' - 2 eta' + k1 xi = N1(xi, eta),    eta'' + 2 xi' + k2 eta = N2(xi, eta)

with ``k1 = -lambda(e1)``, ``k2 = -lambda(e2)`` (the paper's Eq. 40 with g = 2).
"""

from dataclasses import dataclass
import math

import numpy as np

from ..plumbing.checks import check_any_states, check_finite, check_number, check_states
from .problem import CR3BP
from ..plumbing.errors import InputError

#: Routh's critical mass ratio: L4 is linearly stable only for mu below it.
ROUTH_MASS_RATIO = (1.0 - math.sqrt(23.0 / 27.0)) / 2.0

#: The planar L4 families; the spatial model adds "vertical" (:mod:`orbits.series.models`).
FAMILIES = ("long", "short")
MASTER_AXES = ("tangential", "radial")


def check_mass_ratio(mass_ratio, l4=False, name="mass_ratio"):
    """Validate a mass ratio and return it as a float.

    Parameters
    ----------
    mass_ratio : float
        mu = m2 / (m1 + m2); allowed ``0 < mu <= 1/2``.  A string is refused, as every number
        of the package is (:func:`orbits.plumbing.checks.check_number`).
    l4 : bool
        Also require ``mu < ROUTH_MASS_RATIO`` (0.0385208965...), below which L4 is linearly
        stable and has the long- and short-period families.
    name : str
        What the message calls the value (the flag, on the command line).
    """
    mu = check_number(name, mass_ratio, low=0.0, high=0.5, low_open=True)
    if l4 and mu >= ROUTH_MASS_RATIO:
        # the bound unrounded: a rounded one could look below the refused value
        raise InputError(
            f"{name} must be below Routh's value {ROUTH_MASS_RATIO!r} for L4 motion "
            f"(L4 is unstable above it), got {mass_ratio!r}"
        )
    return mu


def check_family(family):
    if family not in FAMILIES:
        raise InputError(f"family must be 'long' or 'short', got {family!r}")
    return family


def check_master(master):
    if master not in MASTER_AXES:
        raise InputError(f"master must be 'tangential' or 'radial', got {master!r}")
    return master


def l4_position(mass_ratio):
    """Position of L4 in the synodic frame: (1/2 - mu, sqrt(3)/2)."""
    mu = check_mass_ratio(mass_ratio)
    return np.array([0.5 - mu, math.sqrt(3.0) / 2.0])


def collinear_points(mass_ratio):
    """x of the collinear libration points L1, L2, L3 (synodic barycentric frame, nondimensional).

    They are the roots of ``dOmega/dx (x, 0, 0) = x - (1 - mu)(x + mu)/|x + mu|^3 -
    mu (x - 1 + mu)/|x - 1 + mu|^3`` between the primaries (L1), beyond the secondary (L2) and
    beyond the primary (L3), found by Brent's method to 1e-15.

    Parameters
    ----------
    mass_ratio : float
        0 < mu <= 1/2.

    Returns
    -------
    (float, float, float)
        x of L1, L2 and L3.
    """
    from scipy.optimize import brentq

    mu = check_mass_ratio(mass_ratio)

    def dx(x):
        r1, r2 = x + mu, x - 1.0 + mu
        return x - (1.0 - mu) * r1 / abs(r1) ** 3 - mu * r2 / abs(r2) ** 3

    eps = 1e-9
    return (brentq(dx, -mu + eps, 1.0 - mu - eps, xtol=1e-15),
            brentq(dx, 1.0 - mu + eps, 2.0, xtol=1e-15),
            brentq(dx, -2.0, -mu - eps, xtol=1e-15))


def l4_state(mass_ratio):
    """The equilibrium state (x, y, vx, vy) of L4."""
    return CR3BP(check_mass_ratio(mass_ratio), 2).equilibrium


def effective_potential(position, mass_ratio):
    """Omega = (x^2 + y^2)/2 + (1 - mu)/r1 + mu/r2 at synodic positions ``(..., 2)`` or
    ``(..., 3)``."""
    mu = check_mass_ratio(mass_ratio)
    p = check_finite("position", position)
    if p.ndim == 0 or p.shape[-1] not in (2, 3):
        raise InputError(f"position must have shape (..., 2) for (x, y) or (..., 3) for "
                         f"(x, y, z), got shape {p.shape}")
    return CR3BP(mu, p.shape[-1]).potential(p)


def jacobi_constant(state, mass_ratio):
    """Jacobi constant C = 2 Omega - |v|^2 of synodic states ``(..., 4)`` or ``(..., 6)``."""
    s = check_any_states(state)
    return CR3BP(check_mass_ratio(mass_ratio), s.shape[-1] // 2).first_integral(s)


def acceleration(state, mass_ratio):
    """Time derivative of synodic states ``(..., 4)`` or ``(..., 6)``: (v, grad Omega +
    Coriolis), the model's field."""
    mu = check_mass_ratio(mass_ratio)
    s = check_any_states(state)
    return CR3BP(mu, s.shape[-1] // 2).field(s)


def l4_hessian(mass_ratio):
    """Hessian of Omega at L4: [[3/4, 3 sqrt(3)/4 (1 - 2 mu)], [., 9/4]] (closed form)."""
    mu = check_mass_ratio(mass_ratio)
    off = 3.0 * math.sqrt(3.0) / 4.0 * (1.0 - 2.0 * mu)
    return np.array([[0.75, off], [off, 2.25]])


@dataclass(frozen=True)
class PrincipalAxes:
    """The principal axes of the Hessian of Omega at L4 (synodic-frame unit vectors).

    Attributes
    ----------
    tangential, radial : ndarray (2,)
        Unit vectors; ``tangential = R(+90 deg) radial``.
    lambda_tangential, lambda_radial : float
        The Hessian eigenvalues along each axis (``lambda_t < lambda_r``).
    """

    tangential: np.ndarray
    radial: np.ndarray
    lambda_tangential: float
    lambda_radial: float


def principal_axes(mass_ratio):
    """Principal axes of the L4 Hessian with the package's sign rule (see module docstring)."""
    mu = check_mass_ratio(mass_ratio)
    hess = l4_hessian(mu)
    # lambda_t lambda_r = 27 mu (1 - mu) / 4: the small root from the product, since
    # 1.5 - disc cancels (about 4 digits lost at mu = 1e-5)
    prod = 27.0 * mu * (1.0 - mu) / 4.0
    lam_r = 1.5 + math.sqrt(9.0 / 4.0 - prod)
    lam_t = prod / lam_r
    # eigenvector of the large eigenvalue: (H - lam_t I) has range along it
    col = hess[:, 1] - np.array([0.0, lam_t])
    radial = col / np.linalg.norm(col)
    if radial @ (l4_position(mu) - np.array([-mu, 0.0])) < 0.0:
        radial = -radial
    tangential = np.array([-radial[1], radial[0]])
    return PrincipalAxes(tangential, radial, lam_t, lam_r)


def principal_frame(mass_ratio, master="tangential"):
    """Rotation ``R`` (2x2, columns e1, e2) and stiffnesses (k1, k2) of a principal-axis frame.

    Synodic displacement from L4 = ``R @ (xi, eta)``.  ``e1`` is the master axis and
    ``e2 = R(+90 deg) e1``, so ``R`` is a proper rotation.
    """
    check_master(master)
    axes = principal_axes(mass_ratio)
    if master == "tangential":
        e1, lam1, lam2 = axes.tangential, axes.lambda_tangential, axes.lambda_radial
    else:
        e1, lam1, lam2 = axes.radial, axes.lambda_radial, axes.lambda_tangential
    e2 = np.array([-e1[1], e1[0]])
    return np.column_stack([e1, e2]), -lam1, -lam2


def principal_transform(states, mass_ratio, master="tangential", inverse=False):
    """Synodic states ``(..., 2d)`` (planar d = 2, spatial d = 3) to principal-axis states
    about L4, or back with ``inverse``; the out-of-plane axis is kept (``zeta = z``).  Inputs
    trusted (validated by the public functions)."""
    rot2, _, _ = principal_frame(mass_ratio, master)
    d = states.shape[-1] // 2
    rot = np.eye(d)
    rot[:2, :2] = rot2
    l4 = CR3BP(mass_ratio, d).equilibrium[:d]
    out = np.empty_like(states)
    if inverse:
        out[..., :d] = states[..., :d] @ rot.T + l4
        out[..., d:] = states[..., d:] @ rot.T
    else:
        out[..., :d] = (states[..., :d] - l4) @ rot
        out[..., d:] = states[..., d:] @ rot
    return out


def synodic_to_principal(state, mass_ratio, master="tangential"):
    """Synodic states ``(..., 4)`` to principal-axis states (xi, eta, xi', eta') about L4."""
    return principal_transform(check_states(state), check_mass_ratio(mass_ratio), master)


def principal_to_synodic(state, mass_ratio, master="tangential"):
    """Principal-axis states (xi, eta, xi', eta') about L4 to synodic states ``(..., 4)``."""
    return principal_transform(check_states(state), check_mass_ratio(mass_ratio), master,
                               inverse=True)


@dataclass(frozen=True)
class LinearModes:
    """Linearisation at L4.

    Attributes
    ----------
    frequency_long, frequency_short : float
        Angular frequencies (synodic time units) of the long- and short-period modes, the
        roots of ``w^4 - w^2 + 27 mu (1 - mu) / 4 = 0``.
    shape_long, shape_short : ndarray (4,) complex
        Synodic mode shapes ``v`` such that ``Re(v exp(i w t))`` is a solution of the
        linearised equations; normalised so that the tangential component of position is 1.
    """

    frequency_long: float
    frequency_short: float
    shape_long: np.ndarray
    shape_short: np.ndarray

    def frequency(self, family):
        return self.frequency_long if check_family(family) == "long" else self.frequency_short

    def other_frequency(self, family):
        return self.frequency_short if check_family(family) == "long" else self.frequency_long


def mode_frequencies(k1, k2):
    """Linear frequencies (long, short) of ``xi'' - 2 eta' + k1 xi = 0, eta'' + 2 xi' + k2 eta = 0``:
    the roots of ``w^4 - (k1 + k2 + 4) w^2 + k1 k2 = 0`` (``k1 k2 = 27 mu (1 - mu) / 4`` and
    ``k1 + k2 = -3`` at L4)."""
    s, p = k1 + k2 + 4.0, k1 * k2
    root = math.sqrt(s * s - 4.0 * p)
    big = (s + root) / 2.0
    return math.sqrt(p / big), math.sqrt(big)  # the smaller root from the product: accurate for tiny p


def slave_ratio(frequency, k1):
    """``a`` of the linear mode ``eta = a xi'`` at frequency w: ``a = (w^2 - k1) / (2 w^2)``.

    From the xi equation with ``xi = cos wt``: ``-w^2 + 2 a w^2 + k1 = 0``.
    """
    w2 = frequency * frequency
    return (w2 - k1) / (2.0 * w2)


def l4_linearization(mass_ratio):
    """Frequencies and mode shapes of the linearised motion about L4 (requires mu < Routh)."""
    mu = check_mass_ratio(mass_ratio, l4=True)
    rot, k1, k2 = principal_frame(mu, "tangential")
    w_long, w_short = mode_frequencies(k1, k2)
    shapes = []
    for w in (w_long, w_short):
        # xi = cos wt, eta = a xi'
        pos = rot @ np.array([1.0, slave_ratio(w, k1) * 1j * w])
        shapes.append(np.concatenate([pos, 1j * w * pos]))
    return LinearModes(w_long, w_short, shapes[0], shapes[1])


def linear_orbit_state(mass_ratio, family, amplitude, phase=0.0):
    """Synodic state of the linear L4 orbit at a phase.

    Parameters
    ----------
    mass_ratio : float
    family : {'long', 'short'}
    amplitude : float
        Amplitude of the tangential principal-axis coordinate (nondimensional length).
    phase : float
        ``omega t`` in radians; phase 0 is the maximum of the tangential coordinate.
    """
    modes = l4_linearization(mass_ratio)
    shape = modes.shape_long if check_family(family) == "long" else modes.shape_short
    amp = check_number("amplitude", amplitude, low=0.0)
    phase = check_finite("phase", phase)
    return l4_state(mass_ratio) + amp * np.real(np.multiply.outer(np.exp(1j * phase), shape))
