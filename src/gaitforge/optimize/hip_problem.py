r"""The thesis' gait optimisation problem (§4.3–4.5): five hip parameters, their box, two objectives.

Variables (Fig. 4-2, 3.16–3.18), in metres, in this order::

    x = (d_xs, d_xe, d_ys, d_ym, d_ye)        (gaitforge.plan.params.HIP_PARAMETERS)

Bounds (4.11), from the gait and the robot's leg geometry (Ds the step
length, W_hip the distance between the hip pitch joints, W_foot the sole
width)::

    0.10·Ds ≤ d_xs ≤ 0.60·Ds      0.12·Ds ≤ d_xe ≤ 0.35·Ds
    0 ≤ d_ys ≤ W_hip/2            0 ≤ d_ym ≤ W_foot/2        0 ≤ d_ye ≤ W_hip/2

The thesis writes strict inequalities; the box is treated as **closed**
(its own "before" point has d_xs = 0.6·Ds, on a bound). Each bound is
rounded to 12 decimals, so float noise (0.1·0.1 = 0.010000000000000002) does
not move a bound off the round value a gait file holds. A JSON bounds file
(``{"d_xs": [lo, hi], ...}``, any subset of the five) replaces single
bounds; low must be below high and not negative (a gait parameter is ≥ 0).

Objectives (both maximised, one periodic gait cycle judged by the
vectorised :class:`~gaitforge.stability.cycle_evaluator.CycleEvaluator`):

``thesis-J``
    The **penalised** J, ``score = J − λ·(outside_m + handover_m) −
    μ·flight_samples`` (λ = 10 m, μ = 1 m², ``docs/stability.md``). The thesis
    maximises J (4.6) *subject to* the ZMP staying inside the support region
    (4.4) and the monotone hand-over (4.5). J alone counts a sample with the
    ZMP outside as 0, so maximising bare J rewards gaits that throw the ZMP
    far out of a thin double-support region while raising the single-support
    distances (a random search finds J = 0.347 m² with the ZMP 45 mm outside,
    against 0.25 m² for the thesis' "before"). The constraints are therefore
    charged as a penalty; where they hold, score = J exactly. J itself is
    always reported beside the score.

``min-margin``
    The smallest signed ZMP margin over the cycle (m, positive inside): the
    plain robustness measure, maximised.

Rows the legs cannot reach score NaN, which the optimisers treat as worst.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError, UnknownChoiceError
from gaitforge.jsonfiles import read_json
from gaitforge.optimize.problem import Bounds, Problem, parse_bound_pair
from gaitforge.plan.params import HIP_PARAMETERS, GaitParams
from gaitforge.robot.schema import Robot

__all__ = [
    "OBJECTIVES",
    "THESIS_AFTER",
    "THESIS_BEFORE",
    "THESIS_J",
    "bounds_from_mapping",
    "evaluator_objective",
    "figures",
    "hip_problem",
    "load_bounds",
    "thesis_bounds",
]

#: CLI objective name → :class:`~gaitforge.stability.cycle_evaluator.CycleEvaluator` objective.
OBJECTIVES: dict[str, str] = {"thesis-J": "score", "min-margin": "min_margin"}

#: Table 4-1 of the thesis (m), and its J values (units not stated there).
THESIS_BEFORE = (0.06, 0.018, 0.037, 0.030, 0.009)
THESIS_AFTER = (0.04, 0.03, 0.039, 0.031, 0.009)
THESIS_J = {"before": 1.0871, "after": 1.1791}

#: Decimals kept in a bound (see the module docstring).
BOUND_DECIMALS = 12


def thesis_bounds(robot: Robot, params: GaitParams) -> Bounds:
    """The closed box (4.11) for ``params``' step length and ``robot``'s hip and foot widths."""
    geometry = robot.leg_geometry()
    ds, w_hip, w_foot = params.step_length, geometry.hip_width, geometry.foot.width
    if not ds > 0:
        raise GaitforgeError(f"bounds (4.11) need a positive step length Ds, got {ds}")
    pairs = {
        "d_xs": (0.10 * ds, 0.60 * ds),
        "d_xe": (0.12 * ds, 0.35 * ds),
        "d_ys": (0.0, w_hip / 2),
        "d_ym": (0.0, w_foot / 2),
        "d_ye": (0.0, w_hip / 2),
    }
    return Bounds.from_pairs({k: (round(lo, BOUND_DECIMALS), round(hi, BOUND_DECIMALS))
                              for k, (lo, hi) in pairs.items()})


def _pair(value: Any, name: str, where: str) -> tuple[float, float]:
    return parse_bound_pair(value, name, where)


def bounds_from_mapping(data: Mapping[str, Any], default: Bounds, where: str = "bounds") -> Bounds:
    """``default`` with the bounds named in ``data`` (``{"d_xs": [lo, hi], ...}``) replaced, validated."""
    if not isinstance(data, Mapping):
        raise GaitforgeError(f"{where}: expected a JSON object like {{\"d_xs\": [0.01, 0.06]}}, "
                             f"got {type(data).__name__}")
    pairs = {n: (float(lo), float(hi)) for n, lo, hi in zip(default.names, default.low, default.high)}
    for name, value in data.items():
        if name not in pairs:
            raise UnknownChoiceError("parameter", name, default.names, where)
        lo, hi = _pair(value, name, where)
        if not lo < hi:
            raise GaitforgeError(f"{where}: bounds for {name}: low {lo!r} must be below high {hi!r}")
        if lo < 0:
            raise GaitforgeError(f"{where}: bounds for {name}: low {lo!r} must not be negative "
                                 "(gait parameters are >= 0)")
        pairs[name] = (lo, hi)
    try:
        return Bounds.from_pairs(pairs)
    except GaitforgeError as exc:
        raise GaitforgeError(f"{where}: {exc}") from None


def load_bounds(path: str | Path, default: Bounds) -> Bounds:
    """Read a JSON bounds file over ``default`` (:func:`bounds_from_mapping`); one-line errors."""
    where = f"bounds file {str(path)!r}"
    return bounds_from_mapping(read_json(path, where), default, where)


def evaluator_objective(objective: str) -> str:
    """The :class:`CycleEvaluator` objective for a CLI objective name (one-line error if unknown)."""
    if objective not in OBJECTIVES:
        raise UnknownChoiceError("objective", objective, OBJECTIVES)
    return OBJECTIVES[objective]


def hip_problem(
    robot: Robot,
    params: GaitParams,
    objective: str = "thesis-J",
    *,
    bounds: Bounds | None = None,
    **evaluator_options: Any,
) -> Problem:
    """The optimisation problem: maximise ``objective`` over the hip parameters in ``bounds``.

    ``params`` fixes everything but the five hip parameters (their values in
    ``params`` are the "before" point and do not matter to the search).
    ``bounds`` defaults to :func:`thesis_bounds`. ``evaluator_options`` go to
    the :class:`~gaitforge.stability.cycle_evaluator.CycleEvaluator` (``accel``,
    ``rotational``, ``edge_contact``, penalty weights). ``problem.objective`` is
    the evaluator itself: ``problem.objective.evaluate(X)`` gives J, the
    margins and the penalties of each row.
    """
    # the evaluator's SciPy and shapely when a problem is built, not when its objective names are read (--help)
    from gaitforge.stability.cycle_evaluator import CycleEvaluator  # noqa: PLC0415

    inner = evaluator_objective(objective)
    box = thesis_bounds(robot, params) if bounds is None else bounds
    if box.names != HIP_PARAMETERS:
        raise GaitforgeError(f"hip problem bounds must name {', '.join(HIP_PARAMETERS)} in order, "
                             f"got {', '.join(box.names)}")
    evaluator = CycleEvaluator(robot, params, objective=inner, **evaluator_options)
    return Problem(evaluator, box, f"{objective} on {robot.name}")


def figures(problem: Problem, X: np.ndarray) -> list[dict[str, float]]:
    """J, J_s, J_d, min/mean margin, penalty and score of each row of ``X`` (NaN → None-able floats)."""
    score = problem.objective.evaluate(np.atleast_2d(np.asarray(X, dtype=float)))  # type: ignore[attr-defined]
    keys = ("J", "J_s", "J_d", "min_margin", "mean_margin", "outside_samples", "outside_m", "handover_m", "penalty",
            "score")
    rows = []
    for i in range(np.atleast_2d(X).shape[0]):
        row: dict[str, Any] = {k: float(np.asarray(getattr(score, k))[i]) for k in keys}
        if math.isfinite(row["outside_samples"]):
            row["outside_samples"] = int(row["outside_samples"])
        rows.append(row)
    return rows
