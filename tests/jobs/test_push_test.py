"""``gaitforge push-test``: its lists parsed, one-line errors, a tiny run's files."""

from __future__ import annotations

import json

import pytest

from gaitforge.cli import build_parser, main


def test_the_robot_defaults_to_the_mujoco_nao_and_lists_parse():
    args = build_parser(["push-test"]).parse_args(["push-test", "--out", "x", "--impulses", "1.5,3",
                                                   "--push-window", "1,2.5"])
    assert args.robot == "nao" and args.impulses == [1.5, 3.0] and args.push_window == (1.0, 2.5)


@pytest.mark.parametrize("argv, message", [
    (["--impulses", "1,two"], "expected comma-separated impulses in N·s, got '1,two'"),
    (["--push-window", "2"], "expected START,END in s, got '2'"),
    (["--trials", "0"], "trials must be a whole number >= 1, got 0"),
    (["--render", "push.avi"], "--render 'push.avi': the video must end in .gif or .mp4"),
    (["--render-push", "180,3"], "expected DEG,NS,T (direction °, impulse N·s, push time s), got '180,3'"),
    (["--render-push", "180,3,2.2"], "--render-push needs --render FILE"),
    (["--render", "v.gif", "--render-push", "180,3,9"], "T within the push window 2-4 s, got 180,3,9"),
    (["--render", "v.gif", "--fps", "0"], "the video's frame rate must be > 0, got 0.0"),
])
def test_bad_values_are_one_line_errors(tmp_path, capsys, argv, message):
    try:
        status = main(["push-test", "--out", str(tmp_path / "o"), "--no-plots", *argv])
    except SystemExit as exc:  # argparse's own errors exit at once
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_a_tiny_push_test_writes_its_summary_and_gait(tmp_path, capsys):
    out = tmp_path / "push"
    argv = ["push-test", "--directions", "1", "--impulses", "0.5", "--trials", "1", "--push-window", "0.8,0.9",
            "--survive", "1", "--no-plots", "--out", str(out)]
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["command"] == "push-test" and summary["robot"] == "nao"
    assert set(summary["files"]) == {"gait.json", "summary.json"} and list(summary["survived_impulse_ns"]) == ["0"]
    assert "largest impulse survived" in capsys.readouterr().out


def test_render_writes_a_video_of_the_first_trial_that_fell(tmp_path, capsys):
    out = tmp_path / "push"
    argv = ["push-test", "--directions", "2", "--impulses", "8", "--trials", "1", "--push-window", "0.8,0.9",
            "--survive", "0.5", "--no-plots", "--fps", "10", "--out", str(out), "--render", str(out / "fell.gif")]
    status = main(argv)
    if status != 0 and "cannot render offscreen" in capsys.readouterr().err:
        pytest.skip("no offscreen OpenGL here")
    assert status == 0
    summary = json.loads((out / "summary.json").read_text())
    fell = next(t for t in summary["trial_log"] if not t["survived"])
    shown = summary["render"]
    assert (shown["direction_deg"], shown["impulse_ns"], shown["push_t"]) == (fell["direction_deg"], 8.0,
                                                                            fell["push_t"])  # fmt: skip
    assert shown["survived"] is False and shown["fall_t"] == fell["fall_t"]  # played again, the same trial
    assert "fell.gif" in summary["files"] and (out / "fell.gif").stat().st_size > 1000
