"""The compiled kernels a propagation calls and their arguments: the generated field of a model
per mass ratio, vector width, method and tolerances (:mod:`orbits.core.generated`), and the
numba entry points (:mod:`orbits.core.kernels`), imported on their first use."""

import functools

from ..core.generated import taylor_kernels
from ..core.generated.llvm import announce_compile, simd_width
from ..model.problem import CR3BP

#: States per call of the Taylor batch's lane kernels: the host's SIMD width in doubles.
LANES = simd_width()


@functools.cache
def numba_kernels():
    """:mod:`orbits.core.kernels`, imported on first use: numba's registries loaded with the
    stopping signals held (:func:`orbits.core.registries.load_registries`), and the one line
    on stderr (:func:`orbits.core.generated.llvm.announce_compile`) registered for a kernel
    of :mod:`orbits.core` that really compiles (numba raises the ``numba:compile`` event only
    after a cache miss; the generated kernels say it themselves)."""
    from numba.core import event

    from ..core import kernels
    from ..core.registries import load_registries

    class CompileNotice(event.Listener):
        def on_start(self, ev):
            disp = ev.data.get("dispatcher") if isinstance(ev.data, dict) else None
            module = getattr(getattr(disp, "py_func", None), "__module__", "")
            if module.startswith("orbits.core"):
                announce_compile()

        def on_end(self, ev):
            pass

    event.register("numba:compile", CompileNotice())
    load_registries()
    return kernels


@functools.lru_cache(maxsize=64)
def _model(mu, width):
    """The CR3BP of vectors of ``width`` (4, 6, or with the STM 20, 42), its parameter vector
    and the origin of its integration coordinates (L4)."""
    stm = width in (20, 42)
    model = CR3BP(mu, 2 if width in (4, 20) else 3)
    return model, stm, taylor_kernels.parameter_vector(model), model.taylor_origin(stm)


#: (mu, width, method, rtol, atol) -> the arguments of :func:`field_arguments` (a dict
#: lookup: building them again costs most of a microsecond, a visible part of a short run).
_FIELDS = {}


def field_arguments(mu, width, method, rtol, atol):
    """The generated field for the kernels of :mod:`orbits.core.kernels`: ``(kernels, params,
    origin)`` for the Taylor method (the two orders of the tolerance pair), ``(address,
    params, origin)`` of the order-1 kernel for DOP853; compiled on first use."""
    key = (mu, width, method, rtol, atol)
    out = _FIELDS.get(key)
    if out is None:
        model, stm, params, origin = _model(mu, width)
        if method == "taylor":
            kernel = taylor_kernels.stepper_kernels(model, stm, rtol, atol)
        else:
            kernel = taylor_kernels.field_kernel(model, stm)
        if len(_FIELDS) >= 1024:  # a sweep over many mass ratios or tolerances
            _FIELDS.clear()
        out = _FIELDS[key] = (kernel, params, origin)
    return out


@functools.lru_cache(maxsize=64)
def lane_arguments(mu, width, rtol, atol):
    """``(kernels, params, origin)`` of the lane kernels of the Taylor batch
    (:func:`orbits.core.lanes.taylor_lanes`), :data:`LANES` states a call."""
    model, stm, _, origin = _model(mu, width)
    return (taylor_kernels.stepper_kernels(model, stm, rtol, atol, LANES),
            taylor_kernels.lane_parameters(model, LANES), origin)
