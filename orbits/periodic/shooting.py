"""The shooting equations of a periodic orbit: over the full period, or over half of it under a
symmetry of the model.

Kinds (the names of the model's symmetries, :attr:`orbits.model.problem.CR3BP.symmetries`):

``"full"``
    ``X(T; X0) - X0 = 0``, Jacobian ``[Phi(T) - I, f(X(T))]``; the monodromy is ``Phi(T)``.
``"z"`` (spatial)
    With ``S``: z -> -z, an orbit with ``S X(t + T/2) = X(t)`` (the vertical family): the flow
    commutes with S, so ``X(T/2) - S X0 = 0`` (Jacobian ``[Phi(T/2) - S, f(X(T/2)) / 2]``) and
    the monodromy is ``(S Phi(T/2))^2`` from half the integration.
``"xz-plane"``, ``"x-axis"`` (reversing symmetries G, with t -> -t)
    ``G X(-t)`` solves the equations when ``X(t)`` does, so an orbit with ``X0`` on the fixed
    set ``Fix(G) = {G X = X}`` that meets it again at ``T/2`` is periodic.  X0 is kept on
    ``Fix(G)`` (the components where G's diagonal is -1 are zero and are no unknowns), and the
    rows are those components of X(T/2); ``Fix(G)`` fixes the phase.  The monodromy comes from one integration over the full period
    once the equations are solved.

Every residual is absolute here; :mod:`.newton` divides by ``amp = |X0 - X_L4|``.
"""

import numpy as np

from ..integrate.flow import flow
from ..plumbing.errors import InputError

#: The shooting kinds: the full period, and the symmetries whose half-period equations are known.
SHOOTINGS = ("full", "z", "xz-plane", "x-axis")


def shooting_of(symmetric):
    """The shooting kind of a ``symmetric`` setting: False -> 'full', True -> 'z', or the name
    of a reversing symmetry."""
    return symmetric if isinstance(symmetric, str) else ("z" if symmetric else "full")


def symmetric_of(shooting):
    """The inverse of :func:`shooting_of`: the ``symmetric`` label of a shooting kind."""
    return {"full": False, "z": True}.get(shooting, shooting)


def check_shooting(model, shooting):
    """``shooting`` if the model has it (``"full"`` always), else InputError."""
    allowed = ["full", *(s for s in model.symmetries if s in SHOOTINGS)]
    if shooting not in allowed:
        raise InputError(f"symmetry must be one of {allowed} for a {model.size}-state orbit, "
                         f"got {shooting!r}")
    return shooting


def reversing_components(model, shooting):
    """The components of a state that vanish on the fixed set of a reversing symmetry."""
    return np.flatnonzero(np.diag(model.symmetries[shooting].matrix) < 0.0)


def onto_fixed_set(model, shooting, state):
    """``state`` with the components that vanish on a reversing symmetry's fixed set set to 0
    (the unknown X0 of a reversible shooting lives on that set); other kinds: unchanged."""
    if shooting in model.symmetries and model.symmetries[shooting].reverses_time:
        state = state.copy()
        state[reversing_components(model, shooting)] = 0.0
    return state


def shooting_time(shooting, period):
    """The time over which ``shooting`` integrates: T or T/2."""
    return period if shooting == "full" else 0.5 * period


def shoot(model, shooting, x0, period, rtol, atol):
    """Residual (n,), Jacobian (n, n + 1) with respect to (X0, T), the end state of the
    integration and the monodromy (None for a reversing symmetry)."""
    n = model.size
    run = flow(model, x0, shooting_time(shooting, period), rtol, atol, stm=True)
    end, phi = np.asarray(run.state, float), np.asarray(run.stm, float)
    # X(t) - X0 as the integrator formed it: resolved far below ulp(X0)
    move = np.asarray(run.displacement, float)
    if shooting == "full":
        jac = np.column_stack([phi - np.eye(n), model.field(end)])
        return move, jac, end, phi
    symmetry = model.symmetries[shooting]
    if not symmetry.reverses_time:
        s = symmetry.matrix
        half = s @ phi
        jac = np.column_stack([phi - s, 0.5 * model.field(end)])
        # X(T/2) - S X0 = (X(T/2) - X0) + (I - S) X0, the last term exact (S is diagonal +-1)
        return move + (x0 - s @ x0), jac, end, half @ half
    # X0 is kept on Fix(G) (onto_fixed_set): its vanishing components are no unknowns
    c = reversing_components(model, shooting)
    jac = np.zeros((len(c), n + 1))
    jac[:, :n] = phi[c]
    jac[:, c] = 0.0
    jac[:, n] = 0.5 * model.field(end)[c]
    return end[c], jac, end, None
