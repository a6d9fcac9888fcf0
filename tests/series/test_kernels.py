"""The series engine's generated kernels (orbits.series.kernels, LLVM code called through
ctypes) against the numba kernels written by hand and kept in tests/reference/series_kernels.py:
every output equal bit for bit, on the inputs the model builds pass them (three mass ratios,
the three families, orders 1 to 40) and on random polynomials."""

import numpy as np
import pytest

from reference import series_kernels as reference
from orbits import build_model
from orbits.series import expansion, lindstedt, polynomials


@pytest.fixture(scope="module")
def lindstedt_inputs():
    """The (c, w0, order, compositions) of the Lindstedt kernel in 54 model builds."""
    calls = []
    real = lindstedt._kernel

    def spy(c, w0, n_ord, extra):
        calls.append((c.copy(), w0, n_ord, extra.copy()))
        return real(c, w0, n_ord, extra)

    lindstedt._kernel = spy
    try:
        for mu in (0.012150585609624, 0.001, 0.03):
            for family in ("long", "short", "vertical"):
                for order in (1, 2, 3, 9, 25, 40):
                    build_model(mu, family, order)
    finally:
        lindstedt._kernel = real
    return calls


def test_the_lindstedt_recursion_equals_the_hand_written_one(lindstedt_inputs):
    assert len(lindstedt_inputs) >= 54
    for c, w0, order, extra in lindstedt_inputs:
        with np.errstate(all="ignore"):
            got = lindstedt._kernel(c.copy(), w0, order, extra.copy())
            want = reference._kernel(c.copy(), w0, order, extra.copy())
        for a, b in zip(got, want):
            np.testing.assert_array_equal(a, b, err_msg=f"order {order}, w0 {w0}")


@pytest.mark.parametrize("degree, zeta_degree", [(1, 0), (2, 1), (9, 0), (15, 3), (30, 30)])
def test_the_inverse_distance_equals_the_hand_written_one(degree, zeta_degree):
    for a0, a1 in ((0.5, np.sqrt(3) / 2), (-0.8, 0.6), (0.3, -0.7)):
        np.testing.assert_array_equal(expansion._inverse_distance(a0, a1, degree, zeta_degree),
                                      reference._inverse_distance(a0, a1, degree, zeta_degree))


def test_the_polynomial_product_equals_the_hand_written_one():
    rng = np.random.default_rng(3)
    for n in (1, 2, 5, 12):
        for degree in range(n):
            a = np.fliplr(np.triu(np.fliplr(rng.normal(size=(n, n)))))  # i + j <= n - 1
            a[rng.random((n, n)) < 0.3] = 0.0  # zero terms are skipped
            b = rng.normal(size=(n, n))
            np.testing.assert_array_equal(polynomials.multiply(a, b, degree),
                                          reference._multiply(a, b, degree))
