"""``python -m build`` makes a wheel that installs into a fresh venv and runs ``gaitforge demo``.

The venv has no system site-packages and pip fetches the dependencies from
the package index, so this needs the network (about 2–3 minutes here: build
10 s, install 70 s, demo 45 s). It runs from a folder outside the source tree,
so the installed package, with its presets and gait files as package data,
is what runs.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run(argv: list[str], cwd: Path, timeout: float) -> subprocess.CompletedProcess:
    """Run ``argv`` in ``cwd`` without this checkout on the path; fail with its output if it fails."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env["MPLBACKEND"] = "Agg"
    result = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, f"{' '.join(argv)} exited {result.returncode}:\n{result.stdout}\n{result.stderr}"
    return result


@pytest.mark.slow
def test_the_wheel_installs_into_a_fresh_venv_and_runs_the_demo(tmp_path):
    dist = tmp_path / "dist"
    # sdist, then the wheel built from the sdist: both must carry the package data
    run([sys.executable, "-m", "build", "--outdir", str(dist), str(ROOT)], tmp_path, 300)
    (wheel,) = dist.glob("gaitforge-*.whl")

    venv = tmp_path / "venv"
    run([sys.executable, "-m", "venv", str(venv)], tmp_path, 120)
    python, gaitforge = venv / "bin" / "python", venv / "bin" / "gaitforge"
    run([str(python), "-m", "pip", "install", "-q", str(wheel)], tmp_path, 900)

    code = ("import json, gaitforge, gaitforge.robot as r, gaitforge.gaits as g; print(json.dumps("
            "[gaitforge.__file__, r.preset_names(), g.gait_path('K1-rcssservermj.json').is_file()]))")
    probe = run([str(python), "-c", code], tmp_path, 120)
    location, presets, gait_file = json.loads(probe.stdout)
    assert Path(location).is_relative_to(venv), location  # the installed copy, not this checkout
    assert {"nao-thesis", "nao", "nao-simspark"} <= set(presets)
    assert gait_file

    out = tmp_path / "demo"
    demo = run([str(gaitforge), "demo", "--out", str(out)], tmp_path, 600)
    assert f"gaitforge demo → {out}" in demo.stdout
    for stage in ("plan", "zmp", "experiment"):
        summary = json.loads((out / stage / "summary.json").read_text())
        for name in summary["files"]:
            assert (out / stage / name).exists(), (stage, name)  # files, and folders named "x/"
    plan = json.loads((out / "plan" / "summary.json").read_text())
    assert plan["robot"] == "nao-thesis" and plan["steps"] == 10
    assert (out / "experiment" / "walk.gif").stat().st_size > 10_000
