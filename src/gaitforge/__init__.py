"""gaitforge: plan, judge, optimise and prove walking gaits for small humanoid robots.

A notebook session::

    import gaitforge as gf
    robot = gf.load_robot("nao-thesis")
    params = gf.default_params(robot, steps=10)
    plan = gf.plan_walk(robot, params)
    traj = plan.sample()

``import gaitforge`` is cheap: the names below are imported from their home
modules on first use (PEP 562 module ``__getattr__``), so the command line's
``--help`` does not pay for NumPy and SciPy.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from gaitforge.errors import GaitforgeError
from gaitforge.version import __version__

if TYPE_CHECKING:  # for type checkers and IDEs; at run time __getattr__ imports them
    from gaitforge.plan import GaitParams, default_params, load_gait, plan_walk, resolve_params
    from gaitforge.robot import preset_names

#: Public name → the module it lives in.
_HOMES: dict[str, str] = {
    "GaitParams": "gaitforge.plan",
    "default_params": "gaitforge.plan",
    "load_gait": "gaitforge.plan",
    "plan_walk": "gaitforge.plan",
    "resolve_params": "gaitforge.plan",
    "preset_names": "gaitforge.robot",
}

__all__ = [
    "GaitParams",
    "GaitforgeError",
    "__version__",
    "default_params",
    "load_gait",
    "load_robot",
    "plan_walk",
    "preset_names",
    "resolve_params",
]


def load_robot(spec: Any):
    """A robot ready to walk: :func:`gaitforge.robot.load_robot` (a preset, ``K1``/``T1``, a JSON or
    MJCF file), then the foot-pitch fit its description asks for (an MJCF robot whose default walk
    would pass a joint range, :func:`gaitforge.kinematics.foot_pitch.fit_foot_pitch`), as every command does."""
    from gaitforge.kinematics.foot_pitch import fit_foot_pitch  # noqa: PLC0415 - NumPy and the planner on first use
    from gaitforge.robot import load_robot as read_robot  # noqa: PLC0415

    return fit_foot_pitch(read_robot(spec))


def __getattr__(name: str) -> Any:
    """Import a public name from its home module on first access, then keep it as a module global."""
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'gaitforge' has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
