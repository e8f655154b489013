"""Small control helpers against hand computations: the back-calculation time constant, the
dominant damping below the Nyquist frequency, gain-schedule interpolation, a tuned loop's
sensitivity peak."""

from __future__ import annotations

import math
from types import SimpleNamespace

import control
import numpy as np
import pytest

from petrel_ctrl.control.autopilot.cruise import GainSchedule
from petrel_ctrl.control.pid import PID, PIDGains, PIDLimits
from petrel_ctrl.control.tuning import LoopTarget, tune_pid
from petrel_ctrl.control.tuning.loop import dominant_damping
from petrel_ctrl.signals import CONTROL_NAMES


@pytest.mark.parametrize("gains, h, t_t", [
    (PIDGains(kp=2.0, ki=0.5, kd=8.0), 0.1, math.sqrt(4.0 * 4.0)),   # PID: sqrt(Ti Td), Ti = 4, Td = 4
    (PIDGains(kp=2.0, ki=0.5), 0.1, 0.3 * 4.0),                      # PI: 0.3 Ti
    (PIDGains(kp=-2.0, ki=-0.5, kd=-1.0), 0.1, math.sqrt(4.0 * 0.5)),  # signs do not matter
    (PIDGains(kp=0.0, ki=0.25), 0.1, 0.3 * 4.0),                     # I only: Ti = 1 / |ki|
    (PIDGains(kp=2.0, ki=0.5), 1.0, 2.0),                            # never below 2 h
    (PIDGains(kp=2.0), 0.1, math.inf),                               # no integral, nothing to wind up
])
def test_the_back_calculation_time_constant(gains, h, t_t):
    assert PID(gains, PIDLimits(), h).t_t == pytest.approx(t_t)


def test_a_given_back_calculation_time_constant_is_kept():
    assert PID(PIDGains(kp=2.0, ki=0.5), PIDLimits(t_t=7.0), 0.1).t_t == 7.0


def test_dominant_damping_looks_below_the_nyquist_frequency_only():
    p = np.array([-1 + 1j, -1 - 1j, -0.1 + 2j, -0.1 - 2j, -0.01 + 40j, -5.0])
    zeta_slow = 1 / math.sqrt(2)
    zeta_mid = 0.1 / abs(-0.1 + 2j)
    zeta_fast = 0.01 / abs(-0.01 + 40j)
    assert dominant_damping(p, 0.0) == pytest.approx(zeta_fast)
    # h = 0.1 s: pi / h = 31.4 rad/s, the 40 rad/s pair is not a mode the loop can show
    assert dominant_damping(p, 0.1) == pytest.approx(zeta_mid)
    assert dominant_damping(p[[0, 1]], 0.1) == pytest.approx(zeta_slow)
    assert dominant_damping(np.array([-1.0, -3.0]), 0.1) == 1.0
    assert dominant_damping(np.array([]), 0.0) == 1.0


def _design(kp, ki, u):
    loop = SimpleNamespace(gains=PIDGains(kp=kp, ki=ki, kd=0.1 * kp, t_f=0.2, b=0.7))
    return SimpleNamespace(loops={"depth": loop}, trim=SimpleNamespace(u=np.asarray(u, dtype=float)))


def test_gain_schedule_interpolates_linearly_and_holds_its_ends():
    d1 = _design(1.0, 0.1, [0, 0, 0, 8.0, -0.02, 0])
    d2 = _design(3.0, 0.5, [0, 0, 0, 16.0, 0.06, 0])
    s = GainSchedule(np.array([1.0, 2.0]), (d1, d2))
    g = s.gains_at("depth", 1.25)
    assert (g.kp, g.ki, g.kd, g.t_f, g.b) == pytest.approx((1.5, 0.2, 0.15, 0.2, 0.7))
    assert s.gains_at("depth", 0.3).kp == 1.0 and s.gains_at("depth", 9.0).kp == 3.0
    ff = s.feedforward_at(1.5)
    assert list(ff) == list(CONTROL_NAMES)
    assert ff["n"] == pytest.approx(12.0) and ff["delta_h"] == pytest.approx(0.02)
    assert s.feedforward_at(0.0)["n"] == 8.0 and s.feedforward_at(5.0)["n"] == 16.0


@pytest.mark.parametrize("h", [0.0, 0.2])
def test_a_tuned_loops_sensitivity_peak_is_max_one_over_one_plus_l(h):
    G = control.tf([1.0], [1.0, 1.0, 0.0])
    t = tune_pid(G, LoopTarget(crossover=0.5), h=h, name="double")
    w = np.geomspace(1e-5, math.pi / h if h else 1e3, 200_000)
    L = np.asarray(t.loop(1j * w)).reshape(-1)
    ms = np.max(np.abs(1 / (1 + L)))
    assert t.sensitivity_peak == pytest.approx(ms, rel=2e-3)
    assert t.sensitivity_peak > 1.0
