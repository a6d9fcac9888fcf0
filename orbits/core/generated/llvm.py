"""Taylor-coefficient kernels compiled by LLVM (llvmlite) from a decomposition.

One function per (decomposition, order ``p``, lane width ``w``): the straight-line program of
:func:`orbits.core.generated.decomposition.program` translated instruction by instruction
into LLVM IR, on ``double`` (w = 1) or ``<w x double>`` values (w lanes: w states at once),
optimised at level 3 for the host CPU and its features (the SLP and loop vectorisers on for
the lane kernels, off for the scalar one: see :func:`_optimise`).  Optionally (``looped``)
the orders from 3 on run in a loop over the order, each recurrence's sums as loops over a
coefficient table (sums of one order over the same range fused, up to 8 per loop): the same
operations in the same order, so the same bits, in code that does not grow with the order.
No fast-math flags and no contraction beyond the program's own fused multiply-adds
(``llvm.fma``, always fused): every IEEE operation is the reference evaluator's, so the
coefficients are bit-identical to :func:`~orbits.core.generated.reference.run_program`.

Signature of the generated function (C ABI)::

    void f(double *X, const double *P)

* w = 1: ``X`` is the C-contiguous ``(n, c)`` array of the coefficients (``X[i, k] = x_i^(k) /
  k!``), ``c >= p + 1`` columns fixed at build time (``X[:, 0]`` the state, columns 1..p
  filled, the rest left alone), ``P`` the ``(n_params,)`` parameters;
* w > 1: ``X`` is C-contiguous ``(n, c, w)`` (lane innermost, so each coefficient is one
  vector load or store), ``P`` is ``(n_params, w)``.

Arrays need only the 8-byte alignment of numpy's doubles (the IR says ``align 8``).  Callable
from Python (:meth:`Kernel.__call__`, through ctypes) and from numba
(:func:`orbits.core.fields.call`, an intrinsic that calls the address given at run time, so
the caller can be ``cache=True``).

Object code is cached on disk (:mod:`orbits.core.generated.cache`).
"""

import ctypes
import hashlib
import os
import sys
import threading
import time
from dataclasses import dataclass, field

import llvmlite
import llvmlite.binding as llvm

from . import cache
from . import stepper
from .ir import emit_ir

_LOCK = threading.Lock()
_STATE = {}
_NOTICE = {}  # what this process has said on stderr


def _host():
    """The host TargetMachine, CPU name and feature string (initialised once)."""
    with _LOCK:
        if not _STATE:
            llvm.initialize_native_target()
            llvm.initialize_native_asmprinter()
            cpu = llvm.get_host_cpu_name()
            features = llvm.get_host_cpu_features().flatten()
            target = llvm.Target.from_default_triple()
            tm = target.create_target_machine(cpu=cpu, features=features, opt=3,
                                              codemodel="jitdefault")
            _STATE.update(tm=tm, cpu=cpu, features=features, triple=target.triple,
                          engines=[])
        return _STATE


def simd_width():
    """Doubles per SIMD register of the host: 8 with AVX-512, 4 with AVX, else 2."""
    feats = set(_host()["features"].split(","))
    if "+avx512f" in feats:
        return 8
    if "+avx" in feats:
        return 4
    return 2


def _optimise(module, tm, width, looped=False, vectorise=None):
    """Level 3.  The SLP and loop vectorisers run on the lane kernels only (unless
    ``vectorise`` says): on the scalar one the SLP vectoriser packs pairs of the recurrences'
    sums into 2-wide vectors with shuffles and spills around them, which measured 1.4x slower
    (planar, order 15) and compiled slower.  Vectorising changes no result: without
    fast-math flags LLVM reorders no sum."""
    vectorise = width > 1 if vectorise is None else vectorise
    pto = llvm.create_pipeline_tuning_options(speed_level=3)
    pto.slp_vectorization = vectorise
    pto.loop_vectorization = vectorise
    pto.loop_unrolling = not looped
    pb = llvm.create_pass_builder(tm, pto)
    pb.getModulePassManager().run(module, pb)


def compile_object(dec, p, width, name, columns=None, looped=False):
    """Object code (bytes) of the kernel for the host: IR of :func:`emit_ir`, optimised
    (level 3, SLP and loop vectorisation), emitted by the host TargetMachine."""
    host = _host()
    mod = llvm.parse_assembly(emit_ir(dec, p, width, name, columns, looped))
    mod.triple = host["triple"]
    mod.data_layout = str(host["tm"].target_data)
    mod.verify()
    _optimise(mod, host["tm"], width, looped)
    return host["tm"].emit_object(mod)


@dataclass(frozen=True, eq=False)
class Kernel:
    """A compiled Taylor kernel (module notes for the layout of its arguments).

    Attributes
    ----------
    address : int
        Address of ``void f(double *X, const double *P)``.
    n, p, width, n_params : int
        State components, order, lanes and number of parameters.
    name : str
        Symbol name.
    compiled : bool
        True when this process compiled it (False: loaded from the cache).
    seconds : float
        Time to compile, or to load the object code.
    """

    address: int
    n: int
    p: int
    width: int
    n_params: int
    name: str
    compiled: bool
    seconds: float
    _fn: object = field(repr=False, default=None)

    def __call__(self, X, P):
        """Fill columns 1..p of ``X`` (float64, C-contiguous, the kernel's layout) in place."""
        self._fn(X.ctypes.data, P.ctypes.data)
        return X


_CFUNC = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p)
_LOADED = {}


def _load_all(obj, names):
    """Link object code into a new MCJIT engine (kept alive for the process); the addresses of
    the functions ``names``."""
    host = _host()
    engine = llvm.create_mcjit_compiler(llvm.parse_assembly(""), host["tm"])
    engine.add_object_file(llvm.ObjectFileRef.from_data(obj))
    engine.finalize_object()
    host["engines"].append(engine)
    return tuple(engine.get_function_address(name) for name in names)


def _load(obj, name):
    """The address of the function ``name`` of object code linked by :func:`_load_all`."""
    return _load_all(obj, (name,))[0]


def cache_key(dec, p, width, columns=None, looped=False):
    """The key of the kernel's object code: decomposition, order, width, row length, CPU
    name and features, llvmlite version and a digest of the code generator."""
    host = _host()
    return cache.digest(dec.key(), p, width, columns or p + 1, bool(looped), host["cpu"],
                        host["features"], host["triple"], llvmlite.__version__, _FORMAT)


def _generator_digest():
    """Digest of the code generator's sources (a change of the generated code is a new key)."""
    here = os.path.dirname(os.path.abspath(__file__))
    h = hashlib.sha256()
    for name in ("decomposition.py", "ir.py", "llvm.py", "builder.py"):
        with open(os.path.join(here, name), "rb") as f:
            h.update(f.read())
    return h.hexdigest()


_FORMAT = _generator_digest()


def build(dec, p, width=1, columns=None, looped=False, stream=None):
    """The compiled kernel of ``dec`` to order ``p`` on ``width`` lanes: from this process's
    table, else from the disk cache, else compiled (one line on stderr) and cached.

    Parameters
    ----------
    dec : Decomposition
    p : int
        Order (columns 1..p of X filled).
    width : int
        Lanes (1, or :func:`simd_width`).
    columns : int, optional
        Coefficients per row of X (default ``p + 1``; larger when one array serves kernels
        of several orders, as the stepper's two orders).
    looped : bool
        Orders from 3 on in loops (:func:`emit_ir`): the same coefficients, bit for bit, in
        code whose size does not grow with the order; compiles 3-5 times faster, runs up to
        1.5 times slower (``benchmarks/bench_generated.py``).
    stream : file, optional
        Where the compile message goes (default ``sys.stderr``).
    """
    key = cache_key(dec, p, width, columns, looped)
    kernel = _LOADED.get(key)
    if kernel is not None:
        return kernel
    name = f"taylor_{key[:24]}"
    t0 = time.perf_counter()
    obj = cache.load(key)
    compiled = obj is None
    if compiled:
        announce_compile(stream)
        obj = compile_object(dec, p, width, name, columns, looped)
        where = cache.store(key, obj)
        if not where and not _NOTICE.get("unwritable"):
            _NOTICE["unwritable"] = True
            (stream or sys.stderr).write("orbits: compiling the integrator kernels: no "
                                         "writable cache directory, they are not kept\n")
    address = _load(obj, name)
    seconds = time.perf_counter() - t0
    kernel = Kernel(address, dec.n, p, width, len(dec.params), name, compiled, seconds,
                    _CFUNC(address))
    _LOADED[key] = kernel
    return kernel


def build_code(name, emit, symbols, source, vectorise=False, stream=None):
    """The addresses of the functions ``symbols`` of a generated module for the host: from
    this process's table, else from the disk cache, else compiled (one line on stderr) and
    cached.  ``emit()`` gives the module's IR text; ``source`` is the file of the code that
    writes it, whose digest is part of the key (with the host's CPU, llvmlite's version and
    this generator's digest).  Level 3; loops unrolled and vectorised only when
    ``vectorise`` (long elementwise loops; the stepper's run to n, an argument, and gain
    nothing)."""
    host = _host()
    with open(source, "rb") as f:
        own = hashlib.sha256(f.read()).hexdigest()
    key = cache.digest(name, own, bool(vectorise), host["cpu"], host["features"],
                       host["triple"], llvmlite.__version__, _FORMAT)
    addresses = _LOADED.get(key)
    if addresses is not None:
        return addresses
    obj = cache.load(key)
    if obj is None:
        announce_compile(stream)
        mod = llvm.parse_assembly(emit())
        mod.triple = host["triple"]
        mod.data_layout = str(host["tm"].target_data)
        mod.verify()
        _optimise(mod, host["tm"], 1, looped=not vectorise, vectorise=vectorise)
        obj = host["tm"].emit_object(mod)
        cache.store(key, obj)
    addresses = _LOADED[key] = _load_all(obj, symbols)
    return addresses


def build_stepper(stream=None):
    """The address of the generated Taylor stepper (:mod:`.stepper`), by :func:`build_code`."""
    return build_code("stepper", stepper.emit_ir, (stepper.NAME,), stepper.__file__,
                      stream=stream)[0]


def announce_compile(stream=None):
    """Say once per process, on stderr, that the integrator kernels are being compiled (by
    numba or here): the first use of a fresh install waits for it."""
    if not _NOTICE.get("announced"):
        _NOTICE["announced"] = True
        print("orbits: compiling the integrator kernels (first use; cached on disk afterwards)",
              file=stream or sys.stderr, flush=True)


def forget():
    """Empty this process's table of kernels (the next :func:`build` reads the disk cache;
    the loaded code stays mapped)."""
    _LOADED.clear()
