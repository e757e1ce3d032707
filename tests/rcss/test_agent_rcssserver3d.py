"""The agent walks 60 s on a launched rcssserver3d, by the server's ground truth (issue 12's CI check).

``gaitforge agent --server rcssserver3d --launch`` builds nothing: it needs ``make rcssserver3d``
(which ``make test`` runs first). The server is private (free loopback ports, its own HOME) and
is killed by its pid whatever happens; the test checks none is left.
"""

from __future__ import annotations

import json
import os
import re

import pytest

from gaitforge.cli import main
from gaitforge.gaits import SERVER_GAITS

pytestmark = pytest.mark.slow


def test_the_shipped_gait_walks_60_s_on_a_launched_rcssserver3d(tmp_path, capsys):
    assert ("rcssserver3d", "nao-simspark") in SERVER_GAITS
    code = main(["agent", "--server", "rcssserver3d", "--launch", "--duration", "60", "--out", str(tmp_path)])
    out = capsys.readouterr()
    assert code == 0, out.err
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["complete"] is True and s["cycles"] == 3000 and s["robot"] == "nao-simspark"
    assert s["player"] == "engine" and "walk engine" in s["program"]
    assert s["distance_source"] == "ground truth (mypos, myorien)"
    assert s["steps_source"] == "foot contact (FRP/TCH)"
    # The shipped gait walked 300 s with 0 falls at 0.20 m/s here, twice (docs/rcss.md); 60 s must not fall.
    assert s["falls"] == 0, s["walks"]
    assert s["distance_m"] > 8.0 and s["steps"] > 150
    assert s["command_tracking"]["samples"] > 1000 and s["command_tracking"]["vx_rms_mps"] < 0.1
    assert abs(s["heading_drift_deg"]) < 20 and "mean_yaw_rate_radps" in s
    launched = re.search(r"launched \(pid (\d+),", out.out)
    assert launched, out.out
    pid = int(launched.group(1))
    assert not os.path.exists(f"/proc/{pid}") or "Z" in open(f"/proc/{pid}/stat").read().split()[2], (
        f"the launched rcssserver3d (pid {pid}) outlived the run"
    )
