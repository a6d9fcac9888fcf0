"""Numba kernels of the integrators: plain arrays in, plain arrays out, no validation.

The validating Python API is :mod:`orbits.integrate`; nothing here checks its input.

Modules
-------
``generated``
    The fields, generated from the model's equations (:mod:`orbits.model.equations`): their
    Taylor decomposition, straight-line (or looped) LLVM code for the Taylor coefficients to a
    fixed order, scalar or on SIMD lanes, an object-code cache on disk, and the kernels the
    steppers call (:mod:`.generated.taylor_kernels`).
``fields``
    The steppers' access to the generated field (addresses passed at run time), and the
    collision guard.
``status``
    The status codes the steppers return.
``dop853``
    The DOP853 stepper (scipy's step sequence), on the generated field.
``taylor``
    The adaptive-order Taylor stepper (Jorba & Zou 2005) with dense output, event location on
    the Taylor polynomial and compensated summation, on the generated coefficients.
``kernels``
    The four cached entry points: Taylor and DOP853, single run and batch loop (all release
    the GIL and take an abort flag; the API runs one slice of a batch's rows per core on
    threads).

The field reaches the numba code as the address of generated code and its data (parameters,
origin), arguments at run time: no dispatcher is passed as a value, so every compiled function
is cacheable on disk, and one compiled stepper serves every field.

Caveat for developers: numba keys a cached entry point on its own source file only.  After
editing any module here other than ``kernels.py``, delete ``orbits/core/__pycache__/*.nb*``
(an installed release is fine: installing rewrites every file).  The generated kernels are
keyed by the equations and a digest of the generator's own source, so they need no care.
"""
