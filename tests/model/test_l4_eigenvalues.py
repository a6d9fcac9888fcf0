"""The L4 Hessian eigenvalues and linear frequencies of orbits.model.cr3bp against mpmath (50 digits).

The tangential eigenvalue is the small root of ``lam^2 - 3 lam + 27 mu (1 - mu) / 4``; written
as ``1.5 - sqrt(9/4 - 27 mu (1 - mu) / 4)`` it loses about 4 digits at mu = 1e-5.
"""

import mpmath as mp
import pytest

from orbits.model import cr3bp, systems

MASS_RATIOS = [systems.SYSTEMS["earth-moon"].mass_ratio, systems.SYSTEMS["sun-jupiter"].mass_ratio,
               systems.SYSTEMS["sun-earth"].mass_ratio, 1e-5, 3e-6, 1e-9, 0.03]


def _exact(mu):
    with mp.workdps(50):
        m = mp.mpf(mu)  # the double's exact value
        prod = 27 * m * (1 - m) / 4
        lam_t = mp.mpf(3) / 2 - mp.sqrt(mp.mpf(9) / 4 - prod)
        lam_r = mp.mpf(3) / 2 + mp.sqrt(mp.mpf(9) / 4 - prod)
        disc = mp.sqrt(1 - 4 * prod)
        w_long = mp.sqrt((1 - disc) / 2)
        w_short = mp.sqrt((1 + disc) / 2)
        return [float(v) for v in (lam_t, lam_r, w_long, w_short)]


@pytest.mark.parametrize("mu", MASS_RATIOS)
def test_tangential_eigenvalue_to_rounding(mu):
    lam_t, lam_r, _, _ = _exact(mu)
    axes = cr3bp.principal_axes(mu)
    assert abs(axes.lambda_tangential - lam_t) <= 4e-16 * lam_t
    assert abs(axes.lambda_radial - lam_r) <= 4e-16 * lam_r


@pytest.mark.parametrize("mu", MASS_RATIOS)
def test_linear_frequencies_to_rounding(mu):
    _, _, w_long, w_short = _exact(mu)
    modes = cr3bp.l4_linearization(mu)
    assert abs(modes.frequency_long - w_long) <= 4e-16 * w_long
    assert abs(modes.frequency_short - w_short) <= 4e-16 * w_short
