"""Push recovery beyond one step: sideways steps only where they help, and two steps for a push toward the stance foot.

Plain numbers and the :mod:`~gaitforge.engine.step_adjust` parts only; the engine's side is
:mod:`~gaitforge.engine.capture_stepping`. Everything here is off unless a gait file's ``extra`` asks for it
(:class:`RecoverySettings`), so a gait without these keys walks as before, to the bit.

**1. Sideways steps where they help** (:func:`side_allowed`). The capture step Δ = g·e·e^{ω·t} of
:mod:`~gaitforge.engine.step_adjust` moves the landing along the error e. Sideways (heading frame, e_y > 0 to
the left) it can only move the swing foot *away* from the stance foot when the error points to the swing
foot's side, σ·e_y > 0 (σ = +1 for a left swing, −1 for a right one); toward the stance foot the legs' limit
(never crossing) stops it at the soles' gap and the narrowed step only shortens the lever the next step needs.
And the foot must still have time to get there: the sideways part is used for a swing whose heel strike is at
least ``min_left`` s away when the swing is first re-planned, and only for a push at least as much sideways as
forward or back, |e_y| ≥ r·|e_x| (``ratio`` r, default 1), which keeps the diagonal pushes from behind (135°, 225°)
on their forward steps (measured: sideways steps cost there; docs/balance.md, sessions 10 and 11).

**2. Two steps for a push toward the stance foot's side** (:class:`TwoStep`). Pushed toward the stance foot
(σ·e_y < 0, the crossing case of :meth:`~gaitforge.engine.step_adjust.CaptureStepper.crossing`), the swing
foot cannot step out under the push. The capture point ξ runs away from the centre of pressure p on the
stance sole's outer edge as ξ − p = (ξ₀ − p)·e^{ω·t}, and only the *other* foot — the stance foot, on the push's
side — can be put beyond it, after the swing foot has taken the weight. So the recovery is two steps:

* the swing lands **soon and near**: a quick step (:class:`~gaitforge.engine.swing_replan.SwingWarp`) that lands
  ``first_time`` s after the decision (no faster than ``max_speedup`` allows), no farther ahead of the stance
  ankle than ``first_reach`` and as narrow as the limits allow (never crossing), also from the toe phase
  (the foot's offset then starts at its toe-off, so the toe does not drag);
* the **next step**, by the push's side's foot, is quick from its start — its heel strike ``second_time`` s
  after the step begins instead of T/2, the double support shortened with it — and its landing takes the whole
  capture step, sideways included with the weight ``second_gain`` (default: the gait's sideways weight; the
  first step's own is 0).

**3. A quieter push detector** (:class:`UsualError`, ``step_detect_learn`` α > 0). Walking sideways the
estimate's e swings by ±2–3 cm every step with nothing pushing (the body does not follow the planned sway
exactly), which the 2.5 cm sideways threshold reads as a push. The detector then sees e − ū(foot, τ), ū the mean
error at the same time τ into a step of the same foot, learned as an exponential average (rate α a step) whose
innovation is bounded by the threshold, so a push hardly enters it: a push is what the last steps did not do.
ū is held within 0.8 of the threshold ellipse. Only the detector sees e − ū (and the quick step's level); the
capture step still moves by e (moving it by e − ū too lost 5 of 240 trials at 3 N·s on nao-push.json; session 11).

Both quick steps keep the swing C² (the warp's φ′ = 1, φ″ = 0 at its ends) and re-plan the step's hip to its
planned end state at the earlier time (:func:`~gaitforge.engine.swing_replan.quick_segment`).

The smallest time of a quick step from now, with the warp's top speed-up bounded (φ′ ≤ 1 + 1.875·δ/D ≤ s_max,
δ the advance, D = t_new − now):

    t_new ≥ (now + c·t_strike)/(1 + c),   c = 1.875/(s_max − 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitforge.engine.extra_keys import Choice, Number, check_settings, number, read_settings
from gaitforge.errors import GaitforgeError

#: The sideways part of a capture step needs at least this long (s) to the heel strike when the swing is first
#: re-planned (nao-push.json, 3 N·s to the side, 40 phases: 0.12 s caught 13 and 19 of 40 at 90° and 270°, 0.05 s
#: 20 and 23; the detector fires 40–60 ms into the push, so 0.12 s missed the swing's first half; session 11).
SIDE_MIN_LEFT = 0.05
#: ... and a push at least this much more sideways than forward or back, |e_y| ≥ r·|e_x| (m): in the detector's
#: threshold units instead (|e_y|/t_y ≥ |e_x|/t_x), 135° pushes stepped sideways and lost 3 of 10 at 2.5 N·s.
SIDE_RATIO = 1.0
#: The two-step recovery's first (near) landing this long (s) after the decision, the second step's heel strike
#: this long after its start (T/2 = 0.3 s on nao-push.json), and the quick steps' largest speed-up.
FIRST_TIME, SECOND_TIME, MAX_SPEEDUP = 0.1, 0.2, 4.0


@dataclass(frozen=True)
class RecoverySettings:
    """The recovery's knobs (module docstring), each off or at its default unless the gait's ``extra`` sets it:
    ``side_gate`` (``step_side_gate``), ``side_min_left`` (``step_side_min_left``, s), ``side_ratio``
    (``step_side_ratio``, 0: any push), ``side_weight`` (``step_side_weight``: the sideways weight where allowed,
    None: the gait's ``step_axis_y``), ``two_step`` (``step_two_step``), ``first_time`` / ``first_reach`` /
    ``second_time`` / ``second_gain`` / ``max_speedup`` (``step_two_first_time``, ``step_two_first_reach``,
    ``step_two_second_time``, ``step_two_second_gain``, ``step_two_max_speedup``), ``learn`` (``step_detect_learn``,
    the usual error's rate a step in [0, 1], 0: off)."""

    side_gate: bool = False
    side_min_left: float = SIDE_MIN_LEFT
    side_weight: float | None = None
    side_ratio: float = SIDE_RATIO
    two_step: bool = False
    first_time: float = FIRST_TIME
    first_reach: float = 0.0
    second_time: float = SECOND_TIME
    second_gain: float | None = None
    max_speedup: float = MAX_SPEEDUP
    learn: float = 0.0

    def __post_init__(self) -> None:
        check_settings(self, KEYS, WHERE)

    @property
    def active(self) -> bool:
        return self.side_gate or self.two_step

    @classmethod
    def from_extra(cls, extra: dict) -> RecoverySettings:
        """The settings from a gait file's ``extra`` (keys in :data:`KEYS`), else the defaults (all off); a value
        of the wrong type or range is an error naming the key and the value, and so is a side gate with no
        sideways step to gate."""
        settings = read_settings(cls, extra, KEYS, WHERE)
        if settings.side_gate and not (settings.side_weight or number(extra, "step_axis_y", 0.0, WHERE)):
            raise GaitforgeError(f"{WHERE}: step_side_gate 1 gates sideways steps, but step_side_weight and "
                                 "step_axis_y are both 0 (no sideways step to gate): set one above 0")  # fmt: skip
        return settings


WHERE = "recovery"
#: The gait file's keys (``extra``) and the fields they set: each a finite number in its range, 0/1 for a switch.
KEYS = (
    Choice("step_side_gate", "side_gate"),
    Number("step_side_min_left", "side_min_left", 0.0),
    Number("step_side_weight", "side_weight", 0.0),
    Number("step_side_ratio", "side_ratio", 0.0),
    Choice("step_two_step", "two_step"),
    Number("step_two_first_time", "first_time", 0.0, closed=False),
    Number("step_two_first_reach", "first_reach"),
    Number("step_two_second_time", "second_time", 0.0, closed=False),
    Number("step_two_second_gain", "second_gain", 0.0),
    Number("step_two_max_speedup", "max_speedup", 1.0, closed=False),
    Number("step_detect_learn", "learn", 0.0, high=1.0),  # a rate
)


def toward_swing(error_heading, foot: str) -> float:
    """σ·e_y (m): the sideways error toward the swing ``foot``'s side (> 0) or the stance foot's (< 0)."""
    return (1.0 if foot == "L" else -1.0) * float(error_heading[1])


def side_allowed(error_heading, foot: str, t_left: float, settings: RecoverySettings) -> bool:
    """Whether a swing of ``foot`` with ``t_left`` s to its heel strike may step sideways (module docstring, 1)."""
    if toward_swing(error_heading, foot) <= 0.0 or t_left < settings.side_min_left:
        return False
    return abs(float(error_heading[1])) >= settings.side_ratio * abs(float(error_heading[0]))


def quick_time(now: float, t_strike: float, soon: float, max_speedup: float) -> float:
    """The earliest heel strike ≥ now + ``soon`` a warp of at most ``max_speedup`` allows (module docstring)."""
    c = 1.875 / max(max_speedup - 1.0, 1e-9)
    return max(now + soon, (now + c * t_strike) / (1.0 + c))


def real_time(warp, profile_time: float, lo: float, hi: float) -> float:
    """The clock time in [lo, hi] at which ``warp`` (monotone, clock -> profile time) reaches ``profile_time``
    (bisection to 0.1 ms); ``lo`` if it is reached already, ``hi`` if not by then."""
    if float(warp(np.array([lo]))[0]) >= profile_time:
        return lo
    if float(warp(np.array([hi]))[0]) <= profile_time:
        return hi
    while hi - lo > 1e-4:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if float(warp(np.array([mid]))[0]) < profile_time else (lo, mid)
    return hi


class TwoStep:
    """Which swings of a walk are the two-step recovery's (module docstring, 2), and each swing's sideways weight.

    ``decide(...)`` is asked once per swing while a push is on; it returns the swing's :class:`Plan`
    (kept for that swing), from the push's error (heading frame) at that moment."""

    @dataclass(frozen=True)
    class Plan:
        """``kind``: "near" (the first, crossing step), "out" (the step after it), or "plain"; ``side``: the
        sideways weight (None: the gait's own axes), ``quick``: land early (first or second step)."""

        kind: str
        side: float | None
        quick: bool

    def __init__(self, settings: RecoverySettings, axis_y: float) -> None:
        self.settings, self.axis_y = settings, float(axis_y)
        self.reset()

    def reset(self) -> None:
        self.owner: object | None = None
        self.plan: TwoStep.Plan | None = None
        self.near_index: int | None = None  # the step index of the last near step: the next one is "out"
        self.push = 0  # the detector's push count at the last decision
        self.near_steps = 0
        self.out_steps = 0

    def decide(self, owner: object, index: int, push: int, error_heading, foot: str, t_left: float,
               crossing: bool) -> TwoStep.Plan:  # fmt: skip
        """The plan of the swing ``owner`` (the walk's step number ``index``; ``push``: the detector's count, so
        that a push gets one near step, in the swing it is first seen in), the same for the swing once made."""
        if owner is self.owner and self.plan is not None:
            return self.plan
        s = self.settings
        weight = s.side_weight if s.side_weight is not None else self.axis_y
        plan = TwoStep.Plan("plain", None, False)
        first_swing, self.push = push != self.push, push
        if s.two_step and self.near_index == index - 1 and toward_swing(error_heading, foot) > 0.0:
            plan = TwoStep.Plan("out", s.second_gain if s.second_gain is not None else weight, True)
            self.out_steps += 1
        elif s.two_step and crossing and first_swing:
            plan = TwoStep.Plan("near", 0.0, True)
            self.near_steps += 1
            self.near_index = index
        elif s.side_gate:
            allowed = side_allowed(error_heading, foot, t_left, s)
            plan = TwoStep.Plan("plain", weight if allowed else 0.0, False)
        self.owner, self.plan = owner, plan
        return plan


class UsualError:
    """The capture-point error an unpushed walk has at each point of its step (module docstring, 3).

    One table per swing foot of e's mean (heading frame) by the time into the step in ``BIN`` s bins,
    each an exponential average ū ← ū + α·d (α = ``rate``) of every cycle's innovation d = e − ū, scaled down to
    the detector's ``threshold`` ellipse where it leaves it: a push moves ū by at most α of a threshold (and only at
    the points of the step it lasted for), while a sway that sets the detector off at the same point of every step
    is still learned (learning only unpushed cycles, such a point never would be). ū's size is held within
    ``HOLD`` of the threshold ellipse, so that what it learns can only raise the detection level along ū, to at
    most 1 + ``HOLD`` thresholds (a smaller push in that direction at that point of the step goes undetected).
    """

    BIN = 0.01
    BINS = 128  # the longest step it follows (s = BINS·BIN); later times share the last bin
    HOLD = 0.8

    def __init__(self, rate: float, threshold: tuple[float, float]) -> None:
        if not 0.0 < rate <= 1.0:
            raise GaitforgeError(f"recovery: the usual error's rate must be in (0, 1], got {rate!r}")
        self.rate, self.threshold = float(rate), (float(threshold[0]), float(threshold[1]))
        self.reset()

    def reset(self) -> None:
        """Forget what was learned (a new walk)."""
        self.table = {"L": np.zeros((self.BINS, 2)), "R": np.zeros((self.BINS, 2))}

    def _bin(self, tau: float) -> int:
        return min(max(int(round(tau / self.BIN)), 0), self.BINS - 1)

    def at(self, foot: str, tau: float) -> np.ndarray:
        """ū (heading frame, m) for a step of ``foot`` ``tau`` s after it began."""
        return self.table[foot][self._bin(tau)]

    def update(self, foot: str, tau: float, error) -> None:
        """Average this cycle's ``error`` in (its innovation within the threshold ellipse); ū held inside HOLD."""
        row = self.table[foot][self._bin(tau)]
        step = np.asarray(error, dtype=float) - row
        level = math.hypot(step[0] / self.threshold[0], step[1] / self.threshold[1])
        row += self.rate * (step / level if level > 1.0 else step)
        level = math.hypot(row[0] / self.threshold[0], row[1] / self.threshold[1])
        if level > self.HOLD:
            row *= self.HOLD / level
