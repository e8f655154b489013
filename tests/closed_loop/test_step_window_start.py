"""The step metrics' window starts at the step's own sample: a response still at y0 there
and at y1 from the next sample on settles in one sample."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import closed_loop as cl


@pytest.mark.parametrize("dt", [0.1, 0.5])
def test_a_one_sample_delay_settles_in_one_sample(dt):
    t = np.arange(0.0, 50.0, dt)
    t_step = t[40]
    y = np.where(t > t_step, 3.0, 1.0)  # y0 = 1 at the step's sample, y1 = 3 after
    m = cl.step_metrics(t, y, t_step, 1.0, 3.0, 0.02)
    assert m["settling_time_s"] == pytest.approx(dt, abs=1e-12)
    assert m["rise_time_s"] == 0.0 and m["overshoot_pct"] == 0.0


def test_a_response_already_there_at_the_step_settles_at_once():
    t = np.arange(0.0, 50.0, 0.1)
    y = np.where(t >= t[40], 3.0, 1.0)
    assert cl.step_metrics(t, y, t[40], 1.0, 3.0, 0.02)["settling_time_s"] == 0.0
