"""Invariant relations and the reduced equation, checked against the exact CR3BP flow."""

import dataclasses
import math

import numpy as np
import pytest

from orbits.model import cr3bp, spatial
from orbits.series import polynomials as poly
from orbits.plumbing.errors import NumericalFailure
from orbits.series.expansion import force_expansion
from orbits.model.cr3bp import mode_frequencies
from orbits.series.modes import MODES, linear_frequencies, slave_matrix
from orbits.series.relations import build_relations, invariance_residual
from reference import EARTH_MOON


def exact_principal_acceleration(xi, eta, xi_dot, eta_dot, mu, master):
    """(xi'', eta'') from the closed-form synodic equations of motion."""
    rot, _, _ = cr3bp.principal_frame(mu, master)
    syn = cr3bp.principal_to_synodic(np.array([xi, eta, xi_dot, eta_dot]), mu, master)
    return rot.T @ cr3bp.acceleration(syn, mu)[2:]


def invariance_defect(rel, mu, master, u, v):
    """Defect of the invariance conditions at (u, v) with the exact (untruncated) forces."""
    f1, f2 = rel.f1, rel.f2
    eta, eta_dot = poly.evaluate(f1, u, v), poly.evaluate(f2, u, v)
    xi_dd, eta_dd = exact_principal_acceleration(u, eta, v, eta_dot, mu, master)
    d1 = poly.evaluate(poly.derivative(f1, 0), u, v) * v + poly.evaluate(poly.derivative(f1, 1), u, v) * xi_dd - eta_dot
    d2 = poly.evaluate(poly.derivative(f2, 0), u, v) * v + poly.evaluate(poly.derivative(f2, 1), u, v) * xi_dd - eta_dd
    return max(abs(d1), abs(d2)), xi_dd


@pytest.mark.parametrize("family", ["long", "short"])
@pytest.mark.parametrize("master", ["tangential", "radial"])
def test_invariance_on_random_points(mass_ratio, family, master):
    rng = np.random.default_rng(7)
    cases = ((3, (4e-3, 2e-3)), (5, (5e-2, 2.5e-2)))
    if master == "radial" and family == "long":
        # these relations converge only for much smaller orbits (see orbits.series.models)
        cases = ((3, (2e-3, 1e-3)), (5, (8e-3, 4e-3)))
    for degree, sizes in cases:
        exp = force_expansion(mass_ratio, degree, master)
        rel = build_relations(exp, family, degree)
        w = rel.frequency
        # size of the whole displacement (xi, eta) per unit xi on the linear mode
        stretch = 1.0 + abs(rel.f1[0, 1]) * w
        for _ in range(4):
            theta = rng.uniform(0, 2 * np.pi)
            defects, g_errors = [], []
            for size in sizes:
                s = size / stretch
                u, v = s * np.cos(theta), -s * w * np.sin(theta)
                defect, xi_dd = invariance_defect(rel, mass_ratio, master, u, v)
                defects.append(defect)
                g_errors.append(abs(poly.evaluate(rel.g, u, v) - xi_dd))
            # exact to degree N: the defects fall like size^(N+1), as does the reduced
            # equation's error against the exact xi''
            for err in (defects, g_errors):
                assert err[0] > 1e-14  # the truncation error is resolved, not rounding
                assert err[1] < err[0] / 2 ** (degree + 1) * 1.7


def l4_jacobian_modes(mu):
    """Eigen-decomposition of the synodic L4 Jacobian built from the closed-form Hessian."""
    h = cr3bp.l4_hessian(mu)
    jac = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [h[0, 0], h[0, 1], 0, 2], [h[1, 0], h[1, 1], -2, 0]])
    vals, vecs = np.linalg.eig(jac)
    keep = vals.imag > 0
    order = np.argsort(vals.imag[keep])
    return vals.imag[keep][order], vecs[:, keep][:, order]


@pytest.mark.parametrize("family", ["long", "short"])
@pytest.mark.parametrize("master", ["tangential", "radial"])
def test_degree_one_is_the_linear_mode(mass_ratio, family, master):
    rel = build_relations(force_expansion(mass_ratio, 1, master), family, 1)
    freqs, vecs = l4_jacobian_modes(mass_ratio)
    k = 0 if family == "long" else 1
    assert rel.frequency == pytest.approx(freqs[k], rel=1e-12)
    # eta = a xi' with xi ~ exp(i w t): eta / xi = i w a on the eigenvector
    rot, _, _ = cr3bp.principal_frame(mass_ratio, master)
    xi, eta = rot.T @ vecs[:2, k]
    assert eta / xi == pytest.approx(1j * rel.frequency * rel.f1[0, 1], rel=1e-10)
    # and eta' = F2 = b u with b = -w^2 a: the velocity part of the eigenvector
    xi_dot, eta_dot = rot.T @ vecs[2:, k]
    assert eta_dot / xi == pytest.approx(rel.f2[1, 0], rel=1e-10)


def test_internal_residuals_vanish_to_rounding():
    # the conditions solved on the circle, restated in monomials (invariance_residual)
    exp = force_expansion(EARTH_MOON, 15)
    rel = build_relations(exp, "long", 15)
    (r1, r2), g = invariance_residual(rel)
    w = rel.frequency
    for n in range(1, 16):
        scale = sum(abs(rel.f1[n - j, j]) * w ** j for j in range(n + 1)) + 1.0
        res = sum((abs(r1[n - j, j]) + abs(r2[n - j, j])) * w ** j for j in range(n + 1))
        assert res < 1e-13 * scale
    # and the reduced equation formed there is the engine's
    assert np.allclose(g, rel.g, rtol=0, atol=1e-13 * np.abs(rel.g).max())


def test_vertical_residuals_vanish_to_rounding():
    # the same restatement for the four slaves of the vertical mode, to degree 8: the monomial
    # forms derived from the circle carry the basis conversion's rounding, which grows about
    # 4x per degree here (4e-14 of the forms' size at degree 8, 7e-13 at 12)
    exp = force_expansion(EARTH_MOON, 8, dimension=3)
    rel = build_relations(exp, "vertical", 8)
    res, g = invariance_residual(rel)
    for n in range(1, 9):
        scale = sum(abs(rel.p[k, n - j, j]) for k in range(4) for j in range(n + 1)) + 1.0
        assert sum(abs(res[k, n - j, j]) for k in range(4) for j in range(n + 1)) < 1e-13 * scale
    assert np.allclose(g, rel.g, rtol=0, atol=1e-13 * np.abs(rel.g).max())
    # a wrong slave is seen: the residual check is not empty
    wrong = dataclasses.replace(rel, slaves=rel.slaves * (1.0 + 1e-6))
    assert np.abs(invariance_residual(wrong)[0]).max() > 1e-8


@pytest.mark.parametrize("family", ["long", "short", "vertical"])
def test_slave_matrix_carries_the_other_modes(mass_ratio, family):
    # the per-harmonic systems (i w h - M) x = -r are singular exactly at the other modes'
    # frequencies: M's eigenvalues are +-i w_other, against the eigenvalues of the L4 Jacobian
    # (orbits.model.spatial, synodic frame) and the vertical frequency 1
    exp = force_expansion(mass_ratio, 1, dimension=3 if family == "vertical" else 2)
    w = linear_frequencies(exp)[family]
    mat, _ = slave_matrix(MODES[family], exp.stiffnesses, w)
    freqs = np.sort(np.abs(np.linalg.eigvals(spatial.l4_jacobian(mass_ratio)).imag))[::2]
    expected = [f for f in freqs if abs(f - w) > 1e-9 * w]
    if family != "vertical":
        expected = [f for f in expected if abs(f - 1.0) > 1e-12]   # no vertical slave in the plane
    got = np.sort(np.linalg.eigvals(mat).imag)
    assert np.allclose(np.abs(np.linalg.eigvals(mat).real), 0.0, atol=1e-12)
    assert np.allclose(got[got > 0], np.sort(expected), rtol=1e-12)


def test_reduced_equation_keeps_odd_velocity_terms():
    rel = build_relations(force_expansion(EARTH_MOON, 3), "long", 3)
    coeffs = rel.paper_coefficients()
    # no reversing symmetry about L4: the terms the paper's Eq. (42) omits are not small
    for key in ("uv", "u^2 v", "v^3"):
        assert abs(coeffs[key]) > 1e-2
    assert coeffs["S1"] == pytest.approx(rel.frequency ** 2, rel=1e-13)


def test_small_divisor_reported():
    modes = cr3bp.l4_linearization(EARTH_MOON)
    rel = build_relations(force_expansion(EARTH_MOON, 5), "long", 5)
    assert rel.small_divisor == pytest.approx(abs(3 * modes.frequency_long - modes.frequency_short), rel=1e-12)
    assert rel.small_divisor_degree == 3
    assert rel.warnings == ()


def test_planar_mode_of_a_spatial_expansion_lives_in_the_plane():
    # a planar mode built on the spatial expansion uses its invariant plane z = 0: the same
    # relations, and no vertical slave, so |w_short - 1| (0.045 for Earth-Moon) is no divisor
    spatial = build_relations(force_expansion(EARTH_MOON, 5, dimension=3), "short", 5)
    planar = build_relations(force_expansion(EARTH_MOON, 5), "short", 5)
    assert spatial.expansion.dimension == 2 and spatial.slave_names == ("eta", "eta'")
    assert np.array_equal(spatial.slaves, planar.slaves) and np.array_equal(spatial.g, planar.g)
    modes = cr3bp.l4_linearization(EARTH_MOON)
    assert abs(modes.frequency_short - 1.0) < 0.05
    # the smallest |h w_short - w_long| of degrees 2..5 is at h = 0
    assert spatial.small_divisor == pytest.approx(modes.frequency_long, rel=1e-12)


def test_near_resonance_warns():
    # mu = 0.001: 12 w_long is within 1 % of w_short, met from degree 12 on
    rel = build_relations(force_expansion(0.001, 12), "long", 12)
    assert rel.small_divisor_degree == 12
    assert any("resonance" in w for w in rel.warnings)
    assert build_relations(force_expansion(0.001, 11), "long", 11).warnings == ()


def test_exact_resonance_fails():
    # 3 w_long = w_short when w_long^2 = 1/10, i.e. mu (1 - mu) = 4 (9/100) / 27
    p = 4 * 0.09 / 27
    mu = (1 - math.sqrt(1 - 4 * p)) / 2
    w_long, w_short = mode_frequencies(*(lambda e: (e.k1, e.k2))(force_expansion(mu, 1)))
    assert 3 * w_long == pytest.approx(w_short, rel=1e-12)
    with pytest.raises(NumericalFailure, match="resonance"):
        build_relations(force_expansion(mu, 3), "long", 3)
    # the short family has no such resonance
    assert build_relations(force_expansion(mu, 3), "short", 3).small_divisor > 0.1


def test_complex_basis_round_trip_and_evaluation():
    # orbits.series.reduced against numpy's own monomial evaluation (polyval2d), on random polynomials
    from orbits.series import reduced

    rng = np.random.default_rng(3)
    degree, w = 6, 0.37
    p = poly.truncate(rng.standard_normal((degree + 1, degree + 1)), degree)
    p[0, 0] = 0.0
    c = reduced.monomials_to_complex(p, w)
    for n in range(degree + 1):  # a real polynomial: c[n, n - p] = conj(c[n, p])
        assert np.allclose(c[n, :n + 1], np.conj(c[n, n::-1]), rtol=0, atol=1e-13)
    assert np.allclose(reduced.complex_to_monomials(c, w), p, rtol=0, atol=1e-12)
    u, v = rng.uniform(-0.5, 0.5, 7), rng.uniform(-0.5, 0.5, 7)
    assert np.allclose(reduced.evaluate_complex(c, u, v, w), np.polynomial.polynomial.polyval2d(u, v, p),
                       rtol=1e-12, atol=1e-13)


@pytest.mark.parametrize("family", ["long", "short"])
def test_high_degree_relations_are_invariant_under_the_exact_flow(family):
    # degree 30, evaluated in the stable basis, against the closed-form CR3BP accelerations:
    # on a circle well inside convergence the invariance defect is rounding, far below the
    # degree-5 relations' truncation defect there
    from orbits.series import reduced

    def defect(rel, size):
        w = rel.frequency
        theta = np.linspace(0.0, 2 * np.pi, 9)[:-1]
        u, v = size * np.cos(theta), -size * w * np.sin(theta)
        f1 = lambda a, b: reduced.evaluate_complex(rel.slaves_complex[0], a, b, w)  # noqa: E731
        f2 = lambda a, b: reduced.evaluate_complex(rel.slaves_complex[1], a, b, w)  # noqa: E731
        worst = 0.0
        for a, b in zip(u, v):
            eta, eta_dot = f1(a, b), f2(a, b)
            xi_dd, eta_dd = exact_principal_acceleration(a, eta, b, eta_dot, EARTH_MOON, "tangential")
            h = 1e-6 * size   # F_u, F_v by central differences, not the package's derivatives
            d1 = ((f1(a + h, b) - f1(a - h, b)) * b + (f1(a, b + h) - f1(a, b - h)) * xi_dd) / (2 * h)
            d2 = ((f2(a + h, b) - f2(a - h, b)) * b + (f2(a, b + h) - f2(a, b - h)) * xi_dd) / (2 * h)
            worst = max(worst, abs(d1 - eta_dot), abs(d2 - eta_dd))
        return worst / (size * w * w)     # relative to the acceleration scale

    size = 0.05 if family == "long" else 0.2
    high = build_relations(force_expansion(EARTH_MOON, 30), family, 30)
    low = build_relations(force_expansion(EARTH_MOON, 5), family, 5)
    assert defect(high, size) < 1e-8
    assert defect(low, size) > 1e3 * defect(high, size)
