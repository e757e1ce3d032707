"""The experiment's tables: ``results.csv`` / ``results.md`` (Table 5-2 beside the thesis') and the robustness ones."""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from gaitforge.optimize.experiment.config import VARIANTS, ExperimentConfig
from gaitforge.optimize.experiment.runs import Job
from gaitforge.plan.params import HIP_PARAMETERS, GaitParams

__all__ = ["RESULT_COLUMNS", "ROBUSTNESS_COLUMNS", "fmt", "result_row", "results_markdown", "robustness_markdown",
           "robustness_row", "robustness_totals", "write_csv"]


RESULT_COLUMNS = (
    "variant", "time_s", "steps", "falls", "distance_m", "speed_mps", "path_m", "lateral_drift_m",
    "heading_drift_rad", "energy_j", "torso_pitch_rms_rad", "torso_roll_rms_rad", "peak_torque_ratio",
    "torque_saturation_fraction", "planned_torque_ratio_max", "planned_over_limit", "cop_zmp_error_m",
    "planner", "closed_loop", *HIP_PARAMETERS,
)


ROBUSTNESS_COLUMNS = ("variant", "condition", "seed", "pushes", "push_force_n", "mass_scale", "friction_scale",
                      "time_s", "steps", "falls", "distance_m", "speed_mps")


def result_row(variant: str, summary: dict[str, Any], params: GaitParams) -> dict[str, Any]:
    """A ``results.csv`` row (:data:`RESULT_COLUMNS`) from a variant's simulate summary and its gait."""
    ratios = summary.get("planned_torque_ratio") or {}
    row = {
        "variant": variant,
        **{k: summary.get(k) for k in ("time_s", "steps", "falls", "distance_m", "speed_mps", "path_m",
                                        "lateral_drift_m", "heading_drift_rad", "energy_j", "torso_pitch_rms_rad",
                                        "torso_roll_rms_rad", "peak_torque_ratio", "torque_saturation_fraction",
                                        "cop_zmp_error_m")},
        "planned_torque_ratio_max": max(ratios.values()) if ratios else None,
        "planned_over_limit": len(summary.get("over_limit") or []),
        "planner": VARIANTS[variant].planner,
        "closed_loop": bool(summary.get("closed_loop")),
    }
    if row["heading_drift_rad"] is None and summary.get("heading_drift_deg") is not None:  # a server trial's
        row["heading_drift_rad"] = math.radians(float(summary["heading_drift_deg"]))
    row.update(dict(zip(HIP_PARAMETERS, params.hip_vector)))
    return row


def robustness_row(job: Job, summary: dict[str, Any]) -> dict[str, Any]:
    """A ``robustness.csv`` row (:data:`ROBUSTNESS_COLUMNS`) of one robustness job."""
    return {
        "variant": job.variant,
        "condition": job.condition,
        "seed": job.seed,
        "pushes": len(summary.get("pushes") or []),
        "push_force_n": job.push_force,
        "mass_scale": job.mass_scale,
        "friction_scale": job.friction_scale,
        **{k: summary.get(k) for k in ("time_s", "steps", "falls", "distance_m", "speed_mps")},
    }


def robustness_totals(rows: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """{variant: {condition: {"falls": total, "runs": n, "per_seed": [...]}}}."""
    out: dict[str, dict[str, Any]] = {}
    for r in rows:
        cell = out.setdefault(r["variant"], {}).setdefault(r["condition"], {"falls": 0, "runs": 0, "per_seed": []})
        cell["falls"] += int(r["falls"])
        cell["runs"] += 1
        cell["per_seed"].append(int(r["falls"]))
    return out


def fmt(value: Any, digits: int = 3) -> str:
    """A table cell: "—" for None, yes/no for a bool, ``digits`` decimals for a float."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def write_csv(path: Path, columns: Sequence[str], rows: list[dict[str, Any]]) -> None:
    """``rows`` under the header ``columns`` (None as an empty cell; other keys ignored)."""
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(columns), extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in columns})


def results_markdown(robot: str, config: ExperimentConfig, rows: list[dict[str, Any]], pso: dict | None) -> str:
    """Table 5-2 measured beside the thesis' numbers (Markdown)."""
    lines = [
        f"# Table 5-2 in {config.server or 'MuJoCo'}: {robot}, {config.duration:g} s per variant, seed {config.seed}"
        + (", the field end beamed without a stop" if config.server and config.field_end == "beam" else ""),
        "",
        "| variant | steps | falls | distance (m) | speed (m/s) | path (m) | heading drift (rad) |"
        " torso pitch / roll RMS (rad) | planned torque peak / limit | thesis row | thesis steps (300 s) |"
        " thesis falls (300 s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        thesis = VARIANTS[r["variant"]].thesis
        t_row, t_steps, t_falls = (thesis[0], str(thesis[1]), str(thesis[2])) if thesis else ("—", "—", "—")
        lines.append(
            f"| {r['variant']} | {r['steps']} | {r['falls']} | {fmt(r['distance_m'], 2)} | "
            f"{fmt(r['speed_mps'], 3)} | "
            f"{fmt(r['path_m'], 1)} | {fmt(r['heading_drift_rad'], 2)} | "
            f"{fmt(r['torso_pitch_rms_rad'], 3)} / {fmt(r['torso_roll_rms_rad'], 3)} | "
            f"{fmt(r['planned_torque_ratio_max'], 2)} | {t_row} | {t_steps} | {t_falls} |"
        )
    conditions = []
    if config.pushes:
        conditions.append(f"random pushes of {config.push_force:g} N for 0.1 s every 5-10 s")
    if config.mass_scale != 1.0:
        conditions.append(f"masses x{config.mass_scale:g}")
    if config.friction_scale != 1.0:
        conditions.append(f"floor friction x{config.friction_scale:g}")
    lines += [
        "",
        f"Conditions: {', '.join(conditions) if conditions else 'flat floor, no pushes, nominal model'}. "
        f"The thesis' numbers are 300 s in rcssserver3d (SimSpark/ODE) with its simulated Nao; "
        f"`taiji-reconstruction` is a reconstruction of its baseline (no splines, no PSO), not the original code. "
        f"distance: the torso's x; path: its path from touch-down to touch-down (counts a walk that curves); "
        f"planned torque: the inverse dynamics' largest peak/limit over the joints (> 1: beyond a servo).",
    ]
    if pso:
        hip = ", ".join(f"{k} {v:.4f}" for k, v in pso["after"]["hip"].items())
        lines.append(
            f"PSO (thesis, {pso['evaluations']} evaluations, seed {pso['seed']}): {hip} m; "
            f"J {pso['after']['J']:.4f} m², "
            f"min ZMP margin {1000 * pso['after']['min_margin']:.1f} mm (default gait: J {pso['before']['J']:.4f} m², "
            f"{1000 * pso['before']['min_margin']:.1f} mm)."
        )
    return "\n".join(lines) + "\n"


def robustness_markdown(robot: str, config: ExperimentConfig, rows: list[dict[str, Any]],
                        main_rows: list[dict[str, Any]]) -> str:
    """Falls per variant and condition (Markdown), beside the main run's."""
    totals = robustness_totals(rows)
    duration = config.robustness_duration or config.duration
    conditions = list(dict.fromkeys(r["condition"] for r in rows))
    seeds = f"{config.seed}..{config.seed + config.seeds - 1}"
    lines = [
        f"# Robustness: {robot}, {duration:g} s per run, push seeds {seeds}",
        "",
        f"Falls per variant (pushes: every 5-10 s a horizontal {config.push_force:g} N force for 0.1 s on the torso, "
        f"random direction; a 'pushes' cell sums {config.seeds} seeds, per seed in brackets; the others are one run).",
        "",
        "| variant | flat (main run) | " + " | ".join(conditions) + " |",
        "|---|---|" + "---|" * len(conditions),
    ]
    main = {r["variant"]: r for r in main_rows}
    for variant, cells in totals.items():
        flat = main.get(variant, {}).get("falls", "—")
        parts = []
        for c in conditions:
            cell = cells.get(c)
            if cell is None:
                parts.append("—")
            elif cell["runs"] > 1:
                parts.append(f"{cell['falls']} ({', '.join(map(str, cell['per_seed']))})")
            else:
                parts.append(str(cell["falls"]))
        lines.append(f"| {variant} | {flat} | " + " | ".join(parts) + " |")
    return "\n".join(lines) + "\n"


