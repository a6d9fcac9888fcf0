"""Shared root finding, validation and floating-point guard of the linear_modes routes."""

import functools

import numpy as np
import numpy.polynomial.polynomial as npoly

from orbits.plumbing.checks import check_integer
from orbits.plumbing.errors import InputError, NumericalFailure

_EPS = np.finfo(float).eps

#: Largest number N of half-wave numbers for the O(N) beam routes (substitution, exact).  Time:
#: substitution solves and polishes one cubic per n (milliseconds each), so N = 5000 takes
#: tens of seconds; accuracy: the rounding of the substitution cubic grows like
#: (r beta)^2 eps (r beta = n pi h / (L sqrt 12)), about 1e-9 relative at n = 5000, h/L -> 1.
MAX_MODES = 5000
#: The same for the sandwich beam, whose substitution cubic is built from more polynomial
#: products (a few times the Timoshenko beam's cost per n), so N = 2000 takes tens of seconds.
MAX_SANDWICH_MODES = 2000
#: Largest N for the 2N-term Ritz routes.  Time: each of the 2N eigenpairs of the 2N x 2N
#: pencil is refined by inverse iteration with its own LU factorisation, O(N^4) in all, so
#: N = 200 takes about a minute (16 times N = 100).
MAX_RITZ_MODES = 200


def check_modes(modes, high=MAX_MODES, why="time: substitution solves one cubic per n"):
    """The number N of half-wave numbers, an integer in [1, ``high``] (not a bool, not 2.5)."""
    try:
        return check_integer("modes", modes, low=1, high=high)
    except InputError as exc:
        if isinstance(modes, (int, np.integer)) and not isinstance(modes, bool) and modes > high:
            raise InputError(f"{exc} ({why})") from None
        raise


def in_double_range(what, names):
    """Decorator: a floating-point overflow, invalid operation or division by zero inside the
    function (which numpy would only warn about, leaving inf or nan in the result) becomes a
    :class:`NumericalFailure` saying that ``what`` leaves double precision for the parameters
    ``names``; ``reached["parameters"]`` holds the names (a command line maps them to flags).
    """

    def wrap(func):
        @functools.wraps(func)
        def guarded(*args, **kwargs):
            try:
                with np.errstate(over="raise", invalid="raise", divide="raise"):
                    return func(*args, **kwargs)
            except InputError:
                raise
            except (FloatingPointError, OverflowError, ValueError) as exc:
                # ValueError: numpy's LinAlgError or scipy's "array must not contain infs or
                # NaNs" on an intermediate that left the range (the inputs were checked)
                cause = exc.args[-1] if exc.args else type(exc).__name__
                raise NumericalFailure(range_message(what, names, cause), parameters=names,
                                       what=what, cause=str(cause)) from None

        return guarded

    return wrap


def range_message(what, names, cause):
    """The message of :func:`in_double_range`."""
    return with_parameters(f"{what} leave the double-precision range ({cause}): the values "
                           "are too extreme", names)


def with_parameters(message, names):
    """``message`` ending in ``(parameters: a, b)``: the parameters a failure depends on, in
    one place that a command line rewrites as its flags (see ``linear_modes.cli.common``)."""
    return f"{message} (parameters: {', '.join(names)})"


def polish(poly, t, spurious=None, max_steps=100):
    """Newton's method on the polynomial ``poly`` from ``t``, iterated to convergence.

    With ``spurious`` given, the iteration runs on ``poly(t) / (t - spurious)`` (Maehly's
    implicit deflation): it converges to the root near ``t`` and never to the spurious root,
    however close the two are.
    """
    dpoly = poly.deriv()
    for _ in range(max_steps):
        value, slope = poly(t), dpoly(t)
        if value == 0:
            return t
        inv = slope / value if spurious is None else slope / value - 1.0 / (t - spurious)
        if inv == 0 or not np.isfinite(inv):
            break
        step = 1.0 / inv
        t = t - step
        if abs(step) <= 2 * _EPS * abs(t):
            return t
    # rounding may make the last steps oscillate at the level of a few ulps; accept that, but
    # not a failure to approach the root at all
    if abs(poly(t)) > 1e3 * _EPS * np.max(np.abs(poly.coef)) * max(1.0, abs(t)) ** poly.degree():
        raise NumericalFailure("Newton polishing of a substitution root did not converge",
                               root=t)
    return t


def genuine_roots(cubic, spurious, name, n):
    """The two genuine roots, ascending, of a substitution cubic with a known spurious root.

    ``spurious`` is divided out and checked to be a root (remainder at rounding level); the
    roots of the deflated quadratic must be real; each is then polished on the cubic itself
    with the spurious root deflated implicitly (:func:`polish`), so that the rounding of the
    division does not remain in the result.  ``name`` (e.g. ``"lambda = -1"``) and ``n`` (the
    half-wave number) go into the error messages.
    """
    quadratic, remainder = divmod(cubic, npoly.Polynomial([-spurious, 1.0]))
    scale = np.max(np.abs(cubic.coef)) * max(1.0, abs(spurious)) ** 3
    if abs(remainder.coef[0]) > 1e-9 * scale:
        raise NumericalFailure(f"{name} is not a root of the substitution cubic", n=n,
                               remainder=remainder.coef[0])
    candidates = quadratic.roots()
    if len(candidates) != 2:
        raise NumericalFailure("the deflated substitution equation is not a quadratic", n=n,
                               coefficients=quadratic.coef)
    roots = []
    for root in candidates:
        if abs(root.imag) > 1e-8 * abs(root):
            raise NumericalFailure("complex root of the substitution equation", n=n, root=root)
        roots.append(polish(cubic, root.real, spurious=spurious))
    return np.sort(roots)
