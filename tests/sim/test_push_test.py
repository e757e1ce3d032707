"""The push test (gaitforge.sim.push_test and ``gaitforge push-test``)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import gaitforge as gf
from gaitforge.cli import main
from gaitforge.errors import GaitforgeError
from gaitforge.sim.push_test import (
    FallWatch,
    OnePush,
    PushTestResult,
    RobotFell,
    Trial,
    check_inputs,
    push_time,
    run_levels,
    run_push_test,
)


def test_push_times_are_seeded_in_the_window_and_shared_by_impulses():
    times = [push_time(3, d, k) for d in range(8) for k in range(10)]
    assert all(2.0 <= t <= 4.0 for t in times)
    assert len(set(times)) == len(times)
    assert push_time(3, 1, 2) == push_time(3, 1, 2)
    assert push_time(3, 1, 2) != push_time(4, 1, 2)
    assert 1.0 <= push_time(0, 0, 0, (1.0, 1.5)) <= 1.5


def test_one_push_applies_its_force_for_its_ticks_then_clears():
    class Data:
        xfrc_applied = np.zeros((3, 6))

    data = Data()
    push = OnePush(body=1, fx=30.0, fy=-10.0, first_tick=5, ticks=5)
    seen = []
    for tick in range(12):
        push(tick, data)
        seen.append(data.xfrc_applied[1, :2].copy())
    assert np.all(seen[4] == 0) and np.all(seen[5] == [30.0, -10.0]) and np.all(seen[9] == [30.0, -10.0])
    assert np.all(seen[10] == 0) and np.all(seen[11] == 0)
    assert np.all(data.xfrc_applied[[0, 2]] == 0)


def test_fall_watch_raises_when_the_clock_restarts():
    class Data:
        time = 0.0

    watch, data = FallWatch(), Data()
    for k, t in enumerate([1.0, 1.02, 1.04]):
        data.time = t
        watch(k, data)
    data.time = 0.0  # mj_resetData after a fall
    with pytest.raises(RobotFell):
        watch(3, data)
    assert watch.tick == 3


def test_inputs_are_checked():
    assert check_inputs(8, [3, 1, 2], 10, (2, 4), 3) == [1.0, 2.0, 3.0]
    for bad, match in (
        (dict(directions=0), "^directions must"),
        (dict(trials=0), "^trials must"),
        (dict(impulses=[]), "at least one"),
        (dict(impulses=[1, -1]), "positive"),
        (dict(impulses=[1, 1]), "repeated"),
        (dict(window=(4, 2)), "^push_window must"),
        (dict(survive=0), "^survive must"),
    ):
        args = dict(directions=8, impulses=[1, 2], trials=10, window=(2, 4), survive=3) | bad
        with pytest.raises(GaitforgeError, match=match):
            check_inputs(**args)


def _result(cells: dict[float, dict[float, list[bool]]], impulses, trials) -> PushTestResult:
    res = PushTestResult("nao", "spline", "none", list(cells), impulses, trials, 0, (2.0, 4.0), 3.0, 0.1)
    for d, levels in cells.items():
        for j, outcomes in levels.items():
            res.results += [Trial(d, j, k, 2.5, ok, None if ok else 3.0) for k, ok in enumerate(outcomes)]
    return res


def test_largest_impulse_survived_uses_90_percent_and_stops_early():
    ten = [True] * 10
    nine = [True] * 9 + [False]
    eight = [True] * 8 + [False] * 2
    res = _result({0.0: {1.0: ten, 2.0: nine, 3.0: eight}, 90.0: {1.0: eight}, 180.0: {1.0: ten, 2.0: ten, 3.0: ten}},
                  [1.0, 2.0, 3.0], 10)
    assert res.survived_impulse() == {0.0: 2.0, 90.0: 0.0, 180.0: 3.0}
    summary = res.summary()
    assert summary["survived_impulse_ns"] == {"0": 2.0, "90": 0.0, "180": 3.0}
    assert summary["not_run"] == {"0": [], "90": [2.0, 3.0], "180": []}
    assert summary["early_stop"] is True
    assert summary["survival"]["0"]["2"] == {"survived": 9, "trials": 10}


class _ScriptedRunner:
    """A trial runner whose outcome is a rule of direction and impulse (no simulator)."""

    def __init__(self, survives) -> None:
        self.survives, self.runs = survives, []

    def run(self, direction_deg, impulse_ns, trial, push_t):
        self.runs.append((direction_deg, impulse_ns, trial))
        ok = self.survives(direction_deg, impulse_ns, trial)
        return Trial(direction_deg, impulse_ns, trial, push_t, ok, None if ok else push_t + 0.5)


def test_levels_stop_early_per_direction_and_progress_reaches_the_total():
    res = PushTestResult("nao", "spline", "none", [0.0, 90.0, 180.0], [1.0, 2.0, 3.0], 4, 7, (2.0, 4.0), 3.0, 0.1)
    # 90°: fails at 2 N·s (2 of 4 survive); 0°: one fall in 4 at 3 N·s (< 90 %); 180°: survives everything
    def survives(d, j, k):
        return not ((d == 90.0 and j >= 2.0 and k < 2) or (d == 0.0 and j == 3.0 and k == 0))

    runner = _ScriptedRunner(survives)
    seen = []
    run_levels(res, runner, None, lambda done, total, label: seen.append((done, total)))
    assert [r[:2] for r in runner.runs[::4]] == [(0.0, 1.0), (90.0, 1.0), (180.0, 1.0), (0.0, 2.0), (90.0, 2.0),
                                                 (180.0, 2.0), (0.0, 3.0), (180.0, 3.0)]
    assert res.survived_impulse() == {0.0: 2.0, 90.0: 1.0, 180.0: 3.0}
    assert seen[-1] == (36, 36) and all(a <= b for (a, _), (b, _) in zip(seen, seen[1:]))
    pushed = {t.push_t for t in res.results if t.direction_deg == 0.0 and t.trial == 1}
    assert pushed == {push_time(7, 0, 1, (2.0, 4.0))}  # the same push phase at every impulse


@pytest.mark.slow
def test_push_test_command_end_to_end(tmp_path):
    """nao, 2 directions, a small and a huge impulse, 1 trial: the small one is survived, the huge one not."""
    out = tmp_path / "push"
    status = main(["push-test", "--robot", "nao", "--pattern", "spline", "--directions", "2", "--impulses", "0.5,12",
                   "--trials", "1", "--seed", "1", "--push-window", "2,2.5", "--survive", "1.5", "--out", str(out)])
    assert status == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["survived_impulse_ns"] == {"0": 0.5, "180": 0.5}
    assert summary["trials"] == 1 and summary["pattern"] == "spline" and summary["stabiliser"] == "none"
    assert 0.05 < summary["speed_mps"] < 0.3
    assert summary["energy_j"] > 0
    assert summary["planned_min_margin_m"] < 0  # the splines leave the support region
    falls = [t for t in summary["trial_log"] if not t["survived"]]
    assert len(falls) == 2 and all(t["impulse_ns"] == 12.0 and t["fall_t"] > t["push_t"] for t in falls)
    assert {"push.png", "gait.json", "summary.json"} <= set(summary["files"])
    assert (out / "push.png").stat().st_size > 1000
    bound = summary["capture_bound"]  # the pendulum's figures beside the measured ones
    assert set(bound["stepping_ns"]) == {"0", "180"} and bound["step_time_s"] > 0
    assert all(bound["stepping_ns"][d]["inf"] >= bound["planned_steps_ns"][d]["inf"] > 0 for d in ("0", "180"))
    # deterministic: the library gives the same trials
    again = run_push_test(gf.load_robot("nao"), gf.default_params(gf.load_robot("nao")), directions=2,
                          impulses=[0.5, 12], trials=1, seed=1, window=(2.0, 2.5), survive=1.5)
    assert [t.fall_t for t in again.results] == [t["fall_t"] for t in summary["trial_log"]]


@pytest.mark.slow
def test_processes_give_the_same_trials():
    robot = gf.load_robot("nao")
    params = gf.default_params(robot)
    kw = dict(pattern="preview", stabiliser="feedback", directions=2, impulses=[1.0, 2.5], trials=2, seed=3,
              window=(2.0, 2.5), survive=1.5)
    serial = run_push_test(robot, params, jobs=1, **kw)
    parallel = run_push_test(robot, params, jobs=2, **kw)
    assert serial.results == parallel.results
    assert serial.summary()["survived_impulse_ns"] == parallel.summary()["survived_impulse_ns"]


@pytest.mark.slow
def test_the_preview_push_gait_takes_sideways_pushes_the_spline_gait_falls_to():
    """3 N·s to the left and right at four phases of the walk where ``nao-push.json`` (the splines) falls:
    ``nao-push-preview.json`` (the preview pattern at T 0.36 s, the feet 0.12 m apart, the hip held back by
    ``preview_com_trim``; docs/balance.md, session 15) stays up at each, with the same step stabiliser."""
    from gaitforge.gaits import gait_path  # noqa: PLC0415
    from gaitforge.plan.params import resolve_params  # noqa: PLC0415
    from gaitforge.sim.push_test import TrialRunner  # noqa: PLC0415

    robot = gf.load_robot("nao")
    pushes = [(90.0, 2.70), (90.0, 2.78), (270.0, 3.02), (270.0, 3.10)]
    for name, survives in (("nao-push.json", False), ("nao-push-preview.json", True)):
        runner = TrialRunner(robot, resolve_params(robot, gait_path(name)), "engine", "step")
        assert [runner.run(d, 3.0, 0, t).survived for d, t in pushes] == [survives] * 4, name


@pytest.mark.slow
def test_the_arm_catch_holds_pushes_from_the_front_the_same_gait_falls_to_without_it():
    """3 N·s from the front (180°) at two phases where ``nao-push-preview.json`` without its arm catch falls (the
    push tips Nao back over its heels): with both arms thrown forward on the push's detection it stays up
    (engine/arm_catch.py; docs/balance.md, session 16)."""
    from gaitforge.gaits import gait_path  # noqa: PLC0415
    from gaitforge.plan.params import resolve_params  # noqa: PLC0415
    from gaitforge.sim.push_test import TrialRunner  # noqa: PLC0415

    robot = gf.load_robot("nao")
    shipped = resolve_params(robot, gait_path("nao-push-preview.json"))
    assert shipped.extra["arm_catch"] == 1.0
    without = shipped.replace(extra={**shipped.extra, "arm_catch": 0.0})
    for params, survives in ((without, False), (shipped, True)):
        runner = TrialRunner(robot, params, "engine", "step")
        assert [runner.run(180.0, 3.0, 0, t).survived for t in (2.2, 2.4)] == [survives] * 2, survives
