"""Simply supported soft-core sandwich beam: substitution and 2N-term Ritz (Section 4).

Model (Eqs. 23-29, derived again here; see ``data/paper-notes.md``): two equal face sheets of
thickness ``h_f`` that bend (Young's modulus E, no shear) around a core of thickness ``h_c``
that only shears (modulus G_xz, no bending stiffness).  The core rotates by ``theta``, the faces
by ``dw/dx``; axial displacements

    u_t = -(h_c/2) theta - (z - h_c/2) w_x,   u_c = -z theta,
    u_b = (h_c/2) theta - (z + h_c/2) w_x,

so the face strains are ``eps_t = -(h_c/2) theta_x - (z - h_c/2) w_xx`` (second derivative of w:
Eqs. 24-25 print first derivatives) and the core shear strain is ``gamma_c = w_x - theta``.
Integrating through the thickness, per unit width,

    T = 1/2 [rho_f (h_c^2 h_f/2 theta_t^2 + h_c h_f^2 theta_t w_xt + 2 h_f^3/3 w_xt^2)
             + rho_c h_c^3/12 theta_t^2 + (2 rho_f h_f + rho_c h_c) w_t^2],
    U = 1/2 [E (h_c^2 h_f/2 theta_x^2 + h_c h_f^2 theta_x w_xx + 2 h_f^3/3 w_xx^2)
             + G_xz h_c (w_x - theta)^2].

Everything is per unit width: the width b cancels from every frequency.  Defaults are the
paper's Table 2 (SI units).
"""

from dataclasses import dataclass, fields

import numpy as np
import numpy.polynomial.polynomial as npoly

from orbits.plumbing.checks import check_finite, check_integer, check_positive
from orbits.plumbing.errors import InputError, NumericalFailure
from orbits.plumbing.results import Result

from ._roots import MAX_RITZ_MODES  # noqa: F401 (re-exported)
from ._roots import MAX_SANDWICH_MODES as MAX_MODES
from ._roots import check_modes, genuine_roots, in_double_range, with_parameters
from .timoshenko import assumed_mode_integrals, refined_eigh, split_spectra

#: The paper's Table 3 (Hz), modes 1..5.
PAPER_TABLE3 = {
    "Substitution method": (251, 537, 876, 1285, 1776),
    "Ref. [19]": (245, 521, 856, 1266, 1762),
}


@dataclass(frozen=True)
class SandwichBeam(Result):
    """Material and geometry of the sandwich beam (SI units; defaults: the paper's Table 2).

    Attributes
    ----------
    youngs_modulus : float
        Face-sheet Young's modulus E in Pa (210 GPa).
    core_shear_modulus : float
        Core transverse shear modulus G_xz in Pa (0.022 GPa).
    face_density, core_density : float
        rho_f and rho_c in kg/m^3 (7900, 60).
    face_thickness : float
        h_f = h_1 = h_3 in m, each face (2 mm).
    core_thickness : float
        h_c = h_2 in m (30 mm).
    length : float
        Span L in m (300 mm).
    """

    youngs_modulus: float = 210e9
    core_shear_modulus: float = 0.022e9
    face_density: float = 7900.0
    core_density: float = 60.0
    face_thickness: float = 0.002
    core_thickness: float = 0.030
    length: float = 0.300

    def __post_init__(self):
        for f in fields(self):
            object.__setattr__(self, f.name, check_positive(f.name, getattr(self, f.name)))

    @property
    def mass_per_area(self):
        """``m = 2 rho_f h_f + rho_c h_c`` in kg/m^2."""
        return 2 * self.face_density * self.face_thickness + self.core_density * self.core_thickness


@dataclass(frozen=True)
class SandwichFrequencies(Result):
    """Frequencies of the simply supported sandwich beam, half-wave numbers n = 1..N.

    Attributes
    ----------
    frequencies_hz : ndarray, shape (N,)
        First (flexural) spectrum in Hz, one per n, ascending.
    angular_frequencies : ndarray, shape (N,)
        The same in rad/s.
    second_spectrum_hz : ndarray, shape (N,)
        Second (core-shear) spectrum in Hz, one per n.
    ratios : ndarray, shape (N,)
        ``lambda = theta / (dw/dx)``, core rotation over face slope, of each first-spectrum
        mode.
    rejected_hz : ndarray, shape (N,) or (0,)
        Substitution only: the rejected spurious root (``lambda = 0``) of each n, in Hz.
    method : str
        ``"substitution"`` or ``"ritz"``.
    """

    frequencies_hz: np.ndarray
    angular_frequencies: np.ndarray
    second_spectrum_hz: np.ndarray
    ratios: np.ndarray
    rejected_hz: np.ndarray
    method: str


def _coefficients(beam):
    """Section constants (per unit width) that multiply the assumed-mode integrals, SI.

    Mass: ``a1`` (eta' eta'), ``m`` (eta eta), ``a2`` (eta' chi), ``a3`` (chi chi); stiffness:
    ``b1`` (eta'' eta''), ``b2`` (eta'' chi'), ``b3`` (chi' chi') and ``gh = G_xz h_c`` (the core
    shear, on eta' eta', eta' chi and chi chi).
    """
    e, g = beam.youngs_modulus, beam.core_shear_modulus
    rf, rc = beam.face_density, beam.core_density
    hf, hc = beam.face_thickness, beam.core_thickness
    return {"a1": (2 / 3) * rf * hf ** 3, "m": beam.mass_per_area,
            "a2": 0.5 * rf * hc * hf ** 2, "a3": 0.5 * rf * hf * hc ** 2 + rc * hc ** 3 / 12,
            "b1": (2 / 3) * e * hf ** 3, "b2": 0.5 * e * hf ** 2 * hc,
            "b3": 0.5 * e * hf * hc ** 2, "gh": g * hc}


#: The material and geometry parameters, the fields of :class:`SandwichBeam`.
PARAMETERS = ("youngs_modulus", "core_shear_modulus", "face_density", "core_density",
              "face_thickness", "core_thickness", "length")
_GUARD = in_double_range("the sandwich beam's frequencies", PARAMETERS)

#: The terms of the per-n 2x2 problem (k = n pi / L), with the parameters they are made of.
_TERMS = (
    ("a1", 2, "face_density, face_thickness, length"),
    ("m", 0, "face_density, core_density, face_thickness, core_thickness"),
    ("a2", 1, "face_density, face_thickness, core_thickness, length"),
    ("a3", 0, "face_density, core_density, face_thickness, core_thickness"),
    ("b1", 4, "youngs_modulus, face_thickness, length"),
    ("b2", 3, "youngs_modulus, face_thickness, core_thickness, length"),
    ("b3", 2, "youngs_modulus, face_thickness, core_thickness, length"),
    ("gh", 2, "core_shear_modulus, core_thickness, length"),
    ("gh", 0, "core_shear_modulus, core_thickness"),
)


def _check_scales(beam, n_modes):
    """Refuse beams whose mass and stiffness terms leave double precision (overflow, or
    underflow below the smallest normal number) for some n = 1..N, naming the parameters."""
    coef = _coefficients(beam)
    tiny = np.finfo(float).tiny
    with np.errstate(over="ignore", under="ignore"):
        for n in sorted({1, n_modes}):
            k = np.float64(n) * np.pi / np.float64(beam.length)
            for key, power, names in _TERMS:
                value = np.float64(coef[key]) * k ** power
                if not (np.isfinite(value) and value >= tiny and np.isfinite(k ** 4)
                        and k >= tiny):
                    raise NumericalFailure(with_parameters(
                        f"the sandwich beam's terms leave the double-precision range for n = {n}"
                        f" ({key} k^{power} = {value:g}, k = n pi/L = {k:g}): the scales are "
                        "too extreme", names.split(", ")), n=n,
                        parameters=tuple(names.split(", ")))


def _finite_result(values, what, n_modes):
    values = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(values) & (values > 0)):
        raise NumericalFailure(with_parameters(
            f"the sandwich {what} left the double-precision range (N = {n_modes}): the scales "
            "of the beam's parameters are too extreme", PARAMETERS), parameters=PARAMETERS)
    return values


def core_rotation_ratio(beam, n, angular_frequency):
    """The ratio ``lambda = theta / (dw/dx)`` that the transverse force balance imposes.

    Derived from the transverse (w) equation of the model, which with ``theta = lambda w_x``
    and ``w = sin(k x) exp(i omega t)``, ``k = n pi / L``, reads

        G_xz h_c k^2 (1 - lambda)
            = m omega^2 - (2 h_f^3/3 + h_c h_f^2 lambda / 2) k^2 (E k^2 - rho_f omega^2),

    the core shear force balancing the translational inertia and the shear force the faces
    carry by their own bending (with their rotary inertia).  Dropping the faces' share gives
    ``lambda = 1 - (L/(n pi))^2 m omega^2 / (h_c G_xz)``, the paper's Eq. (31) with the square
    its dimensions require; that simplified relation gives no real first-spectrum root for
    Table 2 (see ``data/paper-notes.md``), this one reproduces Table 3.

    Parameters
    ----------
    beam : SandwichBeam
    n : int
        Half-wave number >= 1.
    angular_frequency : float or ndarray
        omega in rad/s.

    Returns
    -------
    float or ndarray
        lambda (dimensionless).
    """
    if not isinstance(beam, SandwichBeam):
        raise InputError(f"beam must be a SandwichBeam, got {type(beam).__name__}")
    n = check_integer("n", n, low=1)
    omega = check_finite("angular_frequency", angular_frequency)
    num, den = _ratio_polynomials(beam, n)
    return num(omega ** 2) / den(omega ** 2)


def _ratio_polynomials(beam, n):
    """Numerator and denominator of lambda(s), s = omega^2, as polynomials in s."""
    k2 = (np.float64(n) * np.pi / beam.length) ** 2
    hf, hc = beam.face_thickness, beam.core_thickness
    ghk = beam.core_shear_modulus * hc * k2
    p = npoly.Polynomial([beam.youngs_modulus * k2, -beam.face_density])  # E k^2 - rho_f s
    s = npoly.Polynomial([0.0, 1.0])
    num = ghk + (2.0 / 3.0) * hf ** 3 * k2 * p - beam.mass_per_area * s
    den = ghk - 0.5 * hc * hf ** 2 * k2 * p
    return num, den


@_GUARD
def substitution(modes, beam=None):
    """Frequencies by the substitution method of Section 4.2, with a derived ratio relation.

    The core rotation is slaved to the face slope, ``theta = lambda dw/dx`` (Eq. 27), which
    leaves the single equation (30)

        E D(lambda) w_xxxx - G_xz h_c (lambda - 1)^2 w_xx
            = -m w_tt + [rho_f D(lambda) + rho_c h_c^3 lambda^2 / 12] w_xxtt,
        D(lambda) = h_c^2 h_f lambda^2 / 2 + h_c h_f^2 lambda + 2 h_f^3 / 3,

    (the paper's bracket in ``lambda - 1`` is the same polynomial; its right-hand side is read
    as ``-(2 rho_f h_f + rho_c h_c) w_tt``).  ``lambda`` comes from
    :func:`core_rotation_ratio`; with ``w = sin(n pi x / L) exp(i omega t)`` Eq. (30) times the
    squared denominator of lambda is a cubic in ``omega^2``.  Its root ``lambda = 0`` is
    spurious: the core does not rotate and the core (theta) equation is violated; it is
    rejected.  The other two roots are the first and second spectra, equal to :func:`ritz`.

    Parameters
    ----------
    modes : int
        Number N of half-wave numbers n = 1..N, 1 <= N <= ``MAX_MODES`` (2000; ``ritz``:
        ``MAX_RITZ_MODES``, 200).
    beam : SandwichBeam, optional
        Material and geometry (default: Table 2).

    Returns
    -------
    SandwichFrequencies

    Raises
    ------
    InputError
        ``modes`` out of range.
    NumericalFailure
        The beam's terms leave double precision (``reached["parameters"]`` names the fields).
    """
    n_modes, beam = _arguments(modes, beam)
    hf, hc = beam.face_thickness, beam.core_thickness
    m = beam.mass_per_area
    coef = _coefficients(beam)
    first, second, ratios, rejected = [], [], [], []
    for n in range(1, n_modes + 1):
        k2 = (np.float64(n) * np.pi / beam.length) ** 2
        num, den = _ratio_polynomials(beam, n)
        # scaled unknown t = s / s_ref with s_ref = K11 / M11, the frequency of w alone (the
        # spurious root, so t_sp = 1): it stays in range for a vanishing core shear modulus
        s_ref = (coef["b1"] * k2 + coef["gh"]) * k2 / (coef["a1"] * k2 + m)
        scale = npoly.Polynomial([0.0, s_ref])
        num, den = num(scale), den(scale)
        s = scale
        try:
            # Eq. (30) times den^2, D(lambda) den^2 written with lambda = num / den
            d_lam = (0.5 * hc * hc * hf * num ** 2 + hc * hf * hf * num * den
                     + (2.0 / 3.0) * hf ** 3 * den ** 2)
            inertia = beam.face_density * d_lam + beam.core_density * hc ** 3 / 12.0 * num ** 2
            cubic = (-m * s * den ** 2 - inertia * s * k2 + beam.youngs_modulus * d_lam * k2 * k2
                     + beam.core_shear_modulus * hc * (den - num) ** 2 * k2)
        except TypeError:
            # numpy's Polynomial turns the FloatingPointError of an overflowing coefficient
            # into NotImplemented, hence a TypeError: report it as the overflow it is
            raise FloatingPointError("overflow in the substitution polynomials") from None
        if len(num.coef) < 2 or not num.coef[1] != 0.0:
            raise FloatingPointError("the numerator of lambda underflowed to a constant")
        # the spurious root is the zero of the (linear) numerator of lambda: divided out,
        # checked to be a root, then rejected
        t_sp = -num.coef[0] / num.coef[1]
        genuine = genuine_roots(cubic, t_sp, "lambda = 0", n)
        first.append(genuine[0] * s_ref)
        second.append(genuine[1] * s_ref)
        ratios.append(num(genuine[0]) / den(genuine[0]))
        rejected.append(t_sp * s_ref)
    omega = np.sqrt(_finite_result(first, "first spectrum", n_modes))
    return SandwichFrequencies(
        frequencies_hz=omega / (2 * np.pi), angular_frequencies=omega,
        second_spectrum_hz=np.sqrt(_finite_result(second, "second spectrum", n_modes)) / (2 * np.pi),
        ratios=np.array(ratios), rejected_hz=np.sqrt(rejected) / (2 * np.pi),
        method="substitution")


def _arguments(modes, beam, ritz=False):
    n_modes = (check_modes(modes, MAX_RITZ_MODES, "time: the 2N-term Ritz route costs O(N^4)")
               if ritz else check_modes(modes, MAX_MODES))
    beam = SandwichBeam() if beam is None else beam
    if not isinstance(beam, SandwichBeam):
        raise InputError(f"beam must be a SandwichBeam, got {type(beam).__name__}")
    _check_scales(beam, n_modes)
    return n_modes, beam


@_GUARD
def ritz_matrices(modes, beam=None):
    """The 2N x 2N mass and stiffness matrices of Eq. (26), Appendix B, per unit width.

    Coordinates ``(p_1..p_N, g_1..g_N)`` of ``w = sum p_n sin(n pi x/L)``,
    ``theta = sum g_n cos(n pi x/L)``.  As Appendix B with ``b`` in place of the ``rho_f``
    printed in K11 (and b = 1):

        M11 = 2/3 rho_f h_f^3 int eta' eta'^T + m int eta eta^T,
        M12 = 1/2 rho_f h_c h_f^2 int eta' chi^T,
        M22 = (rho_f h_f h_c^2 / 2 + rho_c h_c^3 / 12) int chi chi^T,
        K11 = 2/3 E h_f^3 int eta'' eta''^T + G h_c int eta' eta'^T,
        K12 = 1/2 E h_f^2 h_c int eta'' chi'^T - G h_c int eta' chi^T,
        K22 = 1/2 E h_f h_c^2 int chi' chi'^T + G h_c int chi chi^T.

    Units: kg/m^2 and N/m^2 times powers of m (SI).
    """
    n_modes, beam = _arguments(modes, beam, ritz=True)
    c = _coefficients(beam)
    q = assumed_mode_integrals(n_modes, beam.length)
    m11 = c["a1"] * q["e1e1"] + c["m"] * q["ee"]
    m12 = c["a2"] * q["e1c"]
    m22 = c["a3"] * q["cc"]
    k11 = c["b1"] * q["e2e2"] + c["gh"] * q["e1e1"]
    k12 = c["b2"] * q["e2c1"] - c["gh"] * q["e1c"]
    k22 = c["b3"] * q["c1c1"] + c["gh"] * q["cc"]
    return np.block([[m11, m12], [m12.T, m22]]), np.block([[k11, k12], [k12.T, k22]])


@_GUARD
def ritz(modes, beam=None):
    """Frequencies by the traditional 2N-term Ritz method (Eq. 26, Appendix B).

    The generalized symmetric eigenproblem of :func:`ritz_matrices`; its 2N eigenvalues are
    split into the two spectra by half-wave number.  With simply supported ends the assumed
    modes are exact, so this is also the exact solution of the model.

    Parameters and returns as in :func:`substitution` (``rejected_hz`` empty).
    """
    n_modes, beam = _arguments(modes, beam, ritz=True)
    mass, stiffness = ritz_matrices(n_modes, beam)
    s, vecs = refined_eigh(stiffness, mass)
    k = np.arange(1, n_modes + 1) * np.pi / beam.length
    first, second, ratio = split_spectra(s, vecs, k)
    omega = np.sqrt(_finite_result(first, "first spectrum", n_modes))
    return SandwichFrequencies(
        frequencies_hz=omega / (2 * np.pi), angular_frequencies=omega,
        second_spectrum_hz=np.sqrt(_finite_result(second, "second spectrum", n_modes))
        / (2 * np.pi), ratios=ratio,
        rejected_hz=np.empty(0), method="ritz")


METHODS = {"substitution": substitution, "ritz": ritz}
