"""Gait files shipped with gaitforge: tuned gaits for a robot on a given server.

``gait_path(name)`` gives the file; every command accepts it with ``--params``.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

#: (server, robot) → the shipped gait file the agent uses when no --params is given.
SERVER_GAITS = {
    ("rcssservermj", "K1"): "K1-rcssservermj.json",
    ("rcssserver3d", "nao-simspark"): "nao-simspark-rcssserver3d.json",
}

#: robot → the shipped gait file ``simulate`` walks when no --params is given. The planner's gait scaled to K1
#: falls in MuJoCo; ``K1-omni-slow.json`` keeps within K1's joint speed limits and walks (docs/engine_k1.md).
#: The thesis-derived nao-simspark gait falls in MuJoCo too (6–15 times in 300 s straight, 0–2 under random
#: commands); the omnidirectional rcssserver3d gait with its arms swung against the legs, flatter feet and a firmer
#: heading feedback (``nao-simspark-omni-arms.json``: in MuJoCo each step no longer spins the robot ±9°) walks every
#: case of issue 11 there with 0 falls (docs/engine.md, "Issue 11's goals, robot by robot"; "Session 14").
SIM_GAITS = {"K1": "K1-omni-slow.json", "nao-simspark": "nao-simspark-omni-arms.json"}

#: (server, robot) → the project's best walk there: the fastest shipped gait file that walked 300 s
#: straight with 0 falls in that server (``experiment --server``'s ``best`` row; docs/rcss.md).
BEST_SERVER_GAITS = {
    ("rcssservermj", "K1"): "K1-rcssservermj-preview.json",  # 0.625-0.627 m/s, 0 falls in seven 300 s runs (preview)
    ("rcssserver3d", "nao-simspark"): "nao-simspark-rcssserver3d-cadence.json",
}


#: (server, robot) → the best walk there when the field end is beamed without a stop (``agent --field-end beam``,
#: ``experiment --field-end beam``: the issue's "300 s straight with re-beams at the field end"), where it is another
#: file than :data:`BEST_SERVER_GAITS`' (whose gaits walk with their stops).
BEST_BEAMED_SERVER_GAITS = {
    ("rcssserver3d", "nao-simspark"): "nao-simspark-rcssserver3d-sprint.json",  # 0.852-0.864 m/s; 22 of 24 no fall
}


def gait_path(name: str) -> Path:
    """Path of the shipped gait file ``name``."""
    return Path(str(resources.files("gaitforge.gaits").joinpath(name)))
