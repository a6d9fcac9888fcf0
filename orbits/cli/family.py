"""``orbits family``: follow an L4 family (long, short, vertical, axial) by continuation.

One continuation for every family (:mod:`orbits.continuation.follow`): 6-state members (the
planar long and short families with z = 0), both nontrivial stability indices of the 6x6
monodromy (in-plane and out-of-plane for a planar family), every crossing of +1, -1 or a
resonance p/q (q <= --max-resonance-order) located to 1e-10 in arclength.  Long and short stop
at their first bifurcation or resonance (as ``orbits.follow_family``), at a turning point of
the Jacobi constant (a fold, or the pitchfork where the family meets its mirror image about L5),
after --count members or past --max-distance, and say why; --stop-at resonance continues them
through their bifurcations instead.  The vertical and axial families are continued through
every crossing unless --stop-at names its kind.  'axial' is the family that emanates from the
first branch point of the vertical family (found by following the vertical family first,
:func:`orbits.continuation.axial.follow_axial_family`): it breaks the vertical family's
z-symmetry, has none of the CR3BP's symmetries (it is not x-axis symmetric like the collinear
points' axial families: no family about L4 can be), and ends ('reached_family') at a
symmetry-breaking pitchfork on the xz-plane-symmetric L1 halo family near the Moon
(Earth-Moon), located on the halo family to 1e-10 in arclength and written as a 'pitchfork
(xz-plane)' row.  ``--spatial`` is accepted and changes nothing (every run is 3-D).

Starts from the analytic (series) orbit at small amplitude and continues by pseudo-arclength
with a differential correction at every member.  Synodic barycentric frame.  The CSV (written
atomically, '#' provenance lines) has the JPL catalogue layout, the same columns for every
family (x, y, z, vx, vy, vz, jacobi_constant, period, the two stability indices, ..., the
minimum distances to the primary and the secondary; :data:`orbits.continuation.CSV_COLUMNS`);
--bifurcations writes the located bifurcations (with the family tangent, so that a row can be
continued with --from-bifurcation PATH:ROW, a branch point or a pitchfork).  The JSON has
'stop_kind', 'stop_event', 'stop_reason', 'resonance' [p, q], 'count', 'members' (the CSV's
columns as keys) and 'bifurcations'.

Units: the CSV is always nondimensional (the data products' format; its provenance header says
so and, with --units other than nd, gives the scales).  --seed-amplitude and --max-distance are
lengths in --units; --step (it mixes state and period) and --max-jacobi-change stay
nondimensional.  In the JSON every member's state, period and distances are in --units, with
the nondimensional values beside them as KEY_nd ('state_nd', 'period_nd', 'x_nd', ...), and
'units' names the units.
"""

import sys

from ..continuation.families import FAMILIES
from ..plumbing.errors import InputError
from ..plumbing.cli import Report, add_json, check_outputs, finite_float, int_option
from .common import add_mass_ratio, add_units, mass_ratio_of, system_of, units_of

#: Largest number of members: each costs a few corrections (about a second); 10^4 is hours.
MAX_COUNT = 10_000
#: Default bound on the members: the Earth-Moon axial family reaches its pitchfork at member
#: 424, the Sun-Jupiter short family its end at 139; the vertical family has no stop event
#: and runs to the bound (about 15 s for 1000 members).
DEFAULT_COUNT = 1000
#: Default seed amplitude (nondimensional): small enough for the series seed to be accurate.
SEED_AMPLITUDE = 0.01
#: Smallest seed amplitude: the relative rounding of a state about 1 is eps/amplitude, and the
#: correction accepts residuals of at most 1e-8 (four times the noise), so 1e-7 is the floor;
#: a decade above it.
MIN_SEED_AMPLITUDE = 1e-6
#: Smallest largest step: the controller halves the step down to 1/1024 of it, and members
#: closer than about 1e-11 (the correction's threshold) in (X0, T) repeat each other.
MIN_STEP = 1e-6


def add_arguments(p):
    from ..continuation import SEED_ORDER

    add_mass_ratio(p)
    p.add_argument("--family", choices=tuple(FAMILIES),
                   help="long, short (planar, continued as 3-D orbits with z = 0), vertical "
                        "or axial (the family from the vertical family's first branch point)")
    p.add_argument("--spatial", action="store_true",
                   help="accepted for compatibility, changes nothing: every family is "
                        "continued in 3-D (long/short with z = 0, with their out-of-plane "
                        "stability)")
    p.add_argument("--from-bifurcation", metavar="PATH:ROW",
                   help="continue the branch emanating from row ROW (0-based) of a "
                        "--bifurcations CSV written earlier (a branch point or a "
                        "pitchfork)")
    p.add_argument("--side", type=int, choices=(1, -1), default=None,
                   help="--family axial and --from-bifurcation: which direction to leave the "
                        "branch point (default 1: the branch direction whose largest state "
                        "component is positive)")
    p.add_argument("--stop-at", action="append", choices=("bifurcation", "resonance", "turning"),
                   default=None, help="end the family at this kind of event (repeatable; "
                                      "default: bifurcation and resonance for long/short, "
                                      "none otherwise)")
    p.add_argument("--bifurcations", metavar="PATH",
                   help="also write the located bifurcations to this CSV")
    p.add_argument("--count", type=int_option("--count", low=2, high=MAX_COUNT, why="time"),
                   default=DEFAULT_COUNT, metavar="N",
                   help=f"maximum number of members, 2 <= N <= {MAX_COUNT} (default "
                        f"{DEFAULT_COUNT}: a family runs to its natural end, its stop event, "
                        "and this bounds one that has none)")
    p.add_argument("--step", type=finite_float("--step", low=MIN_STEP, high=1.0),
                   default=0.02, metavar="S",
                   help=f"largest pseudo-arclength step in (state, period), {MIN_STEP:g} <= S "
                        "<= 1 (default 0.02; a smaller step gives members closer than the "
                        "corrector resolves); nondimensional in every --units (it mixes "
                        "lengths, velocities and the period)")
    p.add_argument("--max-jacobi-change",
                   type=finite_float("--max-jacobi-change", low=0.0, low_open=True),
                   metavar="D", help="largest change of the Jacobi constant between members, "
                                     "D > 0 (nondimensional)")
    p.add_argument("--seed-amplitude",
                   type=finite_float("--seed-amplitude", low=0.0, low_open=True),
                   metavar="A",
                   help=f"amplitude eps of the order-{SEED_ORDER} series seed orbit, first "
                        "harmonic of the tangential coordinate (for --family vertical or axial: "
                        "the z-amplitude of the vertical series seed, at least 0.01), a length "
                        "in --units (default 0.01 nondimensional)")
    p.add_argument("--max-resonance-order",
                   type=int_option("--max-resonance-order", low=2, high=100,
                                   why="higher-order resonances are too dense to resolve"),
                   default=4, metavar="Q", help="locate resonances p/q with q <= Q (long and "
                                                "short stop at the first; default 4)")
    p.add_argument("--max-distance", type=finite_float("--max-distance", low=0.0, low_open=True),
                   metavar="R", help="stop after the first member reaching distance R from L4 "
                                     "(a length in --units)")
    p.add_argument("--csv", required=True, metavar="PATH", help="CSV file to write")
    p.add_argument("--plot", metavar="PATH",
                   help="also draw the family (orbits about L4, period against Jacobi constant) "
                        "to this figure (PNG, PDF or SVG by suffix; needs matplotlib; "
                        "synodic, nondimensional)")
    add_units(p)
    add_json(p)


#: Dimensional keys of the members' JSON -> quantity.
MEMBER_QUANTITIES = {
    "x": "length", "y": "length", "z": "length", "vx": "velocity", "vy": "velocity",
    "vz": "velocity", "period": "time", "max_distance": "length", "z_amplitude": "length",
    "min_distance_primary": "length", "min_distance_secondary": "length"}


def values_in_units(record, un, quantities=MEMBER_QUANTITIES):
    """A JSON dict with each key of ``quantities`` converted to ``un`` and its nondimensional
    value kept beside it as ``KEY_nd`` (None, a NaN in JSON, stays None)."""
    out = {}
    for key, value in record.items():
        quantity = quantities.get(key)
        if quantity is None or value is None:
            out[key] = value
            if quantity is not None:
                out[f"{key}_nd"] = None
            continue
        out[key] = un.to(quantity, value)
        out[f"{key}_nd"] = value
    return out


def _inputs_nd(args, un):
    """(seed amplitude, max distance) of the command line, nondimensional (the seed amplitude
    defaults to :data:`SEED_AMPLITUDE`, nondimensional in every unit system)."""
    seed = SEED_AMPLITUDE if args.seed_amplitude is None \
        else un.from_("length", args.seed_amplitude)
    if seed < MIN_SEED_AMPLITUDE:
        raise InputError(f"--seed-amplitude must be at least {MIN_SEED_AMPLITUDE:g} "
                         f"nondimensional ({un.to('length', MIN_SEED_AMPLITUDE):.6g} in --units "
                         f"{un.name}), got {args.seed_amplitude!r}: closer to L4 the rounding of "
                         "the state dominates the correction's residual")
    return seed, None if args.max_distance is None else un.from_("length", args.max_distance)


def _csv_units(un):
    """Provenance lines of a CSV written for a command with ``--units`` other than nd."""
    if un.name == "nd":
        return []
    return [f"units: nondimensional, the format of this table (the command reported its JSON "
            f"in --units {un.name}); to convert: length unit L = {un.system.length_km!r} km, "
            f"time unit T = {un.system.time_s!r} s, velocity unit L/T ({un.system.name}, see "
            "'orbits systems')"]


def _distance_lines(last, un, system):
    """Text lines of the last member's period and distances in ``un``."""
    ll = un.label("length")
    names = ("primary", "secondary") if system is None else (system.primary, system.secondary)
    return [f"last member: period {un.to('time', last.period):.12g}{un.label('time')}, "
            f"max distance from L4 {un.to('length', last.max_distance):.6g}{ll}, minimum "
            f"distance to the {names[0]} {un.to('length', last.min_distance_primary):.6g}{ll}, "
            f"to the {names[1]} {un.to('length', last.min_distance_secondary):.6g}{ll}"]


def _command(args, mu, seed_amplitude, max_distance):
    """The equivalent nondimensional command (the CSV's format)."""
    start = (f"--family {args.family}" if args.from_bifurcation is None
             else f"--from-bifurcation {args.from_bifurcation}")
    return (f"orbits family --mass-ratio {mu!r} {start} --count {args.count} "
            f"--step {args.step!r} --seed-amplitude {seed_amplitude!r} "
            f"--max-resonance-order {args.max_resonance_order}"
            + "".join(f" --stop-at {kind}" for kind in args.stop_at or ())
            + ("" if args.side is None else f" --side {args.side}")
            + ("" if args.max_jacobi_change is None
               else f" --max-jacobi-change {args.max_jacobi_change!r}")
            + ("" if max_distance is None else f" --max-distance {max_distance!r}")
            + f" --csv {args.csv}"
            + ("" if args.bifurcations is None else f" --bifurcations {args.bifurcations}")
            + ("" if args.plot is None else f" --plot {args.plot}"))


def run(args):
    if (args.family is None) == (args.from_bifurcation is None):
        raise InputError("give exactly one of --family and --from-bifurcation")
    _check_applicable(args)
    return run_spatial(args)


def _check_applicable(args):
    """Refuse a flag that the chosen family or mode would ignore."""
    if args.side is not None and not (args.from_bifurcation
                                      or FAMILIES[args.family].parent is not None):
        raise InputError("--side applies to --family axial and --from-bifurcation (the "
                         "direction to leave a branch point), got it with --family "
                         f"{args.family}")


def _read_bifurcation(spec, mu):
    """(orbit, tangent) from ``PATH:ROW`` of a bifurcations CSV: the row's state re-corrected."""
    from ..continuation.family import BIFURCATION_COLUMNS
    from ..periodic.correction import correct_orbit
    from ..plumbing.results import read_csv

    path, _, row = spec.rpartition(":")
    if not path or not row.isdigit():
        raise InputError(f"--from-bifurcation must be PATH:ROW (ROW a 0-based row), got {spec!r}")
    try:
        columns, rows = read_csv(path)
    except OSError as exc:
        raise InputError(f"--from-bifurcation: cannot read {path!r}: {exc.strerror}") from None
    # files written before the event column are read as well
    if list(columns[1:]) not in (list(BIFURCATION_COLUMNS), list(BIFURCATION_COLUMNS[:-1])) \
            or not int(row) < len(rows):
        raise InputError(f"--from-bifurcation: {path!r} is not a bifurcations CSV with a row "
                         f"{row} ({len(rows)} rows)")
    rec = dict(zip(columns, rows[int(row)]))
    if not rec["kind"].startswith(("branch point", "pitchfork")):
        raise InputError(f"--from-bifurcation: row {row} is a {rec['kind']}, not a branch point "
                         f"or a pitchfork")
    state = [float(rec[k]) for k in ("x", "y", "z", "vx", "vy", "vz")]
    symmetric = rec["symmetric"]  # True/False, or a reversing symmetry's name
    orbit = correct_orbit(state, float(rec["period"]), mu,
                          symmetry=symmetric if symmetric in ("xz-plane", "x-axis")
                          else ("z" if symmetric == "True" else None))
    return orbit, [float(rec[f"tangent_{k}"]) for k in range(7)]


def _spatial_family(args, mu, progress, start=None, seed_amplitude=None, max_distance=None):
    """The spatial family of the command line (``seed_amplitude``, ``max_distance``
    nondimensional)."""
    from .. import continuation as c

    options = dict(count=args.count, max_resonance_order=args.max_resonance_order,
                   max_distance=max_distance, progress=progress,
                   max_jacobi_change=args.max_jacobi_change)
    side = 1 if args.side is None else args.side
    if start is not None:
        orbit, tangent = start
        return c.branch_from(orbit, tangent, step=min(args.step, 0.02), side=side,
                             stop_at=tuple(args.stop_at or ()), family="branch", **options)
    kind = FAMILIES[args.family]
    stop_at = kind.stop_at if args.stop_at is None else tuple(args.stop_at)
    if kind.mode is not None:
        # the vertical series seed is taken at z-amplitude 0.01 at least (the flag's help)
        state, period = kind.seed(mu, seed_amplitude if kind.planar else
                                  max(seed_amplitude, 0.01))
        return c.follow_spatial_family(mu, kind.name, state, period, step=args.step,
                                       stop_at=stop_at, **options)
    from ..continuation.axial import follow_axial_family
    return follow_axial_family(mu, step=min(args.step, 0.02), side=side,
                               vertical_step=args.step, vertical_count=MAX_COUNT,
                               stop_at=stop_at, **options)


def run_spatial(args):
    """The continuation of ``orbits family`` (every family, 3-D)."""
    from .. import continuation as c
    from ..plumbing import files, figures

    mu = mass_ratio_of(args, l4=True)
    un, system = units_of(args), system_of(args)
    amplitude, max_distance = _inputs_nd(args, un)
    check_outputs(csv=args.csv, plot=args.plot, bifurcations=args.bifurcations)
    start = _read_bifurcation(args.from_bifurcation, mu) if args.from_bifurcation else None
    bar = None
    if not args.json:  # a progress bar on stderr for a person at a terminal, not for a script
        try:
            from tqdm import tqdm
            bar = tqdm(total=args.count, unit="member", file=sys.stderr, leave=False)
        except ImportError:
            pass
    try:
        fam = _spatial_family(args, mu, (lambda m: bar.update(1)) if bar else None, start,
                              amplitude, max_distance)
    finally:
        if bar:
            bar.close()
    command = _command(args, mu, amplitude, max_distance)
    outputs = {args.csv: c.family_csv_text(fam, command=command, extra=_csv_units(un))}
    if args.bifurcations:
        outputs[args.bifurcations] = c.bifurcations_csv_text(fam, command=command,
                                                             extra=_csv_units(un))
    if args.plot:
        axes = fam.plot()
        outputs[args.plot] = figures.figure_bytes(axes[0].figure, args.plot)
    files.atomic_write_group(outputs)
    payload = fam.to_dict()
    impacts = inside_bodies(fam.members, system)
    payload["members"] = [dict(values_in_units(m, un), inside_body=impacts.get(k, ""))
                          for k, m in enumerate(payload["members"])]
    for b in payload["bifurcations"]:
        b["member"] = values_in_units(b["member"], un)
    payload.update(frame="synodic", csv=args.csv, plot=args.plot,
                   bifurcations_csv=args.bifurcations, units=un.describe(),
                   system=None if system is None else system.name,
                   seed_amplitude=un.to("length", amplitude), seed_amplitude_nd=amplitude)
    last = fam.members[-1]
    lines = [f"{fam.family} family, mu = {mu!r}: {len(fam.members)} members written to "
             f"{args.csv} (nondimensional)",
             f"last member: C = {last.jacobi_constant:.12g}, T = {last.period:.12g}, "
             f"z amplitude {last.z_amplitude:.6g}, indices {last.indices[0]:.9g}, "
             f"{last.indices[1]:.9g} (nondimensional)",
             *_distance_lines(last, un, system),
             *(f"{b.kind} at C = {b.member.jacobi_constant:.12g}, T = {b.member.period:.12g}, "
               f"z amplitude {b.member.z_amplitude:.6g} (bracket {b.bracket:.1e})"
               for b in fam.bifurcations),
             f"stop ({fam.stop_kind}): {fam.stop_reason}"]
    warnings = [*fam.warnings, *_impact_warnings(impacts, system, fam.family)]
    payload["warnings"] = warnings
    return Report(payload, lines, tuple(warnings))


def inside_bodies(members, system):
    """{member index: body name} of the members passing inside a body of ``system`` (its
    radius from the catalogue; nothing without a system).  The CR3BP knows no radii: such an
    orbit is a solution of the equations, but not a motion the body allows."""
    if system is None:
        return {}
    radii = ((system.primary, system.radius_primary_km / system.length_km, "min_distance_primary"),
             (system.secondary, system.radius_secondary_km / system.length_km,
              "min_distance_secondary"))
    out = {}
    for k, m in enumerate(members):
        inside = [name for name, radius, key in radii if getattr(m, key) < radius]
        if inside:
            out[k] = "+".join(inside)
    return out


def _impact_warnings(impacts, system, family):
    """One warning naming the members that pass inside a body (by body)."""
    if not impacts:
        return []
    by_body = {}
    for k, body in impacts.items():
        by_body.setdefault(body, []).append(k)
    parts = [f"{len(ks)} member{'s' if len(ks) > 1 else ''} inside the {body} (members "
             f"{_ranges(ks)})" for body, ks in by_body.items()]
    return [f"{family} family: " + "; ".join(parts) + f": closer to the centre than its "
            f"radius ({system.name} catalogue); the orbits solve the CR3BP but hit the body"]


def _ranges(indices):
    """'3-7, 9' from [3, 4, 5, 6, 7, 9]."""
    spans, start = [], indices[0]
    for a, b in zip(indices, indices[1:] + [None]):
        if b != a + 1:
            spans.append(f"{start}" if start == a else f"{start}-{a}")
            start = b
    return ", ".join(spans)
