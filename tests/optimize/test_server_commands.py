"""Roll-out commands of the server objective: parsing, the score of a command's walks, the fall cut.

The real roll-outs under a command are in ``tests/optimize/test_server_objectives.py``.
"""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.cli import main
from gaitforge.engine import walk_limits
from gaitforge.errors import GaitforgeError
from gaitforge.optimize import server_objectives as so
from gaitforge.optimize.server_commands import HEADING_WEIGHT, clamp_notes, command_score, parse_commands, scored_poses
from gaitforge.plan.params import resolve_params
from gaitforge.robot import load_robot


def _walk(x: float, y: float, psi: float, seconds: float = 10.0, n: int = 11) -> np.ndarray:
    """A walk from the origin to (x, y, ψ) in ``seconds``, sampled evenly."""
    s = np.linspace(0.0, 1.0, n)[:, None]
    return np.hstack([s * seconds, s * x, s * y, s * psi])


def test_commands_parse_and_bad_ones_are_one_line_errors():
    assert parse_commands("0,0.4,0; 0,-0.4,0") == ((0.0, 0.4, 0.0), (0.0, -0.4, 0.0))
    assert parse_commands("-0.3,0,0;") == ((-0.3, 0.0, 0.0),)
    for text, message in (("", "give one or more"), ("stop", "cannot stand"), ("0,0,0", "must move the robot"),
                          ("1,2", "VX,VY,VYAW"), ("a,b,c", "VX,VY,VYAW"), ("nan,0,0", "finite")):
        with pytest.raises(GaitforgeError, match=message):
            parse_commands(text)


def test_settings_take_commands_in_turn_and_write_them_as_json_reads_them():
    settings = so.ServerSettings(commands=((0, 0.4, 0), [0.0, -0.4, 0.0]))
    assert settings.commands == ((0.0, 0.4, 0.0), (0.0, -0.4, 0.0))
    assert [settings.command(r) for r in range(3)] == [(0.0, 0.4, 0.0), (0.0, -0.4, 0.0), (0.0, 0.4, 0.0)]
    assert settings.to_dict()["commands"] == [[0.0, 0.4, 0.0], [0.0, -0.4, 0.0]]
    assert so.ServerSettings().command(5) is None and so.ServerSettings().to_dict()["commands"] == []
    with pytest.raises(GaitforgeError, match="three finite numbers"):
        so.ServerSettings(commands=((0.1, 0.0),))


def test_a_translation_scores_its_progress_less_its_drift_and_heading_error():
    # side steps left: 1.0 m along, 0.2 m backwards across, 0.1 rad of turn, over a 10 s horizon
    assert command_score([_walk(-0.2, 1.0, 0.1)], (0.0, 0.3, 0.0), 10.0) == pytest.approx(
        (1.0 - 0.2 - HEADING_WEIGHT * 0.1) / 10.0)
    # the same walk asked to the right scores its progress as negative
    assert command_score([_walk(-0.2, 1.0, 0.0)], (0.0, -0.3, 0.0), 10.0) == pytest.approx((-1.0 - 0.2) / 10.0)
    # a diagonal: the direction, not the speed, of the command counts; a commanded turn is no heading error
    assert command_score([_walk(1.0, 1.0, 0.5)], (0.2, 0.2, 0.05), 10.0) == pytest.approx(np.sqrt(2.0) / 10.0)
    # walks between re-beams add up, each from its own start
    two = [_walk(2.0, 0.1, 0.0), _walk(1.0, -0.1, 0.0, seconds=5.0) + np.array([3.0, 0.0, 0.0, 0.0])]
    assert command_score(two, (0.5, 0.0, 0.0), 20.0) == pytest.approx((3.0 - 0.2) / 20.0)


def test_a_turn_in_place_scores_the_turn_less_the_wander_either_way():
    assert command_score([_walk(0.3, 0.4, 4.0)], (0.0, 0.0, 0.5), 10.0) == pytest.approx((4.0 - 0.5) / 10.0)
    assert command_score([_walk(0.0, 0.0, -4.0)], (0.0, 0.0, -0.5), 10.0) == pytest.approx(0.4)
    assert command_score([_walk(0.0, 0.0, -4.0)], (0.0, 0.0, 0.5), 10.0) == pytest.approx(-0.4)
    assert command_score([], (0.0, 0.0, 0.5), 10.0) == 0.0


class _Motion:
    def __init__(self, walks):
        self._walks = walks

    def poses(self):
        return [w.copy() for w in self._walks]


def test_a_fallen_walk_is_scored_before_the_fall_as_the_agent_credits_it():
    walks = [_walk(1.0, 0.0, 0.0, n=51), _walk(1.0, 0.0, 0.0, n=51)]
    kept = scored_poses(_Motion(walks), fell=True, lookback_cycles=25)
    assert len(kept[0]) == 51 and len(kept[1]) == 26 and kept[1][-1, 1] == pytest.approx(0.5)
    assert [len(w) for w in scored_poses(_Motion(walks), fell=False, lookback_cycles=25)] == [51, 51]
    assert len(scored_poses(_Motion([_walk(1, 0, 0, n=3)]), fell=True, lookback_cycles=25)[0]) == 1
    assert scored_poses(None, fell=True, lookback_cycles=25) == []


def test_the_option_is_checked_before_any_server_starts(tmp_path, capsys):
    assert main(["optimize", "--objective", "sim-speed", "--command", "0,0.3,0", "--out", str(tmp_path)]) == 2
    assert "--command is for --objective server-speed" in capsys.readouterr().err
    assert main(["optimize", "--objective", "server-speed", "--command", "0,0,0", "--out", str(tmp_path / "b")]) == 2
    assert "must move the robot" in capsys.readouterr().err
    assert not so._SERVERS


def test_a_command_beyond_the_gaits_limits_gets_a_note_naming_what_is_walked():
    robot = load_robot("nao-simspark")
    limits = walk_limits(robot, resolve_params(robot, None, dt=0.02))
    within = (0.5 * limits.max_vx, 0.0, 0.0)
    notes = clamp_notes(limits, [within, (0.0, 2 * limits.max_vy, 0.0)])
    assert len(notes) == 1 and "(0.0, " + repr(2 * limits.max_vy) in notes[0]
    assert f"walked as (0.0, {round(limits.max_vy, 4)}, 0.0)" in notes[0] and "limit_max_" in notes[0]
