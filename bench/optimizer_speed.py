"""How much time does the optimiser itself take? (Target: ≪ 1 s for the thesis run.)

The thesis run is the adaptive PSO with N = 40 particles × T = 50 generations =
2000 evaluations of a 5-D objective. The whole run, real ZMP objective
included, should take ≤ 1 s, so the optimiser's own work (ask, tell, the
update of eqs. 4.9–4.10, the bookkeeping) must be a small part of that.

Method: drive the ask/tell loop on a cheap vectorised 5-D objective (shifted
sphere plus a ripple), timing the objective calls separately; the overhead is
total − objective. Repeated, best and median reported. The other optimisers
run at the same budget for comparison, and one checkpoint (state_dict → JSON)
is timed too.

    PYTHONPATH=src python bench/optimizer_speed.py [--repeats 20]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

from gaitforge.optimize import Bounds, make_optimizer

CENTRE = np.array([0.04, 0.03, 0.039, 0.031, 0.009])  # Table 4-1's optimised hip parameters


def objective(X: np.ndarray) -> np.ndarray:
    """A vectorised 5-D stand-in: −Σ((x − c)/0.01)² + ripple."""
    z = (X - CENTRE) / 0.01
    return -np.sum(z**2, axis=1) + 0.1 * np.sum(np.cos(3.0 * z), axis=1)


def one_run(name: str, bounds: Bounds, seed: int, budget: int) -> tuple[float, float, int]:
    """(total s, objective s, evaluations) for one plain ask/tell run."""
    opt = make_optimizer(name, bounds, seed=seed, budget=budget)
    t_obj = 0.0
    t0 = time.perf_counter()
    while not opt.done:
        X = opt.ask()
        t1 = time.perf_counter()
        s = objective(X)
        t_obj += time.perf_counter() - t1
        opt.tell(X, s)
    return time.perf_counter() - t0, t_obj, opt.evaluations


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--budget", type=int, default=2000)
    args = ap.parse_args()
    # Eq. 4.11's box for Nao-like sizes (metres): D_s = 0.1, W_hip = 0.1, W_foot = 0.08.
    bounds = Bounds(np.array([0.01, 0.012, 0.0, 0.0, 0.0]), np.array([0.06, 0.035, 0.05, 0.04, 0.05]),
                    ("d_xs", "d_xe", "d_ys", "d_ym", "d_ye"))
    for name in ("pso", "pyswarms", "cma", "random"):
        one_run(name, bounds, 0, args.budget)  # warm-up: imports, caches
        rows = [one_run(name, bounds, seed, args.budget) for seed in range(args.repeats)]
        over = [(tot - obj) * 1e3 for tot, obj, _ in rows]
        evals = rows[0][2]
        objective_ms = statistics.median(r[1] for r in rows) * 1e3
        print(f"{name:9s} {evals:5d} evaluations: optimiser overhead best {min(over):7.2f} ms, "
              f"median {statistics.median(over):7.2f} ms  (objective {objective_ms:.2f} ms)")
    opt = make_optimizer("pso", bounds, seed=0, budget=args.budget)
    t0 = time.perf_counter()
    for _ in range(100):
        json.dumps(opt.state_dict())
    print(f"pso checkpoint (state_dict + json.dumps): {(time.perf_counter() - t0) * 10:.3f} ms each")


if __name__ == "__main__":
    main()
