"""Cached numba entry points: DOP853 and the batches, with a generated field (a single Taylor run
is the generated stepper, called by :mod:`orbits.core.single`).

``dop853_run`` integrates one vector; ``taylor_batch`` integrates the rows of a 2-D array on
SIMD lanes, a group of rows at a time (:mod:`orbits.core.lanes`), and
``dop853_batch`` runs single runs over the rows one after the other (no samples, no events):
:func:`orbits.integrate.propagate_batch` runs slices of a batch on threads.  (Not ``prange``:
its parfor lowering adds much compile time to the two batch kernels, and threads over slices
are as fast.)  Every entry point releases the GIL and takes ``abort``, a one-element int64
array read before every step: another thread sets it to stop the run (status INTERRUPTED; a
batch gives that status to every row not finished), which is how
:mod:`orbits.integrate.interrupt` makes Ctrl-C prompt.

The field is not compiled here: it is LLVM code generated from the model's equations
(:mod:`orbits.core.generated`), passed in as addresses at run time (so that these functions
stay cacheable on disk; :mod:`orbits.core.fields`) with the model's parameter vector
``params`` and ``origin``, the double-double origin of the equations' coordinates (for the
CR3BP, L4: :meth:`orbits.model.problem.CR3BP.taylor_origin`).  Taylor: ``kernels`` is int64
``[address at order p_abs, p_abs, address at order p_rel, p_rel]`` of lane kernels
(:func:`orbits.core.generated.taylor_kernels.stepper_kernels`), every argument in the
caller's (barycentric) coordinates.  DOP853: ``field`` is the address of
the order-1 kernel, evaluated at the centred state.  ``mu`` is for the collision guard.

Calls pass ``np.int64(0)``, not the literal ``0``, to jitted functions: numba compiles a
specialisation of the callee, and of all it calls, per literal value.

Batch outputs: ``stats[k] = (status, steps, rejected, evaluations)``, ``t_out[k]`` the time
reached, ``err_out[k]`` the error estimate (Taylor; 0 for DOP853).
"""

import numpy as np
from numba import njit

from . import fields
from .dop853 import dop853
from .fields import JIT
from .lanes import taylor_lanes

# every entry point releases the GIL: the batch runs slices on threads, and a single run in
# the main thread lets the thread that sets ``abort`` run
_NOGIL = dict(JIT, nogil=True)


@njit(**_NOGIL)
def dop853_run(y0, t_end, mu, rtol, atol, times, max_steps, min_radius, y_out, samples, field,
               params, origin, abort):
    n = y0.shape[0]
    return dop853((field, params, np.empty((n, 2)), origin), fields.positions(n), y0, t_end,
                  mu, rtol, atol, times, max_steps, min_radius, y_out, samples, abort)


@njit(**_NOGIL)
def taylor_batch(y0s, t_ends, mu, rtol, atol, max_steps, min_radius, y_outs, stats, t_out,
                 err_out, kernels, params, origin, abort):
    taylor_lanes(y0s, t_ends, mu, rtol, atol, max_steps, min_radius, y_outs, stats, t_out,
                 err_out, kernels, params, origin, abort)


@njit(**_NOGIL)
def dop853_batch(y0s, t_ends, mu, rtol, atol, max_steps, min_radius, y_outs, stats, t_out,
                 err_out, field, params, origin, abort):
    no_times = np.empty(0)
    no_samples = np.empty((0, y0s.shape[1]))
    for k in range(y0s.shape[0]):
        status, t, steps, rejected, nfev, _ = dop853_run(
            y0s[k], t_ends[k], mu, rtol, atol, no_times, max_steps, min_radius, y_outs[k],
            no_samples, field, params, origin, abort)
        stats[k, 0] = status
        stats[k, 1] = steps
        stats[k, 2] = rejected
        stats[k, 3] = nfev
        t_out[k] = t
        err_out[k] = 0.0
