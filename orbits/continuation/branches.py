"""Branch switching: the family emanating from a located branch point, followed by the one
loop (:func:`.follow.follow_spatial_family`) from its first member (:mod:`.bifurcation`)."""

import numpy as np

from ..periodic.symmetric import mirror_orbit
from ..plumbing.errors import InputError
from . import arclength
from . import bifurcation as bif
from .follow import follow_spatial_family


def switch_branch(fam, which=0, step=0.02, side=1, **options):
    """Follow the family emanating from a located branch point of ``fam``.

    Parameters
    ----------
    fam : Family
    which : int
        Position in ``fam.bifurcations`` (must be a 'branch point').
    step : float
        First step along the new direction and largest step of the branch.
    side : {1, -1}
        Which of the two directions to take: 1 along the branch direction whose state
        component of largest magnitude is positive (:func:`.bifurcation.branch_direction`).
    **options
        Passed to :func:`follow_spatial_family` (count, stop_at, ...); the branch is followed
        with the general corrector.

    Returns
    -------
    Family
        Its ``parameters`` record the branch point.
    """
    if not fam.bifurcations or not 0 <= which < len(fam.bifurcations):
        raise InputError(f"which must index one of the {len(fam.bifurcations)} bifurcations of "
                         f"the {fam.family} family, got {which!r}")
    b = fam.bifurcations[which]
    if b.q != 1:
        raise InputError(f"which must select a branch point (multiplier +1), got a {b.kind}")
    options.setdefault("family", f"branch of {fam.family} at C = {b.member.jacobi_constant:.9g}")
    options.setdefault("parent", fam.family)
    return branch_from(b.orbit, b.tangent, step, side, **options)


def branch_from(orbit, family_tangent, step=0.02, side=1, **options):
    """Follow the family emanating at the branch point ``orbit`` (a corrected
    :class:`~orbits.periodic.PeriodicOrbit`) of a family whose tangent there is
    ``family_tangent`` (7,); see :func:`switch_branch`.  ``options['parent']`` names the
    family of ``orbit`` (default 'parent'); unless ``options['known']`` is given, the branch
    point and its mirror image (about L5) are the known orbits of 'reached_family'."""
    parent = options.pop("parent", "parent")
    options.setdefault("known", {
        f"the {parent} family of L4 (at the branch point the branch left)":
            [(orbit.state, orbit.period)],
        f"the {parent} family of L5 (the mirror image of L4's, at its branch point)":
            [mirror_orbit(orbit.state, orbit.period)]})
    if side not in (1, -1):
        raise InputError(f"side must be 1 or -1, got {side!r}")
    direction, quality = bif.branch_direction(orbit, np.asarray(family_tangent, dtype=float))
    direction = side * direction
    settings = arclength.CorrectorSettings(options.get("tol", 1e-11), options.get("max_iterations", 10),
                                     options.get("rtol", 1e-13), options.get("atol", 1e-13),
                                     False)
    first = bif.first_member(orbit, direction, step, settings)
    tau = arclength.tangent(first, False, direction)
    label = options.pop("family", "branch")
    result = follow_spatial_family(orbit.mass_ratio, label, None, None, step=step,
                                   symmetric=False, start=(first, tau), **options)
    result.parameters.update(branch_point_state=[float(v) for v in orbit.state],
                             branch_point_period=orbit.period,
                             branch_point_jacobi=orbit.jacobi_constant, side=side,
                             null_space_ratio=quality)
    return result
