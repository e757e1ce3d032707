"""The agent's settings: which server, where, which robot, how long, and the thresholds of its rules.

:class:`AgentConfig` holds everything the agent needs besides what it plays
and the joint map; :meth:`AgentConfig.for_server` gives each server's
defaults (port, robot, start pose, field end). The rules these thresholds
feed (falls, re-beams, steps) are described in :mod:`gaitforge.rcss.agent`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from gaitforge.errors import GaitforgeError, UnknownChoiceError
from gaitforge.rcss.commands import NAO_SCENE
from gaitforge.rcss.servermap import RCSSSERVER3D, RCSSSERVERMJ, SERVERS
from gaitforge.rcss.servo import DEFAULT_GAIN

#: What the agent does at the field end (:attr:`AgentConfig.field_end`).
FIELD_ENDS = ("stop", "beam")

#: The beam jitter (m, rad) that stands in for a server's own beam noise where gaitforge launched
#: the server with that noise off (:func:`gaitforge.servers.launch`, ``beam_noise=False``):
#: rcssserver3d adds uniform ±0.05 m and ±10° to every beam (``BeamNoiseXY``, ``BeamNoiseAngle``
#: in naosoccersim.rb) from an RNG shared with its vision noise, so two runs of the same walk
#: differ (measured: 5.33° against 3.89° of heading drift in 20 s); drawn by the agent from its
#: seed, the same spread repeats. rcssservermj has no beam noise.
LAUNCHED_BEAM_JITTER: dict[str, tuple[float, float]] = {
    RCSSSERVER3D: (0.05, math.radians(10.0)),
    RCSSSERVERMJ: (0.0, 0.0),
}


@dataclass(frozen=True)
class AgentConfig:
    """Everything the agent needs besides the program and the joint map (SI units, radians)."""

    server: str = RCSSSERVERMJ
    host: str = "127.0.0.1"
    port: int = 3100
    team: str = "gaitforge"
    unum: int = 1
    robot_type: str = "K1"
    duration_s: float = 300.0
    beam: tuple[float, float, float] = (-25.0, 4.0, 0.0)
    rebeam_x: float = 25.0
    stand_s: float = 1.0
    settle_s: float = 0.5
    up_min: float = 0.6
    height_ratio: float = 0.6
    acc_alpha: float = 0.2
    fall_confirm: int = 5
    beam_grace: int = 5
    min_swing_cycles: int = 3
    fall_lookback: int = 25
    #: After a fall, seconds spent lying with the joints moving to the stand pose before the re-beam
    #: (rcssserver3d: a beam turns the whole body upright as it lies, joints included, and drops it; from the
    #: fall's pose it fell again in the stand); 0: beam at once (rcssservermj sets every joint to 0 on a beam).
    fold_s: float = 0.0
    #: At a field-end beam (``field_end="beam"``), seconds of the same fold before the upright beam. The stand after
    #: it is its settling alone (the joints are in the stand pose already): 2.5 → 1.5 s a re-beam (session 20). A
    #: 0.3 s fold (0.8 s a re-beam) walked 2 % further but fell three times as often (6 falls in 24 runs of session
    #: 18's sprint gait against 2), so the default stays 1 s.
    field_end_fold_s: float = 1.0
    #: At the field end: ``"stop"`` walks to a stand, then beams (a walk proves its stop too); ``"beam"`` ends the
    #: walk where it crosses the field end and beams at once (the beam zeroes every body's velocity), folds
    #: (``field_end_fold_s``) and beams again: the straight walk measured without its stops.
    field_end: str = "stop"
    spark_gain: float = DEFAULT_GAIN  # rcssserver3d's servo gain, 1/s (rcss/servo.py); a gait may set the legs' own
    connect_timeout: float = 5.0
    timeout: float = 5.0
    scene: str = NAO_SCENE
    #: End the run at the first fall (complete, reason "fell") instead of re-beaming: one roll-out of an optimiser.
    stop_on_fall: bool = False
    #: Every beam lands within ±``beam_jitter[0]`` m in x and y and ±``beam_jitter[1]`` rad of
    #: heading of ``beam``, uniform, drawn from ``beam_seed``: the server's own beam noise
    #: (rcssserver3d: ±0.05 m, ±10°), but repeatable; a launched server's own noise is off.
    beam_jitter: tuple[float, float] = (0.0, 0.0)
    beam_seed: int = 0

    def __post_init__(self) -> None:
        if self.server not in SERVERS:
            raise UnknownChoiceError("server", self.server, SERVERS)
        if not self.duration_s > 0 or not math.isfinite(self.duration_s):
            raise GaitforgeError(f"duration must be a positive number of seconds, got {self.duration_s}")
        if self.field_end not in FIELD_ENDS:
            raise UnknownChoiceError("field end", self.field_end, FIELD_ENDS)
        for name in ("fold_s", "field_end_fold_s"):
            value = getattr(self, name)
            if not (value >= 0 and math.isfinite(value)):
                raise GaitforgeError(f"{name}: a fold time must be a finite number of seconds >= 0, got {value}")
        if not self.timeout > 0:
            raise GaitforgeError(f"timeout must be positive, got {self.timeout}")
        if len(self.beam_jitter) != 2 or not all(math.isfinite(v) and v >= 0 for v in self.beam_jitter):
            raise GaitforgeError(f"beam jitter must be two finite numbers >= 0 (m, rad), got {self.beam_jitter!r}")

    @classmethod
    def for_server(cls, server: str, **changes: Any) -> AgentConfig:
        """The defaults for ``server`` (port, robot, start pose and field end), then ``changes``.

        rcssservermj (SSim rules: 55 × 36 m field): beam (-25, 4, 0°),
        re-beam past x = 25 m. rcssserver3d (30 × 20 m field): beam
        (-14, 4, 0°), re-beam past x = 13 m, after a fall 1 s to fold into the
        stand pose first. FCP's released walk was measured from y = 1, which
        passes the ball on the centre spot at 1 m; a walk that drifts sideways
        by 1–2 m over the field's length (the fast rcssserver3d gait does) kicks
        the ball and falls over it where it rolled: 13 falls in four 300 s runs
        from y = 1, 5 from y = 4.
        """
        if server == RCSSSERVER3D:
            base: dict[str, Any] = {"port": 3100, "robot_type": "nao", "beam": (-14.0, 4.0, 0.0), "rebeam_x": 13.0,
                                    "fold_s": 1.0}
        else:
            base = {"port": 60000, "robot_type": "K1", "beam": (-25.0, 4.0, 0.0), "rebeam_x": 25.0}
        base.update(changes)
        return cls(server=server, **base)


def beam_fields(config: AgentConfig) -> dict[str, Any]:
    """``summary.json``'s record of where the beams land: the jitter (m, degrees) and its seed."""
    xy, heading = config.beam_jitter
    return {"beam_jitter": {"xy_m": xy, "heading_deg": round(math.degrees(heading), 9), "seed": config.beam_seed}}
