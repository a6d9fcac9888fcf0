"""The torus through a given state: its amplitudes and phases by Newton on the series.

The amplitudes and phases of the torus whose series passes through a given synodic state are
found by Newton's method on the series in the complex amplitudes ``a_j = eps_j e^(i theta_j)``
(no polar singularity at eps_j = 0), from the linear modal projection ``a_j = c_j``
(:func:`.torus_verdict.modal_rows`); the square case only (as many master modes as the state
has degrees of freedom: long and short for a planar state, all three for a spatial one).  With
``check`` the state is integrated and its frequencies, amplitudes and phases measured by NAFF
(:mod:`.torus_verdict`).
"""

from dataclasses import dataclass
import math

import numpy as np

from ..integrate.limits import VERIFY_ATOL, VERIFY_RTOL
from ..model import cr3bp
from ..plumbing.checks import check_finite, check_flag, check_positive, check_tolerance
from ..plumbing.errors import InputError, NumericalFailure
from ..plumbing.results import Result
from .torus_verdict import (NAFF_PERIODS, analysis, check_model, measured_modes, modal_rows,
                            principal_coordinates)

__all__ = ["TorusFit", "fit_torus"]

#: Newton on the series: most iterations, the relative residual at which it stops, and the
#: largest it accepts (a state given to 16 digits is met to a few 1e-16 when it converges).
NEWTON_ITERATIONS = 40
NEWTON_TOLERANCE = 1e-13
NEWTON_ACCEPT = 1e-11
#: Distance from L4 (nondimensional) beyond which a state is not "near L4": the primaries
#: are at distance 1, where the force expansion and so every series diverges.
MAX_DISTANCE = 0.5


# --------------------------------------------------------------------------------------------
# the torus through a given state
# --------------------------------------------------------------------------------------------
#: The astronomical names of the mode amplitudes of a Trojan's torus.
ELEMENT_NAMES = {"long": "libration", "short": "epicycle", "vertical": "inclination"}


@dataclass(frozen=True)
class TorusFit(Result):
    """The torus through a given state (module docs).

    Attributes
    ----------
    mass_ratio : float
    modes : tuple of str
    order : int
    state : ndarray (4,) or (6,)
        The given synodic state (nondimensional).
    amplitudes : ndarray (m,)
        eps_j of the torus through it (nondimensional length): for a Trojan the libration
        (long), epicycle (short) and inclination (vertical) amplitudes, first harmonics of
        the tangential principal-axis coordinate (long, short) and of z (vertical).
    angles : ndarray (m,)
        theta_j of the state on the torus (radians, in (-pi, pi]).
    frequencies : ndarray (m,)
        omega_j of the series at these amplitudes (synodic angular frequencies).
    residual : float
        |X_series(eps, theta) - state| / |state - X_L4| after Newton.
    iterations : int
    defect : float
        The torus' predicted error figure.
    jacobi_constant : float
        C of the state.
    measured_frequencies, measured_amplitudes, measured_angles : ndarray (m,) or None
        NAFF of the integrated state (with ``check``): frequencies, first-harmonic
        amplitudes and the phases at t = 0 (NaN for a mode not measured,
        :func:`measured_modes`).
    analysis_time : float
        Length of that integration (NaN without ``check``).
    warnings : tuple of str
    """

    mass_ratio: float
    modes: tuple[str, ...]
    order: int
    state: np.ndarray
    amplitudes: np.ndarray
    angles: np.ndarray
    frequencies: np.ndarray
    residual: float
    iterations: int
    defect: float
    jacobi_constant: float
    measured_frequencies: np.ndarray | None = None
    measured_amplitudes: np.ndarray | None = None
    measured_angles: np.ndarray | None = None
    analysis_time: float = math.nan
    warnings: tuple[str, ...] = ()

    @property
    def periods(self):
        """2 pi / omega_j (synodic time units)."""
        return 2.0 * math.pi / self.frequencies

    @property
    def elements(self):
        """``{'libration': eps_long, 'epicycle': eps_short, 'inclination': eps_vertical}``
        for the modes present (nondimensional length)."""
        return {ELEMENT_NAMES[n]: float(e) for n, e in zip(self.modes, self.amplitudes)}

    def to_dict(self):
        return super().to_dict() | {"elements": self.elements,
                                    "periods": self.periods.tolist()}


def _series_and_jacobian(model, a):
    """The principal state (2d,) of the series at complex amplitudes ``a`` (m,) and its
    derivatives with respect to (Re a, Im a), (2d, 2m)."""
    m = len(model.modes)
    exps = model.exponents
    p, q = exps[:, :m], exps[:, m:]
    b = np.conj(a)
    mono = np.prod(a[None, :] ** p, axis=1) * np.prod(b[None, :] ** q, axis=1)
    c = model.state_coefficients
    value = (c @ mono).real
    jac = np.empty((c.shape[0], 2 * m))
    for j in range(m):
        lower = p.copy()
        lower[:, j] = np.maximum(lower[:, j] - 1, 0)
        d_mono = p[:, j] * np.prod(a[None, :] ** lower, axis=1) * np.prod(b[None, :] ** q, axis=1)
        g = c @ d_mono   # d X / d a_j; d X / d b_j is its conjugate on the real torus
        jac[:, j], jac[:, m + j] = 2.0 * g.real, -2.0 * g.imag
    return value, jac


def fit_torus(model, state, check=False, periods=NAFF_PERIODS, rtol=VERIFY_RTOL,
              atol=VERIFY_ATOL):
    """The torus of ``model`` through a synodic state: amplitudes and phases by Newton.

    Parameters
    ----------
    model : orbits.series.torus.TorusModel
        With as many master modes as the state has degrees of freedom: ('long', 'short')
        in any order for a planar state, all three modes for a spatial one.
    state : array_like (4,) or (6,)
        Synodic barycentric state (x, y, vx, vy) or (x, y, z, vx, vy, vz), nondimensional,
        within 0.5 of L4.
    check : bool
        Also integrate the state over ``periods`` longest periods and measure its
        frequencies, amplitudes and phases by NAFF.
    periods : float
        Length of that analysis in longest periods (default 1000).
    rtol, atol : float
        Integrator tolerances of the analysis.

    Returns
    -------
    TorusFit

    Raises
    ------
    InputError
        A state of the wrong shape or dimension for the modes, non-finite, or not within 0.5
        of L4.
    NumericalFailure
        Newton does not converge (the state is too far from L4 for the series, or the series
        does not pass through it), or the torus found is past the series' reach.
    """
    check_model(model)
    check = check_flag("check", check)
    periods = check_positive("periods", periods)
    rtol, atol = check_tolerance("rtol", rtol), check_tolerance("atol", atol)
    mu = model.mass_ratio
    x = check_finite("state", state)
    d = model.dimension
    m = len(model.modes)
    if x.shape not in ((4,), (6,)):
        raise InputError(f"state must have 4 (x, y, vx, vy) or 6 (x, y, z, vx, vy, vz) "
                         f"components, got shape {x.shape}")
    if x.shape[0] != 2 * m or 2 * d != x.shape[0]:
        need = "'long' and 'short'" if x.shape[0] == 4 else "'long', 'short' and 'vertical'"
        raise InputError(f"a state of {x.shape[0]} components needs the modes {need} (one "
                         f"amplitude and phase per degree of freedom), got modes "
                         f"{', '.join(model.modes)}")
    target = principal_coordinates(x, mu)
    size = float(np.linalg.norm(target))
    if not size <= MAX_DISTANCE:
        raise InputError(f"state must lie within {MAX_DISTANCE:g} of L4 (nondimensional state "
                         f"norm; the primaries are at distance 1), got {size:.3g}")
    if size == 0.0:
        raise InputError("state is L4 itself: there is no torus through it (every amplitude 0)")
    w = modal_rows(mu, model.modes)
    a = w @ target
    best, residual, iterations = a, math.inf, 0
    with np.errstate(over="ignore", invalid="ignore"):
        for iterations in range(1, NEWTON_ITERATIONS + 1):
            value, jac = _series_and_jacobian(model, a)
            miss = value - target
            norm = float(np.linalg.norm(miss)) / size
            if not math.isfinite(norm):
                break
            if norm < residual:
                best, residual = a, norm
            if norm <= NEWTON_TOLERANCE:
                break
            try:
                step = np.linalg.solve(jac, -miss)
            except np.linalg.LinAlgError:
                break
            a = a + step[:m] + 1j * step[m:]
            if not np.all(np.isfinite(a)) or np.max(np.abs(a)) > 1.0:
                break
    if not residual <= NEWTON_ACCEPT:
        raise NumericalFailure(
            f"Newton on the order-{model.order} series of {', '.join(model.modes)} did not "
            f"reach the state (relative residual {residual:.2e} after {iterations} "
            "iterations): the state is too far from L4 for this series; a state closer to L4 "
            "or another order may do", residual=residual, iterations=iterations)
    eps, theta = np.abs(best), np.angle(best)
    torus = model.torus(eps, theta[None, :])   # refuses a torus past the series' reach
    fields = dict(mass_ratio=mu, modes=model.modes, order=model.order, state=x, amplitudes=eps,
                  angles=theta, frequencies=torus.frequencies, residual=residual,
                  iterations=iterations, defect=torus.defect,
                  jacobi_constant=float(cr3bp.jacobi_constant(x, mu)),
                  warnings=torus.warnings)
    if check:
        f, amp, phase, duration, _ = analysis(model, x, torus.frequencies, periods, rtol,
                                               atol, measured_modes(eps))
        fields.update(measured_frequencies=f, measured_amplitudes=amp, measured_angles=phase,
                      analysis_time=duration)
    return TorusFit(**fields)
