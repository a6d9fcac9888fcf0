"""``orbits systems``: the catalogue of named three-body systems and their physical scales.

One row per system: the bodies, the mass ratio mu = m2/(m1+m2), the characteristic length L
(km, mean distance of the primaries), the characteristic time T (s and days; one
nondimensional time unit, so a turn of the synodic frame, the primaries' period, is 2 pi T),
the body radii (km) and whether L4 is linearly stable (mu below Routh's value 0.0385...).
The JSON has 'systems' (every value with its unit in the key, and 'sources' naming where each
value comes from: DE440 GMs, JPL satellite ephemerides, IAU radii, Standish's elements) and
'routh_mass_ratio'.  Any name here is accepted by --system of the other commands; those that
work near L4 (l4, family, convergence) refuse a system whose L4 is unstable.
"""

from ..plumbing.cli import Report, add_json


def add_arguments(p):
    add_json(p)


def run(args):
    from ..model import cr3bp
    from ..model.systems import SYSTEMS

    head = (f"{'name':<15} {'bodies':<16} {'mass ratio':>13} {'length km':>14} "
            f"{'time unit s':>13} {'days':>9} {'synodic d':>11} {'radius1 km':>11} "
            f"{'radius2 km':>10}  L4")
    lines = [head]
    for s in SYSTEMS.values():
        lines.append(
            f"{s.name:<15} {s.primary + '-' + s.secondary:<16} {s.mass_ratio:>13.7e} "
            f"{s.length_km:>14.7g} {s.time_s:>13.7g} {s.time_days:>9.5g} "
            f"{s.synodic_period_days:>11.6g} {s.radius_primary_km:>11.6g} "
            f"{s.radius_secondary_km:>10.6g}  {'stable' if s.l4_capable else 'unstable'}")
    lines.append(f"L4 is linearly stable below Routh's mass ratio "
                 f"{cr3bp.ROUTH_MASS_RATIO:.10f}; sources of every value: orbits systems --json")
    payload = {"systems": [s.to_dict() for s in SYSTEMS.values()],
               "routh_mass_ratio": cr3bp.ROUTH_MASS_RATIO}
    return Report(payload, lines)
