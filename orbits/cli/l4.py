"""``orbits l4``: an L4 periodic orbit from the polynomial-relation series, verified by
integration.

Builds the invariant polynomial relations eta = F1(xi, xi'), eta' = F2(xi, xi') of an L4 mode to
total degree ORDER, reduces the motion to the 1-DOF equation xi'' = g(xi, xi'), solves it by
Lindstedt-Poincare to eps^ORDER and rebuilds the orbit.  xi is the master principal-axis coordinate
about L4 and eps its first-harmonic amplitude (a length).  For --family vertical the master is z and
the in-plane coordinates are the polynomials of (z, z'); states then have six components (x, y, z,
vx, vy, vz) and --correct uses the symmetric half-period correction.  The state is given at phase 0
(maximum of the first harmonic of the master coordinate) and time 0, in --frame (default synodic
barycentric: primaries at (-mu, 0) and (1-mu, 0)) and --units (default nondimensional: primary
distance 1, mean motion 1); 'state_nd', 'period_nd', 'frequency_nd', 'amplitude_nd' are always the
nondimensional synodic values.  The closure error |X(T) - X0| / |X0 - X_L4| over one period is
always computed by integration; --correct also corrects the orbit to the true periodic orbit at the
same Jacobi constant and reports the relative period and state errors.  --samples N adds the orbit
at N equally spaced phases ('phases' rad, 'times', 'trajectory' in --frame and --units) and the
minimum distance to each primary ('closest_approach'); --csv writes that trajectory with a
provenance header.

Physical units, e.g. Jupiter's Trojans: ``orbits l4 --system sun-jupiter --family long --order 15
--amplitude 1e-6 --units au-yr --json`` gives a period of 147.42 yr (amplitude 1e-6 au), the
small-amplitude tadpole libration period 2 pi T / w_long of the restricted problem, with
w_long^2 = (1 - sqrt(1 - 27 mu (1 - mu))) / 2, about 2 pi (27 mu / 4)^(-1/2) T (Murray &
Dermott 1999, Solar System Dynamics, Sec. 3.8); compare it with the libration periods of about
150 yr of the observed Trojans (Milani 1993, Celest. Mech. Dyn. Astron. 57:59), which also feel
Saturn and Jupiter's eccentricity and librate at larger amplitude.
"""

import math

from ..model import cr3bp
from ..continuation.families import FAMILIES, SERIES_FAMILIES
from ..plumbing.cli import Report, add_json, check_outputs, finite_float, int_option
from ..plumbing.errors import InputError
from ..integrate.limits import TAYLOR_RTOL_FLOOR, VERIFY_ATOL, VERIFY_RTOL
from ..series.verdict import MAX_ORDER, MAX_SAMPLES
from .common import (add_frame, add_mass_ratio, add_tolerances, add_units, approach_lines,
                     approach_payload, check_csv_needs_samples, command_text, frame_of,
                     mass_ratio_of, system_of, trajectory_csv, units_of)

#: Closure error above which the l4 command warns that the series orbit is poor.
CLOSURE_WARNING = 1e-4
#: Smallest amplitude the l4 command verifies (nondimensional): its closure relative to the
#: distance from L4 would be integration noise below it.
MIN_AMPLITUDE = 1e-8


def add_arguments(p):
    p.epilog = ("Jupiter Trojans: 'orbits l4 --system sun-jupiter --family long --order 15 "
                "--amplitude 1e-6 --units au-yr' gives the small-amplitude libration period "
                "147.42 yr, to compare with the observed Trojans' libration periods of about "
                "150 yr (Milani 1993).")
    add_mass_ratio(p)
    p.add_argument("--family", choices=SERIES_FAMILIES, default="long",
                   help="long- or short-period planar family of L4, or the vertical family "
                        "(default long)")
    p.add_argument("--order", type=int_option("--order", high=MAX_ORDER,
                                              why="the build time grows as N^5 and double "
                                                  "precision stops carrying the series"),
                   default=9, help=f"order 1 <= N <= {MAX_ORDER} of relations, reduced equation "
                                   "and series (default 9)")
    p.add_argument("--amplitude", type=finite_float("--amplitude", low=0.0, low_open=True),
                   default=0.02, metavar="EPS",
                   help="first-harmonic amplitude eps of the master coordinate, a length in "
                        f"--units (nondimensional eps >= {MIN_AMPLITUDE:g}: below it the orbit "
                        "cannot be told from L4 at integration accuracy; default 0.02, "
                        "nondimensional with --units nd)")
    p.add_argument("--master", choices=cr3bp.MASTER_AXES, default=None,
                   help="principal axis used as master coordinate xi of a planar family "
                        "(default tangential: the larger excursion in both families, so the "
                        "series converges further); the vertical family's master is z")
    p.add_argument("--correct", action="store_true",
                   help="also correct to the true periodic orbit and report period_error "
                        "(T - T_true)/T_true and state_error |X - X_true|/|X_true - X_L4|")
    p.add_argument("--samples", type=int_option("--samples", low=2, high=MAX_SAMPLES,
                                                why="memory"), metavar="N",
                   help="also report N states equally spaced in phase along the series orbit "
                        f"(2 <= N <= {MAX_SAMPLES}) and the minimum distance to each primary")
    p.add_argument("--csv", metavar="PATH",
                   help="write the --samples trajectory (t, x, y, [z,] vx, vy[, vz] in --frame "
                        "and --units, '#' provenance lines) to this file")
    p.add_argument("--plot", metavar="PATH",
                   help="draw the orbit (synodic, nondimensional; three projections for the "
                        "vertical family) with L4 and the primaries (needs matplotlib)")
    add_units(p)
    add_frame(p)
    add_tolerances(p, (VERIFY_RTOL, VERIFY_ATOL), "integrator (closure and correction)")
    add_json(p)


def _amplitude_nd(args, un):
    eps = un.from_("length", args.amplitude)
    if not eps >= MIN_AMPLITUDE:
        unit = "" if un.name == "nd" else f" = {un.to('length', MIN_AMPLITUDE):.6g}" \
                                          f"{un.label('length')}"
        raise InputError(f"--amplitude must be >= {MIN_AMPLITUDE:g} nondimensional{unit} (the "
                         f"orbit cannot be told from L4 below it), got {args.amplitude!r}")
    return eps


def _sampled(args, orbit, mu, un, frame, system, payload):
    """Trajectory, closest approach and CSV of --samples (payload updated; CSV text back)."""
    from ..model.systems import closest_approach

    times = orbit.phases / orbit.frequency
    traj = un.state_to(frame.states(orbit.trajectory, times, mu))
    approach = closest_approach(orbit.trajectory, mu, system=system, times=times)
    payload.update(phases=orbit.phases, times=un.to("time", times), trajectory=traj,
                   closest_approach=approach_payload(approach, un, system))
    text = None
    if args.csv:
        params = {"mass_ratio": repr(mu), "family": args.family, "order": args.order,
                  "amplitude_nd": repr(payload["amplitude_nd"]), "master": args.master,
                  "period_nd": repr(orbit.period), "samples": args.samples}
        text = trajectory_csv("L4 series orbit, sampled in phase (orbits l4)",
                              command_text("l4", args), params, payload["times"], traj, un,
                              frame, system)
    return approach, text


def _closure_warning(closure, orbit, mu, args):
    """The warning for a closure above CLOSURE_WARNING: the series' fault, or the
    integration's when --rtol/--atol are looser than the verification's and the closure
    measured at the verification's tolerances is far smaller."""
    from ..periodic import closure_error

    if args.rtol > VERIFY_RTOL or args.atol > VERIFY_ATOL:
        tight = closure_error(orbit.state, orbit.period, mu)
        if tight < 0.1 * closure:
            return (f"closure error {closure:.2e} > {CLOSURE_WARNING:g} is the integration's "
                    f"at --rtol {args.rtol:g} --atol {args.atol:g}: at rtol {VERIFY_RTOL:g}, "
                    f"atol {VERIFY_ATOL:g} the series orbit closes to {tight:.2e}; tighten "
                    "--rtol and --atol")
    return (f"closure error {closure:.2e} > {CLOSURE_WARNING:g}: the series orbit is far from "
            "periodic; lower the amplitude or raise the order")


def run(args):
    from ..periodic import verify_orbit
    from ..plumbing.files import atomic_write_group
    from ..series.models import build_model

    mu = mass_ratio_of(args, l4=True)
    un, frame, system = units_of(args), frame_of(args), system_of(args)
    check_csv_needs_samples(args)
    kind = FAMILIES[args.family]
    if not kind.planar and args.master is not None:
        raise InputError("--master applies to the long and short families (the vertical "
                         "family's master coordinate is z)")
    args.master = args.master or "tangential"
    check_outputs(csv=args.csv, plot=args.plot)
    eps = _amplitude_nd(args, un)
    model = build_model(mu, args.family, args.order, args.master)
    orbit = model.orbit(eps, samples=args.samples or 0)
    vertical = not kind.planar
    check = verify_orbit(orbit.state, orbit.period, mu, correct=args.correct,
                         rtol=args.rtol, atol=args.atol)
    warnings = list(orbit.warnings)
    if check.closure_error > CLOSURE_WARNING:
        warnings.append(_closure_warning(check.closure_error, orbit, mu, args))
    rel = model.relations
    paper = None if vertical else rel.paper_coefficients()
    payload = {
        "mass_ratio": mu, "system": None if system is None else system.name,
        "family": args.family, "order": args.order, "master": "z" if vertical else args.master,
        "units": un.describe(), "frame": frame.name, "epoch_angle": frame.epoch_angle,
        "amplitude": args.amplitude, "amplitude_nd": eps,
        "frequency": un.to("frequency", orbit.frequency), "frequency_nd": orbit.frequency,
        "period": un.to("time", orbit.period), "period_nd": orbit.period,
        "state": un.state_to(frame.states(orbit.state, 0.0, mu)), "state_nd": orbit.state,
        "jacobi_constant": orbit.jacobi_constant,
        "closure_error": check.closure_error, "defect": orbit.defect, "warnings": warnings,
        "radius_of_convergence": model.radius_of_convergence,
        "small_divisor": rel.small_divisor,
        "sine_residual": model.series.relative_sine_residual(),
        "frequencies": model.series.frequencies,
        # the tolerances used: the integrator raises rtol to its floor
        "rtol": max(args.rtol, TAYLOR_RTOL_FLOOR), "atol": args.atol,
        "reduced_equation": {
            "form": ("z'' = sum_ij c_ij z^i z'^j" if vertical else
                     "xi'' = sum_ij c_ij xi^i xi'^j") + " (' = d/dt, synodic time), "
                    "nondimensional",
            "paper": paper,
            "terms": [[i, j, c] for (i, j), c in rel.reduced_coefficients().items()],
        },
    }
    if args.correct:
        true = check.true_orbit
        payload.update(period_error=check.period_error, state_error=check.state_error,
                       true_period=un.to("time", true.period), true_period_nd=true.period,
                       true_state=un.state_to(frame.states(true.state, 0.0, mu)),
                       true_state_nd=true.state)
    approach, outputs = None, {}
    if args.samples:
        approach, text = _sampled(args, orbit, mu, un, frame, system, payload)
        if text is not None:
            outputs[args.csv] = text
            payload["csv"] = args.csv
    if args.plot:
        outputs[args.plot] = _figure(args, model, orbit, mu)
        payload["plot"] = args.plot
    atomic_write_group(outputs)  # the CSV and the plot together or not at all
    return Report(payload, _lines(args, mu, un, frame, system, orbit, check, model, paper,
                                  approach), tuple(warnings))


def _figure(args, model, orbit, mu):
    """The orbit drawn over one period (400 phases of the series), as figure bytes."""
    from ..plumbing.plotting import plot_orbit
    from ..plumbing.figures import figure_bytes

    samples = model.orbit(orbit.amplitude, samples=400).trajectory
    axes = plot_orbit(samples, mu, label=f"order {args.order}, eps {orbit.amplitude:g}")
    axes[0].set_title(f"L4 {args.family} family, mu = {mu:.6g}")
    return figure_bytes(axes[0].figure, args.plot)


def _lines(args, mu, un, frame, system, orbit, check, model, paper, approach):
    tl = un.label("time")
    names = "x, y, z, vx, vy, vz" if len(orbit.state) == 6 else "x, y, vx, vy"
    kind = FAMILIES[args.family].title
    master = "z" if paper is None else args.master
    lines = [
        f"L4 {kind} orbit, mu = {mu!r}, order {args.order}, "
        f"amplitude {args.amplitude:g}{un.label('length')} ({master} master)",
        f"state ({names}) at t = 0, {frame.describe(system)}"
        + ("" if un.name == "nd" else f", {un.name}") + " = "
        + " ".join(f"{v:.16g}" for v in un.state_to(frame.states(orbit.state, 0.0, mu))),
        f"period {un.to('time', orbit.period):.15g}{tl}, frequency "
        f"{un.to('frequency', orbit.frequency):.15g}{un.label('frequency')}, "
        f"Jacobi constant {orbit.jacobi_constant:.15g}",
        f"closure error {check.closure_error:.3e} (predicted {orbit.defect:.3e}); estimated "
        f"radius of convergence {model.radius_of_convergence:.3g}",
    ]
    if paper is not None:
        lines += ["reduced equation (degree <= 3): u'' + S1 u = S2 u^2 + S3 v^2 + S4 u v^2 "
                  "+ S5 u^3 + c_uv u v + c_uuv u^2 v + c_vvv v^3",
                  "  " + ", ".join(f"{k} = {v:.10g}" for k, v in paper.items())]
    if un.name != "nd":
        lines.insert(3, f"period {orbit.period:.15g} nondimensional = "
                        f"{orbit.period / (2 * math.pi):.9g} synodic periods of "
                        f"{system.name}")
    if args.correct:
        lines.append(f"against the true orbit: period error {check.period_error:.3e}, "
                     f"state error {check.state_error:.3e} (relative)")
    if approach is not None:
        lines.append(approach_lines(approach, un, system))
    if args.csv:
        lines.append(f"trajectory ({args.samples} samples) written to {args.csv}")
    return lines
