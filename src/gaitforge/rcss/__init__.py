"""The RoboCup 3D server protocol: S-expressions, typed perceptions, framing and commands.

Speaks to both rcssserver3d (SimSpark, Nao) and rcssservermj (MuJoCo, K1/T1):
:func:`parse_perception` reads either server's messages into SI units,
:class:`Connection` carries them over the 4-byte length-prefixed TCP framing,
and the ``mj_*`` / ``spark_*`` builders write the effector commands.

Above the protocol, one module per concept: the walking agent's per-cycle
logic (:mod:`~gaitforge.rcss.agent`), its network loop
(:mod:`~gaitforge.rcss.session`), settings (:mod:`~gaitforge.rcss.config`),
measures (:mod:`~gaitforge.rcss.result`), fall rule
(:mod:`~gaitforge.rcss.falls`) and step count (:mod:`~gaitforge.rcss.steps`);
what it plays (:mod:`~gaitforge.rcss.motion`, :mod:`~gaitforge.rcss.program`);
one walk in a launched server (:mod:`~gaitforge.rcss.trial`); the trainer on
the monitor port (:mod:`~gaitforge.rcss.monitor`); and the servers' sync
throughput (:mod:`~gaitforge.rcss.throughput`).
"""

from gaitforge.rcss.commands import (
    NAO_SCENE,
    SPARK_MAX_SPEED_RAD_S,
    effector_for,
    message,
    mj_beam,
    mj_init,
    mj_joint,
    spark_beam,
    spark_hinge,
    spark_init,
    spark_scene,
    syn,
)
from gaitforge.rcss.errors import ProtocolError, ServerClosed, ServerError, ServerTimeout, ServerUnavailable
from gaitforge.rcss.framing import MAX_FRAME_BYTES, Connection, FrameDecoder, connect, encode
from gaitforge.rcss.perception import FRP, JointState, Perception, parse_perception
from gaitforge.rcss.sexpr import SExpr, dumps, parse
from gaitforge.rcss.vision import PolarPoint, SeenPlayer, Vision

__all__ = [
    "FRP",
    "MAX_FRAME_BYTES",
    "NAO_SCENE",
    "SPARK_MAX_SPEED_RAD_S",
    "Connection",
    "FrameDecoder",
    "JointState",
    "Perception",
    "PolarPoint",
    "ProtocolError",
    "SExpr",
    "SeenPlayer",
    "ServerClosed",
    "ServerError",
    "ServerTimeout",
    "ServerUnavailable",
    "Vision",
    "connect",
    "dumps",
    "effector_for",
    "encode",
    "message",
    "mj_beam",
    "mj_init",
    "mj_joint",
    "parse",
    "parse_perception",
    "spark_beam",
    "spark_hinge",
    "spark_init",
    "spark_scene",
    "syn",
]
