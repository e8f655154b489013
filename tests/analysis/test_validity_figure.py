"""The validity figure: one row per input with steps to show, the error panel's threshold
line at the analysis's threshold, its limit line, and the steps that left the model's
domain marked at their amplitudes (they have no error to plot)."""

from __future__ import annotations

import math

import numpy as np

from petrel_ctrl import plotting
from petrel_ctrl.analysis.validity import Validity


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
