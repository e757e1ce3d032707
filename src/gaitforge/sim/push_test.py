"""The push test: the largest impulse a walking robot survives, per direction, in MuJoCo.

For each direction d (degrees in the horizontal plane, world frame, 0 = pushed
forwards along the walk's +x, 90 = pushed to the left, +y) and each impulse J
(N·s, ascending), ``trials`` walks are simulated; in each, one push of force
J / ``push_duration`` (0.1 s) acts on the torso (the root body, at its centre
of mass, as :class:`gaitforge.sim.balance.PushSchedule` pushes) at a random
time in ``window`` (2–4 s after the start: after the start transition, at a
random phase of the gait cycle). A trial **survives** when the robot does not
fall (the runner's rule: torso up-vector z < 0.6 or torso below half its
standing height) from the start until ``survive`` (3 s) after the push.

* The push times are drawn from ``seed``, the direction's index and the trial
  number only, so every impulse, pattern and stabiliser meets the same push
  phases (common random numbers: differences are the gait's, not the draw's).
* A direction survives an impulse when at least 90 % of its trials do.
  ``survived_impulse_ns[d]`` is the largest impulse survived before the first
  that is not (0 when the smallest is not survived). **Early stop**: once a
  direction fails an impulse, its larger impulses are not run (survival is
  close to monotone in the impulse), and the summary says so.
* A trial ends as soon as the robot falls (the runner restarts its clock on a
  fall, which the hook notices), so failed trials cost little.

The walk is a planned straight walk long enough for the longest trial, played once (not looped),
from the spline planner or the preview-control pattern generator (:mod:`gaitforge.stability.preview_walk`);
``stabiliser`` "feedback" adds the IMU feedback of :mod:`gaitforge.sim.balance` with its default gains
(those of the gait's ``extra`` win). ``pattern`` "engine" walks the walk engine instead
(:mod:`gaitforge.engine`: the splines re-planned online, its own stabiliser on the simulated sensors;
the gait file's ``extra["pattern"]`` may name preview control). The ``stabiliser`` "step", feedback plus
capture-point stepping (``WalkEngine(step_adjust=True)``, :mod:`gaitforge.engine.step_adjust`; the
unpushed ``baseline`` has the engine's report), moves footsteps online, so it always walks the engine:
with ``pattern`` "spline" or "preview" the engine plans that pattern (:func:`engine_params`).

Beside what was measured, the summary's ``capture_bound`` gives what the linear inverted pendulum of the same
robot and gait could capture (:mod:`gaitforge.stability.capturability`): per direction, with the steps moved
as far as the capture stepper's limits allow, and with them where the walk planned them; ``push.png`` draws the
one of the stabiliser run (moved for ``step``) as a dashed line.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError, UnknownChoiceError
from gaitforge.sim.push_walk import PATTERNS, engine_params, planned_walk_figures, walk_for
from gaitforge.stability.capturability import capture_bound

STABILISERS = ("none", "feedback", "step")
SURVIVAL_FRACTION = 0.9
PUSH_DURATION = 0.1  # s
SURVIVE = 3.0  # s after the push
WINDOW = (2.0, 4.0)  # s: when the push comes


# ---------------------------------------------------------------------------------------
# One trial
# ---------------------------------------------------------------------------------------


class RobotFell(Exception):
    """Raised from the simulator's tick hook when the robot fell (ends the trial)."""


class OnePush:
    """A ``control(tick, data)`` hook: one horizontal force (N, world) on ``body`` over ``ticks``."""

    def __init__(self, body: int, fx: float, fy: float, first_tick: int, ticks: int) -> None:
        self.body, self.fx, self.fy = int(body), float(fx), float(fy)
        self.first, self.last = int(first_tick), int(first_tick) + max(1, int(ticks))

    def __call__(self, tick: int, data: Any) -> None:
        if self.first <= tick < self.last:
            data.xfrc_applied[self.body, 0] = self.fx
            data.xfrc_applied[self.body, 1] = self.fy
        elif tick == self.last:
            data.xfrc_applied[self.body, :3] = 0.0


class FallWatch:
    """An ``on_tick`` hook that raises :class:`RobotFell` at the first fall.

    The runner stands a fallen robot up again with ``mj_resetData``, which sets the simulation
    time back to 0: a tick whose time is below the previous one's follows a fall."""

    def __init__(self) -> None:
        self.last = -1.0
        self.tick: int | None = None

    def __call__(self, tick: int, data: Any) -> None:
        now = float(data.time)
        if now < self.last:
            self.tick = tick
            raise RobotFell()
        self.last = now


class FrameRecorder:
    """An ``on_tick`` hook that keeps a copy of the state (qpos) every ``every`` ticks: one trial's video."""

    def __init__(self, every: int) -> None:
        self.every = max(1, int(every))
        self.frames: list[np.ndarray] = []

    def __call__(self, tick: int, data: Any) -> None:
        if tick % self.every == 0:
            self.frames.append(np.array(data.qpos, dtype=float))


@dataclass(frozen=True)
class Trial:
    """One pushed walk: ``direction_deg``, ``impulse_ns``, ``trial``, ``push_t`` (s), ``survived``,
    ``fall_t`` (s after the start, None if it did not fall)."""

    direction_deg: float
    impulse_ns: float
    trial: int
    push_t: float
    survived: bool
    fall_t: float | None


def push_time(seed: int, direction_index: int, trial: int, window: tuple[float, float] = WINDOW) -> float:
    """The push time (s) of a trial: uniform in ``window``, from (seed, direction, trial) only."""
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), int(direction_index), int(trial), 0x9057]))
    return float(rng.uniform(*window))


class TrialRunner:
    """A simulator, the walk and the stabiliser, ready to run trials (one per process)."""

    def __init__(self, robot: Any, params: Any, pattern: str, stabiliser: str, *, window: tuple[float, float] = WINDOW,
                 survive: float = SURVIVE, push_duration: float = PUSH_DURATION, ik: str = "auto",
                 handover: str = "deepest") -> None:
        from gaitforge.engine.stabiliser import DEFAULT_GAINS  # noqa: PLC0415
        from gaitforge.sim.runner import Simulator  # noqa: PLC0415

        if stabiliser not in STABILISERS:
            raise UnknownChoiceError("stabiliser", stabiliser, STABILISERS)
        if stabiliser == "step":
            params, pattern = engine_params(params, pattern), "engine"
        self.robot, self.pattern, self.stabiliser = robot, pattern, stabiliser
        self.window, self.survive, self.push_duration = window, float(survive), float(push_duration)
        self.duration = window[1] + self.survive
        self.sim = Simulator(robot)
        closed = stabiliser in ("feedback", "step")
        if pattern == "engine":
            self.params = params.with_default_feedback(DEFAULT_GAINS) if closed else params
            self.walk = None
            self.gains = None
        else:
            self.walk = walk_for(robot, params, pattern, self.duration, ik=ik, handover=handover)
            self.gains = params.with_default_feedback(DEFAULT_GAINS).feedback if closed else None

    def _engine_driver(self):
        from gaitforge.engine import BalanceGains, WalkCommand, WalkEngine  # noqa: PLC0415
        from gaitforge.sim.engine_driver import EngineDriver  # noqa: PLC0415

        p = self.params
        gains = None if self.stabiliser != "none" else BalanceGains()
        engine = WalkEngine(self.robot, p, gains=gains, step_adjust=self.stabiliser == "step")
        return EngineDriver(self.sim, engine, WalkCommand(2 * p.step_length / p.period, 0.0, 0.0))

    def _program_and_controller(self) -> tuple[Any, Callable[[int, Any], None] | None]:
        from gaitforge.sim.balance import BalanceController  # noqa: PLC0415

        if self.walk is None:
            driver = self._engine_driver()
            return driver.program(), driver
        return self.walk.program, (BalanceController(self.sim, self.gains) if self.gains is not None else None)

    def run(self, direction_deg: float, impulse_ns: float, trial: int, push_t: float,
            recorder: FrameRecorder | None = None) -> Trial:  # fmt: skip
        """Simulate one trial (deterministic); ``recorder`` keeps its frames for a video."""
        from gaitforge.sim.balance import chain  # noqa: PLC0415

        sim = self.sim
        cdt = sim.control_dt
        force = impulse_ns / self.push_duration
        angle = math.radians(direction_deg)
        push = OnePush(sim.root, force * math.cos(angle), force * math.sin(angle), int(round(push_t / cdt)),
                       int(round(self.push_duration / cdt)))
        watch = FallWatch()
        duration = push_t + self.push_duration + self.survive
        program, controller = self._program_and_controller()
        try:
            sim.run(program, duration, control=chain(controller, push), on_tick=chain(recorder, watch))
        except RobotFell:
            t = (watch.tick + 1) * cdt if watch.tick is not None else None
            return Trial(direction_deg, impulse_ns, trial, push_t, False, t)
        return Trial(direction_deg, impulse_ns, trial, push_t, True, None)

    def baseline(self) -> dict[str, Any]:
        """The unpushed walk over a trial's longest duration: speed, energy, falls.

        ``speed_mps`` is the torso's x speed from the push window's start to the end (the steady
        walk, the start transition left out); ``energy_j`` the servos' Σ|τ·q̇|·dt over the whole run."""
        program, controller = self._program_and_controller()
        result = self.sim.run(program, self.duration, control=controller)
        i0 = int(np.searchsorted(result.t, self.window[0]))
        span = float(result.t[-1] - result.t[i0])
        steady = float(result.torso[-1, 0] - result.torso[i0, 0]) / span if span > 0 else 0.0
        return {
            "duration_s": result.time_s,
            "speed_mps": steady,
            "speed_window_s": [float(result.t[i0]), float(result.t[-1])],
            "mean_speed_mps": result.speed_mps,
            "distance_m": result.distance_m,
            "energy_j": result.energy_j,
            "energy_j_per_m": result.energy_j / result.distance_m if result.distance_m > 0 else None,
            "falls": result.falls,
            "fall_times_s": [f.t for f in result.fall_log],
            "steps": result.steps,
            **({"engine": controller.engine.report.to_dict()} if hasattr(controller, "engine") else {}),
        }


_WORKER: TrialRunner | None = None


def _init_worker(args: tuple) -> None:
    global _WORKER  # noqa: PLW0603 - one runner per worker process
    robot, params, pattern, stabiliser, options = args
    _WORKER = TrialRunner(robot, params, pattern, stabiliser, **options)


def _run_task(task: tuple[float, float, int, float]) -> Trial:
    assert _WORKER is not None
    return _WORKER.run(*task)


# ---------------------------------------------------------------------------------------
# The test
# ---------------------------------------------------------------------------------------


@dataclass
class PushTestResult:
    """Everything the push test measured; :meth:`summary` gives the ``summary.json`` figures."""

    robot: str
    pattern: str
    stabiliser: str
    directions_deg: list[float]
    impulses_ns: list[float]
    trials: int
    seed: int
    window: tuple[float, float]
    survive: float
    push_duration: float
    results: list[Trial] = field(default_factory=list)
    baseline: dict[str, Any] = field(default_factory=dict)
    plan: dict[str, Any] = field(default_factory=dict)
    bound: dict[str, Any] = field(default_factory=dict)
    wall_s: float = 0.0

    def survival(self) -> dict[float, dict[float, tuple[int, int]]]:
        """{direction: {impulse: (survived, trials)}} over the impulses that were run."""
        out: dict[float, dict[float, list[int]]] = {d: {} for d in self.directions_deg}
        for r in self.results:
            cell = out[r.direction_deg].setdefault(r.impulse_ns, [0, 0])
            cell[0] += int(r.survived)
            cell[1] += 1
        return {d: {j: (c[0], c[1]) for j, c in sorted(cells.items())} for d, cells in out.items()}

    def survived_impulse(self) -> dict[float, float]:
        """{direction: the largest impulse survived in ≥ 90 % of trials before the first that is not}."""
        out = {}
        for d, cells in self.survival().items():
            best = 0.0
            for j in self.impulses_ns:
                if j not in cells or cells[j][0] < SURVIVAL_FRACTION * cells[j][1]:
                    break
                best = j
            out[d] = best
        return out

    def summary(self) -> dict[str, Any]:
        survival = self.survival()
        stopped = {
            f"{d:g}": [j for j in self.impulses_ns if j not in survival[d]] for d in self.directions_deg
        }
        return {
            "pattern": self.pattern,
            "stabiliser": self.stabiliser,
            "trials": self.trials,
            "seed": self.seed,
            "directions_deg": self.directions_deg,
            "impulses_ns": self.impulses_ns,
            "survived_impulse_ns": {f"{d:g}": j for d, j in self.survived_impulse().items()},
            "min_survived_impulse_ns": min(self.survived_impulse().values()),
            "speed_mps": self.baseline.get("speed_mps"),
            "energy_j": self.baseline.get("energy_j"),
            "baseline": self.baseline,
            "planned_min_margin_m": self.plan.get("min_margin_m"),
            "plan": self.plan,
            "capture_bound": self.bound,
            "survival": {
                f"{d:g}": {f"{j:g}": {"survived": s, "trials": n} for j, (s, n) in cells.items()}
                for d, cells in survival.items()
            },
            "early_stop": True,
            "early_stop_note": (
                "per direction, impulses above the first one survived in fewer than 90 % of the trials were not "
                "run (survival is close to monotone in the impulse); not_run lists them"
            ),
            "not_run": stopped,
            "survival_rule": f"no fall from the start until {self.survive:g} s after the push; an impulse is "
                             f"survived when >= {SURVIVAL_FRACTION:.0%} of its trials are",
            "push": {"duration_s": self.push_duration, "window_s": list(self.window), "body": "torso (root)",
                     "direction": "world frame: 0 deg = +x (forwards), 90 deg = +y (to the left)"},
            "trial_log": [
                {"direction_deg": r.direction_deg, "impulse_ns": r.impulse_ns, "trial": r.trial, "push_t": r.push_t,
                 "survived": r.survived, "fall_t": r.fall_t}
                for r in self.results
            ],
            "wall_s": self.wall_s,
        }


def check_inputs(directions: int, impulses: Sequence[float], trials: int, window: tuple[float, float],
                 survive: float) -> list[float]:
    """Validate the test's inputs; the impulses sorted ascending."""
    if not (isinstance(directions, int) and directions >= 1):
        raise GaitforgeError(f"directions must be a whole number >= 1, got {directions}")
    if not (isinstance(trials, int) and trials >= 1):
        raise GaitforgeError(f"trials must be a whole number >= 1, got {trials}")
    if len(impulses) == 0:
        raise GaitforgeError("impulses needs at least one impulse (N·s)")
    for j in impulses:
        if not (math.isfinite(j) and j > 0):
            raise GaitforgeError(f"impulses: each impulse must be a positive number of N·s, got {j}")
    if len(set(impulses)) != len(impulses):
        raise GaitforgeError(f"impulses: repeated impulse in {list(impulses)}")
    if not (math.isfinite(window[0]) and 0 <= window[0] <= window[1] and math.isfinite(window[1])):
        raise GaitforgeError(f"push_window must be 0 <= start <= end (s), got {list(window)}")
    if not (math.isfinite(survive) and survive > 0):
        raise GaitforgeError(f"survive must be a positive number of seconds, got {survive}")
    return sorted(float(j) for j in impulses)


def run_levels(res: PushTestResult, runner: TrialRunner, pool: ProcessPoolExecutor | None,
               progress: Callable[[int, int, str], None] | None) -> None:
    """Run the trials impulse level by level into ``res.results``, with the early stop per direction.

    Directions that fail a level (fewer than 90 % of trials survive) are not run at the larger ones;
    their skipped trials still count towards ``progress``' done, so it reaches the total."""
    levels, trials, angles = res.impulses_ns, res.trials, res.directions_deg
    total = len(angles) * len(levels) * trials
    done = 0
    alive = list(range(len(angles)))
    for level in levels:
        tasks = [(angles[d], level, k, push_time(res.seed, d, k, res.window)) for d in alive for k in range(trials)]
        if pool is None:
            trials_out = []
            for task in tasks:
                trials_out.append(runner.run(*task))
                done += 1
                if progress:
                    progress(done, total, f"{task[0]:g} deg, {level:g} N·s")
        else:
            trials_out = list(pool.map(_run_task, tasks))
            done += len(tasks)
            if progress:
                progress(done, total, f"{level:g} N·s")
        res.results.extend(trials_out)
        keep = []
        for d in alive:
            ok = sum(t.survived for t in trials_out if t.direction_deg == angles[d])
            if ok >= SURVIVAL_FRACTION * trials:
                keep.append(d)
            else:
                # the early stop: the larger impulses of this direction are skipped
                done += (len(levels) - levels.index(level) - 1) * trials
        alive = keep
        if not alive:
            break
    if progress:
        progress(total, total, "done")


def run_push_test(
    robot: Any,
    params: Any,
    *,
    pattern: str = "spline",
    stabiliser: str = "none",
    directions: int = 8,
    impulses: Sequence[float] = (1, 2, 3, 4, 5, 6),
    trials: int = 10,
    seed: int = 0,
    window: tuple[float, float] = WINDOW,
    survive: float = SURVIVE,
    push_duration: float = PUSH_DURATION,
    jobs: int = 1,
    handover: str = "deepest",
    progress: Callable[[int, int, str], None] | None = None,
) -> PushTestResult:
    """Run the push test (module docstring). ``progress(done, total, label)`` after every trial;
    ``jobs`` > 1 runs the trials of one impulse level in that many processes (same results)."""
    levels = check_inputs(directions, impulses, trials, window, survive)
    if pattern not in PATTERNS:
        raise UnknownChoiceError("pattern", pattern, PATTERNS)
    if not (isinstance(jobs, int) and jobs >= 1):
        raise GaitforgeError(f"jobs must be a whole number >= 1, got {jobs}")
    wall0 = time.perf_counter()
    options = dict(window=tuple(window), survive=survive, push_duration=push_duration, handover=handover)
    runner = TrialRunner(robot, params, pattern, stabiliser, **options)
    angles = [360.0 * k / directions for k in range(directions)]
    res = PushTestResult(robot.name, pattern, stabiliser, angles, levels, trials, int(seed), tuple(window),
                         float(survive), float(push_duration))
    res.plan = planned_walk_figures(robot, params, pattern, runner)
    res.baseline = runner.baseline()
    res.bound = capture_bound(robot, params, push_duration=push_duration).summary(angles)
    pool = None
    if jobs > 1:
        pool = ProcessPoolExecutor(jobs, initializer=_init_worker,
                                   initargs=((robot, params, pattern, stabiliser, options),))
    try:
        run_levels(res, runner, pool, progress)
    finally:
        if pool is not None:
            pool.shutdown()
    res.wall_s = time.perf_counter() - wall0
    return res


def plot_push(result: PushTestResult, path: Any) -> None:
    """The polar plot ``push.png``: the largest impulse survived per direction."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    survived = result.survived_impulse()
    angles = np.radians(list(survived))
    values = np.array(list(survived.values()))
    fig = plt.figure(figsize=(5, 5))
    ax = fig.add_subplot(projection="polar")
    closed = np.append(angles, angles[:1]), np.append(values, values[:1])
    ax.plot(*closed, "o-", color="tab:blue")
    ax.fill(*closed, color="tab:blue", alpha=0.2)
    if result.bound:
        key = "stepping_ns" if result.stabiliser == "step" else "planned_steps_ns"
        bound = np.array([result.bound[key][f"{d:g}"]["inf"] for d in survived])
        ax.plot(np.append(angles, angles[:1]), np.append(bound, bound[:1]), "--", color="tab:gray",
                label="capture bound (pendulum, " + ("steps moved" if key == "stepping_ns" else "steps as planned")
                + ")")
        ax.legend(loc="lower left", fontsize=7, bbox_to_anchor=(-0.15, -0.16))
    top = max(result.impulses_ns) if not result.bound else max(*result.impulses_ns, float(bound.max()))
    ax.set_rmax(top)
    ax.set_rticks(np.arange(1, math.floor(top) + 1) if top >= 2 else result.impulses_ns)
    ax.set_rlabel_position(22.5)  # between the spokes of 0° and 45°
    ax.set_theta_zero_location("E")  # 0 deg = pushed forwards (+x) to the right of the plot, 90 deg = left (+y) up
    ax.set_title(f"{result.robot}: {result.pattern}, stabiliser {result.stabiliser}"
                 " (0° pushed forwards, 90° to the left)\n"
                 f"largest impulse survived (N·s, >= 90 % of {result.trials} trials)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)

