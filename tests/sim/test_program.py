"""Joint programs: interpolation, the looped gait cycle, holding, the rest pose, walks made playable."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot
from gaitforge.sim.program import JointProgram, constant_program, program_from_plan, repeated_cycle, walk_program


def test_a_walk_program_repeats_one_gait_cycle(nao):
    walk = walk_program(nao, default_params(nao))
    program = walk.program
    start, end = program.loop
    assert end - start == pytest.approx(walk.plan.params.period)
    tau = np.array([start + 0.1, start + 0.1 + (end - start), start + 0.1 + 5 * (end - start)])
    targets = program.at(tau)
    np.testing.assert_allclose(targets[1], targets[0], atol=1e-9)
    np.testing.assert_allclose(targets[2], targets[0], atol=1e-9)
    assert walk.ik_method == "shared"  # the Nao's shared HipYawPitch motor




def test_without_a_loop_the_program_interpolates_and_then_holds_its_last_pose():
    program = JointProgram(np.array([0.0, 1.0, 2.0]), ("a", "b"), np.array([[0.0, 0.0], [1.0, -1.0], [3.0, 1.0]]))
    np.testing.assert_allclose(program.at(np.array([0.5, 1.5, 2.0, 9.0])), [[0.5, -0.5], [2.0, 0.0], [3, 1], [3, 1]])
    np.testing.assert_array_equal(program.first_pose, [0.0, 0.0])
    held = constant_program(("a",), [0.25])
    np.testing.assert_array_equal(held.at(np.array([0.0, 100.0])), [[0.25], [0.25]])


def test_a_looped_program_wraps_later_times_into_its_window():
    program = JointProgram(np.array([0.0, 1.0, 2.0, 3.0]), ("a",), np.array([[5.0], [0.0], [1.0], [0.0]]), (1.0, 3.0))
    np.testing.assert_allclose(program.at(np.array([0.5, 2.0, 4.0, 6.5])), [[2.5], [1.0], [1.0], [0.5]])


@pytest.mark.parametrize(
    ("t", "angles", "loop", "message"),
    [
        ([0.0, 1.0], [[0.0]], None, "expected t"),
        ([0.0, 0.0], [[0.0], [1.0]], None, "times must increase"),
        ([0.0, 1.0], [[0.0], [math.nan]], None, "angles must be finite"),
        ([0.0, 1.0], [[0.0], [1.0]], (0.5, 2.0), "loop"),
    ],
)
def test_a_malformed_program_is_a_one_line_error(t, angles, loop, message):
    with pytest.raises(GaitforgeError, match=message) as info:
        JointProgram(np.array(t), ("a",), np.array(angles), loop)
    assert "\n" not in str(info.value)


def test_from_trajectory_reads_any_object_with_times_names_and_angles():
    traj = SimpleNamespace(t=[0.0, 1.0], names=["a", "b"], angles=[[0.0, 1.0], [2.0, 3.0]])
    program = JointProgram.from_trajectory(traj, loop=(0.0, 1.0))
    assert program.names == ("a", "b") and program.loop == (0.0, 1.0) and program.angles.shape == (2, 2)


def test_the_rest_pose_hangs_the_nao_arms_and_leaves_the_legs_to_the_program(nao):
    pose = nao.rest_pose
    assert pose["LShoulderPitch"] == pytest.approx(math.pi / 2) and pose["RShoulderPitch"] == pytest.approx(math.pi / 2)
    assert not set(pose) & set(nao.leg_joint_names)


def test_an_unlooped_walk_plays_its_steps_once(nao):
    walk = walk_program(nao, default_params(nao, steps=4), loop=False)
    assert walk.program.loop is None and walk.plan.params.steps == 4
    assert walk.program.t[-1] == pytest.approx(walk.plan.times()[-1])
    assert walk.program.names == nao.leg_joint_names and walk.ik_max_error < 1e-6


def test_program_from_plan_plays_a_plan_once_or_loops_its_cycle():
    robot = load_robot("nao")
    params = default_params(robot, steps=8)
    plan = plan_walk(robot, params)
    once = program_from_plan(robot, plan)
    assert once.program.loop is None and np.array_equal(once.program.t, plan.times())
    start, period = repeated_cycle(plan, params.period)
    assert start == plan.footsteps[2].heel_off and period == params.period
    looped = program_from_plan(robot, plan, cycle=(start, period), dt=params.dt)
    assert looped.program.loop == (start, start + period)
    assert looped.program.t[-1] == pytest.approx(start + period) and np.diff(looped.program.t).max() <= params.dt + 1e-9
    # the same plan and IK: before the cycle both sample every dt from 0, so their angles agree there
    n = int(start / params.dt) - 1
    assert np.allclose(looped.program.t[:n], once.program.t[:n])
    assert np.allclose(looped.program.angles[:n], once.program.angles[:n], atol=1e-9)


@pytest.mark.parametrize("ik", ["auto", "analytic"])
def test_a_program_plays_the_one_paths_angles_and_reports_its_method(ik):
    """The program's legs are walk_angles' (kinematics.leg_angles.solve_legs with MuJoCo's solver), as the
    push test's walks are (sim.push_walk plays plans by this program_from_plan)."""
    from gaitforge.sim.numeric_ik import walk_angles  # noqa: PLC0415
    from gaitforge.sim.push_walk import walk_for  # noqa: PLC0415

    robot = load_robot("nao-simspark")
    params = default_params(robot, steps=4)
    plan = plan_walk(robot, params)
    walk = program_from_plan(robot, plan, ik=ik)
    solved = walk_angles(robot, plan.sample(plan.times()), ik)
    assert np.array_equal(walk.program.angles, solved.angles)
    assert (walk.ik_method, walk.ik_clipped, walk.ik_foot_yaw) == (solved.method, solved.clipped, solved.foot_yaw)
    assert walk.ik_method == ("shared" if ik == "auto" else "analytic") and (walk.ik_clipped > 0) == (ik != "auto")
    pushed = walk_for(robot, params, "spline", 1.0, ik=ik)
    again = program_from_plan(robot, pushed.plan, ik=ik)
    assert np.array_equal(pushed.program.angles, again.program.angles) and pushed.ik_method == walk.ik_method
