"""Bifurcations along a family: branch switching and the kind of a +1 crossing (the critical
values and the step check are in :mod:`.events`; the tangent, the corrector step and the
locator in :mod:`.arclength`).

Critical values
---------------
A nontrivial pair of the 6x6 monodromy with stability index ``nu`` (see
:mod:`orbits.periodic.spatial_stability`) meets the unit circle at ``exp(+-2 pi i p / q)`` where
``nu = cos(2 pi p / q)``: ``q = 1`` (``nu = +1``, a branch point: a family of the same period
emanates), ``q = 2`` (``nu = -1``, period doubling), ``q >= 3`` (q-fold orbits bifurcate).  A
crossing between two members is located by :func:`.arclength.locate` on the pseudo-arclength
until the bracket is below 1e-10.

Branch switching
----------------
At a branch point the Jacobian of the general periodicity system, bordered by the phase row,
``G = [[M - I, f], [f^T / |f|, 0]]`` (7x7; the Jacobi integral takes one rank away) has a
two-dimensional null space: the family's tangent and the direction of the emanating family.
The new direction is the null-space vector orthogonal to the family's tangent (the null vector
of (M - I) restricted to the complement of the flow and of the family).  The first member of
the branch is predicted along it and corrected with the general (non-symmetric) corrector.
"""

import dataclasses

import numpy as np

from ..periodic.reversible import fixed_set_distance
from ..periodic.symmetric import image_distance, symmetry_error
from ..plumbing.errors import NumericalFailure
from .arclength import corrector_step, system_matrix

#: A first branch member closer than this (relative half-period error) to z-symmetric has
#: fallen back onto the z-symmetric family it left.
SYMMETRY_REACHED = 1e-8


def branch_direction(orbit, family_tangent):
    """Unit direction of the emanating family at a branch point: the vector of the
    two-dimensional (near-)null space of the general system matrix orthogonal to
    ``family_tangent``, with its smallest singular value ratio (the null-space quality).

    Its sign does not come from the SVD (whose signs are arbitrary and flip with rounding):
    the state component of largest magnitude is positive, so a ``side`` names the same half
    of the branch from run to run."""
    mat = system_matrix(orbit, symmetric=False)
    _, sv, vt = np.linalg.svd(mat)
    span = vt[-2:]
    t = span.T @ (span @ family_tangent)  # the family tangent projected on the span
    t = t / np.linalg.norm(t)
    v = span[0] - (span[0] @ t) * t
    if np.linalg.norm(v) < 1e-3:
        v = span[1] - (span[1] @ t) * t
    k = int(np.argmax(np.abs(v[:-1])))
    v = v if v[k] > 0.0 else -v
    return v / np.linalg.norm(v), float(sv[-2] / sv[0])


def first_branch_member(orbit, direction, ds, settings):
    """Predict ``z + ds v`` and correct with the general corrector along ``v``."""
    return corrector_step(orbit, direction, ds, dataclasses.replace(settings, symmetric=False))


def reversible_kind(orbit, tau, symmetry):
    """'pitchfork (G)' when the new direction at a +1 crossing of a G-symmetric family leaves
    the fixed set of G (a symmetry-breaking pitchfork: the branch and its G-image emanate),
    'branch point (G-symmetric)' when it keeps the symmetry."""
    direction = branch_direction(orbit, tau)[0][:6]
    leaves = fixed_set_distance(direction, symmetry) > 0.5 * np.linalg.norm(direction)
    return f"pitchfork ({symmetry})" if leaves else f"branch point ({symmetry}-symmetric)"


def first_member(orbit, direction, step, settings):
    """The first member of a branch: the step along ``direction`` halved (to 1/64) until the
    corrector converges onto an orbit that is not z-symmetric when the parent family is."""
    ds, cause = step, None
    for _ in range(7):
        try:
            first = first_branch_member(orbit, direction, ds, settings)
            if not fell_back(orbit, first):
                return first
            cause = "the corrector fell back onto the symmetric family"
        except NumericalFailure as exc:
            cause = str(exc)
        ds *= 0.5
    raise NumericalFailure(f"no first member of the branch down to the step {2 * ds:.3g}: "
                           f"{cause}", step=2 * ds)


def fell_back(parent, first):
    """A first branch member as symmetric as its (symmetric) parent family's."""
    if parent.shooting in ("xz-plane", "x-axis"):
        return image_distance(first.state, first.period, first.mass_ratio,
                              parent.shooting).distance < SYMMETRY_REACHED
    return parent.shooting == "z" and symmetry_error(first.state, first.period,
                                                     first.mass_ratio) < SYMMETRY_REACHED
