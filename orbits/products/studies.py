"""Order-convergence studies of the L4 series on any ``concurrent.futures.Executor``.

:func:`convergence_sweep` evaluates the Lindstedt-Poincare series of :mod:`orbits.series.models`
(every family) for every (mass ratio, family, order, amplitude) case and
measures it with the numba integrator (:func:`orbits.periodic.verify_orbit`): the relative closure
of the series orbit over its own period and, with ``correct=True``, its period and state errors
against the true periodic orbit at the same Jacobi constant.  The result is one row per case in a
numpy structured array (:data:`ROW_DTYPE`), so sweeps over several mass ratios concatenate or run
in one call.

Where the work runs
-------------------
The series model is built once per (mass ratio, family, order) in the calling process (cheap
beside the verification); the cases ``(model, amplitude)`` are then submitted to the executor,
so the model is pickled to the workers rather than rebuilt per amplitude.  Any executor works:

* ``executor=None``: serially in the calling process;
* :func:`process_pool` (``orbits convergence --workers N``): a local process pool with the
  "spawn" start method -- numba's OpenMP threading layer is not fork-safe;
* a dask.distributed cluster, when one machine is not enough::

      from dask.distributed import Client
      with Client("scheduler-address:8786") as client:
          rows = convergence_sweep(mu, "long", orders, amplitudes, correct=True,
                                   executor=client.get_executor())

  The workers need ``l4orbits`` installed (the same version as the caller).

Results do not depend on the executor: every case is a deterministic function of (model,
amplitude), and rows come back in case order, not completion order.  The machinery
(:func:`run_cases`, :func:`timed_build`, :func:`check_executor`, :func:`read_rows`) is shared
with the torus study, :mod:`orbits.products.torus_studies`.

Failures
--------
A case that fails numerically -- an amplitude far past the series' radius of convergence
(:meth:`orbits.series.models.SeriesModel.check_amplitude`), an integration or correction failure,
a model that cannot be built (internal resonance), a series state the verification refuses (an
amplitude so small that the state is L4 itself) -- becomes a row with ``status`` 'failed', the
stage and the message in ``message`` and NaN in what was not reached; the sweep goes on.  Warnings
(amplitude past the estimated radius, small divisors) are kept in ``warnings``.  Bad input to
the sweep itself raises :class:`orbits.plumbing.errors.InputError` before any work starts.
"""

import concurrent.futures
import math
import multiprocessing
import os
import signal
import threading
import time
import warnings

import numpy as np

from ..model import cr3bp
from ..continuation.families import family_kind
from ..plumbing import checks, files
from ..plumbing.errors import InputError, NumericalFailure, SeriesWarning
from ..plumbing.results import csv_text, read_csv
from ..integrate.limits import VERIFY_ATOL, VERIFY_RTOL
from ..periodic import check_correction_tolerances, verify_orbit
from ..series.models import build_model
from ..series.verdict import DEFECT_WARNING

#: Columns of a sweep row.  Times in seconds, frame synodic barycentric, nondimensional units.
#:
#: mass_ratio, family, master, order, amplitude (eps, first-harmonic amplitude of the master
#: coordinate), radius_of_convergence (estimate in eps), frequency and period of the series
#: orbit (synodic units), jacobi_constant of its state, defect (the orbit's own predicted
#: closure error, :meth:`orbits.series.models.SeriesModel.defect`), closure_error
#: ``|X(T) - X0| / |X0 - X_L4|`` measured by integration, period_error
#: ``(T_series - T_true) / T_true`` and state_error ``|X_series - X_true| / |X_true - X_L4|``
#: against the true orbit at the same Jacobi constant (NaN without ``correct``), true_period,
#: build_time of the model (shared by its rows), evaluation_time of the series orbit,
#: verification_time of integration and correction, status ('ok'; 'poor' when the predicted
#: closure error is above :data:`orbits.series.verdict.DEFECT_WARNING`, so the orbit carries a
#: warning; 'failed'), message (the failure), warnings ('; '-joined).
FIELDS = (
    ("mass_ratio", "f8"), ("family", "U8"), ("master", "U10"), ("order", "i8"),
    ("amplitude", "f8"), ("radius_of_convergence", "f8"), ("frequency", "f8"), ("period", "f8"),
    ("jacobi_constant", "f8"), ("defect", "f8"), ("closure_error", "f8"), ("period_error", "f8"),
    ("state_error", "f8"), ("true_period", "f8"), ("build_time", "f8"),
    ("evaluation_time", "f8"), ("verification_time", "f8"), ("status", "U6"),
    ("message", "O"), ("warnings", "O"),
)
#: dtype of the rows returned by :func:`convergence_sweep` (message, warnings: Python str).
ROW_DTYPE = np.dtype(list(FIELDS))
COLUMNS = tuple(name for name, _ in FIELDS)
_TEXT = {"family", "master", "status", "message", "warnings"}


def _die_with_parent(parent):
    """Worker initialiser: end this worker when the parent process dies, even by SIGKILL (a
    killed parent cannot shut its pool down, and spawned workers would live on), and leave
    Ctrl-C to the parent (a terminal sends SIGINT to the whole process group: each worker
    would print its own KeyboardInterrupt traceback)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})  # blocked at the spawn
    try:  # Linux: the kernel sends SIGKILL to this process when its parent thread exits
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)

    def watch():  # portable fallback: the parent is gone when we are re-parented
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


class _Future(concurrent.futures.Future):
    """A case of :class:`_Pool`.  When a worker dies (a signal to the whole process group),
    CPython 3.11's manager thread marks every case it still lists as failed, cases that the
    caller has cancelled meanwhile too, and ``set_exception`` on a cancelled future raises
    ``InvalidStateError`` in that thread, whose traceback lands on stderr.  As in CPython
    3.12's ``terminate_broken``, a cancelled case stays cancelled instead."""

    def set_exception(self, exception):
        try:
            super().set_exception(exception)
        except concurrent.futures.InvalidStateError:
            if not self.cancelled():
                raise


class _Pool(concurrent.futures.ProcessPoolExecutor):
    """The executor of :func:`process_pool`: workers start with SIGINT blocked (so that Ctrl-C
    during their start-up, before the initialiser runs, prints nothing in them), its cases are
    :class:`_Future`, and leaving the ``with`` block by an exception (Ctrl-C included) cancels
    the queued cases and ends the workers instead of waiting for the whole sweep."""

    def submit(self, fn, /, *args, **kwargs):
        future = super().submit(fn, *args, **kwargs)
        # only this thread cancels (shutdown, or map's clean-up): the class is in place first
        future.__class__ = _Future
        return future

    def _spawn_process(self):  # the hook of ProcessPoolExecutor that starts one worker
        # the signal mask is inherited through fork and exec: the worker unblocks SIGINT in
        # its initialiser, after ignoring it
        blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            super()._spawn_process()
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, blocked)

    def __exit__(self, kind, value, traceback):
        if kind is not None:
            workers = list((self._processes or {}).values())  # shutdown forgets them
            self.shutdown(wait=False, cancel_futures=True)
            for process in workers:
                process.terminate()  # the running cases are lost with the run
        return super().__exit__(kind, value, traceback)


def process_pool(workers):
    """A ``ProcessPoolExecutor`` of ``workers`` processes started with "spawn" (numba's OpenMP
    threading layer is not fork-safe) that die with the calling process and leave Ctrl-C to
    it.  Use it as a context manager: an exception or Ctrl-C in the block cancels the cases
    not yet run and ends the workers."""
    return _Pool(
        max_workers=checks.check_integer("workers", workers, low=1, high=os.cpu_count() * 4),
        mp_context=multiprocessing.get_context("spawn"), initializer=_die_with_parent,
        initargs=(os.getpid(),))


def _as_list(name, value, kinds):
    items = [value] if isinstance(value, kinds) else list(np.atleast_1d(np.asarray(value, object)))
    if not items:
        raise InputError(f"{name} needs at least one value")
    return items


def _check_orders(orders):
    return [checks.check_integer("orders", order, low=1)
            for order in _as_list("orders", orders, (int, np.integer))]


def _check_amplitudes(amplitudes):
    return [checks.check_positive("amplitudes", amp)
            for amp in _as_list("amplitudes", amplitudes, (int, float, np.number))]


def _empty_row():
    """What a case fills in, NaN until reached."""
    return dict(frequency=math.nan, period=math.nan, jacobi_constant=math.nan,
                defect=math.nan, closure_error=math.nan, period_error=math.nan,
                state_error=math.nan, true_period=math.nan, evaluation_time=math.nan, verification_time=math.nan,
                status="ok", message="", warnings="")


def _run_case(model, amplitude, correct, rtol, atol):
    """One case: series orbit at ``amplitude`` and its verification (runs on a worker)."""
    row = _empty_row()
    start = time.perf_counter()
    # the sweep's parameters were checked before any work: an InputError here belongs to this
    # case alone (e.g. a series state too close to L4 to measure) and fails only its row
    try:
        with warnings.catch_warnings():  # a row keeps its warnings in its own column
            warnings.simplefilter("ignore", SeriesWarning)
            orbit = model.orbit(amplitude)
    except (NumericalFailure, InputError) as exc:
        row.update(evaluation_time=time.perf_counter() - start, status="failed",
                   message=f"series: {exc}")
        return row
    row.update(evaluation_time=time.perf_counter() - start, frequency=orbit.frequency,
               period=orbit.period, jacobi_constant=orbit.jacobi_constant, defect=orbit.defect,
               warnings="; ".join(orbit.warnings),
               status="poor" if orbit.defect > DEFECT_WARNING else "ok")
    start = time.perf_counter()
    try:
        check = verify_orbit(orbit.state, orbit.period, model.mass_ratio, correct=correct,
                             rtol=rtol, atol=atol)
        row["closure_error"] = check.closure_error
        if correct:
            row.update(period_error=check.period_error, state_error=check.state_error,
                       true_period=check.true_orbit.period)
    except (NumericalFailure, InputError) as exc:
        stage = "correction" if correct else "integration"
        if correct:  # keep the closure when only the correction failed
            try:
                row["closure_error"] = verify_orbit(orbit.state, orbit.period, model.mass_ratio,
                                                    rtol=rtol, atol=atol).closure_error
            except (NumericalFailure, InputError):
                stage = "integration"
        row.update(status="failed", message=f"{stage}: {exc}")
    row["verification_time"] = time.perf_counter() - start
    return row


def convergence_sweep(mass_ratio, family, orders, amplitudes, correct=False, executor=None,
                      master="tangential", rtol=VERIFY_RTOL, atol=VERIFY_ATOL,
                      progress=None):
    """Run every (mass ratio, family, order, amplitude) case of the series and measure it.

    Parameters
    ----------
    mass_ratio : float or sequence of float
        0 < mu < Routh's value 0.0385209 (L4 linearly stable).
    family : {'long', 'short', 'vertical'} or sequence of them
    orders : int or sequence of int
        Series orders N >= 1 (relations and reduced equation to degree N, series to eps^N).
    amplitudes : float or sequence of float
        eps > 0, first-harmonic amplitude of the master coordinate (nondimensional length).
    correct : bool
        Also correct each series orbit into the true orbit at the same Jacobi constant and
        record ``period_error``, ``state_error`` and ``true_period`` (otherwise NaN).
    executor : concurrent.futures.Executor, optional
        Where the cases run (see the module docs): None for serially in this process,
        :func:`process_pool` for local processes, ``Client.get_executor()`` for dask.
    master : {'tangential', 'radial'}
        Master axis of the series (see :func:`orbits.series.models.build_model`).
    rtol, atol : float
        Integrator tolerances of the verification, each in (0, 1); with ``correct`` in
        (0, 1e-8] (:func:`orbits.periodic.check_correction_tolerances`).
    progress : callable, optional
        Called as ``progress(done, total)`` after each finished case (in this process).

    Returns
    -------
    ndarray of :data:`ROW_DTYPE`
        One row per case, ordered by mass ratio, family, order, amplitude as given.  Failed
        cases have ``status`` 'failed', the reason in ``message`` and NaN where nothing was
        reached.

    Raises
    ------
    InputError
        Bad parameters (before any work).

    Examples
    --------
    >>> rows = convergence_sweep(0.012150585609624, "short", [1, 3, 5], [0.01, 0.05])
    >>> rows["closure_error"].reshape(3, 2)[:, 0] < [1e-1, 1e-5, 1e-8]
    array([ True,  True,  True])
    """
    mus = [cr3bp.check_mass_ratio(mu, l4=True)
           for mu in _as_list("mass_ratio", mass_ratio, (int, float, np.number))]
    families = _as_list("family", family, str)
    for fam in families:
        family_kind(fam, series=True)
    cr3bp.check_master(master)
    orders = _check_orders(orders)
    amps = _check_amplitudes(amplitudes)
    correct = checks.check_flag("correct", correct)
    if correct:
        rtol, atol = check_correction_tolerances(rtol, atol)
    else:
        rtol, atol = checks.check_tolerance("rtol", rtol), checks.check_tolerance("atol", atol)
    check_executor(executor)

    rows = np.zeros(len(mus) * len(families) * len(orders) * len(amps), dtype=ROW_DTYPE)
    done = 0
    pending = []  # (row index, model, amplitude)
    k = 0
    for mu in mus:
        for fam in families:
            for order in orders:
                model, failure, build_time = timed_build(build_model, mu, fam, order, master)
                for amp in amps:
                    row = rows[k]
                    row["mass_ratio"], row["family"], row["master"] = mu, fam, master
                    row["order"], row["amplitude"], row["build_time"] = order, amp, build_time
                    if model is None:
                        _fill(row, _failed_build(failure))
                        done += 1
                    else:
                        row["radius_of_convergence"] = model.radius_of_convergence
                        pending.append((k, (model, amp, correct, rtol, atol)))
                    k += 1
    return run_cases(rows, pending, _run_case, executor, progress, done)


# ---------------------------------------------------------------------------------------------
# the sweep machinery, shared with orbits.products.torus_studies


def check_executor(executor):
    """InputError unless ``executor`` is None or a ``concurrent.futures.Executor``."""
    if executor is not None and not isinstance(executor, concurrent.futures.Executor):
        raise InputError(f"executor must be a concurrent.futures.Executor, got {executor!r}")


def timed_build(build, *args):
    """``(model, None, seconds)`` from ``build(*args)``, or ``(None, failure, seconds)`` when
    it raises :class:`NumericalFailure` (a resonance: the rows of that model fail, the sweep
    goes on)."""
    start = time.perf_counter()
    try:
        model, failure = build(*args), None
    except NumericalFailure as exc:
        model, failure = None, exc
    return model, failure, time.perf_counter() - start


def run_cases(rows, pending, case, executor=None, progress=None, done=0):
    """Fill ``rows[k]`` with the dict ``case(*arguments)`` for every ``(k, arguments)`` of
    ``pending``, serially (``executor`` None) or on the executor, rows in case order whatever
    the completion order.  ``done`` rows are already filled (failed builds); ``progress(done,
    len(rows))`` is called after them and after each case.  An exception (Ctrl-C included)
    cancels the cases not yet started.  Returns ``rows``."""
    total = len(rows)
    if progress and done:
        progress(done, total)
    if executor is None:
        for k, arguments in pending:
            _fill(rows[k], case(*arguments))
            done += 1
            if progress:
                progress(done, total)
        return rows
    futures = {executor.submit(case, *arguments): k for k, arguments in pending}
    try:
        for future in concurrent.futures.as_completed(futures):
            _fill(rows[futures[future]], future.result())
            done += 1
            if progress:
                progress(done, total)
    except BaseException:
        for future in futures:
            future.cancel()
        raise
    return rows


def _failed_build(exc):
    row = _empty_row()
    row.update(radius_of_convergence=math.nan, status="failed", message=f"build: {exc}")
    return row


def _fill(row, values):
    for name, value in values.items():
        row[name] = value


# ---------------------------------------------------------------------------------------------
# CSV


def convergence_csv_text(rows, command=None, parameters=None):
    """The CSV text of sweep rows: ``#`` provenance lines, the column line, one line per row.

    Floats are written with ``repr`` (round-trip exact, 'nan' for missing values); text fields
    are quoted by the ``csv`` module when they hold commas or quotes.
    """
    rows = np.asarray(rows)
    if rows.dtype.names is None or set(rows.dtype.names) != set(COLUMNS):
        raise InputError("rows must be a structured array of orbits.products.studies.ROW_DTYPE")
    header = files.provenance_header(
        "order-convergence study of the L4 series (orbits.products.studies)",
        command if command is not None else "orbits.products.studies.convergence_sweep",
        parameters or {},
        ["frame: synodic barycentric, nondimensional (times in seconds for *_time)",
         "closure_error = |X(T) - X0| / |X0 - X_L4| of the series orbit over its period; "
         "period_error = (T_series - T_true) / T_true and state_error = "
         "|X_series - X_true| / |X_true - X_L4| against the true orbit at the same Jacobi "
         "constant (nan without --correct); defect = the series orbit's own predicted "
         "closure error; status ok|poor (defect above 1e-4: a warned orbit)|failed with the "
         "reason in message"])
    return csv_text(header, COLUMNS, (row.tolist() for row in rows))


def write_convergence_csv(rows, path, command=None, parameters=None):
    """Write sweep rows to CSV atomically (see :func:`convergence_csv_text` for the layout).

    Returns
    -------
    str
        The path written.
    """
    return files.atomic_write_text(path, convergence_csv_text(rows, command, parameters))


def read_convergence_csv(path):
    """Read a CSV written by :func:`write_convergence_csv` back into a :data:`ROW_DTYPE` array."""
    return read_rows(path, ROW_DTYPE, _TEXT, "a convergence table")


def read_rows(path, dtype, text, what):
    """Rows of a CSV written by :func:`orbits.plumbing.results.csv_text` with the columns of
    the structured ``dtype`` (the names in ``text`` kept as str, integer fields as int, the
    others float), or InputError naming ``what`` the file should have been."""
    names, body = read_csv(path)
    if tuple(names) != dtype.names:
        raise InputError(f"{path} is not {what} (columns {names})")
    rows = np.zeros(len(body), dtype=dtype)
    for row, record in zip(rows, body):
        for name, value in zip(names, record):
            kind = dtype[name].kind
            row[name] = value if name in text else (int(value) if kind == "i" else float(value))
    return rows
