"""``gaitforge push-test``: the largest push a walk survives, per direction (MuJoCo).

::

    gaitforge push-test --robot nao --pattern spline|preview|engine --stabiliser none|feedback|step \\
        --directions 8 --impulses 1,2,3,4,5,6 --trials 10 --seed 0 --out DIR [plan options] [--jobs J]

Writes ``DIR/summary.json`` (``survived_impulse_ns`` per direction in degrees — 0 = pushed
forwards, 90 = to the left — the largest impulse survived in ≥ 90 % of the trials; ``trials``,
``pattern``, ``stabiliser``, the unpushed walk's ``speed_mps`` and ``energy_j``, the planned
walk's minimum ZMP margin, the survival counts, every trial, the early stop, and ``capture_bound``: what the
pendulum of the same robot and gait could capture, :mod:`gaitforge.stability.capturability`),
``DIR/push.png`` (a polar plot of ``survived_impulse_ns``) and ``DIR/gait.json``; with ``--render FILE`` a video
of one trial played again (``--render-push DEG,NS,T``'s, else the first that fell; listed in the summary's
files when it lies in DIR), which ``summary.json``'s ``render`` describes. The method is in
:mod:`gaitforge.sim.push_test`. A tqdm bar at a terminal, quiet otherwise.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from gaitforge.errors import GaitforgeError
from gaitforge.jobs.options import add_plan_options, plan_inputs
from gaitforge.results import prepare_out_dir, write_summary


def _impulses(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated impulses in N·s, got {text!r}") from None


def _window(text: str) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START,END in s, got {text!r}") from None
    return lo, hi


def _push(text: str) -> tuple[float, float, float]:
    try:
        direction, impulse, t = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected DEG,NS,T (direction °, impulse N·s, push time s), got {text!r}") \
            from None
    return direction, impulse, t


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from gaitforge.sim.push_test import PATTERNS, STABILISERS  # noqa: PLC0415

    add_plan_options(parser, robot_default="nao")
    parser.add_argument("--pattern", choices=PATTERNS, default="spline",
                        help="hip pattern: spline (the thesis' splines, default), preview (ZMP preview control) or "
                        "engine (the walk engine: the splines online, its stabiliser on the sensors)")
    parser.add_argument("--handover", choices=("deepest", "monotone"), default="deepest",
                        help="preview pattern: the ZMP's double-support path, deepest (largest margin, default) or "
                             "monotone (forward and toward the new foot, the thesis' 4.5)")
    parser.add_argument("--stabiliser", choices=STABILISERS, default="none",
                        help="none (open loop, default), feedback (IMU feedback on ankles and hips) or step "
                        "(feedback + capture-point stepping: the swing moved in flight, quick steps, the swing "
                        "foot levelled; engine.step_adjust; it walks the engine, planning --pattern spline or preview)")
    parser.add_argument("--directions", type=int, default=8, metavar="N", help="push directions, evenly spaced (8)")
    parser.add_argument("--impulses", type=_impulses, default=[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], metavar="LIST",
                        help="impulses in N·s, comma-separated (default 1,2,3,4,5,6), each over --push-duration")
    parser.add_argument("--trials", type=int, default=10, metavar="N", help="trials per direction and impulse (10)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the push times (default 0)")
    parser.add_argument("--push-window", type=_window, default=(2.0, 4.0), metavar="START,END",
                        help="the push comes at a uniform random time in this window, s (default 2,4)")
    parser.add_argument("--survive", type=float, default=3.0, metavar="S",
                        help="survival: no fall until S s after the push (default 3)")
    parser.add_argument("--jobs", type=int, default=1, metavar="J", help="processes (default 1; same results)")
    parser.add_argument("--no-plots", action="store_true", help="skip push.png")
    parser.add_argument("--render", metavar="FILE",
                        help="also write a video (.gif, or .mp4 with imageio-ffmpeg) of one trial played again: "
                             "--render-push's, else the first trial that fell, else the last one run")
    parser.add_argument("--render-push", type=_push, metavar="DEG,NS,T",
                        help="the trial --render shows: pushed from DEG° with NS N·s at T s")
    parser.add_argument("--fps", type=float, default=25.0, metavar="HZ", help="video frame rate (default 25)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")


class _Bar:
    """A tqdm bar over trials, only at a terminal (and not under $CI)."""

    def __init__(self) -> None:
        self.bar = None
        isatty = getattr(sys.stderr, "isatty", None)
        self.enabled = bool(isatty and isatty() and not os.environ.get("CI"))

    def __call__(self, done: int, total: int, label: str) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm  # noqa: PLC0415

            self.bar = tqdm(total=total, unit="trial", desc="push-test", file=sys.stderr, dynamic_ncols=True)
        self.bar.n = done
        self.bar.set_postfix_str(label, refresh=False)
        self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run(args: argparse.Namespace) -> int:
    from gaitforge.plan import save_gait  # noqa: PLC0415
    from gaitforge.sim.push_test import plot_push, run_push_test  # noqa: PLC0415

    robot, params = plan_inputs(args)
    if args.render_push is not None and args.render is None:
        raise GaitforgeError("--render-push needs --render FILE (the video to write)")
    if args.render is not None:
        from gaitforge.sim.push_video import check_render  # noqa: PLC0415

        check_render(args.render, args.render_push, tuple(args.push_window), args.fps)
    out = prepare_out_dir(args.out)
    bar = _Bar()
    try:
        result = run_push_test(
            robot, params, pattern=args.pattern, stabiliser=args.stabiliser, directions=args.directions,
            impulses=args.impulses, trials=args.trials, seed=args.seed, window=tuple(args.push_window),
            survive=args.survive, jobs=args.jobs, handover=args.handover, progress=bar,
        )
    finally:
        bar.close()
    files = ["gait.json"]
    save_gait(Path(out, "gait.json"), robot, params)
    if not args.no_plots:
        plot_push(result, Path(out, "push.png"))
        files.append("push.png")
    extra = {}
    if args.render is not None:
        from gaitforge.sim.push_video import render_trial, trial_to_render  # noqa: PLC0415

        video = Path(args.render)
        extra["render"] = render_trial(
            robot, params, args.pattern, args.stabiliser, trial_to_render(result, args.render_push), video,
            fps=args.fps, window=tuple(args.push_window), survive=args.survive, handover=args.handover)
        if video.resolve().parent == Path(out).resolve():
            files.append(video.name)
    summary = write_summary(out, "push-test", robot.name, files, **result.summary(), **extra)
    print(f"push-test {robot.name}: pattern {args.pattern}, stabiliser {args.stabiliser}, {args.trials} trials")
    print("  largest impulse survived (N·s) by direction (deg): "
          + ", ".join(f"{d}: {j:g}" for d, j in summary["survived_impulse_ns"].items()))
    speed = summary["speed_mps"]
    print(f"  unpushed walk {speed:.3f} m/s, energy {summary['energy_j']:.1f} J; planned min ZMP margin "
          f"{1e3 * summary['planned_min_margin_m']:.1f} mm; {summary['wall_s']:.0f} s")
    if summary["baseline"]["falls"]:
        print(f"  note: the unpushed walk itself falls (at {summary['baseline']['fall_times_s']} s): "
              "trials that reach that time fail whatever the push")
    if not summary["survived_impulse_ns"]:
        raise GaitforgeError("push-test: no direction was tested")
    return 0
