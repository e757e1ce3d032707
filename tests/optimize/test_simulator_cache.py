"""One simulator per process and key, built on first use."""

from __future__ import annotations

from gaitforge.optimize.simulator_cache import simulator_for
from gaitforge.robot import load_robot
from gaitforge.sim.runner import Simulator


def test_the_same_key_gives_the_same_simulator_and_another_key_a_new_one():
    robot = load_robot("nao")
    first = simulator_for("test-cache-a", robot, {})
    assert isinstance(first, Simulator)
    assert simulator_for("test-cache-a", robot, {"friction": 0.5}) is first  # the key decides, not the options
    other = simulator_for("test-cache-b", robot, {"friction": 0.5})
    assert other is not first
