"""The catalogue of systems, against published values typed here, and closest approaches
against hand geometry."""

import json
import math

import numpy as np
import pytest

from orbits.model import cr3bp, systems
from orbits.plumbing.errors import InputError

FIELDS = ("mass_ratio", "gm_primary", "gm_secondary", "length_km", "time_s",
          "radius_primary_km", "radius_secondary_km")
ROUTH = (1 - math.sqrt(23 / 27)) / 2    # Routh's critical mass ratio, 0.0385209

# observed sidereal periods of the secondary (days): NASA fact sheets / JPL SSD mean elements
SIDEREAL_DAYS = {"earth-moon": 27.321661, "sun-earth": 365.256363, "sun-mars": 686.980,
                 "sun-jupiter": 4332.589, "saturn-titan": 15.945421,
                 "jupiter-europa": 3.551181, "mars-phobos": 0.31891023,
                 "pluto-charon": 6.3872304}


def test_catalogue_names():
    assert set(systems.SYSTEMS) == {"earth-moon", "sun-earth", "sun-mars", "sun-jupiter",
                                    "saturn-titan", "jupiter-europa", "mars-phobos",
                                    "pluto-charon"}


@pytest.mark.parametrize("name", list(systems.SYSTEMS))
def test_every_value_has_a_source(name):
    s = systems.SYSTEMS[name]
    for f in FIELDS:
        assert s.sources.get(f), f"{name}.{f} has no source"
        assert math.isfinite(getattr(s, f)) and getattr(s, f) > 0


@pytest.mark.parametrize("name", list(systems.SYSTEMS))
def test_kepler_time_and_observed_period(name):
    s = systems.SYSTEMS[name]
    assert s.time_s == pytest.approx(
        math.sqrt(s.length_km ** 3 / (s.gm_primary + s.gm_secondary)), rel=1e-15)
    # 2 pi T against the observed sidereal period: Kepler's law with the catalogue's a and GM
    # agrees to the size of the perturbations on the real orbit (Sun on the Moon 1.4e-3, the
    # other moons and planets below 1e-3)
    rel = abs(s.synodic_period_days / SIDEREAL_DAYS[name] - 1)
    assert rel < (2e-3 if name == "earth-moon" else 1e-3), rel
    if name.startswith("sun-"):
        assert rel < 5e-5


def test_mass_ratios_from_published_gms():
    s = systems.SYSTEMS
    # DE440 (Park et al. 2021): GM Sun, Jupiter system, Earth-Moon system, Mars system
    assert s["sun-jupiter"].mass_ratio == pytest.approx(
        126712764.1 / (132712440041.279419 + 126712764.1), rel=1e-15)
    assert s["sun-earth"].mass_ratio == pytest.approx(
        403503.235625 / (132712440041.279419 + 403503.235625), rel=1e-15)
    assert s["sun-mars"].mass_ratio == pytest.approx(
        42828.375816 / (132712440041.279419 + 42828.375816), rel=1e-15)
    # JPL three-body catalogue value for Earth-Moon
    assert s["earth-moon"].mass_ratio == 0.012150585609624
    # JPL SSD satellite physical parameters: Europa 3202.71210 (JUP365), Titan 8978.137 (SAT)
    assert s["jupiter-europa"].mass_ratio == pytest.approx(3202.7121 / 126689734.6, rel=1e-6)
    assert s["saturn-titan"].mass_ratio == pytest.approx(2.3664e-4, rel=1e-4)
    assert s["pluto-charon"].mass_ratio == pytest.approx(0.1088, rel=1e-3)


def test_mass_ratios_bit_for_bit():
    """Regression: Earth-Moon, Sun-Jupiter and Sun-Earth have these mass ratios bit for bit,
    from these expressions (GM values in km^3/s^2), so results computed with them stay
    comparable."""
    expected = {"earth-moon": 0.012150585609624,
                "sun-jupiter": 126712764.1 / (132712440041.279419 + 126712764.1),
                "sun-earth": 403503.235625 / (132712440041.279419 + 403503.235625)}
    for name, mu in expected.items():
        assert systems.SYSTEMS[name].mass_ratio == mu


def test_derived_scales_by_hand():
    em = systems.get_system("earth-moon")
    assert em.length_km == 384400.0
    assert em.radius_secondary == pytest.approx(1737.4 / 384400.0, rel=1e-15)
    assert em.radius_primary == pytest.approx(6378.1366 / 384400.0, rel=1e-15)
    gm = 398600.435507 + 4902.800118
    assert em.velocity_km_s == pytest.approx(math.sqrt(gm / 384400.0), rel=1e-15)
    assert em.acceleration_km_s2 == pytest.approx(gm / 384400.0 ** 2, rel=1e-15)
    assert em.time_days == pytest.approx(math.sqrt(384400.0 ** 3 / gm) / 86400, rel=1e-15)
    sj = systems.get_system("sun-jupiter")
    assert sj.length_km == pytest.approx(5.20288700 * 149597870.7, rel=1e-15)
    assert sj.radius_primary == pytest.approx(695700 / (5.20288700 * 149597870.7), rel=1e-15)


def test_get_system_names_and_errors():
    assert systems.get_system("Earth_Moon") is systems.SYSTEMS["earth-moon"]
    assert systems.get_system(" Sun Jupiter ") is systems.SYSTEMS["sun-jupiter"]
    em = systems.SYSTEMS["earth-moon"]
    assert systems.get_system(em) is em
    with pytest.raises(InputError, match="name must be one of earth-moon, sun-earth"):
        systems.get_system("earth-venus")


def test_pluto_charon_refused_for_l4():
    pc = systems.get_system("pluto-charon")
    assert pc.mass_ratio > ROUTH and not pc.l4_capable
    with pytest.raises(InputError) as err:
        systems.get_system("pluto-charon", l4=True)
    msg = str(err.value)
    assert "0.10877" in msg and "0.0385209" in msg and "Routh" in msg
    for name, s in systems.SYSTEMS.items():
        if name != "pluto-charon":
            assert s.l4_capable and systems.get_system(name, l4=True) is s
            assert cr3bp.check_mass_ratio(s.mass_ratio, l4=True) == s.mass_ratio


def test_to_dict_is_json():
    d = json.loads(json.dumps(systems.SYSTEMS["saturn-titan"].to_dict()))
    assert d["length_km"] == 1221865.0 and d["sources"]["gm_secondary"].startswith("GM Titan")
    assert d["l4_capable"] is True


def test_system_is_frozen_and_hashable():
    em = systems.SYSTEMS["earth-moon"]
    with pytest.raises(AttributeError):
        em.length_km = 1.0
    assert hash(em) == hash(systems.get_system("earth-moon"))


# closest approach ----------------------------------------------------------------------------
MU = systems.SYSTEMS["earth-moon"].mass_ratio


def line_past_secondary(offset, times):
    """x = 1 - mu + offset, y = t, moving at unit speed along y: closest at t = 0."""
    t = np.asarray(times, float)
    return np.column_stack([np.full_like(t, 1 - MU + offset), t, np.zeros_like(t),
                            np.ones_like(t)])


def test_closest_approach_refined_between_samples():
    times = np.array([-1.05, -0.35, 0.35, 1.05])   # no sample at the closest point t = 0
    traj = line_past_secondary(0.1, times)
    ca = systems.closest_approach(traj, system="earth-moon", times=times)
    assert ca.distance_secondary == pytest.approx(0.1, abs=1e-10)   # Hermite exact on a line
    assert ca.time_secondary == pytest.approx(0.0, abs=1e-6)
    assert ca.distance_secondary_km == pytest.approx(0.1 * 384400.0, rel=1e-9)
    assert ca.distance_primary == pytest.approx(1.1, abs=1e-10)
    assert ca.impacts == (False, False)
    coarse = systems.closest_approach(traj, MU)
    assert coarse.distance_secondary == pytest.approx(math.hypot(0.1, 0.35), rel=1e-15)
    assert coarse.distance_primary_km is None and coarse.impacts is None
    assert coarse.index_secondary in (1, 2)


def test_closest_approach_circle_and_impact():
    t = np.linspace(0, 2 * math.pi, 40)
    r = 0.02
    # circle of radius r about the secondary (velocity = derivative of position), spatial
    traj = np.column_stack([1 - MU + r * np.cos(t), r * np.sin(t), np.zeros_like(t),
                            -r * np.sin(t), r * np.cos(t), np.zeros_like(t)])
    ca = systems.closest_approach(traj, MU, times=t)
    assert ca.distance_secondary == pytest.approx(r, rel=1e-4)
    assert ca.distance_primary == pytest.approx(1 - r, rel=1e-4)
    # a pass within the Moon's radius (1737.4 km) between samples
    hit = systems.closest_approach(line_past_secondary(1000.0 / 384400.0, [-0.5, 0.6]),
                                   system="earth-moon", times=[-0.5, 0.6])
    assert hit.impacts == (False, True)
    assert hit.distance_secondary_km == pytest.approx(1000.0, rel=1e-9)


def test_closest_approach_errors():
    with pytest.raises(InputError, match="needs mass_ratio or system"):
        systems.closest_approach(np.zeros((3, 4)))
    with pytest.raises(InputError, match=r"shape \(m, 4\) or \(m, 6\)"):
        systems.closest_approach(np.zeros(4), MU)
    with pytest.raises(InputError, match="times must have shape"):
        systems.closest_approach(np.zeros((3, 4)), MU, times=[0, 1])
    with pytest.raises(InputError, match="monotonic"):
        systems.closest_approach(np.zeros((3, 4)), MU, times=[0, 2, 1])
