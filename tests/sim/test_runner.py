"""The simulation loop's mechanics: standing, falls and resets, sole forces, determinism."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params
from gaitforge.robot.schema import FallRule
from gaitforge.sim.program import JointProgram, constant_program, walk_program
from gaitforge.sim.runner import Simulator, simulate


def test_a_standing_robot_with_a_constant_pose_does_not_fall(nao_sim, nao):
    result = nao_sim.run(constant_program(nao.leg_joint_names, [0.0] * 12), 3.0)
    assert result.falls == 0 and result.steps == 0
    assert result.torso_up_z.min() > 0.99
    assert abs(result.distance_m) < 0.01 and abs(result.lateral_drift_m) < 0.01
    assert result.time_s == pytest.approx(3.0) and len(result.t) == 300  # the Nao's 10 ms control interval
    # Both soles carry the weight; the CoP lies between the feet.
    weight = 9.81 * nao.total_mass
    assert result.foot_force[-1].sum() == pytest.approx(weight, rel=0.02)
    assert abs(result.cop[-1, 1]) < 0.01


def test_a_tipped_robot_is_detected_as_fallen_counted_and_stood_up_where_it_fell(nao_sim, nao):
    def push(tick, data):
        if tick == 20:
            data.qvel[4] = 12.0  # spin the trunk forward about y

    result = nao_sim.run(constant_program(nao.leg_joint_names, [0.0] * 12), 3.0, on_tick=push)
    assert result.falls == 1
    fall = result.fall_log[0]
    assert fall.reason in ("tilt", "height") and 0.2 < fall.t < 1.5
    after = result.t > fall.t + 0.01
    # Stood up where it fell, facing forward, and standing again at the end.
    np.testing.assert_allclose(result.torso[after][0, :2], [fall.x, fall.y], atol=0.02)
    assert abs(result.torso_yaw[after][0]) < 1e-6
    assert result.torso_up_z[-1] > 0.99
    assert np.isnan(result.program_time[after][:50]).all()  # settling: the program waits


def test_the_simulation_is_deterministic(nao):
    program = walk_program(nao, default_params(nao)).program
    first = simulate(nao, program, 1.5)
    second = simulate(nao, program, 1.5)
    np.testing.assert_array_equal(first.torso, second.torso)
    np.testing.assert_array_equal(first.torques, second.torques)
    assert first.energy_j == second.energy_j > 0
    assert first.summary() == second.summary()
    sim = Simulator(nao)  # and the same simulator, run twice (no state carried over)
    again = [sim.run(program, 1.5) for _ in range(2)]
    np.testing.assert_array_equal(again[0].torso, first.torso)
    np.testing.assert_array_equal(again[1].torso, first.torso)


def test_the_loops_sole_forces_are_mj_contact_forces(nao):
    sim = Simulator(nao)
    program = walk_program(nao, default_params(nao, smoothness="C1")).program
    checks = []
    result = sim.run(program, 2.0, on_tick=lambda tick, data: checks.append(sim.sole_forces()))
    np.testing.assert_allclose(np.array(checks)[:, :2], result.foot_force, atol=1e-9)
    np.testing.assert_allclose(np.array(checks)[:, 2:], result.cop, atol=1e-12)
    assert result.steps > 0


def test_a_walk_records_torques_within_the_servo_limits(nao_sim, nao):
    result = nao_sim.run(walk_program(nao, default_params(nao)).program, 1.0)
    assert (np.abs(result.torques) <= result.torque_limits * (1 + 1e-9)).all()
    assert 0 < result.peak_torque_ratio <= 1.0 + 1e-9
    assert result.energy_j > 0


def test_a_program_naming_joints_the_robot_lacks_is_a_one_line_error(nao_sim):
    program = JointProgram(np.array([0.0, 1.0]), ("LKneePitch", "LToe"), np.zeros((2, 2)))
    with pytest.raises(GaitforgeError, match="the trajectory names joints robot 'nao' lacks: LToe"):
        nao_sim.run(program, 1.0)


def test_a_controller_can_change_the_servo_targets_each_tick(nao_sim, nao):
    knee = nao_sim.act_index["LKneePitch"]
    seen = []

    def bend(tick, data):
        seen.append(float(data.ctrl[knee]))
        data.ctrl[knee] = 0.5

    result = nao_sim.run(constant_program(nao.leg_joint_names, [0.0] * 12), 0.5, control=bend)
    assert seen[0] == 0.0 and len(seen) == len(result.t)
    model, data = nao_sim.model, nao_sim.data
    assert data.qpos[model.jnt_qposadr[model.joint("LKneePitch").id]] > 0.3


def test_the_fall_rule_is_the_robots_and_a_run_may_name_another(nao_sim, nao):
    """A standing robot (up-vector z ≈ 1) is fallen under a rule that asks for more than upright."""
    stand = constant_program(nao.leg_joint_names, [0.0] * 12)
    assert nao.fall == FallRule(up=0.6, height=0.5)  # magmaChallenge's, the preset's
    assert nao_sim.run(stand, 0.5).falls == 0
    strict = FallRule(up=0.9999999, height=0.5)
    named = nao_sim.run(stand, 0.5, fall=strict)
    assert named.falls >= 1 and named.fall_log[0].reason == "tilt" and named.fall_log[0].t == pytest.approx(0.01)
    own = simulate(dataclasses.replace(nao, fall=strict), stand, 0.5)  # the robot's own rule by default
    assert [f.t for f in own.fall_log] == [f.t for f in named.fall_log]
