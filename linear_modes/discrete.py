"""Discrete systems by substitution, beside the eigenproblems (paper Section 2 and Section 5).

The substitution method assumes the modal relations ``q_j = lambda_j q_master`` first, puts
them into the equations of motion and finds the ratios ``lambda_j`` and the frequency together.
For the non-gyroscopic system ``M q'' + K q = 0`` the ratios are real; for the gyroscopic system
``M q'' + G q' + K q = 0`` (``G`` skew-symmetric) they are complex.  Both are shown equal to
the traditional eigenproblems (:func:`eigen_modes`, :func:`gyroscopic_eigen_modes`).

Units: any consistent set; with masses in kg and stiffnesses in N/m the frequencies are in
rad/s.
"""

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from orbits.plumbing.checks import check_finite, check_integer, check_positive
from orbits.plumbing.errors import InputError, NumericalFailure
from orbits.plumbing.results import Result, array_field


@dataclass(frozen=True)
class TwoDofModes(Result):
    """The two modes of the 2-DOF oscillator of Eq. (3).

    Attributes
    ----------
    frequencies : ndarray, shape (2,)
        Natural frequencies omega in rad/s, ascending.
    ratios : ndarray, shape (2,)
        The ratios lambda of Eq. (4)/(6), ``x2 = lambda x1``, in the order of ``frequencies``.
    """

    frequencies: np.ndarray
    ratios: np.ndarray


@dataclass(frozen=True)
class Modes(Result):
    """Natural frequencies and mode shapes of ``M q'' + K q = 0`` (or with a gyroscopic term).

    Attributes
    ----------
    frequencies : ndarray, shape (n,)
        Natural frequencies omega >= 0 in rad/s, ascending.
    shapes : ndarray, shape (n, n)
        Column ``j`` is the mode of ``frequencies[j]`` scaled so that the master coordinate is 1,
        i.e. the column holds the ratios ``lambda_i = q_i / q_master``.  Real for
        non-gyroscopic systems, complex for gyroscopic ones.
    master : int
        Index of the master coordinate.
    method : str
        ``"substitution"`` or ``"eigenproblem"``.
    """

    frequencies: np.ndarray
    shapes: np.ndarray = array_field(None, ndim=2)
    master: int
    method: str


def two_dof(m1, m2, k1, k2):
    """The 2-DOF oscillator of Eq. (3) in closed form by substitution, Eqs. (4)-(6).

    Parameters
    ----------
    m1, m2 : float
        Masses in kg, > 0.
    k1, k2 : float
        Spring stiffnesses in N/m, > 0 (``k1`` ground to ``m1``, ``k2`` between the masses).

    Returns
    -------
    TwoDofModes
        Frequencies in rad/s (ascending) and ratios ``lambda = x2/x1``.

    Notes
    -----
    Comparing the two equations of Eq. (5) gives the quadratic
    ``(k2/m1) lambda^2 - ((k1+k2)/m1 - k2/m2) lambda - k2/m2 = 0`` whose roots are Eq. (6);
    the frequency follows from ``omega^2 = (k1+k2)/m1 - (k2/m1) lambda`` (for the lower,
    in-phase mode, lambda > 0, through the product of the two omega^2 to avoid cancellation).
    """
    m1, m2 = check_positive("m1", m1), check_positive("m2", m2)
    k1, k2 = check_positive("k1", k1), check_positive("k2", k2)
    # only quotients k/m, never products of two inputs: no overflow or underflow where the
    # frequencies themselves are representable
    a, u, v = k1 / m1, k2 / m1, k2 / m2
    p = (a + u) - v
    disc = np.hypot(p, 2.0 * np.sqrt(u) * np.sqrt(v))      # sqrt(p^2 + 4 u v)
    # the two roots have opposite signs (product -m1/m2); form each without cancellation
    lam_plus = (p + disc) / (2.0 * u) if p >= 0 else (-2.0 * v) / (p - disc)
    lam_minus = -(m1 / m2) / lam_plus
    ratios = np.array([lam_plus, lam_minus])
    # omega^2 = (k1+k2)/m1 - (k2/m1) lambda cancels for the in-phase mode (lambda > 0) of a
    # stiff coupling; take the other mode from it and this one from the product of the roots,
    # omega_1^2 omega_2^2 = (k1/m1) (k2/m2)
    upper = (a + u) - u * lam_minus
    omega2 = np.array([(a / upper) * v, upper])
    if not (np.all(np.isfinite(omega2)) and np.all(omega2 >= np.finfo(float).tiny)
            and np.all(np.isfinite(ratios)) and np.all(ratios != 0)):
        raise NumericalFailure("the 2-DOF frequencies or ratios leave the floating-point range "
                               "for these m1, m2, k1, k2", omega_squared=omega2, ratios=ratios)
    return TwoDofModes(frequencies=np.sqrt(omega2), ratios=ratios)


def two_dof_matrices(m1, m2, k1, k2):
    """Mass and stiffness matrices of Eq. (3) (kg, N/m)."""
    m1, m2 = check_positive("m1", m1), check_positive("m2", m2)
    k1, k2 = check_positive("k1", k1), check_positive("k2", k2)
    return np.diag([m1, m2]), np.array([[k1 + k2, -k2], [-k2, k2]])


def _square(name, a, n=None):
    a = check_finite(name, a)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] < 1:
        raise InputError(f"{name} must be a square matrix, got shape {a.shape}")
    if n is not None and a.shape[0] != n:
        raise InputError(f"{name} must be {n} x {n} like the mass matrix, got {a.shape}")
    return a


def _positive_definite(name, a):
    scale = np.max(np.abs(a))
    if not np.allclose(a, a.T, rtol=0, atol=1e-12 * scale):
        raise InputError(f"{name} must be symmetric")
    try:
        np.linalg.cholesky(a)
    except np.linalg.LinAlgError:
        raise InputError(f"{name} must be positive definite") from None


def _check_system(mass, stiffness, gyroscopic=None, master=0):
    m = _square("mass", mass)
    n = m.shape[0]
    k = _square("stiffness", stiffness, n)
    _positive_definite("mass", m)
    _positive_definite("stiffness", k)
    g = None
    if gyroscopic is not None:
        g = _square("gyroscopic", gyroscopic, n)
        if not np.allclose(g, -g.T, rtol=0, atol=1e-12 * max(np.max(np.abs(g)), 1e-300)):
            raise InputError("gyroscopic must be skew-symmetric (G^T = -G)")
    return m, k, g, check_integer("master", master, low=0, high=n - 1)


def _slave_ratios(dyn, master):
    """Ratios ``q_slave / q_master`` from the slave equations of ``dyn q = 0``."""
    slaves = [i for i in range(dyn.shape[0]) if i != master]
    a = dyn[np.ix_(slaves, slaves)]
    b = dyn[slaves, master]
    ratios = np.ones(dyn.shape[0], dtype=dyn.dtype)
    if slaves:
        ratios[slaves] = -np.linalg.solve(a, b)
    return ratios


def _master_residual(dyn, master):
    """The master equation after the slaves have been substituted (the reduced 1-DOF equation)."""
    return dyn[master] @ _slave_ratios(dyn, master)


def _negative_count(q):
    """Number of negative eigenvalues of the Hermitian matrix ``q`` (Sylvester's inertia of
    its LDL^H factorisation)."""
    _, d, _ = scipy.linalg.ldl(q, hermitian=True)
    return int(np.sum(np.linalg.eigvalsh(d) < 0))


def _substitution_frequencies(dyn, n, master):
    """Frequencies omega > 0 where the reduced master equation vanishes.

    ``dyn(omega)`` is the Hermitian dynamic matrix ``K + i omega G - omega^2 M``.  The slave
    equations give lambda(omega) and the master equation
    ``f(omega) = dyn[master] . lambda(omega)`` is the Schur complement of the slave block,
    ``det dyn / det dyn_slaves``.  Each root is isolated with inertia counts: with M, K positive
    definite and G skew the problem is hyperbolic, so the number of negative eigenvalues of
    ``dyn(omega)`` is the number of frequencies below omega (for G = 0 this is Sylvester's
    law for ``K - omega^2 M``).  Once an interval holds exactly one frequency and no frequency
    of the slave subsystem (a pole of f), f changes sign on it and its root is found by
    Brent's method.
    """
    slaves = [i for i in range(n) if i != master]

    def count(w):
        return _negative_count(dyn(w))

    def slave_count(w):
        return _negative_count(dyn(w)[np.ix_(slaves, slaves)]) if slaves else 0

    def f(w):
        try:
            return _master_residual(dyn(w), master).real
        except np.linalg.LinAlgError:
            return np.nan              # exactly at a slave frequency (a pole of f)

    def isolated(a, b, j):
        return (count(a) == j and count(b) == j + 1 and slave_count(a) == slave_count(b)
                and np.isfinite(f(a)) and np.isfinite(f(b)))

    top = 1.0
    for _ in range(2100):
        if count(top) == n:
            break
        top *= 2.0
    else:
        raise NumericalFailure("no upper bound for the frequencies found")
    roots, start = [], 0.0
    for j in range(n):
        a, b = start, top              # start: the upper end of the previous root's interval
        for _ in range(400):
            if isolated(a, b, j):
                break
            mid = 0.5 * (a + b)
            if mid in (a, b):
                break
            if count(mid) <= j:
                a = mid
            else:
                b = mid
        if not (isolated(a, b, j) and f(a) * f(b) < 0):
            # a repeated frequency, or a mode without motion at the master coordinate: it is
            # then also a slave-subsystem mode and q_j = lambda_j q_master does not exist
            raise NumericalFailure(
                f"frequency {j + 1} is repeated or its mode does not move master coordinate "
                f"{master}; the relations q_j = lambda_j q_master do not exist for it (choose "
                "another master)", interval=(a, b), master=master)
        roots.append(brentq(f, a, b, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500))
        start = b
    return np.array(roots)


def substitution_modes(mass, stiffness, master=0):
    """Frequencies and modes of ``M q'' + K q = 0`` by the substitution method.

    The relations ``q_j = lambda_j q_master`` are put into the equations: the slave equations
    give the ratios as functions of omega, and the master equation becomes the reduced
    single-DOF equation whose roots are the squared natural frequencies.

    Parameters
    ----------
    mass, stiffness : array_like, shape (n, n)
        Symmetric positive definite mass (kg) and stiffness (N/m) matrices.
    master : int, optional
        Index of the master coordinate (default 0).  It must move in every mode.

    Returns
    -------
    Modes
        Frequencies (rad/s, ascending) and real ratio vectors (master component 1).

    Raises
    ------
    InputError
        Matrices not square, not symmetric positive definite, or ``master`` out of range.
    NumericalFailure
        A mode has a node at the master coordinate (its ratios do not exist).

    Notes
    -----
    The master equation ``f(omega) = (K - omega^2 M)[master] . lambda(omega)`` is the Schur
    complement of the slave block.  Its roots are isolated by inertia counts (Sylvester's law:
    the number of negative pivots of ``K - omega^2 M`` is the number of frequencies below
    omega) and then found by Brent's method on f itself.  Meant for small systems (each root
    costs some 100 factorisations): it is the paper's reasoning made executable, and it agrees
    with :func:`eigen_modes` to rounding.
    """
    m, k, _, master = _check_system(mass, stiffness, master=master)
    omega = _substitution_frequencies(lambda w: k - w * w * m, m.shape[0], master)
    shapes = np.column_stack([_slave_ratios(k - w * w * m, master) for w in omega])
    return Modes(frequencies=omega, shapes=shapes, master=master, method="substitution")


def eigen_modes(mass, stiffness, master=0):
    """Frequencies and modes of ``M q'' + K q = 0`` from the generalized symmetric eigenproblem
    ``(K - omega^2 M) A = 0``, Eq. (2) (the traditional route).

    Parameters and returned fields are those of :func:`substitution_modes`; the eigenvectors are
    scaled so that the ``master`` component is 1.
    """
    m, k, _, master = _check_system(mass, stiffness, master=master)
    s, vecs = scipy.linalg.eigh(k, m)
    if np.any(np.abs(vecs[master]) < 1e-12 * np.max(np.abs(vecs), axis=0)):
        raise NumericalFailure(f"a mode has zero amplitude at master coordinate {master}",
                               master=master)
    return Modes(frequencies=np.sqrt(s), shapes=vecs / vecs[master], master=master,
                 method="eigenproblem")


def gyroscopic_substitution_modes(mass, gyroscopic, stiffness, master=0):
    """Frequencies and complex modes of ``M q'' + G q' + K q = 0`` by substitution.

    With ``q = lambda q_master exp(i omega t)`` the slave equations of
    ``Q(omega) = K + i omega G - omega^2 M`` give complex ratios ``lambda(omega)``; put into
    the master equation they leave one real equation in omega (Q is Hermitian for real omega
    because G is skew), whose positive roots are the frequencies.

    Parameters
    ----------
    mass, stiffness : array_like, shape (n, n)
        Symmetric positive definite mass and stiffness matrices (kg, N/m).
    gyroscopic : array_like, shape (n, n)
        Skew-symmetric gyroscopic matrix (N s/m), e.g. Coriolis ``2 m Omega`` terms.
    master : int, optional
        Master coordinate index (default 0).

    Returns
    -------
    Modes
        The n positive frequencies (rad/s, ascending) and complex ratio vectors: column ``j``
        is the mode ``exp(+i omega_j t)``; the mode at ``-omega_j`` is its complex conjugate.

    Raises
    ------
    NumericalFailure
        Repeated frequencies (e.g. an isotropic rotor at zero spin) or a mode without motion at
        the master coordinate: the ratios are then not defined.

    Notes
    -----
    With M and K positive definite and G skew the system is gyroscopically stable, so all
    frequencies are real; they are the imaginary parts of the eigenvalues of the quadratic
    eigenproblem (:func:`gyroscopic_eigen_modes`).  Roots are isolated as described in
    :func:`substitution_modes`.
    """
    m, k, g, master = _check_system(mass, stiffness, _square("gyroscopic", gyroscopic), master)

    def dyn(w):
        return k + 1j * w * g - w * w * m

    omega = _substitution_frequencies(dyn, m.shape[0], master)
    shapes = np.column_stack([_slave_ratios(dyn(w), master) for w in omega])
    return Modes(frequencies=omega, shapes=shapes, master=master, method="substitution")


def companion_matrix(mass, gyroscopic, stiffness):
    """First-order (companion) form ``z' = A z`` of ``M q'' + G q' + K q = 0``, ``z = (q, q')``."""
    m = _square("mass", mass)
    n = m.shape[0]
    k = _square("stiffness", stiffness, n)
    g = _square("gyroscopic", gyroscopic, n)
    minv_k = np.linalg.solve(m, k)
    minv_g = np.linalg.solve(m, g)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-minv_k, -minv_g]])


def gyroscopic_eigen_modes(mass, gyroscopic, stiffness, master=0):
    """Frequencies and complex modes of ``M q'' + G q' + K q = 0`` from the quadratic eigenproblem
    in companion form (the traditional route).

    The eigenvalues are ``+-i omega``; the n with positive imaginary part give the frequencies
    (rad/s, ascending) and their eigenvectors, scaled to master component 1, the modes.  Fields
    as in :func:`gyroscopic_substitution_modes`.
    """
    m, k, g, master = _check_system(mass, stiffness, gyroscopic, master)
    n = m.shape[0]
    vals, vecs = scipy.linalg.eig(companion_matrix(m, g, k))
    keep = np.argsort(vals.imag)[n:]
    vals, vecs = vals[keep], vecs[:n, keep]
    order = np.argsort(vals.imag)
    vals, vecs = vals[order], vecs[:, order]
    if np.any(np.abs(vals.real) > 1e-8 * np.abs(vals)):
        raise NumericalFailure("eigenvalues off the imaginary axis", eigenvalues=vals)
    return Modes(frequencies=vals.imag, shapes=vecs / vecs[master], master=master,
                 method="eigenproblem")
