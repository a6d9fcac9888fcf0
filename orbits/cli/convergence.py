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

Units: --amplitudes are lengths in --units (like ``orbits l4 --amplitude``).  The CSV stays
nondimensional (the data products' format; its provenance header says so and, with --units
other than nd, gives the scales); the JSON rows give amplitude, radius_of_convergence,
frequency, period and true_period in --units with the nondimensional values beside them as
KEY_nd, and 'units' names the units.  Errors are relative (nondimensional) in every unit system.
"""

import os

from ..continuation.families import FAMILIES, SERIES_FAMILIES
from ..plumbing.cli import (Report, add_json, check_outputs, int_option, number_list)
from .common import add_mass_ratio, add_units, mass_ratio_of, units_of
from .l4 import MAX_ORDER

#: Largest number of cases (orders x amplitudes): each takes up to a second or so.
MAX_CASES = 10_000


def add_workers(p):
    p.add_argument("--workers", type=int_option("--workers", high=4 * (os.cpu_count() or 1),
                                                why="more processes than 4 per core only "
                                                    "add memory"),
                   default=1, metavar="N",
                   help="run the cases on N processes (default 1: in this process)")
    p.add_argument("--quiet", action="store_true", help="no progress bar on stderr")


def add_arguments(p):
    add_mass_ratio(p)
    p.add_argument("--family", required=True, choices=SERIES_FAMILIES,
                   help="long, short or vertical")
    p.add_argument("--orders", required=True,
                   type=number_list("--orders", kind=int, max_count=MAX_ORDER),
                   metavar="N1,N2,...", help=f"series orders, integers 1 to {MAX_ORDER} "
                                             "(e.g. 1,3,5,7,9)")
    p.add_argument("--amplitudes", required=True,
                   type=number_list("--amplitudes", max_count=1000),
                   metavar="A1,A2,...", help="amplitudes eps > 0 of the master coordinate, "
                                             "lengths in --units (e.g. 0.01,0.05,0.1 "
                                             "nondimensional)")
    p.add_argument("--correct", action="store_true",
                   help="also correct each orbit and record period and state errors")
    p.add_argument("--csv", required=True, metavar="PATH", help="CSV file to write")
    p.add_argument("--plot", metavar="PATH", help="also draw log10 error against order to this "
                                                  "figure (needs matplotlib)")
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
    from ..products import studies
    from ..plumbing import files, figures
    from ..plumbing.errors import InputError
    from ..plumbing.results import jsonable

    from .family import values_in_units

    mu = mass_ratio_of(args, l4=True)
    un = units_of(args)
    amplitudes = [un.from_("length", a) for a in args.amplitudes]
    for order in args.orders:
        if not 1 <= order <= MAX_ORDER:
            raise InputError(f"--orders must be integers from 1 to {MAX_ORDER}, got {order}")
    if len(args.orders) * len(args.amplitudes) > MAX_CASES:
        raise InputError(f"--orders x --amplitudes must be at most {MAX_CASES} cases (time), "
                         f"got {len(args.orders) * len(args.amplitudes)}")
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
