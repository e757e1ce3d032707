"""The convergence record of an optimisation run: ``convergence.csv`` and ``convergence.png``.

One row per generation g = 1, 2, …: the evaluations spent after it, the best
score so far and the mean of the generation's finite scores
(:class:`gaitforge.optimize.Generation`). Scores are written with ``repr``, so
the CSV holds the exact float64 values (``-inf`` before anything finite).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gaitforge.optimize.base import Generation

#: Columns of ``convergence.csv``.
CONVERGENCE_COLUMNS = ("generation", "evaluations", "best_score", "mean_score")


def write_convergence_csv(path: Path, history: Sequence[Generation]) -> Path:
    """Write ``history`` as :data:`CONVERGENCE_COLUMNS` rows (generation numbers from 1)."""
    lines = [",".join(CONVERGENCE_COLUMNS)]
    for g, row in enumerate(history, start=1):
        lines.append(f"{g},{row.evaluations},{row.best_score!r},{row.mean_score!r}")
    path.write_text("\n".join(lines) + "\n")
    return path


def y_range(best: np.ndarray, mean: np.ndarray) -> tuple[float, float] | None:
    """The plot's y range (see :func:`write_convergence_png`); None before anything finite."""
    finite = best[np.isfinite(best)]
    if not finite.size:
        return None
    lo, hi = float(finite.min()), float(finite.max())
    pad = 0.15 * (hi - lo) if hi > lo else max(abs(hi), 1e-6) * 0.1
    tail = mean[np.isfinite(mean)][len(mean) // 2:]
    low = min(lo, float(tail.min())) if tail.size else lo
    low = max(low, lo - max(hi - lo, pad))
    return low - pad, hi + pad


def write_convergence_png(path: Path, history: Sequence[Generation], config: Mapping[str, Any]) -> Path:
    """Best-so-far and generation-mean score over evaluations; ``config`` names the optimiser, objective, robot, seed.

    The y range is that of the best-so-far curve and the second half of the
    means, padded by 15 %, so the early, far worse generations do not flatten the plot;
    but it reaches below the best curve's own range by at most that range again: a
    generation with a candidate that cannot be walked (−1000) has a mean far below every
    walk, which would flatten the best curve to a line. Such means are drawn as ▼ on the
    lower edge.
    """
    # matplotlib only when drawing: an optimisation with --no-plots never loads it
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: PLC0415
    from matplotlib.figure import Figure  # noqa: PLC0415

    evals = np.array([g.evaluations for g in history])
    best = np.array([g.best_score for g in history], dtype=float)
    mean = np.array([g.mean_score for g in history], dtype=float)
    fig = Figure(figsize=(8.0, 4.5), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.plot(evals, np.where(np.isfinite(best), best, np.nan), color="tab:blue", linewidth=1.8, label="best so far")
    ax.plot(evals, np.where(np.isfinite(mean), mean, np.nan), color="tab:orange", linewidth=0.9, marker=".",
            markersize=3, label="generation mean (finite scores)")
    limits = y_range(best, mean)
    if limits is not None:
        bottom = limits[0]
        ax.set_ylim(*limits)
        below = np.isfinite(mean) & (mean < bottom)
        if below.any():
            ax.plot(evals[below], np.full(int(below.sum()), bottom), linestyle="none", marker="v", color="tab:orange",
                    clip_on=False, label="generation mean below the axis")
    ax.set_xlabel("objective evaluations")
    ax.set_ylabel(f"{config['objective']} score")
    ax.set_title(f"{config['optimizer']} on {config['objective']} ({config['robot']}, seed {config['seed']})")
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.savefig(path, format="png")
    return path
