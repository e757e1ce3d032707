"""What the walk engine did over a walk: the counts ``summary.json`` reports under ``engine``."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class EngineReport:
    """What the engine did: steps planned, commands clamped, sensor readings held."""

    steps: int = 0
    clamped_commands: int = 0
    clamp_reports: list[str] = field(default_factory=list)
    sensors_held: dict[str, int] = field(default_factory=dict)
    ik_clipped_samples: int = 0
    steps_adjusted: int = 0
    pushes_detected: int = 0
    swing_replans: int = 0
    quick_steps: int = 0
    ik_pulled_in: int = 0
    ik_failures: int = 0
    mode_steps: dict[str, int] = field(default_factory=dict)  # steps planned in each gait mode (engine/modes.py)
    arm_catches: int | None = None  # arms thrown by the arm catch (engine/arm_catch.py); None: no catch

    def to_dict(self) -> dict:
        modes = {"mode_steps": dict(self.mode_steps)} if self.mode_steps else {}  # only for gaits with modes
        if self.arm_catches is not None:  # only for gaits with an arm catch
            modes["arm_catches"] = self.arm_catches
        return {
            "steps_planned": self.steps,
            "clamped_commands": self.clamped_commands,
            "clamp_reports": list(self.clamp_reports),
            "sensors_held": dict(self.sensors_held),
            "sensors_held_total": int(sum(self.sensors_held.values())),
            "ik_clipped_samples": self.ik_clipped_samples,
            "steps_adjusted": self.steps_adjusted,
            "pushes_detected": self.pushes_detected,
            "swing_replans": self.swing_replans,
            "quick_steps": self.quick_steps,
            "ik_pulled_in": self.ik_pulled_in,
            "ik_failures": self.ik_failures,
            **modes,
        }
