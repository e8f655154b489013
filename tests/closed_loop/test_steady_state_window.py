"""step_metrics' steady-state error is the mean |y - y1| over the last tenth of the time after
the step, on a coarse grid where one sample more or less changes it."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import closed_loop as cl


def test_the_mean_error_over_the_last_tenth():
    t = np.arange(0.0, 101.0, 10.0)  # 0, 10, ..., 100 s; the last tenth after t = 0: t >= 90
    y = np.ones_like(t)
    y[8], y[9], y[10] = 5.0, 1.2, 1.0  # at 80, 90, 100 s
    m = cl.step_metrics(t, y, 0.0, 0.0, 1.0, 0.02)
    assert m["steady_state_error"] == pytest.approx(0.1)  # mean(0.2, 0.0): 80 s is outside
    # a later step: the window is a tenth of the time after it (t >= 96 with a step at 60 s)
    t2 = np.arange(0.0, 100.5, 1.0)
    y2 = np.where(t2 >= 96.0, 1.5, 1.0)
    assert cl.step_metrics(t2, y2, 60.0, 0.0, 1.0, 0.02)["steady_state_error"] == pytest.approx(0.5)
