"""Private RoboCup 3D servers for gaitforge: build, launch, train, and always end them.

- ``make rcssserver3d`` / ``python -m gaitforge.servers.build``: SimSpark +
  rcssserver3d from source, headless and loopback-only, into a cache folder
  (:mod:`gaitforge.servers.install`).
- :func:`launch`: a private rcssserver3d or rcssservermj on free loopback
  ports (sync mode, no real time, referee off or on, ground truth), ended by
  SIGKILL of its own pid, and by the kernel if this process dies
  (:mod:`gaitforge.servers.launcher`, :mod:`gaitforge.servers.process`).
- Trainer commands on a launched server's monitor port speak the protocol, so they
  live a layer up: :class:`gaitforge.rcss.monitor.Trainer` (``Trainer.for_server(server)``).

>>> from gaitforge.servers import launch  # doctest: +SKIP
>>> with launch("rcssserver3d", ground_truth=True, referee=False) as server:  # doctest: +SKIP
...     server.agent_port, server.monitor_port, server.pid
"""

from gaitforge.servers.install import (
    Rcssserver3dInstall,
    ServerLaunchError,
    ServerNotBuilt,
    cache_root,
    find_rcssserver3d,
    find_rcssservermj,
)
from gaitforge.servers.launcher import KINDS, Server, launch

__all__ = [
    "KINDS",
    "Rcssserver3dInstall",
    "Server",
    "ServerLaunchError",
    "ServerNotBuilt",
    "cache_root",
    "find_rcssserver3d",
    "find_rcssservermj",
    "launch",
]
