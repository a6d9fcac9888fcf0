"""Unit conversions against hand computations from published constants.

Hand references use Kepler's third law written here (V = sqrt(GM / L), A = GM / L^2) and
published numbers typed in the test: DE440 GMs (Park et al. 2021), the IAU au, the Julian year,
and observed sidereal periods (Jupiter 4332.589 d, NASA Jupiter fact sheet).
"""

import math
import sys

import numpy as np
import pytest

from orbits.model import units
from orbits.plumbing.errors import InputError
from orbits.model.systems import SYSTEMS

AU = 149597870.7
GM_EM = 398600.435507 + 4902.800118     # DE440 Earth + Moon
L_EM = 384400.0


@pytest.mark.parametrize("name", list(SYSTEMS))
@pytest.mark.parametrize("system_units", list(units.UNIT_SYSTEMS))
@pytest.mark.parametrize("quantity", list(units.QUANTITIES))
def test_round_trip(name, system_units, quantity):
    values = np.array([1e-7, 0.3, 1.0, 2 * math.pi, -17.5, 1e6])
    there = units.to_units(values, quantity, name, system_units)
    back = units.from_units(there, quantity, name, system_units)
    np.testing.assert_allclose(back, values, rtol=1e-15, atol=0)


def test_earth_moon_by_hand():
    em = "earth-moon"
    assert units.to_units(1.0, "length", em, "km-s") == L_EM
    t_hand = math.sqrt(L_EM ** 3 / GM_EM)
    assert units.to_units(1.0, "time", em, "km-s") == pytest.approx(t_hand, rel=1e-15)
    assert units.to_units(1.0, "time", em, "km-day") == pytest.approx(t_hand / 86400, rel=1e-15)
    assert units.to_units(1.0, "velocity", em, "km-s") == pytest.approx(
        math.sqrt(GM_EM / L_EM), rel=1e-15)                           # 1.0245 km/s
    assert units.to_units(1.0, "acceleration", em, "km-s") == pytest.approx(
        GM_EM / L_EM ** 2, rel=1e-15)
    assert units.to_units(1.0, "velocity", em, "km-day") == pytest.approx(
        math.sqrt(GM_EM / L_EM) * 86400, rel=1e-15)
    # 2 pi nondimensional is the sidereal month 27.321661 d within the Kepler-vs-observed
    # difference of the Moon's orbit (solar perturbation, 0.14 %)
    month = units.to_units(2 * math.pi, "time", em, "km-day")
    assert abs(month / 27.321661 - 1) < 2e-3


def test_sun_jupiter_period_and_mean_motion():
    sj = "sun-jupiter"
    period_yr = units.to_units(2 * math.pi, "time", sj, "au-yr")
    # observed sidereal period 4332.589 d in Julian years; Kepler's law with DE440 GMs and
    # Standish's a agrees to ~2e-5
    assert abs(period_yr / (4332.589 / 365.25) - 1) < 5e-5
    # hand: T = sqrt(a^3 / (GM_sun + GM_jup)) with a = 5.20288700 au
    a_km = 5.20288700 * AU
    t_hand = math.sqrt(a_km ** 3 / (132712440041.279419 + 126712764.1))
    assert units.to_units(1.0, "time", sj, "s") == pytest.approx(t_hand, rel=1e-15)
    assert period_yr == pytest.approx(2 * math.pi * t_hand / (365.25 * 86400), rel=1e-15)
    # mean motion 1 (nd) in rad/yr
    assert units.to_units(1.0, "frequency", sj, "au-yr") == pytest.approx(
        365.25 * 86400 / t_hand, rel=1e-15)
    assert units.to_units(1.0, "frequency", sj, "rad/day") == pytest.approx(
        86400 / t_hand, rel=1e-15)
    assert units.to_units(1.0, "length", sj, "au-yr") == pytest.approx(5.20288700, rel=1e-15)


def test_single_units_agree_with_unit_systems():
    em = "earth-moon"
    for q, single, system_units in [("length", "au", "au-day"), ("time", "yr", "au-yr"),
                                    ("velocity", "au/day", "au-day"),
                                    ("acceleration", "km/s^2", "km-s"),
                                    ("frequency", "rad/day", "km-day")]:
        assert units.scale(q, single, em) == units.scale(q, system_units, em)
    assert units.to_units(1.0, "length", em, "m") == L_EM * 1000


@pytest.mark.parametrize("n", [4, 6])
def test_states(n):
    rng = np.random.default_rng(5)
    s = rng.normal(size=(7, n))
    km = units.state_to_units(s, "earth-moon", "km-s")
    dim = n // 2
    np.testing.assert_allclose(km[:, :dim], s[:, :dim] * L_EM, rtol=1e-15)
    np.testing.assert_allclose(km[:, dim:], s[:, dim:] * math.sqrt(GM_EM / L_EM), rtol=1e-15)
    back = units.state_from_units(km, "earth-moon", "km-s")
    np.testing.assert_allclose(back, s, rtol=1e-15, atol=0)
    au = units.state_to_units(s[0], "sun-earth", "au-yr")
    np.testing.assert_allclose(units.state_from_units(au, "sun-earth", "au-yr"), s[0],
                               rtol=1e-15)


def test_nd_is_identity():
    assert units.to_units(0.123, "velocity", "sun-mars", "nd") == 0.123
    assert units.unit_labels("nd")["time"] == "nd"
    labels = units.unit_labels("au-yr")
    assert labels == {"units": "au-yr", "length": "au", "time": "yr", "velocity": "au/yr",
                      "acceleration": "au/yr^2", "frequency": "rad/yr"}


def test_errors():
    with pytest.raises(InputError, match="units must be one of nd, km-s, km-day, au-day, au-yr"):
        units.to_units(1.0, "time", "earth-moon", "furlongs")
    with pytest.raises(InputError, match="measure a length and do not fit a time"):
        units.to_units(1.0, "time", "earth-moon", "km")
    with pytest.raises(InputError, match="measure a velocity and do not fit a length"):
        units.from_units(1.0, "length", "earth-moon", "km/s")
    with pytest.raises(InputError, match="quantity must be one of"):
        units.to_units(1.0, "mass", "earth-moon", "km-s")
    with pytest.raises(InputError, match="system must be one of"):
        units.to_units(1.0, "time", "earth-venus", "km-s")
    with pytest.raises(InputError, match="units must be one of"):
        units.state_to_units([1, 2, 3, 4], "earth-moon", "km")   # states need a unit system
    with pytest.raises(InputError, match=r"\(\.\.\., 4\) or \(\.\.\., 6\)"):
        units.state_to_units([1, 2, 3], "earth-moon", "km-s")
    with pytest.raises(InputError, match="value must be finite"):
        units.to_units(float("nan"), "time", "earth-moon", "km-s")


def test_astropy_quantities():
    u = pytest.importorskip("astropy.units")
    se = "sun-earth"
    assert units.from_units(1 * u.au, "length", se) == pytest.approx(1 / 1.00000261, rel=1e-15)
    assert units.from_units(AU * u.km, "length", se) == pytest.approx(1 / 1.00000261, rel=1e-15)
    q = units.to_units(2 * math.pi, "time", "sun-jupiter", "au-yr", to_quantity=True)
    assert q.unit == u.yr
    assert q.to_value(u.day) == pytest.approx(
        units.to_units(2 * math.pi, "time", "sun-jupiter", "km-day"), rel=1e-15)
    v = units.to_units(1.0, "velocity", "earth-moon", "km-s", to_quantity=True)
    assert v.to_value(u.m / u.s) == pytest.approx(1000 * math.sqrt(GM_EM / L_EM), rel=1e-15)
    assert units.from_units(v.to(u.au / u.yr), "velocity", "earth-moon") == pytest.approx(1.0,
                                                                                     rel=1e-14)
    f = units.to_units(1.0, "frequency", "earth-moon", "km-day", to_quantity=True)
    assert units.from_units(f, "frequency", "earth-moon") == pytest.approx(1.0, rel=1e-15)
    assert units.from_units(3 * u.dimensionless_unscaled, "length", se) == 3.0
    with pytest.raises(InputError, match="time must be given in units of time"):
        units.from_units(3 * u.km, "time", se)
    with pytest.raises(InputError, match="length must be given in units of length"):
        units.from_units(1 * u.rad, "length", se)
    t_em_days = math.sqrt(L_EM ** 3 / GM_EM) / 86400
    assert units.from_units(1 * u.deg / u.day, "frequency", "earth-moon") == pytest.approx(
        math.pi / 180 * t_em_days, rel=1e-15)
    pos, vel = units.state_to_units([0.5, 0.8, 0.0, 0.1, 0.2, 0.3], "earth-moon", "km-s",
                                    to_quantity=True)
    assert pos.unit == u.km and vel.unit == u.km / u.s
    back = units.state_from_units(pos.to(u.au), "earth-moon", velocity=vel.to(u.m / u.s))
    np.testing.assert_allclose(back, [0.5, 0.8, 0.0, 0.1, 0.2, 0.3], rtol=1e-14, atol=1e-16)
    with pytest.raises(InputError, match="needs velocity="):
        units.state_from_units(pos, "earth-moon")


def test_astropy_absent(monkeypatch):
    monkeypatch.setitem(sys.modules, "astropy", None)
    monkeypatch.setitem(sys.modules, "astropy.units", None)
    with pytest.raises(InputError, match="install the 'units' extra"):
        units.to_units(1.0, "time", "earth-moon", "km-s", to_quantity=True)
    # plain numbers never need astropy
    assert units.to_units(1.0, "length", "earth-moon", "km-s") == L_EM
