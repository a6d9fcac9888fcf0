"""Status codes shared by the steppers and the Python API."""

SUCCESS, MAX_STEPS, STEP_UNDERFLOW, COLLISION, NON_FINITE, INTERRUPTED = 0, 1, 2, 3, 4, 5
