r"""The physics objectives' search space: which gait parameters a candidate sets, as a vector, and the default box.

:data:`PARAMETERS` lists what can be searched: the planner's ``step_length``,
``period``, ``lift``, ``hip_height``, the **double-support ratio**
``double_support`` (the fraction of the gait cycle with both feet down; it
sets the key times t1 = ds/2, t2 = (t1 + 0.5)/2, t3 = 0.5, t4 = 0.5 + t1, the
thesis' 0.1, 0.3, 0.5, 0.6 at ds = 0.2), the five hip parameters — the lateral
``d_ys, d_ym, d_ye`` in metres, the sagittal ones as fractions of the step
length, ``d_xs_ratio = d_xs / Ds`` and ``d_xe_ratio = d_xe / Ds`` (so a
candidate's step length and hip shift always agree, as in the box (4.11)) —
the foot pitches and the step width (off by default), the cadence's slow period as a ratio of T
and the stop ramp (off by default; kept in the gait's ``extra``), and the closed-loop
feedback gains ``fb_ankle_pitch_kp`` … ``fb_hip_roll_kd`` of
the walk engine's stabiliser (off by default; stored in ``GaitParams.feedback``,
so ``best_gait.json`` plays closed loop in ``gaitforge simulate``).
:func:`default_sim_bounds` gives the default box for a robot and base gait; a
JSON file ``{"step_length": [lo, hi], "lift": null, ...}`` replaces bounds
(``null`` takes a parameter out of the search, keeping the base value) and
adds optional ones (:func:`gaitforge.optimize.param_bounds.load_param_bounds`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from gaitforge.engine.modes import MODE_PARAMETERS, MODES
from gaitforge.engine.stopping import AGENT_STOP
from gaitforge.plan.feedback import GAIN_NAMES, PREFIX, BalanceGains
from gaitforge.plan.params import GaitParams, key_times_for
from gaitforge.robot.schema import Robot

__all__ = ["DEFAULT_SEARCH", "FEEDBACK_PREFIX", "PARAMETERS", "apply_vector", "default_sim_bounds",
           "feedback_gain_names", "key_times_for", "mode_parameter_names", "optional_bounds", "vector_of"]


#: Search parameters: name → what it is. ``fb_*`` gains are accepted by prefix.
PARAMETERS: dict[str, str] = {
    "step_length": "Ds, the hip's advance per step (m)",
    "period": "T, one gait cycle = two steps (s)",
    "lift": "swing ankle apex height (m)",
    "hip_height": "constant hip height (m)",
    "double_support": "fraction of the cycle with both feet down (sets the key times)",
    "d_xs_ratio": "d_xs / Ds: hip ahead of the rear ankle at touch-down, as a fraction of the step length",
    "d_xe_ratio": "d_xe / Ds: hip behind the new support ankle at lift-off, as a fraction of the step length",
    "d_ys": "lateral hip parameter (m)",
    "d_ym": "lateral hip parameter (m)",
    "d_ye": "lateral hip parameter (m)",
    "toe_off_pitch": "foot pitch at toe-off (rad)",
    "heel_strike_pitch": "foot pitch at heel strike (rad)",
    "step_width": "lateral distance between the ankles (m, 0: the hip width)",
    "slow_period_ratio": "the cadence's slow period over T (extra.slow_period = ratio·T; 1: one period)",
    "stop_ramp": "the stop: gait periods to bring the command down to 0 (extra.stop_ramp, engine/stopping.py)",
    "arm_swing": "the arms against the legs, rad per m of the feet's spread (extra.arm_swing, engine/arm_swing.py)",
    "preview_com_trim": "the preview pattern's hip held back over its CoM plan, m (extra.preview_com_trim)",
    "preview_horizon": "the preview pattern's window, s (extra.preview_horizon)",
    "preview_ss_shift": "single support share the preview reference takes to the sole centre (extra.preview_ss_shift)",
    "trunk_pitch": "the trunk's forward lean about the hips, rad (extra.trunk_pitch, engine/trunk.py)",
    "spark_servo_gain_pitch": "rcssserver3d: the agent's servo gain on hip pitch, knee, ankle pitch, 1/s (rcss/servo)",
    "spark_servo_gain_roll": "rcssserver3d: the agent's servo gain on hip yaw-pitch, hip and ankle roll, 1/s",
}

#: Search parameters kept in the gait's ``extra`` under their own names, with the value a gait that names none has:
#: the RoboCup agent's stop ramp, still arms, the preview pattern's own settings (its HORIZON and SS_SHIFT, written
#: out so that ``optimize --help`` loads no scipy; tests/optimize/test_sim_space.py holds them equal), the
#: rcssserver3d agent's servo gain (rcss/servo.py's DEFAULT_GAIN, held equal there too).
EXTRA_DEFAULTS = {"stop_ramp": AGENT_STOP[0], "arm_swing": 0.0, "preview_com_trim": 0.0, "preview_horizon": 1.6,
                  "preview_ss_shift": 0.3, "spark_servo_gain_pitch": 25.0, "spark_servo_gain_roll": 25.0,
                  "trunk_pitch": 0.0}  # fmt: skip

#: Search parameters kept in the gait's ``extra`` (:func:`_extra_changes`); the slow period as its ratio of T.
EXTRA_PARAMETERS = ("slow_period_ratio", *EXTRA_DEFAULTS)

#: Searched unless a bounds file says ``null``; the others only when a file gives their bounds.
DEFAULT_SEARCH = ("step_length", "period", "lift", "hip_height", "double_support",
                  "d_xs_ratio", "d_xe_ratio", "d_ys", "d_ym", "d_ye")

FEEDBACK_PREFIX = PREFIX


def mode_parameter_names() -> tuple[str, ...]:
    """The gait modes' parameters (``side.period`` …, :mod:`gaitforge.engine.modes`), searched when a bounds file
    names them and kept in the gait's ``extra``."""
    return tuple(f"{mode}.{name}" for mode in MODES for name in MODE_PARAMETERS)


def _value_of(params: GaitParams, name: str) -> float:
    if "." in name:  # a gait mode's: its own value, else the gait's (the mode's start)
        return float(params.extra[name]) if name in params.extra else _value_of(params, name.partition(".")[2])
    if name == "double_support":
        return 2.0 * params.key_times[0]
    if name == "d_xs_ratio":  # rounded: 0.6·Ds / Ds is 0.6000000000000001 in floats, off the bound
        return round(params.d_xs / params.step_length, 9)
    if name == "d_xe_ratio":
        return round(params.d_xe / params.step_length, 9)
    if name.startswith(FEEDBACK_PREFIX):
        return float(getattr(params.feedback, name.removeprefix(FEEDBACK_PREFIX)))
    if name == "slow_period_ratio":
        return round(float(params.extra.get("slow_period", params.period)) / params.period, 9)
    if name in EXTRA_DEFAULTS:
        return float(params.extra.get(name, EXTRA_DEFAULTS[name]))
    return float(getattr(params, name))


def vector_of(params: GaitParams, names: Sequence[str]) -> np.ndarray:
    """The search vector of ``params`` for the parameters ``names``."""
    return np.array([_value_of(params, n) for n in names], dtype=float)


def apply_vector(base: GaitParams, names: Sequence[str], x: Sequence[float]) -> GaitParams:
    """``base`` with the parameters ``names`` set from ``x`` (validated: GaitParamsError if invalid)."""
    values = dict(zip(names, (float(v) for v in np.asarray(x, dtype=float).reshape(-1))))
    changes: dict[str, Any] = {}
    step = values.get("step_length", base.step_length)
    for name, value in values.items():
        if name == "double_support":
            changes["key_times"] = key_times_for(value)
        elif name == "d_xs_ratio":
            changes["d_xs"] = value * step
        elif name == "d_xe_ratio":
            changes["d_xe"] = value * step
        elif not name.startswith(FEEDBACK_PREFIX) and name not in EXTRA_PARAMETERS and "." not in name:
            changes[name] = value
    # the base's sagittal hip parameters keep their fraction of the step length when only Ds moves
    if "step_length" in values:
        changes.setdefault("d_xs", base.d_xs / base.step_length * step)
        changes.setdefault("d_xe", base.d_xe / base.step_length * step)
    extra = _extra_changes(base, values, changes.get("period", base.period))
    if extra is not None:
        changes["extra"] = extra
    gains = {n: v for n, v in values.items() if n.startswith(FEEDBACK_PREFIX)}
    if gains:
        changes["feedback"] = BalanceGains.from_mapping({**base.feedback.named(), **gains}, "search vector")
    return base.replace(**changes)


def _extra_changes(base: GaitParams, values: dict[str, float], period: float) -> dict[str, float] | None:
    """The gait's ``extra`` with the searched extra parameters set; None when none is searched. A slow
    period is kept as its ratio of T: a candidate's T moves it along (``slow_period_ratio``)."""
    extra = dict(base.extra)
    ratio = values.get("slow_period_ratio")
    if ratio is None and "slow_period" in base.extra and period != base.period:
        ratio = float(base.extra["slow_period"]) / base.period
    if ratio is not None:
        extra["slow_period"] = ratio * period
    for name in EXTRA_DEFAULTS:
        if name in values:
            extra[name] = values[name]
    extra.update({name: value for name, value in values.items() if "." in name})  # gait modes' parameters
    return extra if extra != dict(base.extra) else None


def feedback_gain_names() -> tuple[str, ...]:
    """The ``fb_*`` gains the stabiliser reads (:data:`gaitforge.plan.feedback.GAIN_NAMES`)."""
    return GAIN_NAMES


def _feedback_bounds() -> dict[str, tuple[float, float]]:
    """Default ranges of the feedback gains: ankle kp 0–3 rad/rad, kd 0–0.3 rad/(rad/s); hip kp
    0–1.5, kd 0–0.15 (the span of the balance module's tuning grid, ×1.5 for the hip)."""
    out = {}
    for name in feedback_gain_names():
        ankle = "_ankle_" in name
        high = (3.0 if ankle else 1.5) if name.endswith("_kp") else (0.3 if ankle else 0.15)
        out[name] = (0.0, high)
    return out


def default_sim_bounds(robot: Robot, params: GaitParams, *,
                       include_optional: bool = False) -> dict[str, tuple[float, float]]:
    """The default search box for ``robot`` around its base gait ``params`` (name → (low, high)).

    With s = leg length / 0.25 m (the thesis Nao's), W_hip, W_foot the hip and
    sole widths, and h_max the hip height with straight legs:

    * step_length ∈ [0.3, 1.6]·Ds₀ of the base gait; period ∈ [0.25, 1.1]·T₀;
    * lift ∈ [0.008·s, 0.045·s]; hip_height ∈ [h_max − 0.07·s, h_max − 0.004·s];
    * double_support ∈ [0.04, 0.5];
    * d_xs_ratio ∈ [0.1, 0.6], d_xe_ratio ∈ [0.12, 0.35] (the thesis box 4.11 as fractions of Ds);
      d_ym ∈ [0, W_foot/2] (4.11); d_ys, d_ye ∈ [0, 0.75·W_hip], wider than (4.11)'s W_hip/2:
      these are distances of the hip from the ankle lines (3.18), so d = W_hip/2 puts the hip on
      the midline at heel strike (no sway) and d > W_hip/2 already over the next support foot,
      which fast gaits want (searches in the thesis box end on its d_ys = W_hip/2 wall);
    * optional (``include_optional``, or named in a bounds file): toe_off_pitch and
      heel_strike_pitch ∈ [0.005, 0.35] rad, step_width ∈ [0.5, 1.5]·W_hip, the cadence's
      slow_period_ratio ∈ [1, 2] (:mod:`gaitforge.engine.cadence`), the stop_ramp ∈ [0.5, 8] periods,
      arm_swing ∈ [0, 15] rad/m, preview_com_trim ∈ [0, 0.04] m, preview_horizon ∈ [0.8, 2.5] s,
      preview_ss_shift ∈ [0.1, 0.45], the rcssserver3d servo gains spark_servo_gain_pitch and
      spark_servo_gain_roll ∈ [10, 50] /s;
    * feedback gains (optional): :func:`_feedback_bounds`.
    """
    geometry = robot.leg_geometry()
    s = geometry.leg_length / 0.25
    h_max = geometry.standing_hip_height
    w_hip, w_foot = geometry.hip_width, geometry.foot.width
    r = lambda v: round(float(v), 6)  # noqa: E731 - short, round figures in files and messages
    box = {
        "step_length": (r(0.3 * params.step_length), r(1.6 * params.step_length)),
        "period": (r(0.25 * params.period), r(1.1 * params.period)),
        "lift": (r(0.008 * s), r(0.045 * s)),
        "hip_height": (r(h_max - 0.07 * s), r(h_max - 0.004 * s)),
        "double_support": (0.04, 0.5),
        "d_xs_ratio": (0.1, 0.6),
        "d_xe_ratio": (0.12, 0.35),
        "d_ys": (0.0, r(0.75 * w_hip)),
        "d_ym": (0.0, r(w_foot / 2)),
        "d_ye": (0.0, r(0.75 * w_hip)),
    }
    if include_optional:
        box.update(optional_bounds(robot))
    return box


def optional_bounds(robot: Robot) -> dict[str, tuple[float, float]]:
    """Default bounds of the parameters searched only on request (foot pitch, step width, gains)."""
    w_hip = robot.leg_geometry().hip_width
    out = {
        "toe_off_pitch": (0.005, 0.35),
        "heel_strike_pitch": (0.005, 0.35),
        "step_width": (round(0.5 * w_hip, 6), round(1.5 * w_hip, 6)),
        "slow_period_ratio": (1.0, 2.0),
        "stop_ramp": (0.5, 8.0),
        "arm_swing": (0.0, 15.0),
        "preview_com_trim": (0.0, 0.04),
        "preview_horizon": (0.8, 2.5),
        "preview_ss_shift": (0.1, 0.45),
        "spark_servo_gain_pitch": (10.0, 50.0),
        "spark_servo_gain_roll": (10.0, 50.0),
        "trunk_pitch": (0.0, 0.2),
    }
    out.update(_feedback_bounds())
    return out


