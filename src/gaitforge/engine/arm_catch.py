"""Arm catch: both arms thrown forward when a push from the front tips the body back over its heels.

A push at the torso from the front turns a Nao back about its heels at once (its sole reaches 5.1 cm behind the
ankle and 9.9 cm ahead of it, docs/balance.md, session 15): the whole body tips, the legs with it, and each
capture step lands with the leg turned with the body, in front of the CoM rather than behind it. People throw
their arms forward then. Two things of that act on the body within the first 0.1–0.2 s, before any step lands:

* the arms' centre of mass moves forward: raising arms of mass m_a (both) with their centre r_a from the
  shoulder by δ from hanging moves the whole CoM by Δx ≈ m_a·r_a·sin δ / M forward (``nao``: m_a 1.16 kg,
  r_a ≈ 0.1 m, M 5.3 kg; δ = 1 rad: 1.8 cm, a third of the heel's lever);
* the shoulders' torque that swings them forward-up pitches the rest of the body forward (the arms turn in the
  sense the body is falling, so the reaction turns it back): ΔL_body = −I_arms·Δδ̇ about the shoulders' axis.

On ``nao`` in MuJoCo (``gaits/nao-push-preview.json``, 3 N·s from the front, 20 push times) raising both
shoulders by 1 rad 0.05 s after the push began, held 1 s: 20 of 20 survived against 16; 0.1 s after it, 14:
it is the first tenth of a second that counts, so the catch fires on the capture-point stepper's push detection
(:mod:`~gaitforge.engine.step_adjust`), which sees a 3 N·s push 0.04–0.06 s after it began.

:class:`ArmCatch` keeps one catch at a time: on a push whose heading-frame error (as detected) points back and
mostly fore-aft (|e_x| ≥ ``FORE_AFT``·|e|) the shoulders' pitch goes ``forward`` rad toward the front at once (a
step in the target: the servos' own speed limits it), ``back`` rad toward the back for a push from behind;
it is held while the push lasts and ``hold`` s after, then lowered to the arms' own angles over ``lower`` s
(a smoothstep). The offset is turned into each joint's sense by its axis as :mod:`~gaitforge.engine.arm_swing`
does, added to the arm swing's angles (or to the rest pose without one) and kept within the joint's range.
Off (``arm_catch`` and ``arm_catch_back`` 0, the default) the engine drives the arms as before, to the bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitforge.engine.arm_swing import Shoulders
from gaitforge.engine.extra_keys import Number, check_settings, read_settings
from gaitforge.robot.schema import Robot

#: A push fires the catch when its error is at least this share of its length fore-aft (within ±60°).
FORE_AFT = 0.5

WHERE = "arm catch: extra"
#: The gait-file keys of this stage (``extra``).
KEYS = (
    Number("arm_catch", "forward", 0.0, high=2.0, what="the shoulders' pitch toward the front (rad) when pushed "
                                                       "from the front"),  # fmt: skip
    Number("arm_catch_back", "back", 0.0, high=1.0, what="the shoulders' pitch toward the back (rad) when pushed "
                                                        "from behind"),  # fmt: skip
    Number("arm_catch_hold", "hold", 0.0, high=5.0, what="a time (s) held after the push is over"),
    Number("arm_catch_lower", "lower", 0.0, closed=False, high=5.0, what="a time (s) to lower the arms"),
)


@dataclass(frozen=True)
class ArmCatchSettings:
    """The shoulders' pitch offsets (rad, 0: off) for a push from the front and from behind, and the times (s)
    they are held after the push and lowered over."""

    forward: float = 0.0
    back: float = 0.0
    hold: float = 0.5
    lower: float = 0.5

    def __post_init__(self) -> None:
        check_settings(self, KEYS, WHERE)

    @property
    def on(self) -> bool:
        return self.forward > 0.0 or self.back > 0.0

    @classmethod
    def from_extra(cls, extra) -> ArmCatchSettings:
        return read_settings(cls, extra, KEYS, WHERE)


class ArmCatch:
    """One catch at a time, driven by the push detector each cycle (see the module docstring)."""

    def __init__(self, robot: Robot, settings: ArmCatchSettings) -> None:
        self.settings = settings
        self.joints = Shoulders.of(robot, "arm_catch")
        self.names = self.joints.names
        self.reset()

    def reset(self) -> None:
        self.amount = 0.0  # rad toward the back (+) or the front (−) of the catch now under way
        self.released: float | None = None  # when its push was over
        self.active = False
        self.catches = 0

    def update(self, t: float, pushed: bool, error: np.ndarray) -> None:
        """This cycle's push state and the error as detected (heading frame, forward and sideways)."""
        if pushed and not self.active:
            self.active, self.released = True, None
            ex, ey = float(error[0]), float(error[1])
            fore_aft = abs(ex) >= FORE_AFT * math.hypot(ex, ey)
            amount = -self.settings.forward if ex < 0.0 else self.settings.back
            if fore_aft and amount != 0.0:
                self.amount = amount
                self.catches += 1
        elif not pushed and self.active:
            self.active, self.released = False, t

    def offset(self, t: float) -> float:
        """The offset now (rad, + toward the back): whole while the push is on and ``hold`` after, then lowered."""
        if self.amount == 0.0 or self.released is None:
            return self.amount
        s = (t - self.released - self.settings.hold) / self.settings.lower
        if s >= 1.0:
            self.amount = 0.0
            return 0.0
        s = min(max(s, 0.0), 1.0)
        return self.amount * (1.0 - s * s * (3.0 - 2.0 * s))

    def apply(self, t: float, angles: np.ndarray) -> np.ndarray:
        """The (left, right) shoulder pitch ``angles`` with the catch's offset now, within the joints' ranges."""
        offset = self.offset(t)
        if offset == 0.0:
            return angles
        return self.joints.moved(angles, offset)


def arm_catch(robot: Robot, extra) -> ArmCatch | None:
    """The arm catch where the gait's ``extra`` asks for one (``arm_catch`` or ``arm_catch_back`` > 0), else None."""
    settings = ArmCatchSettings.from_extra(extra)
    return ArmCatch(robot, settings) if settings.on else None
