"""One walk in a real server: the rest pose, the two players (engine, straight-line program), one slow trial."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from gaitforge.plan import default_params
from gaitforge.rcss.cycle import CYCLE_S
from gaitforge.rcss.program import CycleProgram
from gaitforge.rcss.trial import linear_program, server_trial
from gaitforge.robot import load_robot


@pytest.fixture(scope="module")
def nao():
    robot = load_robot("nao-simspark")
    return robot, default_params(robot, dt=CYCLE_S, steps=20)


def test_the_straight_line_baseline_is_a_program_within_the_joint_ranges(nao) -> None:
    robot, params = nao
    duration = 4.0
    program = linear_program(robot, params, duration)
    assert isinstance(program, CycleProgram) and program.names == tuple(robot.leg_joint_names)
    assert program.label == "straight-line baseline (fixed program)" and program.hold == robot.rest_pose
    lows = np.array([robot.joint(n).range[0] for n in robot.leg_joint_names])
    highs = np.array([robot.joint(n).range[1] for n in robot.leg_joint_names])
    assert (program.angles >= lows - 1e-12).all() and (program.angles <= highs + 1e-12).all()
    assert program.duration >= duration  # enough steps planned to walk the whole trial
    ends = program.swing_ends
    assert list(ends) == sorted(ends) and 0 < ends[0] and ends[-1] <= len(program)
    # one swing ends every half period, alternating feet
    assert np.median(np.diff(ends)) * CYCLE_S == pytest.approx(params.period / 2, abs=2 * CYCLE_S)


@pytest.mark.slow
def test_a_trial_on_a_launched_rcssserver3d_writes_its_summary(nao, tmp_path: Path) -> None:
    robot, params = nao
    summary = server_trial("rcssserver3d", robot, params, 4.0, tmp_path, label="smoke")
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert on_disk["complete"] is True and on_disk["cycles"] == 200 and on_disk["label"] == "smoke"
    assert on_disk["player"] == "engine" and "engine" in on_disk and (tmp_path / "gait.json").is_file()
    assert summary["distance_source"] == "ground truth (mypos, myorien)"
    assert "heading_drift_deg" in on_disk and on_disk["beam_jitter"]["xy_m"] == 0.05  # as `agent` reports


@pytest.mark.slow
def test_a_trial_beamed_at_the_field_end_says_so(nao, tmp_path: Path) -> None:
    robot, params = nao
    server_trial("rcssserver3d", robot, params, 1.0, tmp_path, field_end="beam")
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert on_disk["field_end"] == "beam" and on_disk["complete"] is True
