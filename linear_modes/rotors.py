"""Whirl of a point mass in a rotating frame and of a 4-DOF rigid rotor (Section 5, Eqs.
32-39); the Campbell diagram of the rotor is :mod:`linear_modes.campbell`.

Sign rule: the spin speed ``Omega`` turns positively about z (from x towards y); the spin
direction defines +z, so ``Omega >= 0`` (pass ``|Omega|``; a negative speed is refused).  A
*forward* whirl turns in the sense of the spin; written with ``exp(i omega t)`` it is the
branch with ratio ``y = -i x`` (``Y = -i X``, ``phi_x = +i phi_y`` for the rotor), a
*backward* whirl the branch ``y = +i x``.  All frequencies are in rad/s, spin speeds in rad/s.

Each result is computed twice: by substitution (the ratios ``+-i`` found by comparing the
equations, then the reduced characteristic equation) and from the companion-form eigenproblem
of ``M q'' + G q' + K q = 0`` with each eigenvector classified by its sense of whirl.
"""

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from orbits.plumbing.checks import check_number, check_positive
from orbits.plumbing.errors import InputError, NumericalFailure
from orbits.plumbing.results import Result

from ._roots import in_double_range, with_parameters
from .discrete import companion_matrix

#: Widest spread max/min of whirl frequencies the companion eigenproblem is trusted with: its
#: eigenvalues carry absolute errors of about eps * max, so the slowest whirl would be known
#: only to eps * spread relative (2e-8 at the limit).
MAX_EIGEN_SPREAD = 1e8
#: Largest m Omega^2 / k of the point mass for the eigenproblem: the companion matrix holds
#: k - m Omega^2, in which k would keep fewer than 8 of its digits beyond this.
MAX_EIGEN_CENTRIFUGAL = 1e8

ROTOR_PARAMETERS = ("speed", "mass", "jt", "jp", "d11", "d12", "d22")
MASS_PARAMETERS = ("mass", "stiffness", "speed")
_ROTOR_GUARD = in_double_range("the rotor's whirl frequencies", ROTOR_PARAMETERS)
_MASS_GUARD = in_double_range("the point mass's whirl frequencies", MASS_PARAMETERS)


def _speed(speed):
    """The spin speed Omega >= 0: its direction defines +z (pass |Omega|), so that "forward"
    keeps one meaning, ``y = -i x``."""
    return check_number("speed", speed, low=0.0)


@dataclass(frozen=True)
class Whirl(Result):
    """Forward and backward whirl frequencies at one spin speed.

    Attributes
    ----------
    forward, backward : ndarray
        Whirl frequencies in rad/s, ascending (one each for the point mass, two each for the
        rotor).
    speed : float
        Spin speed Omega in rad/s.
    method : str
        ``"substitution"`` or ``"eigenproblem"``.
    """

    forward: np.ndarray
    backward: np.ndarray
    speed: float
    method: str


# ---------------------------------------------------------------- point mass in a rotating frame

def rotating_mass_matrices(mass, stiffness, speed):
    """``M, G, K`` of the point mass on two springs in the frame turning at ``speed``.

    Newton's law in the rotating frame (Coriolis ``-2 Omega x v`` and centrifugal
    ``Omega^2 r`` accelerations, each times the mass):

        m x'' - 2 m Omega y' + (k - m Omega^2) x = 0,
        m y'' + 2 m Omega x' + (k - m Omega^2) y = 0,

    Eq. (32) corrected: the paper omits ``m`` on the Coriolis and centrifugal terms and has
    ``-2 Omega x'`` in the second equation.  Coordinates ``(x, y)``; kg, N s/m, N/m.
    """
    m = check_positive("mass", mass)
    k = check_positive("stiffness", stiffness)
    w = _speed(speed)
    return (np.diag([m, m]), np.array([[0.0, -2 * m * w], [2 * m * w, 0.0]]),
            np.diag([k - m * w * w, k - m * w * w]))


@_MASS_GUARD
def rotating_mass(mass, stiffness, speed):
    """Whirl frequencies of the point mass in a rotating frame by substitution.

    With ``y = lambda x`` and ``x = C exp(i omega t)`` the two equations read
    ``k - m Omega^2 - m omega^2 = 2 i m Omega omega lambda`` and
    ``lambda (k - m Omega^2 - m omega^2) = -2 i m Omega omega``; their ratio gives
    ``lambda^2 = -1``.  Each ratio turns the first equation into a quadratic in omega, of which
    the root that tends to ``+sqrt(k/m)`` as ``Omega -> 0`` is kept (the other is the complex
    conjugate of the opposite whirl).  Result (Eq. 33 corrected):

        forward = sqrt(k/m) - Omega,      backward = sqrt(k/m) + Omega.

    Parameters
    ----------
    mass : float
        m in kg, > 0.
    stiffness : float
        k in N/m (each of the two springs), > 0.
    speed : float
        Frame spin speed Omega >= 0 in rad/s; the spin direction defines +z (use |Omega|).

    Returns
    -------
    Whirl
        ``forward`` and ``backward`` each of length 1, in rad/s, as seen in the rotating frame.
        ``forward`` is negative when ``Omega > sqrt(k/m)``: the orbit that turns forward in the
        inertial frame then turns backward relative to the rotating frame.
    """
    m = check_positive("mass", mass)
    k = check_positive("stiffness", stiffness)
    w = _speed(speed)
    out = {}
    for name, ratio in (("forward", -1j), ("backward", 1j)):
        # -m omega^2 + b omega + k - m Omega^2 = 0 with b = -2 i ratio m Omega (real): its
        # discriminant b^2 + 4 m (k - m Omega^2) is 4 m k exactly, the Omega^2 terms cancel in
        # the algebra, so the roots b / (2 m) -+ sqrt(k/m) are formed without that cancellation
        # (a polynomial solver loses half the digits when Omega >> sqrt(k/m))
        b = (-2j * ratio * np.float64(m) * w).real
        out[name] = np.array([b / (2.0 * m) + np.sqrt(np.float64(k) / m)])  # errstate applies
    return Whirl(forward=out["forward"], backward=out["backward"], speed=w,
                 method="substitution")


def _companion_whirl(mass, gyroscopic, stiffness, pairs, per_branch):
    """Classify companion-form eigenvalues ``i omega`` by whirl sense.

    ``pairs`` lists coordinate index pairs ``(a, b)`` whose forward whirl is ``q_b = -i q_a``;
    ``per_branch`` frequencies (the largest) are kept on each branch.  Eigenvalues that
    coincide (at zero spin forward and backward whirl do) span a space in which the eigenvector
    basis is arbitrary; there the basis is turned to circular polarizations by the
    generalized eigenproblem ``F u = mu (F + B) u`` of the forward and backward contents, and
    the count of ``mu > 1/2`` is the number of forward whirls.  Frequencies are not averaged
    within a group: each sense gets the eigenvalues of the group restricted to its span, so
    close but distinct frequencies (near a crossing of two lines) keep their own values.
    """
    n = mass.shape[0]
    vals, vecs = scipy.linalg.eig(companion_matrix(mass, gyroscopic, stiffness))
    if np.any(np.abs(vals.real) > 1e-8 * np.max(np.abs(vals))):
        raise NumericalFailure("eigenvalues off the imaginary axis", eigenvalues=vals)
    omega = vals.imag
    q = vecs[:n]
    fwd = np.array([q[a] + 1j * q[b] for a, b in pairs])
    bwd = np.array([q[a] - 1j * q[b] for a, b in pairs])
    order = np.argsort(omega)
    tol = 1e-8 * np.max(np.abs(omega))
    groups, current = [], [order[0]]
    for i in order[1:]:
        if omega[i] - omega[current[-1]] <= tol:
            current.append(i)
        else:
            groups.append(current)
            current = [i]
    groups.append(current)
    fw, bw = [], []
    for idx in groups:
        f_form = fwd[:, idx].conj().T @ fwd[:, idx]
        b_form = bwd[:, idx].conj().T @ bwd[:, idx]
        mu, coeffs = scipy.linalg.eigh(f_form, f_form + b_form)
        values = np.diag(omega[idx])
        for sense, out in ((mu > 0.5, fw), (mu <= 0.5, bw)):
            if np.any(sense):
                # the group's frequencies on the span of this sense: the eigenvalues of the
                # diagonal of frequencies restricted to that span (each value itself when the
                # senses do not mix, their common value when they are degenerate)
                basis = coeffs[:, sense]
                restricted = np.linalg.pinv(basis) @ values @ basis
                out += list(np.linalg.eigvals(restricted).real)
    return np.sort(fw)[-per_branch:], np.sort(bw)[-per_branch:]


@_MASS_GUARD
def rotating_mass_eigen(mass, stiffness, speed):
    """Whirl frequencies of the point mass from the companion-form eigenproblem.

    Same fields and conventions as :func:`rotating_mass`.

    Raises
    ------
    NumericalFailure
        When ``m Omega^2 > MAX_EIGEN_CENTRIFUGAL k``: the stiffness would be lost to rounding
        in ``k - m Omega^2`` (use :func:`rotating_mass`, which has no such limit).
    """
    m, g, k = rotating_mass_matrices(mass, stiffness, speed)
    if m[0, 0] * speed * speed > MAX_EIGEN_CENTRIFUGAL * stiffness:
        raise NumericalFailure(with_parameters(
            f"the eigenproblem cannot resolve the whirl at this spin: m Omega^2 / k = "
            f"{m[0, 0] * speed * speed / stiffness:.3g} > {MAX_EIGEN_CENTRIFUGAL:g}, so k - m "
            "Omega^2 loses the stiffness k to rounding", MASS_PARAMETERS),
            parameters=MASS_PARAMETERS)
    fw, bw = _companion_whirl(m, g, k, pairs=[(0, 1)], per_branch=1)
    return Whirl(forward=fw, backward=bw, speed=_speed(speed), method="eigenproblem")


# ---------------------------------------------------------------- 4-DOF rigid rotor

def _rotor_args(speed, mass, jt, jp, d11, d12, d22):
    w = _speed(speed)
    m = check_positive("mass", mass)
    jt = check_positive("jt", jt)
    jp = check_positive("jp", jp)
    d11 = check_positive("d11", d11)
    d22 = check_positive("d22", d22)
    d12 = check_number("d12", d12)
    if d11 * d22 - d12 * d12 <= 0:
        raise InputError(f"the stiffness must be positive definite: d11 d22 - d12^2 > 0, got "
                         f"{d11 * d22 - d12 * d12!r}")
    return w, m, jt, jp, d11, d12, d22


@_ROTOR_GUARD
def rotor_matrices(speed, mass, jt, jp, d11, d12, d22):
    """``M, G, K`` of the 4-DOF rigid rotor, coordinates ``(X, Y, phi_y, phi_x)``.

    Eq. (34) with the spin speed on the gyroscopic terms (the paper prints ``J_p`` alone):

        m X'' + D11 X + D12 phi_y = 0,
        m Y'' + D11 Y - D12 phi_x = 0,
        J_t phi_y'' - Omega J_p phi_x' + D12 X + D22 phi_y = 0,
        J_t phi_x'' + Omega J_p phi_y' - D12 Y + D22 phi_x = 0.

    Units: kg, kg m^2, N/m (D11), N (D12), N m (D22), rad/s.
    """
    w, m, jt, jp, d11, d12, d22 = _rotor_args(speed, mass, jt, jp, d11, d12, d22)
    mm = np.diag([m, m, jt, jt])
    g = np.zeros((4, 4))
    g[2, 3], g[3, 2] = -w * jp, w * jp
    k = np.array([[d11, 0, d12, 0], [0, d11, 0, -d12], [d12, 0, d22, 0], [0, -d12, 0, d22]])
    return mm, g, k


def _reduced_eigenvalues(omega, sense, speed, m, jt, jp, d11, d12, d22):
    """Larger and smaller eigenvalue of the reduced 2x2 matrix of Eq. (37),
    ``P(omega) = [[m omega^2 - D11, D12], [D12, J_t omega^2 - sense Omega J_p omega - D22]]``,
    whose determinant is minus the reduced equation (38)-(39) times D12,
    ``(m omega^2 - D11)(D22 - J_t omega^2 + sense Omega J_p omega) + D12^2`` (sense = +1
    forward, ``d_2 = +i``; -1 backward, ``d_2 = -i``)."""
    a = m * omega * omega - d11
    d = jt * omega * omega - sense * speed * jp * omega - d22
    half, radius = 0.5 * (a + d), np.hypot(0.5 * (a - d), d12)
    det = a * d - d12 * d12
    # the eigenvalue of smaller magnitude from the product: no cancellation
    if half >= 0:
        top = half + radius
        return top, (det / top if top != 0 else 0.0)
    bottom = half - radius
    return det / bottom, bottom


def _whirl_roots(sense, speed, m, jt, jp, d11, d12, d22):
    """The two positive roots of the rotor quartic for one whirl sense, ascending.

    ``P(omega)`` is a hyperbolic quadratic pencil (``P(0) = -K`` negative definite, mass
    positive definite), so for ``omega > 0`` each of its two eigenvalues crosses zero exactly
    once, upwards: the lower frequency is the zero of the larger eigenvalue, the upper one the
    zero of the smaller.  Brent's method on each finds them to rounding, also where the two
    frequencies meet (``D12 = 0`` at the translational/tilt crossing: a double root of the
    quartic, which polynomial root finders split into a complex pair).
    """
    args = (sense, speed, m, jt, jp, d11, d12, d22)
    top = np.sqrt(max(d11 / m, d22 / jt))
    for _ in range(2100):
        if _reduced_eigenvalues(top, *args)[1] > 0:
            break
        top *= 2.0
    else:
        raise NumericalFailure("no upper bound for the whirl frequencies found", sense=sense)
    if not np.isfinite(top):
        raise NumericalFailure("the whirl frequencies leave the floating-point range")
    eps = np.finfo(float).eps
    try:
        return np.array([brentq(lambda w, j=j: _reduced_eigenvalues(w, *args)[j], 0.0, top,
                                xtol=1e-300, rtol=4 * eps, maxiter=500) for j in (0, 1)])
    except RuntimeError as exc:  # brentq's "failed to converge": parameters too extreme
        raise NumericalFailure(with_parameters(
            f"the whirl frequency did not converge ({exc}): the parameters are too extreme "
            "for double precision", ROTOR_PARAMETERS), parameters=ROTOR_PARAMETERS) from None


@_ROTOR_GUARD
def rotor(speed, mass, jt, jp, d11, d12, d22):
    """Whirl frequencies of the 4-DOF rigid rotor by substitution, Eqs. (35)-(39).

    ``Y = d1 X``, ``phi_x = d2 phi_y``: the first two equations give ``d2 = -d1``, the last
    two ``d2^2 = -1``, so ``d2 = +-i`` (for ``Omega = 0`` any ratio works and ``+-i`` is kept).
    Then ``phi_y = d3 X`` with ``d3 = (m omega^2 - D11) / D12`` (Eq. 39) turns Eq. (38) into a
    quartic in omega for each sign; its two positive roots are that branch's whirl
    frequencies.  They are found as the zero crossings of the eigenvalues of the reduced 2x2
    system (37) (:func:`_whirl_roots`), which stays accurate where the two roots meet.
    ``d2 = +i`` (``Y = -i X``) is the forward whirl, stiffened by the gyroscopic moment
    ``+Omega J_p omega``.

    Parameters
    ----------
    speed : float
        Spin speed Omega >= 0 in rad/s; the spin direction defines +z (use |Omega|).
    mass : float
        m in kg, > 0.
    jt, jp : float
        Transverse and polar moments of inertia in kg m^2, > 0.
    d11, d12, d22 : float
        Stiffness coefficients (N/m, N, N m); ``d11, d22 > 0`` and ``d11 d22 > d12^2``.

    Returns
    -------
    Whirl
        Two forward and two backward frequencies in rad/s, ascending.

    Raises
    ------
    InputError
        For a negative speed, non-positive inertias or a stiffness that is not positive
        definite.
    NumericalFailure
        When the terms of the reduced equation leave double precision (an absurd speed or
        scale; ``reached["parameters"]`` names the parameters).

    Notes
    -----
    The quartic is D12 times the determinant of the reduced 2-DOF system (37), so it stays
    valid for ``D12 = 0``, where ``d3`` of Eq. (39) does not exist: it then factorises into the
    translational whirl ``sqrt(D11/m)`` and the tilt whirl ``D22 - J_t omega^2 +- Omega J_p
    omega = 0``.
    """
    w, m, jt, jp, d11, d12, d22 = _rotor_args(speed, mass, jt, jp, d11, d12, d22)
    out = {name: _whirl_roots(sense, w, m, jt, jp, d11, d12, d22)
           for name, sense in (("forward", 1.0), ("backward", -1.0))}
    return Whirl(forward=out["forward"], backward=out["backward"], speed=w,
                 method="substitution")


@_ROTOR_GUARD
def rotor_eigen(speed, mass, jt, jp, d11, d12, d22):
    """Whirl frequencies of the 4-DOF rotor from the companion-form eigenproblem of
    :func:`rotor_matrices`; fields as in :func:`rotor`.

    Raises
    ------
    NumericalFailure
        When the whirl frequencies spread over more than ``MAX_EIGEN_SPREAD`` (at high spin the
        backward tilt whirl tends to ``D22 / (Omega J_p)`` and the forward one to
        ``Omega J_p / J_t``): the eigenproblem would give the slowest whirl with a relative
        error above about 1e-8.  :func:`rotor` has no such limit.
    """
    m, g, k = rotor_matrices(speed, mass, jt, jp, d11, d12, d22)
    # forward: Y = -i X and phi_x = +i phi_y, i.e. the pairs (X, Y) and (phi_x, phi_y)
    fw, bw = _companion_whirl(m, g, k, pairs=[(0, 1), (3, 2)], per_branch=2)
    every = np.abs(np.concatenate([fw, bw]))
    if not np.min(every) * MAX_EIGEN_SPREAD >= np.max(every):
        names = ("speed", "jp", "jt", "d22")
        raise NumericalFailure(with_parameters(
            f"the eigenproblem cannot resolve the slowest whirl: the frequencies spread over "
            f"{np.max(every) / np.min(every):.3g} > {MAX_EIGEN_SPREAD:g}", names),
            parameters=names)
    return Whirl(forward=fw, backward=bw, speed=_speed(speed), method="eigenproblem")
