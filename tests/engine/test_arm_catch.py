"""The arm catch (engine.arm_catch): both arms thrown forward when a push from the front is detected."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.engine import STOP, Sensors, WalkCommand, WalkEngine
from gaitforge.engine.arm_catch import ArmCatch, ArmCatchSettings, arm_catch
from gaitforge.errors import GaitforgeError
from gaitforge.plan.params import resolve_params
from gaitforge.robot import load_robot

DT = 0.01


@pytest.fixture(scope="module")
def nao():
    robot = load_robot("nao")
    return robot, resolve_params(robot)


def _catch(robot, **settings) -> ArmCatch:
    return ArmCatch(robot, ArmCatchSettings(**settings))


def test_a_push_from_the_front_throws_both_arms_forward_then_lowers_them(nao):
    robot, _ = nao
    catch = _catch(robot, forward=1.0, hold=0.5, lower=0.5)
    rest = np.array([np.pi / 2, np.pi / 2])  # Nao's hanging arms; a positive pitch moves them back
    catch.update(1.0, True, np.array([-0.08, 0.01]))
    assert catch.catches == 1 and catch.apply(1.0, rest) == pytest.approx(rest - 1.0)
    catch.update(1.3, False, np.array([-0.01, 0.0]))  # the push is over at 1.3 s: held 0.5 s, lowered over 0.5 s
    assert catch.apply(1.79, rest) == pytest.approx(rest - 1.0)
    assert catch.apply(2.05, rest) == pytest.approx(rest - 0.5)  # the smoothstep's middle
    assert catch.apply(2.31, rest) == pytest.approx(rest) and catch.amount == 0.0
    catch.update(2.4, True, np.array([-0.08, 0.0]))  # a second push, a second catch
    assert catch.catches == 2


@pytest.mark.parametrize(("error", "thrown"), [((-0.06, 0.02), True), ((-0.05, 0.08), True), ((-0.02, 0.09), False),
                                               ((0.08, 0.0), False)])  # fmt: skip
def test_only_a_push_mostly_from_the_front_throws_the_arms(nao, error, thrown):
    robot, _ = nao
    catch = _catch(robot, forward=1.0)
    catch.update(0.0, True, np.array(error))
    assert (catch.catches == 1) is thrown and (catch.offset(0.0) == -1.0) is thrown


def test_a_push_from_behind_swings_them_back_where_the_gait_asks_within_the_joints_range(nao):
    robot, _ = nao
    catch = _catch(robot, back=0.8)
    catch.update(0.0, True, np.array([0.08, 0.0]))
    high = max(j.range[1] for j in robot.joints if j.name == "LShoulderPitch")
    assert catch.apply(0.0, np.array([np.pi / 2, np.pi / 2])) == pytest.approx([high, high])  # 2.37 clipped to 2.09


def test_settings_are_read_from_the_gaits_extra_and_checked(nao):
    robot, _ = nao
    assert arm_catch(robot, {}) is None
    catch = arm_catch(robot, {"arm_catch": 0.9, "arm_catch_hold": 0.2})
    assert catch.settings == ArmCatchSettings(forward=0.9, hold=0.2) and catch.names == ("LShoulderPitch",
                                                                                          "RShoulderPitch")  # fmt: skip
    for key, bad in (("arm_catch", -0.5), ("arm_catch", 3.0), ("arm_catch_back", "1"), ("arm_catch_lower", 0.0)):
        with pytest.raises(GaitforgeError, match=rf"arm catch: extra: {key} must be .*, got {bad!r}"):
            arm_catch(robot, {key: bad})
    with pytest.raises(GaitforgeError, match=r"arm_catch needs one shoulder pitch joint a side in robot 'nao-thesis'"):
        arm_catch(load_robot("nao-thesis"), {"arm_catch": 1.0})


def _pushed(engine: WalkEngine, params, push: float, at: float = 2.05, seconds: float = 2.6):
    """The engine on a body that moves as planned plus ``push`` (m/s backwards) from ``at`` s; the shoulders'
    targets per cycle (None where the engine drives no arms)."""
    go = WalkCommand(2 * params.step_length / params.period, 0, 0)
    last, shoulders = None, []
    for k in range(int(seconds / DT)):
        velocity = (0.0, 0.0, 0.0)
        if last is not None:
            planned = (engine.frame.hip[0, :2] - last) / DT
            velocity = (planned[0] - (push if k * DT >= at else 0.0), planned[1], 0.0)
        if k:
            last = engine.frame.hip[0, :2].copy()
        targets = engine.step(DT, go, Sensors(velocity=velocity))
        names = list(targets.names)
        shoulders.append([targets.angles[names.index(n)] for n in ("LShoulderPitch", "RShoulderPitch")]
                         if "LShoulderPitch" in names else None)  # fmt: skip
    return shoulders


def test_the_engine_throws_the_arms_on_the_step_stabilisers_push_detection(nao):
    robot, params = nao
    gait = params.replace(extra={**params.extra, "arm_catch": 1.0})
    engine = WalkEngine(robot, gait, step_adjust=True)
    shoulders = np.array(_pushed(engine, gait, 0.5))
    assert engine.report.arm_catches == 1 and engine.report.to_dict()["arm_catches"] == 1
    assert engine.report.pushes_detected == 1
    assert shoulders[:200] == pytest.approx(np.pi / 2)  # at rest before the push
    assert shoulders[-1] == pytest.approx(np.pi / 2 - 1.0)  # thrown forward within 0.55 s of it
    first = int(np.argmax(shoulders[:, 0] < np.pi / 2 - 0.5))
    assert 205 <= first <= 215  # within 0.1 s of the push: as the detector sees it
    # without the step stabiliser, or without the key, the engine drives the legs alone, as before
    assert _pushed(WalkEngine(robot, gait, step_adjust=False), gait, 0.5)[-1] is None
    plain = WalkEngine(robot, params, step_adjust=True)
    assert _pushed(plain, params, 0.5)[-1] is None and "arm_catches" not in plain.report.to_dict()


def test_the_arms_come_down_once_the_walk_has_stopped_mid_push(nao):
    robot, params = nao
    gait = params.replace(extra={**params.extra, "arm_catch": 1.0})
    engine = WalkEngine(robot, gait, step_adjust=True)
    assert np.array(_pushed(engine, gait, 0.5))[-1] == pytest.approx(np.pi / 2 - 1.0)
    assert engine._catch.active  # the push is still on as the walk is asked to stop
    for _ in range(400):  # stop, then stand 4 s: the stepper no longer observes, the catch ends and lowers
        targets = engine.step(DT, STOP)
    names = list(targets.names)
    assert not engine.walking and targets.angles[names.index("LShoulderPitch")] == pytest.approx(np.pi / 2)
