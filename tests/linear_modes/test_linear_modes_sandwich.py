"""Sandwich beam: substitution with the derived ratio relation against 2N Ritz and Table 3."""

import mpmath
import numpy as np
import numpy.polynomial.polynomial as npoly
import pytest

from linear_modes import sandwich
from orbits.plumbing.errors import InputError, NumericalFailure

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


def per_n_frequencies_hz(beam, n):
    """Both frequencies of half-wave n from the 2x2 energy matrices in 40-digit arithmetic
    (the entries written out here from the energies of the module docstring)."""
    mpmath.mp.dps = 40
    e, g, rf, rc, hf, hc, length = (mpmath.mpf(v) for v in (
        beam.youngs_modulus, beam.core_shear_modulus, beam.face_density, beam.core_density,
        beam.face_thickness, beam.core_thickness, beam.length))
    k = n * mpmath.pi / length
    m = 2 * rf * hf + rc * hc
    m11, m12, m22 = 2 * rf * hf ** 3 * k * k / 3 + m, rf * hc * hf * hf * k / 2, \
        rf * hf * hc * hc / 2 + rc * hc ** 3 / 12
    k11, k12, k22 = 2 * e * hf ** 3 * k ** 4 / 3 + g * hc * k * k, \
        e * hf * hf * hc * k ** 3 / 2 - g * hc * k, e * hf * hc * hc * k * k / 2 + g * hc
    a, b, c = m11 * m22 - m12 ** 2, -(m11 * k22 + m22 * k11 - 2 * m12 * k12), k11 * k22 - k12 ** 2
    d = mpmath.sqrt(b * b - 4 * a * c)
    return [float(mpmath.sqrt(s) / (2 * mpmath.pi)) for s in ((-b - d) / (2 * a), (-b + d) / (2 * a))]


def random_beams(count, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield sandwich.SandwichBeam(
            youngs_modulus=10 ** rng.uniform(9, 12), core_shear_modulus=10 ** rng.uniform(6, 10),
            face_density=10 ** rng.uniform(3, 4.3), core_density=10 ** rng.uniform(1, 3),
            face_thickness=10 ** rng.uniform(-4, -2), core_thickness=10 ** rng.uniform(-3, -1),
            length=10 ** rng.uniform(-1, 1))


def test_substitution_on_random_beams_against_high_precision():
    # includes beams whose spurious root (lambda = 0) lies close to the first-spectrum root
    for beam in random_beams(60):
        sub = sandwich.substitution(4, beam)
        for n in range(1, 5):
            np.testing.assert_allclose(
                [sub.frequencies_hz[n - 1], sub.second_spectrum_hz[n - 1]],
                per_n_frequencies_hz(beam, n), rtol=1e-11)


def test_tiny_and_huge_scales():
    # a vanishing core shear modulus: the faces alone, still a well-posed 2x2 problem per n
    beam = sandwich.SandwichBeam(core_shear_modulus=1e-300)
    for method in sandwich.METHODS.values():
        res = method(3, beam)
        for n in range(1, 4):
            np.testing.assert_allclose(
                [res.frequencies_hz[n - 1], res.second_spectrum_hz[n - 1]],
                per_n_frequencies_hz(beam, n), rtol=1e-11)
    # k = pi / L overflows: reported, naming the parameters involved
    for method in sandwich.METHODS.values():
        with pytest.raises(NumericalFailure, match="length"):
            method(2, sandwich.SandwichBeam(length=1e-300))
        with pytest.raises(NumericalFailure, match="core_shear_modulus"):
            method(2, sandwich.SandwichBeam(core_shear_modulus=1e-310))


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
    with pytest.raises(InputError, match="modes"):
        sandwich.substitution(True)
    with pytest.raises(InputError, match="length"):
        sandwich.SandwichBeam(length="0.3")
    with pytest.raises(InputError, match="core_density"):
        sandwich.SandwichBeam(core_density=True)
    for n in (0, 2.5, True):
        with pytest.raises(InputError, match="n must be"):
            sandwich.core_rotation_ratio(TABLE2, n, 1000.0)
    with pytest.raises(InputError, match="angular_frequency"):
        sandwich.core_rotation_ratio(TABLE2, 1, "a")


def test_size_bounds_name_their_reason():
    with pytest.raises(InputError, match=r"modes must be .* <= 2000.*\(time"):
        sandwich.substitution(10 ** 6)
    for call in (sandwich.ritz, sandwich.ritz_matrices):
        with pytest.raises(InputError, match=r"<= 200.*O\(N\^4\)"):
            call(201)


def test_extreme_scales_name_the_parameters():
    with pytest.raises(NumericalFailure) as exc:
        sandwich.substitution(2, sandwich.SandwichBeam(length=1e-300))
    assert "length" in exc.value.reached["parameters"]
    assert str(exc.value).endswith("face_thickness, length)")


def test_results_and_beam_to_dict():
    import json
    beam = sandwich.SandwichBeam()
    assert beam.to_dict() == {"youngs_modulus": 210e9, "core_shear_modulus": 0.022e9,
                              "face_density": 7900.0, "core_density": 60.0,
                              "face_thickness": 0.002, "core_thickness": 0.030, "length": 0.300}
    res = sandwich.substitution(3, beam)
    data = res.to_dict()
    assert data["frequencies_hz"] == list(res.frequencies_hz)
    json.dumps(data, allow_nan=False)
