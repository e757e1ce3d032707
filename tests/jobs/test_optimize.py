"""``gaitforge optimize`` as a user meets it: every file, the gait it finds, Ctrl-C, --resume, bad input."""

from __future__ import annotations

import csv
import json

import pytest

from gaitforge.cli import build_parser, main
from gaitforge.jobs import optimize as job
from gaitforge.optimize import Problem
from gaitforge.optimize.hip_problem import THESIS_AFTER, THESIS_BEFORE

FILES = ("best_gait.json", "gait.json", "convergence.csv", "convergence.png", "table_4_1.md", "zmp_before.png",
         "zmp_after.png", "checkpoint.json", "summary.json")


@pytest.fixture(scope="module")
def optimized(tmp_path_factory):
    out = tmp_path_factory.mktemp("optimize")
    assert main(["optimize", "--robot", "nao-thesis", "--objective", "thesis-J", "--optimizer", "pso",
                 "--budget", "200", "--seed", "1", "--out", str(out)]) == 0
    return out


def test_optimize_writes_every_file(optimized):
    for name in FILES:
        assert (optimized / name).stat().st_size > 0, name
    assert not list(optimized.glob(".*.tmp"))  # the atomic checkpoint leaves no temporary behind
    summary = json.loads((optimized / "summary.json").read_text())
    assert set(summary["files"]) == set(FILES)
    for key in ("before", "after", "evaluations", "wall_s", "optimizer", "objective", "seed", "interrupted"):
        assert key in summary, key
    assert (summary["optimizer"], summary["objective"], summary["seed"]) == ("pso", "thesis-J", 1)
    assert summary["evaluations"] == 200 and summary["generations"] == 5 and summary["interrupted"] is False
    for point in (summary["before"], summary["after"]):
        assert set(point["params"]) == {"d_xs", "d_xe", "d_ys", "d_ym", "d_ye"}
        for key in ("J", "min_margin", "mean_margin", "score"):
            assert isinstance(point[key], float), key
    assert tuple(summary["before"]["params"].values()) == THESIS_BEFORE
    assert summary["before"]["J"] == pytest.approx(0.2512, abs=1e-4)
    assert summary["after"]["score"] == summary["best_score"] > summary["before"]["score"]
    assert summary["after"]["objective_score"] == summary["after"]["score"]
    with (optimized / "convergence.csv").open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["generation", "evaluations", "best_score", "mean_score"]
    assert [int(r[1]) for r in rows[1:]] == [40, 80, 120, 160, 200]
    best = [float(r[2]) for r in rows[1:]]
    assert best == sorted(best) and best[-1] == summary["best_score"]


def test_table_4_1_beside_the_thesis(optimized):
    table = (optimized / "table_4_1.md").read_text()
    assert "1.0871" in table and "1.1791" in table
    assert "| before (this run's start) | 0.0600 | 0.0180 | 0.0370 | 0.0300 | 0.0090 | 0.2512 | -22.5 | 27.4 |" in table
    assert "| thesis after, judged here | 0.0400 | 0.0300 | 0.0390 | 0.0310 | 0.0090 | 0.2616 | -45.2 | 25.3 |" in table
    summary = json.loads((optimized / "summary.json").read_text())
    assert tuple(summary["thesis_table_4_1"]["after"]["params"].values()) == THESIS_AFTER


def test_best_gait_reproduces_the_after_figures_through_zmp(optimized, tmp_path):
    assert main(["zmp", "--params", str(optimized / "best_gait.json"), "--out", str(tmp_path)]) == 0
    zmp = json.loads((tmp_path / "summary.json").read_text())
    after = json.loads((optimized / "summary.json").read_text())["after"]
    assert zmp["J_window"] == "cycle"
    assert zmp["J"] == pytest.approx(after["J"], abs=1e-9)
    assert zmp["score"] == pytest.approx(after["score"], abs=1e-9)
    assert zmp["cycle"]["min_margin"] == pytest.approx(after["min_margin"], abs=1e-9)
    assert zmp["cycle"]["mean_margin"] == pytest.approx(after["mean_margin"], abs=1e-9)
    gait = json.loads((tmp_path / "gait.json").read_text())["params"]
    assert [gait[k] for k in after["params"]] == list(after["params"].values())  # exact round trip


def _args(argv):
    return build_parser(["optimize"]).parse_args(["optimize", *argv])


def _state(folder):
    return json.loads((folder / "checkpoint.json").read_text())["state"]


@pytest.mark.slow
@pytest.mark.parametrize("optimizer, budget, stop_at", [("pso", 240, 2), ("cma", 80, 4)])
def test_resume_after_an_interrupt_ends_like_a_straight_run(tmp_path, optimizer, budget, stop_at, capsys):
    common = ["--optimizer", optimizer, "--budget", str(budget), "--seed", "7", "--no-plots"]
    straight, split = tmp_path / "straight", tmp_path / "split"
    job.execute(_args([*common, "--out", str(straight)]), progress=False)

    def ctrl_c(opt):
        if opt.generation == stop_at:
            raise KeyboardInterrupt

    stopped = job.execute(_args([*common, "--out", str(split)]), on_generation=ctrl_c, progress=False)
    assert stopped["interrupted"] is True and stopped["generations"] == stop_at
    assert json.loads((split / "summary.json").read_text())["interrupted"] is True
    assert (split / "best_gait.json").exists() and _state(split)["generation"] == stop_at
    assert "--resume" in capsys.readouterr().out

    resumed = job.execute(_args(["--resume", str(split)]), progress=False)  # the rest from the checkpoint
    assert resumed["interrupted"] is False and resumed["resumed_at_generation"] == stop_at
    a, b = _state(straight), _state(split)
    assert a["best_x"] == b["best_x"] and a["best_score"] == b["best_score"]
    assert a["history"] == b["history"] and a["evaluations"] == b["evaluations"] == budget
    assert (straight / "convergence.csv").read_text() == (split / "convergence.csv").read_text()
    assert (straight / "best_gait.json").read_text() == (split / "best_gait.json").read_text()
    s1, s2 = (json.loads((f / "summary.json").read_text()) for f in (straight, split))
    assert s1["after"] == s2["after"] and s1["before"] == s2["before"]


@pytest.mark.slow
def test_ctrl_c_during_an_evaluation_keeps_the_best_and_exits_130(tmp_path, monkeypatch, capsys):
    """Ctrl-C inside the objective: the pending generation is dropped, files written, resume re-evaluates it."""
    straight, split = tmp_path / "straight", tmp_path / "split"
    common = ["optimize", "--budget", "200", "--seed", "2", "--no-plots"]
    assert main([*common, "--out", str(straight)]) == 0
    real = job.hip_problem

    class Interrupting:
        def __init__(self, inner):
            self.inner, self.calls = inner, 0

        def __call__(self, X):
            self.calls += 1
            if self.calls == 3:
                raise KeyboardInterrupt
            return self.inner(X)

        def evaluate(self, X):
            return self.inner.evaluate(X)

    def patched(*args, **kwargs):
        problem = real(*args, **kwargs)
        return Problem(Interrupting(problem.objective), problem.bounds, problem.name)

    monkeypatch.setattr(job, "hip_problem", patched)
    assert main([*common, "--out", str(split)]) == 130
    summary = json.loads((split / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["evaluations"] == 80
    assert _state(split)["pending"] is not None
    monkeypatch.setattr(job, "hip_problem", real)
    assert main(["optimize", "--resume", str(split)]) == 0
    assert _state(straight)["history"] == _state(split)["history"]
    assert _state(straight)["best_x"] == _state(split)["best_x"]


@pytest.mark.slow
def test_resume_of_a_finished_run_changes_nothing(tmp_path):
    out = tmp_path / "done"
    assert main(["optimize", "--budget", "80", "--optimizer", "random", "--no-plots", "--out", str(out)]) == 0
    before = _state(out)
    assert main(["optimize", "--resume", str(out), "--optimizer", "random", "--budget", "80"]) == 0
    assert _state(out) == before


@pytest.fixture(scope="module")
def checkpointed(tmp_path_factory):
    out = tmp_path_factory.mktemp("ckpt")
    assert main(["optimize", "--budget", "80", "--seed", "3", "--no-plots", "--out", str(out)]) == 0
    return out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--bounds", "{bad_bounds}"], "bounds for d_xs: low 0.05 must be below high 0.04"),
        (["--budget", "30"], "budget 30 is smaller than one population of 40"),
        (["--budget", "7", "--optimizer", "cma"], "budget 7 is smaller than one population of 8"),
        (["--optimizer", "bfgs"], "argument --optimizer: invalid choice: 'bfgs'"),
        (["--objective", "J"], "argument --objective: invalid choice: 'J'"),
        (["--seed", "-1"], "--seed must be a non-negative integer, got -1"),
        (["--resume", "{empty}"], "no checkpoint.json there, nothing to resume"),
        (["--resume", "{garbled}"], "cannot read checkpoint.json"),
        (["--resume", "{ckpt}", "--seed", "4"], "differs from the checkpoint's (seed: checkpoint 3, command line 4)"),
        (["--resume", "{ckpt}", "--optimizer", "cma"], "(optimizer: checkpoint 'pso', command line 'cma')"),
        (["--resume", "{ckpt}", "--budget", "120"], "(budget: checkpoint 80, command line 120)"),
        (["--resume", "{ckpt}", "--objective", "min-margin"], "(objective: checkpoint 'thesis-J'"),
        (["--resume", "{ckpt}", "--period", "1.0"], "(params.period: checkpoint 1.2, command line 1.0)"),
        (["--resume", "{ckpt}", "--robot", "nao"], "(robot: checkpoint 'nao-thesis', command line 'nao')"),
        (["--resume", "{ckpt}", "--bounds", "{good_bounds}"],
         "(bounds of d_ye: checkpoint [0.0, 0.05], command line [0.0, 0.02])"),
    ],
)
def test_bad_input_gives_one_line_and_exit_2(tmp_path, checkpointed, argv, message, capsys):
    bad, good = tmp_path / "bad.json", tmp_path / "good.json"
    bad.write_text(json.dumps({"d_xs": [0.05, 0.04]}))
    good.write_text(json.dumps({"d_ye": [0.0, 0.02]}))
    (tmp_path / "empty").mkdir()
    (tmp_path / "garbled").mkdir()
    (tmp_path / "garbled" / "checkpoint.json").write_text("{")
    subs = {"{bad_bounds}": str(bad), "{good_bounds}": str(good), "{empty}": str(tmp_path / "empty"),
            "{ckpt}": str(checkpointed), "{garbled}": str(tmp_path / "garbled")}
    argv = [subs.get(a, a) for a in argv]
    if "--resume" not in argv:
        argv += ["--out", str(tmp_path / "o")]
    try:
        status = main(["optimize", "--no-plots", *argv])
    except SystemExit as exc:  # argparse's own errors
        status = exc.code
    err = capsys.readouterr().err
    assert status == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], err
    assert not (tmp_path / "o").exists()  # nothing written on bad input
