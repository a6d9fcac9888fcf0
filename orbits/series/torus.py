"""The built torus model of several L4 modes: quasi-periodic motion about L4.

:func:`build_torus_model` runs the chain once for a (mass ratio, master modes, order)::

    force expansion (orbits.series.expansion; spatial when the vertical mode is a master)
    -> invariant relations of the slaves (orbits.series.torus_relations) -> reduced m-DOF
    equations -> Lindstedt-Poincare series in m frequencies (orbits.series.torus_lindstedt)
    -> TorusModel

and :meth:`TorusModel.torus` evaluates the torus of any amplitudes without rebuilding.

Amplitudes ``eps_j`` are the first-harmonic amplitudes of the angle ``theta_j`` in each mode's
amplitude coordinate: the tangential principal-axis coordinate xi for the long and short
modes, z for the vertical one (nondimensional length); ``theta_j = 0`` is that harmonic's
maximum.  With one non-zero amplitude the torus is the periodic orbit of that family, the same
as :func:`orbits.series.models.build_model` gives.  Order N means relations, reduced equations
and the torus to total degree N in the amplitudes, the frequencies to eps^(N - 1).

Each torus carries an error figure of its own, :attr:`TorusState.defect`: the equation
defect of the series torus in the full CR3BP equations over a grid of angles, times the
longest of its periods, relative to the torus' size (the figure of the periodic series,
:meth:`orbits.series.models.SeriesModel.defect`, with the torus' grid in place of the orbit's
samples).  It is judged by the same thresholds, warning above 1e-4 and refusing above 1.
Calibrated against the integrated invariance error over one longest period
(:func:`orbits.series.torus_verdict.invariance_error`; ``python benchmarks/bench_torus.py
--calibrate``: Earth-Moon and Sun-Jupiter, the four master sets of two and three modes,
orders 3-15, amplitudes 0.005-0.35, 256 cases): where the invariance error is resolved
(> 1e-11) it is 0.06 to 2.4 times the defect (median 0.27) for the tori predicted below
1e-4, all of which were invariant to better than 1e-4; between 1e-4 and 1 the ratio reaches 9
(Earth-Moon long and short modes at eps = 0.2, near their 1:3 commensurability), so a torus
predicted poor may be useless: :func:`orbits.series.torus_verdict.verify_torus` measures it.
"""

from dataclasses import dataclass
import itertools
import math

import numpy as np

from ..model import cr3bp
from ..model.problem import CR3BP
from ..plumbing.checks import check_finite, check_integer, check_number
from ..plumbing.errors import InputError, NumericalFailure, SeriesWarning
from ..core.registries import load_registries
from ..plumbing.results import Result, array_field, issue_warnings
from .expansion import force_expansion
from .graded import graded_basis
from .torus_lindstedt import (fourier_terms, frequency_series, torsion_matrix,
                              torus_lindstedt)
from .small_divisors import SmallDivisor
from .torus_relations import MasterSet, build_torus_relations, max_order
from .verdict import DEFECT_FAILURE, DEFECT_WARNING

__all__ = ["TorusModel", "TorusState", "build_torus_model"]

#: Angles per master mode of the grid the defect is sampled on (8^3 = 512 points for three
#: masters): the torus' harmonics up to the order are not resolved, but the defect is a
#: smooth function of the angles, dominated by its lowest harmonics.
DEFECT_GRID = {1: 64, 2: 16, 3: 8}
#: Most angle points a torus is evaluated at: 6 doubles a state, so 10^6 points are 48 MB.
MAX_POINTS = 1_000_000


@dataclass(frozen=True)
class TorusState(Result):
    """The torus of given amplitudes, at given angles, in the synodic barycentric frame.

    Attributes
    ----------
    mass_ratio : float
    modes : tuple of str
    amplitudes : ndarray (m,)
        eps_j (nondimensional length), in the order of ``modes``.
    frequencies : ndarray (m,)
        omega_j(eps) (synodic angular frequencies).
    angles : ndarray (n, m)
        theta (radians) of the states.
    states : ndarray (n, 4) or (n, 6)
        Synodic states (x, y, vx, vy) with planar masters only, (x, y, z, vx, vy, vz) with
        the vertical mode; the state at angles theta evolves to the one at theta + omega t.
    jacobi_constant : float
        C of the first state (constant on the torus up to the series' error).
    defect : float
        Predicted error figure of the torus (module docs).
    divisors : tuple of SmallDivisor
        The model's small divisors, smallest first.
    warnings : tuple of str
        The model's build warnings, then those on these amplitudes.
    """

    mass_ratio: float
    modes: tuple[str, ...]
    amplitudes: np.ndarray
    frequencies: np.ndarray
    angles: np.ndarray
    states: np.ndarray
    jacobi_constant: float
    defect: float
    divisors: tuple[SmallDivisor, ...] = ()
    warnings: tuple[str, ...] = ()

    @property
    def periods(self):
        """2 pi / omega_j (synodic time units)."""
        return 2.0 * math.pi / self.frequencies


@dataclass(frozen=True)
class TorusModel(Result):
    """A built torus model of m master modes; see :func:`build_torus_model`.

    Attributes
    ----------
    mass_ratio : float
    modes : tuple of str
        The master modes, in the order of the amplitudes and angles.
    order : int
    linear_frequencies : ndarray (m,)
    exponents : ndarray (n_monomials, 2m) of int
        The monomials ``a^p b^q`` (``a_j = eps_j e^(i theta_j)``, ``b_j = eps_j
        e^(-i theta_j)``): the Fourier-Taylor terms ``eps^(p + q) e^(i (p - q) . theta)``.
    state_coefficients : ndarray (2d, n_monomials), complex
        The principal-axis state (xi, eta[, zeta], then their velocities) on the torus: each
        component ``sum_n c[n] a^p b^q``, real.
    frequency_exponents : ndarray (n_r, m) of int
    frequency_coefficients : ndarray (n_r, m)
        ``omega_j(eps) = sum_r frequency_coefficients[r, j] eps^(2 frequency_exponents[r])``.
    frequency_residual : float
        Largest imaginary part met in a frequency coefficient, relative: rounding on a torus.
    divisors : tuple of SmallDivisor
        Every small divisor of the relations and the series, smallest first.
    warnings : tuple of str
    """

    mass_ratio: float
    modes: tuple[str, ...]
    order: int
    linear_frequencies: np.ndarray
    exponents: np.ndarray = array_field(np.int64)
    state_coefficients: np.ndarray = array_field(complex)
    frequency_exponents: np.ndarray = array_field(np.int64)
    frequency_coefficients: np.ndarray = array_field(float)
    frequency_residual: float = 0.0
    divisors: tuple[SmallDivisor, ...] = ()
    warnings: tuple[str, ...] = ()

    @property
    def dimension(self):
        """3 with the vertical mode, else 2."""
        return self.state_coefficients.shape[0] // 2

    @property
    def smallest_divisor(self):
        """The smallest :class:`SmallDivisor` (None for order 1)."""
        return self.divisors[0] if self.divisors else None

    def check_amplitudes(self, amplitudes):
        """The amplitudes as an array (m,), each finite and >= 0, or InputError."""
        m = len(self.modes)
        try:
            values = list(amplitudes)
        except TypeError:
            values = None
        if values is None or len(values) != m:
            raise InputError(f"amplitudes must be {m} numbers, one per mode of "
                             f"{', '.join(self.modes)}, got {amplitudes!r}")
        return np.array([check_number(f"amplitudes[{j}]", v, low=0.0)
                         for j, v in enumerate(values)])

    def _angles(self, angles):
        m = len(self.modes)
        if angles is None:
            return np.zeros((1, m))
        theta = check_finite("angles", angles)
        if theta.ndim == 1 and m == 1 and theta.shape[0] != 1:
            theta = theta[:, None]
        theta = np.atleast_2d(theta)
        if theta.ndim != 2 or theta.shape[1] != m:
            raise InputError(f"angles must have shape (n, {m}) (one angle per mode), got shape "
                             f"{np.shape(angles)}")
        if theta.shape[0] > MAX_POINTS:
            raise InputError(f"angles must hold at most {MAX_POINTS} points (memory), got "
                             f"{theta.shape[0]}")
        return theta

    def frequencies(self, amplitudes):
        """omega_j(eps) (synodic angular frequencies), truncated at eps^(order - 1)."""
        eps = self.check_amplitudes(amplitudes)
        return self._frequencies(eps)

    def _frequencies(self, eps):
        return frequency_series(self.frequency_exponents, self.frequency_coefficients, eps)

    def torsion(self):
        """``T[j, k] = d omega_j / d(eps_k^2)`` at eps = 0 (m, m): the frequency-amplitude
        coefficients of the fourth-order normal form, in amplitudes."""
        return torsion_matrix(self.frequency_exponents, self.frequency_coefficients)

    def _terms(self, eps, theta):
        return fourier_terms(self.exponents, eps, theta)

    def principal_state(self, amplitudes, angles=None):
        """Principal-axis states (n, 2d) about L4 at angles (n, m) (radians)."""
        eps, theta = self.check_amplitudes(amplitudes), self._angles(angles)
        terms, _ = self._terms(eps, theta)
        return (terms @ self.state_coefficients.T).real

    def _principal_rates(self, eps, theta):
        terms, k = self._terms(eps, theta)
        rate = 1j * (k @ self._frequencies(eps))
        return ((terms * rate) @ self.state_coefficients.T).real

    def _to_synodic(self, principal):
        return cr3bp.principal_transform(principal, self.mass_ratio, "tangential",
                                         inverse=True)

    def state(self, amplitudes, angles=None):
        """Synodic states (n, 2d) at angles (n, m) (radians); default the angles 0."""
        return self._to_synodic(self.principal_state(amplitudes, angles))

    def defect(self, amplitudes):
        """The torus' predicted error figure at eps (module docs): ``T_max * rms |dX/dt -
        f(X)| / rms |X - X_L4|`` over a grid of angles, f the exact synodic field and T_max
        the longest period of the torus; inf where the series gives no finite torus."""
        eps = self.check_amplitudes(amplitudes)
        if not np.any(eps > 0.0):
            return 0.0
        m, d = len(self.modes), self.dimension
        count = DEFECT_GRID[m]
        axis = 2.0 * math.pi * np.arange(count) / count
        theta = np.array(list(itertools.product(axis, repeat=m)))
        w = self._frequencies(eps)
        with np.errstate(over="ignore", invalid="ignore"):
            if not np.all(w > 0.0):
                return math.inf
            principal = self.principal_state(eps, theta)
            rates = self._principal_rates(eps, theta)
            if not (np.all(np.isfinite(principal)) and np.all(np.isfinite(rates))):
                return math.inf
            rot = np.eye(d)
            rot[:2, :2] = cr3bp.principal_frame(self.mass_ratio, "tangential")[0]
            synodic_rates = np.concatenate([rates[:, :d] @ rot.T, rates[:, d:] @ rot.T],
                                           axis=-1)
            field = CR3BP(self.mass_ratio, d).field(self._to_synodic(principal))
            miss = np.sqrt(np.mean(np.sum((synodic_rates - field) ** 2, axis=-1)))
            size = np.sqrt(np.mean(np.sum(principal ** 2, axis=-1)))
            value = float(2.0 * math.pi / np.min(w) * miss / size)
        return value if math.isfinite(value) else math.inf

    def verify(self, amplitudes, **options):
        """The a-posteriori verdict on the torus of ``amplitudes``: integrated invariance
        error and NAFF frequencies (:func:`orbits.series.torus_verdict.verify_torus`, whose
        keywords ``options`` takes)."""
        from .torus_verdict import verify_torus

        return verify_torus(self, amplitudes, **options)

    def fit(self, state, **options):
        """The torus through a synodic state, by Newton on the series
        (:func:`orbits.series.torus_fit.fit_torus`, whose keywords ``options`` takes)."""
        from .torus_fit import fit_torus

        return fit_torus(self, state, **options)

    def torus(self, amplitudes, angles=None):
        """The torus of amplitudes eps at angles theta.

        Parameters
        ----------
        amplitudes : sequence of float
            eps_j >= 0, one per mode of ``modes`` (nondimensional length).
        angles : array_like (n, m), optional
            theta (radians); default one point, all angles 0.

        Returns
        -------
        TorusState
            With the warnings of the build and of the defect (above 1e-4), also issued as
            :class:`~orbits.plumbing.errors.SeriesWarning`.

        Raises
        ------
        InputError
            Amplitudes not m finite numbers >= 0, or angles not of shape (n, m).
        NumericalFailure
            The predicted error figure exceeds 1: past the series' reach.
        """
        eps, theta = self.check_amplitudes(amplitudes), self._angles(angles)
        defect = self.defect(eps)
        where = ", ".join(f"eps_{n} = {e:g}" for n, e in zip(self.modes, eps))
        if not defect <= DEFECT_FAILURE:
            raise NumericalFailure(
                f"the order-{self.order} torus of {', '.join(self.modes)} at {where} has a "
                f"predicted error {defect:.3g} > {DEFECT_FAILURE:g}: past the series' reach; "
                "smaller amplitudes are needed", defect=defect, amplitudes=tuple(eps))
        extra = []
        if defect > DEFECT_WARNING:
            extra.append(f"torus at {where}: predicted error {defect:.2e} above "
                         f"{DEFECT_WARNING:g} (poor); a smaller amplitude or another order "
                         "may do better")
        issue_warnings(extra, SeriesWarning, stacklevel=3)
        states = self.state(eps, theta)
        jacobi = float(cr3bp.jacobi_constant(states[0], self.mass_ratio))
        return TorusState(self.mass_ratio, self.modes, eps, self._frequencies(eps), theta,
                          states, jacobi, defect, self.divisors, self.warnings + tuple(extra))


def build_torus_model(mass_ratio, modes, order=9):
    """Build the torus model of m master modes of L4 once.

    Parameters
    ----------
    mass_ratio : float
        0 < mu < Routh's value 0.0385209.
    modes : sequence of str, or str
        A non-empty subset of 'long', 'short', 'vertical' without repeats (also one string
        "long,short"); the amplitudes and angles of the torus follow this order.
    order : int
        1 <= N <= the maximum for the masters (:func:`orbits.series.torus_relations.max_order`:
        40 for one master, 20 for {long, short}, 12 for a planar mode with the vertical one,
        11 for all three; memory of the composition tables).

    Returns
    -------
    TorusModel

    Raises
    ------
    InputError
        Bad parameters.
    NumericalFailure
        A resonance of the modes at this mass ratio (relative divisor below 1e-9), or
        overflow.

    Examples
    --------
    >>> model = build_torus_model(0.012150585609624, ("long", "short"), order=7)
    >>> torus = model.torus([0.01, 0.005])
    >>> [round(float(w), 6) for w in torus.frequencies]
    [0.29821, 0.954495]
    """
    mu = cr3bp.check_mass_ratio(mass_ratio, l4=True)
    masters = MasterSet.of(modes)
    top = max_order(masters)
    order = check_integer("order", order, 1)
    if order > top:
        raise InputError(
            f"order must be an integer >= 1 and <= {top} for the modes "
            f"{', '.join(masters.modes)} (the tables of the compositions grow with the number "
            f"of monomials of {2 * len(masters.modes)} variables), got {order}")
    load_registries()  # before the first kernel call, whose Ctrl-C would break numba
    expansion = force_expansion(mu, order, "tangential", masters.dimension)
    relations = build_torus_relations(expansion, masters.modes, order)
    series = torus_lindstedt(relations, order)
    divisors = tuple(sorted(relations.divisors + series.divisors,
                            key=lambda d: (round(d.relative, 10), d.degree, d.harmonic)))
    warnings = tuple(dict.fromkeys(relations.warnings + series.warnings))
    issue_warnings(warnings, SeriesWarning, stacklevel=3)
    basis = graded_basis(2 * len(masters.modes), order)
    return TorusModel(mu, masters.modes, order, series.linear_frequencies.copy(),
                      np.array(basis.exponents), series.state, series.frequency_exponents,
                      series.frequency_coefficients, series.frequency_residual, divisors,
                      warnings)

