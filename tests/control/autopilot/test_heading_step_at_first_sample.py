"""heading_step_metrics on a step at the first sample itself: the ramp's rise is measured
from t = 0, and a step time before the samples is refused, naming the range."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import closed_loop as cl
from petrel_ctrl.errors import InputError


def test_a_heading_step_at_the_first_sample_is_measured():
    t = np.linspace(0.0, 20.0, 201)
    psi = 90.0 * np.minimum(t / 5.0, 1.0)  # a 0 -> 90 deg ramp over 5 s from t = 0
    m = cl.heading_step_metrics(t, psi, 0.0, 0.0, 90.0, band=0.02)
    assert m["rise_time_s"] == pytest.approx(4.0)  # 10 % at 0.5 s, 90 % at 4.5 s
    assert m["overshoot_pct"] == 0.0 and m["steady_state_error"] == 0.0
    with pytest.raises(InputError, match=r"t_step = -0\.1 s is outside the samples \[0, 20\] s"):
        cl.heading_step_metrics(t, psi, -0.1, 0.0, 90.0, band=0.02)
