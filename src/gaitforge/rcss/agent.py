"""A walking agent for the RoboCup 3D servers: rcssservermj (MuJoCo; K1, T1) and rcssserver3d (SimSpark; Nao).

The agent plays a :class:`~gaitforge.rcss.motion.Motion` (the walk engine, or
a fixed :class:`~gaitforge.rcss.program.CycleProgram`: joint targets for every
20 ms cycle) on the server and measures the walk the way Table 5-2 of the thesis does:
time, steps, falls, distance and speed.

What it does, cycle by cycle
----------------------------
1. **Connect and initialise.** rcssservermj: ``(init K1 <team> <num>)``.
   rcssserver3d: ``(scene rsg/agent/nao/nao.rsg)``, wait for the first
   perception, then ``(init (unum N)(teamname T))``.
2. **Beam** to the start pose (``(beam x y θ)``; rcssservermj mirrors x to
   the agent's half, so a left-team agent lands at ``-|x|`` facing +x).
3. **Stand**: interpolate (smoothstep) from the joints' angles to the
   program's first pose over ``stand_s`` (1 s), then hold it ``settle_s``.
   On rcssservermj a beam resets every joint to 0 and drops the robot from
   the model's spawn height (1 m for K1): it lands during the stand.
4. **Walk**: one program sample per cycle; the program loops (from its
   first pose) when it ends.
5. **Every cycle** answer the perception with exactly one message ending in
   ``(syn)`` (both servers' sync mode wait for it; rcssservermj drops an
   agent that is silent for 5 s).

Rules of the field
------------------
The agent never leaves play mode **BeforeKickOff**: it is the only mode in
which both servers accept a beam, the referee leaves a fallen robot alone
(rcssservermj's incapable-player rule is off) and game time stands still.
So the run is timed on the server's own clock by **counting cycles** (20 ms
each): a free-running SimSpark's ``now`` can be anywhere (and is a coarse
32-bit float) when the agent joins. If the play mode leaves BeforeKickOff
(someone kicked off), the run stops, incomplete.

* **Fall** (counted in ``falls``): rcssservermj, from the ground-truth torso
  orientation: the torso's up vector has ``z < up_min`` (0.6, 53° of tilt),
  or the torso is below ``height_ratio`` (0.6) of its standing height;
  rcssserver3d, from the accelerometer: low-pass filtered (``acc_alpha``),
  ``a_z / |a| < up_min`` for ``fall_confirm`` cycles in a row.
  After a fall the agent **re-beams to the start** (no get-up motion), stands
  and walks again. On rcssserver3d it first lies ``fold_s`` (1 s) moving the
  joints into the stand pose: SimSpark's beam turns the body upright as it
  lies, joints and all, and drops it, and from the fall's pose it fell again
  in the stand.
* **End of the field** (counted in ``rebeams``, not a fall): when the torso
  (rcssservermj) or the estimated position (rcssserver3d: beam x + planned
  distance, or its ground truth) passes ``rebeam_x``, the walk engine slows
  down and stops (:meth:`~gaitforge.rcss.motion.EngineMotion.stop`), stands
  ``settle_s``, and the agent re-beams to the start; a beam mid-stride drops
  the robot from one leg, which fell after about one beam in six at
  0.40–0.44 m/s. A fixed program cannot stop: it is beamed at once. With
  ``field_end`` ``"beam"`` the walk ends where it crosses the field end and the
  agent beams at once (the beam zeroes every body's velocity), folds the joints
  into the stand pose over ``field_end_fold_s`` (1 s) and beams again,
  upright, to settle ``settle_s`` and walk on: the straight walk measured
  without its stops (which ``bench/rcss_stops.py`` measures).

Measures: time, steps, falls, distance and speed as :mod:`gaitforge.rcss.result` defines them.

Reliability
-----------
No server: :class:`~gaitforge.rcss.errors.ServerUnavailable` (one line).
The server dies or goes silent mid-run: the run stops, and the result says
``complete: False`` with the reason and everything measured so far.
Malformed or truncated messages are logged and skipped (the agent still
answers ``(syn)`` so the server keeps its pace); malformed parts of a
message are skipped by the perception parser.

Modules: the settings in :mod:`gaitforge.rcss.config`, the measures in
:mod:`gaitforge.rcss.result`, the fall rule in :mod:`gaitforge.rcss.falls`,
the step count in :mod:`gaitforge.rcss.steps`, and the network loop that
runs an :class:`Agent` against a server, :func:`~gaitforge.rcss.session.run_agent`,
in :mod:`gaitforge.rcss.session`.

Cost: :meth:`Agent.on_message` (parse + control + command building) is the
agent's whole per-cycle work; ``bench/agent_cycle.py`` times it.
"""

from __future__ import annotations

import logging
import math
from collections import deque

import numpy as np

from gaitforge.engine import Pose2
from gaitforge.engine.navigate import ConstantCommand
from gaitforge.errors import GaitforgeError
from gaitforge.rcss.commands import mj_beam, mj_init, spark_beam, spark_init, spark_scene, syn
from gaitforge.rcss.config import AgentConfig
from gaitforge.rcss.cycle import CYCLE_S
from gaitforge.rcss.errors import ProtocolError
from gaitforge.rcss.falls import FallDetector
from gaitforge.rcss.motion import Motion, ProgramMotion, sensors_from
from gaitforge.rcss.perception import Perception, parse_perception
from gaitforge.rcss.program import CycleProgram
from gaitforge.rcss.result import AgentResult
from gaitforge.rcss.servermap import RCSSSERVERMJ, JointMap
from gaitforge.rcss.servo import gains_for, spark_speeds
from gaitforge.rcss.sexpr import number, number_atoms
from gaitforge.rcss.steps import StepCounter

log = logging.getLogger("gaitforge.rcss.agent")

BEFORE_KICK_OFF = "BeforeKickOff"
"""The only play mode the agent walks in (see "Rules of the field" above)."""


# --- the agent ---------------------------------------------------------------------------------

_INIT, _STAND, _WALK, _FOLD = "init", "stand", "walk", "fold"


class Agent:
    """The per-cycle logic, free of I/O: feed it each server message, send what it returns.

    >>> agent = Agent(config, program, joint_map)      # doctest: +SKIP
    >>> first = agent.handshake()                      # the message(s) to send before the first perception
    >>> reply = agent.on_message(text)                 # every cycle; None once the run is over
    """

    def __init__(self, config: AgentConfig, program: CycleProgram | Motion, joint_map: JointMap) -> None:
        self.config = config
        self.program = program if not isinstance(program, CycleProgram) else ProgramMotion(program)
        self.map = joint_map
        self.mj = config.server == RCSSSERVERMJ
        self.result = AgentResult(server=config.server, robot=config.robot_type, program=program.label)
        self.result.steps_source = "planned swings completed"
        self.result.distance_source = "measured (torso_pos)" if self.mj else "estimated (steps x planned step length)"
        program = self.program
        n = len(joint_map)
        index = {name: i for i, name in enumerate(joint_map.names)}
        missing = [name for name in program.names if name not in index]
        if missing:
            raise GaitforgeError(f"the {config.server} map has no joints {missing[:4]} that the program drives")
        self._cols = np.array([index[name] for name in program.names], dtype=int)
        self._hold = np.zeros(n)
        for name, value in program.hold.items():
            if name in index:
                self._hold[index[name]] = float(value)
        self._pose0 = self._full(program.first_pose)
        self._zeros = np.zeros(n)
        self._velocity = np.zeros(len(program.names))
        self._gain = np.array(gains_for(joint_map.names, config.spark_gain, getattr(program, "servo", {})))
        self._truth: tuple[float, float, float] | None = None  # rcssserver3d's mypos/myorien: x, y, heading
        self._duration_cycles = int(round(config.duration_s / CYCLE_S))
        self._stand_cycles = max(1, int(round(config.stand_s / CYCLE_S)))
        self._settle_cycles = max(0, int(round(config.settle_s / CYCLE_S)))
        self._fold_cycles = max(0, int(round(config.fold_s / CYCLE_S)))
        self._field_end_fold_cycles = max(0, int(round(config.field_end_fold_s / CYCLE_S)))
        # command pieces: "(lle4 " ... " 160 4 0)"
        self._prefix = [f"({e} " for e in joint_map.effectors]
        if self.mj:
            kp = np.where(np.isfinite(joint_map.kp), joint_map.kp, 0.0)
            kd = np.where(np.isfinite(joint_map.kd), joint_map.kd, 0.0)
            self._suffix = [f" {number(p)} {number(d)} 0)" for p, d in zip(kp, kd)]
        self._deg = 180.0 / math.pi
        # state
        self.state = _INIT
        self.done = False
        self._k = 0  # cycles in the current state
        self._from = self._zeros
        self._angles = np.full(n, np.nan)
        self._target = self._pose0
        self._walk_cycle0 = 0
        self._last: Perception | None = None
        self._malformed_kinds: set[str] = set()
        self._recent: deque[tuple[float, float, float]] = deque(maxlen=max(1, config.fall_lookback))
        self._falls = FallDetector(config)
        self._walk_start: tuple[float, float, float] | None = None  # x, y, heading
        self._walk_distance = 0.0
        self._walk_steps = 0
        self._steps = StepCounter(config.min_swing_cycles)
        self._x_est = config.beam[0]
        self._beam_rng = np.random.default_rng(config.beam_seed)
        self._travel = travel_angle(self.program)
        self._pending_beam = True
        self._spark_inited = False
        self._stopping_cycles: int | None = None  # cycles standing after the field end's stop

    # -- public ------------------------------------------------------------------------------
    def handshake(self) -> str:
        """The first message: ``init`` (rcssservermj) or ``scene`` (rcssserver3d)."""
        if self.mj:
            return mj_init(self.config.team, self.config.unum, self.config.robot_type)
        return spark_scene(self.config.scene)

    def skipped(self, reason: str) -> str:
        """A message that could not be read: log, count, and answer ``(syn)`` to keep the pace."""
        self.result.skipped_messages += 1
        log.warning("skipped a server message: %s", reason)
        return syn()

    def on_message(self, text: str) -> str | None:
        """This cycle's reply to the server message ``text``; None once the run is over."""
        try:
            perception = parse_perception(text, vision=not self.mj)  # rcssservermj's truth is torso_pos
        except ProtocolError as exc:
            return self.skipped(str(exc))
        return self.on_perception(perception)

    def _warn_malformed(self, parts: list[str]) -> None:
        """Warn of each kind of malformed part once per run: a server that sends one (rcssserver3d's
        ``nan`` in a seen foot) sends it every few cycles; the summary counts them all."""
        for text in parts:
            kind = text.split(":", 1)[0]
            if kind not in self._malformed_kinds:
                self._malformed_kinds.add(kind)
                log.warning("skipped malformed %s (each kind warned once; summary.json counts them)", text)

    def on_perception(self, p: Perception) -> str | None:
        """This cycle's reply to perception ``p``; None once the run is over."""
        if self.done:
            return None
        r = self.result
        if p.torso_pos is not None:
            self._last = p
        if p.malformed:
            r.malformed_parts += len(p.malformed)
            self._warn_malformed(p.malformed)
        if p.time is not None:
            if r.server_time_first is None:
                r.server_time_first = p.time
            r.server_time_last = p.time
        if p.play_mode is not None:
            r.play_mode = p.play_mode
        self._read_truth(p)
        self._angles, _ = self.map.read(p.joints, self._angles)
        if not self.mj and not self._spark_inited:
            # rcssserver3d: the first perception answers the scene; now init (and keep in step).
            self._spark_inited = True
            return spark_init(self.config.unum, self.config.team) + syn()
        if p.play_mode is not None and p.play_mode != BEFORE_KICK_OFF:
            self._end_walk(p, "play mode changed")
            self._finish(False, f"play mode changed to {p.play_mode} (the agent walks in {BEFORE_KICK_OFF} only)")
            return None
        parts: list[str] = []
        if self._pending_beam:
            parts.append(self._beam())
        else:
            r.cycles += 1
            self._advance(p, parts)
        if self.done:
            return None
        parts.append(self._joint_commands())
        parts.append(syn())
        if r.cycles >= self._duration_cycles:
            self._end_walk(p)
            self._finish(True, "")
        return "".join(parts)

    def finish(self, complete: bool, reason: str) -> AgentResult:
        """End the run now (server gone, interrupted...) and return the result so far."""
        if not self.done:
            self._end_walk(self._last, "server lost" if not complete else "end of run")
            self._finish(complete, reason)
        return self.result

    # -- states ------------------------------------------------------------------------------
    def _beam(self, folded: bool = False) -> str:
        """Beam to the start and begin standing from the joints' angles (``folded``: in the stand pose, to settle)."""
        self._pending_beam = False
        self._stopping_cycles = None
        x, y, theta = self._beam_pose()
        self.state = _STAND
        self._k = self._stand_cycles if folded else 0
        self._falls.beamed()
        # rcssservermj resets every joint to 0 on a beam; SimSpark leaves them where they are.
        current = self._zeros if self.mj else np.where(np.isfinite(self._angles), self._angles, self._hold)
        self._from = current
        self._target = current
        self._x_est = x
        return mj_beam(x, y, theta) if self.mj else spark_beam(x, y, theta)

    def _beam_pose(self) -> tuple[float, float, float]:
        """The start pose, with this beam's draw of the seeded jitter (none when ``beam_jitter`` is 0), turned
        by the walk's direction of travel (:func:`travel_angle`) so that a constant command walks down the
        field from the start whichever way it steps: backwards the robot faces back down it."""
        x, y, theta = self.config.beam
        theta -= self._travel
        xy, heading = self.config.beam_jitter
        if xy == 0 and heading == 0:
            return x, y, theta
        dx, dy, dh = self._beam_rng.uniform(-1.0, 1.0, 3)
        return x + xy * dx, y + xy * dy, theta + heading * dh

    def _advance(self, p: Perception, parts: list[str]) -> None:
        """One cycle of the stand or the walk, with the fall and field-end checks, or of the fold after a fall."""
        if self.state == _FOLD:
            self._k += 1
            self._target = self._from + (self._pose0 - self._from) * _smoothstep(self._k / self._folding)
            if self._k >= self._folding:
                parts.append(self._beam(folded=self._walk_on))
            return
        if self.state == _STAND:
            self._k += 1
            self._target = self._from + (self._pose0 - self._from) * _smoothstep(min(1.0, self._k / self._stand_cycles))
            if self._falls.fallen(p):
                self._on_fall(p, parts)
                return
            if self._k >= self._stand_cycles + self._settle_cycles:
                self._start_walk(p)
            return
        # walking
        self.result.walking_cycles += 1
        if p.torso_pos is not None:
            self._recent.append(p.torso_pos)
        elif self._truth is not None:
            self._recent.append((self._truth[0], self._truth[1], 0.0))
        sensors = sensors_from(p, self.config.server)
        angles, self._velocity, planned_step = self.program.next(sensors, self._pose_in_walk(p), CYCLE_S)
        self._target = self._full(angles)
        self._count_steps(p, planned_step)
        if self._falls.fallen(p):
            self._on_fall(p, parts)
            return
        if self._stopping_cycles is None and self._past_field_end(p):
            self._stopping_cycles = 0
            if self.config.field_end == "beam":
                self._rebeam_at_field_end(p, parts)
                self._fold(self._field_end_fold_cycles, walk_on=True)  # then beamed upright, to settle and walk on
                return
            if not self.program.stop():
                self._rebeam_at_field_end(p, parts)
                return
        if self._stopping_cycles is not None and self.program.stopped:
            self._stopping_cycles += 1
            if self._stopping_cycles >= self._settle_cycles:
                self._rebeam_at_field_end(p, parts)

    def _rebeam_at_field_end(self, p: Perception, parts: list[str]) -> None:
        self._end_walk(p, "field end")
        self.result.rebeams += 1
        log.info("re-beaming at the end of the field after %d cycles", self.result.cycles)
        parts.append(self._beam())

    def _start_walk(self, p: Perception) -> None:
        self.state = _WALK
        self._walk_cycle0 = self.result.cycles
        self._recent.clear()
        self.program.reset()
        self._walk_steps = 0
        self._walk_distance = 0.0
        if p.torso_pos is not None:
            self._falls.standing_height(p.torso_pos[2])
            self._walk_start = (p.torso_pos[0], p.torso_pos[1], _heading(p.torso_quat))
        elif self._truth is not None:
            self._walk_start = self._truth
        else:
            self._walk_start = None

    def _pose_in_walk(self, p: Perception) -> Pose2 | None:
        """The torso's ground-truth pose in the frame of the walk's start, where the server tells it."""
        if self._walk_start is None:
            return None
        if p.torso_pos is not None:
            now = (p.torso_pos[0], p.torso_pos[1], _heading(p.torso_quat))
        elif self._truth is not None:
            now = self._truth
        else:
            return None
        return Pose2(*self._walk_start).relative(Pose2(*now))

    def _read_truth(self, p: Perception) -> None:
        """Keep rcssserver3d's ground truth (``mypos``/``myorien`` in ``See``, every third cycle)."""
        see = p.see
        if see is not None and see.my_pos is not None and see.my_orien_rad is not None:
            self._truth = (see.my_pos[0], see.my_pos[1], see.my_orien_rad)
            if not self.mj and self.result.distance_source.startswith("estimated"):
                self.result.distance_source = "ground truth (mypos, myorien)"

    def _end_walk(self, p: Perception | None, ended: str = "end of run") -> None:
        """Close the current walk: add its distance (measured, or estimated from its steps)."""
        if self.state != _WALK:
            return
        if ended == "fall" and self._recent:
            # The fall itself throws the torso up to a body length: credit the walk with its
            # progress before the robot started to go down (fall_lookback cycles earlier).
            distance = self._walk_distance_now(None, self._recent[0])
        else:
            distance = self._walk_distance_now(p)
        self.result.distance_m += distance
        self.result.walks.append(
            {
                "start_cycle": self._walk_cycle0,
                "end_cycle": self.result.cycles,
                "steps": self._walk_steps,
                "distance_m": round(distance, 6),
                "ended": ended,
            }
        )
        self.state = _STAND
        self._walk_start = None

    def _walk_distance_now(self, p: Perception | None, position: tuple[float, float, float] | None = None) -> float:
        """The walk's progress: along its start heading (measured), or steps × step length (estimated)."""
        if self.mj or self._truth is not None:
            if position is None and p is not None:
                position = p.torso_pos if self.mj else self._truth
            if position is not None and self._walk_start is not None:
                x0, y0, heading = self._walk_start
                self._walk_distance = (position[0] - x0) * math.cos(heading) + (position[1] - y0) * math.sin(heading)
            return self._walk_distance
        return self._walk_steps * self.program.step_length

    def _on_fall(self, p: Perception, parts: list[str]) -> None:
        self._end_walk(p, "fall")
        self.result.falls += 1
        if self.config.stop_on_fall:
            self._finish(True, "fell")
            return
        log.info("fall %d after %d cycles: re-beaming to the start", self.result.falls, self.result.cycles)
        if not self._fold(self._fold_cycles):
            parts.append(self._beam())

    def _fold(self, cycles: int, walk_on: bool = False) -> bool:
        """``cycles`` moving the joints to the stand pose, then a beam (:meth:`_advance`), the stand then its settling
        alone where ``walk_on`` (a field end; after a fall the whole stand); False for 0 cycles or rcssservermj."""
        if not cycles or self.mj:
            return False
        self.state, self._k, self._folding, self._walk_on = _FOLD, 0, cycles, walk_on
        self._from = np.where(np.isfinite(self._angles), self._angles, self._hold)
        return True

    # -- sensing -----------------------------------------------------------------------------
    def _count_steps(self, p: Perception, planned_step: bool) -> None:
        """A step: a foot landing after a swing (FRP/TCH), else a planned swing completed."""
        for _ in range(self._steps.count(p, planned_step)):
            self._step()
        if self._steps.contact_seen:
            self.result.steps_source = "foot contact (FRP/TCH)"
        if not self.mj:
            self._x_est = self.config.beam[0] + self._walk_steps * self.program.step_length

    def _step(self) -> None:
        self.result.steps += 1
        self._walk_steps += 1

    def _past_field_end(self, p: Perception) -> bool:
        """Past ``rebeam_x`` along the walk's direction of travel from its start heading (by the ground truth),
        or by the estimate (SimSpark without it)."""
        position = p.torso_pos if p.torso_pos is not None else self._truth
        if position is not None and self._walk_start is not None:
            heading = self._walk_start[2] + self._travel
            ahead = position[0] * math.cos(heading) + position[1] * math.sin(heading)
            return ahead > self.config.rebeam_x
        if self.mj:
            return False
        return self._x_est > self.config.rebeam_x

    # -- commands ----------------------------------------------------------------------------
    def _full(self, row: np.ndarray) -> np.ndarray:
        """A program row spread over every mapped joint (held joints at their hold angle)."""
        out = self._hold.copy()
        out[self._cols] = row
        return out

    def _joint_commands(self) -> str:
        """Every mapped joint's command for this cycle."""
        target = self.map.to_server(self._target)
        velocity = np.zeros(len(self.map))
        if self.state == _WALK:
            velocity[self._cols] = self._velocity
            velocity *= self.map.sign
        if self.mj:
            deg = self._deg
            angles, speeds = number_atoms(target * deg), number_atoms(velocity * deg)
            return "".join(f"{pre}{q} {v}{suf}" for pre, q, v, suf in zip(self._prefix, angles, speeds, self._suffix))
        speed = spark_speeds(self._gain, target, self.map.to_server(self._angles), velocity)
        return "".join(f"{pre}{s})" for pre, s in zip(self._prefix, number_atoms(speed)))

    def _finish(self, complete: bool, reason: str) -> None:
        self.done = True
        self.result.complete = complete
        self.result.reason = reason


def _smoothstep(s: float) -> float:
    """3s² − 2s³: from 0 to 1 with zero slope at both ends."""
    return s * s * (3.0 - 2.0 * s)


def travel_angle(program) -> float:
    """The direction (rad, in the robot's frame) a constant command walks: atan2(vy, vx); 0 (ahead) for any
    other command source, a stop or a turn in place."""
    source = getattr(program, "commands", None)
    if not isinstance(source, ConstantCommand) or source.command.stop:
        return 0.0
    vx, vy = source.command.vx, source.command.vy
    return math.atan2(vy, vx) if math.hypot(vx, vy) > 1e-9 else 0.0


def _heading(quat: tuple[float, float, float, float] | None) -> float:
    """Yaw (rad) of a (w, x, y, z) quaternion; 0 without one."""
    if quat is None:
        return 0.0
    w, x, y, z = quat
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
