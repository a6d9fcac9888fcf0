import signal

import pytest

from reference import EARTH_MOON


@pytest.fixture(params=[EARTH_MOON, 0.001], ids=["earth-moon", "mu=0.001"])
def mass_ratio(request):
    return request.param


# A background job of a non-interactive shell (`pytest &`) starts with SIGINT ignored, and so
# would every child the tests start: the Ctrl-C tests would then test nothing and fail.  The
# tests run with Python's own handler, as an interactive session has it.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
