"""The linear model's validity (analysis.validity): its bookkeeping, the domain exit, the
amplitudes it takes, the glide's depth rate and limits, and its figure."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from petrel_ctrl import plotting, trim
from petrel_ctrl.analysis import linear_validity
from petrel_ctrl.analysis.validity import Validity
from petrel_ctrl.errors import InputError
from petrel_ctrl.signals import CONTROL_NAMES


# --- test_validity_bookkeeping ----------------------------------------------------
# linear_validity's numbers from its own time histories: the error measure as documented,
# the linear prediction proportional to the step, a step past Table 3 skipped, and the
# amplitude limit interpolated between the last step below the threshold and the first above.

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


# --- test_validity_domain_exit_and_arguments --------------------------------------
# A step that drives the vehicle out of the model's domain (pitch past 85 deg) is past the
# validity threshold, not left out of the limit; and linear_validity's arguments are checked
# with an error that names the argument, its value and what was expected.

@pytest.fixture(scope="module")
def dive(r1):
    return trim.trim_glide(r1, path_angle=math.radians(-30.0), m0=0.5)


@pytest.fixture(scope="module")
def exit_step(dive):
    """An lp step to 99 % of the room below the dive trim: the nose pitches past 85 deg."""
    lo, _ = dive.vehicle.limits.bounds("lp")
    return 0.99 * (lo - dive.u[CONTROL_NAMES.index("lp")])


def test_a_step_out_of_the_domain_bounds_the_limit_by_the_last_step_below(dive, exit_step):
    v = linear_validity(dive, "lp", ["theta"], [-0.01, -0.03, exit_step], duration=60.0)
    assert np.all(v.errors[:2] < v.threshold) and math.isinf(v.errors[2])
    assert v.responses[2] is None
    # the crossing lies somewhere between 0.03 and the exit step: the limit is the last
    # amplitude known to hold, not "never passes"
    assert v.limit == 0.03


def test_a_first_step_out_of_the_domain_is_itself_the_limit(dive, exit_step):
    v = linear_validity(dive, "lp", ["theta"], [exit_step], duration=60.0)
    assert math.isinf(v.errors[0]) and v.limit == abs(exit_step)


@pytest.mark.parametrize("kwargs, message", [
    (dict(inp="dh"), "input 'dh' is not an input of the model; expected one of "
                     "['m0', 'lp', 'gamma_r', 'n', 'delta_h', 'delta_v']"),
    (dict(outputs=["thet", "theta"]), "outputs ['thet'] are not outputs of the model"),
    (dict(outputs=[]), "outputs = []; expected a non-empty sequence of output names"),
    (dict(outputs="theta"), "outputs = 'theta'; expected a non-empty sequence of output names"),
    (dict(amplitudes=[]), "amplitudes = []; expected a non-empty sequence of finite step sizes"),
    (dict(amplitudes=[0.1, math.nan]), "amplitudes = [0.1, nan]; expected a non-empty sequence"),
    (dict(amplitudes=[math.inf]), "amplitudes = [inf]; expected"),
    (dict(duration=-1.0), "duration = -1.0; expected a finite number > 0"),
    (dict(duration=math.inf), "duration = inf; expected a finite number > 0"),
    (dict(dt=0.0), "dt = 0.0; expected a finite number > 0"),
    (dict(dt=math.nan), "dt = nan; expected a finite number > 0"),
    (dict(threshold=-0.1), "threshold = -0.1; expected a finite number > 0"),
    (dict(threshold=0.0), "threshold = 0.0; expected a finite number > 0"),
    (dict(dt=2.0, duration=1.0), "dt = 2.0 s is longer than duration = 1.0 s; expected 0 < dt <= duration"),
])
def test_bad_arguments_are_named(r1, kwargs, message):
    tp = trim.trim_cruise(r1, speed=1.5)
    args = dict(inp="delta_h", outputs=["theta"], amplitudes=[0.05]) | kwargs
    with pytest.raises(InputError, match=re.escape("linear_validity: " + message)):
        linear_validity(tp, **args)


def test_dt_equal_to_the_duration_is_accepted(r1):
    tp = trim.trim_cruise(r1, speed=1.5)
    v = linear_validity(tp, "delta_h", ["theta"], [0.05], duration=1.0, dt=1.0)
    assert list(v.t) == [0.0, 1.0] and np.isfinite(v.errors[0])


# --- test_validity_amplitudes -----------------------------------------------------
# linear_validity takes amplitudes as numbers of any kind and reports them as floats.

def test_integer_amplitudes_give_the_float_answer(r1):
    tp = trim.trim_cruise(r1, 1.0)
    as_int = linear_validity(tp, "n", ["u"], [1, -2], duration=10.0)
    as_float = linear_validity(tp, "n", ["u"], [1.0, -2.0], duration=10.0)
    assert as_int.amplitudes.dtype == np.float64
    np.testing.assert_array_equal(as_int.amplitudes, [1.0, -2.0])
    np.testing.assert_array_equal(as_int.errors, as_float.errors)
    assert np.all(np.isfinite(as_int.errors)) and np.all(as_int.errors > 0)


# --- test_validity_depth_rate_and_limit -------------------------------------------
# The linear-validity study on the glide's sink rate: the nonlinear depth rate (z down,
# z_dot = -V sin gamma) agrees with the linear model's for a small ballast step, and the
# validity limit between two amplitudes is the straight-line interpolation of their errors
# at the threshold.

@pytest.fixture(scope="module")
def dive_validity_depth_rate_and_limit(r1):
    return trim.trim_glide(r1, math.radians(-30), m0=0.5)


def test_a_small_ballast_step_moves_the_sink_rate_as_the_linear_model_does(dive_validity_depth_rate_and_limit):
    v = linear_validity(dive_validity_depth_rate_and_limit, "m0", ["depth_rate"], [0.02], duration=30.0)
    assert v.errors[0] < 0.05
    y_nl, y_lin = v.responses[0]
    # both move the sink rate the same way (the opposite sign of -V sin gamma would not)
    assert np.sign(y_nl[0, -1]) == np.sign(y_lin[0, -1]) != 0


def test_the_limit_interpolates_the_errors_at_the_threshold(dive_validity_depth_rate_and_limit):
    amps = [0.02, 0.1, -0.3]
    first = linear_validity(dive_validity_depth_rate_and_limit, "m0", ["depth_rate"], amps, duration=30.0)
    e = dict(zip(np.abs(first.amplitudes), first.errors))
    assert e[0.02] < e[0.1] < e[0.3]
    threshold = 0.5 * (e[0.02] + e[0.1])
    again = linear_validity(dive_validity_depth_rate_and_limit, "m0", ["depth_rate"], amps, duration=30.0, threshold=threshold)
    np.testing.assert_array_equal(again.errors, first.errors)
    assert again.limit == pytest.approx(float(np.interp(threshold, [e[0.02], e[0.1]], [0.02, 0.1])), rel=1e-12)


# --- test_validity_figure ---------------------------------------------------------
# The validity figure: one row per input with steps to show, the error panel's threshold
# line at the analysis's threshold, its limit line, and the steps that left the model's
# domain marked at their amplitudes (they have no error to plot).

def _validity(inp, errors, limit, threshold=0.2):
    t = np.linspace(0.0, 10.0, 11)
    amps = np.array([0.01, 0.03, 0.1, 0.3])
    resp = (np.vstack([t, 2 * t]), np.vstack([1.1 * t, 2.1 * t]))
    responses = tuple(None if not math.isfinite(e) else resp for e in errors)
    return Validity(inp, ("theta", "z"), amps, np.array(errors, dtype=float), threshold, limit, 10.0, t, responses)


def test_the_error_panel_marks_the_threshold_limit_and_domain_exits():
    vals = [_validity("delta_h", [0.01, 0.05, 0.3, math.inf], 0.07),
            _validity("lp", [math.nan, math.nan, math.nan, math.nan], None)]  # every step skipped: no row
    fig = plotting.validity_steps("t", vals, {"delta_h": ("rad", 1.0), "lp": ("m", 1.0)})
    axes = fig.axes
    assert len(axes) == 3  # one row: lp had nothing to show
    err_ax = axes[2]
    lines = err_ax.get_lines()
    errors = [ln for ln in lines if ln.get_marker() == "o"]
    assert len(errors) == 1 and list(errors[0].get_xdata()) == [0.01, 0.03, 0.1]
    horizontal = [ln for ln in lines if list(ln.get_xdata()) == [0, 1]]
    assert [list(ln.get_ydata()) for ln in horizontal] == [[0.2, 0.2]]  # the threshold, not 0.1
    vertical = [ln for ln in lines if list(ln.get_ydata()) == [0, 1]]
    assert [list(ln.get_xdata()) for ln in vertical] == [[0.07, 0.07]]
    crosses = [ln for ln in lines if ln.get_marker() == "x"]
    assert len(crosses) == 1 and list(crosses[0].get_xdata()) == [0.3]
    assert crosses[0].get_label() == "left the model's domain"


def test_without_a_domain_exit_there_is_no_cross():
    fig = plotting.validity_steps("t", [_validity("delta_h", [0.01, 0.05, 0.3, 0.5], 0.07)],
                                  {"delta_h": ("rad", 1.0)})
    assert not [ln for ln in fig.axes[2].get_lines() if ln.get_marker() == "x"]
    assert fig.axes[2].get_legend() is None
