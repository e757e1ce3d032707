"""Robot descriptions: the one schema every stage reads, and the presets."""

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from gaitforge.robot.catalog import preset_names
    from gaitforge.robot.load import load_robot
    from gaitforge.robot.schema import FallRule, Foot, Joint, LegGeometry, Link, Robot, ServerJoint, ServerMap

_HOMES = {"load_robot": "gaitforge.robot.load", "preset_names": "gaitforge.robot.catalog",
          **{n: "gaitforge.robot.schema" for n in ("FallRule", "Foot", "Joint", "LegGeometry", "Link", "Robot",
                                                   "ServerJoint", "ServerMap")}}


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'gaitforge.robot' has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value
    return value

__all__ = ["FallRule", "Foot", "Joint", "LegGeometry", "Link", "Robot", "ServerJoint", "ServerMap", "load_robot",
           "preset_names"]
