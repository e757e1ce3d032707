"""A bounds file for the physics objectives: ``{"step_length": [lo, hi], "lift": null, ...}`` over the default box.

An entry ``[low, high]`` replaces a parameter's default bounds (or adds an
optional parameter: foot pitches, step width, ``fb_*`` gains); ``null`` takes a
parameter out of the search, keeping the base gait's value
(:mod:`gaitforge.optimize.sim_space`). Unknown names, low ≥ high, negative lows
and non-numbers are one-line errors naming the file.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from gaitforge.errors import GaitforgeError, UnknownChoiceError
from gaitforge.jsonfiles import read_json
from gaitforge.optimize.problem import Bounds, parse_bound_pair
from gaitforge.optimize.sim_space import PARAMETERS, default_sim_bounds, mode_parameter_names, optional_bounds
from gaitforge.plan.params import GaitParams
from gaitforge.robot.schema import Robot

__all__ = ["load_param_bounds", "param_bounds_from_mapping"]


def _pair(value: Any, name: str, where: str) -> tuple[float, float]:
    return parse_bound_pair(value, name, where, "[low, high] or null")


def param_bounds_from_mapping(data: Any, robot: Robot, params: GaitParams, where: str = "param bounds") -> Bounds:
    """The search box: :func:`default_sim_bounds` with ``data``'s entries applied (one-line errors).

    ``data`` maps a parameter to ``[low, high]`` (replace or add) or ``null``
    (do not search it). Unknown names, low ≥ high, non-numbers are errors.
    """
    if not isinstance(data, Mapping):
        raise GaitforgeError(f"{where}: expected a JSON object like {{\"step_length\": [0.03, 0.1]}}, "
                             f"got {type(data).__name__}")
    box = default_sim_bounds(robot, params)
    optional = optional_bounds(robot)
    modes = mode_parameter_names()  # only with bounds from the file: their range depends on the mode
    known = [*PARAMETERS, *sorted(k for k in optional if k not in PARAMETERS), *modes]
    for name, value in data.items():
        if name not in PARAMETERS and name not in optional and name not in modes:
            raise UnknownChoiceError("parameter", name, known, where)
        if value is None:
            box.pop(name, None)
            continue
        lo, hi = _pair(value, name, where)
        if not lo < hi:
            raise GaitforgeError(f"{where}: bounds for {name}: low {lo!r} must be below high {hi!r}")
        if lo < 0:
            raise GaitforgeError(f"{where}: bounds for {name}: low {lo!r} must not be negative "
                                 f"(gait parameters and feedback gains are >= 0)")
        box[name] = (lo, hi)
    if not box:
        raise GaitforgeError(f"{where}: every parameter is set to null; nothing left to search")
    order = [n for n in PARAMETERS if n in box] + sorted(n for n in box if n not in PARAMETERS)
    return Bounds.from_pairs({n: box[n] for n in order})


def load_param_bounds(path: str | Path | None, robot: Robot, params: GaitParams) -> Bounds:
    """The search box from a JSON bounds file over the defaults (``None``: the defaults)."""
    if path is None:
        return param_bounds_from_mapping({}, robot, params)
    where = f"param bounds file {str(path)!r}"
    return param_bounds_from_mapping(read_json(path, where), robot, params, where)


