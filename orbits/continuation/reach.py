"""'reached_family': a branch arriving on another family of periodic orbits.

A branch followed from a branch point can meet another family only where that family has a
branch point itself, and a family of orbits with a symmetry G (one of the CR3BP's symmetries,
:func:`orbits.periodic.symmetric.image_distance`) is met where the branch passes through a
G-symmetric orbit.  Along the branch the defect ``X(t*) - G X(0)`` (X(t*) the point of the
orbit nearest to ``G X(0)``) changes sign there, as in a pitchfork: the two halves of the branch
on either side are images of each other under G.  A sign change of a defect between two members,
both within :data:`REACH_DISTANCE` of symmetric, is located by bisection on the arclength (as a
bifurcation) and the located orbit, symmetric to :data:`SYMMETRIC_TOLERANCE`, is named (the
location is limited by the corrector near the crossing, see :data:`MATCH_TOLERANCE`):

* 'z' with ``max |z| <`` :data:`PLANAR_Z`: a planar family (z = 0);
* 'z' otherwise: a z-symmetric family (``S X(t + T/2) = X(t)``), the vertical family of L4 or
  of L5 (its mirror image) when it matches, up to a phase shift and within
  :data:`MATCH_TOLERANCE`, one of the ``known`` orbits (e.g. the branch point the branch left
  and its mirror image);
* 'xz-plane' / 'x-axis': a family of orbits symmetric about the xz-plane / the x-axis (with
  time reversal), which join the L4 and L5 regions (the Earth-Moon axial family reaches the L1
  halo family at a pitchfork).

A family of reversible orbits (:func:`.axial.follow_reversible_family`) reaches the plane
where its out-of-plane component on the fixed set changes sign (:func:`plane_stop`): the
crossing is located on the family, then the branch point on the planar family
(:func:`planar_branch_point`), named by the points of the x-axis it winds around
(:func:`planar_name`).
"""

import numpy as np

from ..model import cr3bp
from .. import integrate
from ..periodic.symmetric import PHASE_SAMPLES, image_distance, orbit_distance

#: The symmetries watched along a branch.
REACH_SYMMETRIES = ("z", "xz-plane", "x-axis")
#: Both members of a sign change must be this close (relative) to symmetric.
REACH_DISTANCE = 0.05
#: The located orbit must be this close to symmetric (relative distance), else no stop.
SYMMETRIC_TOLERANCE = 1e-6
#: A located orbit matches a known orbit below this :attr:`OrbitMatch.error`.  Near the
#: crossing the branch and the symmetric family lie close together and the corrector's trial
#: orbits converge onto either, so the located orbit is a member of the symmetric family near
#: (not at) the crossing: measured 6.8e-6 from the vertical family's branch point (Earth-Moon,
#: ``tests/test_spatial_reach.py``), symmetric to 7e-8.
MATCH_TOLERANCE = 1e-4
#: A member with ``max |z|`` below this lies in the plane.
PLANAR_Z = 1e-6
#: Members of a branch before the checks start.
REACH_GRACE = 3

_NAMES = {"xz-plane": "a family of orbits symmetric about the xz-plane (y -> -y with time "
                      "reversal), joining the L4 and L5 regions (Earth-Moon: the L1 halo "
                      "family, which reaches the plane at the L1 Lyapunov orbit where it "
                      "branches off, tests/test_halo.py)",
          "x-axis": "a family of orbits symmetric about the x-axis (rotation by pi with time "
                    "reversal), joining the L4 and L5 regions"}


def defects(orbit):
    """{symmetry: OrbitMatch} of an orbit against its images under :data:`REACH_SYMMETRIES`
    (one sampled propagation)."""
    times = np.linspace(0.0, orbit.period, PHASE_SAMPLES, endpoint=False)
    traj = integrate.propagate(orbit.state, orbit.period, orbit.mass_ratio,
                               times=times).trajectory
    return {g: image_distance(orbit.state, orbit.period, orbit.mass_ratio, g, trajectory=traj)
            for g in REACH_SYMMETRIES}


def sign_changes(old, new):
    """Symmetries whose defect flips between two members both near symmetric."""
    return [g for g in REACH_SYMMETRIES
            if max(old[g].distance, new[g].distance) < REACH_DISTANCE
            and float(old[g].defect @ new[g].defect) < 0.0]


def name(orbit, symmetry, z_amplitude, known):
    """(label, matched known label or None, match error) of a located symmetric orbit."""
    if symmetry != "z":
        return _NAMES[symmetry], None, float("nan")
    if z_amplitude < PLANAR_Z:
        return "a planar family (z = 0)", None, float("nan")
    best = (None, float("inf"))
    for label, orbits in (known or {}).items():
        for state, period in orbits:
            err = orbit_distance(orbit.state, orbit.period, state, period,
                                 orbit.mass_ratio).error
            if err < best[1]:
                best = (label, err)
    if best[1] < MATCH_TOLERANCE:
        return best[0], best[0], best[1]
    return "a z-symmetric (vertical-type) family", None, best[1]


#: Steps (pseudo-arclength in (X0, T)) along the symmetric family, each way from a reached
#: symmetric orbit, in search of its pitchfork, and their largest number.
PITCHFORK_STEP = 2e-3
PITCHFORK_STEPS = 15


def locate_pitchfork(orbit, symmetry, settings, index=None):
    """The symmetry-breaking pitchfork where a branch meets the family of ``symmetry``-symmetric
    orbits ('xz-plane' or 'x-axis'), near ``orbit``.

    A branch reaching a family of G-symmetric orbits meets it where a nontrivial index of that
    family passes through +1 (its pair of multipliers at 1 is the direction of the branch, which
    G maps to its own mirror image).  The symmetric family is regular there, unlike the branch
    (two families cross, so the branch's corrector is ill-conditioned and its trial orbits
    converge onto either family), so the crossing is located on the symmetric family: ``orbit``
    is corrected onto ``Fix(G)`` (:mod:`orbits.periodic.reversible`), the family is followed
    from it both ways in steps of :data:`PITCHFORK_STEP` until the index nearest 1 crosses 1,
    and the crossing is located by :func:`.bifurcation.locate` to 1e-10 in the symmetric
    family's arclength.  ``index(orbit) -> float``, if given, is the index watched (e.g. the
    in-plane index of a planar family, whose out-of-plane index may lie as near 1).

    Returns
    -------
    (PeriodicOrbit, bracket, tangent, component) or None
        The pitchfork orbit (corrected with the reversing symmetry), the final bracket, the
        symmetric family's tangent there (7,) and which index crossed; None if no crossing
        lies within :data:`PITCHFORK_STEPS` steps either way.
    """
    from ..periodic.reversible import crossing_guess
    from ..periodic.correction import correct_orbit
    from ..plumbing.errors import NumericalFailure
    from . import arclength

    mu = orbit.mass_ratio
    sym = arclength.CorrectorSettings(settings.tol, settings.max_iterations, settings.rtol,
                                settings.atol, symmetry)
    guess = crossing_guess(orbit.state, orbit.period, mu, symmetry)
    start = correct_orbit(guess, orbit.period, mu, symmetry=symmetry, tol=settings.tol,
                          rtol=settings.rtol, atol=settings.atol)
    if index is None:
        j = int(np.argmin(np.abs(start.stability.indices - 1.0)))

        def g(o):
            return float(o.stability.indices[j] - 1.0)
    else:
        def g(o):
            return float(index(o) - 1.0)
    tau0 = arclength.tangent(start, symmetry)
    for sign in (1.0, -1.0):
        o, tau = start, sign * tau0
        for _ in range(PITCHFORK_STEPS):
            try:
                new = arclength.corrector_step(o, tau, PITCHFORK_STEP, sym)
            except NumericalFailure:
                break
            if g(new) * g(o) <= 0.0:
                located, _, bracket = arclength.locate(
                    o, new, PITCHFORK_STEP, g,
                    lambda s, o=o, tau=tau: arclength.corrector_step(o, tau, s, sym))
                if index is not None:  # the component holding the watched index
                    j = int(np.argmin(np.abs(located.stability.indices - index(located))))
                return located, bracket, arclength.tangent(located, symmetry, tau), j
            if abs(g(new)) > abs(g(o)):
                break  # moving away from +1: the other way
            o, tau = new, arclength.tangent(new, symmetry, tau)
    return None


def planar_turning(orbit, new, tau, ds, settings):
    """The turning point of the Jacobi constant on the step ``orbit`` -> ``new`` of a planar
    family continued in 3-D (``dC/ds`` changes sign on it).

    Where the step passes through an orbit symmetric about the x-axis (the signed defect of
    :func:`image_distance` flips, both ends within :data:`REACH_DISTANCE`), the family meets its
    mirror image (the family of L5) at a pitchfork of a family of x-axis-symmetric orbits: the
    branch's corrector is ill-conditioned there, so the point is located on the symmetric
    family (:func:`locate_pitchfork`, watching the in-plane index; the out-of-plane one may lie
    as near 1).  Otherwise (a fold), ``dC/ds = 0`` is located on the step.

    Returns
    -------
    (located, s, bracket, fork, symmetric)
        The orbit, its arclength from ``orbit`` (interpolated for a pitchfork), the final
        bracket, ``(tangent, component)`` of the pitchfork (None for a fold) and the located
        orbit's relative distance from its mirror image.
    """
    from . import arclength

    mu = orbit.mass_ratio
    old_d, new_d = (image_distance(o.state, o.period, mu, "x-axis") for o in (orbit, new))
    if max(old_d.distance, new_d.distance) < REACH_DISTANCE and \
            float(old_d.defect @ new_d.defect) < 0.0:
        fork = locate_pitchfork(orbit if old_d.distance <= new_d.distance else new, "x-axis",
                                settings, index=lambda o: o.stability.in_plane_index)
        if fork is not None:
            located, bracket, fork_tangent, j = fork
            symmetric = image_distance(located.state, located.period, mu, "x-axis").distance
            if symmetric < SYMMETRIC_TOLERANCE:
                s = ds * old_d.distance / (old_d.distance + new_d.distance)
                return located, s, bracket, (fork_tangent, j), symmetric
    located, s, bracket = arclength.locate(
        orbit, new, ds, lambda o: arclength.jacobi_slope(o, arclength.tangent(o, settings.symmetric, tau)),
        lambda trial: arclength.corrector_step(orbit, tau, trial, settings))
    symmetric = image_distance(located.state, located.period, mu, "x-axis").distance
    return located, s, bracket, None, symmetric


# -- a family of reversible orbits reaching the plane -------------------------------------

#: The free component of ``Fix(G)`` that takes a G-symmetric orbit out of the plane: z for the
#: xz-plane (its fixed set has vz = 0), vz for the x-axis (z = 0).  A G-symmetric orbit with
#: it zero starts with z = vz = 0 and stays in the plane.
OUT_OF_PLANE_COMPONENT = {"xz-plane": 2, "x-axis": 5}


def planar_crossing(orbit, new, tau, ds, settings):
    """Where a family of ``settings.symmetric``-symmetric orbits crosses the plane on the step
    ``orbit`` -> ``new`` (the out-of-plane component of their states on ``Fix(G)``,
    :data:`OUT_OF_PLANE_COMPONENT`, changes sign).

    There it meets a planar family at a planar orbit whose out-of-plane pair of multipliers is
    at +1: the family and its image under z -> -z leave that orbit together (a pitchfork; e.g.
    the northern and southern halo families at a Lyapunov orbit).  The crossing is located by
    :func:`.bifurcation.locate` on the family's arclength to 1e-10, or as near as its corrector
    converges (two families of G-symmetric orbits cross there: the planar one and this one).

    Returns
    -------
    (located, s, bracket)
        The located orbit, its arclength from ``orbit`` and the final bracket.
    """
    from . import arclength

    k = OUT_OF_PLANE_COMPONENT[settings.symmetric]
    return arclength.locate(orbit, new, ds, lambda o: float(o.state[k]),
                      lambda trial: arclength.corrector_step(orbit, tau, trial, settings))


#: Secant updates (in x0 along the planar family) of :func:`planar_branch_point`, first step
#: and the tolerance on the out-of-plane index.
BRANCH_SECANT_ITERATIONS = 20
BRANCH_SECANT_STEP = 1e-6
BRANCH_INDEX_TOLERANCE = 1e-12


def out_of_plane_block_index(orbit):
    """``(M_zz + M_vzvz) / 2`` of a planar orbit's monodromy: the out-of-plane pair decouples
    from the in-plane one (z = vz = 0 along the orbit), so this is its stability index without
    the trace formula (whose rounding grows with the in-plane multipliers)."""
    return 0.5 * float(orbit.monodromy[2, 2] + orbit.monodromy[5, 5])


def planar_branch_point(orbit, settings):
    """The orbit of the planar family of G-symmetric orbits (z = vz = 0, G =
    ``settings.symmetric``) near the planar orbit ``orbit`` where the out-of-plane index
    (:func:`out_of_plane_block_index`) is +1: the branch point where the family followed
    leaves the plane.  Secant iteration on x0, each member corrected with the reversible
    equations plus ``z0 = 0`` (or ``vz0 = 0``) and ``x0`` fixed (regular on the planar family
    even at the branch point, where the reversible system alone has a two-dimensional null
    space).  Returns the orbit; NumericalFailure if the secant does not converge."""
    from ..model.problem import CR3BP
    from ..periodic.newton import newton
    from ..plumbing.errors import NumericalFailure

    k = OUT_OF_PLANE_COMPONENT[settings.symmetric]
    grads = np.zeros((2, 7))
    grads[0, k], grads[1, 0] = 1.0, 1.0

    def member(x, near):
        guess = near.state.copy()
        guess[[0, k]] = x, 0.0
        fix = lambda s, t, amp: (np.array([s[k], s[0] - x]) / amp, grads / amp)  # noqa: E731
        return newton(CR3BP(near.mass_ratio, 3), guess, near.period, fix, settings.symmetric,
                      tol=settings.tol, max_iterations=settings.max_iterations,
                      rtol=settings.rtol, atol=settings.atol)

    a = member(orbit.state[0], orbit)
    b = member(orbit.state[0] + BRANCH_SECANT_STEP, a)
    ga, gb = (out_of_plane_block_index(o) - 1.0 for o in (a, b))
    for _ in range(BRANCH_SECANT_ITERATIONS):
        if abs(gb) < BRANCH_INDEX_TOLERANCE:
            return b
        if gb == ga:
            break
        x = b.state[0] - gb * (b.state[0] - a.state[0]) / (gb - ga)
        a, ga = b, gb
        b = member(x, a)
        gb = out_of_plane_block_index(b) - 1.0
    raise NumericalFailure(f"the branch point on the planar family was not located (index "
                           f"{gb + 1.0:.12g} at x0 = {b.state[0]:.12g})")


def encircled_points(orbit, samples=PHASE_SAMPLES):
    """Names of the points of the x-axis (primaries 'P1', 'P2' and 'L1', 'L2', 'L3') that the
    projection of ``orbit`` on the xy-plane winds around (a nonzero winding number)."""
    mu = orbit.mass_ratio
    times = np.linspace(0.0, orbit.period, samples + 1)
    traj = np.asarray(integrate.propagate(orbit.state, orbit.period, mu,
                                          times=times).trajectory)
    points = dict(zip(("L1", "L2", "L3"), cr3bp.collinear_points(mu)), P1=-mu, P2=1.0 - mu)
    out = []
    for label, x in points.items():
        angle = np.unwrap(np.arctan2(traj[:, 1], traj[:, 0] - x))
        if abs(angle[-1] - angle[0]) > np.pi:  # one turn is 2 pi
            out.append(label)
    return tuple(out)


#: The out-of-plane index of a located planar orbit this close to 1 is at its branch point.
PLANAR_BRANCH_TOLERANCE = 1e-4


def planar_name(orbit, symmetry):
    """Label of the planar family that a family of ``symmetry``-symmetric orbits reaches at
    ``orbit`` (see :func:`planar_crossing`): the points the orbit winds around and its
    out-of-plane index (+1 at the branch point).  A planar orbit about L1 alone with that
    index at +1 reached by an xz-plane-symmetric family is named as the L1 Lyapunov orbit
    where the halo family branches off (the x-axis-symmetric family branching at a +1 of the
    Lyapunov family's out-of-plane index is the axial one); the test of this identification
    is independent of the naming (``tests/test_halo.py``)."""
    around = encircled_points(orbit)
    where = "about " + " and ".join(around) if around else "around no point of the x-axis"
    label = f"the planar family (z = 0), at a planar orbit {where}"
    nu = out_of_plane_block_index(orbit)
    if around == ("L1",) and abs(nu - 1.0) < PLANAR_BRANCH_TOLERANCE:
        branch = "halo" if symmetry == "xz-plane" else "axial"
        label += (f" with its out-of-plane pair at +1: the L1 Lyapunov family, where the "
                  f"L1 {branch} family (the family followed) branches off")
    return label


def plane_stop(orbit, new, tau, ds, s, settings, n):
    """(label, reason, located orbit, its arclength) if the family of reversible orbits crosses
    the plane on the step ``orbit`` -> ``new`` of length ``ds`` (``s`` the arclength at
    ``orbit``, ``n`` the number of members so far), else None."""
    from .family import Member

    k = OUT_OF_PLANE_COMPONENT[settings.symmetric]
    if orbit.state[k] * new.state[k] >= 0.0:
        return None
    from ..plumbing.errors import NumericalFailure

    located, s_loc, bracket = planar_crossing(orbit, new, tau, ds, settings)
    where = f"the crossing of z = 0 located to an arclength bracket of {bracket:.1e}"
    try:  # near the crossing the corrector may slide onto the planar family: locate it there
        located = planar_branch_point(located, settings)
        where = "located on the planar family"
    except NumericalFailure as exc:
        where += f"; {exc}"
    m = Member.from_orbit(located, s + s_loc)
    label = planar_name(located, settings.symmetric)
    return (label, f"the family reaches {label} at C = {m.jacobi_constant:.12g}, T = "
                   f"{m.period:.12g}, x0 = {m.state[0]:.12g}, z amplitude {m.z_amplitude:.3g}, "
                   f"in-plane index {m.in_plane_index:.10g}, out-of-plane index "
                   f"{out_of_plane_block_index(located):.12g} (member {n}, {where}); stopped "
                   f"there", located, s + s_loc)
