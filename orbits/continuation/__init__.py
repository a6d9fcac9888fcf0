"""Families of periodic orbits about L4: pseudo-arclength continuation, stability, resonances,
continuation in the mass ratio, and the family CSV.

Frame and units
---------------
Synodic barycentric frame, nondimensional (see :mod:`orbits.model.cr3bp`): states (x, y, vx, vy),
L4 at (1/2 - mu, sqrt(3)/2), times in synodic units (2 pi per revolution of the primaries).

Modules
-------
:mod:`.arclength`
    Tangent, predictor-corrector step, step controller, location of a crossing.
:mod:`.events`
    The stop events (resonance, bifurcation, turning point, distance, count, failure).
:mod:`.follow`
    :func:`follow_family`, the loop over the two.
:mod:`.mass_ratio`
    :func:`continue_in_mass_ratio` and the scaling across Routh's value.
:mod:`.family`
    The results :class:`Family`, :class:`FamilyMember` and the family CSV.
:mod:`.seed`
    The series and linear seeds.
:mod:`.spatial_follow`, :mod:`.bifurcation`, :mod:`.spatial`
    Spatial (6-state) families with both stability indices, bifurcations located on the
    arclength, branch switching, and their JPL-layout CSV.
:mod:`.reach`
    Where a family reaches another one: a symmetric orbit (pitchfork), the plane, a turning
    point of a planar family, each located on the arclength.
:mod:`.axial`
    The axial family (from the vertical family's branch point) and families of orbits
    symmetric about the xz-plane or the x-axis, such as the L1 halo family it ends on.

The names below are loaded on first use (PEP 562): ``SEED_ORDER`` for a ``--help`` text loads
no integrator.
"""

from ..plumbing.lazy import lazy_exports

# public name -> submodule that defines it
_EXPORTS = {
    "follow_family": "follow",
    "continue_in_mass_ratio": "mass_ratio", "MASS_RATIO_FIXES": "mass_ratio",
    "series_seed": "seed", "SEED_ORDER": "seed",
    "Family": "family", "FamilyMember": "family", "max_distance_from_l4": "family",
    "orbit_distances": "family",
    "family_csv_text": "family", "write_family_csv": "family", "CSV_COLUMNS": "family",
    "STOP_KINDS": "events",
    "follow_spatial_family": "spatial_follow", "switch_branch": "spatial_follow",
    "branch_from": "spatial_follow",
    "planar_seed": "seed", "vertical_seed": "seed",
    "follow_axial_family": "axial", "follow_reversible_family": "axial",
    "SPATIAL_STOP_KINDS": "spatial_follow",
    "SpatialFamily": "spatial", "SpatialMember": "spatial", "Bifurcation": "spatial",
    "spatial_family_csv_text": "spatial", "bifurcations_csv_text": "spatial",
    "SPATIAL_CSV_COLUMNS": "spatial",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, (
    "arclength", "axial", "bifurcation", "events", "family", "follow", "mass_ratio", "reach",
    "seed", "spatial", "spatial_follow"))
