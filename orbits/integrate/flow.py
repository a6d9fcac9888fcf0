"""The flow of a model, for the correctors and continuations (inner layer: inputs trusted).

A model of :mod:`orbits.model` (see the protocol in :mod:`orbits.model.problem`) is integrated
by the package's compiled Taylor kernels when they exist for it (the CR3BP, planar or
spatial); any other model by scipy's DOP853 on its ``field`` and, for the state transition
matrix, its ``jacobian`` (the variational equations ``Phi' = J(X) Phi``).  Both return a
:class:`~orbits.integrate.results.Propagation`.
"""

import numpy as np

from ..model.problem import CR3BP
from ..plumbing.errors import NumericalFailure
from .limits import RTOL_FLOOR, STATUS_MESSAGES, SUCCESS, TAYLOR_RTOL_FLOOR
from .results import _propagation


def rtol_floor(model):
    """Smallest relative tolerance the flow of ``model`` honours."""
    return TAYLOR_RTOL_FLOOR if isinstance(model, CR3BP) else RTOL_FLOOR


def flow(model, state, duration, rtol, atol, stm=False, times=None):
    """Integrate ``state`` over ``duration`` under ``model``; with ``stm`` also the STM.

    Parameters
    ----------
    model
        The problem (:class:`~orbits.model.problem.CR3BP` or any model with ``size``,
        ``field`` and ``jacobian``).
    state : ndarray (n,)
    duration, rtol, atol : float
    stm : bool
    times : ndarray, optional
        Sample times between 0 and ``duration``.

    Returns
    -------
    Propagation

    Raises
    ------
    NumericalFailure
        When the integration fails.
    """
    if isinstance(model, CR3BP):
        from . import api

        run = api.propagate_stm if stm else api.propagate
        return run(state, duration, model.mass_ratio, rtol=rtol, atol=atol, times=times)
    return _scipy_flow(model, np.asarray(state, dtype=float), float(duration), rtol, atol, stm,
                       times)


def _scipy_flow(model, x0, duration, rtol, atol, stm, times):
    """scipy's DOP853 on the model's field (and variational equations)."""
    from scipy.integrate import solve_ivp

    n = x0.size
    if stm:
        def rhs(_t, y):
            phi = y[n:].reshape(n, n)
            return np.concatenate([model.field(y[:n]), (model.jacobian(y[:n]) @ phi).ravel()])
        y0 = np.concatenate([x0, np.eye(n).ravel()])
    else:
        def rhs(_t, y):
            return model.field(y)
        y0 = x0
    if duration == 0.0:
        end, samples = y0, (np.tile(y0, (len(times), 1)) if times is not None else None)
        steps = evaluations = 0
    else:
        sol = solve_ivp(rhs, (0.0, duration), y0, method="DOP853", rtol=max(rtol, RTOL_FLOOR),
                        atol=atol, dense_output=times is not None)
        if not sol.success:
            raise NumericalFailure(f"integration failed: {sol.message}", time=float(sol.t[-1]),
                                   state=sol.y[:n, -1].copy())
        end = sol.y[:, -1]
        samples = sol.sol(times).T if times is not None else None
        steps, evaluations = int(sol.t.size - 1), int(sol.nfev)
    return _propagation(dict(
        state=end[:n].copy(), time=duration, steps=steps, rejected=0, evaluations=evaluations,
        times=times, trajectory=None if samples is None else samples[:, :n].copy(),
        stm=end[n:].reshape(n, n).copy() if stm else None,
        stm_trajectory=None if samples is None or not stm else
        samples[:, n:].reshape(-1, n, n).copy(),
        status=SUCCESS, message=STATUS_MESSAGES[SUCCESS], error_estimate=None,
        rtol=max(rtol, RTOL_FLOOR), atol=atol, method="DOP853", order=0,
        displacement=end[:n] - x0))
