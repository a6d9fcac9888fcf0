"""Order-convergence studies of the L4 tori (order x amplitudes -> invariance error).

:func:`torus_convergence_sweep` builds the multi-mode series (:func:`orbits.series.torus.
build_torus_model`) once per (mass ratio, order) for a set of master modes, evaluates the
torus of every amplitude vector and measures it by integration: the invariance error of the
torus over one longest period on the verdict's grid of angles
(:func:`orbits.series.torus_verdict.invariance_error`: the grid points integrated by the
Taylor integrator against the series at the advanced angles, relative to the torus' size) and,
with ``periods``, the frequency analysis of the full verdict
(:func:`orbits.series.torus_verdict.verify_torus`, NAFF over ``periods`` longest periods).
One row per case in a numpy structured array (:data:`ROW_DTYPE`), one schema for every master
set (an amplitude and a frequency column per mode, NaN for a mode that is not a master), so
the sweeps of several master sets concatenate.

The sweep machinery is that of :func:`orbits.products.studies.convergence_sweep`: any
``concurrent.futures.Executor`` (None: serially; :func:`orbits.products.studies.process_pool`;
a dask ``Client.get_executor()``), ``progress(done, total)``, rows in case order whatever the
executor, and failures as rows: a model that cannot be built (a resonance of the modes), a
torus the series refuses (predicted error above 1: past the series' reach) or an integration
that fails gives ``status`` 'failed', the stage and the reason in ``message`` and NaN in what
was not reached; the sweep goes on.  Bad input raises
:class:`orbits.plumbing.errors.InputError` before any work.

Status is the verdict's rule (:func:`orbits.series.torus_verdict.status_of`, the thresholds of
the series orbits): 'ok' up to 1e-4, 'poor' up to 1, 'failed' above, judged on the invariance
error, and with ``periods`` also on the largest relative NAFF frequency error (the
:attr:`~orbits.series.torus_verdict.TorusVerdict.figure` of the verdict).

Scaling.  The series is exact to total degree N in the amplitudes, so at fixed direction of
the amplitude vector the miss of the torus is O(eps^(N+1)) and, relative to the torus' size
O(eps), the invariance error is O(eps^N) until it meets the double-precision floor (a few
1e-14 over one long period).
"""

import math
import time
import warnings

import numpy as np

from ..integrate.limits import VERIFY_ATOL, VERIFY_RTOL
from ..model import cr3bp
from ..plumbing import checks, files
from ..plumbing.errors import InputError, NumericalFailure, SeriesWarning
from ..plumbing.results import csv_text
from ..series.torus import build_torus_model
from ..series.torus_relations import MODE_NAMES, MasterSet, check_modes, max_order
from ..series.torus_verdict import GRID, check_grid, invariance_error, status_of, verify_torus
from .studies import _as_list, check_executor, read_rows, run_cases, timed_build

#: Columns of a torus sweep row.  Synodic barycentric frame, nondimensional; times in seconds
#: for ``*_time`` except ``integration_time``.
#:
#: mass_ratio, modes (the master modes, comma-separated, in the order of the model), order,
#: amplitude_<mode> (eps_j, the first-harmonic amplitude of the mode's angle: xi for long and
#: short, z for vertical; NaN when the mode is not a master), frequency_<mode> (omega_j(eps)
#: of the series, synodic angular frequency; NaN likewise), longest_period (2 pi / min omega),
#: jacobi_constant (of the torus' state at the angles 0), defect (the torus' own predicted
#: error figure, :meth:`orbits.series.torus.TorusModel.defect`), invariance_error and
#: invariance_rms (largest and rms miss over the grid relative to the torus' size),
#: frequency_error (largest relative NAFF frequency error; NaN without ``periods``),
#: integration_time (of the grid, synodic units: one longest period), grid_points,
#: smallest_divisor (relative, of the model: the nearest resonance met), build_time (of the
#: model, shared by its rows), evaluation_time (torus and defect), verification_time
#: (integration and analysis), status ('ok', 'poor', 'failed'), message (why, when failed),
#: warnings ('; '-joined: the model's and the case's).
FIELDS = (
    ("mass_ratio", "f8"), ("modes", "U24"), ("order", "i8"),
    *((f"amplitude_{mode}", "f8") for mode in MODE_NAMES),
    *((f"frequency_{mode}", "f8") for mode in MODE_NAMES),
    ("longest_period", "f8"), ("jacobi_constant", "f8"), ("defect", "f8"),
    ("invariance_error", "f8"), ("invariance_rms", "f8"), ("frequency_error", "f8"),
    ("integration_time", "f8"), ("grid_points", "i8"), ("smallest_divisor", "f8"),
    ("build_time", "f8"), ("evaluation_time", "f8"), ("verification_time", "f8"),
    ("status", "U6"), ("message", "O"), ("warnings", "O"),
)
#: dtype of the rows returned by :func:`torus_convergence_sweep` (message, warnings: str).
ROW_DTYPE = np.dtype(list(FIELDS))
COLUMNS = ROW_DTYPE.names
_TEXT = {"modes", "status", "message", "warnings"}
#: Most periods of the frequency analysis of a case (the verdict's bound is in samples; a
#: sweep runs it for every case).
MAX_PERIODS = 10_000


def check_amplitude_vectors(amplitudes, modes):
    """The amplitude cases as a list of arrays (m,), or InputError.

    Each case is a number eps > 0 (the same amplitude for every mode) or a vector of m
    numbers >= 0, not all 0, one per mode in the order of ``modes``.  A single number is one
    case; a sequence lists the cases, so a vector case sits inside it (``[[0.01, 0.02]]``,
    or the rows of a 2-d array).
    """
    m = len(modes)
    scalar = (int, float, np.number)
    if isinstance(amplitudes, scalar):
        items = [amplitudes]
    else:
        try:
            items = list(amplitudes)
        except TypeError:
            raise InputError(f"amplitudes must be a number or a sequence of cases, got "
                             f"{amplitudes!r}") from None
    if not items:
        raise InputError("amplitudes needs at least one value")
    cases = []
    for item in items:
        if isinstance(item, scalar):
            eps = checks.check_positive("amplitudes", item)
            cases.append(np.full(m, eps))
            continue
        try:
            values = [float(v) for v in item]
        except (TypeError, ValueError):
            raise InputError(f"amplitudes must be numbers > 0 or vectors of {m} numbers >= 0 "
                             f"(one per mode of {','.join(modes)}), got {item!r}") from None
        if len(values) != m:
            raise InputError(f"amplitudes vectors need {m} numbers, one per mode of "
                             f"{','.join(modes)}, got {len(values)} in {item!r}")
        vector = np.array([checks.check_number("amplitudes", v, low=0.0) for v in values])
        if not np.any(vector > 0.0):
            raise InputError(f"amplitudes vectors must not be all 0 (the torus is then L4 "
                             f"itself), got {item!r}")
        cases.append(vector)
    return cases


def check_torus_orders(orders, modes):
    """Orders as a list of ints in 1..max_order(modes), or InputError."""
    top = max_order(MasterSet.of(modes))
    values = _as_list("orders", orders, (int, np.integer))
    return [checks.check_integer("orders", order, low=1, high=top) for order in values]


def _empty_row():
    return dict(**{f"frequency_{mode}": math.nan for mode in MODE_NAMES},
                longest_period=math.nan, jacobi_constant=math.nan, defect=math.nan,
                invariance_error=math.nan, invariance_rms=math.nan, frequency_error=math.nan,
                integration_time=math.nan, grid_points=0, evaluation_time=math.nan,
                verification_time=math.nan, status="ok", message="", warnings="")


def _run_torus_case(model, eps, grid, periods, rtol, atol):
    """One case: the torus of ``eps`` and its invariance error (runs on a worker)."""
    row = _empty_row()
    start = time.perf_counter()
    notes = list(model.warnings)
    try:
        with warnings.catch_warnings():  # a row keeps its warnings in its own column
            warnings.simplefilter("ignore", SeriesWarning)
            w = model.frequencies(eps)
            row.update({f"frequency_{mode}": float(f) for mode, f in zip(model.modes, w)})
            torus = model.torus(eps)
    except (NumericalFailure, InputError) as exc:
        # a refused torus says its predicted error (NumericalFailure.reached)
        row.update(defect=getattr(exc, "reached", {}).get("defect", math.nan))
        row.update(evaluation_time=time.perf_counter() - start, status="failed",
                   message=f"series: {exc}", warnings="; ".join(notes))
        return row
    notes = list(torus.warnings)
    t = float(np.max(torus.periods))
    count = check_grid(grid, len(model.modes))
    row.update(evaluation_time=time.perf_counter() - start, longest_period=t,
               jacobi_constant=torus.jacobi_constant, defect=torus.defect,
               integration_time=t, grid_points=count ** len(model.modes))
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SeriesWarning)
            if periods is None:
                inv_max, inv_rms = invariance_error(model, eps, t, count, rtol, atol)
                status = status_of(inv_max)
                message = ("" if status != "failed" else
                           f"verification: invariance error {inv_max:.3g} above 1"
                           if math.isfinite(inv_max) else
                           "verification: the integration of a grid point failed")
            else:
                verdict = verify_torus(model, eps, t, count, periods, rtol=rtol, atol=atol)
                inv_max, inv_rms = verdict.invariance_error, verdict.invariance_rms
                errors = verdict.frequency_errors[np.isfinite(verdict.frequency_errors)]
                row["frequency_error"] = float(np.max(errors)) if len(errors) else math.nan
                status = verdict.status
                message = "" if status != "failed" else f"verification: {verdict.message}"
                notes = list(verdict.warnings)
    except (NumericalFailure, InputError) as exc:
        inv_max = inv_rms = math.nan
        status, message = "failed", f"verification: {exc}"
    row.update(invariance_error=inv_max if math.isfinite(inv_max) else math.nan,
               invariance_rms=inv_rms if math.isfinite(inv_rms) else math.nan,
               status=status, message=message, warnings="; ".join(dict.fromkeys(notes)),
               verification_time=time.perf_counter() - start)
    return row


def torus_convergence_sweep(mass_ratio, modes, orders, amplitudes, periods=None, grid=None,
                            executor=None, rtol=VERIFY_RTOL, atol=VERIFY_ATOL, progress=None):
    """Build the torus series of ``modes`` per order and measure every amplitude case.

    Parameters
    ----------
    mass_ratio : float or sequence of float
        0 < mu < Routh's value 0.0385209 (L4 linearly stable).
    modes : sequence of str, or str
        The master modes, a subset of 'long', 'short', 'vertical' without repeats (also one
        string "long,short").
    orders : int or sequence of int
        1 <= N <= :func:`orbits.series.torus_relations.max_order` of the modes (20 for
        long,short, 11 for all three).
    amplitudes : float, or sequence of floats and of vectors
        The cases: a number eps > 0 is the same amplitude for every mode; a vector gives one
        eps_j >= 0 per mode, not all 0 (nondimensional length).
    periods : float, optional
        Also run the frequency analysis of the verdict over this many longest periods (0 <
        periods <= 10,000) and judge the status on it too; default: the invariance error
        alone.
    grid : int, optional
        Angles per mode of the invariance grid (default the verdict's,
        :data:`orbits.series.torus_verdict.GRID`: 16 per mode for two modes, 6 for three).
    executor : concurrent.futures.Executor, optional
        Where the cases run (see :mod:`orbits.products.studies`).
    rtol, atol : float
        Integrator tolerances, each in (0, 1).
    progress : callable, optional
        ``progress(done, total)`` after each finished case (in this process).

    Returns
    -------
    ndarray of :data:`ROW_DTYPE`
        One row per case, ordered by mass ratio, order, amplitude case as given.

    Raises
    ------
    InputError
        Bad parameters (before any work).

    Examples
    --------
    >>> rows = torus_convergence_sweep(0.012150585609624, "long,short", [3, 5], [0.01])
    >>> bool(rows["invariance_error"][1] < rows["invariance_error"][0] / 100)
    True
    """
    mus = [cr3bp.check_mass_ratio(mu, l4=True)
           for mu in _as_list("mass_ratio", mass_ratio, (int, float, np.number))]
    modes = check_modes(modes)
    orders = check_torus_orders(orders, modes)
    cases = check_amplitude_vectors(amplitudes, modes)
    if periods is not None:
        periods = checks.check_number("periods", periods, low=0.0, high=MAX_PERIODS,
                                      low_open=True)
    check_grid(grid, len(modes))
    rtol, atol = checks.check_tolerance("rtol", rtol), checks.check_tolerance("atol", atol)
    check_executor(executor)

    rows = np.zeros(len(mus) * len(orders) * len(cases), dtype=ROW_DTYPE)
    pending, done, k = [], 0, 0
    for mu in mus:
        for order in orders:
            model, failure, build_time = timed_build(_quiet_build, mu, modes, order)
            for eps in cases:
                row = rows[k]
                row["mass_ratio"], row["modes"], row["order"] = mu, ",".join(modes), order
                for mode in MODE_NAMES:
                    row[f"amplitude_{mode}"] = (eps[modes.index(mode)] if mode in modes
                                                else math.nan)
                row["build_time"] = build_time
                if model is None:
                    failed = _empty_row()
                    failed.update(smallest_divisor=math.nan, status="failed",
                                  message=f"build: {failure}")
                    for name, value in failed.items():
                        row[name] = value
                    done += 1
                else:
                    divisor = model.smallest_divisor
                    row["smallest_divisor"] = math.nan if divisor is None else divisor.relative
                    pending.append((k, (model, eps, grid, periods, rtol, atol)))
                k += 1
    return run_cases(rows, pending, _run_torus_case, executor, progress, done)


def _quiet_build(mu, modes, order):
    with warnings.catch_warnings():  # the model's warnings go to its rows' column
        warnings.simplefilter("ignore", SeriesWarning)
        return build_torus_model(mu, modes, order)


# ---------------------------------------------------------------------------------------------
# CSV and plot


def torus_convergence_csv_text(rows, command=None, parameters=None):
    """The CSV text of torus sweep rows: ``#`` provenance lines, the column line, one line per
    row (floats by ``repr``, 'nan' where missing; text quoted by :mod:`csv` where needed)."""
    rows = np.asarray(rows)
    if rows.dtype.names != COLUMNS:
        raise InputError("rows must be a structured array of "
                         "orbits.products.torus_studies.ROW_DTYPE")
    header = files.provenance_header(
        "order-convergence study of the L4 tori (orbits.products.torus_studies)",
        command if command is not None else
        "orbits.products.torus_studies.torus_convergence_sweep", parameters or {},
        ["frame: synodic barycentric, nondimensional (times in seconds for *_time, synodic "
         "units for integration_time and longest_period)",
         "amplitude_<mode> = eps_j, first-harmonic amplitude of the mode's angle (xi for long "
         "and short, z for vertical; nan: not a master); frequency_<mode> = omega_j(eps) of "
         "the series",
         "invariance_error = max_k |Phi_t(X(theta_k)) - X(theta_k + omega t)| / rms_k "
         "|X(theta_k) - X_L4| over the grid of angles, t = one longest period (invariance_rms "
         "the rms miss); defect = the torus' own predicted error figure; frequency_error = "
         "largest relative NAFF frequency error (nan without the frequency analysis); status "
         "ok|poor (above 1e-4)|failed (above 1, or refused, with the reason in message)"])
    return csv_text(header, COLUMNS, (row.tolist() for row in rows))


def write_torus_convergence_csv(rows, path, command=None, parameters=None):
    """Write torus sweep rows to CSV atomically; returns the path."""
    return files.atomic_write_text(path, torus_convergence_csv_text(rows, command, parameters))


def read_torus_convergence_csv(path):
    """Read a CSV written by :func:`write_torus_convergence_csv` into a :data:`ROW_DTYPE`
    array."""
    return read_rows(path, ROW_DTYPE, _TEXT, "a torus convergence table")


def amplitude_label(row):
    """``'eps = (0.01, 0.01)'`` of a row's master amplitudes, in the order of its modes."""
    modes = str(row["modes"]).split(",")
    return "eps = (" + ", ".join(f"{float(row[f'amplitude_{m}']):g}" for m in modes) + ")"


def plot_torus_convergence(rows, ax=None):
    """Draw a torus study: log10 invariance error against order, one line per (mass ratio,
    modes, amplitude vector), the predicted error figure (defect) dashed in the same colour;
    failed cases are left out of their line.

    Parameters
    ----------
    rows : ndarray of :data:`ROW_DTYPE`
    ax : matplotlib Axes, optional
        A new figure (Agg canvas, no pyplot) when None.

    Returns
    -------
    matplotlib Axes
    """
    from ..plumbing.figures import new_axes

    rows = np.asarray(rows)
    if rows.dtype.names != COLUMNS or not len(rows):
        raise InputError("rows must be a non-empty structured array of "
                         "orbits.products.torus_studies.ROW_DTYPE")
    ax = new_axes(1, figsize=(6.5, 4.8)) if ax is None else ax
    amp_names = [f"amplitude_{m}" for m in MODE_NAMES]
    keys = list(dict.fromkeys(
        (float(r["mass_ratio"]), str(r["modes"]),
         tuple(np.nan_to_num(np.array([r[n] for n in amp_names], dtype=float), nan=-1.0)))
        for r in rows))
    several = len({key[:2] for key in keys}) > 1
    for mu, modes, amps in keys:
        sel = rows[(rows["mass_ratio"] == mu) & (rows["modes"] == modes)]
        sel = sel[np.all(np.nan_to_num(np.array([sel[n] for n in amp_names], dtype=float).T,
                                       nan=-1.0) == np.array(amps), axis=1)]
        sel = sel[np.argsort(sel["order"], kind="stable")]
        tag = amplitude_label(sel[0]) + (f", {modes}, mu = {mu:.6g}" if several else "")
        color = None
        for name, style, label in (("invariance_error", "o-", tag), ("defect", "--", None)):
            err = np.abs(sel[name])
            err = np.where(err == 0.0, 1e-17, err)  # an exact zero at the floor, not -inf
            ok = np.isfinite(err)
            (line,) = ax.plot(sel["order"][ok], np.log10(err[ok]), style, ms=4, label=label,
                              color=color, alpha=1.0 if label else 0.6)
            color = line.get_color()
    ax.set_xlabel("series order N")
    ax.set_ylabel("log10 invariance error over one longest period")
    title = rows["modes"][0] if not several else "several master sets"
    ax.set_title(f"torus convergence: {title} (dashed: predicted)", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax


__all__ = ["COLUMNS", "GRID", "ROW_DTYPE", "check_amplitude_vectors", "check_torus_orders",
           "plot_torus_convergence", "read_torus_convergence_csv", "torus_convergence_csv_text",
           "torus_convergence_sweep", "write_torus_convergence_csv"]


def torus_data_text(mass_ratio, params, command, system, executor=None):
    """CSV text of the torus convergence data product (``orbits data``): the planar set of
    ``params`` (``torus_modes``, ``torus_orders``, ``torus_amplitudes``) then the spatial set
    (``torus_spatial_*``), every amplitude applied to every mode, the frequency analysis over
    ``torus_periods`` longest periods, in one table."""
    sets = (("torus_modes", "torus_orders", "torus_amplitudes"),
            ("torus_spatial_modes", "torus_spatial_orders", "torus_spatial_amplitudes"))
    rows = np.concatenate([
        torus_convergence_sweep(mass_ratio, params[modes], params[orders], params[amps],
                                periods=params["torus_periods"], executor=executor)
        for modes, orders, amps in sets])
    parameters = dict(system=system, mass_ratio=mass_ratio)
    for modes, orders, amps in sets:
        name = ",".join(params[modes])
        parameters[f"orders[{name}]"] = "|".join(map(str, params[orders]))
        parameters[f"amplitudes[{name}]"] = "|".join(map(repr, params[amps]))
    parameters.update(amplitude_vectors="each amplitude applied to every mode",
                      periods=params["torus_periods"], grid="default")
    return torus_convergence_csv_text(rows, command, parameters)
