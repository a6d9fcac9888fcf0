"""Simply supported Timoshenko beam: substitution, 2N-term Ritz and exact frequencies (Section 3).

Model (derived here, not copied; see ``data/paper-notes.md``): deflection ``w``, shear angle
``theta`` (the paper's, Eq. 7), total rotation of the normal ``phi = dw/dx + theta``, axial
displacement ``u = -z phi``.  Per unit length

    T = 1/2 rho A w_t^2 + 1/2 rho I phi_t^2,      U = 1/2 E I phi_x^2 + 1/2 kappa G A theta^2,

with ``A = b h``, ``I = b h^3 / 12``, ``G = E / (2 (1 + nu))`` and the shear coefficient
``kappa`` multiplying ``G`` in the shear energy (the paper has no kappa, i.e. kappa = 1).

Frequencies are returned in the paper's nondimensional form
``Omega = (omega^2 rho A L^4 / (E I))^(1/4)``; :func:`angular_frequencies` converts to rad/s.
In these units (length L, rho A = E I = 1) the only parameters are the slenderness
``r^2 = I / (A L^2) = (h/L)^2 / 12`` and ``e = E / (kappa G) = 2 (1 + nu) / kappa``.

Defaults ``kappa = 1``, ``nu = 0.3`` reproduce the paper's own Table 1 rows ('Traditional' and
'Present'); Ref. [18]'s rows are reproduced with ``kappa = 5/6``, ``nu = 0.3``.
"""

import warnings
from dataclasses import dataclass

import numpy as np
import numpy.polynomial.polynomial as npoly
import scipy.linalg

from orbits.plumbing.checks import check_finite, check_number, check_positive
from orbits.plumbing.errors import InputError, NumericalFailure
from orbits.plumbing.results import Result

from ._roots import MAX_MODES, MAX_RITZ_MODES  # noqa: F401 (the size bounds, re-exported)
from ._roots import check_modes, genuine_roots, in_double_range, with_parameters

DEFAULT_SHEAR_COEFFICIENT = 1.0
DEFAULT_POISSON = 0.3

#: The paper's Table 1 (nondimensional Omega_1..Omega_5): {(h/L, row): values}.
PAPER_TABLE1 = {
    (0.01, "Ref. [18]"): (3.1413, 6.2810, 9.4196, 12.5494, 15.6749),
    (0.01, "Traditional method"): (3.1407, 6.2813, 9.4185, 12.5517, 15.6792),
    (0.01, "Present method"): (3.1414, 6.2818, 9.4185, 12.5507, 15.6818),
    (0.02, "Ref. [18]"): (3.1405, 6.2747, 9.3963, 12.4995, 15.5785),
    (0.02, "Traditional method"): (3.1414, 6.2758, 9.3999, 12.5077, 15.5944),
    (0.02, "Present method"): (3.1403, 6.2759, 9.4024, 12.5088, 15.5959),
    (0.1, "Ref. [18]"): (3.1157, 6.2314, 9.2553, 12.1813, 14.9927),
    (0.1, "Traditional method"): (3.1189, 6.1133, 8.9043, 11.4664, 13.8083),
    (0.1, "Present method"): (3.1188, 6.1141, 8.9049, 11.4669, 13.8072),
    (0.2, "Ref. [18]"): (3.0453, 5.6716, 7.8395, 9.6571, 11.2220),
    (0.2, "Traditional method"): (3.0566, 5.7332, 7.9767, 9.8774, 11.5245),
    (0.2, "Present method"): (3.0576, 5.7334, 7.9767, 9.8763, 11.5245),
}


@dataclass(frozen=True)
class TimoshenkoFrequencies(Result):
    """Frequencies of a simply supported Timoshenko beam, mode numbers n = 1..N.

    Attributes
    ----------
    frequencies : ndarray, shape (N,)
        First (flexural) spectrum, nondimensional Omega, one per half-wave number n
        (ascending in n, hence ascending).
    second_spectrum : ndarray, shape (N,)
        Second (shear) spectrum, nondimensional Omega, one per n.
    ratios : ndarray, shape (N,)
        Substitution ratio ``lambda = theta / (dw/dx)`` of each first-spectrum mode
        (shear angle over slope; between -1 and 0).
    rejected : ndarray, shape (N,) or (0,)
        Substitution only: the spurious roots (nondimensional Omega) that were rejected, the
        root ``lambda = -1`` of each n.  Empty for the other methods.
    method : str
        ``"substitution"``, ``"ritz"`` or ``"exact"``.
    thickness_ratio, shear_coefficient, poisson : float
        The parameters used.
    """

    frequencies: np.ndarray
    second_spectrum: np.ndarray
    ratios: np.ndarray
    rejected: np.ndarray
    method: str
    thickness_ratio: float
    shear_coefficient: float
    poisson: float


#: Smallest thickness ratio h/L accepted.  Below it the 2N Ritz pencil spans more decades than
#: double precision resolves (the second spectrum grows like (L/h)^4): at h/L = 1e-8 the
#: eigenvalues can no longer be sorted into the two spectra, while down to 1e-7 all three methods
#: agree to rounding (checked up to N = 300).
MIN_THICKNESS_RATIO = 1e-6


PARAMETERS = ("thickness_ratio", "modes", "shear_coefficient", "poisson")
_GUARD = in_double_range("the Timoshenko frequencies", PARAMETERS)


def _check(thickness_ratio, modes, shear_coefficient, poisson, ritz=False):
    h = check_number("thickness_ratio", thickness_ratio, low=MIN_THICKNESS_RATIO, high=1.0,
                     high_open=True)
    n_modes = (check_modes(modes, MAX_RITZ_MODES, "time: the 2N-term Ritz route costs O(N^4)")
               if ritz else check_modes(modes))
    kappa = check_positive("shear_coefficient", shear_coefficient)
    nu = check_number("poisson", poisson, low=-1.0, high=0.5, low_open=True, high_open=True)
    r2 = h * h / 12.0
    e = 2.0 * (1.0 + nu) / kappa
    if not np.isfinite(e):
        raise InputError(f"shear_coefficient is too small: E/(kappa G) = 2 (1 + nu)/kappa "
                         f"overflows, got {shear_coefficient!r}")
    return h, n_modes, kappa, nu, r2, e


@_GUARD
def substitution(thickness_ratio, modes, shear_coefficient=DEFAULT_SHEAR_COEFFICIENT,
                 poisson=DEFAULT_POISSON):
    """Frequencies by the substitution method, Eqs. (15)-(22), corrected.

    The shear angle is slaved to the slope, ``theta = lambda dw/dx`` (Eq. 15, with the paper's
    ``dw/dv`` read as ``dw/dx``), which leaves the single equation (18)

        rho A w_tt - rho I (1+lambda)^2 w_xxtt + E I (1+lambda)^2 w_xxxx
            - kappa G A lambda^2 w_xx = 0.

    For ``w = a_n sin(n pi x / L) exp(i omega t)`` the transverse force balance
    ``dQ/dx = rho A w_tt`` with ``Q = -kappa G A lambda dw/dx`` (Eqs. 20-21, with the area
    ``A = b h`` where Eq. (20) has ``b`` only) gives Eq. (22) with kappa,
    ``lambda = -(L / (n pi))^2 rho omega^2 / (kappa G)``.  Put into Eq. (18) this is a cubic in
    ``omega^2`` for each n.

    With Eq. (22) put in, Eq. (18) for each n factorises (units L = rho A = E I = 1,
    ``beta = n pi``, ``s = Omega^4``) as

        (1 + lambda) beta^2 [lambda / (r^2 e) + (1 + lambda) (beta^2 - r^2 s)] = 0.

    The bracket is the beam's rotational (moment) equation; the factor ``1 + lambda`` is a
    spurious root, ``omega^2 = kappa G (n pi / L)^2 / rho``, at which the normal does not rotate
    (``phi = (1 + lambda) dw/dx = 0``) and the moment equation is violated.  It is not a natural
    frequency: it is rejected (and reported in ``rejected``).  The two remaining roots are the
    first (``-1 < lambda < 0``) and second (``lambda < -1``) spectra, identical to
    :func:`exact`: the substitution method is exact here, not an approximation.  In floating
    point the expanded cubic loses some digits to cancellation when the half wavelength is
    short beside the thickness: the relative error grows like ``(r beta)^2 eps``, about 1e-12 at
    ``r beta = 100`` and 1e-9 at ``r beta = 4500`` (n = 5000, h/L near 1), while :func:`exact`
    stays at rounding.

    Parameters
    ----------
    thickness_ratio : float
        h / L, in [1e-6, 1) (``MIN_THICKNESS_RATIO``: below it the 2N Ritz route cannot resolve
        the first spectrum in double precision).
    modes : int
        Number N of half-wave numbers n = 1..N, 1 <= N <= ``MAX_MODES`` (5000; ``ritz``:
        ``MAX_RITZ_MODES``, 200).
    shear_coefficient : float, optional
        kappa > 0 (default 1, as in the paper's own results; 5/6 is usual for a rectangle).
    poisson : float, optional
        Poisson ratio nu in (-1, 0.5), sets G = E / (2 (1 + nu)) (default 0.3).

    Returns
    -------
    TimoshenkoFrequencies

    Raises
    ------
    InputError
        A parameter outside its range.
    NumericalFailure
        The arithmetic leaves double precision (overflow) or a root does not polish.
    """
    h, n_modes, kappa, nu, r2, e = _check(thickness_ratio, modes, shear_coefficient, poisson)
    first, second, ratios, rejected = [], [], [], []
    for n in range(1, n_modes + 1):
        b2 = (n * np.pi) ** 2
        b4 = b2 * b2
        c = r2 * e / b2                       # lambda = -c s, s = Omega^4
        # unknown t = s / b4, scaled so that the first root is near 1; s as a polynomial in t
        s = npoly.Polynomial([0.0, b4])
        lam = -c * s
        cubic = (-s - r2 * b2 * s * (1 + lam) ** 2 + b4 * (1 + lam) ** 2
                 + lam ** 2 * b2 / (r2 * e))
        # lambda = -1 at t = 1 / (c b4): divided out, checked to be a root, then rejected
        t_sp = 1.0 / (c * b4)
        genuine = b4 * genuine_roots(cubic, t_sp, "lambda = -1", n)
        first.append(genuine[0])
        second.append(genuine[1])
        ratios.append(-c * genuine[0])
        rejected.append(b4 * t_sp)
    return TimoshenkoFrequencies(
        frequencies=np.array(first) ** 0.25, second_spectrum=np.array(second) ** 0.25,
        ratios=np.array(ratios), rejected=np.array(rejected) ** 0.25, method="substitution",
        thickness_ratio=h, shear_coefficient=kappa, poisson=nu)


@_GUARD
def exact(thickness_ratio, modes, shear_coefficient=DEFAULT_SHEAR_COEFFICIENT,
          poisson=DEFAULT_POISSON):
    """Exact frequencies of the simply supported Timoshenko beam, both spectra, closed form.

    ``w = sin(n pi x / L)``, ``phi = cos(n pi x / L)`` satisfy the field equations
    ``rho A w_tt = kappa G A (w_xx - phi_x)`` and
    ``rho I phi_tt = E I phi_xx + kappa G A (w_x - phi)`` exactly; with ``beta = n pi`` and
    ``s = Omega^4`` the frequency equation is

        r^4 e s^2 - (1 + r^2 beta^2 (1 + e)) s + beta^4 = 0,

    solved by the cancellation-free quadratic formula.  Arguments as in :func:`substitution`.
    The ratio ``lambda`` comes from the rotational equation.
    """
    h, n_modes, kappa, nu, r2, e = _check(thickness_ratio, modes, shear_coefficient, poisson)
    beta2 = (np.arange(1, n_modes + 1) * np.pi) ** 2
    a = r2 * r2 * e
    b = -(1.0 + r2 * beta2 * (1.0 + e))
    c = beta2 ** 2
    q = -0.5 * (b - np.sqrt(b * b - 4.0 * a * c))      # b < 0: no cancellation
    s1, s2 = c / q, q / a
    ratios = -(beta2 - r2 * s1) / (1.0 / (r2 * e) + beta2 - r2 * s1)
    return TimoshenkoFrequencies(
        frequencies=s1 ** 0.25, second_spectrum=s2 ** 0.25, ratios=ratios,
        rejected=np.empty(0), method="exact", thickness_ratio=h, shear_coefficient=kappa,
        poisson=nu)


def assumed_mode_integrals(modes, length=1.0):
    """Integrals over [0, L] of the simply supported assumed modes of Eq. (13).

    ``eta_n = sin(n pi x / L)`` (deflection), ``chi_n = cos(n pi x / L)`` (rotation), by
    Gauss-Legendre quadrature (so the Ritz route does not lean on the orthogonality that makes
    the exact solution).

    Returns
    -------
    dict of ndarray, each (N, N)
        ``"ee"``: int eta eta^T, ``"e1e1"``: int eta' eta'^T, ``"e2e2"``: int eta'' eta''^T,
        ``"e1c"``: int eta' chi^T, ``"e2c1"``: int eta'' chi'^T, ``"cc"``: int chi chi^T,
        ``"c1c1"``: int chi' chi'^T.
    """
    modes, length = check_modes(modes, MAX_RITZ_MODES), check_positive("length", length)
    n = np.arange(1, modes + 1)
    # the integrands are trigonometric of frequency <= 2 N pi / L: 4N + 40 nodes integrate them
    # to rounding
    x, wts = np.polynomial.legendre.leggauss(4 * modes + 40)
    x = 0.5 * length * (x + 1.0)
    wts = 0.5 * length * wts
    k = n[:, None] * np.pi / length
    sin, cos = np.sin(k * x), np.cos(k * x)
    eta, eta1, eta2 = sin, k * cos, -k * k * sin
    chi, chi1 = cos, -k * sin

    def integral(f, g):
        return (f * wts) @ g.T

    return {"ee": integral(eta, eta), "e1e1": integral(eta1, eta1),
            "e2e2": integral(eta2, eta2), "e1c": integral(eta1, chi),
            "e2c1": integral(eta2, chi1), "cc": integral(chi, chi),
            "c1c1": integral(chi1, chi1)}


@_GUARD
def ritz_matrices(thickness_ratio, modes, shear_coefficient=DEFAULT_SHEAR_COEFFICIENT,
                  poisson=DEFAULT_POISSON):
    """The 2N x 2N mass and stiffness matrices of Eq. (14), Appendix A, nondimensional.

    Coordinates ``X = (p_1..p_N, g_1..g_N)`` of ``w = sum p_n eta_n``,
    ``theta = sum g_n chi_n`` (Eqs. 11-13).  In units L = rho A = E I = 1:

        M11 = int (r^2 eta' eta'^T + eta eta^T),  M12 = r^2 int eta' chi^T,
        M22 = r^2 int chi chi^T,
        K11 = int eta'' eta''^T,  K12 = int eta'' chi'^T,
        K22 = int chi' chi'^T + int chi chi^T / (r^2 e),

    i.e. Appendix A divided by E I / L^3 with kappa on the shear term.  The eigenvalues of
    ``K X = s M X`` are ``s = Omega^4``.
    """
    _, n_modes, _, _, r2, e = _check(thickness_ratio, modes, shear_coefficient, poisson,
                                     ritz=True)
    q = assumed_mode_integrals(n_modes)
    m = np.block([[r2 * q["e1e1"] + q["ee"], r2 * q["e1c"]],
                  [r2 * q["e1c"].T, r2 * q["cc"]]])
    k = np.block([[q["e2e2"], q["e2c1"]],
                  [q["e2c1"].T, q["c1c1"] + q["cc"] / (r2 * e)]])
    return m, k


def split_spectra(eigenvalues, vectors, wavenumbers):
    """Sort 2N Ritz eigenpairs of a sine/cosine basis into the two spectra.

    Each eigenvector is assigned the half-wave number n where it lives (largest
    ``|k_n p_n|^2 + |g_n|^2``); of the two eigenvalues of each n the lower is the first
    spectrum.  Returns ``(first, second, ratio)`` with ``ratio = g_n / (k_n p_n)`` of the
    first-spectrum vectors.
    """
    n_modes = len(wavenumbers)
    p, g = vectors[:n_modes], vectors[n_modes:]
    weight = np.abs(wavenumbers[:, None] * p) ** 2 + np.abs(g) ** 2
    owner = np.argmax(weight, axis=0)
    first, second, ratio = np.empty(n_modes), np.empty(n_modes), np.empty(n_modes)
    for n in range(n_modes):
        idx = np.flatnonzero(owner == n)
        if len(idx) != 2:
            raise NumericalFailure("Ritz eigenvectors do not separate by half-wave number",
                                   n=n + 1, count=len(idx))
        lo, hi = idx[np.argsort(eigenvalues[idx])]
        first[n], second[n] = eigenvalues[lo], eigenvalues[hi]
        ratio[n] = g[n, lo] / (wavenumbers[n] * p[n, lo])
    return first, second, ratio


def _shifted_lu(stiffness, mass, shift):
    """LU factors of ``K - shift M``; an exactly singular one is returned as it is (its zero
    pivot is checked by the caller, so scipy's warning about it is not issued)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
        return scipy.linalg.lu_factor(stiffness - shift * mass, check_finite=False)


def refined_eigh(stiffness, mass, max_steps=30):
    """Eigenpairs of ``K x = s M x`` (symmetric, M and K positive definite), each refined by
    inverse iteration to convergence.

    Thin beams and sandwich beams give pencils whose eigenvalues span many decades (the second
    spectrum of a Timoshenko beam grows like (L/h)^4); ``eigh(K, M)`` then has absolute error
    ``eps * s_max`` and loses the lowest eigenvalues (0.2 relative at h/L = 1e-5).  The starting
    pairs are therefore taken from ``eigh(K, M)`` above ``tau = sqrt(s_min s_max)`` and from the
    inverse pencil ``eigh(M, K)`` (accurate for its largest ``1/s``) below; each is then refined
    by inverse iteration (shift fixed at the starting value, so it cannot wander to another
    eigenvalue; the estimate ``shift + 1 / (x^T M y)`` needs no product with K, whose
    cancellation would cost ``s_max / s`` in relative accuracy) until the estimate stops
    changing (relative change <= 4 eps, or no longer decreasing: the rounding floor).

    Raises
    ------
    NumericalFailure
        When the two starting sets do not account for every eigenvalue (the spread exceeds
        double precision) or a refinement does not settle.
    """
    eps = np.finfo(float).eps
    s_hi, v_hi = scipy.linalg.eigh(stiffness, mass)
    mu, v_lo = scipy.linalg.eigh(mass, stiffness)
    if not (mu[-1] > 0 and s_hi[-1] > 0):
        raise NumericalFailure("the Ritz pencil is not positive definite in double precision")
    tau = np.sqrt(s_hi[-1] / mu[-1])
    from_hi, from_lo = s_hi >= tau, mu > 1.0 / tau
    if from_hi.sum() + from_lo.sum() != len(s_hi):
        raise NumericalFailure("the eigenvalues of the Ritz pencil span more decades than double "
                               "precision resolves", smallest=1.0 / mu[-1], largest=s_hi[-1])
    s = np.concatenate([1.0 / mu[from_lo], s_hi[from_hi]])
    vecs = np.column_stack([v_lo[:, from_lo], v_hi[:, from_hi]])
    for i in range(len(s)):
        shift, x, previous = s[i], vecs[:, i], np.inf
        # fixed shift: converges to the eigenvalue nearest the starting one, never to another
        solve = _shifted_lu(stiffness, mass, shift)
        if not np.all(np.diag(solve[0])):
            # the starting value is the eigenvalue to the last bit (an exactly singular
            # K - shift M, seen on decoupled pencils): a shift a few ulps off it still
            # converges to it in one step
            shift *= 1.0 + 8.0 * eps
            solve = _shifted_lu(stiffness, mass, shift)
        x = x / np.sqrt(x @ mass @ x)
        for step in range(max_steps):
            mx = mass @ x
            y = scipy.linalg.lu_solve(solve, mx, check_finite=False)
            # y ~ x / (s - shift): the eigenvalue from M products only (a Rayleigh quotient
            # y K y would lose s_max / s digits to cancellation in a widely spread pencil)
            estimate = shift + 1.0 / (mx @ y)
            change, s[i] = abs(estimate - s[i]), estimate
            x = y / np.sqrt(y @ mass @ y)
            if change <= 4 * eps * abs(estimate) or (step > 0 and change >= previous):
                break
            previous = change
        if change > 1e-10 * abs(s[i]):
            raise NumericalFailure("inverse iteration on a Ritz eigenpair did not settle",
                                   eigenvalue=s[i], change=change)
        vecs[:, i] = x
    order = np.argsort(s)
    return s[order], vecs[:, order]


@_GUARD
def ritz(thickness_ratio, modes, shear_coefficient=DEFAULT_SHEAR_COEFFICIENT,
         poisson=DEFAULT_POISSON):
    """Frequencies by the traditional 2N-term Ritz method, Eqs. (11)-(14) and Appendix A.

    Solves the generalized symmetric eigenproblem of :func:`ritz_matrices`; the 2N
    eigenvalues are split into the two spectra by :func:`split_spectra`.  For simply supported
    ends the assumed modes are the exact ones, so this route converges to :func:`exact` (to
    rounding) at any N.  Arguments as in :func:`substitution`, with N <= ``MAX_RITZ_MODES``.
    """
    h, n_modes, kappa, nu, _, _ = _check(thickness_ratio, modes, shear_coefficient, poisson,
                                         ritz=True)
    m, k = ritz_matrices(h, n_modes, kappa, nu)
    s, vecs = refined_eigh(k, m)
    first, second, ratio = split_spectra(s, vecs, np.arange(1, n_modes + 1) * np.pi)
    return TimoshenkoFrequencies(
        frequencies=first ** 0.25, second_spectrum=second ** 0.25, ratios=ratio,
        rejected=np.empty(0), method="ritz", thickness_ratio=h, shear_coefficient=kappa,
        poisson=nu)


METHODS = {"substitution": substitution, "ritz": ritz, "exact": exact}


def angular_frequencies(frequency_parameters, youngs_modulus, density, thickness, length):
    """Convert nondimensional Omega to omega in rad/s.

    ``omega = Omega^2 sqrt(E I / (rho A L^4)) = Omega^2 (h / L^2) sqrt(E / (12 rho))``
    (the width cancels).

    Parameters
    ----------
    frequency_parameters : array_like
        Omega, nondimensional.
    youngs_modulus : float
        E in Pa, > 0.
    density : float
        rho in kg/m^3, > 0.
    thickness, length : float
        h and L in m, > 0.

    Returns
    -------
    ndarray
        omega in rad/s.
    """
    e_mod = check_positive("youngs_modulus", youngs_modulus)
    rho = check_positive("density", density)
    h = check_positive("thickness", thickness)
    length = check_positive("length", length)
    omega_big = check_finite("frequency_parameters", frequency_parameters)
    # (h / L) / L and sqrt(E / rho) separately: no intermediate overflow for extreme units
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):  # checked just below
        omega = omega_big ** 2 * ((h / length) / length) * np.sqrt(e_mod / (12.0 * rho))
    if not np.all(np.isfinite(omega)):
        names = ("youngs_modulus", "density", "thickness", "length")
        raise NumericalFailure(with_parameters("omega in rad/s leaves the floating-point range",
                                               names), parameters=names)
    return omega
