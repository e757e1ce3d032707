"""Where the commands come from: constant, a schedule, random every few seconds, or walking to waypoints.

A *command source* is called once per control cycle with the walk's time
and, where the body knows it, its pose (x, y, heading) in the start frame;
it returns the :class:`~gaitforge.engine.command.WalkCommand` for that cycle.
All are plain Python on numbers, shared by MuJoCo and the RoboCup agents.

:class:`WaypointNavigator` walks to each target pose in turn: a
proportional controller on the position error in the robot's frame (vx, vy)
and on the heading error (vyaw), slowed near the target, where an integral
of the position error takes out the creep of a body stepping in place (K1 in
MuJoCo: 2–3 cm/s forward, which held it 4–6 cm past the target for 220 s under
the proportional term alone), then a stop; once
standing it reads the pose error: within ``accept_m`` / ``accept_rad`` the
waypoint is reached, else it walks on to it again (``retries`` times at most,
then it is recorded as not reached) and goes on to the next; with ``pass_through`` it stops only on
the last waypoint and counts each other one reached as it walks through it. Walking, it
stops once the pose *averaged over the last* ``average_s`` (the gait period)
is within ``tolerance_m`` / ``tolerance_rad``: every step swings the torso
(K1: ±4–8° of yaw and centimetres sideways), so the pose of one instant may
never be within them together while the walk stands on the target. With ``steer_average``
(a gait's ``extra["nav_steer_average"]``, :func:`navigator_settings`) it also steers on that averaged
heading ψ̄ (the turn command k·(θ − ψ̄) and the frame of the position error), the position kept as
it is now: K1-omni's torso yaws ±5–15° a step with its soles, and steering on that swing turned the
command ±0.2–0.5 rad/s each step and tipped K1 slowing into its first waypoint (3 falls in 9 single-waypoint
walks, 0.6–2 m; averaged, 0). With ``still_s`` > 0 the standing error is read only once the pose has
kept within ``still_m`` and ``still_rad`` over the last ``still_s`` (at most ``settle_max_s`` after the
stop): a stop ramped down over gait periods is still stepping ``settle_s`` after it (K1-omni: for ~2.2 s).
With ``stop_lead_m`` = ℓ the walk stops at the waypoint moved back by ℓ along its heading,
(x − ℓ·cos θ, y − ℓ·sin θ, θ); the standing error is still read against the waypoint itself (K1-omni's stop
ends 4–6 cm on, the creep of its last steps).
:func:`tracking_summary` scores how well the measured torso followed the
commands (RMS of the velocity error per axis, measured over one gait period,
after ``settle`` s of each new command). :class:`ScheduledCommands` plays
``--command "VX,VY,VYAW@T;…"`` (each command from its start time on), and
:func:`switch_response` says, for each change, how long the measured velocity
took to come and stay within ±20 % of the new command.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from gaitforge.engine.command import STOP, WalkCommand, WalkLimits
from gaitforge.engine.extra_keys import Choice, Number
from gaitforge.engine.footsteps import Pose2, wrap
from gaitforge.errors import GaitforgeError


class CommandSource(Protocol):
    """``source(t, pose) -> WalkCommand``; ``pose`` None where the body does not know its pose."""

    def __call__(self, t: float, pose: Pose2 | None) -> WalkCommand: ...


@dataclass
class ConstantCommand:
    """The same command throughout."""

    command: WalkCommand

    def __call__(self, t: float, pose: Pose2 | None) -> WalkCommand:
        return self.command


class ScheduledCommands:
    """A command from each start time on: ``[(t0, command0), (t1, command1), …]``, times increasing from 0."""

    def __init__(self, schedule: list[tuple[float, WalkCommand]]) -> None:
        if not schedule:
            raise GaitforgeError("a command schedule needs at least one COMMAND@TIME")
        times = [t for t, _ in schedule]
        if times[0] != 0.0 or any(b <= a for a, b in zip(times, times[1:])):
            raise GaitforgeError(f"--command schedule times must start at 0 and increase, got {times}")
        self.schedule = [(float(t), c) for t, c in schedule]

    @classmethod
    def parse(cls, text: str) -> ScheduledCommands:
        """``"VX,VY,VYAW@T;…"`` (m/s, m/s, rad/s from T s on; ``stop@T`` stands), e.g.
        ``"0.15,0,0@0;0,0,0.5@10"``; a one-line error naming the bad part."""
        schedule = []
        for part in (p.strip() for p in text.split(";")):
            if not part:
                continue
            command, at, time = part.rpartition("@")
            try:
                start = float(time)
            except ValueError:
                start = math.nan
            if not at or not (math.isfinite(start) and start >= 0):
                raise GaitforgeError(f"--command schedule: {part!r} must be VX,VY,VYAW@T (T: start time, s ≥ 0)")
            try:
                schedule.append((start, WalkCommand.parse(command)))
            except GaitforgeError:
                raise GaitforgeError(f"--command schedule: {part!r} must be VX,VY,VYAW@T or stop@T") from None
        return cls(schedule)

    @property
    def change_times(self) -> list[float]:
        return [t for t, _ in self.schedule[1:]]

    def __call__(self, t: float, pose: Pose2 | None) -> WalkCommand:
        current = self.schedule[0][1]
        for start, command in self.schedule:
            if t + 1e-9 < start:
                break
            current = command
        return current


class RandomCommands:
    """A new uniformly random command within ``limits`` every ``every`` s, from ``seed``."""

    def __init__(self, limits: WalkLimits, seed: int = 0, every: float = 2.0) -> None:
        if not every > 0:
            raise GaitforgeError(f"random commands need a positive interval, got {every}")
        self.limits, self.every = limits, float(every)
        self.rng = np.random.default_rng(seed)
        self._commands: list[WalkCommand] = []

    def _draw(self) -> WalkCommand:
        lim = self.limits
        return WalkCommand(
            float(self.rng.uniform(-lim.max_vx_back, lim.max_vx)),
            float(self.rng.uniform(-lim.max_vy, lim.max_vy)),
            float(self.rng.uniform(-lim.max_vyaw, lim.max_vyaw)),
        )

    def __call__(self, t: float, pose: Pose2 | None) -> WalkCommand:
        k = int(t // self.every)
        while len(self._commands) <= k:
            self._commands.append(self._draw())
        return self._commands[k]


def parse_waypoints(text: str) -> list[Pose2]:
    """``"x,y,θ;x,y,θ;…"`` (m, m, degrees, start frame) → poses (θ in rad); a one-line error otherwise."""
    poses = []
    for i, part in enumerate(p for p in text.split(";") if p.strip()):
        try:
            values = [float(v) for v in part.split(",")]
        except ValueError:
            values = []
        if len(values) != 3 or not all(math.isfinite(v) for v in values):
            raise GaitforgeError(f"--waypoints: waypoint {i + 1} must be x,y,θ (m, m, degrees), got {part.strip()!r}")
        poses.append(Pose2(values[0], values[1], math.radians(values[2])))
    if not poses:
        raise GaitforgeError(f"--waypoints needs at least one x,y,θ, got {text!r}")
    return poses


@dataclass
class WaypointResult:
    """One waypoint: the target, whether and when it was reached, and the pose error then (or at the end)."""

    target: Pose2
    reached: bool = False
    error_m: float = math.nan
    error_deg: float = math.nan
    time_s: float = math.nan
    walking: bool = False  # reached walking through (the pose averaged over a period), not standing on it

    def to_dict(self) -> dict:
        return {"target": [self.target.x, self.target.y, math.degrees(self.target.yaw)], "reached": self.reached,
                "error_m": self.error_m, "error_deg": self.error_deg, "time_s": self.time_s,
                "how": "walking" if self.walking else "standing"}  # fmt: skip


@dataclass
class WaypointNavigator:
    """Walks to each waypoint in turn (see the module docstring)."""

    targets: list[Pose2]
    limits: WalkLimits
    tolerance_m: float = 0.03
    tolerance_rad: float = math.radians(3.0)
    gain: float = 1.5  # 1/s: speed per metre of error
    turn_gain: float = 1.5  # 1/s
    settle_s: float = 1.2  # standing this long after the stop before the error is read
    max_speed: float | None = None  # m/s, at most the limits' (default: the limits')
    accept_m: float = 0.04  # standing this close (and within accept_rad) counts as reached ...
    accept_rad: float = math.radians(4.0)
    retries: int = 4  # ... else it walks on to the pose again, this many times at most
    average_s: float = 0.0  # walking, the stop test reads the pose averaged over this long (0: the pose now)
    creep_m: float = 0.2  # within this of the target the speed gain is scaled down
    integral_gain: float = 0.5  # 1/s²: the position error's integral within integral_m of the target, where
    integral_m: float = 0.08  # the proportional term alone held K1 (stepping in place it creeps 2–3 cm/s)
    pass_through: bool = False  # walk through every waypoint but the last instead of stopping on each
    steer_average: bool = False  # steer on the heading averaged over average_s (see the module docstring)
    still_s: float = 0.0  # > 0: read the standing error only once the pose has kept within still_m and
    still_m: float = 0.003  # still_rad over the last still_s (at most settle_max_s after the stop): a stop
    still_rad: float = math.radians(0.5)  # ramped down over periods is still stepping settle_s after it
    settle_max_s: float = 6.0
    stop_lead_m: float = 0.0  # stop this far short of a waypoint along its heading (K1-omni's stop ends ~5 cm on)
    results: list[WaypointResult] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.average_s) and self.average_s >= 0):
            raise GaitforgeError(f"the waypoint navigator's average_s must be a time >= 0 s, got {self.average_s!r}")
        self.results = [WaypointResult(t) for t in self.targets]
        self._i = 0
        self._tries = 0
        self._stopped_at: float | None = None
        self._recent: deque[tuple[float, float, float, float, float]] = deque()  # t, x, y, cos ψ, sin ψ
        self._integral = [0.0, 0.0]  # ∫ e dt (m·s), robot frame, within creep_m
        self._last_t: float | None = None
        self._standing: deque[tuple[float, float, float, float]] = deque()  # t, x, y, ψ since the stop

    def _still(self, t: float, pose: Pose2) -> bool:
        """Whether the body stands still: with ``still_s`` > 0, the pose's spread over the last ``still_s``
        within ``still_m`` (x and y) and ``still_rad``, or ``settle_max_s`` gone since the stop."""
        if self.still_s <= 0 or self._stopped_at is None or t - self._stopped_at >= self.settle_max_s:
            return True
        recent = self._standing
        recent.append((t, pose.x, pose.y, pose.yaw))
        while recent[0][0] < t - self.still_s - 1e-9:
            recent.popleft()
        if recent[-1][0] - recent[0][0] < self.still_s - 1e-9:
            return False
        spread = [max(r[k] for r in recent) - min(r[k] for r in recent) for k in (1, 2)]
        turn = max(abs(wrap(r[3] - pose.yaw)) for r in recent)
        return max(spread) <= self.still_m and turn <= self.still_rad

    def _averaged(self, t: float, pose: Pose2) -> Pose2:
        """``pose`` averaged over the last :attr:`average_s` (the heading as the mean of its unit vectors)."""
        if self.average_s <= 0:
            return pose
        recent = self._recent
        recent.append((t, pose.x, pose.y, math.cos(pose.yaw), math.sin(pose.yaw)))
        while recent[0][0] < t - self.average_s + 1e-9:
            recent.popleft()
        n = len(recent)
        sums = [sum(r[k] for r in recent) for k in range(1, 5)]
        return Pose2(sums[0] / n, sums[1] / n, math.atan2(sums[3], sums[2]))

    @property
    def done(self) -> bool:
        return self._i >= len(self.targets)

    def _error(self, pose: Pose2, led: bool = False) -> tuple[float, float, float]:
        """The target in ``pose``'s frame; ``led``: a waypoint to stop on moved ``stop_lead_m`` back along its
        heading, where the walk is to stop."""
        target = self.targets[self._i]
        lead = self.stop_lead_m if led and not (self.pass_through and self._i < len(self.targets) - 1) else 0.0
        c, s = math.cos(target.yaw), math.sin(target.yaw)
        rel = pose.relative(Pose2(target.x - lead * c, target.y - lead * s, target.yaw))
        return rel.x, rel.y, rel.yaw

    def __call__(self, t: float, pose: Pose2 | None) -> WalkCommand:
        if self.done:
            return STOP
        if pose is None:
            raise GaitforgeError("--waypoints needs the body's pose (ground truth or odometry), which it does not give")
        ex, ey, eyaw = self._error(pose)
        distance = math.hypot(ex, ey)
        if self._stopped_at is not None:
            still = self._still(t, pose)  # kept from the stop on
            if t - self._stopped_at < self.settle_s or not still:
                return STOP
            result = self.results[self._i]
            result.error_m, result.error_deg, result.time_s = distance, abs(math.degrees(eyaw)), t
            self._stopped_at = None
            # The stop step puts the hip between the feet, a little off where the walk stopped: walk on if
            # the standing pose is not good enough, else go on to the next waypoint.
            if (distance > self.accept_m or abs(eyaw) > self.accept_rad) and self._tries < self.retries:
                self._tries += 1
                return self._drive(*self._error(pose, led=True))
            result.reached = distance <= self.accept_m and abs(eyaw) <= self.accept_rad
            self._i += 1
            self._tries = 0
            return STOP if self.done else self(t, pose)
        led = self.stop_lead_m > 0
        averaged = self._averaged(t, pose)
        mx, my, myaw = self._error(averaged, led)
        if self.steer_average:
            pose = Pose2(pose.x, pose.y, averaged.yaw)
        if self.steer_average or led:
            ex, ey, eyaw = self._error(pose, led)
        if math.hypot(mx, my) < self.tolerance_m and abs(myaw) < self.tolerance_rad:
            if self.pass_through and self._i < len(self.targets) - 1:
                return self._pass(t, pose, math.hypot(mx, my), myaw)
            self._stopped_at = t
            self._recent.clear()
            self._standing.clear()
            self._integral, self._last_t = [0.0, 0.0], None
            return STOP
        self._integrate(t, ex, ey)
        return self._drive(ex, ey, eyaw)

    def _pass(self, t: float, pose: Pose2, distance: float, eyaw: float) -> WalkCommand:
        """Count the waypoint reached walking (its averaged pose within the tolerances) and head for the next
        (``pose``: the pose it steers on)."""
        result = self.results[self._i]
        result.reached, result.walking = True, True
        result.error_m, result.error_deg, result.time_s = distance, abs(math.degrees(eyaw)), t
        self._i += 1
        self._tries = 0
        self._integral, self._last_t = [0.0, 0.0], None
        return self._drive(*self._error(pose))

    def _integrate(self, t: float, ex: float, ey: float) -> None:
        """Add the error over the time since the last cycle to the integral, within ``integral_m`` of the target,
        each axis' term held to what a third of the speed limit needs (no wind-up while turning on the spot)."""
        dt = 0.0 if self._last_t is None else max(0.0, t - self._last_t)
        self._last_t = t
        if self.integral_gain <= 0 or math.hypot(ex, ey) > self.integral_m:
            self._integral = [0.0, 0.0]
            return
        top = (self.limits.max_vx if self.max_speed is None else min(self.limits.max_vx, self.max_speed)) / 3
        cap = top / self.integral_gain
        self._integral = [float(np.clip(i + e * dt, -cap, cap)) for i, e in zip(self._integral, (ex, ey))]

    def _drive(self, ex: float, ey: float, eyaw: float) -> WalkCommand:
        lim = self.limits
        top = lim.max_vx if self.max_speed is None else min(lim.max_vx, self.max_speed)
        distance = math.hypot(ex, ey)
        creep = self.gain * max(0.4, distance / self.creep_m)  # creep in: short last steps
        gain = self.gain if distance > self.creep_m else creep
        vx = gain * ex + self.integral_gain * self._integral[0]
        vy = gain * ey + self.integral_gain * self._integral[1]
        scale = max(1.0, vx / top if vx > 0 else -vx / max(lim.max_vx_back, 1e-9), abs(vy) / max(lim.max_vy, 1e-9))
        vyaw = float(np.clip(self.turn_gain * eyaw, -lim.max_vyaw, lim.max_vyaw))
        return WalkCommand(vx / scale, vy / scale, vyaw)

    def finish(self, t: float, pose: Pose2 | None) -> None:
        """At the end of the run: the error to the waypoint still being walked to."""
        if not self.done and pose is not None:
            ex, ey, eyaw = self._error(pose)
            r = self.results[self._i]
            r.error_m, r.error_deg, r.time_s = math.hypot(ex, ey), abs(math.degrees(eyaw)), t


#: The navigator's settings a gait file may give in its ``extra``, each key with the field it sets and its range.
KEYS = (Choice("nav_steer_average", "steer_average"),
        Number("nav_integral_m", "integral_m", 0.0, closed=False, what="a distance (m)"),
        Number("nav_max_speed", "max_speed", 0.0, closed=False, what="a speed (m/s)"),
        Number("nav_still_s", "still_s", 0.0, closed=False, what="a time (s)"),
        Number("nav_stop_lead_m", "stop_lead_m", 0.0, closed=False, what="a distance (m)"))


def navigator_settings(extra: Mapping[str, float]) -> dict[str, bool | float]:
    """The :class:`WaypointNavigator` fields a gait file's ``extra`` sets (:data:`KEYS`, the typed reader of
    :mod:`~gaitforge.engine.extra_keys`): ``nav_steer_average`` 0 or 1, ``nav_integral_m`` a distance > 0 m,
    ``nav_max_speed`` a speed > 0 m/s (the navigator's top speed, at most the limits'), ``nav_still_s`` a time
    > 0 s (read the standing error once the body has stood still that long), ``nav_stop_lead_m`` a distance
    > 0 m (stop that far short of a waypoint); a one-line error naming a bad one and its value."""
    out: dict[str, bool | float] = {}
    for spec in KEYS:
        value = spec.value(extra, "waypoint navigator: extra")
        if value is not None:
            out[spec.field] = value
    return out


def tracking_summary(t: np.ndarray, commands: np.ndarray, poses: np.ndarray, period: float,
                     settle: float = 1.0) -> dict[str, float | int]:  # fmt: skip
    """RMS error (per axis) of the measured velocity in the robot's frame against the commands.

    ``commands`` (n, 3): vx, vy, vyaw per cycle (NaN: a stop); ``poses`` (n, 3): x, y, yaw.
    The measured velocity is the change over one gait period, centred (the sway averages out),
    rotated into the robot's heading at the centre; a cycle counts from ``settle`` s after a command
    change (and once its window has left the change behind) while its window ends before the next
    change; stops are left out.
    """
    n = t.size
    if n < 3:
        return {"samples": 0}
    dt = float(np.median(np.diff(t)))
    half = max(1, int(round(period / 2 / dt)))
    yaw = np.unwrap(poses[:, 2])
    idx = np.arange(half, n - half)
    if idx.size == 0:
        return {"samples": 0}
    d = poses[idx + half, :2] - poses[idx - half, :2]
    span = t[idx + half] - t[idx - half]
    c, s = np.cos(yaw[idx]), np.sin(yaw[idx])
    measured = np.column_stack([(c * d[:, 0] + s * d[:, 1]) / span, (-s * d[:, 0] + c * d[:, 1]) / span,
                                (yaw[idx + half] - yaw[idx - half]) / span])  # fmt: skip
    changed = np.zeros(n, dtype=bool)
    changed[1:] = np.any(commands[1:] != commands[:-1], axis=1) & ~np.all(np.isnan(commands[1:]), axis=1)
    last_change = np.maximum.accumulate(np.where(changed | (np.arange(n) == 0), t, -np.inf))
    next_change = np.minimum.accumulate(np.where(changed, t, np.inf)[::-1])[::-1]
    # A cycle counts once the change before it has settled, and while its window ends before the next change.
    ok = (t[idx] - last_change[idx] >= max(settle, period / 2) - 1e-9) & (next_change[idx] - t[idx] > period / 2 + 1e-9)
    ok &= np.isfinite(commands[idx - half]).all(axis=1) & np.isfinite(commands[idx + half]).all(axis=1)
    ok &= np.isfinite(commands[idx]).all(axis=1)  # a stop between two commands is no command to score
    if not ok.any():
        return {"samples": 0}
    err = measured[ok] - commands[idx][ok]
    rms = np.sqrt(np.mean(err**2, axis=0))
    return {"vx_rms_mps": float(rms[0]), "vy_rms_mps": float(rms[1]), "vyaw_rms_radps": float(rms[2]),
            "samples": int(ok.sum())}  # fmt: skip


def heading_and_drift(poses: np.ndarray, commands: np.ndarray, dt: float,
                      period: float | None = None) -> dict[str, float]:  # fmt: skip
    """Heading drift (degrees) and the lateral drift (m) of the torso across its start heading, with the
    distance along it.

    The heading error at sample k is e_k = ψ_k − ψ_0 − Σ_{j<k} ω_j·dt (the commanded yaw rates ω before
    it). Every step swings the trunk's yaw about the walk's heading (K1: ±15° while its heading holds
    within 0.5°), so with the gait's ``period`` T the drift is e averaged over the last T
    (``heading_drift_deg``); ``heading_final_deg`` is e at the last sample (the drift without ``period``),
    ``heading_wander_deg`` the largest |e| averaged over any T of the walk, ``heading_swing_deg`` the
    largest |e − its T-average| (the step's own swing).
    """
    if poses.shape[0] == 0:
        return {"heading_drift_deg": 0.0, "lateral_drift_m": 0.0}
    turn = np.nan_to_num(np.asarray(commands, dtype=float)[:, 2]) * dt
    error = np.unwrap(poses[:, 2]) - poses[0, 2] - np.concatenate([[0.0], np.cumsum(turn)[:-1]])
    final = wrap(float(error[-1]))
    c, s = math.cos(poses[0, 2]), math.sin(poses[0, 2])
    dx, dy = poses[-1, 0] - poses[0, 0], poses[-1, 1] - poses[0, 1]
    out = {"heading_drift_deg": math.degrees(final), "lateral_drift_m": float(-s * dx + c * dy),
           "along_m": float(c * dx + s * dy)}  # fmt: skip
    if period is None:
        return out
    window = int(min(error.size, max(1, round(period / dt))))
    mean = np.convolve(error, np.ones(window) / window, mode="valid")  # the T-averages, one per full window
    middle = error[window // 2: window // 2 + mean.size]
    out.update(heading_drift_deg=math.degrees(wrap(float(mean[-1]))), heading_final_deg=math.degrees(final),
               heading_wander_deg=math.degrees(float(np.abs(mean).max())),
               heading_swing_deg=math.degrees(float(np.abs(middle - mean).max())))  # fmt: skip
    return out


#: Below these the ±20 % band of a command is this wide instead (m/s, m/s, rad/s): a zero command's band.
SWITCH_FLOOR = (0.02, 0.02, 0.05)


def switch_response(t: np.ndarray, commands: np.ndarray, poses: np.ndarray, period: float,
                    tolerance: float = 0.2) -> list[dict]:  # fmt: skip
    """For each command change: how long after it the measured velocity comes, and stays, within
    ±``tolerance`` of the new command, per axis (s; None if it never does before the next change).

    ``commands`` (n, 3): vx, vy, vyaw per cycle (NaN: a stop, left out); ``poses`` (n, 3): x, y, yaw.
    The velocity at t is measured over a trailing window: vx and vy over the gait period T (t − T … t,
    rotated into the heading at its middle: the sway averages out), vyaw over one step T/2 (each step of
    a turn turns the trunk by its planned angle, so this is the step's own turn rate; a perfect step
    response is inside the ±20 % band 0.8 of a window after the change); ``vyaw_cycle_s`` measures the turn
    over T as vx and vy are (a trunk that swings in yaw each step, as on rcssserver3d, where the per-step
    rate swings ±0.2 rad/s about a 0.6 rad/s turn, averages out). The band is
    ±tolerance·|command|, at least :data:`SWITCH_FLOOR`. Commands held for less than T (a waypoint
    navigator changes its command every cycle) are left out. A change is a cycle whose command differs
    from the one before.
    """
    n = t.size
    if n < 3:
        return []
    dt = float(np.median(np.diff(t)))
    yaw = np.unwrap(poses[:, 2])
    measured = np.full((n, 3), np.nan)
    lag = max(1, int(round(period / dt)))
    i = np.arange(lag, n)
    mid = (i + i - lag) // 2
    d = poses[i, :2] - poses[i - lag, :2]
    span = t[i] - t[i - lag]
    c, s = np.cos(yaw[mid]), np.sin(yaw[mid])
    measured[i, 0] = (c * d[:, 0] + s * d[:, 1]) / span
    measured[i, 1] = (-s * d[:, 0] + c * d[:, 1]) / span
    step = max(1, int(round(period / 2 / dt)))
    measured[step:, 2] = (yaw[step:] - yaw[:-step]) / (t[step:] - t[:-step])
    cycle_yaw = np.full(n, np.nan)
    cycle_yaw[i] = (yaw[i] - yaw[i - lag]) / span
    same = (commands[1:] == commands[:-1]) | (np.isnan(commands[1:]) & np.isnan(commands[:-1]))
    changes = np.flatnonzero(~same.all(axis=1)) + 1
    out = []
    for k, start in enumerate(changes):
        end = changes[k + 1] if k + 1 < len(changes) else n
        command = commands[start]
        if not np.isfinite(command).all() or t[end - 1] - t[start] < period:
            continue  # a stop, or a command held shorter than the measuring window (a navigator's)
        entry: dict = {"t_s": float(t[start]), "command": [float(v) for v in command],
                       "window_s": [period, period, period / 2]}  # fmt: skip
        for axis, name in enumerate(("vx_s", "vy_s", "vyaw_s")):
            entry[name] = _settled(t, measured[:, axis], command[axis], axis, start, end, tolerance)
        entry["vyaw_cycle_s"] = _settled(t, cycle_yaw, command[2], 2, start, end, tolerance)
        out.append(entry)
    return out


def _settled(t: np.ndarray, measured: np.ndarray, target: float, axis: int, start: int, end: int,
             tolerance: float) -> float | None:  # fmt: skip
    """How long after ``t[start]`` ``measured`` comes, and stays until ``end``, within the band about ``target``."""
    band = max(tolerance * abs(target), SWITCH_FLOOR[axis])
    outside = np.flatnonzero(~(np.abs(measured[start:end] - target) <= band))
    first = 0 if outside.size == 0 else int(outside[-1]) + 1
    return None if first >= end - start else float(t[start + first] - t[start])
