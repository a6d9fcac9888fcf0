"""``orbits torus``: a quasi-periodic torus about L4 from the multi-mode series, verified by
integration and frequency analysis.

Builds the invariant relations of the master --modes (long, short, vertical) to total degree
--order, the reduced m-DOF equations and their Lindstedt-Poincare series in m frequencies, and
evaluates the torus of --amplitudes A1,A2[,A3] (first-harmonic amplitudes eps_j of each mode's
angle: in the tangential principal-axis coordinate for the long and short modes, in z for the
vertical one; lengths in --units) at --angles (radians, default 0).  With --state the torus
through that synodic state is found instead (Newton on the series; as many modes as the state
has degrees of freedom: long,short for a planar state, all three for a spatial one), its
amplitudes reported with their astronomical names (libration, epicycle, inclination) and
checked by a frequency analysis (NAFF) of the integrated state.

Every torus gets an a-posteriori verdict: the invariance error (a grid of --grid angles per
mode integrated over --time, default one longest period, against the series at the advanced
angles, relative to the torus' size) and the NAFF frequencies of a trajectory integrated over
--periods longest periods against the series'.  Status 'ok' up to 1e-4, 'poor' (a warning) up
to 1, refused above (exit 1), the rule of the series orbits.  States are synodic barycentric
(primaries at (-mu, 0, 0) and (1-mu, 0, 0)) in --units; '*_nd' keys are nondimensional.
--csv writes the torus states on the --grid of angles, --plot the motion in the synodic frame
and a stroboscopic Poincare section (the integrated state sampled once per period of the
fastest mode, over the series' invariant curve of that section).
"""

import contextlib
import math

import numpy as np

from ..integrate.limits import VERIFY_ATOL, VERIFY_RTOL
from ..plumbing.cli import (Report, add_json, check_outputs, finite_float, int_option,
                            number_list)
from ..plumbing.errors import InputError, NumericalFailure
from .common import (add_mass_ratio, add_tolerances, add_units, command_text, mass_ratio_of,
                     system_of, units_of)

#: Angles per mode of the CSV grid and the invariance grid at most (time and file size).
MAX_GRID = {1: 100_000, 2: 316, 3: 46}
#: Fast periods sampled by the stroboscopic section of the plot.
SECTION_POINTS = 300
#: Longest periods of motion drawn in the synodic panel of the plot.
PLOT_PERIODS = 10


def add_arguments(p):
    from ..series.torus_verdict import NAFF_PERIODS

    p.epilog = ("A Jupiter Trojan: 'orbits torus --system sun-jupiter --modes "
                "long,short,vertical --amplitudes 0.26,0.1,0.26 --units au-yr --order 9' gives "
                "the libration period 147.6 yr, the epicycle and vertical periods near 11.9 yr "
                "(Jupiter's period, in the synodic frame) and a verdict at 2e-10; --state finds "
                "the amplitudes of the torus through a given state.")
    add_mass_ratio(p)
    p.add_argument("--modes", default="long,short", metavar="MODES",
                   help="master modes, comma-separated, a subset of long, short, vertical "
                        "without repeats (default long,short); the amplitudes and angles "
                        "follow this order")
    p.add_argument("--amplitudes", type=number_list("--amplitudes", (1, 2, 3)), metavar="A",
                   help="first-harmonic amplitudes eps_j >= 0, one per mode, lengths in --units "
                        "(comma-separated); required unless --state is given")
    p.add_argument("--angles", type=number_list("--angles", (1, 2, 3)), metavar="THETA",
                   help="angles theta_j (rad) of the reported state, one per mode (default 0)")
    p.add_argument("--state", type=number_list("--state", (4, 6)), metavar="X",
                   help="find the torus through this synodic barycentric state (x, y, vx, vy) "
                        "or (x, y, z, vx, vy, vz) in --units instead of --amplitudes")
    p.add_argument("--order", type=int_option("--order", high=40,
                                              why="the composition tables grow with the "
                                                  "number of monomials"),
                   default=9, help="order 1 <= N of relations, reduced equations and series: "
                                   "N <= 20 for long,short, 12 for a planar mode with "
                                   "vertical, 11 for all three, 40 for one mode (default 9)")
    p.add_argument("--time", type=finite_float("--time", low=0.0, low_open=True),
                   help="integration time of the invariance grid, in --units (default one "
                        "longest period of the torus)")
    p.add_argument("--grid", type=int_option("--grid", high=MAX_GRID[1], why="time"),
                   help="angles per mode of the invariance grid and of the CSV (default 16 "
                        "for two modes, 6 for three, 32 for one; at most 316 for two modes "
                        "and 46 for three)")
    p.add_argument("--periods", type=finite_float("--periods", low=0.0, low_open=True),
                   default=NAFF_PERIODS,
                   help="length of the frequency analysis in longest periods (default "
                        f"{NAFF_PERIODS}; at most 2e6 samples, 32 per shortest period)")
    p.add_argument("--csv", metavar="PATH",
                   help="write the torus states on the --grid of angles (theta_<mode> rad, "
                        "then the synodic state in --units, '#' provenance lines)")
    p.add_argument("--plot", metavar="PATH",
                   help="draw the motion in the synodic frame and a stroboscopic Poincare "
                        "section with the series' invariant curve (needs matplotlib)")
    add_units(p)
    add_tolerances(p, (VERIFY_RTOL, VERIFY_ATOL), "integrator (invariance and analysis)")
    add_json(p)


def _modes(args):
    from ..series.torus_relations import check_modes

    try:
        return check_modes(args.modes)
    except InputError:
        raise InputError(f"--modes must be a non-empty comma-separated subset of long, short, "
                         f"vertical without repeats, got {args.modes!r}") from None


def _check_order(args, modes):
    from ..series.torus_relations import MasterSet, max_order

    top = max_order(MasterSet.of(modes))
    if args.order > top:
        raise InputError(f"--order must be <= {top} for the modes {','.join(modes)} (the "
                         f"composition tables grow with the number of monomials), got "
                         f"{args.order}")


def _check_counts(args, modes):
    m = len(modes)
    if args.state is None and args.amplitudes is None:
        raise InputError("--amplitudes A1,A2[,A3] (one per mode) or --state is required")
    if args.state is not None and args.amplitudes is not None:
        raise InputError("give --amplitudes or --state (which finds the torus through that "
                         "state), not both")
    if args.state is not None and args.angles is not None:
        raise InputError("--angles applies to --amplitudes (with --state the angles are found)")
    for flag, values in (("--amplitudes", args.amplitudes), ("--angles", args.angles)):
        if values is not None and len(values) != m:
            raise InputError(f"{flag} needs {m} numbers, one per mode of --modes "
                             f"{','.join(modes)}, got {len(values)}")
    if args.amplitudes is not None and any(a < 0.0 for a in args.amplitudes):
        raise InputError(f"--amplitudes must be >= 0, got {args.amplitudes}")
    if args.amplitudes is not None and not any(a > 0.0 for a in args.amplitudes):
        raise InputError("--amplitudes must not all be 0 (the torus is then L4 itself)")
    if args.grid is not None and args.grid > MAX_GRID[m]:
        raise InputError(f"--grid must be <= {MAX_GRID[m]} for {m} modes ({MAX_GRID[m] ** m} "
                         f"points, each integrated: time), got {args.grid}")
    if args.state is not None:
        need = {4: {"long", "short"}, 6: {"long", "short", "vertical"}}[len(args.state)]
        if set(modes) != need:
            raise InputError(f"--state with {len(args.state)} components needs --modes "
                             f"{','.join(sorted(need, key=['long', 'short', 'vertical'].index))}"
                             f" (one amplitude and angle per degree of freedom), got "
                             f"{','.join(modes)}")


@contextlib.contextmanager
def _flags():
    """The library's parameter names in its InputErrors as this command's flags."""
    try:
        yield
    except InputError as exc:
        text = str(exc)
        for name in ("periods", "state", "time", "grid"):
            if text.startswith(name + " "):
                raise InputError("--" + text) from None
        raise


def run(args):
    import warnings as _warnings

    from ..plumbing.errors import SeriesWarning
    from ..plumbing.files import atomic_write_group
    from ..series.torus import build_torus_model
    from ..series.torus_fit import fit_torus
    from ..series.torus_verdict import GRID, verify_torus

    mu = mass_ratio_of(args, l4=True)
    un, system = units_of(args), system_of(args)
    modes = _modes(args)
    _check_order(args, modes)
    _check_counts(args, modes)
    check_outputs(csv=args.csv, plot=args.plot)
    m = len(modes)
    grid = args.grid or GRID[m]
    time_nd = None if args.time is None else un.from_("time", args.time)
    with _warnings.catch_warnings(), _flags():
        _warnings.simplefilter("ignore", SeriesWarning)  # kept on the results, reported once
        model = build_torus_model(mu, modes, args.order)
        fit = None
        if args.state is not None:
            fit = fit_torus(model, un.state_from(args.state), check=True, periods=args.periods,
                            rtol=args.rtol, atol=args.atol)
            eps, theta = fit.amplitudes, fit.angles
        else:
            eps = np.array([un.from_("length", a) for a in args.amplitudes])
            theta = np.zeros(m) if args.angles is None else np.array(args.angles, float)
        torus = model.torus(eps, theta[None, :])
        verdict = verify_torus(model, eps, time=time_nd, grid=grid, periods=args.periods,
                               angles=theta, rtol=args.rtol, atol=args.atol)
    warnings = list(dict.fromkeys(verdict.warnings + (fit.warnings if fit else ())))
    if verdict.status == "failed":
        raise NumericalFailure(f"the order-{args.order} torus of {','.join(modes)} failed its "
                               f"verification: {verdict.message}", status=verdict.status)
    payload = _payload(args, mu, un, system, model, torus, verdict, fit, warnings)
    outputs = {}
    if args.csv:
        outputs[args.csv] = _csv(args, model, eps, grid, un, system, mu)
        payload["csv"] = args.csv
    if args.plot:
        outputs[args.plot] = _figure(args, model, torus, eps, theta)
        payload["plot"] = args.plot
    atomic_write_group(outputs)
    return Report(payload, _lines(args, mu, un, model, torus, verdict, fit), tuple(warnings))


def _payload(args, mu, un, system, model, torus, verdict, fit, warnings):
    from ..series.torus_fit import ELEMENT_NAMES

    smallest = model.smallest_divisor
    out = {
        "mass_ratio": mu, "system": None if system is None else system.name,
        "modes": list(model.modes), "order": model.order, "units": un.describe(),
        "frame": "synodic",
        "amplitudes": un.to("length", torus.amplitudes), "amplitudes_nd": torus.amplitudes,
        "elements": {ELEMENT_NAMES[n]: un.to("length", e)
                     for n, e in zip(model.modes, torus.amplitudes)},
        "angles": torus.angles[0],
        "frequencies": un.to("frequency", torus.frequencies),
        "frequencies_nd": torus.frequencies,
        "periods": un.to("time", torus.periods), "periods_nd": torus.periods,
        "state": un.state_to(torus.states[0]), "state_nd": torus.states[0],
        "jacobi_constant": torus.jacobi_constant, "defect": torus.defect,
        "torsion": model.torsion(),
        "smallest_divisor": None if smallest is None else smallest.to_dict(),
        "verdict": {
            "status": verdict.status, "message": verdict.message,
            "invariance_error": verdict.invariance_error,
            "invariance_rms": verdict.invariance_rms,
            "time": un.to("time", verdict.time), "time_nd": verdict.time,
            "grid_points": verdict.grid_points,
            "measured_frequencies": un.to("frequency", verdict.measured_frequencies),
            "measured_frequencies_nd": verdict.measured_frequencies,
            "frequency_errors": verdict.frequency_errors,
            "measured_amplitudes": un.to("length", verdict.measured_amplitudes),
            "analysis_time": un.to("time", verdict.analysis_time),
            "analysis_samples": verdict.analysis_samples,
        },
        "warnings": warnings,
        "rtol": args.rtol, "atol": args.atol,
    }
    if fit is not None:
        out["fit"] = {
            "state": args.state, "state_nd": fit.state, "residual": fit.residual,
            "iterations": fit.iterations,
            "measured_frequencies": un.to("frequency", fit.measured_frequencies),
            "measured_frequencies_nd": fit.measured_frequencies,
            "measured_amplitudes": un.to("length", fit.measured_amplitudes),
            "measured_amplitudes_nd": fit.measured_amplitudes,
            "measured_angles": fit.measured_angles,
            "analysis_time": un.to("time", fit.analysis_time),
        }
    return out


def _csv(args, model, eps, grid, un, system, mu):
    from ..plumbing.files import provenance_header
    from ..plumbing.results import csv_text
    from ..series.torus_verdict import angle_grid

    m = len(model.modes)
    theta = angle_grid(grid, m)
    states = un.state_to(model.state(eps, theta))
    names = ["x", "y", "z", "vx", "vy", "vz"] if model.dimension == 3 else ["x", "y", "vx",
                                                                           "vy"]
    columns = [f"theta_{n}" for n in model.modes] + names
    lab = un.describe()
    params = {"mass_ratio": repr(mu), "modes": ",".join(model.modes), "order": model.order,
              "amplitudes_nd": ",".join(repr(float(e)) for e in eps), "grid": grid}
    extra = ["frame: synodic (barycentric, rotating with the primaries)",
             f"units: {un.name} (length {lab['length']}, velocity {lab['velocity']}); angles rad",
             f"columns: theta_<mode> the torus angles on a {grid}^{m} grid; the synodic state "
             "at those angles (it evolves to the one at theta + omega t)"]
    if un.system is not None:
        extra.append(f"scales: length unit L = {un.system.length_km!r} km, time unit "
                     f"T = {un.system.time_s!r} s ({un.system.name})")
    header = provenance_header("L4 series torus on a grid of angles (orbits torus)",
                               command_text("torus", args), params, extra)
    return csv_text(header, columns, np.column_stack([theta, states]))


def _figure(args, model, torus, eps, theta):
    """The motion over PLOT_PERIODS longest periods in the synodic frame, and the
    stroboscopic section at the fastest mode's period with the series' curve."""
    from ..integrate import propagate
    from ..plumbing.figures import figure_bytes, new_axes

    mu = model.mass_ratio
    w = torus.frequencies
    live = eps > 0.0
    slow = 2.0 * math.pi / float(np.min(w[live]))
    times = np.linspace(0.0, PLOT_PERIODS * slow, 4000)
    run = propagate(torus.states[0], times[-1], mu, rtol=args.rtol, atol=args.atol,
                    times=times)
    traj = run.trajectory
    planes = [(0, 1)] + ([(0, 2)] if model.dimension == 3 else [])
    axes = new_axes(len(planes) + 1, figsize=(5.2 * (len(planes) + 1), 4.8))
    l4 = (0.5 - mu, math.sqrt(3.0) / 2.0, 0.0)
    for axis, (i, j) in zip(axes, planes):
        axis.plot(traj[:, i], traj[:, j], lw=0.6, label="integrated")
        axis.plot(l4[i], l4[j], "k+", ms=8, label="L4")
        axis.set_xlabel(f"{'xyz'[i]} (synodic)")
        axis.set_ylabel(f"{'xyz'[j]} (synodic)")
        axis.set_aspect("equal", adjustable="datalim")
        axis.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title(f"torus of {','.join(model.modes)}, order {model.order}, mu = {mu:.6g}: "
                      f"{PLOT_PERIODS} longest periods", fontsize=9)
    ax = axes[-1]
    if int(np.sum(live)) < 2:
        ax.text(0.5, 0.5, "one mode excited: the section is a point", ha="center",
                transform=ax.transAxes)
    else:
        fast = int(np.argmax(np.where(live, w, -np.inf)))
        period = 2.0 * math.pi / w[fast]
        strobe = period * np.arange(SECTION_POINTS)
        points = propagate(torus.states[0], strobe[-1], mu, rtol=args.rtol, atol=args.atol,
                           times=strobe).trajectory
        # the section theta_fast = theta_fast(0): the torus with that angle held
        others = [j for j in range(len(eps)) if j != fast]
        s = np.linspace(0.0, 2.0 * math.pi, 400)
        curves = [s[:, None] * np.eye(len(eps))[others[0]]]
        if len(others) == 2:   # a 2-torus section: curves of the first angle at several second
            curves = [c + b * np.eye(len(eps))[others[1]] for c in curves
                      for b in np.linspace(0.0, 2.0 * math.pi, 8, endpoint=False)]
        for k, c in enumerate(curves):
            angles = theta[None, :] + c
            angles[:, fast] = theta[fast]
            curve = model.state(eps, angles)
            ax.plot(curve[:, 0], curve[:, 1], "-", lw=0.8, color="C1",
                    label="series" if k == 0 else None)
        ax.plot(points[:, 0], points[:, 1], ".", ms=2.5, color="C0", label="integrated")
        ax.set_xlabel("x (synodic)")
        ax.set_ylabel("y (synodic)")
        ax.set_title(f"section theta_{model.modes[fast]} = {theta[fast]:.3g} (every "
                     f"{period:.4g} time units)", fontsize=9)
        ax.legend(loc="best", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].figure.tight_layout()
    return figure_bytes(axes[0].figure, args.plot)


def _lines(args, mu, un, model, torus, verdict, fit):
    from ..series.torus_fit import ELEMENT_NAMES

    ll, tl = un.label("length"), un.label("time")
    names = "x, y, z, vx, vy, vz" if model.dimension == 3 else "x, y, vx, vy"
    lines = [f"L4 torus of {','.join(model.modes)}, mu = {mu!r}, order {model.order}"]
    if fit is not None:
        lines.append(f"through the given state: Newton residual {fit.residual:.2e} in "
                     f"{fit.iterations} iterations")
    for j, n in enumerate(model.modes):
        lines.append(
            f"  {n} ({ELEMENT_NAMES[n]}): amplitude {un.to('length', torus.amplitudes[j]):.12g}"
            f"{ll}, angle {torus.angles[0, j]:.12g} rad, period "
            f"{un.to('time', torus.periods[j]):.15g}{tl}, NAFF frequency error "
            + (f"{verdict.frequency_errors[j]:.2e}" if math.isfinite(verdict.frequency_errors[j])
               else "not measured (amplitude below the square of the largest)"))
    lines += [
        f"state ({names}) at these angles, synodic"
        + ("" if un.name == "nd" else f", {un.name}") + " = "
        + " ".join(f"{v:.16g}" for v in un.state_to(torus.states[0])),
        f"Jacobi constant {torus.jacobi_constant:.15g}; predicted error {torus.defect:.3e}",
        f"verdict {verdict.status}: invariance error {verdict.invariance_error:.3e} over "
        f"{un.to('time', verdict.time):.6g}{tl} ({verdict.grid_points} points), NAFF over "
        f"{un.to('time', verdict.analysis_time):.6g}{tl}",
    ]
    if args.csv:
        lines.append(f"torus grid written to {args.csv}")
    return lines
