"""The top view of a walk (viz/top_view.py): soles turned by their yaw, one patch per footprint."""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.patches import Polygon

from gaitforge.robot import load_robot
from gaitforge.viz import save_png, sole_outline, top_view_figure

FOOT = load_robot("nao-thesis").leg_geometry().foot


def test_an_unturned_sole_spans_heel_to_toe_and_lies_outwards():
    left = sole_outline(FOOT, 0.1, 0.05, 0.0, "L")
    right = sole_outline(FOOT, 0.1, -0.05, 0.0, "R")
    assert left[:, 0].min() == pytest.approx(0.1 - FOOT.heel) and left[:, 0].max() == pytest.approx(0.1 + FOOT.toe)
    assert np.ptp(left[:, 1]) == pytest.approx(FOOT.width)
    assert left[:, 1].mean() == pytest.approx(0.05 + FOOT.lateral_offset)
    assert right[:, 1].mean() == pytest.approx(-0.05 - FOOT.lateral_offset)


def test_a_sole_turns_about_its_ankle():
    turned = sole_outline(FOOT, 0.2, 0.1, math.pi / 2, "L")
    plain = sole_outline(FOOT, 0.0, 0.0, 0.0, "L")
    # a quarter turn left: forward becomes +y, outwards (+y) becomes −x
    assert turned[:, 1].max() == pytest.approx(0.1 + FOOT.toe)
    assert turned[:, 1].min() == pytest.approx(0.1 - FOOT.heel)
    assert turned[:, 0].mean() == pytest.approx(0.2 - FOOT.lateral_offset)
    assert np.linalg.norm(turned - turned.mean(axis=0), axis=1) == pytest.approx(
        np.linalg.norm(plain - plain.mean(axis=0), axis=1))  # a rotation keeps the shape


def test_the_figure_draws_every_footprint_and_saves(tmp_path):
    t = np.arange(0.0, 4.0, 0.02)
    yaw = 0.2 * t
    hip = np.column_stack([np.cos(yaw), np.sin(yaw), np.full(t.size, 0.24)])
    prints = [("L" if k % 2 else "R", math.cos(0.2 * k), math.sin(0.2 * k), 0.2 * k) for k in range(8)]
    fig = top_view_figure(t, hip, yaw, prints, FOOT, title="a test")
    ax = fig.axes[0]
    assert sum(isinstance(p, Polygon) for p in ax.patches) == len(prints)
    assert ax.get_title() == "a test"
    path = save_png(fig, tmp_path / "top.png")
    assert path.read_bytes()[:4] == b"\x89PNG"
