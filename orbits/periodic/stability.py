"""Monodromy and stability of a planar periodic orbit: stability index, rotation number and
the nontrivial multipliers."""

from dataclasses import dataclass
import math

import numpy as np

from ..plumbing import checks
from ..plumbing.errors import InputError
from ..plumbing.results import Result, array_field


@dataclass(frozen=True)
class Stability(Result):
    """Stability of a planar periodic orbit from its monodromy matrix.

    The monodromy of a planar CR3BP periodic orbit has a double eigenvalue 1 (along the flow
    and along the family) and a reciprocal nontrivial pair ``lambda, 1/lambda``.

    Attributes
    ----------
    index : float
        Stability index ``nu = (lambda + 1/lambda) / 2 = (trace(M) - 2) / 2``; the orbit is
        linearly stable for ``|nu| < 1`` (pair ``exp(+-i theta)`` with ``cos theta = nu``).
    rotation_number : float
        ``theta / (2 pi)`` in [0, 1/2] for an orbit on the unit circle (``|nu| <= 1``), NaN
        otherwise.
    on_unit_circle : bool
        ``|nu| <= 1``.
    multipliers : ndarray (2,) complex
        The nontrivial pair ``nu +- sqrt(nu^2 - 1)``.
    """

    index: float
    rotation_number: float
    on_unit_circle: bool
    multipliers: np.ndarray = array_field(complex)

    @property
    def indices(self):
        """The nontrivial stability indices as a vector, ``[index]``: the one pair of a
        planar orbit (the form of :class:`~.spatial_stability.SpatialStability`'s, which the
        continuation's event classifier reads)."""
        return np.array([self.index])

    @property
    def complex_quadruplet(self):
        """False: one nontrivial pair cannot form a complex quadruplet."""
        return False


def stability(monodromy):
    """Stability index, rotation number and nontrivial multipliers of a monodromy matrix.

    The index comes from the trace, which is well conditioned, rather than from the
    eigenvalues: the trivial double eigenvalue 1 is a Jordan block whose computed eigenvalues
    carry errors of order sqrt(machine precision) and would pollute a root-based split.

    Parameters
    ----------
    monodromy : array_like (4, 4)
        State transition matrix over one period (synodic frame).

    Returns
    -------
    Stability
    """
    m = checks.check_finite("monodromy", monodromy)
    if m.shape != (4, 4):
        raise InputError(f"monodromy must be a 4x4 matrix, got shape {m.shape}")
    nu = 0.5 * (float(np.trace(m)) - 2.0)
    root = np.sqrt(complex(nu * nu - 1.0))
    pair = np.array([nu + root, nu - root])
    on_circle = abs(nu) <= 1.0
    rho = math.acos(nu) / (2.0 * math.pi) if on_circle else math.nan
    return Stability(nu, rho, on_circle, pair)
