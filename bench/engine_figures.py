"""The walk engine's figures in MuJoCo (issue 11), written as a Markdown table.

    .venv/bin/python bench/engine_figures.py [--quick] [--out docs/engine_figures.md] [--robots nao,nao:nao-omni.json]
        [--cases "side left,side right"]

Each row is one ``gaitforge simulate`` run (closed loop, the gait ``simulate``
walks for the robot without ``--params``, or ``ROBOT:GAIT`` a shipped gait file) whose summary.json the table quotes:
straight at the gait's own speed for 300 s, turning in place, side steps,
backwards (60 s each, at the walk limits), random commands for 300 s, and the
waypoint square; then a second table of the switch from full speed forward to
turning in place (10 s each, ``switch_response``). ``--quick`` runs 20 s versions
(a smoke test of the script, not the figures). Path pictures go next to the
table (``docs/img/engine_<robot>[_<gait>]_<case>.png``).
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

import gaitforge as gf
from gaitforge.cli import main as gaitforge
from gaitforge.engine import walk_limits
from gaitforge.gaits import SIM_GAITS, gait_path
from gaitforge.plan.params import resolve_params

ROBOTS = ("nao", "nao:nao-omni.json", "nao-simspark", "K1")


def split(spec: str) -> tuple[str, list[str]]:
    """``ROBOT`` or ``ROBOT:GAIT`` (a shipped gait file) → the robot and its ``--params`` arguments; a bare
    ``ROBOT`` named in ``SIM_GAITS`` is the gait ``simulate`` walks for it without ``--params``, so the
    commands are that gait's limits, not the preset's."""
    robot, _, gait = spec.partition(":")
    gait = gait or SIM_GAITS.get(robot, "")
    return robot, (["--params", str(gait_path(gait))] if gait else [])


def cases(spec: str, quick: bool) -> list[tuple[str, list[str], float]]:
    robot, params = split(spec)
    r = gf.load_robot(robot)
    p = resolve_params(r, params[1] if params else None)
    lim = walk_limits(r, p)
    v = 2 * p.step_length / p.period
    long, short = (20.0, 20.0) if quick else (300.0, 60.0)
    return [
        ("straight", [f"--command={v:.4f},0,0"], long),
        ("turn left", ["--command", f"0,0,{lim.max_vyaw:.4f}"], short),
        ("turn right", ["--command", f"0,0,{-lim.max_vyaw:.4f}"], short),
        ("side left", ["--command", f"0,{lim.max_vy:.4f},0"], short),
        ("side right", ["--command", f"0,{-lim.max_vy:.4f},0"], short),
        ("backwards", [f"--command={-lim.max_vx_back:.4f},0,0"], short),
        ("random", ["--command", "random"], long),
        ("waypoints", ["--waypoints", "1,0,0;1,1,90;0,1,180;0,0,270"], 60.0 if quick else 240.0),
        ("switch left", [f"--command={lim.max_vx:.4f},0,0@0;0,0,{lim.max_vyaw:.4f}@10"], 20.0),
        ("switch right", [f"--command={lim.max_vx:.4f},0,0@0;0,0,{-lim.max_vyaw:.4f}@10"], 20.0),
    ]


def label(spec: str) -> str:
    """A file-name part for ``ROBOT[:GAIT]``."""
    robot, _, gait = spec.partition(":")
    return robot + (f"_{gait.removesuffix('.json')}" if gait else "")


def run_case(spec: str, name: str, argv: list[str], duration: float, work: Path) -> dict:
    robot, params = split(spec)
    out = work / f"{label(spec)}_{name.replace(' ', '_')}"
    code = gaitforge(["simulate", "--robot", robot, *params, "--closed-loop", "--duration", str(duration),
                      "--seed", "0", "--out", str(out), *argv])  # fmt: skip
    if code != 0:
        return {"error": f"exit {code}"}
    summary = json.loads((out / "summary.json").read_text())
    summary["_dir"] = str(out)
    summary["_vyaw"] = turn_rate(out / "timeseries.csv")
    return summary


def turn_rate(timeseries: Path) -> float:
    """The torso's mean turn rate (rad/s) over the run: its unwrapped yaw's change over the time (the start and
    falls included). Not the commanded turn plus ``heading_drift_deg``, which wraps at ±180°."""
    data = np.genfromtxt(timeseries, delimiter=",", names=True)
    t, yaw = data["t"], np.unwrap(data["torso_yaw"])
    return float((yaw[-1] - yaw[0]) / (t[-1] - t[0])) if t.size > 1 and t[-1] > t[0] else math.nan


def switch_row(robot: str, name: str, argv: list[str], s: dict) -> str:
    """The switch's row: falls, and how long after the change each axis came within ±20 % for good."""
    if "error" in s:
        return f"| {robot} | {name} | `{' '.join(argv)}` | {s['error']} |||||"
    r = (s.get("switch_response") or [{}])[0]
    took = [f"{r[k]:.2f}" if r.get(k) is not None else "never" for k in ("vx_s", "vy_s", "vyaw_s", "vyaw_cycle_s")]
    return f"| {robot} | {name} | `{' '.join(argv)}` | {s['falls']} | {' | '.join(took)} |"


def row(robot: str, name: str, argv: list[str], s: dict) -> str:
    if "error" in s:
        return f"| {robot} | {name} | `{' '.join(argv)}` | {s['error']} |||||||"
    t = s["time_s"]
    track = s.get("command_tracking", {})
    keys = ("vx_rms_mps", "vy_rms_mps", "vyaw_rms_radps")
    rms = " / ".join(f"{track[k]:.3f}" for k in keys if track.get(k) is not None) or "–"
    along = s.get("along_m", 0.0)
    lateral = s.get("lateral_drift_m", 0.0)
    per10 = f"{10 * abs(lateral) / along:.3f}" if along > 1 else "–"
    wps = s.get("waypoints")
    reached = f"{sum(w['reached'] for w in wps)}/{len(wps)}" if wps else "–"
    return (f"| {robot} | {name} | `{' '.join(argv)}` | {t:g} | {s['falls']} | {s['steps']} | {mean(argv, s)} | "
            f"{s['heading_drift_deg']:.1f} | {lateral:.3f} ({per10}) | {rms} | {reached} |")  # fmt: skip


def mean(argv: list[str], s: dict) -> str:
    """The run's mean vx / vy (along and across the start heading) / vyaw (for a constant command: the torso's
    unwrapped turn over the run, :func:`turn_rate`), start and falls included."""
    t = s["time_s"]
    constant = argv[-1].removeprefix("--command=").count(",") == 2 and "@" not in argv[-1]
    vyaw = s.get("_vyaw", math.nan) if constant else math.nan
    yaw = f"{vyaw:.3f}" if math.isfinite(vyaw) else "–"
    return f"{s.get('along_m', 0.0) / t:.3f} / {s.get('lateral_drift_m', 0.0) / t:.3f} / {yaw}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=None, help="the table (default docs/engine_figures.md; required with --cases)")
    ap.add_argument("--robots", default=",".join(ROBOTS))
    ap.add_argument("--cases", default="", help="only these cases, comma-separated (default: all)")
    args = ap.parse_args(argv)
    wanted = {c.strip() for c in args.cases.split(",") if c.strip()}
    known = {name for name, _, _ in cases(ROBOTS[0], True)}
    if wanted - known:
        ap.error(f"--cases: unknown case(s) {sorted(wanted - known)}; the cases are {sorted(known)}")
    if wanted and args.out is None:
        ap.error("--cases writes a partial table: name its file with --out (docs/engine_figures.md holds the full one)")
    out = Path(args.out or "docs/engine_figures.md")
    work = Path(tempfile.mkdtemp(prefix="gaitforge-engine-figures-"))
    img = Path("docs/img")
    img.mkdir(parents=True, exist_ok=True)
    lines = ["| robot | case | command | time s | falls | steps | mean vx / vy / vyaw | heading drift ° "
             "| lateral drift m (per 10 m) | tracking RMS vx / vy / vyaw | waypoints reached |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    switches = ["| robot | case | command | falls | vx within ±20 % after s | vy | vyaw (over T/2) | vyaw (over T) |",
                "|---|---|---|---|---|---|---|---|"]
    for spec in args.robots.split(","):
        for name, extra, duration in cases(spec, args.quick):
            if wanted and name not in wanted:
                continue
            s = run_case(spec, name, extra, duration, work)
            if name.startswith("switch"):
                switches.append(switch_row(spec, name, extra, s))
                print(switches[-1], flush=True)
                continue
            lines.append(row(spec, name, extra, s))
            print(lines[-1], flush=True)
            if "_dir" in s and not args.quick and not wanted:  # the docs' pictures come from full runs only
                shutil.copy(Path(s["_dir"]) / "path.png", img / f"engine_{label(spec)}_{name.replace(' ', '_')}.png")
            if name == "waypoints" and "waypoints" in s:
                lines.append("|  |  | " + "; ".join(
                    f"({w['target'][0]:g}, {w['target'][1]:g}, {w['target'][2]:g}°): "
                    + (f"{w['error_m'] * 100:.1f} cm, {w['error_deg']:.1f}° at {w['time_s']:.1f} s"
                       if w["reached"] else "not reached")
                    for w in s["waypoints"]) + " |||||||||")  # fmt: skip
    out.write_text("\n".join(lines) + "\n\n" + "\n".join(switches) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
