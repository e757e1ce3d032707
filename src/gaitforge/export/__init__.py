"""Hand a gait over: to a real Nao (NAOqi), to any server as joint CSV, to C++ as splines.

* :mod:`gaitforge.export.naoqi` — ``walk_naoqi.py`` and ``gait_naoqi.json``: one
  ``ALMotion.angleInterpolation`` call, checked against the ``nao`` preset's limits;
* :mod:`gaitforge.export.table` — joint angles and velocities at a chosen rate, with
  the robot's or a server's joint names and signs;
* :mod:`gaitforge.export.splines` — every track as piecewise cubics (knots and
  coefficients) and the header-only C++17 reader ``cpp/gaitforge_gait.hpp``.

All start from :func:`gaitforge.export.common.export_walk` (the public planner and IK).

The names are imported from their home modules on first use.
"""

from __future__ import annotations

from gaitforge.lazy import lazy_exports

#: Public name → the module it lives in (imported on first use).
_HOMES = {
    "Exported": "gaitforge.export.common",
    "ExportError": "gaitforge.export.common",
    "export_walk": "gaitforge.export.common",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _HOMES, globals())
