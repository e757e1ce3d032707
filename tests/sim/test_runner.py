"""The simulation loop's mechanics: standing, falls and resets, step counting, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params
from gaitforge.sim.runner import (
    JointProgram,
    Simulator,
    StepCounter,
    constant_program,
    count_touchdowns,
    simulate,
    walk_program,
)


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


def test_steps_are_counted_on_a_scripted_contact_sequence():
    both, left, right, air = (1, 1), (1, 0), (0, 1), (0, 0)
    script = ([both] * 5 + [left] * 10 + [both] * 3 + [right] * 10 + [both] * 2 + [left] * 1 + [both] + [air] * 3
              + [both])
    events = count_touchdowns(np.array(script, dtype=bool), min_air_ticks=2)
    # right lands at 15, left at 28; the one-tick lift at 30 is a bounce; both land at 35 after a flight.
    assert events == [(15, 1), (28, 0), (35, 0), (35, 1)]
    counter = StepCounter(2)
    counter.reset(True, False)
    assert counter.update(False, False) == [] and counter.update(True, True) == [1]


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


def test_a_walk_program_repeats_one_gait_cycle(nao):
    walk = walk_program(nao, default_params(nao))
    program = walk.program
    start, end = program.loop
    assert end - start == pytest.approx(walk.plan.params.period)
    tau = np.array([start + 0.1, start + 0.1 + (end - start), start + 0.1 + 5 * (end - start)])
    targets = program.at(tau)
    np.testing.assert_allclose(targets[1], targets[0], atol=1e-9)
    np.testing.assert_allclose(targets[2], targets[0], atol=1e-9)
    assert walk.ik_method == "coupled"  # the Nao's shared HipYawPitch motor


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
