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

#: robot → the shipped gait file ``simulate`` walks when no --params is given: the planner's gait scaled to K1
#: falls in MuJoCo; this one keeps within K1's joint speed limits and walks (docs/engine_k1.md).
SIM_GAITS = {"K1": "K1-omni-slow.json"}

#: (server, robot) → the project's best walk there: the fastest shipped gait file that walked 300 s
#: straight with 0 falls in that server (``experiment --server``'s ``best`` row; docs/rcss.md).
BEST_SERVER_GAITS = {
    ("rcssservermj", "K1"): "K1-rcssservermj-retimed-faster.json",  # 0.540 m/s, 0 falls in eight 300 s runs
    ("rcssserver3d", "nao-simspark"): "nao-simspark-rcssserver3d-cadence.json",
}


def gait_path(name: str) -> Path:
    """Path of the shipped gait file ``name``."""
    return Path(str(resources.files("gaitforge.gaits").joinpath(name)))
