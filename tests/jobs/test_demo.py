"""``gaitforge demo``: the main job's stages into one folder, and their page."""

from __future__ import annotations

import argparse
import json

import pytest

from gaitforge.jobs import demo


@pytest.mark.slow
def test_the_demo_command_writes_its_report(tmp_path, monkeypatch, capsys):
    # the demo without its 20 s MuJoCo experiment: plan and zmp, then the page of both
    quick = demo.run_demo
    monkeypatch.setattr(demo, "run_demo", lambda out, robot: quick(out, robot, steps=4, experiment=False))
    assert demo.run(argparse.Namespace(out=str(tmp_path), robot="nao-thesis")) == 0
    assert f"report → {tmp_path / 'report.html'}" in capsys.readouterr().out
    page = (tmp_path / "report.html").read_text()
    assert "the runs side by side" in page
    assert 'alt="fig3-17_key_times.png"' in page and 'alt="zmp.png"' in page
    for stage in ("plan", "zmp"):
        assert json.loads((tmp_path / stage / "summary.json").read_text())["command"] == stage
