"""The pictures: every file is written, PNGs have their figure's pixel size, the GIF is animated."""

import numpy as np
import pytest
from PIL import Image

import gaitforge as gf
from gaitforge.kinematics import joint_trajectory
from gaitforge.robot import load_robot
from gaitforge.viz import GIF_FILE, PLOT_FILES, PNG_FIGURES, periodic_cycle, write_plots
from gaitforge.viz.animate import frame_indices

#: Pixel sizes (width, height) of some figures: figure inches × 100 dpi, not cropped.
SIZES = {
    "fig3-04_foot_pitch.png": (900, 500),
    "fig3-07_ankle.png": (1000, 700),
    "joint_angles.png": (1100, 1100),
    "joint_speeds.png": (1100, 1100),
    "fig3-17_key_times.png": (1500, 400),
}


@pytest.fixture(scope="module")
def short_walk():
    robot = load_robot("nao-thesis")
    plan = gf.plan_walk(robot, gf.default_params(robot, steps=3))
    return plan, joint_trajectory(plan)


@pytest.mark.slow
def test_write_plots_writes_every_file(tmp_path, short_walk):
    plan, joints = short_walk
    written = write_plots(plan, joints, tmp_path)
    assert tuple(written) == PLOT_FILES
    for name in PNG_FIGURES:
        path = tmp_path / name
        assert path.stat().st_size > 10_000, name
        with Image.open(path) as image:
            assert image.format == "PNG"
            if name in SIZES:
                assert image.size == SIZES[name], name
            # not blank: many distinct colours
            assert len(image.convert("RGB").getcolors(1 << 20)) > 50, name
    with Image.open(tmp_path / GIF_FILE) as gif:
        assert gif.format == "GIF" and gif.size == (480, 400)
        assert gif.n_frames > 10
        assert gif.n_frames == len(frame_indices(len(joints), plan.params.dt, 10.0))


@pytest.mark.slow
def test_write_plots_without_the_gif(tmp_path, short_walk):
    plan, joints = short_walk
    written = write_plots(plan, joints, tmp_path, gif=False)
    assert GIF_FILE not in written and not (tmp_path / GIF_FILE).exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(PNG_FIGURES)


def test_periodic_cycle_is_a_middle_cycle_of_full_steps():
    robot = load_robot("nao-thesis")
    params = gf.default_params(robot, steps=10)
    plan = gf.plan_walk(robot, params)
    times, first = periodic_cycle(plan)
    steps = plan.footsteps
    assert steps[first].foot == "R"
    assert steps[first].travel == pytest.approx(2 * params.step_length)
    assert steps[first + 1].travel == pytest.approx(2 * params.step_length)
    np.testing.assert_allclose(np.diff(times) / params.period, [0.1, 0.2, 0.2, 0.1, 0.2, 0.2])
    # within the hip's periodic phase
    assert plan.hip_track.phases.join <= times[0] and times[-1] <= plan.hip_track.phases.leave


def test_frame_indices_cover_the_walk():
    index = frame_indices(733, 0.01, 10.0)
    assert index[0] == 0 and index[-1] == 732 and np.all(np.diff(index) <= 10)
