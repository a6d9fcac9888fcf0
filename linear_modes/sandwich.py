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

from orbits.errors import InputError, NumericalFailure

from .timoshenko import assumed_mode_integrals, refined_eigh, split_spectra

#: The paper's Table 3 (Hz), modes 1..5.
PAPER_TABLE3 = {
    "Substitution method": (251, 537, 876, 1285, 1776),
    "Ref. [19]": (245, 521, 856, 1266, 1762),
}


@dataclass(frozen=True)
class SandwichBeam:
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
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float, np.floating, np.integer))
                    and np.isfinite(value) and value > 0):
                raise InputError(f"{f.name} must be a finite number > 0, got {value!r}")

    @property
    def mass_per_area(self):
        """``m = 2 rho_f h_f + rho_c h_c`` in kg/m^2."""
        return 2 * self.face_density * self.face_thickness + self.core_density * self.core_thickness


@dataclass(frozen=True)
class SandwichFrequencies:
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


def _check_modes(modes):
    if not (isinstance(modes, (int, np.integer)) and modes >= 1):
        raise InputError(f"modes must be an integer >= 1, got {modes!r}")
    return int(modes)


def _polish(poly, t, steps=50):
    dpoly = poly.deriv()
    for _ in range(steps):
        d = poly(t) / dpoly(t)
        t -= d
        if abs(d) <= 4 * np.finfo(float).eps * abs(t):
            break
    return t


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
    num, den = _ratio_polynomials(beam, n)
    s = np.asarray(angular_frequency, dtype=float) ** 2
    return num(s) / den(s)


def _ratio_polynomials(beam, n):
    """Numerator and denominator of lambda(s), s = omega^2, as polynomials in s."""
    k2 = (n * np.pi / beam.length) ** 2
    hf, hc = beam.face_thickness, beam.core_thickness
    ghk = beam.core_shear_modulus * hc * k2
    p = npoly.Polynomial([beam.youngs_modulus * k2, -beam.face_density])  # E k^2 - rho_f s
    s = npoly.Polynomial([0.0, 1.0])
    num = ghk + (2.0 / 3.0) * hf ** 3 * k2 * p - beam.mass_per_area * s
    den = ghk - 0.5 * hc * hf ** 2 * k2 * p
    return num, den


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
        Number N of half-wave numbers n = 1..N (>= 1).
    beam : SandwichBeam, optional
        Material and geometry (default: Table 2).

    Returns
    -------
    SandwichFrequencies
    """
    n_modes = _check_modes(modes)
    beam = SandwichBeam() if beam is None else beam
    hf, hc = beam.face_thickness, beam.core_thickness
    m = beam.mass_per_area
    first, second, ratios, rejected = [], [], [], []
    for n in range(1, n_modes + 1):
        k2 = (n * np.pi / beam.length) ** 2
        num, den = _ratio_polynomials(beam, n)
        # scaled unknown t = s / s_ref, s_ref the core-shear estimate G h_c k^2 / m
        s_ref = beam.core_shear_modulus * hc * k2 / m
        scale = npoly.Polynomial([0.0, s_ref])
        num, den = num(scale), den(scale)
        s = scale
        # Eq. (30) times den^2, D(lambda) den^2 written with lambda = num / den
        d_lam = (0.5 * hc * hc * hf * num ** 2 + hc * hf * hf * num * den
                 + (2.0 / 3.0) * hf ** 3 * den ** 2)
        inertia = beam.face_density * d_lam + beam.core_density * hc ** 3 / 12.0 * num ** 2
        cubic = (-m * s * den ** 2 - inertia * s * k2 + beam.youngs_modulus * d_lam * k2 * k2
                 + beam.core_shear_modulus * hc * (den - num) ** 2 * k2)
        # the spurious root is the zero of the (linear) numerator of lambda; divide it out and
        # check that it was a root
        t_sp = -num.coef[0] / num.coef[1]
        quadratic, remainder = divmod(cubic, npoly.Polynomial([-t_sp, 1.0]))
        if abs(remainder.coef[0]) > 1e-9 * np.max(np.abs(cubic.coef)) * max(1.0, abs(t_sp)) ** 3:
            raise NumericalFailure("lambda = 0 is not a root of the substitution cubic", n=n,
                                   remainder=remainder.coef[0])
        roots = []
        for root in quadratic.roots():
            if abs(root.imag) > 1e-8 * abs(root):
                raise NumericalFailure("complex root of the sandwich substitution equation",
                                       n=n, root=root)
            # finish on the cubic itself: the deflated quadratic carries rounding of the division
            roots.append(_polish(cubic, _polish(quadratic, root.real)))
        genuine = np.sort(roots)
        first.append(genuine[0] * s_ref)
        second.append(genuine[1] * s_ref)
        ratios.append(num(genuine[0]) / den(genuine[0]))
        rejected.append(t_sp * s_ref)
    omega = np.sqrt(first)
    return SandwichFrequencies(
        frequencies_hz=omega / (2 * np.pi), angular_frequencies=omega,
        second_spectrum_hz=np.sqrt(second) / (2 * np.pi), ratios=np.array(ratios),
        rejected_hz=np.sqrt(rejected) / (2 * np.pi), method="substitution")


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
    n_modes = _check_modes(modes)
    beam = SandwichBeam() if beam is None else beam
    e, g = beam.youngs_modulus, beam.core_shear_modulus
    rf, rc = beam.face_density, beam.core_density
    hf, hc = beam.face_thickness, beam.core_thickness
    q = assumed_mode_integrals(n_modes, beam.length)
    m11 = (2 / 3) * rf * hf ** 3 * q["e1e1"] + beam.mass_per_area * q["ee"]
    m12 = 0.5 * rf * hc * hf ** 2 * q["e1c"]
    m22 = (0.5 * rf * hf * hc ** 2 + rc * hc ** 3 / 12) * q["cc"]
    k11 = (2 / 3) * e * hf ** 3 * q["e2e2"] + g * hc * q["e1e1"]
    k12 = 0.5 * e * hf ** 2 * hc * q["e2c1"] - g * hc * q["e1c"]
    k22 = 0.5 * e * hf * hc ** 2 * q["c1c1"] + g * hc * q["cc"]
    return np.block([[m11, m12], [m12.T, m22]]), np.block([[k11, k12], [k12.T, k22]])


def ritz(modes, beam=None):
    """Frequencies by the traditional 2N-term Ritz method (Eq. 26, Appendix B).

    The generalized symmetric eigenproblem of :func:`ritz_matrices`; its 2N eigenvalues are
    split into the two spectra by half-wave number.  With simply supported ends the assumed
    modes are exact, so this is also the exact solution of the model.

    Parameters and returns as in :func:`substitution` (``rejected_hz`` empty).
    """
    n_modes = _check_modes(modes)
    beam = SandwichBeam() if beam is None else beam
    mass, stiffness = ritz_matrices(n_modes, beam)
    s, vecs = refined_eigh(stiffness, mass)
    k = np.arange(1, n_modes + 1) * np.pi / beam.length
    first, second, ratio = split_spectra(s, vecs, k)
    omega = np.sqrt(first)
    return SandwichFrequencies(
        frequencies_hz=omega / (2 * np.pi), angular_frequencies=omega,
        second_spectrum_hz=np.sqrt(second) / (2 * np.pi), ratios=ratio,
        rejected_hz=np.empty(0), method="ritz")


METHODS = {"substitution": substitution, "ritz": ritz}
