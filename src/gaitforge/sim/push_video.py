"""A push-test trial as a video: which trial to show, the checks made before the test runs, the replay.

``gaitforge push-test --render FILE [--render-push DEG,NS,T]``: the trial is played again with a
:class:`~gaitforge.sim.push_test.FrameRecorder` and rendered by :func:`~gaitforge.sim.render.render_video`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from gaitforge.errors import GaitforgeError
from gaitforge.sim.push_test import PUSH_DURATION, SURVIVE, WINDOW, FrameRecorder, PushTestResult, TrialRunner


def trial_to_render(result: PushTestResult, asked: tuple[float, float, float] | None) -> tuple[float, float, float]:
    """(direction °, impulse N·s, push time s) of the trial a video shows: ``asked``, else the first trial that
    fell (in the order run), else the last one run."""
    if asked is not None:
        return tuple(float(v) for v in asked)  # type: ignore[return-value]
    if not result.results:
        raise GaitforgeError("push-test --render: no trial was run")
    pick = next((r for r in result.results if not r.survived), result.results[-1])
    return pick.direction_deg, pick.impulse_ns, pick.push_t


def check_render(path: Any, push: tuple[float, float, float] | None, window: tuple[float, float],
                 fps: float) -> None:  # fmt: skip
    """A one-line error for a video that cannot be made (checked before the test runs, not after): a file that is
    no .gif or .mp4, an .mp4 without the video extra, a push (DEG,NS,T) with NS ≤ 0 or T outside the push window,
    a frame rate ≤ 0."""
    from gaitforge.sim.render import FORMATS, check_video_extra  # noqa: PLC0415

    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise GaitforgeError(f"--render {str(path)!r}: the video must end in .gif or .mp4")
    if suffix == ".mp4":
        check_video_extra()
    if push is not None:
        direction, impulse, push_t = push
        if not (math.isfinite(impulse) and impulse > 0 and window[0] <= push_t <= window[1]
                and math.isfinite(direction)):  # fmt: skip
            raise GaitforgeError(f"push-test --render-push: need DEG,NS,T with NS > 0 and T within the push window "
                                 f"{window[0]:g}-{window[1]:g} s, got {direction:g},{impulse:g},{push_t:g}")
    if not (math.isfinite(fps) and fps > 0):
        raise GaitforgeError(f"push-test: the video's frame rate must be > 0, got {fps}")


def render_trial(robot: Any, params: Any, pattern: str, stabiliser: str, push: tuple[float, float, float],
                 path: Any, *, fps: float = 25.0, window: tuple[float, float] = WINDOW, survive: float = SURVIVE,
                 push_duration: float = PUSH_DURATION, handover: str = "deepest") -> dict[str, Any]:  # fmt: skip
    """One trial (``push``: direction °, impulse N·s, push time s) played again and written as a video to ``path``
    (.gif, or .mp4 with the video extra; :func:`~gaitforge.sim.render.render_video`), from the start to its
    fall or its end; what it showed: the push, ``survived``, ``fall_t`` and the OpenGL back end."""
    from gaitforge.sim.model import build_mjcf  # noqa: PLC0415
    from gaitforge.sim.render import render_video  # noqa: PLC0415

    check_render(path, push, window, fps)
    direction, impulse, push_t = push
    runner = TrialRunner(robot, params, pattern, stabiliser, window=window, survive=survive,
                         push_duration=push_duration, handover=handover)
    every = max(1, int(round(1.0 / (fps * runner.sim.control_dt))))
    recorder = FrameRecorder(every)
    trial = runner.run(direction, impulse, -1, push_t, recorder=recorder)
    gl = render_video(build_mjcf(robot), recorder.frames, every * runner.sim.control_dt, path)
    return {"file": str(path), "direction_deg": direction, "impulse_ns": impulse, "push_t": push_t,
            "survived": trial.survived, "fall_t": trial.fall_t, "gl": gl}
