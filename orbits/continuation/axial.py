"""The axial family of L4 and the families of reversible (xz-plane or x-axis symmetric) orbits.

The axial family of L4
----------------------
Reached by branch switching: the vertical family of L4 (V4) is followed from its series orbit
to its first branch point (a nontrivial multiplier pair through +1; Earth-Moon: z amplitude
0.88107, C = 1.940149, T = 6.296598), and the family that emanates there along the new null
vector of ``M - I`` (:func:`.branches.switch_branch`) is the axial family.  It is the
only family through that point other than V4 (the null space of the bordered periodicity
Jacobian is two-dimensional there: V4's tangent and one new direction).

Symmetry of its members: none of the CR3BP's own.  V4's members have ``z -> -z`` with a
half-period shift; the axial family breaks it, and ``z -> -z`` maps its ``side=1`` half onto its
``side=-1`` half (the two sides of the branch point, as the northern and southern halves of a
collinear point's axial family are images of each other).  The reflection in the xz-plane
with time reversal maps it onto the axial family of L5.  No member is symmetric about the
x-axis (rotation by pi with time reversal), the symmetry of the axial families A1-A3 of the
collinear points: at L4 that symmetry and the xz-plane reflection both map L4 to L5, so no
family about L4 can keep them, and the L4 axial family is defined by its connection, not by a
symmetry.

Where it ends (Earth-Moon, ``data/paper-notes.md``): after 375 members it reaches the L1 halo
family (its near-rectilinear part near the Moon) at a symmetry-breaking pitchfork (C =
2.9470096, T = 2.1308129), which the continuation locates on the halo family to 1e-10 in
arclength (:func:`.reach.locate_pitchfork`) and reports as a 'pitchfork (xz-plane)'
bifurcation and the 'reached_family' stop.  Continued through the pitchfork (``reach_family=
False``) the family runs on as its own xz-mirror image back to the branch point of V5.

The family at the pitchfork is the L1 halo family: followed with
:func:`follow_reversible_family` (decreasing T) it reaches the plane at the L1 Lyapunov orbit
whose out-of-plane pair is at +1 (C = 3.1743520, T = 2.7429941, x0 = 0.8233909, in-plane
index 1180.6), where the halo family branches off the Lyapunov family; checked independently
in ``tests/test_halo.py`` (closure, xz-symmetry, winding about L1, the out-of-plane index 1
from the variational equation).  The other way (increasing T) it passes close to the Moon and
over it (z up to 0.995) and reaches the plane at a planar orbit around both primaries and L1
(C = -1.0161195, x0 = -0.8457863), again with its out-of-plane pair at +1.

Reversible families
-------------------
:func:`follow_reversible_family` follows the family of G-symmetric orbits (G the xz-plane or the
x-axis reflection with time reversal) through a given orbit, e.g. the halo family through the
pitchfork, with the half-period shooting of :mod:`orbits.periodic.reversible` and the same
stability, bifurcation location and stops as :func:`.follow.follow_spatial_family`
(+1 crossings are classified as 'pitchfork (G)' or 'branch point (G-symmetric)'), and stops
where the family reaches the plane ('reached_family', :func:`.reach.plane_stop`: the planar
orbit where the out-of-plane index is +1, located on the planar family and named by the
points it winds around).
"""

import numbers

import numpy as np

from ..periodic.reversible import check_reversing, crossing_guess
from ..periodic.correction import correct_orbit
from ..plumbing import checks
from ..plumbing.errors import InputError, NumericalFailure
from . import arclength
from .branches import switch_branch
from .follow import follow_spatial_family
from .seed import vertical_seed

#: Defaults of the vertical family run that finds the branch point (as ``orbits data``).
VERTICAL_SEED_AMPLITUDE = 0.05
VERTICAL_STEP = 0.05
VERTICAL_COUNT = 120


def follow_axial_family(mass_ratio, count=700, step=0.02, side=1, progress=None,
                        vertical_step=VERTICAL_STEP, vertical_count=VERTICAL_COUNT, **options):
    """Follow the axial family of L4 from the first branch point of the vertical family.

    Parameters
    ----------
    mass_ratio : float
        0 < mu < Routh's value.
    count : int
        Maximum number of members of the axial family.
    step : float
        First step from the branch point and largest step (pseudo-arclength in (X0, T)).
    side : {1, -1}
        Which half (the two are images of each other under z -> -z).
    progress : callable, optional
        Called with each new member of the axial family.
    vertical_step, vertical_count : float, int
        Step and largest member count of the vertical family run up to its branch point.
    **options
        Passed to :func:`.follow.follow_spatial_family` (max_resonance_order, stop_at,
        reach_family=False to continue through the pitchfork, ...).

    Returns
    -------
    Family
        Labelled 'axial'; its ``parameters`` record the branch point, its ``bifurcations`` the
        crossings along it and, at a 'reached_family' stop on a reversible family, the
        'pitchfork (xz-plane)' or 'pitchfork (x-axis)' row.

    Raises
    ------
    NumericalFailure
        The vertical family has no branch point within ``vertical_count`` members.
    """
    # checked before the vertical family's run, not after it
    checks.check_integer("count", count, low=1)
    checks.check_positive("step", step)
    if (isinstance(side, (bool, np.bool_)) or not isinstance(side, numbers.Real)
            or side not in (1, -1)):  # True == 1 to Python, not to a user
        raise InputError(f"side must be 1 or -1, got {checks.shown(side)}")
    vertical_step = checks.check_positive("vertical_step", vertical_step)
    vertical_count = checks.check_integer("vertical_count", vertical_count, low=1)
    state, period = vertical_seed(mass_ratio, VERTICAL_SEED_AMPLITUDE)
    vertical = follow_spatial_family(
        mass_ratio, "vertical", state, period, count=vertical_count, step=vertical_step,
        stop_at=("bifurcation",), max_resonance_order=options.get("max_resonance_order", 4))
    points = [k for k, b in enumerate(vertical.bifurcations) if b.q == 1]
    if not points:
        raise NumericalFailure(f"the vertical family has no branch point in "
                               f"{len(vertical.members)} members ({vertical.stop_kind}: "
                               f"{vertical.stop_reason})")
    return switch_branch(vertical, points[0], step=step, side=side, count=count,
                         family="axial", progress=progress, **options)


def follow_reversible_family(state, period, mass_ratio, symmetry, count=60, step=0.02,
                             direction=1, family=None, **options):
    """Follow the family of orbits with a reversing symmetry through an orbit.

    Parameters
    ----------
    state, period : array_like (6,), float
        A periodic orbit of the family, or one near it (it is moved onto the symmetry's fixed
        set, :func:`orbits.periodic.reversible.crossing_guess`, and corrected at its Jacobi
        constant).
    mass_ratio : float
    symmetry : {'xz-plane', 'x-axis'}
    count, step : int, float
        As in :func:`.follow.follow_spatial_family`.
    direction : {1, -1}
        Which way along the family (1: the tangent with a positive period component).
    family : str, optional
        Label (default 'symmetric about the SYMMETRY').
    **options
        Passed to :func:`.follow.follow_spatial_family`; ``reach_family`` (default
        True) ends the family where it crosses the plane (z = 0), at a planar orbit whose
        out-of-plane multipliers are at +1 ('reached_family', :func:`.reach.plane_stop`).

    Returns
    -------
    Family
    """
    check_reversing(symmetry)
    checks.check_positive("period", period)
    if direction not in (1, -1):
        raise InputError(f"direction must be 1 or -1, got {direction!r}")
    guess = crossing_guess(state, period, mass_ratio, symmetry)
    orbit = correct_orbit(guess, period, mass_ratio, symmetry=symmetry,
                          tol=options.get("tol", 1e-11))
    tau = arclength.tangent(orbit, symmetry)
    tau = tau if direction * tau[6] >= 0.0 else -tau
    label = family or f"symmetric about the {symmetry}"
    options.setdefault("reach_family", True)
    result = follow_spatial_family(mass_ratio, label, None, None, count=count, step=step,
                                   symmetric=symmetry, start=(orbit, tau), **options)
    result.parameters.update(start_state=[float(v) for v in np.asarray(orbit.state)],
                             start_period=orbit.period, direction=direction)
    return result
