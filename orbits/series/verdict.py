"""The series orbit and the verdict on it, for every family of :mod:`orbits.series.models`.

Every series orbit carries an a-posteriori error figure of its own, its predicted closure error
(the defect of the series orbit in the full equations of motion, see
:meth:`orbits.series.models.SeriesModel.defect`); it decides whether the orbit is returned,
returned with a warning, or refused.  The radius-of-convergence estimate is reported beside it, for
information: as a verdict it refused good orbits and let useless ones through.
"""

from dataclasses import dataclass
import math

import numpy as np

from ..model import cr3bp
from ..model.problem import CR3BP
from ..plumbing.checks import check_finite, check_integer, check_positive
from ..plumbing.errors import InputError, NumericalFailure
from ..plumbing.results import Result

#: Predicted closure error (see :meth:`orbits.series.models.SeriesModel.defect`) above which an
#: orbit carries a warning.
#: Calibration (``python benchmarks/bench_series.py --calibrate``: mu in {0.0121505856, 0.001},
#: both families, orders 3..25, eps from 0.25 to 3 estimated radii, 256 cases, true closure
#: from ``orbits.propagate(..., rtol=1e-13, atol=1e-13)``): log10(true / predicted) lies in
#: [-3.5, 0.39] (median -0.46, 95 % below 0.16) wherever the true closure is resolved (> 1e-10),
#: so the prediction exceeds the truth by less than a factor 2.5; the 58 orbits predicted below
#: 1e-4 all closed below 6.3e-5.
DEFECT_WARNING = 1e-4
#: Predicted closure error above which no orbit is returned (NumericalFailure): the defect
#: accumulated over one period reaches the orbit's own size.  In the calibration every one of
#: the 114 orbits predicted above 1 closed worse than 1e-2 (all but 2 worse than 1e-1), and the
#: orbits kept (with a warning) closed to 0.31 at worst; a threshold of 0.1 would have refused
#: 17 orbits closing better than 0.1.
DEFECT_FAILURE = 1.0
#: float64's machine epsilon: the rounding of the coordinates and field terms of order 1 about
#: L4 (see :func:`rounding_floor`).
DBL_EPSILON = float(np.finfo(float).eps)
#: Margin of :func:`rounding_floor` over T * DBL_EPSILON / |X0 - X_L4|: at amplitudes
#: 3e-15 to 1e-11, where rounding is all of it, the defect lies between 0.71 and 1.68 times
#: that on the long, short and vertical families, both masters, orders 1 to 25 and mu from
#: 3e-6 to 0.0385, so the floor bounds it.
ROUNDING_FLOOR_FACTOR = 2.0
#: Share of the amplitude (see :meth:`orbits.series.lindstedt.LindstedtSeries.sine_defect`) above
#: which the sine-secular residual is reported.
SINE_DEFECT_WARNING = 1e-8
#: Highest order built.  Time grows like order^5 (0.6-0.9 s at 60, 10 s and 260 MB at 100 on
#: one core), and at order 60 the per-order sine-secular residual of the Earth-Moon long family
#: is already about 0.2: the float64 reduced equation carries no accurate terms much beyond it.
MAX_ORDER = 60
#: Fraction of the estimated radius of convergence at which the build judges the sine-secular
#: residual: the amplitudes the series is meant for.
SINE_CHECK_FRACTION = 0.8


@dataclass(frozen=True)
class SeriesOrbit(Result):
    """One orbit evaluated from the series, in the synodic barycentric frame.

    Attributes
    ----------
    mass_ratio : float
        mu of the model the orbit comes from (places L4 and the primaries in :meth:`plot`).
    amplitude : float
        eps, first-harmonic amplitude of the master coordinate (nondimensional length).
    frequency, period : float
        w(eps) and 2 pi / w (synodic time units).
    state : ndarray (4,) or (6,)
        Synodic state at phase 0: (x, y, vx, vy) for a planar family, (x, y, z, vx, vy, vz)
        for the vertical family.
    jacobi_constant : float
        C of ``state``.
    phases : ndarray (n,) or None
        Phases tau of the samples (radians), when samples were asked for.
    trajectory : ndarray (n, 4) or (n, 6), or None
        Synodic states at ``phases`` (time ``phases / w`` after ``state``).
    warnings : tuple of str
        The model's build warnings, then the verdict's on this amplitude
        (:meth:`orbits.series.models.SeriesModel.check_amplitude`).
    defect : float
        A-posteriori error figure: the predicted closure error |X(T) - X0| / |X0 - X_L4| of
        the orbit, from its defect in the full CR3BP equations (see
        :meth:`orbits.series.models.SeriesModel.defect`).
        Warned about above 1e-4; no orbit is returned above 1 (calibration in
        :data:`DEFECT_WARNING`).
    """

    mass_ratio: float
    amplitude: float
    frequency: float
    period: float
    state: np.ndarray
    jacobi_constant: float
    phases: np.ndarray | None = None
    trajectory: np.ndarray | None = None
    warnings: tuple[str, ...] = ()
    defect: float = math.nan

    def plot(self, ax=None):
        """Draw the sampled orbit with L4 and the primaries
        (:func:`orbits.plumbing.plotting.plot_orbit`: one Axes for a planar orbit, three
        projections for a spatial one; ``ax`` the Axes to draw on, a new figure when None).

        Returns
        -------
        ndarray of matplotlib Axes

        Raises
        ------
        InputError
            If the orbit was evaluated without ``samples`` (there is no trajectory to draw).
        """
        if self.trajectory is None:
            raise InputError("plot needs a sampled orbit: evaluate it with samples > 0")
        from ..plumbing.plotting import plot_orbit

        return plot_orbit(self.trajectory, self.mass_ratio, ax=ax,
                          label=f"eps = {self.amplitude:g}")


#: Most phases an orbit is sampled at: 6 doubles a state, so 10^6 samples are 48 MB.
MAX_SAMPLES = 1_000_000


def check_samples(samples):
    """The number of samples of an orbit, an integer in [0, :data:`MAX_SAMPLES`] (memory)."""
    return check_integer("samples", samples, low=0, high=MAX_SAMPLES)


def check_order(order):
    """The series order N, an integer in [1, :data:`MAX_ORDER`]."""
    order = check_integer("order", order)
    if order > MAX_ORDER:
        raise InputError(
            f"order must be at most {MAX_ORDER}, got {order}: the build time grows like order^5 "
            f"and float64 relations carry no accurate terms much beyond order {MAX_ORDER}")
    return order


def build_warnings(series, radius, warnings, name, advice=""):
    """The warnings of a built model: those of its relations (``warnings``) and the
    sine-secular residual judged at :data:`SINE_CHECK_FRACTION` of the estimated radius, or at
    eps = 1 if that is smaller (the primaries are at distance 1 from L4: the force expansion,
    and so every series, is meant for amplitudes below it).

    Raises NumericalFailure when the radius estimate is zero (coefficients growing without
    bound).  ``advice`` ends the residual's warning (what would be more accurate).
    """
    if not radius > 0.0:
        raise NumericalFailure(f"the {name} series has a zero radius of convergence (its "
                               "coefficients grow without bound)")
    warnings = list(warnings)
    at = min(SINE_CHECK_FRACTION * radius, 1.0)
    where = (f"{SINE_CHECK_FRACTION:g} of the estimated radius of convergence" if at < 1.0 else
             "the distance of the primaries")
    sine = series.sine_defect(at)
    if sine > SINE_DEFECT_WARNING:
        warnings.append(
            f"sine-secular residual: {sine:.2e} of the amplitude at eps = {at:.3g} "
            f"({where}; relative "
            f"residual per order up to {series.relative_sine_residual():.2e}): the truncated "
            f"reduced equation is not a centre to rounding there{advice}")
    return tuple(warnings)


def rounding_floor(period, displacement):
    """The predicted closure error that float64 rounding alone gives an orbit about L4.

    The synodic coordinates of L4 and the terms of the field near it (gravity, centrifugal and
    Coriolis accelerations) are of order 1 and cancel at L4, so each is rounded to about
    ``DBL_EPSILON`` absolute; over a period T the defect's integrand holds that much whatever
    the series, relative to the orbit's size::

        floor = ROUNDING_FLOOR_FACTOR * T * DBL_EPSILON / |X0 - X_L4|.

    It grows like 1 / eps: it is the small-amplitude limit of
    :meth:`orbits.series.models.SeriesModel.defect`, which no order lowers.  The returned
    state is no better: its position is rounded about L4 likewise (L4's own float position
    misses it by about 5e-17), so an orbit whose floor exceeds :data:`DEFECT_FAILURE` cannot
    be told from L4 in float64.

    Parameters
    ----------
    period : float
        T (synodic time units).
    displacement : float
        |X0 - X_L4| (nondimensional state norm), formed without rounding L4's coordinates.
    """
    return ROUNDING_FLOOR_FACTOR * period * DBL_EPSILON / displacement


def smallest_amplitude(eps, floor):
    """The amplitude at which the rounding floor falls to :data:`DEFECT_FAILURE`, from the
    floor at a smaller amplitude eps (where the floor is proportional to 1 / eps), rounded
    up to two significant digits so that the printed value is allowed."""
    bound = eps * floor / DEFECT_FAILURE * (1.0 + 1e-9)
    unit = 10.0 ** (math.floor(math.log10(bound)) - 1)
    return math.ceil(bound / unit) * unit


def amplitude_verdict(model, amplitude, name, advice=""):
    """Validate eps for ``model`` and judge its orbit: ``(eps, warnings, defect)``.

    The orbit is refused when rounding alone would spoil it (:func:`rounding_floor` above
    :data:`DEFECT_FAILURE`: the amplitude is too small for float64 about L4, an input out of
    range) or when its predicted closure error exceeds :data:`DEFECT_FAILURE` (past the
    series' reach); it is returned with a warning when the predicted closure error exceeds
    :data:`DEFECT_WARNING` (saying whether rounding or the series limits it) or the
    sine-secular residual reaches the orbit.

    Parameters
    ----------
    model : orbits.series.models.SeriesModel
        Needs ``series``, ``defect(eps)``, ``displacement(eps)``, ``warnings``, ``order``,
        ``mass_ratio`` and ``radius_of_convergence``.
    amplitude : float
        eps > 0.
    name : str
        The family as the messages call it ('long', 'vertical', ...).
    advice : str
        Added to the advice of a refusal past the series' reach (e.g. another master axis).

    Returns
    -------
    eps : float
    warnings : tuple of str
        ``model.warnings`` followed by this amplitude's.
    defect : float

    Raises
    ------
    InputError
        eps not a finite positive number, or so small that the rounding floor exceeds
        :data:`DEFECT_FAILURE` (the message gives the smallest allowed amplitude).
    NumericalFailure
        When the predicted closure error exceeds :data:`DEFECT_FAILURE` (or the series
        frequency is not positive): the series would give a wrong orbit.
    """
    eps = check_positive("amplitude", amplitude)
    w = model.series.frequency(eps)
    if not w > 0.0:
        raise NumericalFailure(f"series frequency {w:g} is not positive at amplitude {eps:g}, "
                               f"far past the series' reach: lower the amplitude{advice}, or "
                               "continue the family numerically", amplitude=eps)
    floor = rounding_floor(2.0 * math.pi / w, model.displacement(eps))
    if floor > DEFECT_FAILURE:
        raise InputError(
            f"amplitude must be >= {smallest_amplitude(eps, floor):.2g} for the "
            f"order-{model.order} {name} series of mu = {model.mass_ratio!r}, got {eps:g}: "
            "the orbit is so close to L4 that float64 rounding of the coordinates about L4 "
            f"(relative {DBL_EPSILON:.1e}) alone predicts a closure error {floor:.2e} > "
            f"{DEFECT_FAILURE:g}, whatever the order")
    predicted = model.defect(eps)
    radius = model.radius_of_convergence
    if not predicted <= DEFECT_FAILURE:
        raise NumericalFailure(
            f"amplitude {eps:g}: the order-{model.order} {name} series orbit misses the "
            f"equations of motion by a predicted closure error {predicted:.2e} > "
            f"{DEFECT_FAILURE:g} (estimated radius of convergence {radius:.3g}); the series "
            f"would give a wrong orbit. Lower the amplitude, change the order{advice}, or "
            "continue the family numerically",
            amplitude=eps, defect=predicted, radius_of_convergence=radius)
    warnings = list(model.warnings)
    if predicted > DEFECT_WARNING:
        cause = (f", within the float64 rounding floor {floor:.2e} of an orbit this close to "
                 "L4: a larger amplitude is more accurate" if predicted <= floor else
                 " (defect of the series orbit in the equations of motion)")
        warnings.append(f"amplitude {eps:g}: predicted closure error {predicted:.2e} > "
                        f"{DEFECT_WARNING:g}{cause}; expect a poor orbit")
    sine = model.series.sine_defect(eps)
    if sine > SINE_DEFECT_WARNING:
        warnings.append(
            f"amplitude {eps:g}: the sine-secular residual is {sine:.2e} of the amplitude "
            f"(> {SINE_DEFECT_WARNING:g}): the truncated reduced equation is not a centre "
            "there to rounding")
    return eps, tuple(warnings), predicted


def estimate_radius(norms):
    """Root-test estimate of the radius of convergence of ``sum_k norms[k] eps^k``.

    Fits ``log norms[k] = a - k log(rho)`` over the upper half of k >= 2 (the first terms
    reflect the low-degree coefficients, not the singularity that limits convergence).  Norms
    that decay give an estimate above 1 (the vertical family's, limited by the primaries at
    distance 1, comes out at 1.07-1.14 at orders 25-35); inf only when no norm is positive.
    """
    ks = np.arange(len(norms))
    keep = (ks >= 2) & (norms > 0.0)
    ks, vals = ks[keep], np.log(norms[keep])
    if len(ks) == 0:
        return math.inf
    if len(ks) == 1:
        return float(np.exp(-vals[0] / (ks[0] - 1)))
    upper = ks >= max(2, ks[-1] // 2)
    if upper.sum() < 2:
        upper[-2:] = True
    slope = np.polyfit(ks[upper], vals[upper], 1)[0]
    return float(np.exp(-slope))


def equation_defect(states, rates, period, mass_ratio):
    """Predicted closure error of an approximate periodic orbit from its equation defect.

    An approximate orbit X(t), exactly periodic with period T, misses the CR3BP equations by
    ``r(t) = dX/dt - f(X)``; the true flow from X(0) then closes with error
    ``e(T) = -int_0^T Phi(T, t) r(t) dt``, so the figure (in the units of the relative closure
    error ``|X(T) - X0| / |X0 - X_L4|``, the definition of
    :meth:`orbits.series.models.SeriesModel.defect`)
    is::

        T * rms_k |r(t_k)| / |X(t_0) - X_L4|

    over equally spaced samples t_k, t_0 = 0.  Cheap (no integration) and, while the orbit is
    not strongly unstable, of the size of the closure error.

    Parameters
    ----------
    states : array_like (n, 4) or (n, 6)
        Planar (x, y, vx, vy) or spatial (x, y, z, vx, vy, vz) synodic states at equally spaced
        times over one period, the first at t = 0.
    rates : array_like, same shape
        Their time derivatives according to the approximation (synodic time units).
    period : float
        T (synodic time units).
    mass_ratio : float

    Returns
    -------
    float
    """
    s = check_finite("states", states)
    r = check_finite("rates", rates)
    period = check_positive("period", period)
    if s.ndim != 2 or s.shape[-1] not in (4, 6) or r.shape != s.shape:
        raise InputError(f"states and rates must both have shape (n, 4) or (n, 6), got "
                         f"{s.shape} and {r.shape}")
    model = CR3BP(cr3bp.check_mass_ratio(mass_ratio), s.shape[-1] // 2)
    f = model.field(s)
    size = model.distance_from_equilibrium(s[0])
    if not size > 0.0:
        raise InputError("states[0] must differ from L4 (the closure error is relative to it)")
    return float(period * math.sqrt(np.mean(np.sum((r - f) ** 2, axis=1))) / size)
