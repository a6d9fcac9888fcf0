"""The built series model of an L4 mode: relations, reduced equation and Lindstedt series.

:func:`build_model` runs the chain once for a (mass ratio, family, order, master axis)::

    force expansion (orbits.series.expansion, planar or spatial by the mode's dimension)
    -> invariant relations of the slaves (orbits.series.relations) -> reduced equation g
    (orbits.series.reduced) -> Lindstedt-Poincare series (orbits.series.lindstedt) -> model

and the returned :class:`SeriesModel` evaluates orbits for any amplitude without rebuilding.
One class serves every master mode (:data:`orbits.series.modes.MODES`): the long- and
short-period planar families (master xi, 4-states) and the vertical family (master zeta = z,
6-states).

Amplitude ``eps`` is the first-harmonic amplitude of the master principal-axis coordinate
(nondimensional length); phase ``tau = w t`` is zero at the maximum of that harmonic.  Order N
means relations and reduced equation to total degree N and the series to eps^N: the master
coordinate u(tau) and also every slave, the relations expanded along the series and truncated
at eps^N (composed in the complex basis, :func:`orbits.series.lindstedt.lindstedt_series`).
(Evaluating the whole polynomials at the truncated (u, u') instead was measured against the
true closure on both planar families and mass ratios: the truncated expansion is as good at
small amplitudes and up to 1e7 times better near the radius of convergence at orders 12-40; at
orders 3-9 the two differ by up to 10 times either way, the full evaluation being the better
one on the mu = 0.001 long family.  On the vertical family the true closures of the two agree
within 5 % at orders 3-35 and eps 0.025-0.8, except at the integration floor near 1e-14, where
the expansion's is up to 2 times smaller.)

Every orbit carries its own a-posteriori error figure, :attr:`SeriesOrbit.defect`, the closure
error predicted from the orbit's defect in the full equations of motion
(:meth:`SeriesModel.defect`, calibrated in :data:`orbits.series.verdict.DEFECT_WARNING`);
warnings and refusals follow it, one verdict (:meth:`SeriesModel.check_amplitude`) for every
evaluator that takes an amplitude.  The radius of convergence is an estimate shown for
information.

Why the tangential axis is the default master of a planar family: in both families the
tangential excursion is the larger one (for Earth-Moon the radial/tangential amplitude ratio of
the linear mode is 0.19 on the long family and 0.49 on the short), so (xi, xi') parametrises
the mode's invariant surface further out before it folds, and the relation coefficients grow
far more slowly with degree than with the radial master (estimated radius in eps at order 25:
0.23 against 0.017 on the Earth-Moon long family, 0.62 against 0.15 on the short one).  The
vertical family's in-plane axes are the tangential ones.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from ..model import cr3bp
from ..plumbing.checks import check_finite, check_positive, shown
from ..plumbing.errors import InputError, NumericalFailure, SeriesWarning
from ..plumbing.results import issue_warnings
from .expansion import force_expansion
from .lindstedt import LindstedtSeries, lindstedt_series
from .modes import check_mode
from .relations import Relations, build_relations
from .verdict import (SeriesOrbit, amplitude_verdict, build_warnings, check_order,
                      check_samples, equation_defect, estimate_radius)

__all__ = ["SeriesModel", "SeriesOrbit", "build_model", "build_vertical_model"]

#: Verdicts a model keeps (:meth:`SeriesModel.check_amplitude`), the most recent amplitudes:
#: a few hundred bytes each.
VERDICT_CACHE_SIZE = 1024

@dataclass(frozen=True)
class SeriesModel:
    """A built series model of one L4 family; see :func:`build_model`.

    Attributes
    ----------
    mass_ratio : float
    family : {'long', 'short', 'vertical'}
    order : int
    master : {'tangential', 'radial', 'z'}
        The master coordinate: a principal axis for a planar family, z for the vertical one.
    expansion : ForceExpansion
        In the plane z = 0 for a planar family, in space for the vertical one.
    relations : Relations
    series : LindstedtSeries
        The master coordinate u(tau; eps) and w(eps).
    radius_of_convergence : float
        Estimate in eps: the smaller of two root-test estimates, one from the growth of the
        series terms u_k, one from the reduced equation's homogeneous parts g_n (their largest
        value on the circle |(u, u'/w)| = 1; above 1 when both decay, see
        :func:`orbits.series.verdict.estimate_radius`).  Information only: the verdict on an
        orbit is its own defect (:meth:`defect`).
    warnings : tuple of str
        Warnings of the build (small divisors, sine-secular residual).
    slave_series : tuple of 2 n_slaves ndarray (N + 1, N + 1)
        (cos, sin) Fourier-eps coefficients (layout of ``LindstedtSeries.cos``) of each slave
        of ``relations.slave_names`` in turn, the relations expanded along the series to
        eps^N: (eta, eta') in the plane, (xi, eta, xi', eta') for the vertical family.
    """

    mass_ratio: float
    family: str
    order: int
    master: str
    expansion: object = field(repr=False)
    relations: Relations = field(repr=False)
    series: LindstedtSeries = field(repr=False)
    radius_of_convergence: float
    warnings: tuple
    slave_series: tuple = field(repr=False)
    _verdicts: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def check_amplitude(self, amplitude):
        """The verdict on the orbit at eps: ``(eps, warnings, defect)``, or a refusal.

        The one verdict of every evaluator taking an amplitude (:meth:`frequency`,
        :meth:`period`, :meth:`principal_state`, :meth:`state`, :meth:`orbit`), from
        :func:`orbits.series.verdict.amplitude_verdict`: the predicted closure error
        (:meth:`defect`) above :data:`~orbits.series.verdict.DEFECT_WARNING` adds a warning,
        above :data:`~orbits.series.verdict.DEFECT_FAILURE` refuses the orbit; an amplitude so
        small that float64 rounding about L4 alone would spoil it is refused as out of range.
        ``warnings`` starts with the model's own (:attr:`warnings`).

        Kept per amplitude (the most recent :data:`VERDICT_CACHE_SIZE`), refusals included,
        so evaluating the same orbit again, e.g. at more phases, does not recompute the
        defect.  This method issues no warning; the evaluators do.

        Raises
        ------
        InputError
            eps not a finite number > 0, or below the smallest amplitude float64 resolves
            about L4 (the message gives it).
        NumericalFailure
            The predicted closure error exceeds 1: past the series' reach.
        """
        eps = check_positive("amplitude", amplitude)
        cache = self._verdicts
        found = cache.get(eps)
        if found is None:
            try:
                found = amplitude_verdict(self, eps, self.family, self._advice)
            except (InputError, NumericalFailure) as exc:
                found = exc
            if len(cache) >= VERDICT_CACHE_SIZE:
                try:  # first in, first out; another thread may have evicted it already
                    del cache[next(iter(cache))]
                except (KeyError, RuntimeError, StopIteration):
                    pass
            cache[eps] = found
        if isinstance(found, NumericalFailure):
            raise NumericalFailure(str(found), **found.reached)
        if isinstance(found, InputError):
            raise InputError(str(found))
        return found

    def _judged(self, amplitude):
        """:meth:`check_amplitude`, issuing this amplitude's warnings as
        :class:`~orbits.plumbing.errors.SeriesWarning` at the caller of the public evaluator
        (the model's own were issued when it was built)."""
        verdict = self.check_amplitude(amplitude)
        issue_warnings(verdict[1][len(self.warnings):], SeriesWarning, stacklevel=4)
        return verdict

    @property
    def _advice(self):
        return (", use the tangential master (it reaches further)" if self.master == "radial"
                else "")

    def frequency(self, amplitude):
        """Angular frequency w(eps) (synodic units), truncated at eps^(order - 1).

        Judged like every evaluator (:meth:`check_amplitude`): warns with
        :class:`~orbits.plumbing.errors.SeriesWarning` where the predicted closure error
        exceeds 1e-4 and raises NumericalFailure where it exceeds 1.
        """
        return self.series.frequency(self._judged(amplitude)[0])

    def period(self, amplitude):
        """Period 2 pi / w(eps) (synodic time units); judged as :meth:`frequency`."""
        return 2.0 * math.pi / self.series.frequency(self._judged(amplitude)[0])

    def principal_state(self, amplitude, phase=0.0):
        """States ``(q, q')`` in the principal-axis frame at phases tau (radians):
        (xi, eta, xi', eta') in the plane, (xi, eta, zeta, xi', eta', zeta') in space.

        Judged as :meth:`frequency` (once per amplitude, whatever the number of phases).
        """
        phase = check_finite("phase", phase)
        return self._principal_state(self._judged(amplitude)[0], phase)

    def displacement(self, amplitude):
        """|X0 - X_L4| of the orbit at phase 0 (nondimensional state norm), formed in the
        principal-axis frame, so without the rounding of L4's synodic coordinates.

        One of the figures the verdict reads (with :meth:`defect`), so not judged itself.
        """
        eps = check_positive("amplitude", amplitude)
        with np.errstate(over="ignore", invalid="ignore"):  # far past the reach: inf
            value = float(np.linalg.norm(self._principal_state(eps, 0.0)))
        return value if math.isfinite(value) else math.inf

    def _principal_state(self, eps, phase, rates=False):
        """Principal-axis states at phases tau; with ``rates`` also their d/dtau.

        The master's position and velocity come from the series, each slave from its own
        series (the velocity slaves are not the derivatives of the position slaves: their
        mismatch is part of the defect).
        """
        mode = self.relations.mode
        d, c = mode.dimension, mode.coordinate
        w = self.series.frequency(eps)
        tau = np.asarray(phase, dtype=float)
        x, dx, ddx = _synthesise(*self.series.coefficients_at(eps), tau)
        state, rate = np.empty(tau.shape + (2 * d,)), np.empty(tau.shape + (2 * d,))
        state[..., c], state[..., d + c] = x, w * dx
        rate[..., c], rate[..., d + c] = dx, w * ddx
        powers = eps ** np.arange(self.order + 1)
        slots = [*mode.slave_coordinates, *(d + k for k in mode.slave_coordinates)]
        for s, slot in enumerate(slots):
            cos_c, sin_c = self.slave_series[2 * s], self.slave_series[2 * s + 1]
            state[..., slot], rate[..., slot], _ = _synthesise(powers @ cos_c, powers @ sin_c,
                                                               tau)
        return (state, rate) if rates else state

    def _to_synodic(self, state):
        return cr3bp.principal_transform(state, self.mass_ratio, self.expansion.master,
                                         inverse=True)

    def state(self, amplitude, phase=0.0):
        """Synodic state(s) at phase(s) tau = w t (radians): (x, y, vx, vy) for a planar
        family, (x, y, z, vx, vy, vz) for the vertical one.

        Judged as :meth:`frequency` (once per amplitude, whatever the number of phases).
        """
        phase = check_finite("phase", phase)
        return self._to_synodic(self._principal_state(self._judged(amplitude)[0], phase))

    def defect(self, amplitude):
        """Predicted closure error of the series orbit at eps, from its equation defect.

        The series orbit X(t) is exactly periodic with the series period T; it misses the CR3BP
        equations by ``r(t) = dX/dt - f(X)`` (sampled at max(64, 4N + 8) phases, f the exact
        synodic field).  The true flow from X(0) then closes with error
        ``e(T) = -int_0^T Phi(T, t) r(t) dt``, so the figure is::

            defect = T * rms_t |r(t)| / |X(0) - X_L4|,

        in the units of the closure error (:func:`orbits.series.verdict.equation_defect`).
        Cost: one evaluation of the series and the field at the samples.  Calibrated against
        the true closure (see :data:`orbits.series.verdict.DEFECT_WARNING`): an upper bound
        within a factor 2.5, typically 3 times pessimistic, down to the integration floor
        near 1e-12.  At very small amplitudes it is float64 rounding about L4, growing like
        1 / eps (:func:`orbits.series.verdict.rounding_floor`).

        One of the figures the verdict reads (:meth:`check_amplitude`), so not judged itself:
        it is returned at any amplitude, inf where the series gives no finite orbit.
        """
        eps = check_positive("amplitude", amplitude)
        w = self.series.frequency(eps)
        if not w > 0.0:
            return math.inf
        count = max(64, 4 * self.order + 8)
        tau = 2.0 * math.pi * np.arange(count) / count
        d = self.relations.mode.dimension
        with np.errstate(over="ignore", invalid="ignore"):
            state, rates = self._principal_state(eps, tau, rates=True)
            if not (np.all(np.isfinite(state)) and np.all(np.isfinite(rates))):
                return math.inf
            # rates are vectors: rotated to the synodic frame, not shifted to L4
            rot = np.eye(d)
            rot[:2, :2] = self.expansion.rotation
            synodic_rates = np.concatenate([w * rates[:, :d] @ rot.T, w * rates[:, d:] @ rot.T],
                                           axis=-1)
            value = equation_defect(self._to_synodic(state), synodic_rates, 2.0 * math.pi / w,
                                    self.mass_ratio)
        return value if math.isfinite(value) else math.inf

    def orbit(self, amplitude, samples=0):
        """The orbit at amplitude eps: period, state at phase 0, Jacobi constant, samples.

        Parameters
        ----------
        amplitude : float
            eps > 0, first-harmonic amplitude of the master coordinate.
        samples : int
            Number of equally spaced phases in [0, 2 pi) to evaluate (0 for none).

        Returns
        -------
        SeriesOrbit
            With the verdict's warnings (:meth:`check_amplitude`) on it, also issued as
            :class:`~orbits.plumbing.errors.SeriesWarning`.

        Raises
        ------
        InputError
            Bad amplitude or samples, or an amplitude below what float64 resolves about L4.
        NumericalFailure
            When the predicted closure error (``defect``) exceeds 1.
        """
        samples = check_samples(samples)
        eps, warnings, predicted = self._judged(amplitude)
        w = self.series.frequency(eps)
        state = self._to_synodic(self._principal_state(eps, 0.0))
        phases = traj = None
        if samples:
            phases = 2.0 * math.pi * np.arange(samples) / samples
            traj = self._to_synodic(self._principal_state(eps, phases))
        jacobi = cr3bp.jacobi_constant(state, self.mass_ratio)
        return SeriesOrbit(self.mass_ratio, eps, w, 2.0 * math.pi / w, state, float(jacobi),
                           phases, traj, warnings, predicted)


def _synthesise(cos_c, sin_c, tau):
    """f, df/dtau, d2f/dtau2 of ``sum_n cos_c[n] cos(n tau) + sin_c[n] sin(n tau)``."""
    n = np.arange(len(cos_c))
    arg = np.multiply.outer(tau, n)
    c, s = np.cos(arg), np.sin(arg)
    return c @ cos_c + s @ sin_c, c @ (n * sin_c) - s @ (n * cos_c), -(c @ (n * n * cos_c)
                                                                       + s @ (n * n * sin_c))


def build_model(mass_ratio, family="long", order=9, master="tangential"):
    """Build the series model of an L4 family once.

    Parameters
    ----------
    mass_ratio : float
        0 < mu < Routh's value 0.0385209.
    family : {'long', 'short', 'vertical'}
        Long- or short-period planar family of L4 (master xi, 4-states), or the vertical
        (out-of-plane) family (master z, 6-states).
    order : int
        1 <= N <= 60 (:data:`orbits.series.verdict.MAX_ORDER`): relations and reduced equation to
        total degree N, series to eps^N.
    master : {'tangential', 'radial'}
        Principal axis used as the master coordinate of a planar family (default tangential;
        see module docs); the vertical family's master is z and its in-plane axes are the
        tangential ones whatever this says.

    Returns
    -------
    SeriesModel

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
    if not isinstance(family, str):  # a list or a dict cannot be looked up in the modes
        raise InputError(f"family must be 'long', 'short' or 'vertical', got {shown(family)}")
    return _build(mass_ratio, family, order, master)


def build_vertical_model(mass_ratio, order=9):
    """The vertical family's model: ``build_model(mass_ratio, "vertical", order)``.

    Examples
    --------
    >>> model = build_vertical_model(0.012150585609624, order=9)
    >>> round(model.orbit(0.05).period, 9)
    6.283220445
    """
    return _build(mass_ratio, "vertical", order, "tangential")


def _build(mass_ratio, family, order, master):
    mu = cr3bp.check_mass_ratio(mass_ratio, l4=True)
    mode = check_mode(family)
    cr3bp.check_master(master)
    order = check_order(order)
    axis = master if mode.dimension == 2 else "tangential"
    expansion = force_expansion(mu, order, axis, mode.dimension)
    relations = build_relations(expansion, family, order)
    w = relations.frequency
    series, composed = lindstedt_series(relations.reduced.coefficients, w, order,
                                        tuple(relations.slaves_complex))
    slave = tuple(a for pair in composed for a in pair)
    if not all(np.all(np.isfinite(a)) for a in (series.cos, series.sin, series.frequencies,
                                                   *slave)):
        raise NumericalFailure(
            f"the order-{order} {family} series of mu = {mu!r} is not finite (coefficients "
            "overflowed; the mass ratio or the order is too extreme)")
    radius = min(estimate_radius(series.coefficient_norms()),
                 estimate_radius(relations.reduced.degree_norms()))
    advice = ("; a tangential master or a lower order is more accurate" if axis == "radial"
              else "; a lower order is more accurate")
    warnings = build_warnings(series, radius, relations.warnings,
                              f"order-{order} {family} (mu = {mu!r})", advice)
    issue_warnings(warnings, SeriesWarning, stacklevel=4)
    return SeriesModel(mu, family, order, "z" if family == "vertical" else master, expansion,
                       relations, series, radius, warnings, slave)
