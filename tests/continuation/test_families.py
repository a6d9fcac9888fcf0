"""The table of the L4 families: names, seeds and symmetries against closed forms."""

import math

import numpy as np
import pytest

from orbits.continuation.families import FAMILIES, SERIES_FAMILIES, family_kind
from orbits.plumbing.errors import InputError

MU = 0.012150585609624  # Earth-Moon


def linear_frequencies(mu):
    """The in-plane L4 frequencies, omega^2 = (1 +- sqrt(1 - 27 mu (1 - mu))) / 2 (Szebehely
    1967, sec. 5.5), long first."""
    root = math.sqrt(1.0 - 27.0 * mu * (1.0 - mu))
    return math.sqrt((1.0 - root) / 2.0), math.sqrt((1.0 + root) / 2.0)


@pytest.mark.parametrize("name, frequency", [("long", 0), ("short", 1), ("vertical", None)])
def test_each_series_family_is_seeded_by_its_own_mode(name, frequency):
    # at a small amplitude the seed's period is the linear one: 2 pi / omega of its mode (the
    # vertical mode about L4 has omega = 1); the planar seeds lie in z = vz = 0
    state, period = FAMILIES[name].seed(MU, 1e-3)
    omega = 1.0 if frequency is None else linear_frequencies(MU)[frequency]
    assert period == pytest.approx(2.0 * math.pi / omega, rel=1e-5)
    assert state.shape == (6,)
    l4 = np.array([0.5 - MU, math.sqrt(3.0) / 2.0, 0.0])
    assert 5e-4 < np.linalg.norm(state[:3] - l4) < 5e-3
    if FAMILIES[name].planar:
        assert state[2] == 0.0 and state[5] == 0.0
    else:
        assert abs(state[2]) > 5e-4  # the vertical family starts out of the plane


def test_the_table_says_which_corrector_and_stops():
    assert SERIES_FAMILIES == ("long", "short", "vertical")
    assert [FAMILIES[n].symmetric for n in FAMILIES] == [False, False, True, False]
    assert FAMILIES["axial"].mode is None and FAMILIES["axial"].parent == "vertical"
    assert FAMILIES["long"].turning and not FAMILIES["vertical"].turning
    assert FAMILIES["short"].stop_at == ("bifurcation", "resonance")


@pytest.mark.parametrize("name, series", [("halo", False), ("axial", True), (3, False)])
def test_an_unknown_family_is_refused_with_the_allowed_names(name, series):
    with pytest.raises(InputError, match=r"family must be one of 'long', 'short', 'vertical'"):
        family_kind(name, series=series)
