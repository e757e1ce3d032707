"""The network loop: connect to a server, run an :class:`~gaitforge.rcss.agent.Agent` cycle by cycle, end cleanly.

:func:`run_agent` is the agent's only I/O: it sends the handshake, then
answers every server message with what :meth:`Agent.on_message
<gaitforge.rcss.agent.Agent.on_message>` returns until the run is over. A
server that closes, resets or goes silent ends the run (``complete=False``,
with the reason) instead of raising.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from gaitforge.rcss.agent import Agent
from gaitforge.rcss.config import AgentConfig
from gaitforge.rcss.errors import ProtocolError, ServerClosed, ServerError, ServerTimeout
from gaitforge.rcss.framing import Connection
from gaitforge.rcss.motion import Motion
from gaitforge.rcss.program import CycleProgram
from gaitforge.rcss.result import AgentResult
from gaitforge.rcss.servermap import JointMap


def run_agent(
    config: AgentConfig,
    program: CycleProgram | Motion,
    joint_map: JointMap,
    *,
    on_cycle: Callable[[Agent], None] | None = None,
) -> AgentResult:
    """Connect, walk for ``config.duration_s`` on the server clock, and return what was measured.

    Raises :class:`~gaitforge.rcss.errors.ServerUnavailable` when no server
    listens. Once connected it never raises for the server's sake: a server
    that closes, resets or goes silent ends the run with ``complete=False``
    and the reason; so does Ctrl-C (``reason="interrupted"``).
    """
    agent = Agent(config, program, joint_map)
    started = time.monotonic()
    conn = Connection.connect(config.host, config.port, timeout=config.connect_timeout, resync=True)
    try:
        conn.send(agent.handshake())
        while not agent.done:
            try:
                text = conn.recv(timeout=config.timeout)
            except ProtocolError as exc:
                reply: str | None = agent.skipped(str(exc))
            else:
                reply = agent.on_message(text)
            if reply is not None:
                conn.send(reply, timeout=config.timeout)
            if on_cycle is not None:
                on_cycle(agent)
    except ServerTimeout as exc:
        agent.finish(False, f"{exc}: the server went silent after {agent.result.cycles} cycles")
    except ServerClosed as exc:
        agent.finish(False, f"{exc} after {agent.result.cycles} cycles")
    except ServerError as exc:
        agent.finish(False, str(exc))
    except KeyboardInterrupt:
        agent.finish(False, "interrupted")
    finally:
        conn.close()
        agent.result.wall_s = time.monotonic() - started
    return agent.result

