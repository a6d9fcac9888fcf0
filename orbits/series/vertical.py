"""The vertical family of L4 by polynomial relations (substitution method) to any order.

Master coordinate ``zeta = z`` with velocity ``zeta'``; write ``(s, v) = (zeta, zeta')``.  On the
invariant surface of the vertical mode the in-plane principal-axis state is a function of the
master state (the substitution method of the paper's section 5, applied to the out-of-plane
motion as Qian et al. 2017 do)::

    xi = P1(s, v),   eta = P2(s, v),   xi' = P3(s, v),   eta' = P4(s, v),

and substitution into the zeta equation gives the reduced equation, every term kept::

    s'' = g(s, v) = -k3 s + N3(P1, P2, s)      (k3 = 1: the vertical frequency is exactly 1).

Invariance along ``s' = v, v' = g`` (``d/dt P = P_s v + P_v g``)::

    dP1/dt = P3,                          dP2/dt = P4,
    dP3/dt = 2 P4 - k1 P1 + N1(P1, P2, s), dP4/dt = -2 P3 - k2 P2 + N2(P1, P2, s).

The linear vertical mode has ``P = 0``.  At degree ``n`` the unknown homogeneous parts solve::

    D P1 - P3 = -R1,  D P2 - P4 = -R2,  D P3 - 2 P4 + k1 P1 = -R3,  D P4 + 2 P3 + k2 P2 = -R4,

with ``D P = P_s v - k3 s P_v`` and ``R`` the degree-n residual with the relations known to
degree n - 1.  On ``z^p conj(z)^q`` (``z = s + i v``) D is ``-i (p - q)``, so the system is
singular where ``m = p - q`` (``m = n, n - 2, ..., 0``) meets an in-plane frequency: the small
divisors are ``|m w_z - w_long|`` and ``|m w_z - w_short|``.

Symmetry.  The equations are invariant under ``z -> -z``, and the forces N1, N2 are even, N3 odd
in zeta; so the relations are even polynomials of (s, v) (only even degrees, starting at 2:
the in-plane motion is forced at even harmonics of the vertical frequency) and g is odd.  Only
even degrees are solved; the odd ones are zero exactly.  On the orbit, ``z`` carries odd
harmonics and the in-plane motion even ones, so ``S X(t + T/2) = X(t)`` with
``S = diag(1, 1, -1, 1, 1, -1)``; :func:`orbits.periodic.symmetric.correct_symmetric` uses it.
There is no time-reversing symmetry to use instead: the xz-plane reflection of the CR3BP maps
L4 to L5.

Amplitude ``eps`` is the first-harmonic amplitude of z (nondimensional length); phase
``tau = w t`` is zero at the maximum of that harmonic; order N means relations and reduced
equation to total degree N and the series to eps^N, as for the planar families.

Pipeline: :func:`orbits.series.spatial_expansion.force_expansion` (3-D forces in (xi, eta, zeta)) ->
:func:`orbits.series.vertical_relations.build_vertical_relations` (P1..P4 and g) ->
:func:`orbits.series.lindstedt.lindstedt_poincare` (z(tau; eps), w(eps)).  The in-plane state of an
orbit is the relations evaluated at the series' (z, z'), not re-expanded in eps.  The sympy
closed form at third order, and how it compares with Qian et al. 2017, is in
:mod:`orbits.series.symbolic_vertical`.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from ..model import cr3bp, spatial
from . import polynomials as poly
from .lindstedt import LindstedtSeries, lindstedt_poincare
from ..plumbing.checks import check_finite, check_positive
from ..plumbing.errors import NumericalFailure, SeriesWarning
from ..plumbing.results import issue_warnings
from .spatial_expansion import SpatialForceExpansion, force_expansion
from .verdict import (SeriesModel, SeriesOrbit, build_warnings, check_order, check_samples,
                      equation_defect, estimate_radius)
from .vertical_relations import VerticalRelations, build_vertical_relations, invariance_residual

__all__ = ["VerticalModel", "VerticalRelations", "build_vertical_model",
           "build_vertical_relations", "invariance_residual"]

@dataclass(frozen=True)
class VerticalModel(SeriesModel):
    """A built series model of the vertical family; see :func:`build_vertical_model`.

    Same interface as :class:`orbits.series.planar.L4Model`.  ``master`` is ``'z'`` (the master
    coordinate); the in-plane principal frame has the tangential axis as xi.

    Attributes
    ----------
    mass_ratio : float
    family : 'vertical'
    order : int
    master : 'z'
    expansion : SpatialForceExpansion
    relations : VerticalRelations
    series : LindstedtSeries
        ``z(tau; eps)``, ``w(eps)``: odd powers of eps and odd harmonics in z, even powers in w.
    radius_of_convergence : float
        Estimate in eps: the smallest of three root-test estimates, from the series terms z_k
        (odd k), from the reduced equation's homogeneous parts g_n (odd n) and from the
        relations' homogeneous parts P_n (even n), each measured by the sum of its absolute
        monomial coefficients; inf when none grows.  Warned about when exceeded; the verdict
        on an orbit is its own defect (:meth:`defect`), as for the planar families.
    warnings : tuple of str
        Warnings of the build (small divisors, sine-secular residual).
    """

    mass_ratio: float
    family: str
    order: int
    master: str
    expansion: SpatialForceExpansion = field(repr=False)
    relations: VerticalRelations = field(repr=False)
    series: LindstedtSeries = field(repr=False)
    radius_of_convergence: float
    warnings: tuple

    def principal_state(self, amplitude, phase=0.0):
        """States (xi, eta, zeta, xi', eta', zeta') in the principal-axis frame at phases tau."""
        eps = self.check_amplitude(amplitude)[0]
        return self._principal(eps, check_finite("phase", phase))[0]

    def _principal(self, eps, phase):
        """Principal-axis states and their time derivatives along the series at phases.

        z and its derivatives come from the series; the in-plane state is the relations
        evaluated at (z, z'), and its time derivative their chain rule (``dP/dt = P_s z' +
        P_v z''``), so the rates are those of the curve the model returns.
        """
        w = self.series.frequency(eps)
        c, s = self.series.coefficients_at(eps)
        n = np.arange(self.order + 1)
        arg = np.multiply.outer(np.asarray(phase, dtype=float), n)
        cos, sin = np.cos(arg), np.sin(arg)
        zeta = cos @ c + sin @ s
        v = w * (cos @ (n * s) - sin @ (n * c))
        acc = -w * w * (cos @ (n * n * c) + sin @ (n * n * s))
        p = self.relations.p
        vals = [poly.evaluate(p[i], zeta, v) for i in range(4)]
        rates = [poly.evaluate(poly.derivative(p[i], 0), zeta, v) * v
                 + poly.evaluate(poly.derivative(p[i], 1), zeta, v) * acc for i in range(4)]
        states = np.stack([vals[0], vals[1], zeta, vals[2], vals[3], v], axis=-1)
        derivs = np.stack([rates[0], rates[1], v, rates[2], rates[3], acc], axis=-1)
        return states, derivs

    def state(self, amplitude, phase=0.0):
        """Synodic state(s) (x, y, z, vx, vy, vz) at phase(s) tau = w t (radians)."""
        eps = self.check_amplitude(amplitude)[0]
        return spatial.principal_to_synodic(self._principal(eps, check_finite("phase", phase))[0],
                                            self.mass_ratio)

    def defect(self, amplitude):
        """Predicted closure error of the series orbit at eps (see
        :func:`orbits.series.verdict.equation_defect`), sampled on max(64, 4N + 8) phases."""
        eps = check_positive("amplitude", amplitude)
        w = self.series.frequency(eps)
        if not w > 0.0:
            return math.inf
        count = max(64, 4 * self.order + 8)
        with np.errstate(over="ignore", invalid="ignore"):
            states, rates = self._principal(eps, 2.0 * math.pi * np.arange(count) / count)
            if not (np.all(np.isfinite(states)) and np.all(np.isfinite(rates))):
                return math.inf
            synodic = spatial.principal_to_synodic(states, self.mass_ratio)
            # rates are vectors: rotate them, do not shift them to L4
            rates = spatial.principal_to_synodic(rates, self.mass_ratio) - spatial.l4_state(
                self.mass_ratio)
            return equation_defect(synodic, rates, 2.0 * math.pi / w, self.mass_ratio)

    def orbit(self, amplitude, samples=0):
        """The orbit at amplitude eps: period, state at phase 0, Jacobi constant, samples.

        Parameters
        ----------
        amplitude : float
            eps > 0, first-harmonic amplitude of z.
        samples : int
            Number of equally spaced phases in [0, 2 pi) to evaluate (0 for none).

        Raises
        ------
        NumericalFailure
            When the predicted closure error (``defect``) exceeds 1e-1.
        """
        eps, warnings, predicted = self.check_amplitude(amplitude)
        samples = check_samples(samples)
        w = self.series.frequency(eps)
        state = spatial.principal_to_synodic(self._principal(eps, 0.0)[0], self.mass_ratio)
        phases = traj = None
        if samples:
            phases = 2.0 * math.pi * np.arange(samples) / samples
            traj = spatial.principal_to_synodic(self._principal(eps, phases)[0], self.mass_ratio)
        issue_warnings(warnings[len(self.warnings):], SeriesWarning)
        return SeriesOrbit(eps, w, 2.0 * math.pi / w, state,
                             float(spatial.jacobi_constant(state, self.mass_ratio)), phases, traj,
                             warnings, predicted)


def _graded_norms(p, degree, parity):
    return np.array([sum(abs(p[i, j]) for i, j in poly.monomials(n)) if n % 2 == parity else 0.0
                     for n in range(degree + 1)])


def build_vertical_model(mass_ratio, order=9):
    """Build the series model of the vertical family of L4 once.

    Parameters
    ----------
    mass_ratio : float
        0 < mu < Routh's value 0.0385209.
    order : int
        N >= 1: relations and reduced equation to total degree N, series to eps^N.

    Returns
    -------
    VerticalModel

    Raises
    ------
    InputError
        Bad parameters (a mass ratio at or above Routh's value included).
    NumericalFailure
        Internal resonance or overflowing coefficients.

    Examples
    --------
    >>> model = build_vertical_model(0.012150585609624, order=9)
    >>> round(model.orbit(0.05).period, 9)
    6.283220445
    """
    mu = cr3bp.check_mass_ratio(mass_ratio, l4=True)
    order = check_order(order)
    expansion = force_expansion(mu, order)
    relations = build_vertical_relations(expansion, order)
    series = lindstedt_poincare(relations.g, order)
    if not (np.all(np.isfinite(series.cos)) and np.all(np.isfinite(series.sin))
            and np.all(np.isfinite(series.frequencies))):
        raise NumericalFailure(f"the order-{order} vertical series of mu = {mu!r} is not finite")
    norms = series.coefficient_norms()
    norms[0::2] = 0.0  # even orders vanish by symmetry; drop their rounding
    rel_norms = sum(_graded_norms(relations.p[i], order, 0) for i in range(4))
    radius = min(estimate_radius(norms), estimate_radius(_graded_norms(relations.g, order, 1)),
                 estimate_radius(rel_norms))
    warnings = build_warnings(series, radius, relations.warnings,
                              f"order-{order} vertical (mu = {mu!r})",
                              "; a lower order is more accurate")
    issue_warnings(warnings, SeriesWarning)
    return VerticalModel(mu, "vertical", order, "z", expansion, relations, series, radius,
                         warnings)
