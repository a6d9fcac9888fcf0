"""Families of periodic orbits about L4: pseudo-arclength continuation, stability, resonances,
continuation in the mass ratio, and the family CSV.

Frame and units
---------------
Synodic barycentric frame, nondimensional (see :mod:`orbits.model.spatial`): states (x, y, z,
vx, vy, vz) for every family (a planar one has z = vz = 0), L4 at (1/2 - mu, sqrt(3)/2, 0),
times in synodic units (2 pi per revolution of the primaries).

Modules
-------
:mod:`.loop`
    The one pseudo-arclength loop for any model: the accepted steps and the critical indices
    crossed on them, located.
:mod:`.follow`
    The L4 families on it: :func:`follow_spatial_family` (any family, every crossing located
    and passed unless asked to stop, the CR3BP's stops).
:mod:`.planar`
    :func:`follow_family` (long, short: its first bifurcation or resonance, its turning point).
:mod:`.branches`
    Branch switching (:func:`switch_branch`, :func:`branch_from`).
:mod:`.families`
    The table of the L4 families (mode, seed, symmetry, stops).
:mod:`.arclength`
    Tangent, predictor-corrector step, step controller, location of a crossing (to 1e-10).
:mod:`.events`
    The :class:`EventClassifier` (critical values crossed, the step check) and the
    machine-readable stop kinds and events.
:mod:`.family`
    The one schema: :class:`Family`, :class:`Member`, :class:`Bifurcation`, the family CSV
    (JPL layout) and the bifurcations CSV.
:mod:`.bifurcation`
    Branch switching and the kind of a +1 crossing.
:mod:`.mass_ratio`
    :func:`continue_in_mass_ratio` and the scaling across Routh's value.
:mod:`.seed`
    The series and linear seeds.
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
    "follow_family": "planar", "follow_spatial_family": "follow", "switch_branch": "branches",
    "branch_from": "branches", "FAMILIES": "families", "family_kind": "families",
    "continue_in_mass_ratio": "mass_ratio", "MASS_RATIO_FIXES": "mass_ratio",
    "series_seed": "seed", "SEED_ORDER": "seed", "planar_seed": "seed", "vertical_seed": "seed",
    "Family": "family", "Member": "family", "Bifurcation": "family",
    "family_csv_text": "family", "write_family_csv": "family", "bifurcations_csv_text": "family",
    "CSV_COLUMNS": "family",
    "STOP_KINDS": "events", "EVENTS": "events", "EventClassifier": "events",
    "follow_axial_family": "axial", "follow_reversible_family": "axial",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, (
    "arclength", "axial", "bifurcation", "branches", "events", "families", "family", "follow",
    "loop", "mass_ratio", "planar", "reach", "seed"))
