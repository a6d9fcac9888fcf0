"""Defaults, limits and status codes of the integrators (no numba: ``--help`` texts use them)."""

import numpy as np

from ..core.status import (COLLISION, INTERRUPTED, MAX_STEPS, NON_FINITE, STEP_UNDERFLOW,
                           SUCCESS)

STATUS_MESSAGES = {
    SUCCESS: "success",
    MAX_STEPS: "maximum number of steps reached",
    STEP_UNDERFLOW: "step size underflow (step below 10 * spacing(t))",
    COLLISION: "closer than min_radius to a primary",
    NON_FINITE: "non-finite value (overflow or NaN in the state or its Taylor coefficients)",
    INTERRUPTED: "interrupted by a signal (Ctrl-C, SIGTERM or SIGHUP)",
}

DEFAULT_RTOL = DEFAULT_ATOL = 1e-15
#: Tolerances of the verification of periodic orbits (closure, correction): the Taylor
#: method's rtol is relative to |X - X_L4| and atol absolute in the L4-centred frame, so 1e-17
#: keeps small orbits in relative mode.  Calibration (``python benchmarks/bench_honesty.py``:
#: held-out series orbits at four mass ratios, truth in quadruple precision): with them the
#: reported closure is within a factor 2 of the truth wherever the true closure is above the
#: double-precision floor (1e-14); at 1e-13 (``--tol 1e-13``) it is off by two orders of magnitude.
VERIFY_RTOL, VERIFY_ATOL = 1e-15, 1e-17
DEFAULT_MAX_STEPS = 1_000_000
DEFAULT_MIN_RADIUS = 1e-6
RTOL_FLOOR = 100.0 * np.finfo(float).eps
TAYLOR_RTOL_FLOOR = float(np.finfo(float).eps)
MAX_TOLERANCE = 1e-3
METHODS = ("taylor", "DOP853")
_FLOORS = {"taylor": TAYLOR_RTOL_FLOOR, "DOP853": RTOL_FLOOR}
#: State component names by state size.
COMPONENTS = {4: ("x", "y", "vx", "vy"), 6: ("x", "y", "z", "vx", "vy", "vz")}
