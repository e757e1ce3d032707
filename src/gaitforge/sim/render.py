"""Offscreen video of a simulation: the tracking camera, as a GIF (Pillow) or MP4 (imageio-ffmpeg).

MuJoCo picks its OpenGL back end (``MUJOCO_GL``) once, when it is first
imported, and a failed back end cannot be swapped in the same process. So
:func:`render_video` renders in a child process (``python -m
gaitforge.sim.render``), trying ``MUJOCO_GL`` as set, then ``egl`` (a GPU or
Mesa's EGL), then ``osmesa`` (software, Debian's ``libosmesa6``), and reports
which one worked.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from gaitforge.errors import GaitforgeError

BACKENDS = ("egl", "osmesa")
FORMATS = (".gif", ".mp4")


def check_video_extra() -> None:
    """An .mp4 needs the video extra; say so before rendering, not from the child process."""
    try:
        import imageio.v2  # noqa: F401, PLC0415 - the optional video extra, only for an .mp4
        import imageio_ffmpeg  # noqa: F401, PLC0415
    except ImportError:
        raise GaitforgeError(
            "an .mp4 needs imageio and imageio-ffmpeg (pip install 'gaitforge[video]'); use .gif"
        ) from None


def render_video(
    xml: str,
    frames: list[np.ndarray] | np.ndarray,
    frame_dt: float,
    path: str | Path,
    *,
    width: int = 480,
    height: int = 360,
    camera: str = "track",
) -> str:
    """Write the video of ``frames`` (qpos snapshots, ``frame_dt`` s apart) of the model ``xml``
    to ``path``; returns the OpenGL back end used. Raises :class:`GaitforgeError` if none works."""
    path = Path(path)
    if path.suffix.lower() not in FORMATS:
        raise GaitforgeError(f"render {str(path)!r}: the video must end in .gif or .mp4")
    if len(frames) == 0:
        raise GaitforgeError("render: no frames to render")
    if path.suffix.lower() == ".mp4":
        check_video_extra()
    if path.parent and not path.parent.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
    tried = []
    with tempfile.TemporaryDirectory() as tmp:
        model_file = Path(tmp, "model.xml")
        model_file.write_text(xml)
        frame_file = Path(tmp, "frames.npy")
        np.save(frame_file, np.asarray(frames, dtype=float))
        wanted = os.environ.get("MUJOCO_GL")
        for backend in ([wanted] if wanted else []) + [b for b in BACKENDS if b != wanted]:
            env = dict(os.environ, MUJOCO_GL=backend)
            if backend in ("egl", "osmesa"):
                env["PYOPENGL_PLATFORM"] = backend
            cmd = [sys.executable, "-m", "gaitforge.sim.render", str(model_file), str(frame_file), str(frame_dt),
                   str(path), str(width), str(height), camera]
            proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
            if proc.returncode == 0:
                return backend
            last = (proc.stderr.strip().splitlines() or ["failed"])[-1]
            tried.append(f"{backend}: {last}")
    raise GaitforgeError(
        "cannot render offscreen (tried " + "; ".join(tried) + "); install Debian's libosmesa6 or libegl1"
    )


def _render(model_file: str, frame_file: str, frame_dt: float, out: str, width: int, height: int, camera: str) -> None:
    import mujoco  # noqa: PLC0415

    model = mujoco.MjModel.from_xml_path(model_file)
    data = mujoco.MjData(model)
    frames = np.load(frame_file)
    images = []
    with mujoco.Renderer(model, height=height, width=width) as renderer:
        for qpos in frames:
            data.qpos[:] = qpos
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=camera)
            images.append(renderer.render().copy())
    if not np.asarray(images).any():
        raise SystemExit("the renderer returned black frames")
    out_path = Path(out)
    if out_path.suffix.lower() == ".gif":
        from PIL import Image  # noqa: PLC0415

        pictures = [Image.fromarray(img) for img in images]
        pictures[0].save(out_path, save_all=True, append_images=pictures[1:], duration=int(round(frame_dt * 1000)),
                         loop=0, optimize=False)
    else:
        try:
            import imageio.v2 as imageio  # noqa: PLC0415
        except ImportError as err:
            raise SystemExit(
                "an .mp4 needs imageio and imageio-ffmpeg (pip install 'gaitforge[video]'); use .gif"
            ) from err
        imageio.mimwrite(out_path, images, fps=1.0 / frame_dt, codec="libx264", quality=7)


if __name__ == "__main__":  # pragma: no cover - the child process
    args = sys.argv[1:]
    _render(args[0], args[1], float(args[2]), args[3], int(args[4]), int(args[5]), args[6])
