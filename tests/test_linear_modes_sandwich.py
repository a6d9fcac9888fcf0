"""Sandwich beam: substitution with the derived ratio relation against 2N Ritz and Table 3."""

import numpy as np
import numpy.polynomial.polynomial as npoly
import pytest

from linear_modes import sandwich
from orbits.errors import InputError

TABLE2 = sandwich.SandwichBeam()
OTHER = sandwich.SandwichBeam(youngs_modulus=70e9, core_shear_modulus=0.1e9, face_density=2700,
                              core_density=100, face_thickness=0.001, core_thickness=0.02,
                              length=0.5)


def per_n_matrices(beam, n):
    """2x2 mass and stiffness of half-wave n from the energies (per unit width, times 2/L)."""
    k = n * np.pi / beam.length
    e, g, rf, rc = (beam.youngs_modulus, beam.core_shear_modulus, beam.face_density,
                    beam.core_density)
    hf, hc = beam.face_thickness, beam.core_thickness
    m12 = rf * hc * hf * hf * k / 2
    m = np.array([[2 / 3 * rf * hf ** 3 * k * k + beam.mass_per_area, m12],
                  [m12, rf * hf * hc * hc / 2 + rc * hc ** 3 / 12]])
    k12 = e * hf * hf * hc * k ** 3 / 2 - g * hc * k
    kk = np.array([[2 / 3 * e * hf ** 3 * k ** 4 + g * hc * k * k, k12],
                   [k12, e * hf * hc * hc * k * k / 2 + g * hc]])
    return m, kk


@pytest.mark.parametrize("beam", [TABLE2, OTHER])
def test_substitution_equals_ritz(beam):
    sub, rz = sandwich.substitution(30, beam), sandwich.ritz(30, beam)
    np.testing.assert_allclose(sub.frequencies_hz, rz.frequencies_hz, rtol=1e-12)
    np.testing.assert_allclose(sub.second_spectrum_hz, rz.second_spectrum_hz, rtol=1e-12)
    np.testing.assert_allclose(sub.ratios, rz.ratios, rtol=1e-10, atol=1e-11)
    np.testing.assert_allclose(sub.angular_frequencies, 2 * np.pi * sub.frequencies_hz,
                               rtol=1e-15)


@pytest.mark.parametrize("beam", [TABLE2, OTHER])
def test_ritz_equals_per_mode_determinant(beam):
    # independent of the quadrature: the 2x2 problem of each n written from the energies
    rz = sandwich.ritz(6, beam)
    for n in range(1, 7):
        m, k = per_n_matrices(beam, n)
        s = np.sort(np.linalg.eigvals(np.linalg.solve(m, k)).real)
        np.testing.assert_allclose(np.sqrt(s) / (2 * np.pi),
                                   [rz.frequencies_hz[n - 1], rz.second_spectrum_hz[n - 1]],
                                   rtol=1e-12)


@pytest.mark.parametrize("beam", [TABLE2, OTHER])
def test_spurious_root_lambda_zero_rejected(beam):
    sub = sandwich.substitution(8, beam)
    for n in range(1, 9):
        m, k = per_n_matrices(beam, n)
        # lambda = 0 (core does not rotate) makes w alone satisfy the w equation: s = K11/M11
        assert sub.rejected_hz[n - 1] == pytest.approx(np.sqrt(k[0, 0] / m[0, 0]) / (2 * np.pi),
                                                       rel=1e-12)
        # and it is not a frequency of the beam
        genuine = np.array([sub.frequencies_hz[n - 1], sub.second_spectrum_hz[n - 1]])
        assert np.min(np.abs(genuine - sub.rejected_hz[n - 1]) / genuine) > 1e-6


def test_core_rotation_ratio_is_the_mode_shape():
    rz = sandwich.ritz(5, TABLE2)
    for n in range(1, 6):
        lam = sandwich.core_rotation_ratio(TABLE2, n, rz.angular_frequencies[n - 1])
        assert lam == pytest.approx(rz.ratios[n - 1], rel=1e-10)


def test_table3_substitution_row():
    ours = sandwich.substitution(5, TABLE2).frequencies_hz
    paper = np.array(sandwich.PAPER_TABLE3["Substitution method"])
    assert np.all(np.abs(ours - paper) <= 0.5)
    # Ref. [19] is a higher-order sandwich theory (not this model): 0.8-3.1 % lower, not tested
    # for agreement; the claim in the notes is only that it lies below this model
    assert np.all(np.array(sandwich.PAPER_TABLE3["Ref. [19]"]) < ours)


@pytest.mark.parametrize("power", [1, 2])
def test_paper_eq31_as_printed_has_no_real_first_spectrum(power):
    # the claim in the notes: lambda = 1 - (L/(n pi))^power m omega^2/(h_c G_xz) in Eq. (30)
    # gives no real root below the second spectrum for Table 2
    b = TABLE2
    hf, hc, m = b.face_thickness, b.core_thickness, b.mass_per_area
    for n in range(1, 6):
        k = n * np.pi / b.length
        s = npoly.Polynomial([0.0, 1.0])
        lam = 1 - (1 / k) ** power * m * s / (hc * b.core_shear_modulus)
        d = hc * hc * hf / 2 * lam ** 2 + hc * hf * hf * lam + 2 * hf ** 3 / 3
        inertia = b.face_density * d + b.core_density * hc ** 3 / 12 * lam ** 2
        eq30 = (-m * s - inertia * s * k * k + b.youngs_modulus * d * k ** 4
                + b.core_shear_modulus * hc * (1 - lam) ** 2 * k * k)
        roots = eq30.roots()
        real = roots[np.abs(roots.imag) < 1e-9 * np.abs(roots)].real
        assert not np.any((real > 0) & (real < (2 * np.pi * 5000) ** 2))


def test_bad_input():
    with pytest.raises(InputError, match="face_thickness"):
        sandwich.SandwichBeam(face_thickness=0.0)
    with pytest.raises(InputError, match="core_shear_modulus"):
        sandwich.SandwichBeam(core_shear_modulus=-1.0)
    with pytest.raises(InputError, match="modes"):
        sandwich.substitution(0)
    with pytest.raises(InputError, match="modes"):
        sandwich.ritz(0)
