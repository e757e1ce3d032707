"""The engine's report (engine/report.py): the counts summary.json carries."""

from __future__ import annotations

from gaitforge.engine.report import EngineReport


def test_the_report_lists_every_count_and_totals_the_held_readings():
    report = EngineReport(steps=3, sensors_held={"gyro": 2, "accel": 1}, clamp_reports=["vx"])
    out = report.to_dict()
    assert out["steps_planned"] == 3 and out["sensors_held_total"] == 3
    assert out["clamp_reports"] == ["vx"] and out["clamp_reports"] is not report.clamp_reports
    assert set(out) >= {"ik_failures", "quick_steps", "ik_pulled_in", "steps_adjusted"}
