"""Lindstedt-Poincare solver against closed forms and direct integration."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.special import ellipk

from orbits.series import polynomials as poly
from orbits.plumbing.errors import InputError
from orbits.series.expansion import force_expansion
from orbits.series.lindstedt import lindstedt_poincare
from orbits.series.relations import build_relations
from reference import EARTH_MOON


def duffing(order, beta=1.0):
    g = np.zeros((order + 1, order + 1))
    g[1, 0], g[3, 0] = -1.0, -beta
    return g


def test_duffing_frequency_coefficients():
    s = lindstedt_poincare(duffing(7), 7)
    # u'' + u + u^3 = 0 with eps the first-harmonic amplitude: w = 1 + 3/8 eps^2 - 15/256 eps^4
    assert s.frequencies[2] == pytest.approx(3 / 8, rel=1e-14)
    assert s.frequencies[4] == pytest.approx(-15 / 256, rel=1e-13)
    assert np.abs(s.frequencies[[1, 3, 5]]).max() < 1e-15
    # x_3 = (cos 3 tau) / 32 exactly
    assert s.cos[3, 3] == pytest.approx(1 / 32, rel=1e-14)


@pytest.mark.parametrize("eps", [0.1, 0.3])
def test_duffing_period_against_elliptic_integral(eps):
    s = lindstedt_poincare(duffing(21), 21)
    a, _ = s.evaluate(eps, 0.0)  # maximum displacement (the motion is even in tau)
    m = a * a / (2 * (1 + a * a))
    exact = 4 * ellipk(m) / math.sqrt(1 + a * a)
    assert 2 * math.pi / s.frequency(eps) == pytest.approx(exact, rel=1e-10 if eps > 0.2 else 1e-14)


def test_non_centre_leaves_a_sine_residual():
    # u'' + u = u^2 u' pumps energy in: no periodic orbits, and order 3 shows it
    g = np.zeros((4, 4))
    g[1, 0], g[2, 1] = -1.0, 1.0
    s = lindstedt_poincare(g, 3)
    assert s.sine_residual[3] == pytest.approx(-0.25, rel=1e-14)
    assert s.relative_sine_residual() > 0.1


@pytest.mark.parametrize("family", ["long", "short"])
def test_series_solves_the_reduced_equation(family):
    order, eps = 11, 0.03
    rel = build_relations(force_expansion(EARTH_MOON, order), family, order)
    s = lindstedt_poincare(rel.g, order)
    assert s.relative_sine_residual() < 1e-12
    w = s.frequency(eps)
    x0, dx0 = s.evaluate(eps, 0.0)
    period = 2 * math.pi / w

    def rhs(t, y):
        return [y[1], poly.evaluate(rel.g, y[0], y[1])]

    n = 64
    times = period * np.arange(n) / n
    sol = solve_ivp(rhs, (0, period), [x0, w * dx0], method="DOP853", rtol=1e-13, atol=1e-15,
                    t_eval=np.r_[times, period], dense_output=False)
    # periodic with the series' period, first harmonic exactly eps cos(tau)
    assert abs(sol.y[0, -1] - x0) < 1e-11 and abs(sol.y[1, -1] - w * dx0) < 1e-11
    spec = np.fft.rfft(sol.y[0, :-1]) / (n / 2)
    assert spec[1].real == pytest.approx(eps, rel=1e-9)
    assert abs(spec[1].imag) < 1e-11
    # and the series agrees with the integrated solution at every sample
    x, _ = s.evaluate(eps, w * times)
    assert np.abs(x - sol.y[0, :-1]).max() < 1e-11


def test_bad_input():
    with pytest.raises(InputError, match="order"):
        lindstedt_poincare(duffing(3), 0)
    with pytest.raises(InputError, match="order"):
        lindstedt_poincare(duffing(3), 4)
    g = duffing(3)
    g[1, 0] = 1.0
    with pytest.raises(InputError, match="centre"):
        lindstedt_poincare(g, 3)


def test_sine_defect_weighs_each_order_by_the_amplitude():
    # u'' + u = u^2 u': the order-3 sine residual -1/4 is the only one, so the share of the
    # amplitude it leaves at eps is (1/4) eps^2 / w0^2, w0 = 1
    g = np.zeros((4, 4))
    g[1, 0], g[2, 1] = -1.0, 1.0
    s = lindstedt_poincare(g, 3)
    assert s.sine_defect(0.1) == pytest.approx(0.25 * 0.1 ** 2, rel=1e-13)
    assert lindstedt_poincare(duffing(9), 9).sine_defect(0.3) < 1e-16


def test_composed_polynomial_follows_the_solution():
    # P(x(tau), w x'(tau)) expanded to eps^N by the kernel against P evaluated directly (numpy's
    # polyval2d) on the series: they differ at eps^(N + 1), so halving eps divides the
    # difference by about 2^(N + 1)
    from orbits.series import reduced
    from orbits.series.lindstedt import lindstedt_series

    order = 7
    g = duffing(order)
    g[2, 0], g[1, 1], g[0, 3] = 0.3, 0.2, -0.1   # odd and even velocity terms
    p = np.zeros((order + 1, order + 1))
    p[0, 1], p[2, 0], p[1, 2], p[3, 1] = 0.7, -0.4, 0.25, 0.5
    w0 = 1.0
    series, [(pc, ps)] = lindstedt_series(reduced.monomials_to_complex(g, w0), w0, order,
                                          [reduced.monomials_to_complex(p, w0)])
    tau = np.linspace(0.0, 2 * np.pi, 11)
    diffs = []
    for eps in (0.04, 0.02):
        x, dx = series.evaluate(eps, tau)
        direct = np.polynomial.polynomial.polyval2d(x, series.frequency(eps) * dx, p)
        powers = eps ** np.arange(order + 1)
        n = np.arange(order + 1)
        composed = np.cos(np.outer(tau, n)) @ (powers @ pc) + np.sin(np.outer(tau, n)) @ (powers @ ps)
        diffs.append(np.abs(composed - direct).max())
    assert diffs[0] < 1e-9
    assert 2 ** (order + 1) / 2 < diffs[0] / diffs[1] < 2 ** (order + 1) * 2


def test_complex_and_monomial_entry_points_agree():
    # the L4 reduced equation fed in either basis gives the same low-order series
    from orbits.series.lindstedt import lindstedt_series

    rel = build_relations(force_expansion(EARTH_MOON, 9), "short", 9)
    a = lindstedt_poincare(rel.g, 9)
    b, _ = lindstedt_series(rel.reduced.coefficients, rel.frequency, 9)
    assert np.allclose(a.frequencies, b.frequencies, rtol=1e-12, atol=1e-14)
    assert np.allclose(a.cos, b.cos, rtol=1e-10, atol=1e-10 * np.abs(b.cos).max())
