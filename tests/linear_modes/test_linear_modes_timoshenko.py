"""Simply supported Timoshenko beam: substitution, 2N Ritz and exact; the paper's Table 1."""

import mpmath
import numpy as np
import pytest

from linear_modes import timoshenko
from orbits.plumbing.errors import InputError

CASES = [(0.001, 1.0, 0.3), (0.01, 1.0, 0.3), (0.1, 5 / 6, 0.3), (0.2, 5 / 6, 0.25),
         (0.5, 1.0, 0.0), (0.9, 0.7, 0.45)]


def field_determinant(ratio, kappa, nu, n, omega_big):
    """det of the beam field equations for w = sin, phi = cos, in (w, phi) coordinates
    (units L = rho A = E I = 1), scaled to be dimensionless."""
    r2 = ratio ** 2 / 12
    kga = kappa / (2 * (1 + nu)) / r2
    k = n * np.pi
    s = omega_big ** 4
    a = np.array([[kga * k * k - s, -kga * k], [-kga * k, k * k + kga - r2 * s]])
    return np.linalg.det(a) / (np.abs(a[0, 0]) + kga * k * k) / (np.abs(a[1, 1]) + kga)


@pytest.mark.parametrize("ratio, kappa, nu", CASES)
def test_exact_satisfies_field_equations(ratio, kappa, nu):
    ex = timoshenko.exact(ratio, 12, kappa, nu)
    for n in range(1, 13):
        for omega_big in (ex.frequencies[n - 1], ex.second_spectrum[n - 1]):
            assert abs(field_determinant(ratio, kappa, nu, n, omega_big)) < 1e-12
    assert np.all(np.diff(ex.frequencies) > 0)
    assert np.all(ex.second_spectrum > ex.frequencies)


@pytest.mark.parametrize("ratio, kappa, nu", CASES)
def test_substitution_and_ritz_equal_exact(ratio, kappa, nu):
    ex = timoshenko.exact(ratio, 25, kappa, nu)
    for method in (timoshenko.substitution, timoshenko.ritz):
        res = method(ratio, 25, kappa, nu)
        np.testing.assert_allclose(res.frequencies, ex.frequencies, rtol=1e-11)
        np.testing.assert_allclose(res.second_spectrum, ex.second_spectrum, rtol=1e-11)
        np.testing.assert_allclose(res.ratios, ex.ratios, rtol=1e-9, atol=1e-13)
    sub = timoshenko.substitution(ratio, 25, kappa, nu)
    assert np.all((sub.ratios > -1) & (sub.ratios < 0))


def test_thin_beam_tends_to_euler_bernoulli():
    ex = timoshenko.exact(1e-5, 5)
    np.testing.assert_allclose(ex.frequencies, np.arange(1, 6) * np.pi, rtol=1e-8)


@pytest.mark.parametrize("ratio, kappa, nu", CASES)
def test_spurious_root_rejected(ratio, kappa, nu):
    sub = timoshenko.substitution(ratio, 8, kappa, nu)
    n = np.arange(1, 9)
    r2, e = ratio ** 2 / 12, 2 * (1 + nu) / kappa
    # lambda = -1 <=> omega^2 = kappa G (n pi / L)^2 / rho, i.e. Omega^4 = (n pi)^2 / (r^2 e)
    np.testing.assert_allclose(sub.rejected, ((n * np.pi) ** 2 / (r2 * e)) ** 0.25, rtol=1e-12)
    ex = timoshenko.exact(ratio, 8, kappa, nu)
    for n_, w in zip(n, sub.rejected):
        # not a frequency: the field equations are violated there ...
        assert abs(field_determinant(ratio, kappa, nu, n_, w)) > 1e-6
        # ... and it is none of the exact roots
        assert np.min(np.abs(np.concatenate([ex.frequencies, ex.second_spectrum]) - w)) > 1e-6


def test_ritz_matrices_are_appendix_a():
    m, k = timoshenko.ritz_matrices(0.1, 3)
    r2, e = 0.01 / 12, 2.6
    beta = np.pi * 2
    # n = 2 entries: M11 = (1 + r^2 beta^2)/2, M12 = r^2 beta / 2, K12 = beta^3 / 2,
    # K22 = (beta^2 + 1/(r^2 e)) / 2
    assert m[1, 1] == pytest.approx((1 + r2 * beta ** 2) / 2, rel=1e-14)
    assert m[1, 4] == pytest.approx(r2 * beta / 2, rel=1e-14)
    assert k[1, 4] == pytest.approx(beta ** 3 / 2, rel=1e-14)
    assert k[4, 4] == pytest.approx((beta ** 2 + 1 / (r2 * e)) / 2, rel=1e-14)
    assert abs(m[0, 1]) < 1e-15 and abs(k[0, 5]) < 1e-13


def test_angular_frequencies_euler_bernoulli_limit():
    # omega_n = (n pi / L)^2 sqrt(E I / (rho A)) when Omega = n pi
    e_mod, rho, h, length = 210e9, 7850.0, 0.01, 2.0
    w = timoshenko.angular_frequencies([np.pi, 2 * np.pi], e_mod, rho, h, length)
    expected = (np.array([1, 2]) * np.pi / length) ** 2 * np.sqrt(e_mod * h * h / 12 / rho)
    np.testing.assert_allclose(w, expected, rtol=1e-15)
    with pytest.raises(InputError, match="density"):
        timoshenko.angular_frequencies([1.0], 1.0, 0.0, 1.0, 1.0)
    with pytest.raises(InputError, match="frequency_parameters"):
        timoshenko.angular_frequencies("a", 1.0, 1.0, 1.0, 1.0)
    with pytest.raises(InputError, match="length"):
        timoshenko.angular_frequencies([1.0], 1.0, 1.0, 1.0, True)


@pytest.mark.parametrize("modes", [5, 60])
def test_thinnest_allowed_beam_all_methods(modes):
    # h/L = 1e-6, the lower bound: first order in r^2 beta^2 of the frequency equation,
    # s1 = beta^4 / (1 + r^2 beta^2 (1 + e)) + O(r^4 beta^8), with r^4 beta^4 < 1e-17 here
    ratio, nu, kappa = 1e-6, 0.3, 1.0
    r2, e = ratio ** 2 / 12, 2 * (1 + nu) / kappa
    beta = np.arange(1, modes + 1) * np.pi
    expected = beta * (1 + r2 * beta ** 2 * (1 + e)) ** -0.25
    for method in timoshenko.METHODS.values():
        np.testing.assert_allclose(method(ratio, modes, kappa, nu).frequencies, expected,
                                   rtol=1e-14)


@pytest.mark.parametrize("kwargs, word", [
    (dict(thickness_ratio=0.0, modes=3), "thickness_ratio"),
    (dict(thickness_ratio=1.0, modes=3), "thickness_ratio"),
    (dict(thickness_ratio=0.1, modes=0), "modes"),
    (dict(thickness_ratio=0.1, modes=3, shear_coefficient=0.0), "shear_coefficient"),
    (dict(thickness_ratio=0.1, modes=3, poisson=0.5), "poisson"),
    (dict(thickness_ratio=1e-7, modes=3), "thickness_ratio"),
    (dict(thickness_ratio="0.1", modes=3), "thickness_ratio"),
    (dict(thickness_ratio=0.1, modes=True), "modes"),
    (dict(thickness_ratio=0.1, modes=2.5), "modes"),
    (dict(thickness_ratio=0.1, modes=3, poisson="0.3"), "poisson"),
    (dict(thickness_ratio=True, modes=3), "thickness_ratio"),
    (dict(thickness_ratio=0.1, modes=5001), r"modes must be an integer >= 1 and <= \d+"),
])
def test_bad_input(kwargs, word):
    for method in timoshenko.METHODS.values():
        with pytest.raises(InputError, match=word):
            method(**kwargs)


# ---------------------------------------------------------------- the paper's Table 1
# Entries that disagree with the exact solution beyond the printed precision, and why
# (see data/paper-notes.md).  Not tested.
INCONSISTENT = {
    # the 'Traditional' Omega_1 of h/L = 0.01 and 0.02 are swapped
    (0.01, "Traditional method", 1): "swapped with h/L = 0.02 (off by 6.6e-4)",
    (0.02, "Traditional method", 1): "swapped with h/L = 0.01 (off by 7.4e-4)",
    # 0.5-2 units of the 4th decimal: the paper's numerics, not the model
    (0.01, "Traditional method", 4): "1.5e-4", (0.01, "Traditional method", 5): "1.3e-4",
    (0.02, "Traditional method", 4): "0.51e-4", (0.1, "Traditional method", 5): "1.1e-4",
    (0.2, "Traditional method", 3): "0.57e-4", (0.2, "Traditional method", 4): "1.9e-4",
    (0.2, "Traditional method", 5): "0.72e-4",
    # Ref. [18]: a misprinted digit, its own DSC discretisation, and a row from h/L = 0.05
    (0.01, "Ref. [18]", 2): "0.59e-4 (DSC discretisation)",
    (0.01, "Ref. [18]", 3): "9.4196 printed, 9.4176 exact",
    (0.02, "Ref. [18]", 4): "0.93e-4 (DSC discretisation)",
    (0.02, "Ref. [18]", 5): "0.88e-4 (DSC discretisation)",
    (0.1, "Ref. [18]", 2): "h/L = 0.05 value", (0.1, "Ref. [18]", 3): "h/L = 0.05 value",
    (0.1, "Ref. [18]", 4): "h/L = 0.05 value", (0.1, "Ref. [18]", 5): "h/L = 0.05 value",
}
# the 'Present' (substitution) rows deviate by up to 2.7e-3 although the method is exact for
# this beam; only these entries agree within the printed precision
PRESENT_AGREEING = {(0.01, 1), (0.01, 3)}


def reference_first_spectrum(ratio, n, kappa, nu):
    """Omega of the first spectrum, 30 digits, from the frequency equation of
    ``tests/reference/closed_forms.timoshenko_frequency_equation`` (Timoshenko 1921) expanded
    here as a quadratic in s = Omega^4: r^2 s^2 - (k^2 + g + r^2 g k^2) s + g k^4 = 0."""
    mpmath.mp.dps = 30
    r2 = mpmath.mpf(ratio) ** 2 / 12
    g = mpmath.mpf(kappa) / (2 * (1 + mpmath.mpf(nu))) / r2
    k2 = (n * mpmath.pi) ** 2
    b = k2 + g + r2 * g * k2
    s = (b - mpmath.sqrt(b * b - 4 * r2 * g * k2 * k2)) / (2 * r2)
    return float(s ** 0.25)


def test_reference_solves_the_cited_frequency_equation():
    from reference.closed_forms import timoshenko_frequency_equation
    for ratio, kappa, nu in CASES:
        for n in (1, 4):
            omega_big = reference_first_spectrum(ratio, n, kappa, nu)
            g = kappa / (2 * (1 + nu)) / (ratio ** 2 / 12)
            k2 = (n * np.pi) ** 2
            scale = g * g * k2 + g * k2 * k2      # the size of the equation's terms
            assert abs(timoshenko_frequency_equation(omega_big, n, ratio, kappa, nu)) \
                < 1e-11 * scale


def test_table1_traditional_and_ref18_rows():
    # each entry of the Ref. [18] and Traditional rows against the independent reference (Ref.
    # [18] with kappa = 5/6, Traditional with kappa = 1): the entries INCONSISTENT says are off
    # must be off, all the others must agree to half a unit of the printed 4th decimal
    agree, disagree = set(), set()
    for (ratio, row), values in timoshenko.PAPER_TABLE1.items():
        if row == "Present method":
            continue
        kappa = 5 / 6 if row == "Ref. [18]" else 1.0
        for j, paper in enumerate(values):
            ref = reference_first_spectrum(ratio, j + 1, kappa, 0.3)
            (agree if abs(ref - paper) <= 0.5e-4 else disagree).add((ratio, row, j + 1))
    assert disagree == set(INCONSISTENT)
    assert len(agree) == 40 - len(INCONSISTENT)
    # and the package's methods give the reference values that make this verdict
    for (ratio, row), values in timoshenko.PAPER_TABLE1.items():
        if row != "Present method":
            kappa = 5 / 6 if row == "Ref. [18]" else 1.0
            method = timoshenko.exact if row == "Ref. [18]" else timoshenko.ritz
            ref = [reference_first_spectrum(ratio, n, kappa, 0.3) for n in range(1, 6)]
            np.testing.assert_allclose(method(ratio, 5, kappa, 0.3).frequencies, ref,
                                       rtol=1e-13)


def test_table1_present_row_agreeing_entries():
    # the 'Present' row against the reference: exactly the entries of PRESENT_AGREEING agree
    agreeing = {(ratio, j + 1) for (ratio, row), values in timoshenko.PAPER_TABLE1.items()
                if row == "Present method" for j, paper in enumerate(values)
                if abs(reference_first_spectrum(ratio, j + 1, 1.0, 0.3) - paper) <= 0.5e-4}
    assert agreeing == PRESENT_AGREEING
    for (ratio, j) in PRESENT_AGREEING:
        paper = timoshenko.PAPER_TABLE1[(ratio, "Present method")][j - 1]
        ours = timoshenko.substitution(ratio, 5, 1.0, 0.3).frequencies[j - 1]
        assert abs(ours - paper) <= 0.5e-4 + 1e-12


def test_table1_misplaced_ref18_row_is_h_over_l_005():
    # the claim in the notes: Ref. [18]'s h/L = 0.1 entries 2-5 are its h/L = 0.05 values, to
    # within a unit of the 4th decimal (not always half a unit: its DSC discretisation, as
    # elsewhere), and all four are more than 0.1 away from the h/L = 0.1 solution
    paper = np.array(timoshenko.PAPER_TABLE1[(0.1, "Ref. [18]")])
    for j in range(2, 6):
        at_005 = reference_first_spectrum(0.05, j, 5 / 6, 0.3)
        at_01 = reference_first_spectrum(0.1, j, 5 / 6, 0.3)
        assert abs(at_005 - paper[j - 1]) <= 1e-4, j
        assert abs(at_01 - paper[j - 1]) > 0.1, j
    np.testing.assert_allclose(timoshenko.exact(0.05, 5, 5 / 6, 0.3).frequencies,
                               [reference_first_spectrum(0.05, n, 5 / 6, 0.3)
                                for n in range(1, 6)], rtol=1e-14)


def test_table1_swapped_entries():
    ours01 = timoshenko.exact(0.01, 1).frequencies[0]
    ours02 = timoshenko.exact(0.02, 1).frequencies[0]
    assert abs(ours01 - timoshenko.PAPER_TABLE1[(0.02, "Traditional method")][0]) <= 0.5e-4
    assert abs(ours02 - timoshenko.PAPER_TABLE1[(0.01, "Traditional method")][0]) <= 0.5e-4


def test_size_bounds_name_their_reason():
    for method in (timoshenko.substitution, timoshenko.exact):
        with pytest.raises(InputError, match=r"modes must be .* <= 5000.*\(time"):
            method(0.1, 10 ** 6)
    # the 2N-term Ritz pencil is refused above N = 200 before anything is allocated
    for call in (timoshenko.ritz, timoshenko.ritz_matrices):
        with pytest.raises(InputError, match=r"<= 200.*O\(N\^4\)"):
            call(0.1, 201)


def test_substitution_accuracy_at_the_mode_bound():
    # the docstring's claim: the expanded cubic loses digits like (r beta)^2 eps; at the
    # bound N = 5000 and h/L -> 1 still within 1e-8 of the 30-digit reference
    res = timoshenko.substitution(0.999, 5000)
    for n in (1, 100, 2000, 5000):
        ref = reference_first_spectrum(0.999, n, 1.0, 0.3)
        assert abs(res.frequencies[n - 1] / ref - 1) < 1e-8, n


def test_absurd_parameters_are_numerical_failures():
    import warnings
    from orbits.plumbing.errors import NumericalFailure

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for method in timoshenko.METHODS.values():
            with pytest.raises(NumericalFailure, match="shear_coefficient") as exc:
                method(0.1, 3, 1e-300)
            assert "shear_coefficient" in exc.value.reached["parameters"]


def test_result_to_dict_is_json():
    import json
    res = timoshenko.substitution(0.1, 3)
    data = res.to_dict()
    assert data["frequencies"] == list(res.frequencies) and data["method"] == "substitution"
    json.dumps(data, allow_nan=False)
