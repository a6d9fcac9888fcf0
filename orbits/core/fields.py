"""The steppers' access to the field, and what they need of a CR3BP vector besides it: the
compile options, the number of position components and the distance to the nearer primary
(the collision guard).

The field is generated from the model's equations (:mod:`orbits.core.generated`) and reaches
the numba steppers as addresses at run time (:func:`call_address` for the Taylor kernels of
the lane stepper, :func:`field` for DOP853): no first-class function is passed, so every
compiled function stays cacheable on disk (a dispatcher passed as a value is a per-process
object).
"""

from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

# numba options for every kernel: cached, IEEE arithmetic (no fastmath), and numpy's error
# model so that a division by zero gives inf (caught by the guards) instead of an exception.
JIT = dict(cache=True, fastmath=False, error_model="numpy")
#: ... and for a kernel that only compiled code calls: no Python or C wrapper to generate
#: (each costs a tenth of a second or more of a first compile).
INNER = dict(JIT, no_cpython_wrapper=True, no_cfunc_wrapper=True)


@intrinsic
def call_address(typingctx, address, X, P):
    """Call ``void f(double *, const double *)`` at ``address`` with the arrays' data."""
    sig = types.void(types.intp, X, P)

    def codegen(context, builder, signature, args):
        addr, x, par = args
        xa = context.make_array(signature.args[1])(context, builder, x)
        pa = context.make_array(signature.args[2])(context, builder, par)
        ptr = ir.PointerType(ir.DoubleType())
        fnty = ir.FunctionType(ir.VoidType(), [ptr, ptr])
        fn = builder.inttoptr(addr, fnty.as_pointer())
        builder.call(fn, [builder.bitcast(xa.data, ptr), builder.bitcast(pa.data, ptr)])
        return context.get_dummy_value()

    return sig, codegen


@njit(cache=True)
def call(address, X, P):
    """Run the kernel at ``address`` on ``X`` and ``P`` (its layout) from numba code."""
    call_address(address, X, P)


@njit(**INNER)
def distance2_min(y, mu, npos):
    """Squared distance of the position (first ``npos`` = 2 or 3 entries) to the nearer primary."""
    s = y[1] * y[1]
    if npos == 3:
        s += y[2] * y[2]
    d1 = (y[0] + mu) ** 2 + s
    d2 = (y[0] - 1.0 + mu) ** 2 + s
    return min(d1, d2)


@njit(**INNER)
def positions(n):
    """Number of position components of a CR3BP vector of length n (2 planar, 3 spatial)."""
    return 2 if n == 4 or n == 20 else 3



@njit(**INNER)
def field(y, args, out):
    """DOP853's field: ``out = f(y)`` by the order-1 kernel at the centred state ``y -
    origin``, ``args = (address, params, X, origin)`` with ``X`` scratch of shape (n, 2)."""
    address, params, X, origin = args
    n = y.shape[0]
    for i in range(n):
        X[i, 0] = (y[i] - origin[0, i]) - origin[1, i]
    call_address(address, X, params)
    for i in range(n):
        out[i] = X[i, 1]
