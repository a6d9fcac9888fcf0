"""Comparison of sweep rows, shared by the periodic and the torus studies' tests."""

import numpy as np

TIME_COLUMNS = ("build_time", "evaluation_time", "verification_time")


def assert_same_rows(a, b, columns):
    """Every column of ``columns`` but the timings identical (bit for bit, NaN where NaN)."""
    assert a.dtype == b.dtype and a.shape == b.shape
    for name in columns:
        if name in TIME_COLUMNS:
            continue
        if a.dtype[name].kind == "f":
            assert np.array_equal(a[name], b[name], equal_nan=True), name
        else:
            assert list(a[name]) == list(b[name]), name
