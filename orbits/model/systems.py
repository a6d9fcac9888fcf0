"""Catalogue of named three-body systems, with the source of every value.

Each :class:`System` carries what turns the nondimensional CR3BP into physical units:

* the mass ratio ``mu = GM2 / (GM1 + GM2)`` (from the gravitational parameters below, except
  Earth-Moon, which keeps the value of JPL's three-body periodic-orbit catalogue,
  0.012150585609624, 1.0e-7 relative above DE440's GM ratio);
* the characteristic length ``L`` (km): the mean distance of the primaries, taken as the
  semi-major axis of the secondary's mean orbit;
* the characteristic time ``T = sqrt(L^3 / (GM1 + GM2))`` (s), the inverse of the mean motion
  that Kepler's third law gives for ``L``.  One nondimensional time unit is ``T`` and a turn
  of the synodic frame, ``2 pi`` nondimensional, is ``2 pi T``; velocities scale by ``L / T``.
* the radii of both bodies, for collision checks.

Departures and choices (say so rather than hide them):

* ``T`` is the Kepler time of ``L``, not the observed mean motion: for Earth-Moon ``2 pi T`` is
  27.285 d against the 27.322 d sidereal month (0.14 %; the Sun's pull makes the real Moon's
  ``n^2 a^3`` differ from ``GM``).  For the planets they agree to 4e-6 - 3e-5, for the other
  moons to 7e-4 or better.
* JPL's catalogue serves Earth-Moon orbits with ``LU = 389703.2648292776 km`` and
  ``TU = 382981.2891290545 s`` (Kepler-consistent with GM = 403503.2335, but LU is not the
  384400 km mean distance, so ``2 pi TU`` = 27.85 d).  To reproduce its kilometres exactly use
  ``dataclasses.replace(get_system("earth-moon"), length_km=389703.2648292776,
  time_s=382981.2891290545)``.
* Radii are the largest radius of each body (equatorial radius, or the longest semi-axis of a
  triaxial body), so a trajectory that stays outside that sphere cannot hit the body.
* Sun-planet systems use the GM of the planet's whole system (planet and moons, as DE440 gives
  it) and the semi-major axis of the planet-system barycentre; the radius is the planet's.

Sources
-------
``DE440``: R. S. Park, W. M. Folkner, J. G. Williams, D. H. Boggs (2021), "The JPL planetary
and lunar ephemerides DE440 and DE441", AJ 161:105, table of GM values (km^3/s^2).
``JPL-SAT``: satellite-ephemeris solutions of JPL (MAR097, JUP365, SAT427l, PLU058) as listed in
JPL Horizons' ``gm_Horizons.pck`` (2021-Sep-30 version) and on JPL SSD "Planetary Satellite
Physical Parameters" (ssd.jpl.nasa.gov/sats/phys_par).
``Standish``: E. M. Standish, "Keplerian Elements for Approximate Positions of the Major
Planets", JPL SSD, Table 1 (J2000 elements, 1800-2050 AD), semi-major axes in au.
``JPL-SSD-elem``: JPL SSD "Planetary Satellite Mean Elements" (ssd.jpl.nasa.gov/sats/elem).
``IAU2015``: B. A. Archinal et al. (2018), "Report of the IAU Working Group on Cartographic
Coordinates and Rotational Elements: 2015", Celest. Mech. Dyn. Astron. 130:22, as in NAIF
``pck00011.tpc``; the Sun's radius is IAU 2015 Resolution B3's nominal solar radius; Pluto
and Charon from Nimmo et al. (2017), Icarus 287:12, adopted there.
"""

from dataclasses import dataclass, field
import math
from types import MappingProxyType

import numpy as np

from .cr3bp import ROUTH_MASS_RATIO, check_mass_ratio
from ..plumbing.checks import check_finite, check_flag, shown
from ..plumbing.errors import InputError
from ..plumbing.results import Result

#: IAU 2012 Resolution B2 astronomical unit, exact (km).
AU_KM = 149597870.7
#: Seconds in a day (86400 SI seconds, exact).
DAY_S = 86400.0
#: Julian year, 365.25 days (s); the year of the 'au-yr' units.
JULIAN_YEAR_S = 365.25 * DAY_S

_DE440 = "DE440 (Park et al. 2021, AJ 161:105)"
_KEPLER = "Kepler's third law: sqrt(length_km^3 / (gm_primary + gm_secondary))"

# GM (km^3/s^2), DE440 table of Park et al. (2021).
_GM_SUN = 132712440041.279419
_GM_EARTH = 398600.435507
_GM_MOON = 4902.800118
_GM_EARTH_MOON = 403503.235625       # Earth-Moon system (EMB)
_GM_MARS_SYSTEM = 42828.375816
_GM_JUPITER_SYSTEM = 126712764.1
# GM (km^3/s^2), JPL satellite ephemerides via gm_Horizons.pck (2021).
_GM_MARS, _GM_PHOBOS = 42828.37362069909, 7.087546066894452e-4            # MAR097
_GM_JUPITER, _GM_EUROPA = 126686531.9003704, 3202.712099607295            # JUP365
_GM_SATURN, _GM_TITAN = 37931206.15901047, 8978.137369591670              # SAT427l
_GM_PLUTO, _GM_CHARON = 869.9633756209835, 106.1744232879427              # PLU058


@dataclass(frozen=True)
class System:
    """A named CR3BP system and its physical scales.

    Attributes
    ----------
    name : str
        Catalogue key, e.g. ``'earth-moon'``.
    primary, secondary : str
        The larger body (mass ``1 - mu``, at ``(-mu, 0)`` in the synodic frame) and the smaller
        (mass ``mu``, at ``(1 - mu, 0)``).
    mass_ratio : float
        ``mu = m2 / (m1 + m2)``.
    gm_primary, gm_secondary : float
        Gravitational parameters (km^3/s^2).
    length_km : float
        Characteristic length: one nondimensional length unit (km).
    time_s : float
        Characteristic time: one nondimensional time unit (s), the inverse mean motion.
    radius_primary_km, radius_secondary_km : float
        Largest radius of each body (km).
    sources : Mapping[str, str]
        Source of each value above, keyed by attribute name.
    """

    name: str
    primary: str
    secondary: str
    mass_ratio: float
    gm_primary: float
    gm_secondary: float
    length_km: float
    time_s: float
    radius_primary_km: float
    radius_secondary_km: float
    sources: MappingProxyType = field(default_factory=lambda: MappingProxyType({}),
                                      compare=False, repr=False)

    @property
    def time_days(self):
        """One nondimensional time unit in days."""
        return self.time_s / DAY_S

    @property
    def velocity_km_s(self):
        """One nondimensional velocity unit, ``L / T`` (km/s)."""
        return self.length_km / self.time_s

    @property
    def acceleration_km_s2(self):
        """One nondimensional acceleration unit, ``L / T^2`` (km/s^2)."""
        return self.length_km / self.time_s ** 2

    @property
    def synodic_period_days(self):
        """A turn of the synodic frame, ``2 pi T``, in days (the primaries' orbital period)."""
        return 2.0 * math.pi * self.time_days

    @property
    def radius_primary(self):
        """Radius of the primary in nondimensional length units."""
        return self.radius_primary_km / self.length_km

    @property
    def radius_secondary(self):
        """Radius of the secondary in nondimensional length units."""
        return self.radius_secondary_km / self.length_km

    @property
    def l4_capable(self):
        """True when L4 is linearly stable (``mu`` below Routh's value)."""
        return self.mass_ratio < ROUTH_MASS_RATIO

    def to_dict(self):
        """JSON-safe summary: every value with its unit in the key, and the sources."""
        return {
            "name": self.name, "primary": self.primary, "secondary": self.secondary,
            "mass_ratio": self.mass_ratio, "gm_primary_km3_s2": self.gm_primary,
            "gm_secondary_km3_s2": self.gm_secondary, "length_km": self.length_km,
            "time_s": self.time_s, "time_days": self.time_days,
            "velocity_km_s": self.velocity_km_s, "synodic_period_days": self.synodic_period_days,
            "radius_primary_km": self.radius_primary_km,
            "radius_secondary_km": self.radius_secondary_km,
            "radius_primary": self.radius_primary, "radius_secondary": self.radius_secondary,
            "l4_capable": self.l4_capable, "sources": dict(self.sources),
        }


def _system(name, primary, secondary, gm1, gm2, length_km, radius1, radius2, sources,
            mass_ratio=None):
    """Catalogue entry: mu from the GMs unless given, T from Kepler's third law."""
    mu = gm2 / (gm1 + gm2) if mass_ratio is None else mass_ratio
    time_s = math.sqrt(length_km ** 3 / (gm1 + gm2))
    src = {"mass_ratio": "gm_secondary / (gm_primary + gm_secondary)", "time_s": _KEPLER,
           **sources}
    return System(name, primary, secondary, mu, gm1, gm2, length_km, time_s, radius1, radius2,
                  MappingProxyType(src))


_PLANET = {"gm_primary": f"GM Sun, {_DE440}",
           "radius_primary_km": "IAU 2015 Resolution B3 nominal solar radius"}

#: The catalogue, name -> :class:`System`.
SYSTEMS = {s.name: s for s in (
    _system("earth-moon", "Earth", "Moon", _GM_EARTH, _GM_MOON, 384400.0, 6378.1366, 1737.4, {
        "mass_ratio": "JPL three-body periodic-orbit catalogue (ssd-api.jpl.nasa.gov/"
                      "periodic_orbits.api), 1.215058560962404e-2; DE440's GM ratio is 1.0e-7 "
                      "(relative) smaller",
        "gm_primary": f"GM Earth, {_DE440}", "gm_secondary": f"GM Moon, {_DE440}",
        "length_km": "Moon mean semi-major axis, JPL-SSD-elem (DE405/LE405 mean ecliptic)",
        "radius_primary_km": "equatorial radius, IAU2015", "radius_secondary_km":
        "mean radius (sphere), IAU2015"}, mass_ratio=0.012150585609624),
    _system("sun-earth", "Sun", "Earth", _GM_SUN, _GM_EARTH_MOON, 1.00000261 * AU_KM,
            695700.0, 6378.1366, {
                **_PLANET, "gm_secondary": f"GM Earth-Moon system, {_DE440}",
                "length_km": "Earth-Moon barycentre a = 1.00000261 au, Standish Table 1",
                "radius_secondary_km": "Earth equatorial radius, IAU2015"}),
    _system("sun-mars", "Sun", "Mars", _GM_SUN, _GM_MARS_SYSTEM, 1.52371034 * AU_KM,
            695700.0, 3396.19, {
                **_PLANET, "gm_secondary": f"GM Mars system, {_DE440}",
                "length_km": "Mars a = 1.52371034 au, Standish Table 1",
                "radius_secondary_km": "Mars equatorial radius, IAU2015"}),
    _system("sun-jupiter", "Sun", "Jupiter", _GM_SUN, _GM_JUPITER_SYSTEM, 5.20288700 * AU_KM,
            695700.0, 71492.0, {
                **_PLANET, "gm_secondary": f"GM Jupiter system, {_DE440}",
                "length_km": "Jupiter a = 5.20288700 au, Standish Table 1",
                "radius_secondary_km": "Jupiter equatorial radius (1 bar), IAU2015"}),
    _system("saturn-titan", "Saturn", "Titan", _GM_SATURN, _GM_TITAN, 1221865.0,
            60268.0, 2575.15, {
                "gm_primary": "GM Saturn, JPL-SAT SAT427l", "gm_secondary":
                "GM Titan, JPL-SAT SAT427l", "length_km": "Titan a, JPL-SSD-elem",
                "radius_primary_km": "Saturn equatorial radius (1 bar), IAU2015",
                "radius_secondary_km": "Titan longest semi-axis, IAU (pck00010/11)"}),
    _system("jupiter-europa", "Jupiter", "Europa", _GM_JUPITER, _GM_EUROPA, 671100.0,
            71492.0, 1562.6, {
                "gm_primary": "GM Jupiter, JPL-SAT JUP365", "gm_secondary":
                "GM Europa, JPL-SAT JUP365", "length_km": "Europa a, JPL-SSD-elem (JUP)",
                "radius_primary_km": "Jupiter equatorial radius (1 bar), IAU2015",
                "radius_secondary_km": "Europa longest semi-axis, IAU2015"}),
    _system("mars-phobos", "Mars", "Phobos", _GM_MARS, _GM_PHOBOS, 9376.0, 3396.19, 13.0, {
        "gm_primary": "GM Mars, JPL-SAT MAR097", "gm_secondary": "GM Phobos, JPL-SAT MAR097",
        "length_km": "Phobos a, JPL-SSD-elem (MAR080)",
        "radius_primary_km": "Mars equatorial radius, IAU2015",
        "radius_secondary_km": "Phobos longest semi-axis, IAU2015"}),
    _system("pluto-charon", "Pluto", "Charon", _GM_PLUTO, _GM_CHARON, 19591.4, 1188.3, 606.0, {
        "gm_primary": "GM Pluto, JPL-SAT PLU058", "gm_secondary": "GM Charon, JPL-SAT PLU058",
        "length_km": "Charon a (Pluto-centred), JPL-SSD-elem (PLU)",
        "radius_primary_km": "Pluto mean radius, Nimmo et al. 2017 (IAU2015)",
        "radius_secondary_km": "Charon mean radius, Nimmo et al. 2017 (IAU2015)"}),
)}


def get_system(name, l4=False):
    """The catalogue entry of a named system.

    Parameters
    ----------
    name : str or System
        Catalogue key (case-insensitive; ``_`` or a space may stand for ``-``), or a
        :class:`System`, returned as it is.
    l4 : bool
        Also require L4 to be linearly stable (see :func:`check_l4_system`).

    Raises
    ------
    InputError
        For an unknown name (the message lists the known ones), an ``l4`` that is not True or
        False or, with ``l4``, a system at or above Routh's mass ratio.
    """
    system = check_system(name, "name")
    return check_l4_system(system) if check_flag("l4", l4) else system


def check_system(system, name="system"):
    """The :class:`System` that ``system`` names (a catalogue key as in :func:`get_system`, or
    a System, returned as it is), else InputError naming the parameter ``name``."""
    if isinstance(system, System):
        return system
    key = (system.strip().lower().replace("_", "-").replace(" ", "-")
           if isinstance(system, str) else None)
    if key not in SYSTEMS:
        raise InputError(f"{name} must be one of {', '.join(SYSTEMS)} (a catalogue system, or "
                         f"a System), got {shown(system)}")
    return SYSTEMS[key]


def check_l4_system(system):
    """Return ``system`` if its L4 is linearly stable, else raise InputError naming its mass
    ratio and Routh's value (Pluto-Charon, mu = 0.109, is the catalogue's one such system)."""
    routh = ROUTH_MASS_RATIO
    if not system.mass_ratio < routh:
        raise InputError(
            f"system {system.name} has mass ratio {system.mass_ratio:.6g}, not below Routh's "
            f"value {routh:.7f}: its L4 is linearly unstable and has no long- or short-period "
            f"families")
    return system


@dataclass(frozen=True)
class ClosestApproach(Result):
    """Minimum distances to the primaries along a trajectory (see :func:`closest_approach`).

    Attributes
    ----------
    distance_primary, distance_secondary : float
        Minimum distance to each body's centre (nondimensional length).
    distance_primary_km, distance_secondary_km : float or None
        The same in km (None when no system was given).
    index_primary, index_secondary : int
        Sample index nearest each minimum.
    time_primary, time_secondary : float or None
        Time of each minimum (nondimensional; None without ``times``).
    radius_primary, radius_secondary : float or None
        Body radii (nondimensional) when a system was given.
    """

    distance_primary: float
    distance_secondary: float
    distance_primary_km: float | None
    distance_secondary_km: float | None
    index_primary: int
    index_secondary: int
    time_primary: float | None
    time_secondary: float | None
    radius_primary: float | None
    radius_secondary: float | None

    @property
    def impacts(self):
        """(primary, secondary): True where the minimum distance is within the body's radius
        (None without a system)."""
        if self.radius_primary is None:
            return None
        return (self.distance_primary <= self.radius_primary,
                self.distance_secondary <= self.radius_secondary)


_GRID = np.linspace(0.0, 1.0, 17)


def _hermite(p0, p1, m0, m1, s):
    """Cubic Hermite interpolant at fractions ``s`` of the intervals (broadcast)."""
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (3 * s2 - 2 * s3) * p1
            + (s3 - s2) * m1)


def _minimum(pos, vel, times, centre):
    """(distance, time, nearest sample index) of the minimum distance to ``centre``: over the
    samples when ``times`` is None, else on the cubic Hermite interpolant of the positions (the
    synodic velocity is the derivative of the synodic position): a 17-point grid on every
    sample interval, then a bounded scalar minimisation on the interval of the best point."""
    d = np.linalg.norm(pos - centre, axis=1)
    k = int(np.argmin(d))
    if times is None:
        return float(d[k]), None, k
    best = (float(d[k]), float(times[k]), k)
    h = np.diff(times)
    if h.size == 0:
        return best
    p0, p1 = (pos[:-1] - centre)[:, None], (pos[1:] - centre)[:, None]
    m0, m1 = (vel[:-1] * h[:, None])[:, None], (vel[1:] * h[:, None])[:, None]
    grid = np.linalg.norm(_hermite(p0, p1, m0, m1, _GRID[None, :, None]), axis=2)
    i = int(np.argmin(grid.min(axis=1)))
    if h[i] == 0.0:
        return best
    from scipy.optimize import minimize_scalar

    res = minimize_scalar(
        lambda s: float(np.linalg.norm(_hermite(p0[i, 0], p1[i, 0], m0[i, 0], m1[i, 0], s))),
        bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-12})
    if res.fun < best[0]:
        j = i if res.x < 0.5 else i + 1
        best = (float(res.fun), float(times[i] + res.x * h[i]), j)
    return best


def closest_approach(states, mass_ratio=None, system=None, times=None):
    """Minimum distance to each primary along a sampled synodic trajectory.

    Parameters
    ----------
    states : array_like (m, 4) or (m, 6)
        Synodic barycentric states (nondimensional), planar or spatial.
    mass_ratio : float, optional
        mu; taken from ``system`` when omitted.
    system : str or System, optional
        For the distances in km and the body radii.
    times : array_like (m,), optional
        Sample times (nondimensional, monotonic).  With them each minimum is refined between
        samples on the cubic Hermite interpolant of the states (every interval is searched, so a
        close pass between two samples is found when the interpolant resolves it); without
        them the minimum is over the samples only, an upper bound on the true minimum.

    Returns
    -------
    ClosestApproach
    """
    sys_ = None if system is None else check_system(system)
    if mass_ratio is None:
        if sys_ is None:
            raise InputError("closest_approach needs mass_ratio or system")
        mass_ratio = sys_.mass_ratio
    mu = check_mass_ratio(mass_ratio)
    s = check_finite("states", states)
    if s.ndim != 2 or s.shape[-1] not in (4, 6) or s.shape[0] < 1:
        raise InputError(f"states must have shape (m, 4) or (m, 6), got shape {s.shape}")
    dim = s.shape[1] // 2
    pos, vel = s[:, :dim], s[:, dim:]
    t = None
    if times is not None:
        t = check_finite("times", times)
        if t.shape != (s.shape[0],):
            raise InputError(f"times must have shape ({s.shape[0]},) like states, got {t.shape}")
        steps = np.diff(t)
        if not (np.all(steps >= 0.0) or np.all(steps <= 0.0)):
            raise InputError("times must be monotonic")
    (d1, t1, k1), (d2, t2, k2) = (_minimum(pos, vel, t, np.eye(dim)[0] * xc)
                                  for xc in (-mu, 1.0 - mu))
    if sys_ is None:
        return ClosestApproach(d1, d2, None, None, k1, k2, t1, t2, None, None)
    km = sys_.length_km
    return ClosestApproach(d1, d2, d1 * km, d2 * km, k1, k2, t1, t2, sys_.radius_primary,
                           sys_.radius_secondary)
