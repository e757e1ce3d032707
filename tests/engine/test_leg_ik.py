"""One leg IK (engine/leg_ik.py): FK of the solution meets the pattern's feet, ranges, reach, the protocol."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gaitforge.engine import NaoLegIK, NewtonLegIK, WalkCommand, WalkEngine, leg_ik_for
from gaitforge.engine.frame import PatternFrame
from gaitforge.engine.offline import run_open_loop
from gaitforge.errors import GaitforgeError
from gaitforge.kinematics import (
    angles_by_name,
    ankle_poses,
    foot_rotation,
    forward_kinematics,
    leg_model,
    root_from_hip,
)
from gaitforge.kinematics.rotations import rot_z, rotation_angle_between
from gaitforge.plan import default_params
from gaitforge.robot import load_robot

_FRAMES: dict = {}


def _frame(name: str) -> tuple:
    """(robot, a pattern frame): the engine's walk forward with a gentle turn, then a side step; cached."""
    if name not in _FRAMES:
        robot = load_robot(name)
        params = default_params(robot)
        engine = WalkEngine(robot, params)
        v = params.step_length / params.period  # half the gait's own speed: well inside the legs' reach
        lim = engine.limits
        turn, side = WalkCommand(v, 0.0, 0.3 * lim.max_vyaw), WalkCommand(0.0, 0.4 * lim.max_vy, 0.0)
        walk = run_open_loop(engine, lambda t: turn if t < 3.0 else side, 6.0, 0.02)
        _FRAMES[name] = (robot, walk.frame)
    return _FRAMES[name]


def _fk(robot, frame: PatternFrame, angles: np.ndarray):
    """FK with the root placed as the IK places it (upright, yawed with the hip)."""
    root_rot = rot_z(frame.hip_yaw)
    root = root_from_hip(robot, frame.hip, root_rot)
    poses = forward_kinematics(robot, angles_by_name(robot, angles), root, root_rot)
    return ankle_poses(robot, poses)


def _assert_feet_met(robot, frame: PatternFrame, angles: np.ndarray, tol: float) -> None:
    """FK of ``angles`` puts each ankle point and foot rotation where ``frame`` asks, within ``tol`` (m, rad)."""
    got = _fk(robot, frame, angles)
    for side, ankle, pitch, yaw in (("left", frame.lankle, frame.lpitch, frame.lyaw),
                                    ("right", frame.rankle, frame.rpitch, frame.ryaw)):  # fmt: skip
        position, rotation = got[side]
        assert np.abs(position - ankle).max() < tol
        assert rotation_angle_between(rotation, foot_rotation(pitch, 0.0, yaw)).max() < tol


def _ranges(robot):
    names = robot.leg_joint_names
    return np.array([robot.joint(n).range[0] for n in names]), np.array([robot.joint(n).range[1] for n in names])


def test_leg_ik_for_picks_the_solver_the_legs_allow():
    for name in ("nao", "nao-simspark", "nao-thesis"):
        assert isinstance(leg_ik_for(load_robot(name)), NaoLegIK)
    k1 = load_robot("K1")
    assert isinstance(leg_ik_for(k1), NewtonLegIK)
    assert not leg_model(k1, "left").closed_form


def test_leg_ik_for_chooses_as_the_planned_walks_do(tmp_path):
    """The engine's choice is :func:`~gaitforge.kinematics.leg_angles.leg_method`'s: ``shared`` (closed form)
    → NaoLegIK, else Newton — also for closed-form legs without the HipYawPitch pair."""
    import gaitforge.robot as robots  # noqa: PLC0415
    from gaitforge.kinematics.leg_angles import leg_method  # noqa: PLC0415

    for name in ("nao", "nao-simspark", "nao-thesis", "K1", "T1"):  # K1 and T1 need rcsssmj, as above
        robot = load_robot(name)
        assert isinstance(leg_ik_for(robot), NaoLegIK) == (leg_method(robot) == "shared")
    preset = robots.__file__.replace("__init__.py", "presets/nao-thesis.json")
    renamed = tmp_path / "renamed.json"
    renamed.write_text(open(preset).read().replace("HipYawPitch", "HipYaw"))
    robot = load_robot(str(renamed))
    assert leg_method(robot) == "analytic" and isinstance(leg_ik_for(robot), NewtonLegIK)


@pytest.mark.parametrize("name", ["nao", "nao-simspark", "nao-thesis"])
def test_closed_form_fk_meets_the_ankle_targets(name):
    """Nao family: the ankle points and the soles' normals exactly; both HipYawPitch joints at one angle."""
    robot, frame = _frame(name)
    ik = leg_ik_for(robot)
    angles = ik.solve(frame)
    assert angles.shape == (len(frame), 12)
    assert ik.pulled_in == 0 and ik.clipped == 0
    got = _fk(robot, frame, angles)
    for side, ankle, pitch, yaw in (("left", frame.lankle, frame.lpitch, frame.lyaw),
                                    ("right", frame.rankle, frame.rpitch, frame.ryaw)):  # fmt: skip
        position, rotation = got[side]
        assert np.abs(position - ankle).max() < 1e-9, side
        target = foot_rotation(pitch, 0.0, yaw)
        normal_error = np.linalg.norm(rotation[:, :, 2] - target[:, :, 2], axis=1)
        assert normal_error.max() < 1e-9, side
        # The foot's yaw about its normal is what the one shared joint gives: the two legs would need
        # slightly different HipYawPitch angles (and SimSpark's allows only toes out), so a turning
        # foot's yaw is off by up to ~3° (measured 0.029 rad on nao, 0.050 on nao-simspark).
        yaw_error = rotation_angle_between(rotation, target)
        assert yaw_error.max() < 0.06, side
        # (a pitched foot on a rolled leg needs some HipYawPitch too, so exact only with both feet flat)
        flat = (np.abs(frame.lyaw) < 1e-12) & (np.abs(frame.ryaw) < 1e-12) & (frame.lpitch == 0) & (frame.rpitch == 0)
        assert flat.sum() > 10 and yaw_error[flat].max() < 1e-9
    names = robot.leg_joint_names
    hyp = angles[:, names.index("LHipYawPitch")], angles[:, names.index("RHipYawPitch")]
    assert np.array_equal(hyp[0], hyp[1])
    assert np.abs(hyp[0]).max() > 0.01  # the turn really used it


@pytest.mark.parametrize("name", ["nao", "K1"])
def test_fk_of_ik_meets_the_ankle_targets(name):
    """Every leg IK places the ankle points where the pattern asks (1e-6 m), for a walk well inside the
    legs' reach: the closed form for the Nao, Newton for the K1."""
    robot, frame = _frame(name)
    ik = leg_ik_for(robot)
    angles = ik.solve(frame)
    got = _fk(robot, frame, angles)
    for side, ankle in (("left", frame.lankle), ("right", frame.rankle)):
        error = np.linalg.norm(got[side][0] - ankle, axis=1)
        assert error.max() < 1e-6, (
            f"{side} ankle misses its target by up to {error.max() * 1e3:.1f} mm "
            f"(median {np.median(error) * 1e3:.1f} mm; {ik.pulled_in} targets pulled in, {ik.clipped} clipped)"
        )
    assert ik.pulled_in == 0


def test_newton_meets_the_full_foot_rotation_where_reachable():
    """Newton on the K1 with the hip lowered so every target is inside any reach bound: the exact pose."""
    robot, frame = _frame("K1")
    ahead = frame.t < 3.0  # the forward walk with a turn (the side step would need more ankle roll lowered)
    part = PatternFrame(*(getattr(frame, field)[ahead] for field in PatternFrame.__dataclass_fields__))
    low = dataclasses.replace(part, hip=part.hip - np.array([0.0, 0.0, 0.04]))
    ik = NewtonLegIK(robot)
    angles = ik.solve(low)
    assert ik.pulled_in == 0 and ik.clipped == 0
    _assert_feet_met(robot, low, angles, 1e-9)


@pytest.mark.parametrize("name", ["nao", "nao-simspark", "K1"])
def test_solutions_are_within_the_joint_ranges(name):
    robot, frame = _frame(name)
    low, high = _ranges(robot)
    # Also for feet pushed far sideways and ahead, where a free solution would leave the ranges.
    wild = dataclasses.replace(frame, lankle=frame.lankle + np.array([0.06, 0.08, 0.0]),
                               rankle=frame.rankle - np.array([0.06, 0.08, 0.0]))  # fmt: skip
    for f in (frame, wild):
        angles = leg_ik_for(robot).solve(f)
        assert np.isfinite(angles).all()
        assert (angles >= low - 1e-12).all() and (angles <= high + 1e-12).all()
    ik = leg_ik_for(robot)
    ik.solve(wild)
    assert ik.clipped + ik.pulled_in > 0  # ... and those were counted


@pytest.mark.parametrize("name", ["nao", "nao-thesis", "nao-simspark"])
def test_unreachable_targets_are_pulled_in_and_counted(name):
    robot, frame = _frame(name)
    n = 20
    f = PatternFrame(*(getattr(frame, field)[:n] for field in PatternFrame.__dataclass_fields__))
    high = dataclasses.replace(f, hip=f.hip + np.array([0.0, 0.0, 0.15]))  # the hip far above the leg's reach
    ik = leg_ik_for(robot)
    angles = ik.solve(high)  # no exception
    assert np.isfinite(angles).all()
    assert ik.pulled_in == 2 * n
    got = _fk(robot, high, angles)
    root_rot = rot_z(high.hip_yaw)
    root = root_from_hip(robot, high.hip, root_rot)
    for side, target in (("left", high.lankle), ("right", high.rankle)):
        model = leg_model(robot, side)
        hip = root + np.einsum("nij,j->ni", root_rot, model.hip)
        reached = got[side][0]
        # Pulled toward the hip: nearer than the target, and (nearly) on the line from the hip to it.
        assert (np.linalg.norm(reached - hip, axis=1) < np.linalg.norm(target - hip, axis=1) - 0.05).all()
        along = (target - hip) / np.linalg.norm(target - hip, axis=1)[:, None]
        off_line = np.linalg.norm(np.cross(reached - hip, along), axis=1)
        assert off_line.max() < 0.02
    # The knee is then (almost) straight, at most the joints allow.
    low, top = _ranges(robot)
    assert (angles >= low - 1e-12).all() and (angles <= top + 1e-12).all()


@pytest.mark.parametrize("name", ["nao", "nao-simspark", "nao-thesis", "K1"])
@pytest.mark.parametrize("axes", [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (0.5, -1, -1)])
def test_commands_at_the_limits_need_no_clipping(name, axes):
    """A command at the robot's own walk limits asks only what the legs can do: no foot target beyond
    the reach, no joint beyond its range (walk_limits derives the sideways limit from the legs' reach)."""
    robot = load_robot(name)
    params = default_params(robot)
    engine = WalkEngine(robot, params)
    lim = engine.limits
    fx, fy, fyaw = axes
    command = WalkCommand(fx * (lim.max_vx if fx > 0 else lim.max_vx_back), fy * lim.max_vy, fyaw * lim.max_vyaw)
    run_open_loop(engine, lambda t: command, 6.0, 0.02)
    report = engine.report
    assert (report.ik_pulled_in, report.ik_clipped_samples, report.ik_failures) == (0, 0, 0), (
        f"{command}: {report.ik_pulled_in} foot targets pulled in, {report.ik_clipped_samples} samples clipped"
    )


def test_newton_reports_an_unreachable_target_in_one_line():
    """Newton has no single reach to pull a target to: it says which sample it could not reach."""
    robot, frame = _frame("K1")
    high = dataclasses.replace(frame, hip=frame.hip + np.array([0.0, 0.0, 0.15]))
    with pytest.raises(GaitforgeError) as info:
        NewtonLegIK(robot).solve(high)
    assert "K1" in str(info.value) and "reach" in str(info.value) and "\n" not in str(info.value)


class _RaisedHip:
    """A LegIK that raises the hip out of the legs' reach for a while (a body lifted off the floor)."""

    def __init__(self, inner, start: float, end: float, dz: float = 0.15) -> None:
        self.inner, self.robot, self.start, self.end, self.dz = inner, inner.robot, start, end, dz

    @property
    def clipped(self) -> int:
        return self.inner.clipped

    @property
    def pulled_in(self) -> int:
        return self.inner.pulled_in

    def solve(self, frame: PatternFrame) -> np.ndarray:
        lift = ((frame.t >= self.start) & (frame.t < self.end))[:, None] * np.array([0.0, 0.0, self.dz])
        return self.inner.solve(dataclasses.replace(frame, hip=frame.hip + lift))


@pytest.mark.parametrize("name", ["nao", "K1"])
def test_engine_never_raises_on_unreachable_targets_and_counts_them(name):
    robot = load_robot(name)
    params = default_params(robot)
    engine = WalkEngine(robot, params, ik=_RaisedHip(leg_ik_for(robot), 1.5, 2.5))
    low, high = _ranges(robot)
    for _ in range(200):
        targets = engine.step(0.02, WalkCommand(0.05, 0.0, 0.0))
        assert np.isfinite(targets.angles).all()
        assert (targets.angles >= low - 1e-12).all() and (targets.angles <= high + 1e-12).all()
    report = engine.report
    assert report.ik_pulled_in + report.ik_failures > 0
    assert engine.walking and report.steps >= 4  # and it walks on


def test_the_pulled_in_and_clipped_counts_accumulate():
    robot, frame = _frame("nao")
    ik = NaoLegIK(robot)
    bad = dataclasses.replace(frame, hip=frame.hip + np.array([0.0, 0.0, 0.2]))
    ik.solve(bad)
    first = ik.pulled_in
    ik.solve(bad)
    assert ik.pulled_in == 2 * first == 4 * len(frame)


@pytest.mark.parametrize("name", ["nao", "nao-simspark", "nao-thesis"])
def test_the_paired_solve_is_the_one_leg_solvers_with_the_same_counts(name):
    """NaoLegIK.solve (both legs at once, kinematics.ik_paired) against solve_general (one leg at a time):
    the same angles to rounding and the same pulled-in and clipped counts — turning and side-stepping, walking
    straight (HipYawPitch held at 0), and with feet pushed beyond the reach and the ranges."""
    robot, frame = _frame(name)
    engine = WalkEngine(robot, default_params(robot))
    straight = run_open_loop(engine, lambda t: WalkCommand(0.05, 0.0, 0.0), 3.0, 0.02).frame
    assert np.abs(straight.lyaw - straight.hip_yaw).max() < 1e-12  # (the held-at-0 path)
    wild = dataclasses.replace(frame, lankle=frame.lankle + np.array([0.06, 0.08, 0.0]),
                               rankle=frame.rankle - np.array([0.06, 0.08, 0.05]))  # fmt: skip
    high = dataclasses.replace(frame, hip=frame.hip + np.array([0.0, 0.0, 0.15]))
    for f in (frame, straight, wild, high):
        paired, general = NaoLegIK(robot), NaoLegIK(robot)
        got, want = paired.solve(f), general.solve_general(f)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
        assert (paired.pulled_in, paired.clipped) == (general.pulled_in, general.clipped)
    assert paired.pulled_in > 0 and NaoLegIK(robot).paired is not None


def test_solvers_of_one_robot_share_what_they_derive_from_it_but_not_their_counts():
    """An engine per walk: the second solver of a robot reuses the first one's ranges, hip offset and paired
    closed form (read-only), and keeps its own clip and pull-in counts."""
    robot = load_robot("nao")
    first, second = NaoLegIK(robot), NaoLegIK(robot)
    assert first.paired is second.paired is not None and first.low is second.low
    assert not first.low.flags.writeable and not first.hip_offset.flags.writeable
    wide = first.clip(np.tile(first.high + 0.1, (3, 1)))
    assert first.clipped == 3 and second.clipped == 0 and (wide == first.high).all()
    other = NaoLegIK(load_robot("nao-simspark"))
    assert other.paired is not first.paired and not np.array_equal(other.low, first.low)


def test_the_warm_start_interpolation_is_np_interp_column_by_column():
    from gaitforge.engine.leg_ik import _interpolated  # noqa: PLC0415

    rng = np.random.default_rng(5)
    xs = np.sort(rng.uniform(0.0, 1.0, 9))
    rows = rng.normal(size=(9, 12))
    x = np.linspace(-0.2, 1.2, 40)  # beyond both ends too: held there
    want = np.column_stack([np.interp(x, xs, rows[:, j]) for j in range(12)])
    np.testing.assert_allclose(_interpolated(x, xs, rows), want, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(_interpolated(x[:3], xs[:1], rows[:1]), np.repeat(rows[:1], 3, axis=0))


def test_newton_from_the_same_phase_takes_one_step_and_still_meets_the_feet(monkeypatch):
    """Walking on, each step's table is solved warm from the last one at its phase and takes one unchecked Newton
    step (``WARM_LAST_STEP_BELOW``) where the first, cold, takes several; the feet still within 1e-5 m and rad."""
    import gaitforge.kinematics.ik_newton as ik_newton  # noqa: PLC0415
    from gaitforge.gaits import SERVER_GAITS, gait_path  # noqa: PLC0415
    from gaitforge.plan.params import resolve_params  # noqa: PLC0415

    robot = load_robot("K1")
    params = resolve_params(robot, str(gait_path(SERVER_GAITS["rcssservermj", "K1"])))  # steps between the cycles
    evaluations = []
    original = ik_newton.newton_iterate

    def counted(fk, *args, **kwargs):
        evaluations.append(0)
        return original(lambda q: (evaluations.__setitem__(-1, evaluations[-1] + 1), fk(q))[1], *args, **kwargs)

    monkeypatch.setattr(ik_newton, "newton_iterate", counted)
    engine = WalkEngine(robot, params)
    command = WalkCommand(params.step_length / params.period, 0.0, 0.0)
    for _ in range(200):
        engine.step(0.02, command)
    assert evaluations[0] > 1 and len(evaluations) > 10 and set(evaluations[-6:]) == {1}, evaluations
    _, _, frame, angles, _ = engine._table
    _assert_feet_met(robot, frame, angles, 1e-5)
