import pytest

from orbits.cr3bp import SYSTEMS

EARTH_MOON = SYSTEMS["earth-moon"]


@pytest.fixture(params=[EARTH_MOON, 0.001], ids=["earth-moon", "mu=0.001"])
def mass_ratio(request):
    return request.param
