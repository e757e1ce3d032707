"""Gait parameters and the versioned gait file.

The parameters are those of the thesis' planner (Chapter 3, Table 3-1):

=================  ======  ===================================================
field              unit    meaning
=================  ======  ===================================================
period             s       T, one gait cycle = one left step + one right step
step_length        m       Ds, the hip's advance per step (a periodic swing
                           foot travels 2·Ds, from behind to in front)
lift               m       apex height of the swing ankle above its flat height
hip_height         m       hip joint height above the ground (constant)
toe_off_pitch      rad     |q_b|, foot pitch at toe-off (toe down)
heel_strike_pitch  rad     |q_f|, foot pitch at heel strike (toe up)
key_times          T       t1..t4 of the swing foot as fractions of T
                           (heel-off t0 = 0; Table 3-1: 0.1, 0.3, 0.5, 0.6)
d_xs, d_xe         m       hip x: ahead of the rear ankle when the swing foot
                           lands; behind the new support ankle at lift-off
d_ys, d_ym, d_ye   m       hip y amplitudes at the lateral key points (3.18)
step_width         m       lateral distance between the ankles (0 → W_hip)
steps              —       swings in the walk (start and stop included)
dt                 s       sampling interval
smoothness         —       "C2" (default, accelerations continuous) or "C1"
                           (the thesis' plain joins)
start_time         T       standing time before the first heel-off
feedback           —       the closed-loop gains of the walk engine's
                           stabiliser (:class:`~gaitforge.plan.feedback.BalanceGains`:
                           PD on the torso's pitch/roll onto the stance
                           ankles and hips); all 0 = open loop, the planner
                           ignores them
extra              —       named extra numbers for the engine: its walk
                           limits ``limit_*``, ``heading_kp``, ``step_adjust``,
                           ``slow_period`` (a cadence that follows the speed,
                           :mod:`gaitforge.engine.cadence`), the agent's
                           ``stop_ramp`` and ``stop_on_the_spot``;
                           a choice of :data:`EXTRA_CHOICES` by name
                           (``"pattern": "preview"``), kept as its index;
                           every key one of :data:`EXTRA_KEYS` (a typo is
                           an error naming the closest known keys)
=================  ======  ===================================================

Defaults come from the robot: a preset may state its own (``nao-thesis``
states the thesis' values); otherwise :func:`default_params` scales the
thesis gait to the robot's size by the rules documented there.

The gait file is JSON: ``{"format": "gaitforge.gait", "version": 1, "robot":
..., "params": {...}}``. Every command reads it with ``--params`` and writes
it into its output so a run can be reproduced.
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gaitforge.errors import GaitParamsError
from gaitforge.jsonfiles import read_json
from gaitforge.plan.feedback import PREFIX as FEEDBACK_PREFIX
from gaitforge.plan.feedback import BalanceGains, split_legacy_extra
from gaitforge.robot.schema import Robot
from gaitforge.version import __version__

GAIT_FORMAT = "gaitforge.gait"
GAIT_VERSION = 1

#: The thesis' reference robot, against which other robots are scaled.
_THESIS_LEG = 0.25  # thigh + shank (m), Table 3-3
_THESIS_HIP_WIDTH = 0.10
_THESIS_FOOT_WIDTH = 0.08
_THESIS_FOOT_LENGTH = 0.16

HIP_PARAMETERS = ("d_xs", "d_xe", "d_ys", "d_ym", "d_ye")


@dataclass(frozen=True)
class GaitParams:
    """Everything the planner needs besides the robot. SI units; see the module table."""

    period: float = 1.2
    step_length: float = 0.10
    lift: float = 0.03
    hip_height: float = 0.24
    toe_off_pitch: float = math.pi / 20
    heel_strike_pitch: float = math.pi / 20
    key_times: tuple[float, float, float, float] = (0.1, 0.3, 0.5, 0.6)
    d_xs: float = 0.06
    d_xe: float = 0.018
    d_ys: float = 0.037
    d_ym: float = 0.030
    d_ye: float = 0.009
    step_width: float = 0.0
    steps: int = 10
    dt: float = 0.01
    smoothness: str = "C2"
    start_time: float = 0.5
    feedback: BalanceGains = field(default_factory=BalanceGains)
    extra: Mapping[str, float] = field(default_factory=dict)

    # -- derived ----------------------------------------------------------------------
    @property
    def hip_vector(self) -> tuple[float, float, float, float, float]:
        """(d_xs, d_xe, d_ys, d_ym, d_ye): the thesis' optimisation variables."""
        return (self.d_xs, self.d_xe, self.d_ys, self.d_ym, self.d_ye)

    def with_hip(self, vector: tuple[float, ...] | list[float]) -> GaitParams:
        """A copy with the five hip parameters replaced."""
        return dataclasses.replace(self, **dict(zip(HIP_PARAMETERS, (float(v) for v in vector))))

    def replace(self, **changes: Any) -> GaitParams:
        """A copy with ``changes`` applied (validated)."""
        return validate(dataclasses.replace(self, **changes))

    def with_default_feedback(self, defaults: BalanceGains) -> GaitParams:
        """Closed loop: this gait's non-zero feedback gains, ``defaults`` for the others."""
        return dataclasses.replace(self, feedback=self.feedback.over(defaults))

    def open_loop(self) -> GaitParams:
        """A copy without feedback (every gain 0): the walk exactly as planned."""
        return dataclasses.replace(self, feedback=BalanceGains())

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (a choice in ``extra`` by its name)."""
        data = dataclasses.asdict(self)
        data["key_times"] = list(self.key_times)
        data["extra"] = {k: _choice_name(k, v) for k, v in self.extra.items()}
        return data


#: Named choices a gait's ``extra`` may hold: key → names; the record keeps the name's index (extra is numbers).
EXTRA_CHOICES: dict[str, tuple[str, ...]] = {"pattern": ("spline", "preview")}

#: Every key of ``extra`` the package reads, by the module that reads it (a name of the ``gaitforge``
#: package). The readers live above this layer (the engine, the searches), so the names are listed here, where
#: a gait file is loaded, and tests/engine/test_extra_keys.py holds each entry equal to its reader's own
#: declaration (its spec table ``KEYS``, :data:`~gaitforge.engine.navigate.KEYS`, the fields of
#: :class:`~gaitforge.engine.command.WalkLimits`, the modes' parameters): a key added to a stage and not here,
#: or left here after its reader went, fails there. The old ``fb_*`` gains are the feedback record's
#: (:func:`~gaitforge.plan.feedback.split_legacy_extra`), checked by it.
EXTRA_KEYS: dict[str, tuple[str, ...]] = {
    "engine.walk": ("heading_kp", "heading_ki", "heading_cap", "stop_scaled", "max_joint_speed", "step_adjust",
                    "pattern"),
    "engine.cadence": ("slow_period",),
    "engine.stopping": ("stop_ramp", "stop_on_the_spot"),
    "engine.pattern": ("lift_slow", "side_drift", "turn_flat"),
    "engine.preview_pattern": ("preview_com_trim", "preview_horizon", "preview_ss_shift"),
    "engine.navigate": ("nav_steer_average", "nav_integral_m", "nav_max_speed", "nav_still_s", "nav_stop_lead_m"),
    "engine.command": tuple(f"limit_{name}" for name in (
        "max_vx", "max_vx_back", "max_vy", "max_vyaw", "max_step_change_x", "max_step_change_y",
        "max_step_change_yaw", "min_foot_gap", "max_start_step", "max_reverse_step", "xy_budget")),
    "engine.modes": tuple(f"{mode}.{name}" for mode in ("side", "back", "slow") for name in (
        "period", "lift", "double_support", "d_xs_ratio", "d_xe_ratio", "d_ys", "d_ym", "d_ye", "toe_off_pitch",
        "heel_strike_pitch")),
    "engine.step_adjust": (
        "step_threshold_x", "step_threshold_y", "step_gain", "step_horizon", "step_axis_x", "step_axis_y",
        "step_recover", "step_level_gain", "step_level_deadband", "step_quick_level", "step_quick_time",
        "step_max_speedup", "step_reach", "step_reach_deadband", "step_reach_pitch", "step_gain_back",
        "step_crouch", "step_crouch_down", "step_crouch_up", "step_outward_only", "step_cross_quick_level",
        "step_cross_quick_time", "step_cross_reach"),
    "engine.recovery": (
        "step_side_gate", "step_side_min_left", "step_side_weight", "step_side_ratio", "step_two_step",
        "step_two_first_time", "step_two_first_reach", "step_two_second_time", "step_two_second_gain",
        "step_two_max_speedup", "step_detect_learn"),
    "engine.arm_swing": ("arm_swing", "arm_swing_max"),
    "engine.arm_catch": ("arm_catch", "arm_catch_back", "arm_catch_hold", "arm_catch_lower"),
    "engine.trunk": ("trunk_pitch",),
    "rcss.servo": ("spark_servo_gain_pitch", "spark_servo_gain_roll"),
    "engine.hip_strategy": (
        "hip_strategy", "hip_strategy_only", "hip_strategy_gain", "hip_strategy_max", "hip_strategy_time",
        "hip_strategy_hold", "hip_strategy_back", "hip_strategy_level", "hip_strategy_swing", "hip_strategy_quiet",
        "hip_strategy_within", "hip_strategy_pitch"),
}  # fmt: skip
_KNOWN_EXTRA = frozenset(key for keys in EXTRA_KEYS.values() for key in keys)


def known_extra_key(key: str) -> bool:
    """Whether some part of the package reads ``key`` of a gait's ``extra`` (:data:`EXTRA_KEYS`, or an old
    ``fb_*`` gain)."""
    return key in _KNOWN_EXTRA or str(key).startswith(FEEDBACK_PREFIX)


def check_extra_keys(extra: Mapping[str, Any], where: str) -> None:
    """A :class:`GaitParamsError` for the first key of ``extra`` nothing reads (:func:`known_extra_key`),
    naming it, ``where`` (the gait file) and the closest known keys (:func:`difflib.get_close_matches`): a
    misspelt key would otherwise leave its setting at the default, silently."""
    for key in extra:
        if known_extra_key(key):
            continue
        close = difflib.get_close_matches(str(key), sorted(_KNOWN_EXTRA), n=3, cutoff=0.6)
        names = [repr(name) for name in close]
        hint = f"did you mean {' or '.join(names) if len(names) < 3 else ', '.join(names[:-1]) + ' or ' + names[-1]}?"
        raise GaitParamsError(f"{where}: unknown extra key {key!r}, which nothing reads: "
                              f"{hint if close else 'no known key is close'} "
                              "(every known key: gaitforge.plan.params.EXTRA_KEYS)")  # fmt: skip


def _choice_name(key: str, value: float) -> float | str:
    names = EXTRA_CHOICES.get(key)
    if names is not None and float(value).is_integer() and 0 <= int(value) < len(names):
        return names[int(value)]
    return value


def _extra_value(key: str, value: Any, where: str) -> float:
    """A number of ``extra``, or a choice's name (:data:`EXTRA_CHOICES`) as its index."""
    names = EXTRA_CHOICES.get(key)
    if names is not None and isinstance(value, str):
        if value not in names:
            raise GaitParamsError(f"{where}: unknown {key} {value!r} (choose from {', '.join(names)})")
        return float(names.index(value))
    return _as_float(value, where)


def _fields() -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(GaitParams)}


def params_from_dict(data: Mapping[str, Any], where: str = "params") -> GaitParams:
    """Build validated :class:`GaitParams` from a mapping; unknown keys are an error."""
    known = _fields()
    values: dict[str, Any] = {}
    for key, value in data.items():
        if key not in known:
            raise GaitParamsError(f"{where}: unknown gait parameter {key!r} (known: {', '.join(known)})")
        if key == "key_times":
            if not isinstance(value, (list, tuple)) or len(value) != 4:
                raise GaitParamsError(f"{where}.key_times: expected 4 fractions of T, got {value!r}")
            values[key] = tuple(_as_float(v, f"{where}.key_times") for v in value)
        elif key == "steps":
            if isinstance(value, bool) or not isinstance(value, (int, float)) or int(value) != value:
                raise GaitParamsError(f"{where}.steps: expected a whole number, got {value!r}")
            values[key] = int(value)
        elif key == "smoothness":
            values[key] = str(value)
        elif key == "feedback" and isinstance(value, BalanceGains):
            values[key] = value
        elif key == "feedback":
            if not isinstance(value, Mapping):
                raise GaitParamsError(f"{where}.feedback: expected gains by name, got {value!r}")
            values[key] = BalanceGains.from_mapping(value, f"{where}.feedback")
        elif key == "extra":
            extra = {str(k): _extra_value(str(k), v, f"{where}.extra.{k}") for k, v in dict(value).items()}
            legacy, values[key] = split_legacy_extra(extra)
            check_extra_keys(values[key], f"{where}.extra")
            if legacy:  # a gait file from before the feedback record: its fb_* gains
                values["feedback"] = BalanceGains.from_mapping(legacy, f"{where}.extra")
        else:
            values[key] = _as_float(value, f"{where}.{key}")
    return validate(GaitParams(**values))


def _as_float(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise GaitParamsError(f"{where}: expected a finite number, got {value!r}")
    return float(value)


def validate(params: GaitParams) -> GaitParams:
    """Check ranges that hold for any robot; raise :class:`GaitParamsError` naming the value."""
    for name in ("period", "dt", "hip_height", "toe_off_pitch", "heel_strike_pitch"):
        value = getattr(params, name)
        if not value > 0:
            raise GaitParamsError(f"{name} must be positive, got {value}")
    for name in ("step_length", "lift", "step_width", "start_time", *HIP_PARAMETERS):
        value = getattr(params, name)
        if value < 0:
            raise GaitParamsError(f"{name} must not be negative, got {value}")
    if params.dt >= params.period:
        raise GaitParamsError(f"dt {params.dt} must be smaller than the period {params.period}")
    if params.steps < 1:
        raise GaitParamsError(f"steps must be at least 1, got {params.steps}")
    if params.steps > 100_000:
        raise GaitParamsError(f"steps {params.steps} is more than 100000")
    k = params.key_times
    if not (0.0 < k[0] < k[1] < k[2] < k[3] <= 1.0):
        raise GaitParamsError(f"key times must satisfy 0 < t1 < t2 < t3 < t4 <= 1 (fractions of T), got {list(k)}")
    if abs(k[2] - 0.5) > 1e-12:
        raise GaitParamsError(f"key time t3 (heel strike) must be 0.5 T so the feet alternate, got {k[2]}")
    if params.smoothness not in ("C1", "C2"):
        raise GaitParamsError(f"smoothness must be C1 or C2, got {params.smoothness!r}")
    if max(params.toe_off_pitch, params.heel_strike_pitch) >= math.pi / 3:
        raise GaitParamsError(
            f"foot pitch must stay below 60 deg, got {max(params.toe_off_pitch, params.heel_strike_pitch):.3f} rad"
        )
    return params


def default_params(robot: Robot, **overrides: Any) -> GaitParams:
    """The robot's default gait: its preset's own values, else the thesis gait scaled to it.

    Scaling rules (the thesis' Nao is the reference: leg 0.25 m, hip width
    0.10 m, foot 0.16 × 0.08 m; s = leg length / 0.25):

    * crouch = 0.03·s (Table 3-3 note: the thesis lowers the hip 0.03 m);
      hip height = ankle height + thigh + shank − crouch.
    * step length Ds = 0.10·s; lift = 0.03·s.
    * period T = 1.2·√s (equal Froude number: a pendulum's period grows
      with the square root of its length).
    * d_xs = 0.6·Ds, d_xe = 0.18·Ds (Table 4-1 "before" as fractions of Ds).
    * d_ys = 0.74·W_hip/2, d_ye = 0.18·W_hip/2 (fractions of half the hip
      width), d_ym = 0.75·W_foot/2 (fraction of half the foot width).
    * foot pitch π/20 and the key-time fractions as in Table 3-1.
    """
    geometry = robot.leg_geometry()
    scale = geometry.leg_length / _THESIS_LEG
    step = 0.10 * scale
    base: dict[str, Any] = {
        "period": 1.2 * math.sqrt(scale),
        "step_length": step,
        "lift": 0.03 * scale,
        "hip_height": geometry.standing_hip_height - 0.03 * scale,
        "d_xs": 0.6 * step,
        "d_xe": 0.18 * step,
        "d_ys": 0.74 * geometry.hip_width / 2,
        "d_ym": 0.75 * geometry.foot.width / 2,
        "d_ye": 0.18 * geometry.hip_width / 2,
    }
    base = {k: round(v, 6) for k, v in base.items()}
    base.update(robot.gait_defaults)
    base.update(overrides)
    return params_from_dict(base, where=f"defaults for {robot.name}")


# ---------------------------------------------------------------------------------------
# The gait file
# ---------------------------------------------------------------------------------------


def gait_document(robot: Robot, params: GaitParams) -> dict[str, Any]:
    """The versioned gait-file content for ``params`` on ``robot``."""
    return {
        "format": GAIT_FORMAT,
        "version": GAIT_VERSION,
        "gaitforge": __version__,
        "robot": robot.name,
        "params": params.to_dict(),
    }


def save_gait(path: str | Path, robot: Robot, params: GaitParams) -> Path:
    """Write the gait file (JSON) and return its path."""
    path = Path(path)
    path.write_text(json.dumps(gait_document(robot, params), indent=2) + "\n")
    return path


def key_times_for(double_support: float) -> tuple[float, float, float, float]:
    """Key times (fractions of T) for a double-support ratio ds: t1 = ds/2, apex midway, t3 = 0.5, t4 = 0.5 + t1."""
    t1 = 0.5 * float(double_support)
    return (t1, 0.5 * (t1 + 0.5), 0.5, 0.5 + t1)


def load_gait(path: str | Path) -> tuple[str | None, dict[str, Any]]:
    """Read a gait file: (robot name or None, raw parameter mapping).

    The mapping is validated when merged over a robot's defaults
    (:func:`resolve_params`), so a file may hold only the values it changes.
    """
    path = Path(path)
    data = read_json(path, f"gait file {str(path)!r}", GaitParamsError)
    if not isinstance(data, dict):
        raise GaitParamsError(f"gait file {str(path)!r}: expected a JSON object")
    if data.get("format") != GAIT_FORMAT:
        raise GaitParamsError(f"gait file {str(path)!r}: 'format' must be {GAIT_FORMAT!r}, got {data.get('format')!r}")
    if data.get("version") != GAIT_VERSION:
        raise GaitParamsError(f"gait file {str(path)!r}: unsupported version {data.get('version')!r}")
    params = data.get("params")
    if not isinstance(params, dict):
        raise GaitParamsError(f"gait file {str(path)!r}: 'params' must be an object")
    if isinstance(params.get("extra"), Mapping):  # named with the file here: merged, the file's name is gone
        check_extra_keys(params["extra"], f"gait file {str(path)!r}: params.extra")
    return data.get("robot"), params


def resolve_params(robot: Robot, gait_file: str | Path | None = None, **overrides: Any) -> GaitParams:
    """Robot defaults, then the gait file's values, then explicit overrides (None = unset)."""
    merged: dict[str, Any] = {}
    if gait_file is not None:
        _, from_file = load_gait(gait_file)
        merged.update(from_file)
    merged.update({k: v for k, v in overrides.items() if v is not None})
    return default_params(robot, **merged)
