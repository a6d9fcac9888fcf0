"""The built series model of an L4 family: relations, reduced equation and Lindstedt series.

:func:`build_model` runs the chain once for a (mass ratio, family, order, master axis)::

    force expansion (orbits.series.expansion) -> invariant relations F1, F2 (orbits.series.relations)
    -> reduced equation g (orbits.series.reduced) -> Lindstedt-Poincare series (orbits.series.lindstedt)
    -> model

and the returned :class:`L4Model` evaluates orbits for any amplitude without rebuilding.

Amplitude ``eps`` is the first-harmonic amplitude of the master principal-axis coordinate xi
(nondimensional length); phase ``tau = w t`` is zero at the maximum of that harmonic.  Order N
means relations and reduced equation to total degree N and the series to eps^N: xi(tau) and
also the slave eta(tau), eta'(tau), which are the relations F1, F2 expanded along the series
and truncated at eps^N.  (The previous engine evaluated the whole polynomials F1, F2 at the
truncated xi, xi'.  Measured against the true closure on both mass ratios and families, the
truncated expansion is as good at small amplitudes and up to 1e7 times better near the radius
of convergence at orders 12-40; at orders 3-9 the two differ by up to 10 times either way, the
full evaluation being the better one on the mu = 0.001 long family.)

Every orbit carries its own a-posteriori error figure, :attr:`SeriesOrbit.defect`, the closure
error predicted from the orbit's defect in the full equations of motion (:meth:`L4Model.defect`,
calibrated in :data:`DEFECT_WARNING`); warnings and refusals follow it.  The radius of
convergence is an estimate shown for information.

Why the tangential axis is the default master: in both families the tangential excursion is
the larger one (for Earth-Moon the radial/tangential amplitude ratio of the linear mode is 0.19
on the long family and 0.49 on the short), so (xi, xi') parametrises the mode's invariant
surface further out before it folds, and the relation coefficients grow far more slowly with
degree than with the radial master (estimated radius in eps at order 25: 0.23 against 0.017 on
the Earth-Moon long family, 0.62 against 0.15 on the short one).
"""

from dataclasses import dataclass, field
import math
import warnings as _warnings

import numpy as np

from ..model import cr3bp
from ..plumbing.checks import check_finite, check_positive
from ..plumbing.errors import NumericalFailure, SeriesWarning
from .expansion import ForceExpansion, force_expansion
from .lindstedt import LindstedtSeries, lindstedt_series
from .relations import Relations, build_relations
from .vertical import build_vertical_model
from .verdict import (SeriesModel, SeriesOrbit, build_warnings, check_order, check_samples,
                      equation_defect, estimate_radius)

@dataclass(frozen=True)
class L4Model(SeriesModel):
    """A built series model; see :func:`build_model`.

    Attributes
    ----------
    mass_ratio : float
    family : {'long', 'short'}
    order : int
    master : {'tangential', 'radial'}
    expansion : ForceExpansion
    relations : Relations
    series : LindstedtSeries
    radius_of_convergence : float
        Estimate in eps: the smaller of two root-test estimates, one from the growth of the
        series terms x_k, one from the reduced equation's homogeneous parts g_n (their largest
        value on the circle |(xi, xi'/w)| = 1); inf when neither grows.  Information only: the
        verdict on an orbit is its own defect (:meth:`defect`).
    warnings : tuple of str
        Warnings of the build (small divisors, sine-secular residual).
    slave_series : tuple of 4 ndarray (N + 1, N + 1)
        (cos, sin) Fourier-eps coefficients of eta(tau) and of eta'(tau) (layout of
        ``LindstedtSeries.cos``): the relations F1, F2 expanded along the series to eps^N.
    """

    mass_ratio: float
    family: str
    order: int
    master: str
    expansion: ForceExpansion = field(repr=False)
    relations: Relations = field(repr=False)
    series: LindstedtSeries = field(repr=False)
    radius_of_convergence: float
    warnings: tuple
    slave_series: tuple = field(default=None, repr=False)

    def principal_state(self, amplitude, phase=0.0):
        """States (xi, eta, xi', eta') in the principal-axis frame at phases tau (radians)."""
        eps = self.check_amplitude(amplitude)[0]
        return self._principal_state(eps, check_finite("phase", phase))

    def _principal_state(self, eps, phase, rates=False):
        """(xi, eta, xi', eta') at phases tau; with ``rates`` also their d/dtau."""
        w = self.series.frequency(eps)
        tau = np.asarray(phase, dtype=float)
        x, dx, ddx = _synthesise(*self.series.coefficients_at(eps), tau)
        e_c, e_s, d_c, d_s = self.slave_series
        powers = eps ** np.arange(self.order + 1)
        eta, deta, _ = _synthesise(powers @ e_c, powers @ e_s, tau)
        etad, detad, _ = _synthesise(powers @ d_c, powers @ d_s, tau)
        state = np.stack([x, eta, w * dx, etad], axis=-1)
        if not rates:
            return state
        return state, np.stack([dx, deta, w * ddx, detad], axis=-1)

    def state(self, amplitude, phase=0.0):
        """Synodic state(s) (x, y, vx, vy) at phase(s) tau = w t (radians)."""
        eps = self.check_amplitude(amplitude)[0]
        return cr3bp.principal_to_synodic(self._principal_state(eps, check_finite("phase", phase)),
                                          self.mass_ratio, self.master)

    def defect(self, amplitude):
        """Predicted closure error of the series orbit at eps, from its equation defect.

        The series orbit X(t) is exactly periodic with the series period T; it misses the CR3BP
        equations by ``r(t) = dX/dt - f(X)`` (sampled at max(64, 4N + 8) phases, f the exact
        principal-axis field).  The true flow from X(0) then closes with error
        ``e(T) = -int_0^T Phi(T, t) r(t) dt``, so the figure is::

            defect = T * rms_t |r(t)| / |X(0) - X_L4|,

        in the units of the closure error.  Cost: one evaluation of the series and the field at
        the samples.  Calibrated against the true closure (see :data:`DEFECT_WARNING`): an
        upper bound within a factor 2.5, typically 3 times pessimistic, down to the
        integration floor near 1e-12.
        """
        eps = check_positive("amplitude", amplitude)
        return _predicted_closure(self, eps)

    def orbit(self, amplitude, samples=0):
        """The orbit at amplitude eps: period, state at phase 0, Jacobi constant, samples.

        Parameters
        ----------
        amplitude : float
            eps > 0.
        samples : int
            Number of equally spaced phases in [0, 2 pi) to evaluate (0 for none).

        Raises
        ------
        NumericalFailure
            When the predicted closure error (``defect``) exceeds 1.
        """
        eps, warnings, predicted = self.check_amplitude(amplitude)
        samples = check_samples(samples)
        w = self.series.frequency(eps)
        state = cr3bp.principal_to_synodic(self._principal_state(eps, 0.0), self.mass_ratio,
                                           self.master)
        phases = traj = None
        if samples:
            phases = 2.0 * math.pi * np.arange(samples) / samples
            traj = cr3bp.principal_to_synodic(self._principal_state(eps, phases),
                                              self.mass_ratio, self.master)
        for text in warnings[len(self.warnings):]:
            _warnings.warn(text, SeriesWarning, stacklevel=2)
        return SeriesOrbit(eps, w, 2.0 * math.pi / w, state,
                           float(cr3bp.jacobi_constant(state, self.mass_ratio)), phases, traj,
                           warnings, predicted)


def _synthesise(cos_c, sin_c, tau):
    """f, df/dtau, d2f/dtau2 of ``sum_n cos_c[n] cos(n tau) + sin_c[n] sin(n tau)``."""
    n = np.arange(len(cos_c))
    arg = np.multiply.outer(tau, n)
    c, s = np.cos(arg), np.sin(arg)
    return c @ cos_c + s @ sin_c, c @ (n * sin_c) - s @ (n * cos_c), -(c @ (n * n * cos_c)
                                                                       + s @ (n * n * sin_c))


def _predicted_closure(model, eps):
    """T * rms |dX/dt - f(X)| / |X(0) - X_L4| along the series orbit (see L4Model.defect)."""
    w = model.series.frequency(eps)
    if not w > 0.0:
        return math.inf
    count = max(64, 4 * model.order + 8)
    tau = 2.0 * math.pi * np.arange(count) / count
    with np.errstate(over="ignore", invalid="ignore"):
        state, rates = model._principal_state(eps, tau, rates=True)
        if not (np.all(np.isfinite(state)) and np.all(np.isfinite(rates))):
            return math.inf
        # rates are vectors: rotated to the synodic frame, not shifted to L4
        rot = model.expansion.rotation
        synodic_rates = np.concatenate([w * rates[:, :2] @ rot.T, w * rates[:, 2:] @ rot.T],
                                       axis=-1)
        synodic = cr3bp.principal_to_synodic(state, model.mass_ratio, model.master)
        value = equation_defect(synodic, synodic_rates, 2.0 * math.pi / w, model.mass_ratio)
    return value if math.isfinite(value) else math.inf


def build_model(mass_ratio, family="long", order=9, master="tangential"):
    """Build the series model of an L4 family once.

    Parameters
    ----------
    mass_ratio : float
        0 < mu < Routh's value 0.0385209.
    family : {'long', 'short', 'vertical'}
        Long- or short-period planar family of L4, or the vertical (out-of-plane) family,
        whose model is :func:`orbits.series.vertical.build_vertical_model` (master z, 6-states).
    order : int
        1 <= N <= 60 (:data:`orbits.series.verdict.MAX_ORDER`): relations and reduced equation to
        total degree N, series to eps^N.
    master : {'tangential', 'radial'}
        Principal axis used as the master coordinate of a planar family (default tangential;
        see module docs); the vertical family's master is z.

    Returns
    -------
    L4Model or orbits.series.vertical.VerticalModel

    Raises
    ------
    InputError
        Bad parameters.
    NumericalFailure
        Internal resonance (see :func:`orbits.series.relations.build_relations`), overflow.

    Examples
    --------
    >>> model = build_model(0.012150585609624, "long", order=9)
    >>> orbit = model.orbit(0.02)
    >>> round(orbit.period, 6)
    21.070559
    """
    if family == "vertical":
        return build_vertical_model(mass_ratio, order)
    mu = cr3bp.check_mass_ratio(mass_ratio, l4=True)
    cr3bp.check_family(family)
    cr3bp.check_master(master)
    order = check_order(order)
    expansion = force_expansion(mu, order, master)
    relations = build_relations(expansion, family, order)
    w = relations.frequency
    series, composed = lindstedt_series(relations.reduced.coefficients, w, order,
                                        (relations.f1_complex, relations.f2_complex))
    slave = (*composed[0], *composed[1])
    if not all(np.all(np.isfinite(a)) for a in (series.cos, series.sin, series.frequencies,
                                                   *slave)):
        raise NumericalFailure(
            f"the order-{order} {family} series of mu = {mu!r} is not finite (coefficients "
            "overflowed; the mass ratio or the order is too extreme)")
    radius = min(estimate_radius(series.coefficient_norms()),
                 estimate_radius(relations.reduced.degree_norms()))
    advice = ("; a lower order is more accurate" if master == "tangential" else
              "; a tangential master or a lower order is more accurate")
    warnings = build_warnings(series, radius, relations.warnings,
                              f"order-{order} {family} (mu = {mu!r})", advice)
    for text in warnings:
        _warnings.warn(text, SeriesWarning, stacklevel=2)
    return L4Model(mu, family, order, master, expansion, relations, series, radius, warnings,
                   slave)
