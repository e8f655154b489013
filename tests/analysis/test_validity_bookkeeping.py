"""linear_validity's numbers from its own time histories: the error measure as documented,
the linear prediction proportional to the step, a step past Table 3 skipped, and the
amplitude limit interpolated between the last step below the threshold and the first above."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.analysis import linear_validity


@pytest.fixture(scope="module")
def cruise_validity(r1):
    tp = trim.trim_cruise(r1, n=13.3)
    # the elevator limit is +-0.785 rad (Table 3): from the trim (0 rad) a -0.8 step leaves it
    amps = [0.3, -0.02, 0.005, -0.8, 0.15]
    return tp, linear_validity(tp, "delta_h", ["theta", "z", "depth_rate"], amps, duration=40.0, dt=0.5)


def test_the_error_is_the_documented_scaled_norm_ratio(cruise_validity):
    _, v = cruise_validity
    assert v.duration == 40.0 and v.t[0] == 0.0 and v.t[-1] == pytest.approx(40.0)
    np.testing.assert_allclose(np.diff(v.t), 0.5)
    for a, e, r in zip(v.amplitudes, v.errors, v.responses):
        if r is None:
            continue
        y_nl, y_lin = r
        assert y_nl.shape == y_lin.shape == (3, len(v.t))
        np.testing.assert_array_equal(y_nl[:, 0], 0.0)        # deviations from the trim
        s = np.max(np.abs(y_nl), axis=1, keepdims=True)
        ref = np.max(np.linalg.norm((y_nl - y_lin) / s, axis=0)) / np.max(np.linalg.norm(y_nl / s, axis=0))
        assert e == pytest.approx(ref, rel=1e-12)


def test_the_linear_prediction_is_proportional_to_the_step(cruise_validity):
    _, v = cruise_validity
    unit = [r[1] / a for a, r in zip(v.amplitudes, v.responses) if r is not None]
    for u in unit[1:]:
        np.testing.assert_allclose(u, unit[0], rtol=1e-12, atol=1e-15)


def test_a_step_past_the_limits_is_skipped(cruise_validity, r1):
    tp, v = cruise_validity
    lo, hi = r1.limits.bounds("delta_h")
    k = list(v.amplitudes).index(-0.8)
    assert tp.u_named["delta_h"] - 0.8 < lo
    assert math.isnan(v.errors[k]) and v.responses[k] is None
    assert all(r is not None for j, r in enumerate(v.responses) if j != k)


def test_the_depth_rate_channel_is_the_sink_rate(cruise_validity):
    _, v = cruise_validity
    # z and depth_rate: the nonlinear depth deviation is the integral of its rate
    for r in v.responses:
        if r is None:
            continue
        y_nl = r[0]
        z_from_rate = np.concatenate([[0.0], np.cumsum(0.5 * (y_nl[2, 1:] + y_nl[2, :-1]) * 0.5)])
        assert np.max(np.abs(z_from_rate - y_nl[1])) < 0.02 * max(np.max(np.abs(y_nl[1])), 1e-3)


def test_the_limit_is_interpolated_between_the_neighbouring_steps(cruise_validity):
    _, v = cruise_validity
    ok = np.isfinite(v.errors)
    a, e = np.abs(v.amplitudes[ok]), v.errors[ok]
    o = np.argsort(a)
    a, e = a[o], e[o]
    assert np.all(np.diff(e) > 0)
    above = np.nonzero(e > v.threshold)[0]
    assert len(above) and above[0] > 0
    k = above[0]
    expect = a[k - 1] + (v.threshold - e[k - 1]) * (a[k] - a[k - 1]) / (e[k] - e[k - 1])
    assert v.limit == pytest.approx(expect, rel=1e-12)
    assert a[k - 1] < v.limit <= a[k]


def test_no_step_above_the_threshold_gives_no_limit_and_the_first_gives_its_own(r1):
    tp = trim.trim_cruise(r1, n=13.3)
    small = linear_validity(tp, "delta_h", ["theta"], [0.002, 0.004], duration=20.0)
    assert np.all(small.errors < small.threshold) and small.limit is None
    # a threshold below every error: the smallest amplitude is the limit
    tight = linear_validity(tp, "delta_h", ["theta"], [0.004, 0.002], duration=20.0, threshold=1e-9)
    assert np.all(tight.errors > 1e-9) and tight.limit == 0.002
