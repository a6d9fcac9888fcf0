"""The table of the L4 families: each knows its linear mode, its seed, its symmetry and the
stops of its continuation.

A new family is one row here.  The commands and the continuation read the table; none of them
compares family names.

======== ============ ========== ============= ==================================================
name     mode (seed)  plane      corrector     continuation stops by default
======== ============ ========== ============= ==================================================
long     long         z = 0      full period   first bifurcation or resonance, the turning point
short    short        z = 0      full period   first bifurcation or resonance, the turning point
vertical vertical     spatial    z, half period (none: it runs to its member bound)
axial    (branch)     spatial    full period   the family it reaches (from the vertical family's
                                               first branch point)
======== ============ ========== ============= ==================================================
"""

from dataclasses import dataclass

from ..plumbing.errors import InputError


@dataclass(frozen=True)
class FamilyKind:
    """One L4 family.

    Attributes
    ----------
    name : str
        Its label ('long', ...), as in results and on the command line.
    title : str
        How sentences name it ('long-period', 'short-period', 'vertical', 'axial').
    mode : str or None
        The linear mode of L4 whose series orbit seeds it (the master mode of
        :func:`orbits.series.models.build_model`); None for a family reached by branching.
    planar : bool
        Its orbits lie in the plane z = vz = 0 (continued as 6-states there).
    symmetric : bool
        Corrected by half-period shooting under z -> -z (:mod:`orbits.periodic.shooting`).
    stop_at : tuple of str
        The event groups that end its continuation ('bifurcation', 'resonance').
    turning : bool
        Its continuation ends at the turning point of the Jacobi constant, located on the step.
    parent : str or None
        The family whose first branch point it leaves (for ``mode=None``).
    """

    name: str
    title: str
    mode: str | None
    planar: bool
    symmetric: bool
    stop_at: tuple
    turning: bool
    parent: str | None = None

    def seed(self, mass_ratio, amplitude, order=None):
        """The series orbit of amplitude ``amplitude`` seeding the family, as a 6-state:
        ``(state (6,), period)`` (synodic frame, nondimensional); inputs validated by the
        caller.  Only for a family with a ``mode``."""
        from .seed import SEED_ORDER, planar_seed, vertical_seed

        if self.planar:
            return planar_seed(mass_ratio, self.mode, amplitude, order or SEED_ORDER)
        return vertical_seed(mass_ratio, amplitude, order or 15)


#: The families by name.
FAMILIES = {f.name: f for f in (
    FamilyKind("long", "long-period", "long", True, False, ("bifurcation", "resonance"), True),
    FamilyKind("short", "short-period", "short", True, False, ("bifurcation", "resonance"),
               True),
    FamilyKind("vertical", "vertical", "vertical", False, True, (), False),
    FamilyKind("axial", "axial", None, False, False, (), False, parent="vertical"),
)}
#: The families with a series model (a master mode of L4).
SERIES_FAMILIES = tuple(name for name, f in FAMILIES.items() if f.mode is not None)


def family_kind(name, series=False, parameter="family"):
    """The :class:`FamilyKind` called ``name``.

    Parameters
    ----------
    name : str
    series : bool
        Only a family with a series model (:data:`SERIES_FAMILIES`).
    parameter : str
        The parameter's name in the error message.

    Raises
    ------
    InputError
        An unknown name.
    """
    allowed = SERIES_FAMILIES if series else tuple(FAMILIES)
    if not isinstance(name, str) or name not in allowed:
        raise InputError(f"{parameter} must be one of {', '.join(map(repr, allowed))}, got "
                         f"{name!r}")
    return FAMILIES[name]
