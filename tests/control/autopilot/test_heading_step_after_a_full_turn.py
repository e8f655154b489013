"""Heading-step metrics of a vehicle that has turned full circles before the step: the step
is measured from the integrated heading, on known-answer responses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import closed_loop as cl

T = np.arange(0.0, 200.0, 0.01)
T_STEP = 20.0


@pytest.mark.parametrize("turns", [1, 2, -1])
def test_second_order_overshoot_after_full_turns(turns):
    # psi = 360 turns + 10 deg, then a 30 deg step with an underdamped second-order response
    # (zeta 0.5, wn 0.5 rad/s): overshoot exp(-zeta pi / sqrt(1 - zeta^2)) = 16.30 %
    zeta, wn = 0.5, 0.5
    wd = wn * math.sqrt(1 - zeta**2)
    tau = np.clip(T - T_STEP, 0.0, None)
    y = 1 - np.exp(-zeta * wn * tau) * (np.cos(wd * tau) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * tau))
    psi = 360.0 * turns + 10.0 + 30.0 * y
    m = cl.heading_step_metrics(T, psi, T_STEP, 10.0, 40.0, 0.02)
    assert m["overshoot_pct"] == pytest.approx(100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)), abs=0.01)
    assert m["steady_state_error"] < 1e-6


def test_first_order_settling_after_a_full_turn():
    # a 30 deg first-order step (tau 5 s) from 370 deg: inside the 2 % band after tau ln 50
    tau = np.clip(T - T_STEP, 0.0, None)
    psi = 370.0 + 30.0 * (1 - np.exp(-tau / 5.0))
    m = cl.heading_step_metrics(T, psi, T_STEP, 10.0, 40.0, 0.02)
    assert m["settling_time_s"] == pytest.approx(5.0 * math.log(50.0), abs=0.011)
    assert m["rise_time_s"] == pytest.approx(5.0 * math.log(9.0), abs=0.011)
    assert m["overshoot_pct"] == 0.0
