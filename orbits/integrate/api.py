"""The propagation functions: validated calls of the kernels of :mod:`orbits.core`.

A single propagation is a :class:`~.propagator.Propagator`'s (kept per settings); a Taylor
one calls the generated stepper (:mod:`orbits.core.single`) and needs no numba; DOP853 and
the batches are numba kernels (:mod:`orbits.core.kernels`), imported on their first use
(:func:`orbits.integrate.arguments.numba_kernels`)."""

import os
from concurrent.futures import ThreadPoolExecutor, wait

import numpy as np

from ..core import single
from ..core.status import INTERRUPTED
from ..plumbing import checks
from ..plumbing.errors import InputError, NumericalFailure
from .limits import (COMPONENTS, DEFAULT_ATOL, DEFAULT_MAX_STEPS, DEFAULT_MIN_RADIUS, DEFAULT_RTOL,
                     SUCCESS)
from .arguments import LANES, field_arguments, lane_arguments, numba_kernels
from .interrupt import batch_flag as _batch_flag, flag as _flag, handle_pending
from .propagator import propagator
from .results import BatchPropagation, Crossings
from .validation import (_IDENTITY, _check_duration, _check_limits, _check_method, _check_mu,
                         _check_tolerances, _failure, _state_values)


def propagate(state, duration, mass_ratio, rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL, times=None,
              max_steps=DEFAULT_MAX_STEPS, min_radius=DEFAULT_MIN_RADIUS, method="taylor"):
    """Propagate a planar or spatial CR3BP state.

    Parameters
    ----------
    state : array_like (4,) or (6,)
        Initial synodic state at t = 0: (x, y, vx, vy) or (x, y, z, vx, vy, vz).
    duration : float
        Final time in synodic units; negative integrates backwards, 0 returns the state.
    mass_ratio : float
        mu in (0, 0.5] (a number, not a string).
    rtol, atol : float
        Tolerances in (0, 1e-3) (default :data:`DEFAULT_RTOL`, :data:`DEFAULT_ATOL`); rtol
        below the method's floor is raised to it (see the module docstring).  Taylor: the
        method integrates in coordinates centred on L4, and rtol is relative to the distance
        from L4 (``|X - X_L4|``, the STM included with ``propagate_stm``), so an atol below
        1e-15 buys accuracy on small orbits (e.g. ``atol=1e-17`` for closures near 1e-15).
    times : array_like (m,), optional
        Sample times between 0 and ``duration``, sorted in the direction of integration;
        sampled on the dense output (Taylor polynomial or DOP853 interpolant), the steps are
        unchanged.
    max_steps : int
        Maximum number of accepted steps.
    min_radius : float
        Stop when closer than this to either primary (0 disables).
    method : {'taylor', 'DOP853'}

    Returns
    -------
    Propagation
        Its ``displacement`` (final minus initial state, formed before the shift back to the
        barycentric frame) resolves closures far below ulp(state).

    Raises
    ------
    InputError
        For an invalid parameter.
    NumericalFailure
        When a guard stops the integration; ``reached`` holds ``status``, ``time``, ``state``,
        ``steps``, ``rejected``, ``evaluations``.
    """
    return propagator(mass_ratio, rtol, atol, max_steps, min_radius, method, False).propagate(
        state, duration, times)


def propagate_stm(state, duration, mass_ratio, rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL, times=None,
                  max_steps=DEFAULT_MAX_STEPS, min_radius=DEFAULT_MIN_RADIUS, method="taylor"):
    """Propagate a state with its state transition matrix (4x4 planar, 6x6 spatial).

    The vector (state, STM row-major) is integrated from ``Phi(0) = I`` with every component in
    the step control, so the steps differ from :func:`propagate`'s.  Parameters, errors and
    result as in :func:`propagate`; the result also has ``stm`` and, with ``times``,
    ``stm_trajectory``.
    """
    return propagator(mass_ratio, rtol, atol, max_steps, min_radius, method, True).propagate(
        state, duration, times)


def _usable_cores():
    """Cores this process may run on (its CPU affinity where the OS reports it)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _run_slices(kernel, workers, arrays, scalars, field):
    """``kernel`` (a batch kernel, GIL released) on the rows of ``arrays``, in ``workers``
    contiguous slices at once, one thread each.  A stopping signal (Ctrl-C) stops every slice
    within a step (:mod:`.interrupt`): its exception is raised once all have returned, and
    the rows a signal whose handler returned cut short are run again."""
    with _batch_flag() as abort:
        _slices(kernel, workers, arrays, scalars, abort, field)
        stats = arrays[3]
        while True:
            cut = np.flatnonzero(stats[:, 0] == INTERRUPTED)
            if not cut.size:
                return
            handle_pending()
            abort[0] = 0
            again = tuple(a[cut] for a in arrays)
            _slices(kernel, min(workers, cut.size), again, scalars, abort, field)
            for a, b in zip(arrays[2:], again[2:]):  # the outputs
                a[cut] = b


def _slices(kernel, workers, arrays, scalars, abort, field):
    n_rows = arrays[0].shape[0]
    ends = [n_rows * i // workers for i in range(workers + 1)]

    def run(a, b):
        y0s, t_ends, y_outs, stats, t_out, err = (x[a:b] for x in arrays)
        kernel(y0s, t_ends, *scalars, y_outs, stats, t_out, err, *field, abort)

    # the first slice in this thread, the others on the pool's (kept: starting threads costs
    # a good part of a small batch)
    futures = [_pool(workers - 1).submit(run, a, b) for a, b in zip(ends[1:-1], ends[2:])]
    try:
        run(ends[0], ends[1])
        for future in futures:
            future.result()
    except BaseException:  # Ctrl-C in the wait: every slice stops at its next step (one whose
        abort[0] = 1       # start the signal interrupted, at its first: the flag stays set)
        wait(futures)
        raise


_POOL = []


def _pool(threads):
    """The batch's thread pool, with at least ``threads`` threads (kept for the process)."""
    if not _POOL or _POOL[0]._max_workers < threads:
        _POOL[:] = [ThreadPoolExecutor(max(threads, _usable_cores() - 1),
                                       thread_name_prefix="orbits-batch")]
    return _POOL[0]


os.register_at_fork(after_in_child=_POOL.clear)  # a child has none of the parent's threads


def propagate_batch(states, duration, mass_ratio, rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL,
                    stm=False, max_steps=DEFAULT_MAX_STEPS, min_radius=DEFAULT_MIN_RADIUS,
                    raise_on_failure=True, method="taylor", workers=None):
    """Propagate many states in parallel (threads over slices of the states).

    Each row is integrated exactly as :func:`propagate` (or :func:`propagate_stm` with
    ``stm=True``) would, so the results equal the single calls, whatever ``workers``.

    Parameters
    ----------
    states : array_like (n, 4) or (n, 6)
        Initial synodic states (all planar or all spatial).
    duration : float or array_like (n,)
        Final time(s) in synodic units; negative integrates backwards.
    mass_ratio, rtol, atol, max_steps, min_radius, method
        As in :func:`propagate`.
    stm : bool
        Also integrate the state transition matrices (result ``stms``).
    raise_on_failure : bool
        True (default): raise :class:`NumericalFailure` if any state failed, with
        ``reached = {"failed": indices, "status": codes, "result": BatchPropagation}``.
        False: return the result and let the caller read ``status`` / ``failed``.
    workers : int, optional
        Threads (>= 1), each integrating one contiguous slice of the rows (the compiled
        kernel releases the GIL).  Default: the number of cores this process may use
        (``os.sched_getaffinity``), at most the number of rows.  A Ctrl-C stops every slice
        within a step and raises KeyboardInterrupt.

    Returns
    -------
    BatchPropagation
        Its ``final_times`` are the times reached per row.
    """
    method = _check_method(method)
    arr = checks.check_finite("states", states)
    if arr.ndim != 2 or arr.shape[1] not in (4, 6):
        raise InputError(f"states must have shape (n, 4) or (n, 6), got {arr.shape}")
    n_rows, n = arr.shape
    mu = _check_mu(mass_ratio)
    if np.ndim(duration) == 0:
        t_ends = np.full(n_rows, checks.check_number("duration", duration))
    else:
        t_ends = checks.check_finite("duration", duration)
        if t_ends.shape != (n_rows,):
            raise InputError(f"duration must be a number or have shape ({n_rows},), got "
                             f"{t_ends.shape}")
    rtol, atol, _ = _check_tolerances(rtol, atol, method)
    max_steps, min_radius = _check_limits(max_steps, min_radius)
    workers = _usable_cores() if workers is None else checks.check_integer("workers", workers,
                                                                          low=1)
    stm = checks.check_flag("stm", stm)
    raise_on_failure = checks.check_flag("raise_on_failure", raise_on_failure)
    width = n + n * n if stm else n
    y0s = np.empty((n_rows, width))
    y0s[:, :n] = arr
    if stm:
        y0s[:, n:] = np.eye(n).ravel()
    y_outs = np.empty((n_rows, width))
    stats = np.zeros((n_rows, 4), dtype=np.int64)
    t_out = np.empty(n_rows)
    err = np.empty(n_rows)
    if n_rows:
        if method == "taylor":  # on SIMD lanes, threads across groups of rows
            kernel, field = numba_kernels().taylor_batch, lane_arguments(mu, width, rtol, atol)
            threads = min(workers, -(-n_rows // LANES))  # a group of lanes each at least
        else:
            kernel = numba_kernels().dop853_batch
            field = field_arguments(mu, width, method, rtol, atol)
            threads = min(workers, n_rows)
        _run_slices(kernel, threads,
                    (y0s, np.ascontiguousarray(t_ends), y_outs, stats, t_out, err),
                    (mu, rtol, atol, max_steps, min_radius), field)
    result = BatchPropagation(
        y_outs[:, :n].copy(), t_out, stats[:, 1].copy(), stats[:, 2].copy(), stats[:, 3].copy(),
        stats[:, 0].copy(), y_outs[:, n:].reshape(n_rows, n, n).copy() if stm else None,
        err if method == "taylor" else None, rtol, atol, method)
    if raise_on_failure and not result.ok:
        bad = result.failed
        first = int(bad[0])
        raise NumericalFailure(
            f"{len(bad)} of {n_rows} propagations failed; first: state {first} at "
            f"t = {t_out[first]:.17g}: {result.message(first)}",
            failed=bad, status=result.status[bad], result=result)
    return result


def _check_component(component, n):
    names = COMPONENTS[n]
    if isinstance(component, str) and component in names:
        return names.index(component)
    if not isinstance(component, (bool, np.bool_)) and isinstance(component, (int, np.integer)) \
            and 0 <= component < n:
        return int(component)
    raise InputError(f"component must be one of {', '.join(names)} or an index 0..{n - 1}, "
                     f"got {component!r}")


def propagate_to_event(state, mass_ratio, component, value, direction=0, max_time=100.0,
                       count=1, stm=False, rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL,
                       max_steps=DEFAULT_MAX_STEPS, min_radius=DEFAULT_MIN_RADIUS):
    """Propagate (Taylor method) to the ``count``-th crossing of ``state[component] = value``.

    Crossings are sign changes of ``state[component] - value`` between the ends of a step,
    located as roots of the step's Taylor polynomial (to a few ulp of the step); the initial
    state is never a crossing.  Use ``component="y", value=y0`` for Poincare sections or a
    symmetry plane, ``count=1`` for half-period shooting.

    Parameters
    ----------
    state : array_like (4,) or (6,)
        Initial synodic state.
    mass_ratio : float
        mu in (0, 0.5].
    component : str or int
        ``"x", "y", ("z",) "vx", "vy", ("vz")`` or its index in the state.
    value : float
        The plane ``state[component] = value``.
    direction : {0, 1, -1}
        +1: only crossings where the component increases with time; -1: decreases; 0: both.
    max_time : float
        Integrate at most to this time (nonzero; negative searches backwards in time).
    count : int
        Stop at this crossing (>= 1); all ``count`` crossings are returned.
    stm : bool
        Also integrate the STM and return it at the crossings.
    rtol, atol, max_steps, min_radius
        As in :func:`propagate`.

    Returns
    -------
    Crossings

    Raises
    ------
    NumericalFailure
        When a guard stops the run, or fewer than ``count`` crossings occur before
        ``max_time`` (``reached`` then holds ``times`` and ``states`` of those found).
    """
    y0 = _state_values(state)
    n = len(y0)
    mu = _check_mu(mass_ratio)
    comp = _check_component(component, n)
    value = checks.check_number("value", value)
    if direction not in (-1, 0, 1) or isinstance(direction, bool):
        raise InputError(f"direction must be -1, 0 or 1, got {direction!r}")
    t_max = _check_duration(max_time, "max_time")
    if t_max == 0.0:
        raise InputError("max_time must be nonzero (negative searches backwards), got 0.0")
    count = checks.check_integer("count", count, low=1)
    rtol, atol, _ = _check_tolerances(rtol, atol, "taylor")
    max_steps, min_radius = _check_limits(max_steps, min_radius)
    stm = checks.check_flag("stm", stm)
    if stm:
        y0 = y0 + _IDENTITY[n]
    width = len(y0)
    ev_t = np.empty(count)
    ev_y = np.empty((count, width))
    abort = _flag()
    while True:
        status, t, steps, err, _, found, order, y_out, _ = single.taylor_run(
            y0, t_max, mu, rtol, atol, max_steps, min_radius,
            field_arguments(mu, width, "taylor", rtol, atol), abort,
            event=(comp, value, int(direction), count, ev_t, ev_y))
        if status != INTERRUPTED:
            break
        handle_pending()
        abort[0] = 0
    if status != SUCCESS:
        raise _failure(status, t, y_out, n, steps, 0, steps, stm)
    if found < count:
        raise NumericalFailure(
            f"only {found} of {count} crossings of {COMPONENTS[n][comp]} = {value:g} before "
            f"max_time = {t_max:g}", status=SUCCESS, time=t, state=y_out[:n].copy(),
            steps=steps, times=ev_t[:found].copy(), states=ev_y[:found, :n].copy())
    stms = ev_y[:, n:].reshape(count, n, n).copy() if stm else None
    return Crossings(ev_t, ev_y[:, :n].copy(), stms, float(ev_t[-1]), ev_y[-1, :n].copy(),
                     None if stms is None else stms[-1], steps, err, rtol, atol, order, comp,
                     value, int(direction))
