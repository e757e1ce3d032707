"""The agent's settings: each server's defaults, and one-line errors for bad options."""

from __future__ import annotations

import math

import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.rcss.commands import NAO_SCENE
from gaitforge.rcss.config import AgentConfig


def test_each_server_has_its_port_robot_start_and_field_end() -> None:
    spark = AgentConfig.for_server("rcssserver3d")
    assert (spark.port, spark.robot_type, spark.beam, spark.rebeam_x) == (3100, "nao", (-14.0, 4.0, 0.0), 13.0)
    mj = AgentConfig.for_server("rcssservermj")
    assert (mj.port, mj.robot_type, mj.beam, mj.rebeam_x) == (60000, "K1", (-25.0, 4.0, 0.0), 25.0)
    assert spark.scene == NAO_SCENE and not spark.stop_on_fall


def test_changes_win_over_the_server_defaults() -> None:
    config = AgentConfig.for_server("rcssserver3d", port=4100, beam=(0.0, 0.0, 1.0), duration_s=5.0)
    assert config.server == "rcssserver3d" and config.port == 4100 and config.beam == (0.0, 0.0, 1.0)
    assert config.duration_s == 5.0 and config.robot_type == "nao"


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"server": "soccer"}, r"unknown server 'soccer' \(choose from rcssservermj, rcssserver3d\)"),
        ({"duration_s": -1.0}, r"duration must be a positive number of seconds, got -1.0"),
        ({"duration_s": math.inf}, r"duration must be a positive number of seconds, got inf"),
        ({"duration_s": math.nan}, r"duration must be a positive number of seconds, got nan"),
        ({"timeout": 0.0}, r"timeout must be positive, got 0.0"),
    ],
)
def test_bad_settings_are_one_line_errors(changes: dict, message: str) -> None:
    with pytest.raises(GaitforgeError, match=message):
        AgentConfig(**changes)


@pytest.mark.parametrize("name", ["fold_s", "field_end_fold_s"])
@pytest.mark.parametrize("value", [-0.1, math.inf, math.nan])
def test_a_bad_fold_time_is_an_error_naming_it(name, value):
    with pytest.raises(GaitforgeError, match=f"{name}: a fold time must be"):
        AgentConfig.for_server("rcssserver3d", **{name: value})


def test_rcssserver3d_folds_a_second_after_a_fall_and_at_a_field_end_beam():
    config = AgentConfig.for_server("rcssserver3d")
    assert (config.fold_s, config.field_end_fold_s) == (1.0, 1.0)
