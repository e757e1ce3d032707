"""The analytic test objectives: their optimum, and noise that depends on the seed alone."""

from __future__ import annotations

import numpy as np

from gaitforge.optimize.testfunctions import neg_sphere, noisy_neg_sphere


def test_the_sphere_is_maximal_at_the_origin():
    assert neg_sphere(np.zeros(3)) == 0.0
    assert neg_sphere(np.array([1.0, -2.0])) == -5.0
    assert neg_sphere(np.array([0.1, 0.1])) > neg_sphere(np.array([0.2, 0.0]))


def test_the_noise_is_small_and_the_same_for_the_same_seed():
    x = np.array([0.5, 0.5])
    a, b, c = noisy_neg_sphere(x, 7), noisy_neg_sphere(x, 7), noisy_neg_sphere(x, 8)
    assert a == b != c
    assert abs(a - neg_sphere(x)) < 0.05 and abs(c - neg_sphere(x)) < 0.05
