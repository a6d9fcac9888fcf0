"""The compiled kernels of a model's equations that the steppers call: the Taylor coefficients
at the two orders of a tolerance pair, and the field itself for DOP853.

The equations are the model's own description (``model.taylor_equations(stm)``: expressions
of :mod:`orbits.model.expressions` in the model's integration coordinates, for the CR3BP
centred on L4, :mod:`orbits.model.equations`), decomposed once per process
(:func:`~.decomposition.decompose`) and compiled by LLVM (:func:`~.llvm.build`: from this
process's table, the disk cache, or a compile announced on stderr).  The field of DOP853 is the
order-1 kernel: ``X[:, 1] = f(X[:, 0])``, so both methods integrate the same equations.

Which code: straight-line for the state alone; looped (orders from 3 on in loops) with the STM,
whose straight-line code is both slower to compile (up to 10 times) and no faster to run
(``python benchmarks/bench_generated.py``).
"""

import numpy as np

from ..taylor import order_for
from .decomposition import decompose
from .llvm import build

_DECOMPOSITIONS = {}
_STEPPER = {}


def decomposition(model, stm):
    """The decomposition of ``model``'s equations (with the variational ones if ``stm``)."""
    key = (type(model).__name__, model.size, bool(stm))
    dec = _DECOMPOSITIONS.get(key)
    if dec is None:
        dec = _DECOMPOSITIONS[key] = decompose(model.taylor_equations(stm),
                                               tuple(model.parameters))
    return dec


def parameter_vector(model):
    """The model's parameters in the order of its decomposition's, as the kernels take them."""
    return np.array([float(v) for v in model.parameters.values()])


def stepper_kernels(model, stm, rtol, atol, width=1):
    """The Taylor kernels of the stepper for a tolerance pair: int64 ``[address at order
    p_abs, p_abs, address at order p_rel, p_rel]`` with ``p = order_for(tol)``, both for arrays
    of ``max(p_abs, p_rel) + 1`` columns; ``width`` states a call (1: the generated stepper,
    :mod:`orbits.core.single`; the SIMD width: :func:`orbits.core.lanes.taylor_lanes`)."""
    p_abs, p_rel = order_for(atol), order_for(rtol)
    key = (type(model).__name__, model.size, bool(stm), p_abs, p_rel, width)
    out = _STEPPER.get(key)  # (the build's own table hashes the decomposition: slower)
    if out is None:
        columns = max(p_abs, p_rel) + 1
        dec = decomposition(model, stm)
        k_abs = build(dec, p_abs, width, columns=columns, looped=stm)
        k_rel = k_abs if p_rel == p_abs else build(dec, p_rel, width, columns=columns,
                                                   looped=stm)
        out = _STEPPER[key] = np.array([k_abs.address, p_abs, k_rel.address, p_rel],
                                       dtype=np.int64)
    return out


def lane_parameters(model, width):
    """The model's parameter vector repeated per lane, ``(n_params, width)``."""
    return np.ascontiguousarray(np.repeat(parameter_vector(model)[:, None], width, axis=1))


def field_kernel(model, stm):
    """The address of the order-1 kernel (the field, X of 2 columns) of ``model``."""
    key = (type(model).__name__, model.size, bool(stm), "field")
    out = _STEPPER.get(key)
    if out is None:
        out = _STEPPER[key] = build(decomposition(model, stm), 1, columns=2).address
    return out
