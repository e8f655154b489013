"""A tuned loop's closed-loop bandwidth is the first frequency where |T| falls 3 dB below its
DC gain, found here on a dense grid independently of python-control."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from petrel_ctrl.control.tuning import LoopTarget, tune_pid


@pytest.mark.parametrize("G, target", [
    (control.tf([1.0], [1.0, 1.0]), LoopTarget(crossover=0.5, structure="PI", phase_margin_deg=60.0)),
    (control.tf([1.0], [1.0, 1.0, 0.0]), LoopTarget(crossover=0.5)),
])
def test_the_bandwidth_is_the_minus_3_db_frequency(G, target):
    t = tune_pid(G, target, h=0.0, name="known")
    L = t.loop
    w = np.geomspace(1e-4, 1e2, 400_001)
    T = np.abs(np.asarray((L / (1 + L))(1j * w)).reshape(-1))
    T0 = abs(complex((L / (1 + L))(1e-9j)))
    k = int(np.argmax(T < T0 * 10 ** (-3 / 20)))
    assert k > 0 and math.isfinite(t.bandwidth)
    assert t.bandwidth == pytest.approx(w[k], rel=1e-4)
