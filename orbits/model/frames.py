"""Synodic (rotating) and inertial frames of the CR3BP, for states, trajectories and STMs.

Frames (nondimensional units throughout; convert units with :mod:`orbits.model.units`)
------------------------------------------------------------------------------
*Synodic*: barycentric, rotating with the primaries at unit angular velocity about ``z``; the
primaries rest at ``(-mu, 0, 0)`` and ``(1 - mu, 0, 0)``; velocities are relative to the
rotating axes (the package's frame everywhere else).

*Inertial*: non-rotating axes with the same ``z`` axis.  At nondimensional time ``t`` the
synodic ``x`` axis makes the angle ``theta(t) = theta0 + t`` with the inertial ``x`` axis;
``theta0`` is the epoch angle of the primaries (the inertial direction of the line from the
larger to the smaller primary at ``t = 0``).  Its origin is the barycentre or the centre of
either primary (``origin``):

* ``'barycentre'`` (or ``'barycenter'``): the primaries move on circles,
  ``-mu (cos theta, sin theta)`` and ``(1 - mu)(cos theta, sin theta)``;
* ``'primary'`` or ``'secondary'``: positions and velocities relative to that body's centre
  (its own motion subtracted), still on non-rotating axes.

With ``R(theta)`` the rotation by ``theta`` about ``z`` and ``w = (0, 0, 1)`` the synodic
angular velocity, a synodic state ``(r, v)`` maps to

    r_in = R(theta) (r - r_c),    v_in = R(theta) (v + w x (r - r_c)),

``r_c`` the origin's synodic position (a primary rests in the synodic frame).  This is linear:
``s_in = M(t) (s - s_c)`` with the state rotation ``M = [[R, 0], [R W, R]]``, ``W`` the matrix of
``w x``.  So a state transition matrix transforms as

    Phi_in(t, t0) = M(t) Phi_syn(t, t0) M(t0)^-1,

for every origin (the origin's motion is a known function of time, independent of the initial
state).  Planar states are ``(x, y, vx, vy)``, spatial ``(x, y, z, vx, vy, vz)``.
"""

import numpy as np

from ..plumbing.checks import check_any_states, check_finite, check_number
from ..plumbing.errors import InputError

ORIGINS = ("barycentre", "primary", "secondary")


def _origin_offset(origin, mass_ratio, dim):
    """Synodic position of the origin (zeros for the barycentre)."""
    key = "barycentre" if origin == "barycenter" else origin
    if key not in ORIGINS:
        raise InputError(f"origin must be one of {', '.join(ORIGINS)}, got {origin!r}")
    offset = np.zeros(2 * dim)
    if key == "barycentre" and mass_ratio is not None:
        raise InputError("mass_ratio is not used with origin='barycentre' (the barycentre is the "
                         "origin of both frames); give it only with origin='primary' or "
                         "'secondary'")
    if key != "barycentre":
        if mass_ratio is None:
            raise InputError(f"origin={origin!r} needs mass_ratio (the primaries' positions "
                             f"depend on it)")
        from .cr3bp import check_mass_ratio
        mu = check_mass_ratio(mass_ratio)
        offset[0] = -mu if key == "primary" else 1.0 - mu
    return offset


def _angles(time, theta0, shape):
    """theta0 + t broadcast to the states' leading shape."""
    t = check_finite("time", time)
    theta = t + check_number("theta0", theta0)
    try:
        return np.broadcast_to(theta, shape)
    except ValueError:
        raise InputError(f"time must broadcast against the states' leading shape {shape}, got "
                         f"shape {t.shape}") from None


def state_rotation(time, theta0=0.0, dimension=4):
    """The state rotation ``M(t)`` with ``s_inertial = M(t) s_synodic`` (barycentric).

    Parameters
    ----------
    time : float or array_like
        Nondimensional time(s) ``t``; the synodic x axis is at ``theta0 + t``.
    theta0 : float
        Epoch angle of the primaries (rad).
    dimension : {4, 6}
        Planar or spatial states.

    Returns
    -------
    ndarray (..., dimension, dimension)
    """
    if dimension not in (4, 6):
        raise InputError(f"dimension must be 4 (planar) or 6 (spatial), got {dimension!r}")
    return _matrix(check_finite("time", time) + check_number("theta0", theta0), dimension)


def _matrix(theta, n, inverse=False):
    """M(theta) = [[R, 0], [R W, R]], or its inverse [[R^T, 0], [-W R^T, R^T]] (W and R
    commute), for angles of any shape."""
    dim = n // 2
    c, s = np.cos(theta), np.sin(theta)
    if inverse:
        s = -s
    m = np.zeros(np.shape(theta) + (n, n))
    for off in (0, dim):  # R on the position and velocity blocks
        m[..., off, off], m[..., off, off + 1] = c, -s
        m[..., off + 1, off], m[..., off + 1, off + 1] = s, c
        if dim == 3:
            m[..., off + 2, off + 2] = 1.0
    # R W (forward) or -W R^T (inverse): W maps (x, y) to (-y, x)
    sign = -1.0 if inverse else 1.0
    m[..., dim, 0], m[..., dim, 1] = -sign * s, -sign * c
    m[..., dim + 1, 0], m[..., dim + 1, 1] = sign * c, -sign * s
    return m


def _rotate(s, theta, forward):
    """Apply M(theta) (forward) or M(theta)^-1 to states with the last axis (4|6)."""
    dim = s.shape[-1] // 2
    c, sn = np.cos(theta), np.sin(theta)
    out = s.copy()
    x, y, vx, vy = s[..., 0], s[..., 1], s[..., dim], s[..., dim + 1]
    if forward:  # r_in = R r, v_in = R (v + w x r)
        out[..., 0], out[..., 1] = c * x - sn * y, sn * x + c * y
        wx, wy = vx - y, vy + x
        out[..., dim], out[..., dim + 1] = c * wx - sn * wy, sn * wx + c * wy
    else:  # r = R^T r_in, v = R^T v_in - w x r
        rx, ry = c * x + sn * y, -sn * x + c * y
        out[..., 0], out[..., 1] = rx, ry
        out[..., dim] = c * vx + sn * vy + ry
        out[..., dim + 1] = -sn * vx + c * vy - rx
    return out


def synodic_to_inertial(state, time, theta0=0.0, origin="barycentre", mass_ratio=None):
    """Synodic states to an inertial frame (module docstring).

    Parameters
    ----------
    state : array_like (..., 4) or (..., 6)
        Synodic barycentric states (one state, or a trajectory ``(m, 4|6)``).
    time : float or array_like
        Nondimensional time of each state (broadcast against ``state.shape[:-1]``, e.g. the
        ``(m,)`` sample times of a trajectory).
    theta0 : float
        Epoch angle of the primaries (rad): the synodic x axis is at ``theta0 + t``.
    origin : {'barycentre', 'primary', 'secondary'}
        Origin of the inertial frame.
    mass_ratio : float, optional
        mu; required when the origin is a primary, refused with the barycentre (unused).

    Returns
    -------
    ndarray, same shape as ``state``
    """
    s = check_any_states(state)
    offset = _origin_offset(origin, mass_ratio, s.shape[-1] // 2)
    return _rotate(s - offset, _angles(time, theta0, s.shape[:-1]), True)


def inertial_to_synodic(state, time, theta0=0.0, origin="barycentre", mass_ratio=None):
    """Inertial states (frame and origin as in :func:`synodic_to_inertial`) to synodic
    barycentric states; the exact inverse of :func:`synodic_to_inertial`."""
    s = check_any_states(state)
    offset = _origin_offset(origin, mass_ratio, s.shape[-1] // 2)
    return _rotate(s, _angles(time, theta0, s.shape[:-1]), False) + offset


def _stms(stm):
    p = check_finite("stm", stm)
    if p.ndim < 2 or p.shape[-1] != p.shape[-2] or p.shape[-1] not in (4, 6):
        raise InputError(f"stm must have shape (..., 4, 4) or (..., 6, 6), got shape {p.shape}")
    return p


def _stm_transform(stm, time, theta0, time0, forward):
    p = _stms(stm)
    n, lead = p.shape[-1], p.shape[:-2]
    theta, theta_0 = _angles(time, theta0, lead), _angles(time0, theta0, lead)
    return _matrix(theta, n, not forward) @ p @ _matrix(theta_0, n, forward)


def stm_synodic_to_inertial(stm, time, theta0=0.0, time0=0.0):
    """Transform state transition matrices from the synodic to an inertial frame.

    ``Phi_in(t, t0) = M(t) Phi_syn(t, t0) M(t0)^-1`` with the state rotation ``M`` of
    :func:`state_rotation`; the same for every origin (module docstring).

    Parameters
    ----------
    stm : array_like (..., 4, 4) or (..., 6, 6)
        ``d state(t) / d state(t0)`` in the synodic frame (e.g. ``stm_trajectory`` of
        :func:`orbits.propagate_stm`, with ``time`` its sample times).
    time, time0 : float or array_like
        Final and initial nondimensional times (broadcast against ``stm.shape[:-2]``).
    theta0 : float
        Epoch angle of the primaries (rad), at time 0.
    """
    return _stm_transform(stm, time, theta0, time0, True)


def stm_inertial_to_synodic(stm, time, theta0=0.0, time0=0.0):
    """Inverse of :func:`stm_synodic_to_inertial`:
    ``Phi_syn(t, t0) = M(t)^-1 Phi_in(t, t0) M(t0)``."""
    return _stm_transform(stm, time, theta0, time0, False)
