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
t = 0 and at t = T/2.  X0 is kept on ``Fix(G)``, so the rows are the three components of
X(T/2) in the unknowns (the other three of X0, and T); a pseudo-arclength or Jacobi row makes
the system square.  No phase condition is needed: ``Fix(G)`` fixes the phase (up to the choice
of the two crossings).

The corrections are :func:`orbits.periodic.correct_orbit` with ``symmetry='xz-plane'`` or
``'x-axis'`` (:mod:`.shooting`): the monodromy and the closure come from one integration over
the full period once the half-period equations are solved.
"""

import numpy as np

from .. import integrate
from ..model.problem import CR3BP
from ..plumbing.errors import InputError
from .shooting import reversing_components, shoot

_SPATIAL = CR3BP(0.0, 3)
#: The components of a 6-state that vanish on the fixed set of each reversing symmetry.
REVERSING_COMPONENTS = {name: tuple(int(k) for k in reversing_components(_SPATIAL, name))
                        for name, s in _SPATIAL.symmetries.items() if s.reverses_time}


def check_reversing(symmetry):
    """``symmetry`` if it names a reversing symmetry, else InputError."""
    if symmetry not in REVERSING_COMPONENTS:
        raise InputError(f"symmetry must be one of {sorted(REVERSING_COMPONENTS)}, got "
                         f"{symmetry!r}")
    return symmetry


def system_matrix(orbit, symmetry):
    """The 6x7 Jacobian of the half-period reversibility equations at a corrected orbit: its
    null vector is the tangent of the family of ``symmetry``-symmetric orbits in (X0, T)."""
    model = orbit.model
    c = reversing_components(model, symmetry)
    on_fixed_set = np.zeros((len(c), model.size + 1))
    on_fixed_set[np.arange(len(c)), c] = 1.0  # X0[c] = 0
    return np.vstack([on_fixed_set,
                      shoot(model, symmetry, orbit.state, orbit.period, 1e-13, 1e-13)[1]])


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
