"""Load a robot description: a preset name, K1/T1 (from the rcsssmj package), a JSON description file,
or an MJCF file."""

from __future__ import annotations

import dataclasses
import json
from functools import lru_cache
from importlib import resources
from pathlib import Path

from gaitforge.errors import RobotDescriptionError
from gaitforge.robot.catalog import PRESET_DIR, preset_names
from gaitforge.robot.schema import Robot, robot_from_dict


@lru_cache(maxsize=32)
def _load_preset(name: str) -> Robot:
    text = resources.files("gaitforge.robot").joinpath(PRESET_DIR, f"{name}.json").read_text()
    return robot_from_dict(json.loads(text), where=f"preset {name}")


#: Robots shipped as MJCF by the ``rcsssmj`` package (RoboCup 3D on MuJoCo), loaded by name.
RCSSSMJ_ROBOTS = ("K1", "T1")


def rcsssmj_robot_path(name: str) -> Path:
    """The MJCF file of ``K1`` or ``T1`` inside the installed ``rcsssmj`` package."""
    try:
        files = resources.files("rcsssmj")
    except ModuleNotFoundError:  # the rcss extra, optional: the user asked for a robot it ships
        raise RobotDescriptionError(
            f"robot {name!r} is read from the rcsssmj package, which is not installed (pip install rcsssmj)"
        ) from None
    path = Path(str(files / "resources" / "robots" / name / "robot.xml"))
    if not path.is_file():
        raise RobotDescriptionError(f"robot {name!r}: the installed rcsssmj package has no {path}")
    return path


#: The shipped gait file a robot read from rcsssmj walks when no gait file is given (``plan``, ``export``,
#: ``simulate --robot K1``), its parameters the description's ``gait_defaults`` (:func:`with_default_gait`); a robot
#: not named keeps the planner's scaled gait and the foot-pitch fit. Empty: ``simulate`` walks
#: :data:`gaitforge.gaits.SIM_GAITS` instead (K1: ``K1-omni-slow.json``); naming it here made 12 tests that are
#: written for K1's scaled gait fail, the recorded K1 walk among them (docs/engine_k1.md).
RCSSSMJ_DEFAULT_GAITS: dict[str, str] = {}

#: The arms of rcsssmj's Booster robots hang down: shoulder roll ±1.3 rad (Booster's standing
#: initial state in booster_train); their MJCF files state no pose.
BOOSTER_REST_POSE = {"Left_Shoulder_Roll": -1.3, "Right_Shoulder_Roll": 1.3}


@lru_cache(maxsize=8)
def _load_rcsssmj(name: str) -> Robot:
    from gaitforge.robot import mjcf  # noqa: PLC0415 - the MJCF reader only for an MJCF file

    robot = mjcf.robot_from_mjcf(rcsssmj_robot_path(name))
    sources = {**robot.sources, "rest_pose": "Booster's standing initial state in booster_train (arms down)"}
    robot = dataclasses.replace(robot, rest_pose=dict(BOOSTER_REST_POSE), sources=sources)
    gait = RCSSSMJ_DEFAULT_GAITS.get(name)
    return robot if gait is None else with_default_gait(robot, gait)


def with_default_gait(robot: Robot, gait: str) -> Robot:
    """``robot`` walking the shipped gait file ``gait`` by default: its ``params`` as the ``gait_defaults``
    (every value, so ``default_params`` is that file's gait and a gait file given on top of it replaces what it
    states), no foot-pitch fit, the file named in ``sources``. A file that is not a gait file is a one-line
    error naming it."""
    from gaitforge.gaits import gait_path  # noqa: PLC0415 - the shipped gaits only for a robot that has one

    path = gait_path(gait)
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise RobotDescriptionError(f"robot {robot.name!r}: cannot read its default gait {gait!r}: {exc}") from None
    params = data.get("params") if isinstance(data, dict) else None
    if not isinstance(params, dict) or data.get("robot") != robot.name:
        raise RobotDescriptionError(f"robot {robot.name!r}: its default gait {gait!r} is not a gait file for it")
    sources = {k: v for k, v in robot.sources.items() if k != "fit_foot_pitch"}
    sources["gait_defaults"] = f"the shipped gait file gaits/{gait} (docs/engine_k1.md)"
    return dataclasses.replace(robot, gait_defaults=dict(params), fit_foot_pitch=False, sources=sources)


def load_robot(spec: str | Path) -> Robot:
    """A robot from a preset name (``nao-thesis``, ``nao``, ``nao-simspark``), ``K1``/``T1``
    (the rcsssmj package's MJCF files), or a JSON or MJCF (``.xml``/``.mjcf``) file path.

    Raises :class:`RobotDescriptionError` with a one-line reason for an
    unknown name, an unreadable file or an invalid description.

    The description is what the source states: an MJCF robot asks for its default
    foot pitches to be fitted to its joint ranges (``fit_foot_pitch``), which
    :func:`gaitforge.kinematics.foot_pitch.fit_foot_pitch` does (the commands'
    ``--robot`` does it for them).
    """
    text = str(spec)
    if text in preset_names():
        return _load_preset(text)
    if text in RCSSSMJ_ROBOTS:
        return _load_rcsssmj(text)
    path = Path(text)
    if path.suffix.lower() in (".xml", ".mjcf"):
        from gaitforge.robot import mjcf  # noqa: PLC0415 - the MJCF reader only for an MJCF file

        return mjcf.robot_from_mjcf(path)
    if not path.exists():
        raise RobotDescriptionError(
            f"unknown robot {text!r}: not a preset ({', '.join(preset_names() + list(RCSSSMJ_ROBOTS))}) "
            "and no such file"
        )
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise RobotDescriptionError(f"cannot read robot description {text!r}: {exc}") from None
    return robot_from_dict(data, where=path.name)
