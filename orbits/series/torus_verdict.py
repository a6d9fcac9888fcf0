"""The a-posteriori verdict on a series torus: invariance by integration, frequencies by NAFF.

Invariance error.  Points ``X(theta_k)`` of the series torus on a grid of angles are
integrated by the package's Taylor integrator (:func:`orbits.integrate.propagate_batch`) over
a time t and compared with the series at the advanced angles ``theta_k + omega t``::

    invariance_error = max_k |Phi_t(X(theta_k)) - X(theta_k + omega t)| / rms_k |X(theta_k) - X_L4|

relative to the torus' size, the convention of the periodic orbits' closure error (at t one
period of a periodic orbit it is its closure error).  It measures the shape and the
frequencies together: a frequency off by d omega shows as ``|d omega| t`` times the size.

Frequency analysis.  One state of the torus is integrated over many periods and sampled at
equal steps; the complex linear modal coordinate ``c_j = (V^-1 X)_j`` of each master mode
(V the eigenvectors of the linear flow about L4, :func:`orbits.series.torus_relations.mode_vector`,
so ``c_j = eps_j e^(i theta_j) + O(eps^2)``) is analysed by NAFF (Laskar's numerical analysis
of the fundamental frequencies, Hann-windowed; the implementation of the ``nafflib`` package):
the line nearest the series frequency among the strongest three is mode j's measured
frequency.  Its amplitude is measured on the mode's amplitude coordinate (xi for a planar
mode, zeta for the vertical one), whose first harmonic in ``theta_j`` is ``eps_j cos theta_j``
by the series' convention: twice the modulus of the windowed Fourier coefficient at the
measured frequency is the measured ``eps_j``, its argument ``theta_j`` at t = 0.

Status.  The rule of the series orbits (:data:`orbits.series.verdict.DEFECT_WARNING`,
:data:`~orbits.series.verdict.DEFECT_FAILURE`) on the larger of the invariance error and the
largest relative frequency error: 'ok' up to 1e-4, 'poor' up to 1, 'failed' above (or when
an integration fails).

The torus through a given state is :mod:`.torus_fit`.
"""

import dataclasses
from dataclasses import dataclass
import itertools
import math

import numpy as np

from ..integrate import propagate, propagate_batch
from ..integrate.limits import VERIFY_ATOL, VERIFY_RTOL
from ..model import cr3bp
from ..plumbing.checks import (check_finite, check_integer, check_positive)
from ..plumbing.errors import InputError, NumericalFailure
from ..plumbing.results import Result, issue_warnings
from .expansion import force_expansion
from .modes import linear_frequencies
from .torus_relations import AMPLITUDE_COORDINATE, MODE_NAMES, mode_vector
from .verdict import DEFECT_FAILURE, DEFECT_WARNING

__all__ = ["TorusVerdict", "angle_grid", "invariance_error", "measure_frequencies",
           "verify_torus"]

#: Angles per mode of the default invariance grid (256 points for two masters, 216 for three).
GRID = {1: 32, 2: 16, 3: 6}
#: Most grid points integrated (time: each is one integration).
MAX_GRID_POINTS = 100_000
#: Default length of the frequency analysis, in longest periods (the issue's target: the
#: NAFF frequencies of a 1,000-period integration).
NAFF_PERIODS = 1000
#: Samples per shortest period of the analysed trajectory: the Nyquist frequency is 16
#: times the highest master frequency, so only harmonics |k| > 16 (amplitude eps^17) alias.
SAMPLES_PER_PERIOD = 32
#: Most samples of the analysed trajectory (memory: 6 doubles each, 96 MB at the bound).
MAX_SAMPLES = 2_000_000
#: Order p of the Hann window (1 + cos)^p of the frequency analysis (nafflib's default).
WINDOW_ORDER = 2
#: Lines extracted per modal signal; the one nearest the series frequency is the mode's.
LINES = 3
# A mode is measured when its amplitude is at least the square of the largest: the other
# lines of its modal coordinate, harmonics of the other modes, are of that size.
def measured_modes(amplitudes):
    """True for the modes whose frequency the analysis measures (see above)."""
    eps = np.asarray(amplitudes, dtype=float)
    top = float(np.max(eps))
    return (eps > 0.0) & (eps >= top * top)


STATUSES = ("ok", "poor", "failed")


def status_of(figure):
    """'ok', 'poor' or 'failed' by the series orbits' thresholds (1e-4, 1)."""
    if not figure <= DEFECT_FAILURE:
        return "failed"
    return "poor" if figure > DEFECT_WARNING else "ok"


def angle_grid(count, m):
    """The ``count^m`` angles ``2 pi (k_1, .., k_m) / count`` (radians), (count^m, m)."""
    axis = 2.0 * math.pi * np.arange(count) / count
    return np.array(list(itertools.product(axis, repeat=m)), dtype=float).reshape(-1, m)


def check_grid(grid, m):
    count = GRID[m] if grid is None else check_integer("grid", grid, 1)
    if count ** m > MAX_GRID_POINTS:
        raise InputError(f"grid must be at most {int(MAX_GRID_POINTS ** (1.0 / m))} angles per "
                         f"mode for {m} modes ({MAX_GRID_POINTS} points: each one is "
                         f"integrated), got {grid}")
    return count


def principal_coordinates(states, mu):
    """Synodic states (..., 2d) in the principal-axis frame about L4 (tangential master)."""
    return cr3bp.principal_transform(np.asarray(states, dtype=float), mu, "tangential")


def invariance_error(model, amplitudes, time=None, grid=None, rtol=VERIFY_RTOL,
                     atol=VERIFY_ATOL, workers=None):
    """The integrated invariance error of the torus of ``amplitudes`` (module docs).

    Parameters
    ----------
    model : orbits.series.torus.TorusModel
    amplitudes : sequence of float
        eps_j >= 0, one per mode (nondimensional length), not all zero.
    time : float, optional
        t > 0 (synodic time units); default one longest period of the torus.
    grid : int, optional
        Angles per mode (default :data:`GRID`); ``grid^m`` points.
    rtol, atol : float
        Integrator tolerances (default those of the package's verification).
    workers : int, optional
        Threads of the batch integration (default: the usable cores).

    Returns
    -------
    max_error, rms_error : float
        Largest and rms miss over the grid, relative to the rms distance of the grid from L4;
        inf when an integration fails.
    """
    eps = _amplitudes(model, amplitudes)
    w = model._frequencies(eps)
    t = 2.0 * math.pi / float(np.min(w)) if time is None else check_positive("time", time)
    theta = angle_grid(check_grid(grid, len(model.modes)), len(model.modes))
    start = model.principal_state(eps, theta)
    states = model._to_synodic(start)
    run = propagate_batch(states, t, model.mass_ratio, rtol=rtol, atol=atol,
                          raise_on_failure=False, workers=workers)
    size = math.sqrt(float(np.mean(np.sum(start ** 2, axis=-1))))
    if not run.ok:
        return math.inf, math.inf
    later = model.principal_state(eps, theta + t * w)
    miss = np.sqrt(np.sum((principal_coordinates(run.states, model.mass_ratio) - later) ** 2, axis=-1))
    return float(np.max(miss) / size), float(np.sqrt(np.mean(miss ** 2)) / size)


def _amplitudes(model, amplitudes):
    eps = model.check_amplitudes(amplitudes)
    if not np.any(eps > 0.0):
        raise InputError("amplitudes must not all be 0 (the torus is then L4 itself: there "
                         "is nothing to verify)")
    return eps


def modal_rows(mass_ratio, modes):
    """Rows ``W`` (m, 2d) of ``V^-1`` giving the complex linear modal coordinates
    ``c_j = W_j . X`` of the principal-axis state X for the modes (``c_j = eps_j
    e^(i theta_j)`` on the linear torus)."""
    d = 3 if "vertical" in modes else 2
    expansion = force_expansion(mass_ratio, 1, "tangential", d)
    freqs = linear_frequencies(expansion)
    names = MODE_NAMES[:d]
    vecs = np.array([mode_vector(n, expansion.stiffnesses, freqs[n]) for n in names]).T
    inverse = np.linalg.inv(np.concatenate([vecs, np.conj(vecs)], axis=1))
    return inverse[[names.index(n) for n in modes]]


def hann(count, order=WINDOW_ORDER):
    """Hann window ``(1 - cos(2 pi k / count))^order`` on k = 0..count-1, mean 1."""
    w = (1.0 - np.cos(2.0 * math.pi * np.arange(count) / count)) ** order
    return w / np.mean(w)


def measure_frequencies(times, principal, mass_ratio, modes, guesses):
    """NAFF frequencies and first-harmonic amplitudes of the master modes (module docs).

    Parameters
    ----------
    times : ndarray (n,)
        Equally spaced sample times (synodic units), n >= 64.
    principal : ndarray (n, 2d)
        Principal-axis states about L4 at ``times``.
    mass_ratio : float
    modes : tuple of str
    guesses : ndarray (m,)
        Series frequencies: the line nearest each is the mode's; a mode whose guess is NaN
        is not measured.

    Returns
    -------
    frequencies, amplitudes, phases : ndarray (m,)
        Measured omega_j (synodic angular frequency), eps_j and theta_j at ``times[0]``
        (radians); NaN for the modes not measured.
    """
    import nafflib

    t = check_finite("times", times)
    principal = check_finite("principal", principal)
    d = 3 if "vertical" in modes else 2
    if t.ndim != 1 or len(t) < 64 or principal.shape != (len(t), 2 * d):
        raise InputError(f"times must be n >= 64 sample times and principal their states, "
                         f"shape (n, {2 * d}), got shapes {t.shape} and {principal.shape}")
    dt = float(t[1] - t[0])
    if not (dt > 0.0 and np.allclose(np.diff(t), dt, rtol=1e-9, atol=0.0)):
        raise InputError("times must be equally spaced and increasing")
    signals = principal @ modal_rows(mass_ratio, modes).T
    window = hann(len(t))
    m = len(modes)
    freq, amp, phase = (np.full(m, math.nan) for _ in range(3))
    for j, name in enumerate(modes):
        if not math.isfinite(guesses[j]):
            continue
        _, lines = nafflib.harmonics(np.ascontiguousarray(signals[:, j]), num_harmonics=LINES,
                                     window_order=WINDOW_ORDER)
        omegas = 2.0 * math.pi * np.asarray(lines, dtype=float) / dt
        omegas = omegas[np.isfinite(omegas)]
        if not len(omegas):
            continue
        freq[j] = omegas[np.argmin(np.abs(omegas - guesses[j]))]
        coordinate = principal[:, AMPLITUDE_COORDINATE[name]]
        coefficient = np.mean(window * coordinate * np.exp(-1j * freq[j] * (t - t[0])))
        amp[j], phase[j] = 2.0 * abs(coefficient), math.remainder(np.angle(coefficient),
                                                                   2.0 * math.pi)
    return freq, amp, phase


def analysis(model, state, frequencies, periods, rtol, atol, measure):
    """Integrate ``state`` over ``periods`` longest periods and measure the frequencies of
    the modes where ``measure`` is True: ``(frequencies, amplitudes, phases, duration,
    samples)``."""
    periods = check_positive("periods", periods)
    w = np.asarray(frequencies, dtype=float)
    duration = periods * 2.0 * math.pi / float(np.min(w[measure]))
    dt = 2.0 * math.pi / float(np.max(w[measure])) / SAMPLES_PER_PERIOD
    count = int(duration / dt) + 1
    if count > MAX_SAMPLES:
        raise InputError(f"periods must be at most {periods * MAX_SAMPLES / count:.4g} for "
                         f"this torus ({MAX_SAMPLES} samples, {SAMPLES_PER_PERIOD} per shortest "
                         f"period: memory), got {periods:g}")
    if count < 64:
        raise InputError(f"periods must give at least 64 samples ({SAMPLES_PER_PERIOD} per "
                         f"shortest period), got {periods:g}")
    times = dt * np.arange(count)
    run = propagate(state, times[-1], model.mass_ratio, rtol=rtol, atol=atol, times=times)
    principal = principal_coordinates(run.trajectory, model.mass_ratio)
    guesses = np.where(measure, w, math.nan)
    f, a, p = measure_frequencies(times, principal, model.mass_ratio, model.modes, guesses)
    return f, a, p, float(times[-1]), count


@dataclass(frozen=True)
class TorusVerdict(Result):
    """The a-posteriori verdict on a series torus (module docs).

    Attributes
    ----------
    mass_ratio : float
    modes : tuple of str
    order : int
    amplitudes : ndarray (m,)
        eps_j (nondimensional length).
    frequencies : ndarray (m,)
        omega_j of the series (synodic angular frequencies).
    defect : float
        The torus' predicted error figure (:attr:`orbits.series.torus.TorusState.defect`).
    time : float
        Time over which the grid is integrated (synodic units).
    grid_points : int
    invariance_error, invariance_rms : float
        Largest and rms relative miss over the grid (inf: an integration failed).
    measured_frequencies : ndarray (m,)
        NAFF frequencies (NaN for a mode not measured: of amplitude 0, or below the square
        of the largest, :func:`measured_modes`).
    frequency_errors : ndarray (m,)
        ``|measured - series| / series``.
    measured_amplitudes : ndarray (m,)
        First-harmonic amplitudes measured on the integrated trajectory.
    analysis_time : float
        Length of the analysed integration (synodic units).
    analysis_samples : int
    status : {'ok', 'poor', 'failed'}
        By the larger of the invariance error and the largest frequency error.
    message : str
        Why, in one sentence.
    warnings : tuple of str
    """

    mass_ratio: float
    modes: tuple[str, ...]
    order: int
    amplitudes: np.ndarray
    frequencies: np.ndarray
    defect: float
    time: float
    grid_points: int
    invariance_error: float
    invariance_rms: float
    measured_frequencies: np.ndarray
    frequency_errors: np.ndarray
    measured_amplitudes: np.ndarray
    analysis_time: float
    analysis_samples: int
    status: str
    message: str = ""
    warnings: tuple[str, ...] = ()

    @property
    def figure(self):
        """The figure the status is judged on: the larger of the invariance error and the
        largest frequency error."""
        errors = self.frequency_errors[np.isfinite(self.frequency_errors)]
        return max(self.invariance_error, float(np.max(errors)) if len(errors) else 0.0)


def verify_torus(model, amplitudes, time=None, grid=None, periods=NAFF_PERIODS, angles=None,
                 rtol=VERIFY_RTOL, atol=VERIFY_ATOL, workers=None):
    """The a-posteriori verdict on the torus of ``amplitudes`` (module docs).

    Parameters
    ----------
    model : orbits.series.torus.TorusModel
    amplitudes : sequence of float
        eps_j >= 0 (nondimensional length), one per mode, not all zero.
    time : float, optional
        Integration time of the invariance grid (default one longest period).
    grid : int, optional
        Angles per mode of the invariance grid (default :data:`GRID`).
    periods : float
        Length of the frequency analysis in longest periods (default 1000).
    angles : sequence of float (m,), optional
        theta of the analysed trajectory's initial state (default 0).
    rtol, atol : float
        Integrator tolerances.
    workers : int, optional
        Threads of the batch integration.

    Returns
    -------
    TorusVerdict
        Its warnings: the model's, the torus' (predicted error above 1e-4) and the verdict's
        when 'poor', the last two also issued as
        :class:`~orbits.plumbing.errors.SeriesWarning`; 'failed' is returned, not raised (the
        caller decides).

    Raises
    ------
    InputError
        Bad parameters.
    NumericalFailure
        The series torus itself is refused (predicted error above 1).
    """
    import warnings as _warnings

    from ..plumbing.errors import SeriesWarning

    check_model(model)
    eps = _amplitudes(model, amplitudes)
    m = len(model.modes)
    theta0 = np.zeros((1, m)) if angles is None else model._angles(
        np.reshape(check_finite("angles", angles), (1, -1)))
    with _warnings.catch_warnings():
        _warnings.simplefilter("ignore", SeriesWarning)  # issued once, below
        torus = model.torus(eps, theta0)
    w = torus.frequencies
    t = 2.0 * math.pi / float(np.min(w)) if time is None else check_positive("time", time)
    count = check_grid(grid, m)
    inv_max, inv_rms = invariance_error(model, eps, t, count, rtol, atol, workers)
    measure = measured_modes(eps)
    failure = ""
    try:
        f, a, _, duration, samples = analysis(model, torus.states[0], w, periods, rtol, atol,
                                               measure)
    except NumericalFailure as exc:
        f, a, duration, samples = np.full(m, math.nan), np.full(m, math.nan), math.nan, 0
        failure = f"the analysed trajectory failed: {exc}"
    errors = np.abs(f - w) / w
    verdict = TorusVerdict(model.mass_ratio, model.modes, model.order, eps, w, torus.defect, t,
                           count ** m, inv_max, inv_rms, f, errors, a, duration, samples, "ok")
    figure = verdict.figure
    status = "failed" if failure or not math.isfinite(inv_max) else status_of(figure)
    if np.any(measure & ~np.isfinite(f)) and not failure:
        status, failure = "failed", "NAFF found no line near a series frequency"
    where = ", ".join(f"eps_{n} = {e:g}" for n, e in zip(model.modes, eps))
    message = failure or (
        f"invariance error {inv_max:.2e} over t = {t:.6g}, frequencies within "
        f"{np.nanmax(errors):.2e} (relative) of the series: {status}")
    extra = []
    if status == "poor":
        extra.append(f"torus at {where}: measured error {figure:.2e} above "
                     f"{DEFECT_WARNING:g} (poor)")
    # the build's warnings were issued by the build; this torus' and the verdict's are now
    fresh = tuple(w for w in torus.warnings if w not in model.warnings) + tuple(extra)
    issue_warnings(fresh, SeriesWarning, stacklevel=3)
    return dataclasses.replace(verdict, status=status, message=message,
                               warnings=torus.warnings + tuple(extra))


def check_model(model):
    """InputError unless ``model`` is a built :class:`~orbits.series.torus.TorusModel`."""
    from .torus import TorusModel

    if not isinstance(model, TorusModel):
        raise InputError(f"model must be a TorusModel (from orbits.build_torus_model), got "
                         f"{type(model).__name__}")
