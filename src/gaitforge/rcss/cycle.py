"""The servers' clock: one simulation cycle, the agent's control period.

Both servers (rcssserver3d and rcssservermj) step the world 20 ms per cycle
and, in sync mode, wait for a ``(syn)`` from every agent before the next.
The agent answers each cycle once, so time on the server is counted in
cycles: t = cycles · :data:`CYCLE_S`.
"""

from __future__ import annotations

CYCLE_S = 0.02
"""One server cycle (both servers): the agent's control period and its clock."""
