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

#: (server, robot) → the project's best walk there: the fastest shipped gait file that walked 300 s
#: straight with 0 falls in that server (``experiment --server``'s ``best`` row; docs/rcss.md).
BEST_SERVER_GAITS = {
    ("rcssservermj", "K1"): "K1-rcssservermj.json",
    ("rcssserver3d", "nao-simspark"): "nao-simspark-rcssserver3d-cadence.json",
}


def gait_path(name: str) -> Path:
    """Path of the shipped gait file ``name``."""
    return Path(str(resources.files("gaitforge.gaits").joinpath(name)))
