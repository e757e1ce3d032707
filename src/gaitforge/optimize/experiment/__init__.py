"""The thesis' 300-second walking experiment (Table 5-2) in MuJoCo, and robustness runs.

On the same robot, gait timing and seed, it walks each variant for
``duration`` s of simulated time (falls are counted and the robot stood up
where it fell, the clock running on, as in the thesis):

``taiji-reconstruction``
    A reconstruction of the thesis' TAIJI3D_1.0 baseline ("no splines, no
    PSO"): the same key points joined by straight lines
    (:mod:`gaitforge.plan.linear`), the robot's default hip parameters.
``splines``
    The thesis' spline planner, the robot's default hip parameters.
``splines+pso``
    The spline planner with the five hip parameters re-optimised **for this
    robot** by the thesis' PSO (40 particles × 50 generations, ``pso_budget``
    evaluations, seed ``seed``) on the ZMP objective (the penalised J,
    ``thesis-J``: :mod:`gaitforge.optimize.hip_problem`) inside the bounds
    (4.11). Table 4-1's values belong to ``nao-thesis``.
``splines+closed-loop``, ``splines+pso+closed-loop``
    The same two with the IMU feedback of :mod:`gaitforge.sim.balance` at its
    default gains (gains in the gait file's ``extra`` take precedence).

Files in the output folder: one folder per variant with everything ``simulate`` writes
(``steps.csv``, ``timeseries.csv``, ``cop.png``, ``gait.json``,
``summary.json``); ``pso/`` (the optimised gait ``best_gait.json`` and the
PSO's figures); ``results.csv`` (``variant, time_s, steps, falls,
distance_m, speed_mps`` and more); ``results.md`` (the same beside the thesis'
Table 5-2, also printed); ``summary.json``. ``robustness`` adds
``robustness.csv`` and ``robustness.md``: every variant over ``seeds``
seeds (``seed`` … ``seed + seeds − 1``) with random pushes (every 5–10 s,
``push_force`` N for 0.1 s on the torso, random direction), and with the
pushes plus mass or floor friction scaled by ±10 %, and each variant with mass
or friction ±10 % without pushes; falls per variant and condition.

``pushes``, ``mass_scale`` and ``friction_scale`` change the main runs
the same way. Everything is deterministic for a seed (the PSO, the pushes,
the physics). A tqdm bar shows progress at a terminal, none otherwise.

Modules: :mod:`~.config` (the variants, :class:`ExperimentConfig`),
:mod:`~.hip_pso` (the PSO of the ``+pso`` variants), :mod:`~.runs` (the
simulations, in a process pool), :mod:`~.tables` (the CSV and Markdown
tables), :mod:`~.gif` (the GIF), :mod:`~.runner` (:func:`run_experiment`).

The names are imported from their home modules on first use, so reading the variants
(``experiment --help``) does not load the runner's MuJoCo, PSO and GIF machinery.
"""

from __future__ import annotations

from gaitforge.lazy import lazy_exports

#: Public name → the module it lives in (imported on first use).
_HOMES = {
    "VARIANTS": "gaitforge.optimize.experiment.config",
    "ExperimentConfig": "gaitforge.optimize.experiment.config",
    "Variant": "gaitforge.optimize.experiment.config",
    "run_experiment": "gaitforge.optimize.experiment.runner",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _HOMES, globals())
