"""The interface every objective plugs into: a box of bounds and a batch scorer.

An optimisation problem here is

    maximise  J(x)   subject to   low ≤ x ≤ high  (elementwise, x ∈ ℝ^d),

where ``J`` is evaluated a *batch* at a time: ``objective(X)`` takes ``X`` of
shape ``(n, d)`` (one candidate per row) and returns ``n`` scores. Batches let a
vectorised objective (the ZMP model) score a whole swarm in one NumPy call and
let a parallel backend farm the rows out.

Scores are *maximised* (the thesis' J, eq. 4.6, is a stability margin). A score
that is NaN or ±inf means "this candidate could not be judged" (a gait the legs
cannot reach, a simulation that blew up); :func:`sanitize_scores` turns every
such score into −inf, the worst possible, so no optimiser is ever drawn to it.
+inf is treated the same way on purpose: no real margin is infinite, so +inf
is a bug in the objective, and rewarding it would hide the bug.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from gaitforge.errors import GaitforgeError

__all__ = ["BatchObjective", "Bounds", "Problem", "sanitize_scores"]


def _fmt(value: float) -> str:
    """Shortest faithful text for a number in a message (0.06, not 0.06000000000000000472)."""
    return repr(float(value))


@dataclass(frozen=True, eq=False)
class Bounds:
    """A closed box ``low ≤ x ≤ high`` with one name per dimension.

    Validated on construction: ``low``, ``high`` and ``names`` have the same
    length d ≥ 1, every bound is finite, and ``low[j] < high[j]`` for every j
    (a box of zero width has nothing to search). Otherwise
    :class:`~gaitforge.errors.GaitforgeError` with a one-line message naming
    the dimension and its values. ``names`` may be left empty: dimensions are
    then called ``x0, x1, …``.

    The arrays are stored as read-only float64 copies, so a caller cannot
    change the box under a running optimiser.
    """

    low: np.ndarray
    high: np.ndarray
    names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        low = np.array(self.low, dtype=float).reshape(-1)
        high = np.array(self.high, dtype=float).reshape(-1)
        names = tuple(str(n) for n in self.names) or tuple(f"x{j}" for j in range(low.size))
        if low.size == 0:
            raise GaitforgeError("bounds: need at least one dimension, got none")
        if not (low.size == high.size == len(names)):
            raise GaitforgeError(
                f"bounds: low has {low.size} values, high {high.size}, names {len(names)}; they must match"
            )
        if len(set(names)) != len(names):
            raise GaitforgeError(f"bounds: dimension names must be distinct, got {names}")
        for j, name in enumerate(names):
            lo, hi = low[j], high[j]
            if not (np.isfinite(lo) and np.isfinite(hi)):
                raise GaitforgeError(f"bounds for {name}: low {_fmt(lo)} and high {_fmt(hi)} must be finite")
            if not lo < hi:
                raise GaitforgeError(f"bounds for {name}: low {_fmt(lo)} must be below high {_fmt(hi)}")
        low.setflags(write=False)
        high.setflags(write=False)
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)
        object.__setattr__(self, "names", names)

    # -- construction helpers -------------------------------------------------
    @classmethod
    def from_pairs(cls, pairs: Mapping[str, tuple[float, float]]) -> Bounds:
        """``Bounds.from_pairs({"d_xs": (0.01, 0.06), ...})`` in the mapping's order."""
        names = tuple(pairs)
        lows = [pairs[n][0] for n in names]
        highs = [pairs[n][1] for n in names]
        return cls(np.array(lows, dtype=float), np.array(highs, dtype=float), names)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :meth:`from_dict` inverts it exactly (floats round-trip by repr)."""
        return {"low": self.low.tolist(), "high": self.high.tolist(), "names": list(self.names)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Bounds:
        return cls(np.asarray(data["low"], dtype=float), np.asarray(data["high"], dtype=float), tuple(data["names"]))

    # -- geometry -------------------------------------------------------------
    @property
    def dim(self) -> int:
        """Number of dimensions d."""
        return int(self.low.size)

    @property
    def width(self) -> np.ndarray:
        """``high − low`` per dimension (all > 0)."""
        return self.high - self.low

    def clip(self, X: np.ndarray) -> np.ndarray:
        """Project onto the closed box (a new array)."""
        return np.clip(X, self.low, self.high)

    def contains(self, X: np.ndarray) -> np.ndarray:
        """Per row: is it inside the closed box? Shape ``(n,)`` for ``X`` of shape ``(n, d)``."""
        X = np.atleast_2d(X)
        return np.all((X >= self.low) & (X <= self.high), axis=1)

    def to_unit(self, X: np.ndarray) -> np.ndarray:
        """Affine map of the box onto [0, 1]^d: ``u = (x − low) / (high − low)``."""
        return (np.asarray(X, dtype=float) - self.low) / self.width

    def from_unit(self, U: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`to_unit`, clipped so rounding can never leave the box."""
        return self.clip(self.low + np.asarray(U, dtype=float) * self.width)

    def as_dict(self, x: np.ndarray) -> dict[str, float]:
        """Name each coordinate of one point: ``{"d_xs": 0.04, ...}``."""
        return {n: float(v) for n, v in zip(self.names, np.asarray(x, dtype=float).reshape(-1))}

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Bounds):
            return NotImplemented
        return (
            self.names == other.names
            and np.array_equal(self.low, other.low)
            and np.array_equal(self.high, other.high)
        )

    def __hash__(self) -> int:
        return hash((self.names, self.low.tobytes(), self.high.tobytes()))

    def __repr__(self) -> str:
        parts = ", ".join(f"{n}∈[{_fmt(lo)}, {_fmt(hi)}]" for n, lo, hi in zip(self.names, self.low, self.high))
        return f"Bounds({parts})"


@runtime_checkable
class BatchObjective(Protocol):
    """A vectorised score to *maximise*: ``(n, d)`` candidates → ``(n,)`` scores.

    NaN or ±inf scores are allowed and mean "worst" (see :func:`sanitize_scores`).
    The objective must not keep references to ``X`` (optimisers reuse arrays).
    """

    def __call__(self, X: np.ndarray, /) -> np.ndarray: ...


def sanitize_scores(scores: Any, n: int) -> np.ndarray:
    """Scores as a fresh float64 array of shape ``(n,)`` with every non-finite value → −inf.

    A wrong shape is a bug in the objective and raises GaitforgeError naming both shapes.
    """
    arr = np.array(scores, dtype=float)
    if arr.shape != (n,):
        if arr.size == n and arr.ndim == 2 and 1 in arr.shape:
            arr = arr.reshape(n)  # (n, 1) or (1, n): an objective that kept a singleton axis
        else:
            raise GaitforgeError(f"objective returned scores of shape {arr.shape}, expected ({n},)")
    arr[~np.isfinite(arr)] = -np.inf
    return arr


@dataclass(frozen=True)
class Problem:
    """An objective, its bounds and a name for reports.

    ``problem.evaluate(X)`` calls the objective and sanitises what comes back.
    """

    objective: BatchObjective
    bounds: Bounds
    name: str = "problem"

    def __post_init__(self) -> None:
        if not callable(self.objective):
            raise GaitforgeError(f"problem {self.name}: objective {self.objective!r} is not callable")
        if not isinstance(self.bounds, Bounds):
            raise GaitforgeError(f"problem {self.name}: bounds must be a Bounds, got {type(self.bounds).__name__}")

    @property
    def dim(self) -> int:
        return self.bounds.dim

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        """Score a batch ``X`` of shape ``(n, d)``: returns ``(n,)`` floats, non-finite → −inf."""
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[1] != self.dim:
            raise GaitforgeError(f"problem {self.name}: candidates of shape {X.shape}, expected (n, {self.dim})")
        return sanitize_scores(self.objective(X), X.shape[0])


def parse_bound_pair(value: Any, name: str, where: str, expected: str = "[low, high]") -> tuple[float, float]:
    """A bounds-file entry ``[low, high]`` as two finite floats; a one-line error naming it otherwise."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise GaitforgeError(f"{where}: {name} must be {expected}, got {value!r}")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
            raise GaitforgeError(f"{where}: {name} bounds must be finite numbers, got {value!r}")
        out.append(float(v))
    return out[0], out[1]
