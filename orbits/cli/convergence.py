"""``orbits convergence``: order-convergence study of the L4 series.

Evaluates the series orbit of an L4 family for every (order, amplitude) case and measures it by
integration: the relative closure |X(T) - X0| / |X0 - X_L4| over the series period and, with
--correct, the relative period and state errors against the true orbit at the same Jacobi
constant.  The series is built once per order.  The CSV (written atomically, '#' provenance
lines) has one row per case: mass_ratio, family, master, order, amplitude,
radius_of_convergence, frequency, period, jacobi_constant, defect (the predicted closure
error), closure_error, period_error, state_error, true_period, build_time, evaluation_time,
verification_time (seconds), status ('ok', 'poor' when the predicted closure error is above
1e-4, 'failed'), message, warnings; a failed case (amplitude past the series' convergence,
correction failure) is a row with status 'failed' and NaN errors.  --plot draws log10 error
against order, one line per amplitude.  --workers N runs the cases on N local processes; from
Python, orbits.products.studies.convergence_sweep takes any concurrent.futures.Executor (e.g.
dask.distributed Client.get_executor()).  Synodic barycentric frame.

Tori: --modes long,short[,vertical] instead of --family runs the study of the invariant tori
of those master modes (orbits.products.torus_studies): the multi-mode series is built once per
order and the torus of every amplitude case measured by its invariance error (the verdict's
grid of angles integrated over one longest period against the series at the advanced angles,
relative to the torus' size).  Each comma-separated --amplitudes case is one number eps (the
same amplitude for every mode) or a vector A1:A2[:A3] of one amplitude >= 0 per mode, in the
order of --modes: ``--modes long,short --amplitudes 0.005,0.01,0.02:0.005``.  --periods P adds
the verdict's frequency analysis (NAFF over P longest periods) to every case; --correct is for
--family only.  The CSV row: mass_ratio, modes, order, amplitude_<mode> and frequency_<mode>
for long, short, vertical (NaN for a mode that is not a master), longest_period,
jacobi_constant, defect (predicted), invariance_error, invariance_rms, frequency_error (NaN
without --periods), integration_time, grid_points, smallest_divisor, build_time,
evaluation_time, verification_time, status (the verdict's rule: ok up to 1e-4, poor up to 1,
failed above or refused), message, warnings.  --plot draws log10 invariance error against
order, one line per amplitude case, the predicted error dashed.

Units: --amplitudes are lengths in --units (like ``orbits l4 --amplitude``).  The CSV stays
nondimensional (the data products' format; its provenance header says so and, with --units
other than nd, gives the scales); the JSON rows give amplitude, radius_of_convergence,
frequency, period and true_period in --units with the nondimensional values beside them as
KEY_nd, and 'units' names the units.  Errors are relative (nondimensional) in every unit system.
"""

import os

import argparse
import math

from ..continuation.families import FAMILIES, SERIES_FAMILIES
from ..plumbing.cli import (Report, add_json, check_outputs, finite_float, int_option,
                            number_list)
from .common import add_mass_ratio, add_units, mass_ratio_of, units_of
from .l4 import MAX_ORDER

#: Largest number of cases (orders x amplitudes): each takes up to a second or so.
MAX_CASES = 10_000
#: Most amplitude cases of --amplitudes.
MAX_AMPLITUDES = 1000
#: Most longest periods of the frequency analysis of a torus case (--periods).
MAX_PERIODS = 10_000


def add_workers(p):
    p.add_argument("--workers", type=int_option("--workers", high=4 * (os.cpu_count() or 1),
                                                why="more processes than 4 per core only "
                                                    "add memory"),
                   default=1, metavar="N",
                   help="run the cases on N processes (default 1: in this process)")
    p.add_argument("--quiet", action="store_true", help="no progress bar on stderr")


def amplitude_cases(text):
    """argparse type of --amplitudes: comma-separated cases, each a number or a vector
    A1:A2[:A3] (tuples of floats; a number is a 1-tuple)."""
    items = [p for p in text.replace(",", " ").split() if p]
    if not items:
        raise argparse.ArgumentTypeError("--amplitudes needs at least one value")
    if len(items) > MAX_AMPLITUDES:
        raise argparse.ArgumentTypeError(f"--amplitudes takes at most {MAX_AMPLITUDES} "
                                         f"values, got {len(items)}")
    cases = []
    for item in items:
        try:
            values = tuple(float(v) for v in item.split(":"))
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"--amplitudes must be numbers, or vectors A1:A2[:A3] with --modes, got "
                f"{text!r}") from None
        if len(values) > 3:
            raise argparse.ArgumentTypeError(f"--amplitudes vectors have at most 3 numbers "
                                             f"(one per mode), got {item!r}")
        if not all(math.isfinite(v) for v in values):
            raise argparse.ArgumentTypeError(f"--amplitudes must be finite, got {text!r}")
        cases.append(values)
    return cases


def add_arguments(p):
    p.epilog = ("A torus study: 'orbits convergence --modes long,short --orders 3,5,7,9,11 "
                "--amplitudes 0.005,0.01,0.02:0.005 --csv tori.csv' builds the series of the two "
                "planar modes once per order and gives the invariance error of each torus over "
                "one longest period (eps = 0.01 for both modes: 7e-5 at order 3, 2.7e-13 at "
                "order 9); a number is the amplitude of every mode, A1:A2 one per mode.")
    add_mass_ratio(p)
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--family", choices=SERIES_FAMILIES,
                       help="long, short or vertical: the study of that family's periodic "
                            "orbits")
    which.add_argument("--modes", metavar="MODES",
                       help="master modes of a torus study instead, comma-separated, a subset "
                            "of long, short, vertical without repeats (e.g. long,short): the "
                            "invariance error of the tori")
    p.add_argument("--orders", required=True,
                   type=number_list("--orders", kind=int, max_count=MAX_ORDER),
                   metavar="N1,N2,...", help=f"series orders, integers 1 to {MAX_ORDER} "
                                             "(e.g. 1,3,5,7,9); with --modes 1 to 20 for "
                                             "long,short, 12 for a planar mode with vertical, "
                                             "11 for all three")
    p.add_argument("--amplitudes", required=True, type=amplitude_cases,
                   metavar="A1,A2,...", help="amplitudes eps > 0 of the master coordinate, "
                                             "lengths in --units (e.g. 0.01,0.05,0.1 "
                                             "nondimensional); with --modes each case is eps "
                                             "for every mode or a vector A1:A2[:A3], one "
                                             "amplitude >= 0 per mode (e.g. 0.01,0.02:0.005)")
    p.add_argument("--correct", action="store_true",
                   help="also correct each orbit and record period and state errors "
                        "(--family only)")
    p.add_argument("--periods", metavar="P",
                   type=finite_float("--periods", low=0.0, high=MAX_PERIODS, low_open=True),
                   help="with --modes: also the verdict's frequency analysis (NAFF) over P "
                        f"longest periods per case, 0 < P <= {MAX_PERIODS} (default: the "
                        "invariance error alone)")
    p.add_argument("--csv", required=True, metavar="PATH", help="CSV file to write")
    p.add_argument("--plot", metavar="PATH", help="also draw log10 error against order to this "
                                                  "figure (with --modes the invariance error, "
                                                  "the predicted one dashed; needs matplotlib)")
    add_units(p)
    add_workers(p)
    add_json(p)


#: Dimensional columns of a convergence row -> quantity (for the JSON in --units).
ROW_QUANTITIES = {"amplitude": "length", "radius_of_convergence": "length",
                  "frequency": "frequency", "period": "time", "true_period": "time"}


def sweep(progress_label, workers, quiet, function, **kwargs):
    """Run ``function(**kwargs, executor=..., progress=...)`` on ``workers`` processes with a
    progress bar on stderr."""
    from ..products import studies
    from ..plumbing.progress import Progress

    with Progress(progress_label, quiet=quiet) as bar:
        if workers > 1:
            with studies.process_pool(workers) as pool:
                return function(**kwargs, executor=pool, progress=bar)
        return function(**kwargs, progress=bar)


def run(args):
    from ..plumbing.errors import InputError

    mu = mass_ratio_of(args, l4=True)
    un = units_of(args)
    if args.modes is not None:
        return _run_torus(args, mu, un)
    if args.periods is not None:
        raise InputError("--periods applies to --modes (the frequency analysis of a torus); "
                         "a --family study measures closure")
    vectors = [case for case in args.amplitudes if len(case) != 1]
    if vectors:
        raise InputError("--amplitudes vectors A1:A2 apply to --modes; --family takes one "
                         f"number per case, got {':'.join(map(repr, vectors[0]))}")
    return _run_family(args, mu, un, [case[0] for case in args.amplitudes])


def _run_family(args, mu, un, given):
    from ..products import studies
    from ..plumbing import files, figures
    from ..plumbing.errors import InputError
    from ..plumbing.results import jsonable

    from .family import values_in_units

    amplitudes = [un.from_("length", a) for a in given]
    for order in args.orders:
        if not 1 <= order <= MAX_ORDER:
            raise InputError(f"--orders must be integers from 1 to {MAX_ORDER}, got {order}")
    _check_cases(args)
    check_outputs(csv=args.csv, plot=args.plot)  # fail before the sweep, not after it
    command = (f"orbits convergence --mass-ratio {mu!r} --family {args.family} "
               f"--orders {','.join(map(str, args.orders))} "
               f"--amplitudes {','.join(map(repr, amplitudes))}"
               + (" --correct" if args.correct else "") + f" --csv {args.csv}")
    parameters = dict(mass_ratio=mu, family=args.family,
                      orders="|".join(map(str, args.orders)),
                      amplitudes="|".join(map(repr, amplitudes)), correct=args.correct)
    if un.name != "nd":  # the table is nondimensional whatever the command reported in
        parameters.update(units=f"nd (this table; the JSON was in {un.name})",
                          length_unit_km=repr(un.system.length_km),
                          time_unit_s=repr(un.system.time_s), system=un.system.name)
    rows = sweep("convergence", args.workers, args.quiet, studies.convergence_sweep,
                 mass_ratio=mu, family=args.family, orders=args.orders,
                 amplitudes=amplitudes, correct=args.correct)
    outputs = {args.csv: studies.convergence_csv_text(rows, command, parameters)}
    if args.plot:
        from ..plumbing.plotting import plot_convergence

        outputs[args.plot] = figures.figure_bytes(plot_convergence(rows)[0].figure, args.plot)
    files.atomic_write_group(outputs)  # the CSV and the plot together or not at all
    failed = int((rows["status"] == "failed").sum())
    payload = {"mass_ratio": mu, "family": args.family, "frame": "synodic", "csv": args.csv,
               "units": un.describe(), "system": None if un.system is None else un.system.name,
               "plot": args.plot, "failed": failed,
               "rows": [values_in_units(jsonable(row), un, ROW_QUANTITIES) for row in rows]}
    errors = "closure_error" + (", period_error" if args.correct else "")
    name = f"{FAMILIES[args.family].title} family"
    lines = [f"{name}, mu = {mu!r}: {len(rows)} cases written to "
             f"{args.csv}" + (f" ({failed} failed)" if failed else ""),
             f"{'order':>5} {'amplitude' + un.label('length'):>10} {errors}"]
    for row in rows:
        text = (f"{row['closure_error']:.3e}" + (f", {row['period_error']:+.3e}"
                                                  if args.correct else "")
                + (" (poor: predicted closure error above 1e-4)" if row["status"] == "poor"
                   else "")
                if row["status"] != "failed" else f"failed: {row['message']}")
        lines.append(f"{row['order']:>5d} {un.to('length', row['amplitude']):>10.4g} {text}")
    return Report(payload, lines)


def _check_cases(args):
    from ..plumbing.errors import InputError

    if len(args.orders) * len(args.amplitudes) > MAX_CASES:
        raise InputError(f"--orders x --amplitudes must be at most {MAX_CASES} cases (time), "
                         f"got {len(args.orders) * len(args.amplitudes)}")


#: Dimensional columns of a torus convergence row -> quantity (for the JSON in --units).
TORUS_ROW_QUANTITIES = {
    **{f"amplitude_{mode}": "length" for mode in ("long", "short", "vertical")},
    **{f"frequency_{mode}": "frequency" for mode in ("long", "short", "vertical")},
    "longest_period": "time", "integration_time": "time"}


def _torus_cases(args, modes, un):
    """The --amplitudes cases as nondimensional vectors, one amplitude per mode."""
    from ..plumbing.errors import InputError

    m, cases = len(modes), []
    for case in args.amplitudes:
        text = ":".join(map(repr, case))
        if len(case) == 1:
            if not case[0] > 0.0:
                raise InputError(f"--amplitudes must be > 0 (a number is the amplitude of "
                                 f"every mode), got {text}")
            case = case * m
        elif len(case) != m:
            raise InputError(f"--amplitudes vectors need {m} numbers, one per mode of --modes "
                             f"{','.join(modes)}, got {text}")
        if any(not v >= 0.0 for v in case):
            raise InputError(f"--amplitudes vectors must be numbers >= 0, got {text}")
        if not any(v > 0.0 for v in case):
            raise InputError(f"--amplitudes vectors must not be all 0 (the torus is then L4 "
                             f"itself), got {text}")
        cases.append(tuple(un.from_("length", v) for v in case))
    return cases


def _run_torus(args, mu, un):
    from ..products import torus_studies
    from ..plumbing import files, figures
    from ..plumbing.errors import InputError
    from ..plumbing.results import jsonable
    from ..series.torus_relations import MasterSet, check_modes, max_order

    from .family import values_in_units

    try:
        modes = check_modes(args.modes)
    except InputError:
        raise InputError(f"--modes must be a non-empty comma-separated subset of long, short, "
                         f"vertical without repeats, got {args.modes!r}") from None
    if args.correct:
        raise InputError("--correct applies to --family (a torus has no true orbit to correct "
                         "to: its verdict is the invariance error)")
    top = max_order(MasterSet.of(modes))
    for order in args.orders:
        if not 1 <= order <= top:
            raise InputError(f"--orders must be integers from 1 to {top} for --modes "
                             f"{','.join(modes)} (the composition tables grow with the number "
                             f"of monomials), got {order}")
    cases = _torus_cases(args, modes, un)
    _check_cases(args)
    check_outputs(csv=args.csv, plot=args.plot)  # fail before the sweep, not after it
    text = ",".join(":".join(map(repr, case)) for case in cases)
    command = (f"orbits convergence --mass-ratio {mu!r} --modes {','.join(modes)} "
               f"--orders {','.join(map(str, args.orders))} --amplitudes {text}"
               + ("" if args.periods is None else f" --periods {args.periods!r}")
               + f" --csv {args.csv}")
    parameters = dict(mass_ratio=mu, modes="|".join(modes),
                      orders="|".join(map(str, args.orders)), amplitudes=text.replace(",", "|"),
                      periods=args.periods, grid="default")
    if un.name != "nd":
        parameters.update(units=f"nd (this table; the JSON was in {un.name})",
                          length_unit_km=repr(un.system.length_km),
                          time_unit_s=repr(un.system.time_s), system=un.system.name)
    rows = sweep("torus convergence", args.workers, args.quiet,
                 torus_studies.torus_convergence_sweep, mass_ratio=mu, modes=modes,
                 orders=args.orders, amplitudes=[list(case) for case in cases],
                 periods=args.periods)
    outputs = {args.csv: torus_studies.torus_convergence_csv_text(rows, command, parameters)}
    if args.plot:
        outputs[args.plot] = figures.figure_bytes(
            torus_studies.plot_torus_convergence(rows).figure, args.plot)
    files.atomic_write_group(outputs)  # the CSV and the plot together or not at all
    failed = int((rows["status"] == "failed").sum())
    payload = {"mass_ratio": mu, "modes": list(modes), "frame": "synodic", "csv": args.csv,
               "units": un.describe(), "system": None if un.system is None else un.system.name,
               "plot": args.plot, "failed": failed, "periods": args.periods,
               "rows": [values_in_units(jsonable(row), un, TORUS_ROW_QUANTITIES)
                        for row in rows]}
    lines = [f"Torus of {','.join(modes)}, mu = {mu!r}: {len(rows)} cases written to "
             f"{args.csv}" + (f" ({failed} failed)" if failed else ""),
             f"{'order':>5} {'amplitudes' + un.label('length'):>24} {'invariance':>10} "
             f"{'predicted':>10} status"]
    for row in rows:
        amps = ",".join(f"{un.to('length', row[f'amplitude_{m}']):.4g}" for m in modes)
        if row["status"] == "failed":
            text = f"failed: {row['message']}"
        else:
            text = (f"{row['invariance_error']:10.3e} {row['defect']:10.3e} {row['status']}"
                    + ("" if args.periods is None
                       else f" (NAFF frequency error {row['frequency_error']:.2e})"))
        lines.append(f"{row['order']:>5d} {amps:>24} {text}")
    return Report(payload, lines)
