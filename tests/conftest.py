import numpy as np
import pytest

from wingrock.aircraft import f15
from wingrock.dynamics.eom import EquationsOfMotion


@pytest.fixture(scope="session")
def aircraft():
    return f15()


@pytest.fixture(scope="session")
def eom(aircraft):
    return EquationsOfMotion(aircraft)


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
