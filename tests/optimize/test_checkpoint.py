"""The checkpoint store (optimize/checkpoint.py) and the convergence record (optimize/convergence.py)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from gaitforge.optimize import Problem, make_optimizer, restore_optimizer
from gaitforge.optimize.base import Generation
from gaitforge.optimize.checkpoint import (
    CHECKPOINT,
    CHECKPOINT_FORMAT,
    CheckpointError,
    drive_with_checkpoints,
    first_difference,
    read_checkpoint,
    write_checkpoint,
    write_json_atomic,
)
from gaitforge.optimize.convergence import CONVERGENCE_COLUMNS, write_convergence_csv, write_convergence_png

from .conftest import neg_sphere

CONFIG = {"robot": "test", "seed": 1, "params": {"period": 1.2}}


def test_atomic_json_leaves_no_temporary_file(tmp_path):
    path = write_json_atomic(tmp_path / "a.json", {"x": [1, 2]})
    assert json.loads(path.read_text()) == {"x": [1, 2]}
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]


def test_a_failed_write_keeps_the_old_file_and_no_temporary(tmp_path):
    path = write_json_atomic(tmp_path / "a.json", {"v": 1})
    with pytest.raises(TypeError):
        write_json_atomic(path, {"v": object()})  # not JSON: fails half-way through the dump
    assert json.loads(path.read_text()) == {"v": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]


def test_a_checkpoint_round_trips_the_optimizer_exactly(tmp_path, box):
    opt = make_optimizer("pso", box, seed=3, budget=400)
    for _ in range(2):
        X = opt.ask()
        opt.tell(X, neg_sphere(X))
    write_checkpoint(tmp_path, CONFIG, opt, 1.5)
    data = read_checkpoint(tmp_path, ("robot", "seed"))
    assert data["format"] == CHECKPOINT_FORMAT and data["config"] == CONFIG and data["wall_s"] == 1.5
    again = restore_optimizer(data["state"])
    assert np.array_equal(again.ask(), opt.ask())  # the same next generation, bit for bit


@pytest.mark.parametrize("content, message", [
    (None, "no checkpoint.json there, nothing to resume"),
    ("{not json", "cannot read checkpoint.json"),
    ('{"format": "other", "state": {}}', f"is not a {CHECKPOINT_FORMAT} checkpoint"),
    (json.dumps({"format": CHECKPOINT_FORMAT, "state": {}, "config": {"robot": "x"}}), "lacks seed in its config"),
])
def test_bad_checkpoints_are_one_line_errors_naming_the_folder(tmp_path, content, message):
    if content is not None:
        (tmp_path / CHECKPOINT).write_text(content)
    with pytest.raises(CheckpointError, match=message) as exc:
        read_checkpoint(tmp_path, ("robot", "seed"))
    assert str(exc.value).startswith(repr(str(tmp_path)))
    assert "\n" not in str(exc.value)


def test_first_difference_names_the_nested_key():
    assert first_difference(CONFIG, CONFIG, "config") is None
    changed = {**CONFIG, "params": {"period": 1.0}}
    assert first_difference(CONFIG, changed, "config") == "config.params.period: checkpoint 1.2, command line 1.0"
    extra = {**CONFIG, "new": 3}
    assert first_difference(CONFIG, extra, "c") == "c.new: checkpoint None, command line 3"


def test_driving_with_checkpoints_writes_one_after_every_generation(tmp_path, box):
    opt = make_optimizer("random", box, seed=0, budget=60)
    seen = []

    def on_generation(o):
        seen.append(read_checkpoint(tmp_path)["state"]["evaluations"])

    result, wall = drive_with_checkpoints(Problem(neg_sphere, box, "sphere"), opt, tmp_path, CONFIG, 2.0,
                                          on_generation, progress=False)
    assert seen == [opt.popsize * g for g in range(1, len(seen) + 1)] and len(seen) == 60 // opt.popsize
    assert wall >= 2.0 and result.evaluations == opt.evaluations
    assert read_checkpoint(tmp_path)["wall_s"] == pytest.approx(wall)


def test_convergence_csv_rows_are_the_history(tmp_path):
    history = [Generation(10, -math.inf, math.nan), Generation(20, -1.5, -3.25), Generation(30, -0.1, -2.0)]
    path = write_convergence_csv(tmp_path / "convergence.csv", history)
    lines = path.read_text().splitlines()
    assert lines[0] == ",".join(CONVERGENCE_COLUMNS)
    assert lines[1:] == ["1,10,-inf,nan", "2,20,-1.5,-3.25", "3,30,-0.1,-2.0"]
    png = write_convergence_png(tmp_path / "c.png", history, {"objective": "J", "optimizer": "pso", "robot": "r",
                                                               "seed": 0})
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
