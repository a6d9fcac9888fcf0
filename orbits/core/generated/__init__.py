"""Taylor kernels generated from the equations: decomposition into elementary operations,
their recurrences as straight-line code, LLVM compilation and an object-code cache."""
