"""The convergence record: exact scores in the CSV, a picture of the best and the means."""

from __future__ import annotations

import csv

import numpy as np
from PIL import Image

from gaitforge.optimize import Generation
from gaitforge.optimize.convergence import CONVERGENCE_COLUMNS, write_convergence_csv, write_convergence_png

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
