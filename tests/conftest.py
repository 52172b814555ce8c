"""Shared session fixtures: the notional aero table (built once through the real table
builder, see tests/test_dynamics.py) and the flight model on it."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))


@pytest.fixture(scope="session")
def table_path(tmp_path_factory):
    from test_dynamics import notional_table_path
    return notional_table_path(tmp_path_factory.mktemp("aero"))


@pytest.fixture(scope="session")
def model(table_path):
    from ductuav.dynamics.vehicle_model import load_flight_model
    return load_flight_model(table_path)
