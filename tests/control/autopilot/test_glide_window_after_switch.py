"""The steady glide window after a depth-band switch: the 150 s from a switch are left out,
up to but not including the sample exactly 150 s after it.  A synthetic history (switch at
200 s, sample time 0.5 s) whose path angle is 30 deg on the window and 20 deg only at
t = 350 s: that one sample is in the window and is the whole error."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import closed_loop as cl
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import STATE_INDEX


def test_the_sample_150_s_after_a_switch_is_steady(r1):
    sc = load_scenario("glide_sawtooth")
    h = sc.dt
    t = np.arange(0.0, 500.0 + h / 2, h)
    assert 350.0 in t and 200.0 in t
    theta = np.full(len(t), -math.radians(30.0))
    after_switch = (t >= 200.0) & (t < 350.0)
    theta[(t <= 150.0) | after_switch] = -math.radians(40.0)  # left out: not counted
    theta[t == 350.0] = -math.radians(20.0)
    n = len(t)
    x = np.zeros((n, 18))
    x[:, 0] = 1.0  # u = 1 m/s, v = w = 0: the path angle is the pitch
    x[:, STATE_INDEX["theta"]] = theta
    x[:, STATE_INDEX["z"]] = 50.0
    x[:, STATE_INDEX["psi"]] = math.radians(sc.glide.heading_deg)
    x[:, 12] = 0.5
    res = cl.ClosedLoopResult(t=t, x=x, u=np.zeros((n, 6)), scenario=sc.name, controller="synthetic",
                              refs={"depth": np.full(n, np.nan),
                                    "heading": np.full(n, math.radians(sc.glide.heading_deg)),
                                    "speed": np.full(n, np.nan)},
                              metrics={}, events={"switches": [{"t": 200.0, "depth": 50.0, "to": "climb"}]})
    m = cl._metrics(r1, sc, res)
    n_steady = int(np.sum((t > 150.0) & ~after_switch))
    assert m["glide_angle_error_deg"] == pytest.approx(math.sqrt(10.0**2 / n_steady), rel=1e-9)
