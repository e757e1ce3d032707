"""A push-test trial as a video (sim.push_video): which trial, and the checks made before the test runs."""

from __future__ import annotations

import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.sim.push_test import PushTestResult, Trial
from gaitforge.sim.push_video import check_render, trial_to_render

WINDOW = (2.0, 4.0)


def _result(*survived: bool) -> PushTestResult:
    res = PushTestResult("nao", "engine", "step", [0.0, 180.0], [3.0], 1, 0, WINDOW, 3.0, 0.1)
    res.results = [Trial(90.0 * k, 3.0, 0, 2.0 + 0.1 * k, ok, None if ok else 3.0) for k, ok in enumerate(survived)]
    return res


def test_the_video_shows_the_asked_push_else_the_first_fall_else_the_last_trial():
    assert trial_to_render(_result(True, False, False), None) == (90.0, 3.0, 2.1)
    assert trial_to_render(_result(True, True), None) == (90.0, 3.0, 2.1)
    assert trial_to_render(_result(False), (45, 2, 3)) == (45.0, 2.0, 3.0)
    with pytest.raises(GaitforgeError, match="no trial was run"):
        trial_to_render(_result(), None)


@pytest.mark.parametrize(("path", "push", "fps", "message"), [
    ("walk.avi", None, 25.0, "--render 'walk.avi': the video must end in .gif or .mp4"),
    ("walk.gif", (180.0, 0.0, 2.5), 25.0, "need DEG,NS,T with NS > 0 and T within the push window 2-4 s, got 180,0"),
    ("walk.gif", (180.0, 3.0, 4.5), 25.0, "T within the push window 2-4 s, got 180,3,4.5"),
    ("walk.gif", None, -1.0, "the video's frame rate must be > 0, got -1.0"),
])  # fmt: skip
def test_a_video_that_cannot_be_made_is_named_before_the_test_runs(path, push, fps, message):
    with pytest.raises(GaitforgeError, match=message.replace("(", r"\(").replace(")", r"\)")) as info:
        check_render(path, push, WINDOW, fps)
    assert "\n" not in str(info.value)
    check_render("walk.gif", (180.0, 3.0, 2.2), WINDOW, 25.0)  # a good one passes
