"""A tuned loop whose closed-loop poles are all real has no least damping to report (None,
not an error): a PI on the integrator 1 / s at PM 80 deg, crossover 1 rad/s, closes to
s^2 + kp s + ki with kp^2 > 4 ki, two real poles."""

from __future__ import annotations

import json
import math

import control
import numpy as np
import pytest

from petrel_ctrl.control.tuning import LoopTarget, tune_pid


def test_an_overdamped_loop_summary_has_no_least_damping():
    loop = tune_pid(control.tf([1.0], [1.0, 0.0]), LoopTarget(structure="PI", crossover=1.0, phase_margin_deg=80.0))
    g = loop.gains
    # |C(j)| = 1 and arg C(j) = -10 deg: kp = cos 10 deg, ki = kp tan 10 deg
    assert g.kp == pytest.approx(math.cos(math.radians(10.0)), rel=1e-9)
    assert g.ki == pytest.approx(g.kp * math.tan(math.radians(10.0)), rel=1e-9)
    roots = np.roots([1.0, g.kp, g.ki])
    assert np.all(roots.imag == 0) and g.kp**2 > 4 * g.ki
    s = loop.summary()
    assert s["least_damping"] is None
    assert s["slowest_pole"] == pytest.approx(max(roots.real), rel=1e-9)
    json.dumps(s)  # the report writes it as JSON
