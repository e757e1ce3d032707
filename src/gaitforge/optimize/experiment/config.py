"""The experiment's variants (the rows of Table 5-2) and its configuration."""

from __future__ import annotations

import math
from dataclasses import dataclass

from gaitforge.engine.stabiliser import DEFAULT_GAINS
from gaitforge.errors import GaitforgeError, UnknownChoiceError
from gaitforge.plan.params import GaitParams
from gaitforge.rcss.config import FIELD_ENDS
from gaitforge.sim.playback import DEFAULT_PUSH_FORCE

__all__ = ["MUJOCO_VARIANTS", "SERVER_VARIANTS", "THESIS_SECONDS", "VARIANTS", "ExperimentConfig", "Variant",
           "variant_params"]


@dataclass(frozen=True)
class Variant:
    """One row of Table 5-2: how the gait is made."""

    name: str
    planner: str  # "spline" or "linear"
    pso: bool
    closed_loop: bool
    what: str
    thesis: tuple[str, int, int] | None  # (thesis' row, steps, falls in 300 s)
    shipped: bool = False  # the server's best shipped gait file instead of the base gait (--server only)
    step: bool = False  # the walk engine's capture-point stepping on (engine.step_adjust; planner "engine")
    optional: bool = False  # run only when named in --variants


VARIANTS: dict[str, Variant] = {
    v.name: v
    for v in (
        Variant("taiji-reconstruction", "linear", False, False,
                "reconstruction of TAIJI3D_1.0: key points joined by straight lines, default hip parameters",
                ("no splines, no PSO", 163, 25)),
        Variant("splines", "spline", False, False, "spline planner, default hip parameters", ("splines", 234, 17)),
        Variant("splines+pso", "spline", True, False,
                "spline planner, hip parameters by the thesis' PSO for this robot",
                ("splines + PSO", 276, 12)),
        Variant("splines+closed-loop", "spline", False, True, "splines with IMU feedback to the stance ankles and hips",
                None),
        Variant("splines+pso+closed-loop", "spline", True, True, "splines + PSO with IMU feedback", None),
        Variant("engine+feedback", "engine", False, True,
                "the walk engine online (straight at the gait's speed) with its feedback on the sensors",
                None, optional=True),
        Variant("engine+step", "engine", False, True,
                "the walk engine with its feedback and capture-point stepping (simulate --stabiliser step)",
                None, step=True, optional=True),
        Variant("best", "spline", False, False,
                "the project's best walk in this server: its shipped gait file (gaitforge.gaits.BEST_SERVER_GAITS), "
                "the file's own feedback and limits", None, shipped=True),
    )
}

#: The variants run when none are named: all but ``best`` in MuJoCo (it is a server's gait), all with a
#: server; the engine's are run only when named.
MUJOCO_VARIANTS = tuple(name for name, v in VARIANTS.items() if not v.shipped and not v.optional)
SERVER_VARIANTS = tuple(name for name, v in VARIANTS.items() if not v.optional)


THESIS_SECONDS = 300.0


@dataclass
class ExperimentConfig:
    """What :func:`run_experiment` runs (the command's options)."""

    duration: float = 300.0
    seed: int = 0
    variants: tuple[str, ...] | None = None  # None: MUJOCO_VARIANTS, or SERVER_VARIANTS with a server
    pushes: bool = False
    push_force: float = DEFAULT_PUSH_FORCE
    mass_scale: float = 1.0
    friction_scale: float = 1.0
    robustness: bool = False
    seeds: int = 3
    robustness_duration: float | None = None
    pso_budget: int = 2000
    jobs: int = 1
    server: str | None = None  # run the variants in this RoboCup 3D server (launched privately) instead of MuJoCo
    field_end: str = "stop"  # a server's walk at the field end: stop, then beam; or beam at once (agent --field-end)
    gif: str | None = None  # write a GIF of this variant's walk (the first of gif_variant that runs)
    gif_variant: str | None = None
    gif_seconds: float = 10.0
    progress: bool = True

    def __post_init__(self) -> None:
        if self.variants is None:
            self.variants = SERVER_VARIANTS if self.server else MUJOCO_VARIANTS

    def check(self) -> None:
        """One-line :class:`GaitforgeError` for a value out of range (naming the field and the value)."""
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise GaitforgeError(f"duration must be positive, got {self.duration}")
        if self.duration > 100_000:
            raise GaitforgeError(f"duration {self.duration} s is more than 100000 s")
        if not self.variants:
            raise GaitforgeError("variants: name at least one variant")
        for name in self.variants:
            if name not in VARIANTS:
                raise UnknownChoiceError("variant", name, VARIANTS)
        if len(set(self.variants)) != len(self.variants):
            raise GaitforgeError("variants: a variant is named twice")
        shipped = [v for v in self.variants if VARIANTS[v].shipped]
        if shipped and not self.server:
            raise GaitforgeError(f"variant {shipped[0]} is the best shipped gait of a RoboCup 3D server: "
                                 "name the server (--server rcssserver3d|rcssservermj)")
        if self.field_end not in FIELD_ENDS:
            raise UnknownChoiceError("field end", self.field_end, FIELD_ENDS)
        if self.field_end != "stop" and not self.server:
            raise GaitforgeError(f"field end {self.field_end!r} is a RoboCup 3D server's re-beam: "
                                 "name the server (rcssserver3d or rcssservermj)")
        for name in ("push_force", "mass_scale", "friction_scale"):
            value = getattr(self, name)
            if not math.isfinite(value) or value < 0 or (value == 0 and name != "push_force"):
                raise GaitforgeError(f"{name} must be positive, got {value}")
        if isinstance(self.seeds, bool) or not isinstance(self.seeds, int) or self.seeds < 1:
            raise GaitforgeError(f"seeds must be a positive whole number, got {self.seeds}")
        if self.robustness_duration is not None and not (math.isfinite(self.robustness_duration)
                                                         and self.robustness_duration > 0):
            raise GaitforgeError(f"robustness_duration must be positive, got {self.robustness_duration}")
        if isinstance(self.jobs, bool) or not isinstance(self.jobs, int) or self.jobs < 1:
            raise GaitforgeError(f"jobs must be a positive whole number, got {self.jobs}")
        if self.pso_budget < 40 and any(VARIANTS[v].pso for v in self.variants):
            raise GaitforgeError(f"pso_budget {self.pso_budget} is smaller than one swarm of 40 particles")


def variant_params(name: str, base: GaitParams, pso_params: GaitParams | None,
                   shipped: GaitParams | None = None) -> GaitParams:  # fmt: skip
    """The gait of variant ``name``: ``base``, with the PSO's hip parameters and/or the feedback gains;
    for ``best``, the server's ``shipped`` gait as its file has it."""
    v = VARIANTS[name]
    if v.shipped:
        if shipped is None:
            raise GaitforgeError(f"variant {name} needs the server's shipped gait")
        return shipped
    params = pso_params if v.pso and pso_params is not None else base
    if v.planner == "engine":
        params = params.replace(extra={**params.extra, "step_adjust": 1 if v.step else 0})
    if v.closed_loop:
        return params.with_default_feedback(DEFAULT_GAINS)
    return params.open_loop()  # open loop, whatever the gait file says


