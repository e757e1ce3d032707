"""What a run measured: time on the server clock, speed, and the summary.json form led by Table 5-2's row."""

from __future__ import annotations

import json

import pytest

from gaitforge.rcss.result import AgentResult


def test_time_is_cycles_of_20_ms_and_speed_is_distance_over_it() -> None:
    result = AgentResult(server="rcssserver3d", robot="nao", cycles=1500, distance_m=6.0)
    assert result.time_s == pytest.approx(30.0)
    assert result.speed_mps == pytest.approx(0.2)
    assert AgentResult(server="rcssserver3d", robot="nao", distance_m=1.0).speed_mps == 0.0  # no cycle yet


def test_the_summary_leads_with_the_table_row_then_the_details() -> None:
    result = AgentResult(server="rcssservermj", robot="K1", program="p", complete=True, cycles=250,
                         walking_cycles=201, steps=12, falls=1, distance_m=1.23456789, rebeams=2,
                         walks=[{"ended": "fall"}], wall_s=3.14159)  # fmt: skip
    summary = result.summary()
    assert list(summary)[:8] == ["time_s", "steps", "falls", "distance_m", "speed_mps", "complete", "server", "cycles"]
    assert summary["time_s"] == 5.0 and summary["distance_m"] == 1.234568
    assert summary["speed_mps"] == round(1.23456789 / 5.0, 6)
    assert summary["walking_s"] == pytest.approx(4.02) and "walking_cycles" not in summary
    assert summary["wall_s"] == 3.142 and summary["rebeams"] == 2 and summary["robot"] == "K1"
    assert summary["walks"] == [{"ended": "fall"}]
    assert len(summary) == len(set(summary))  # each key once: the row's keys are not repeated below
    json.dumps(summary)
