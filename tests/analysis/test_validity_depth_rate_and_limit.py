"""The linear-validity study on the glide's sink rate: the nonlinear depth rate (z down,
z_dot = -V sin gamma) agrees with the linear model's for a small ballast step, and the
validity limit between two amplitudes is the straight-line interpolation of their errors
at the threshold."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.analysis import linear_validity


@pytest.fixture(scope="module")
def dive(r1):
    return trim.trim_glide(r1, math.radians(-30), m0=0.5)


def test_a_small_ballast_step_moves_the_sink_rate_as_the_linear_model_does(dive):
    v = linear_validity(dive, "m0", ["depth_rate"], [0.02], duration=30.0)
    assert v.errors[0] < 0.05
    y_nl, y_lin = v.responses[0]
    # both move the sink rate the same way (the opposite sign of -V sin gamma would not)
    assert np.sign(y_nl[0, -1]) == np.sign(y_lin[0, -1]) != 0


def test_the_limit_interpolates_the_errors_at_the_threshold(dive):
    amps = [0.02, 0.1, -0.3]
    first = linear_validity(dive, "m0", ["depth_rate"], amps, duration=30.0)
    e = dict(zip(np.abs(first.amplitudes), first.errors))
    assert e[0.02] < e[0.1] < e[0.3]
    threshold = 0.5 * (e[0.02] + e[0.1])
    again = linear_validity(dive, "m0", ["depth_rate"], amps, duration=30.0, threshold=threshold)
    np.testing.assert_array_equal(again.errors, first.errors)
    assert again.limit == pytest.approx(float(np.interp(threshold, [e[0.02], e[0.1]], [0.02, 0.1])), rel=1e-12)
