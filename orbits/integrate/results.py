"""Result objects of the propagation functions (synodic frame, nondimensional)."""

from dataclasses import dataclass

import numpy as np

from ..plumbing.results import Result, array_field
from .limits import DEFAULT_ATOL, DEFAULT_RTOL, STATUS_MESSAGES, SUCCESS

@dataclass(frozen=True)
class Propagation(Result):
    """Result of :func:`propagate` or :func:`propagate_stm` (synodic frame, nondimensional).

    Attributes
    ----------
    state : ndarray (4,) or (6,)
        Final state at ``time``.
    time : float
        Final time (the requested duration; negative for backward integration).
    steps, rejected, evaluations : int
        Accepted steps, rejected attempts (0 for Taylor) and field evaluations (DOP853:
        counted as scipy does; Taylor: one series evaluation per step).
    times : ndarray (m,) or None
        The requested sample times, or None.
    trajectory : ndarray (m, 4 or 6) or None
        States at ``times``.
    stm : ndarray (4, 4) or (6, 6) or None
        d state(time) / d state(0) (:func:`propagate_stm` only).
    stm_trajectory : ndarray (m, 4, 4) or (m, 6, 6) or None
        STMs at ``times``.
    status, message, success
        0 (:data:`SUCCESS`), a readable message (it notes a raised rtol), True.  A failed run
        raises instead, so a returned result is a successful one.
    error_estimate : float or None
        Taylor: estimated absolute global error of the final vector (state, and STM if
        integrated), infinity norm: the sum over the steps of the estimated truncation error
        (the next Taylor term), the rounding of the increment and the rounding of the field
        evaluation (``eps |x|``, x centred on L4), plus the rounding of the final state.  The
        linear sum models the linear along-track growth of errors on stable orbits: against
        quadruple precision on L4 orbits (T = 6 to 1400) it is 0.4 to 34 times the true
        error (``python benchmarks/bench_honesty.py``).  It does not model exponential
        growth, so on sensitive arcs (close approaches, unstable orbits over many e-folding
        times) the true error can be larger.  None for DOP853 (no global estimate).
    rtol, atol : float
        The tolerances used (rtol after raising to the method's floor).
    method : str
        ``"taylor"`` or ``"DOP853"``.
    order : int
        Highest Taylor order used (0 for DOP853).
    displacement : ndarray (4,) or (6,)
        ``state`` minus the initial state.  Taylor: formed in the L4-centred coordinates of
        the integration, before ``state`` is rounded to the barycentric frame, so it is
        accurate far below ulp(state) ~ 1e-16 when the orbit nearly closes (use it for
        closures ``|X(T) - X0|``); DOP853: ``state - initial state`` as computed.
    """

    state: np.ndarray
    time: float
    steps: int
    rejected: int
    evaluations: int
    times: np.ndarray | None = None
    trajectory: np.ndarray | None = None
    stm: np.ndarray | None = None
    stm_trajectory: np.ndarray | None = None
    status: int = SUCCESS
    message: str = STATUS_MESSAGES[SUCCESS]
    error_estimate: float | None = None
    rtol: float = DEFAULT_RTOL
    atol: float = DEFAULT_ATOL
    method: str = "taylor"
    order: int = 0
    displacement: np.ndarray | None = None

    @property
    def success(self):
        return self.status == SUCCESS


@dataclass(frozen=True)
class BatchPropagation(Result):
    """Result of :func:`propagate_batch`: row k belongs to initial state k.

    Attributes
    ----------
    states : ndarray (n, 4 or 6)
        Final states; for a failed row the last state reached.
    final_times : ndarray (n,)
        Times reached (the durations when successful).  Not to be confused with
        :attr:`Propagation.times`, the requested sample times of a single run.
    steps, rejected, evaluations : ndarray (n,) int64
        Step and evaluation counts per state.
    status : ndarray (n,) int64
        0 (:data:`SUCCESS`) or a failure code, see :data:`STATUS_MESSAGES`.
    stms : ndarray (n, 4, 4) or (n, 6, 6) or None
        State transition matrices (with ``stm=True`` only).
    error_estimates : ndarray (n,) or None
        Per-row error estimates as in :attr:`Propagation.error_estimate` (Taylor only).
    rtol, atol, method
        As in :class:`Propagation`.
    """

    states: np.ndarray
    final_times: np.ndarray
    steps: np.ndarray = array_field(np.int64)
    rejected: np.ndarray = array_field(np.int64)
    evaluations: np.ndarray = array_field(np.int64)
    status: np.ndarray = array_field(np.int64)
    stms: np.ndarray | None = None
    error_estimates: np.ndarray | None = None
    rtol: float = DEFAULT_RTOL
    atol: float = DEFAULT_ATOL
    method: str = "taylor"

    @property
    def ok(self):
        """True when every state was propagated successfully."""
        return bool(np.all(self.status == SUCCESS))

    @property
    def failed(self):
        """Indices of the states whose propagation failed."""
        return np.flatnonzero(self.status != SUCCESS)

    def message(self, index):
        """Readable status of state ``index``."""
        return STATUS_MESSAGES[int(self.status[index])]


@dataclass(frozen=True)
class Crossings(Result):
    """Result of :func:`propagate_to_event`: the crossings of ``state[component] = value``.

    Attributes
    ----------
    times : ndarray (count,)
        Crossing times (roots of the Taylor step polynomials).
    states : ndarray (count, 4 or 6)
        States at the crossings.
    stms : ndarray (count, n, n) or None
        STMs at the crossings (``stm=True``).
    time, state, stm
        The last crossing (where the integration stopped).
    steps : int
        Taylor steps taken.
    error_estimate, rtol, atol, order
        As in :class:`Propagation`.
    component, value, direction
        The event as given (component as its index).
    """

    times: np.ndarray
    states: np.ndarray
    stms: np.ndarray | None
    time: float
    state: np.ndarray
    stm: np.ndarray | None
    steps: int
    error_estimate: float
    rtol: float
    atol: float
    order: int
    component: int
    value: float
    direction: int


def _propagation(fields):
    """A :class:`Propagation` from the dict of its fields, without the dataclass's generated
    ``__init__`` (several microseconds for 17 fields, a visible part of a short run; keywords
    would cost half a microsecond more); every field must be given."""
    obj = object.__new__(Propagation)
    obj.__dict__.update(fields)
    return obj
