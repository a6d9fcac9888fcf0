"""Periodic orbits near L4 of the circular restricted three-body problem.

The polynomial-relation (substitution) method: for one L4 mode the slave coordinates are
written as polynomials of the master coordinate and its velocity, the motion reduces to one
degree of freedom, and a Lindstedt-Poincare series solves it to any order; with several master
modes the slaves are polynomials of all of them and a series in several frequencies gives the
invariant tori (quasi-periodic motion, :func:`build_torus_model`).  Compiled integrators (LLVM
code generated from the equations), differential correction and continuation verify and
extend the series.

Every state is in the synodic barycentric frame, nondimensional (see :mod:`orbits.model.cr3bp`).
The names below are loaded on first use (PEP 562), so ``import orbits`` is cheap; the series
models of the periodic families and the Taylor method's single propagations load no numba,
DOP853, the batches and the tori do.
"""

import os

from .plumbing import numba_cache
from .plumbing.errors import InputError, NumericalFailure  # noqa: F401 (public: in __all__)
from .plumbing.lazy import lazy_exports

numba_cache.configure(os.path.dirname(__file__))  # before any module imports numba

# public name -> module that defines it
_EXPORTS = {
    "ROUTH_MASS_RATIO": "model.cr3bp", "jacobi_constant": "model.cr3bp",
    "l4_position": "model.cr3bp", "l4_linearization": "model.cr3bp", "linear_orbit_state": "model.cr3bp",
    "principal_axes": "model.cr3bp", "principal_to_synodic": "model.cr3bp", "synodic_to_principal": "model.cr3bp",
    "SYSTEMS": "model.systems", "System": "model.systems", "get_system": "model.systems",
    "closest_approach": "model.systems",
    "synodic_to_inertial": "model.frames", "inertial_to_synodic": "model.frames",
    "to_units": "model.units", "from_units": "model.units", "state_to_units": "model.units",
    "state_from_units": "model.units",
    "build_vertical_model": "series.models", "SeriesModel": "series.models",
    "propagate_to_event": "integrate",
    "follow_spatial_family": "continuation", "follow_axial_family": "continuation",
    "propagate": "integrate", "propagate_batch": "integrate", "propagate_stm": "integrate",
    "Propagation": "integrate", "BatchPropagation": "integrate", "Propagator": "integrate",
    "closure_error": "periodic", "correct_orbit": "periodic", "verify_orbit": "periodic",
    "PeriodicOrbit": "periodic", "Stability": "periodic", "Verification": "periodic",
    "build_model": "series.models", "SeriesOrbit": "series.verdict",
    "build_torus_model": "series.torus", "TorusModel": "series.torus",
    "TorusState": "series.torus", "verify_torus": "series.torus_verdict",
    "fit_torus": "series.torus_fit", "TorusVerdict": "series.torus_verdict",
    "TorusFit": "series.torus_fit",
    "follow_family": "continuation", "continue_in_mass_ratio": "continuation",
    "Family": "continuation", "Member": "continuation",
    "convergence_sweep": "products.studies",
}

__all__ = sorted([*_EXPORTS, "InputError", "NumericalFailure", "__version__"])


_getattr, __dir__ = lazy_exports(__name__, _EXPORTS)


def __getattr__(name):
    if name == "__version__":  # importlib.metadata is slow to import: only when asked
        from .plumbing.files import package_version

        return package_version()
    return _getattr(name)
