"""Force expansion about L4 against the exact CR3BP forces and against sympy's series."""

import numpy as np
import pytest
import sympy as sp

from orbits.model import cr3bp
from orbits.series import polynomials as poly
from orbits.plumbing.errors import InputError
from orbits.series.expansion import effective_potential_expansion, force_expansion
from reference import EARTH_MOON


def exact_nonlinear_force(q, mu, expansion):
    """N1, N2 from the closed-form acceleration, minus the linear stiffness terms."""
    rot = expansion.rotation
    pos = cr3bp.l4_position(mu) + rot @ q
    grad = rot.T @ cr3bp.acceleration(np.r_[pos, 0.0, 0.0], mu)[2:]
    return grad + np.array([expansion.k1 * q[0], expansion.k2 * q[1]])


@pytest.mark.parametrize("master", ["tangential", "radial"])
def test_truncation_error_scales_with_degree(mass_ratio, master):
    rng = np.random.default_rng(1)
    for degree in (3, 8):
        exp = force_expansion(mass_ratio, degree, master)
        for _ in range(5):
            direction = rng.normal(size=2)
            direction /= np.linalg.norm(direction)
            errs = []
            for s in (0.04, 0.02):
                q = s * direction
                approx = np.array([poly.evaluate(exp.n1, *q), poly.evaluate(exp.n2, *q)])
                errs.append(np.abs(approx - exact_nonlinear_force(q, mass_ratio, exp)).max())
            # the first neglected term has degree + 1: halving the size divides the error by
            # about 2**(degree + 1)
            assert errs[1] < errs[0] / 2 ** (degree + 1) * 1.6
            # the first neglected force term, grad T_(n+2), is below (n + 2)^2 |q|^(n+1) (|P_m'| <= m(m+1)/2)
            assert errs[0] < (degree + 2) ** 2 * 0.04 ** (degree + 1)


def test_degree_twenty_matches_exact_forces_to_rounding():
    exp = force_expansion(EARTH_MOON, 20)
    q = np.array([0.05, -0.03])
    approx = np.array([poly.evaluate(exp.n1, *q), poly.evaluate(exp.n2, *q)])
    assert np.abs(approx - exact_nonlinear_force(q, EARTH_MOON, exp)).max() < 1e-15


def test_stiffnesses_are_minus_the_hessian_eigenvalues(mass_ratio):
    exp = force_expansion(mass_ratio, 2, "tangential")
    eig = np.linalg.eigvalsh(cr3bp.l4_hessian(mass_ratio))
    assert exp.k1 == pytest.approx(-eig[0], rel=1e-13)
    assert exp.k2 == pytest.approx(-eig[1], rel=1e-13)
    radial = force_expansion(mass_ratio, 2, "radial")
    assert radial.k1 == pytest.approx(-eig[1], rel=1e-13)
    assert radial.k2 == pytest.approx(-eig[0], rel=1e-13)
    # the product of the eigenvalues is 27 mu (1 - mu) / 4 (closed form)
    assert exp.k1 * exp.k2 == pytest.approx(27 * mass_ratio * (1 - mass_ratio) / 4, rel=1e-12)


@pytest.mark.parametrize("dimension", [2, 3])
def test_potential_against_sympy_taylor_series(dimension):
    mu = EARTH_MOON
    degree = 4
    coeffs = effective_potential_expansion(mu, degree, "tangential", dimension)
    assert coeffs.shape == (degree + 1,) * dimension
    rot, _, _ = cr3bp.principal_frame(mu, "tangential")
    xi, eta, zeta, t = sp.symbols("xi eta zeta t")
    x0, y0 = sp.Rational(1, 2) - sp.nsimplify(mu), sp.sqrt(3) / 2
    e1 = [sp.Float(v, 30) for v in rot[:, 0]]
    e2 = [sp.Float(v, 30) for v in rot[:, 1]]
    x = x0 + t * (xi * e1[0] + eta * e2[0])
    y = y0 + t * (xi * e1[1] + eta * e2[1])
    z2 = (t * zeta) ** 2 if dimension == 3 else 0
    m = sp.nsimplify(mu)
    omega = (x ** 2 + y ** 2) / 2 + (1 - m) / sp.sqrt((x + m) ** 2 + y ** 2 + z2) \
        + m / sp.sqrt((x - 1 + m) ** 2 + y ** 2 + z2)
    series = sp.series(omega, t, 0, degree + 1).removeO()
    variables = (xi, eta, zeta)[:dimension]
    for d in range(degree + 1):
        part = sp.Poly(sp.expand(series.coeff(t, d)), *variables) if d else None
        for powers in np.ndindex(coeffs.shape):
            if sum(powers) != d:
                continue
            monomial = sp.Mul(*(v ** p for v, p in zip(variables, powers)))
            ref = (float(series.coeff(t, 0).evalf(20)) if d == 0 else
                   float(part.coeff_monomial(monomial)))
            assert coeffs[powers] == pytest.approx(ref, rel=1e-12, abs=1e-13)


def test_bad_input():
    with pytest.raises(InputError, match="degree"):
        force_expansion(EARTH_MOON, 0)
    with pytest.raises(InputError, match="Routh"):
        force_expansion(0.04, 3)
    with pytest.raises(InputError, match="master"):
        force_expansion(EARTH_MOON, 3, "diagonal")
    with pytest.raises(InputError, match="dimension"):
        force_expansion(EARTH_MOON, 3, dimension=1)
