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
    # The launched server's own beam noise is off and the agent draws it from --seed (default 0), so
    # this run repeats exactly (test below). The shipped gait walks 300 s with 0 falls (docs/rcss.md).
    assert s["beam_jitter"] == {"xy_m": 0.05, "heading_deg": 10.0, "seed": 0}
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


def _walk(tmp_path, seed: int) -> dict:
    out = tmp_path / f"seed{seed}-{len(list(tmp_path.iterdir()))}"
    code = main(["agent", "--server", "rcssserver3d", "--launch", "--duration", "8", "--seed", str(seed),
                 "--out", str(out)])  # fmt: skip
    assert code == 0
    s = json.loads((out / "summary.json").read_text())
    return {k: s[k] for k in ("distance_m", "steps", "falls", "heading_drift_deg", "lateral_drift_m")}


def test_a_launched_run_repeats_with_its_seed_and_changes_with_another(tmp_path) -> None:
    # rcssserver3d's own beam noise (±0.05 m, ±10°) comes from an RNG that its vision noise shares:
    # two runs of the same walk differed by 1.4° of heading in 20 s before it was replaced.
    first = _walk(tmp_path, 5)
    assert first["distance_m"] > 0.5 and first["falls"] == 0
    assert _walk(tmp_path, 5) == first
    assert _walk(tmp_path, 6)["heading_drift_deg"] != first["heading_drift_deg"]
