"""The closed-loop feedback gains a gait carries: a typed record of the gait file, read by the
walk engine's stabiliser (:mod:`gaitforge.engine.stabiliser`, where the law and its table are).

Eight PD gains, ``{ankle,hip}_{pitch,roll}_{kp,kd}`` (kp in rad/rad, kd in rad per rad/s), each a
finite number ≥ 0; all 0 is open loop, the walk exactly as planned. In a gait file they are
``"feedback": {"ankle_pitch_kp": 0.5, …}`` (a gain left out is 0). Where one flat name space holds
them beside the gait's other parameters (an optimiser's search vector, ``summary.json``) each is
``fb_<name>`` (:data:`GAIN_NAMES`). Gait files written before the record existed kept them as
``fb_*`` entries of ``extra``; :func:`split_legacy_extra` reads those."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass

from gaitforge.errors import GaitParamsError

#: The corrected servo targets, in the stabiliser's order.
FEEDBACK = ("ankle_pitch", "ankle_roll", "hip_pitch", "hip_roll")
#: The gains' flat names (``fb_`` + field), in this order.
GAIN_NAMES = tuple(f"fb_{target}_{term}" for target in FEEDBACK for term in ("kp", "kd"))
PREFIX = "fb_"


@dataclass(frozen=True)
class BalanceGains:
    """PD gains of the attitude feedback; all 0 = open loop."""

    ankle_pitch_kp: float = 0.0
    ankle_pitch_kd: float = 0.0
    ankle_roll_kp: float = 0.0
    ankle_roll_kd: float = 0.0
    hip_pitch_kp: float = 0.0
    hip_pitch_kd: float = 0.0
    hip_roll_kp: float = 0.0
    hip_roll_kd: float = 0.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise GaitParamsError(f"feedback gain {f.name} must be a finite number >= 0, got {value!r}")
            object.__setattr__(self, f.name, float(value))

    @property
    def active(self) -> bool:
        """True when any gain is non-zero (closed loop)."""
        return any(getattr(self, f.name) != 0.0 for f in dataclasses.fields(self))

    def named(self) -> dict[str, float]:
        """``{"fb_ankle_pitch_kp": …}``: the flat names of :data:`GAIN_NAMES`."""
        return {f"{PREFIX}{f.name}": getattr(self, f.name) for f in dataclasses.fields(self)}

    def over(self, defaults: BalanceGains) -> BalanceGains:
        """These gains where non-zero, ``defaults`` where these are 0."""
        return BalanceGains(**{f.name: getattr(self, f.name) or getattr(defaults, f.name)
                               for f in dataclasses.fields(self)})  # fmt: skip

    @classmethod
    def from_mapping(cls, values: Mapping[str, object], where: str = "feedback") -> BalanceGains:
        """The gains in ``values`` by field name (``ankle_pitch_kp``) or flat name (``fb_ankle_pitch_kp``);
        a name that is no gain is a one-line error listing the valid ones."""
        fields = {f.name for f in dataclasses.fields(cls)}
        out: dict[str, object] = {}
        for key, value in values.items():
            name = str(key).removeprefix(PREFIX)
            if name not in fields:
                choices = ", ".join(sorted(fields))
                raise GaitParamsError(f"{where}: unknown feedback gain {key!r} (choose from {choices})")
            out[name] = value
        return cls(**out)


def split_legacy_extra(extra: Mapping[str, float]) -> tuple[dict[str, float], dict[str, float]]:
    """``(gains, rest)``: the ``fb_*`` entries of an old gait file's ``extra``, and the others."""
    gains = {k: v for k, v in extra.items() if str(k).startswith(PREFIX)}
    return gains, {k: v for k, v in extra.items() if k not in gains}
