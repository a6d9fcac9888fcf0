"""Periodic orbits with a reversing symmetry of the CR3BP: the xz-plane or the x-axis.

Frame and units as in :mod:`orbits.model.spatial` (synodic barycentric, nondimensional).

The two reversing symmetries (with time reversal, see
:func:`orbits.periodic.symmetric.image_distance`)::

    xz-plane: G (x, y, z, vx, vy, vz) = (x, -y, z, -vx, vy, -vz),   t -> -t
    x-axis:   G (x, y, z, vx, vy, vz) = (x, -y, -z, -vx, vy, vz),   t -> -t

map solutions to solutions: ``G X(-t)`` solves the equations when ``X(t)`` does (Omega is even in
y and in z; the Coriolis terms change sign with both y and t).  An orbit with ``X(0)`` in the
fixed set ``Fix(G) = {G X = X}`` therefore satisfies ``X(-t) = G X(t)``; if it meets ``Fix(G)``
again at ``t = T/2`` it is periodic of period T (``X(T/2 + t) = G X(T/2 - t) = X(t - T/2)``).
Hence half-period shooting: the three components that vanish on ``Fix(G)``
(:data:`REVERSING_COMPONENTS`: y, vx, vz for the xz-plane; y, z, vx for the x-axis) vanish at
t = 0 and at t = T/2.  With the unknowns ``(X0, T)`` (7) these are six rows (three on X0, three
on X(T/2)); a pseudo-arclength or Jacobi row makes the system square.  No phase condition is
needed: ``Fix(G)`` fixes the phase (up to the choice of the two crossings).

The members are full :class:`~orbits.periodic.spatial.SpatialOrbit` results: the monodromy and
the closure come from one integration over the full period once the half-period equations are
solved (the stability indices then need no reversibility identity).
"""

import numpy as np

from .. import integrate
from ..model import spatial
from ..plumbing.errors import InputError

#: The components of a 6-state that vanish on the fixed set of each reversing symmetry.
REVERSING_COMPONENTS = {"xz-plane": (1, 3, 5), "x-axis": (1, 2, 3)}


def check_reversing(symmetry):
    """``symmetry`` if it names a reversing symmetry, else InputError."""
    if symmetry not in REVERSING_COMPONENTS:
        raise InputError(f"symmetry must be one of {sorted(REVERSING_COMPONENTS)}, got "
                         f"{symmetry!r}")
    return symmetry


def shoot(x0, t, mu, symmetry, rtol, atol):
    """Residual (6,) and Jacobian (6, 7) of the half-period reversibility equations:
    ``X0[c] = 0`` and ``X(T/2)[c] = 0`` for the components c of ``symmetry``."""
    c = list(REVERSING_COMPONENTS[symmetry])
    run = integrate.propagate_stm(x0, 0.5 * t, mu, rtol=rtol, atol=atol)
    jac = np.zeros((6, 7))
    jac[range(3), c] = 1.0
    jac[3:, :6] = run.stm[c]
    jac[3:, 6] = 0.5 * spatial.acceleration(run.state, mu)[c]
    return np.concatenate([x0[c], run.state[c]]), jac


def system_matrix(orbit, symmetry):
    """The 6x7 Jacobian of :func:`shoot` at a corrected orbit: its null vector is the tangent of
    the family of ``symmetry``-symmetric orbits in (X0, T)."""
    return shoot(orbit.state, orbit.period, orbit.mass_ratio, symmetry, 1e-13, 1e-13)[1]


def crossing_guess(state, period, mass_ratio, symmetry, samples=800):
    """The sample of an orbit nearest to ``Fix(G)`` (smallest norm of the vanishing components),
    with those components set to zero: the initial guess of a reversible correction."""
    check_reversing(symmetry)
    times = np.linspace(0.0, period, samples, endpoint=False)
    traj = np.asarray(integrate.propagate(np.asarray(state, dtype=float), period, mass_ratio,
                                          times=times).trajectory)
    c = list(REVERSING_COMPONENTS[symmetry])
    k = int(np.argmin(np.linalg.norm(traj[:, c], axis=1)))
    guess = traj[k].copy()
    guess[c] = 0.0
    return guess


def fixed_set_distance(state, symmetry):
    """Norm of the components of ``state`` that vanish on ``Fix(G)``."""
    return float(np.linalg.norm(np.asarray(state, dtype=float)[
        list(REVERSING_COMPONENTS[check_reversing(symmetry)])]))
