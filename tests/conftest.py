"""Shared fixtures: the built-in robots, loaded once per test session."""

import pytest

from flexair.description import load_robot
from flexair.model import RobotModel


@pytest.fixture(scope="session")
def loop_description():
    return load_robot("loop-link")


@pytest.fixture(scope="session")
def serial_description():
    return load_robot("serial-link")


@pytest.fixture(scope="session")
def loop_model(loop_description):
    return RobotModel(loop_description)


@pytest.fixture(scope="session")
def serial_model(serial_description):
    return RobotModel(serial_description)
