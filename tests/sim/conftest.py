"""Fixtures shared by the physics tests: the MuJoCo Nao and one simulator of it per test module."""

from __future__ import annotations

import pytest

from gaitforge.robot import load_robot
from gaitforge.robot.schema import Robot
from gaitforge.sim.runner import Simulator


@pytest.fixture(scope="session")
def nao() -> Robot:
    """The real Nao V5 preset (``nao``), the robot the physics tests walk."""
    return load_robot("nao")


@pytest.fixture(scope="module")
def nao_sim(nao: Robot) -> Simulator:
    """A simulator of ``nao`` with the default servos; one per module, since a simulator holds state between runs."""
    return Simulator(nao)
