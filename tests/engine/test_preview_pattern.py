"""The walk engine's preview-control pattern (engine.preview_pattern): ZMP inside the feet, C² joins, start/stop."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.engine import STOP, Sensors, WalkCommand, WalkEngine
from gaitforge.engine.footsteps import Pose2
from gaitforge.engine.frame import PatternFrame
from gaitforge.engine.offline import straight_walk, to_cartesian
from gaitforge.engine.preview_pattern import DeepestPoints, PreviewPattern, convex_hull
from gaitforge.errors import GaitforgeError
from gaitforge.plan.params import resolve_params
from gaitforge.plan.support_region import support_regions
from gaitforge.robot import load_robot
from gaitforge.stability.judge import judge_trajectory
from gaitforge.stability.margin import signed_margin

DT = 0.01


@pytest.fixture(scope="module")
def nao():
    robot = load_robot("nao")
    return robot, resolve_params(robot).replace(steps=10)


def _play(engine: WalkEngine, schedule, duration: float):
    """Step ``engine`` at DT; the frames, the angles, the current plan's ZMP reference and the segment joins."""
    frames, angles, refs, joins = [], [], [], []
    segment = engine.pattern.segment
    for k in range(int(round(duration / DT))):
        t = k * DT
        angles.append(engine.step(DT, schedule(t)).angles)
        frames.append(engine.frame)
        if isinstance(engine.pattern, PreviewPattern):
            refs.append(engine.pattern.zmp_reference(np.array([t]))[0])
        if engine.pattern.segment is not segment:  # a new step, or the rest of one re-planned at t (a new command)
            new = engine.pattern.segment
            at = t if new.t0 == segment.t0 else new.t0
            joins.append((segment.state(at), new.state(at), at != new.t0))
            segment = new
    return PatternFrame.concat(frames), np.array(angles), np.array(refs), joins


def _switching(speed: float, turn: float = 0.2):
    """Straight, turn, side step, straight (turning) again, stop: each change mid-step."""
    plan = [(0.0, WalkCommand(speed, 0, 0)), (2.13, WalkCommand(0, 0, turn)), (3.71, WalkCommand(0, 0.02, 0)),
            (5.29, WalkCommand(-speed / 2, 0, turn / 2)), (6.87, STOP)]  # fmt: skip
    return lambda t: [c for start, c in plan if t >= start][-1]


def test_the_pattern_is_chosen_by_name_or_by_the_gait(nao):
    robot, params = nao
    assert isinstance(WalkEngine(robot, params, pattern="preview").pattern, PreviewPattern)
    assert isinstance(WalkEngine(robot, params.replace(extra={"pattern": 1.0})).pattern, PreviewPattern)
    assert WalkEngine(robot, params).pattern_name == "spline"


@pytest.mark.parametrize("bad", ["zmp", 2.0, True])
def test_a_bad_pattern_is_a_clear_error(nao, bad):
    robot, params = nao
    with pytest.raises(GaitforgeError, match=f"unknown pattern {bad!r}"):
        WalkEngine(robot, params, pattern=bad)
    with pytest.raises(GaitforgeError, match="choose from spline, preview"):
        WalkEngine(robot, params.replace(extra={"pattern": bad}))


def test_the_zmp_reference_stays_inside_the_soles(nao):
    robot, params = nao
    engine = WalkEngine(robot, params, pattern="preview")
    # no turn: the judged regions take the soles as facing +x
    frame, _, refs, _ = _play(engine, _switching(2 * params.step_length / params.period, turn=0.0), 10.0)
    foot = robot.leg_geometry().foot
    regions = support_regions(foot, frame.lankle, frame.rankle, frame.lpitch, frame.rpitch, frame.lcontact,
                              frame.rcontact)  # fmt: skip
    margin = signed_margin(regions, refs)
    assert np.abs(frame.hip_yaw).max() < 1e-9 and margin.min() > 0.005, margin.min()


def test_the_planned_zmp_of_a_straight_walk_is_inside_the_support_region(nao):
    robot, params = nao
    for pattern, inside in (("preview", True), ("spline", False)):
        walk = straight_walk(robot, params, pattern=pattern)
        margin = judge_trajectory(robot, to_cartesian(robot, walk.frame)).margin
        assert bool(margin.min() > 0) is inside, (pattern, margin.min())
        assert not walk.engine.walking


def test_every_join_is_c2_and_no_joint_jumps_when_the_command_changes(nao):
    robot, params = nao
    schedule = _switching(2 * params.step_length / params.period)
    frame, angles, _, joins = _play(WalkEngine(robot, params, pattern="preview"), schedule, 10.0)
    assert len(joins) >= 14 and sum(mid for _, _, mid in joins) >= 3  # the command changed mid-step 4 times
    for before, after, _ in joins:  # the CoM's (x, y) position, velocity and acceleration at each join
        assert np.allclose(np.array(before[:2]), np.array(after[:2]), atol=1e-9)
    spline_frame, spline_angles, _, _ = _play(WalkEngine(robot, params), schedule, 10.0)

    def jumps(a: np.ndarray, order: int) -> float:  # a jump of the order-1-th derivative shows in the order-th
        return float(np.abs(np.diff(a, order, axis=0)).max())

    # the joints' velocity jumps no more than the splines' (the swing, shared, sets it), the hip's far less
    assert jumps(angles, 2) < 1.1 * jumps(spline_angles, 2)
    assert jumps(frame.hip[:, :2], 3) < 0.5 * jumps(spline_frame.hip[:, :2], 3)


def test_it_starts_from_standing_and_stops_to_standing(nao):
    robot, params = nao
    engine = WalkEngine(robot, params, pattern="preview")
    spline = WalkEngine(robot, params)
    stand = engine.stand_angles()
    assert np.allclose(stand, spline.stand_angles(), atol=1e-9)
    frame, angles, _, _ = _play(engine, _switching(2 * params.step_length / params.period), 10.0)
    assert np.allclose(angles[0], stand, atol=1e-9) and engine.standing
    middle = (frame.lankle[-1, :2] + frame.rankle[-1, :2]) / 2
    assert np.allclose(frame.hip[-1, :2], middle, atol=1e-6)
    assert np.abs(np.diff(frame.hip[-20:, :2], axis=0)).max() < 1e-9  # at rest, not creeping
    hip_speed = np.linalg.norm(np.diff(frame.hip[:, :2], axis=0), axis=1) / DT
    assert hip_speed.max() < 0.5


def test_the_preview_pattern_is_deterministic(nao):
    robot, params = nao
    runs = [_play(WalkEngine(robot, params, pattern="preview"), _switching(0.1), 6.0)[1] for _ in range(2)]
    assert np.array_equal(runs[0], runs[1])


def test_the_hull_is_counter_clockwise():
    hull = convex_hull([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.5, 0.5)])
    x, y = hull[:, 0], hull[:, 1]
    assert len(hull) == 4 and 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) == pytest.approx(1.0)


def test_a_region_without_area_leaves_the_deepest_point_to_the_others():
    """Both feet in the air (a quick step under a push) make an empty support region: no crash, the other
    region's deepest point, or with none the left foot's ankle point."""
    square = np.array([[0.0, 0.0], [0.2, 0.0], [0.2, 0.1], [0.0, 0.1]])
    deepest = DeepestPoints()
    frame = Pose2(0.05, 0.02, 0.3)
    assert deepest(frame, np.zeros((0, 2)), square) == pytest.approx([0.1, 0.05], abs=1e-9)
    assert deepest(frame, square, np.zeros((0, 2))) == pytest.approx([0.1, 0.05], abs=1e-9)
    assert deepest(frame, np.zeros((0, 2)), np.zeros((0, 2))) == pytest.approx([0.05, 0.02], abs=1e-12)


def test_a_gait_whose_swing_the_engine_re_times_re_plans_at_step_boundaries_only(nao):
    """The engine re-times the swing (extra.max_joint_speed) only in a table made at a step's start: re-planned
    in flight, the re-timed swing would jump to the plan's (K1 fell at every stop in rcssservermj so)."""
    robot, params = nao
    schedule = _switching(2 * params.step_length / params.period)
    capped = params.replace(extra={"max_joint_speed": 2.5})
    peaks = {}
    for in_flight in (False, True):
        engine = WalkEngine(robot, capped, pattern="preview")
        assert engine.pattern.follows_in_flight is False
        engine.pattern.follows_in_flight = in_flight  # True: as before, re-planned mid-step at each change
        _, angles, _, joins = _play(engine, schedule, 10.0)
        assert sum(mid for _, _, mid in joins) == (4 if in_flight else 0)
        peaks[in_flight] = float((np.abs(np.diff(angles, axis=0)) / DT)[200:].max())
    assert peaks[False] < 0.8 * peaks[True], peaks  # the swing's jump when re-planned in flight
    assert WalkEngine(robot, params, pattern="preview").pattern.follows_in_flight is True


def _pushed_walk(robot, params, push: float, at: float = 2.05, seconds: float = 3.2):
    """The preview pattern with the step stabiliser on a body that moves as planned plus ``push`` (m/s forward)
    from ``at`` s: the engine, and for each step (support ankle x, the plan's reference x in the middle of the
    step, its CoM states at the step's start and end, its CoM x in the middle)."""
    engine = WalkEngine(robot, params, pattern="preview", step_adjust=True)
    dt, last, plans, segment = 0.01, None, [], None
    go = WalkCommand(2 * params.step_length / params.period, 0, 0)
    for k in range(int(seconds / dt)):
        velocity = (0.0, 0.0, 0.0)
        if last is not None:
            planned = (engine.frame.hip[0, :2] - last) / dt
            velocity = (planned[0] + (push if k * dt >= at else 0.0), planned[1], 0.0)
        if k:
            last = engine.frame.hip[0, :2].copy()
        engine.step(dt, go, Sensors(velocity=velocity))
        if engine.pattern.segment is not segment and engine.step_log:
            segment = engine.pattern.segment
            step = engine.step_log[-1][1]
            t_mid = (segment.t0 + segment.t1) / 2
            middle = engine.pattern.zmp_reference(np.array([t_mid]))[0, 0]
            plans.append((step.support.x, middle, segment.state(segment.t0), segment.state(segment.t1),
                          segment.state(t_mid)[0][0]))
    return engine, plans


def test_a_landing_moved_in_flight_is_the_next_step_s_support_and_the_com_follows_it(nao):
    """The step stabiliser moves a swing's landing in flight: in the next step the ZMP reference stands on the
    sole where it landed (not where it was planned: before session 15 it stood where planned, a push's capture
    step's length behind), and the planned CoM, C² at the join, is over that foot by the step's middle where an
    unpushed walk's is over its own."""
    robot, params = nao
    plain, plain_plans = _pushed_walk(robot, params, 0.0)
    engine, plans = _pushed_walk(robot, params, 0.5)
    assert engine.report.steps_adjusted >= 1
    ends, plain_ends = ([s.end.x for _, s in e.step_log] for e in (engine, plain))
    moved = next(i for i, (a, b) in enumerate(zip(ends, plain_ends)) if abs(a - b) > 1e-6)
    shift = ends[moved] - plain_ends[moved]
    assert shift > 0.01  # the push moved the landing forward by more than 1 cm
    k = next(i for i, p in enumerate(plans) if abs(p[0] - ends[moved]) < 1e-12)  # the step standing on it
    support, middle, start, end, com_middle = plans[k]
    plain_support, plain_middle, _, plain_end, plain_com_middle = plain_plans[k]
    assert middle - support == pytest.approx(plain_middle - plain_support, abs=1e-3)  # on the sole as it landed
    assert np.allclose(np.array(plans[k - 1][3][:2]), np.array(start[:2]), atol=1e-9)  # C² at the join
    assert com_middle - support == pytest.approx(plain_com_middle - plain_support, abs=0.15 * shift)
    assert end[0][0] - support == pytest.approx(plain_end[0][0] - plain_support, abs=0.15 * shift)


def test_the_com_trim_holds_the_hip_back_by_it(nao):
    robot, params = nao
    trimmed = params.replace(extra={"preview_com_trim": 0.02})
    base, trim = (WalkEngine(robot, p, pattern="preview") for p in (params, trimmed))
    assert trim.pattern.com_offset[0] - base.pattern.com_offset[0] == pytest.approx(0.02, abs=1e-12)
    go = WalkCommand(2 * params.step_length / params.period, 0, 0)
    hips = np.zeros((2, 300, 2))
    for e, engine in enumerate((base, trim)):
        for k in range(300):
            engine.step(DT, go)
            hips[e, k] = engine.frame.hip[0, :2]
    difference = hips[1] - hips[0]
    # standing the same; walking, the hip held back by the trim (the plan's start, from the standing CoM, takes it
    # there within a second)
    assert np.abs(difference[0]).max() < 1e-12 and np.abs(difference[:, 1]).max() < 1e-9
    assert difference[150:, 0] == pytest.approx(-0.02, abs=1e-3)
    with pytest.raises(GaitforgeError, match=r"preview_com_trim must be .*<= 0.1, got 0.5"):
        WalkEngine(robot, params.replace(extra={"preview_com_trim": 0.5}), pattern="preview")


def test_the_preview_window_and_the_single_support_shift_are_the_gaits_to_set(nao):
    robot, params = nao
    go = WalkCommand(2 * params.step_length / params.period, 0, 0)
    still = {}
    for shift in (0.1, 0.3):
        engine = WalkEngine(robot, params.replace(extra={"preview_ss_shift": shift}), pattern="preview")
        _, _, refs, _ = _play(engine, lambda t: go, 4.0)
        still[shift] = int((np.abs(np.diff(refs, axis=0)).max(axis=1) < 1e-9).sum())  # samples held at a centre
    # a flat single support holds the reference at the sole's centre for 1 - 2·shift of it: 0.8 against 0.4
    assert still[0.1] > 1.5 * still[0.3] > 0, still
    short = WalkEngine(robot, params.replace(extra={"preview_horizon": 1.0}), pattern="preview")
    assert short.pattern.gains.horizon == pytest.approx(1.0, abs=params.dt)
    assert WalkEngine(robot, params, pattern="preview").pattern.gains.horizon == pytest.approx(1.6, abs=params.dt)
    for key, bad in (("preview_horizon", 0.1), ("preview_ss_shift", 0.0), ("preview_ss_shift", 0.5)):
        with pytest.raises(GaitforgeError, match=rf"preview pattern: extra: {key} must be .*, got {bad}"):
            WalkEngine(robot, params.replace(extra={key: bad}), pattern="preview")
