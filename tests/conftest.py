import math

import pytest

from f16verify.plant import F16, trim


@pytest.fixture(scope="session")
def aircraft():
    return F16()


@pytest.fixture(scope="session")
def trim150(aircraft):
    return trim(aircraft, 150.0, 5000.0)


def deg(x):
    return math.radians(x)
