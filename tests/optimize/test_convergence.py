"""The convergence record: exact scores in the CSV, a picture of the best and the means."""

from __future__ import annotations

import csv

import numpy as np
from PIL import Image

from gaitforge.optimize import Generation
from gaitforge.optimize.convergence import CONVERGENCE_COLUMNS, write_convergence_csv, write_convergence_png, y_range

HISTORY = [Generation(10, -np.inf, -np.inf), Generation(20, -0.1234567890123, -3.0), Generation(30, -0.01, -0.5)]
CONFIG = {"optimizer": "pso", "objective": "thesis-J", "robot": "nao-thesis", "seed": 0}


def test_the_csv_holds_one_row_per_generation_with_the_exact_floats(tmp_path):
    path = write_convergence_csv(tmp_path / "convergence.csv", HISTORY)
    with path.open() as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == list(CONVERGENCE_COLUMNS)
    assert [int(r["generation"]) for r in rows] == [1, 2, 3]
    assert [int(r["evaluations"]) for r in rows] == [10, 20, 30]
    assert float(rows[1]["best_score"]) == -0.1234567890123  # repr: the float64 round-trips
    assert rows[0]["best_score"] == "-inf"


def test_the_picture_is_drawn_even_with_a_generation_of_nothing_finite(tmp_path):
    path = write_convergence_png(tmp_path / "convergence.png", HISTORY, CONFIG)
    with Image.open(path) as image:
        assert image.size == (800, 450)
        assert len(np.unique(np.asarray(image.convert("L")))) > 10  # lines and text, not a blank page


def test_a_generation_with_an_unwalkable_candidate_does_not_flatten_the_best_curve(tmp_path):
    # server-speed: best 0.42 → 0.56 m/s, while a generation holding one −1000 candidate has a mean near −90
    best = np.array([-0.11, 0.42, 0.49, 0.52, 0.53, 0.55, 0.556])
    mean = np.array([-0.8, -0.7, -0.5, -91.0, -0.2, -182.0, -0.1])
    bottom, top = y_range(best, mean)
    assert top > 0.556 and -1.0 < bottom < -0.11  # the best curve spans most of the axis
    assert y_range(np.array([-np.inf]), np.array([-np.inf])) is None
    history = [Generation(10 * (k + 1), b, m) for k, (b, m) in enumerate(zip(best, mean))]
    write_convergence_png(tmp_path / "c.png", history, CONFIG)
