"""The PID's transfer function against its formula evaluated pointwise, the measurement
low-pass t_y included; and a tuned loop's step metrics against the closed loop's step
response read off by hand (10-90 % rise, overshoot, the last exit from a 2 % band)."""

from __future__ import annotations

import control
import numpy as np
import pytest

from petrel_ctrl.control.pid import PIDGains
from petrel_ctrl.control.tuning import LoopTarget, pid_tf, tune_pid


@pytest.mark.parametrize("g", [PIDGains(kp=1.5, ki=0.2, kd=0.8, t_f=0.1, t_y=0.5),
                               PIDGains(kp=0.7, t_y=2.0), PIDGains(kp=2.0, ki=0.5)])
def test_the_pid_transfer_function_is_its_formula(g):
    C = pid_tf(g)
    for w in (0.01, 0.3, 1.0, 7.0):
        s = 1j * w
        want = (g.kp + g.ki / s + g.kd * s / (g.t_f * s + 1)) / (g.t_y * s + 1)
        assert complex(C(s)) == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("P, target, t_end", [
    (control.tf([1.0], [1.0, 0.1, 1.0]), LoopTarget(max_crossover=2.0, min_damping=0.4, derivative_filter=5.0), 200.0),
    # a 100 s lag crossing at 0.01 rad/s: a loop settling in minutes whose sample-delay
    # poles are fast (|p| ~ 20 /s), from which python-control's default step horizon
    # (2.3 s) never reaches the 10 % crossing
    (control.tf([1.0], [100.0, 1.0]), LoopTarget(max_crossover=0.01), 5000.0),
])
def test_a_tuned_loops_step_metrics_are_its_step_response_read_off(P, target, t_end):
    loop = tune_pid(P, target, h=0.5)
    T = control.feedback(loop.loop, 1)
    t = np.linspace(0.0, t_end, 200001)
    _, y = control.step_response(T, t)
    yf = float(y[-1])
    outside = np.flatnonzero(np.abs(y - yf) > 0.02 * abs(yf))
    settling = t[outside[-1] + 1]
    rise = t[np.argmax(y >= 0.9 * yf)] - t[np.argmax(y >= 0.1 * yf)]
    overshoot = 100.0 * (y.max() - yf) / yf
    assert loop.step["settling_time_s"] == pytest.approx(settling, rel=0.02)
    assert loop.step["rise_time_s"] == pytest.approx(rise, rel=0.02)
    assert loop.step["overshoot_pct"] == pytest.approx(overshoot, abs=0.5)
