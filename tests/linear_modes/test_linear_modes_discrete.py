"""Discrete systems: substitution against closed forms and the eigenproblems."""

import numpy as np
import pytest
import scipy.linalg

from linear_modes import discrete
from orbits.plumbing.errors import InputError, NumericalFailure


def random_spd(rng, n, shift):
    a = rng.normal(size=(n, n))
    return a @ a.T + shift * np.eye(n)


@pytest.mark.parametrize("m1, m2, k1, k2", [(1.0, 2.0, 3.0, 4.0), (5.0, 0.1, 200.0, 1.0),
                                            (2.0, 2.0, 1e4, 1e4), (0.3, 7.0, 0.5, 90.0)])
def test_two_dof_matches_characteristic_equation(m1, m2, k1, k2):
    # independent route: det(K - w^2 M) = m1 m2 w^4 - (m1 k2 + m2 (k1 + k2)) w^2 + k1 k2
    b = m1 * k2 + m2 * (k1 + k2)
    disc = np.sqrt(b * b - 4 * m1 * m2 * k1 * k2)
    w2 = np.array([2 * k1 * k2 / (b + disc), (b + disc) / (2 * m1 * m2)])
    modes = discrete.two_dof(m1, m2, k1, k2)
    np.testing.assert_allclose(modes.frequencies, np.sqrt(w2), rtol=1e-14)
    # second row of (K - w^2 M) x = 0 with x1 = 1: -k2 + (k2 - m2 w^2) lambda = 0
    np.testing.assert_allclose(modes.ratios, k2 / (k2 - m2 * w2), rtol=1e-13)
    assert modes.ratios[0] > 0 > modes.ratios[1]


@pytest.mark.parametrize("scale", [1e300, 1e-200, 1e-300])
def test_two_dof_extreme_scales(scale):
    # omega scales as sqrt(k/m) and lambda not at all: the same system in other units
    base = discrete.two_dof(1.0, 2.0, 3.0, 4.0)
    w2 = np.sort(np.roots([2.0, -18.0, 12.0]))          # det(K - w^2 M), m = (1, 2), k = (3, 4)
    np.testing.assert_allclose(base.frequencies, np.sqrt(w2), rtol=1e-14)
    same = discrete.two_dof(1.0 * scale, 2.0 * scale, 3.0 * scale, 4.0 * scale)
    np.testing.assert_allclose(same.frequencies, np.sqrt(w2), rtol=1e-14)
    np.testing.assert_allclose(same.ratios, base.ratios, rtol=1e-14)
    stiff = discrete.two_dof(1.0, 2.0, 3.0 * scale, 4.0 * scale)
    np.testing.assert_allclose(stiff.frequencies, np.sqrt(w2) * np.sqrt(scale), rtol=1e-14)
    np.testing.assert_allclose(stiff.ratios, base.ratios, rtol=1e-14)


def test_two_dof_out_of_range_is_numerical_failure():
    with pytest.raises(NumericalFailure, match="range"):
        discrete.two_dof(1e-300, 1e-300, 1e300, 1e300)       # omega^2 = 1e600


def test_two_dof_rejects_nonpositive():
    for bad in ("2", True, np.nan):
        with pytest.raises(InputError, match="m1"):
            discrete.two_dof(bad, 1.0, 1.0, 1.0)
    with pytest.raises(InputError, match="m2"):
        discrete.two_dof(1.0, 0.0, 1.0, 1.0)
    with pytest.raises(InputError, match="k1"):
        discrete.two_dof(1.0, 1.0, -1.0, 1.0)


@pytest.mark.parametrize("n, master", [(1, 0), (2, 1), (3, 0), (5, 2), (8, 7)])
def test_substitution_equals_generalized_eigenproblem(n, master):
    rng = np.random.default_rng(n)
    m, k = random_spd(rng, n, n), random_spd(rng, n, 0.5)
    sub = discrete.substitution_modes(m, k, master=master)
    s, vecs = scipy.linalg.eigh(k, m)
    np.testing.assert_allclose(sub.frequencies, np.sqrt(s), rtol=1e-13)
    np.testing.assert_allclose(sub.shapes, vecs / vecs[master], rtol=1e-10, atol=1e-12)
    assert sub.shapes[master] == pytest.approx(np.ones(n))
    eig = discrete.eigen_modes(m, k, master=master)
    np.testing.assert_allclose(eig.frequencies, sub.frequencies, rtol=1e-13)


def test_substitution_reports_node_at_master():
    # symmetric three-mass chain: the antisymmetric mode does not move the middle mass
    m = np.eye(3)
    k = np.array([[2.0, -1, 0], [-1, 2, -1], [0, -1, 2]])
    with pytest.raises(NumericalFailure, match="master"):
        discrete.substitution_modes(m, k, master=1)
    sub = discrete.substitution_modes(m, k, master=0)
    np.testing.assert_allclose(sub.frequencies ** 2, 2 - 2 * np.cos(np.arange(1, 4) * np.pi / 4),
                               rtol=1e-14)


def test_bad_matrices():
    with pytest.raises(InputError, match="mass"):
        discrete.substitution_modes(np.array([[1.0, 2], [2, 1]]), np.eye(2))
    with pytest.raises(InputError, match="stiffness"):
        discrete.substitution_modes(np.eye(2), np.eye(3))
    with pytest.raises(InputError, match="master"):
        discrete.substitution_modes(np.eye(2), np.eye(2), master=2)
    with pytest.raises(InputError, match="master"):
        discrete.substitution_modes(np.eye(2), np.eye(2), master=True)
    with pytest.raises(InputError, match="mass"):
        discrete.substitution_modes([["a", 1], [1, 1]], np.eye(2))
    with pytest.raises(InputError, match="skew"):
        discrete.gyroscopic_substitution_modes(np.eye(2), np.eye(2), np.eye(2))


@pytest.mark.parametrize("n", [2, 3, 4, 6])
def test_gyroscopic_substitution_equals_quadratic_eigenproblem(n):
    rng = np.random.default_rng(10 + n)
    m, k = random_spd(rng, n, n), random_spd(rng, n, 1.0)
    c = rng.normal(size=(n, n)) * 2
    g = c - c.T
    sub = discrete.gyroscopic_substitution_modes(m, g, k)
    eig = discrete.gyroscopic_eigen_modes(m, g, k)
    np.testing.assert_allclose(sub.frequencies, eig.frequencies, rtol=1e-12)
    np.testing.assert_allclose(sub.shapes, eig.shapes, rtol=1e-9, atol=1e-11)
    for w, v in zip(sub.frequencies, sub.shapes.T):
        residual = (k + 1j * w * g - w * w * m) @ v
        assert np.max(np.abs(residual)) < 1e-11 * np.max(np.abs(k)) * np.max(np.abs(v))
    assert np.iscomplexobj(sub.shapes) and np.max(np.abs(sub.shapes.imag)) > 1e-3


def test_gyroscopic_rotating_mass_closed_form():
    # M = m I, G = 2 m W [[0, -1], [1, 0]], K = (k - m W^2) I: frequencies sqrt(k/m) -+ W
    m, k, w = 2.0, 8.0, 0.7
    g = 2 * m * w * np.array([[0.0, -1.0], [1.0, 0.0]])
    sub = discrete.gyroscopic_substitution_modes(m * np.eye(2), g, (k - m * w * w) * np.eye(2))
    np.testing.assert_allclose(sub.frequencies, [2.0 - w, 2.0 + w], rtol=1e-14)
    np.testing.assert_allclose(sub.shapes[1], [-1j, 1j], atol=1e-14)


@pytest.mark.parametrize("speed", [10.0, 1e3, 1e5])
def test_gyroscopic_substitution_on_the_rotor_matches_its_quartics(speed):
    from linear_modes import rotors
    m, g, k = rotors.rotor_matrices(speed, 10.0, 0.8, 0.3, 1e5, 2e3, 5e3)
    sub = discrete.gyroscopic_substitution_modes(m, g, k)
    whirl = rotors.rotor(speed, 10.0, 0.8, 0.3, 1e5, 2e3, 5e3)
    np.testing.assert_allclose(sub.frequencies, np.sort(np.concatenate(
        [whirl.forward, whirl.backward])), rtol=1e-11)


def test_repeated_frequency_has_no_ratios():
    # isotropic, no spin: every direction is a mode, the ratios are not defined
    with pytest.raises(NumericalFailure, match="repeated"):
        discrete.gyroscopic_substitution_modes(np.eye(2), np.zeros((2, 2)), np.eye(2))
