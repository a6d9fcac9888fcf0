"""Periodic orbits near L4 of the planar circular restricted three-body problem.

The polynomial-relation (substitution) method: for one L4 mode the slave coordinate is written
as polynomials of the master coordinate and its velocity, the motion reduces to one degree of
freedom, and a Lindstedt-Poincare series solves it to any order.  A Numba DOP853 integrator,
differential correction and continuation verify and extend the series.

Every state is in the synodic barycentric frame, nondimensional (see :mod:`orbits.cr3bp`).
"""

from importlib.metadata import PackageNotFoundError, version as _version

from .cr3bp import (ROUTH_MASS_RATIO, SYSTEMS, jacobi_constant, l4_position, linear_modes,
                    linear_orbit_state, principal_axes, principal_to_synodic,
                    synodic_to_principal, system_mass_ratio)
from .errors import InputError, NumericalFailure
from .integrate import propagate, propagate_batch, propagate_stm
from .periodic import closure_error, correct_orbit, verify_orbit
from .series import build_model

try:
    __version__ = _version("l4orbits")
except PackageNotFoundError:  # running from a source tree that was not installed
    __version__ = "0+unknown"

__all__ = [
    "ROUTH_MASS_RATIO", "SYSTEMS", "InputError", "NumericalFailure", "build_model",
    "closure_error", "correct_orbit", "jacobi_constant", "l4_position", "linear_modes",
    "linear_orbit_state", "principal_axes", "principal_to_synodic", "propagate",
    "propagate_batch", "propagate_stm", "synodic_to_principal", "system_mass_ratio",
    "verify_orbit",
]
