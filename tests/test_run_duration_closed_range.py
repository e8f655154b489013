"""closed_loop.run accepts a duration anywhere in its closed range, one sample up to
MAX_DURATION inclusive; a heading step at the first sample itself is measured; and a
controller that reports no saturation leaves an empty table of saturation times."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import closed_loop as cl
from petrel_ctrl.errors import InputError
from petrel_ctrl.scenario import load_scenario


class Held:
    """A stub controller: the trim's commands, and no events."""

    name, mode = "held", "cruise"

    def start(self, meas, refs, u0):
        self.u0 = np.asarray(u0, dtype=float).copy()

    def step(self, t, meas, refs):
        return self.u0

    @property
    def events(self):
        return {}


def test_max_duration_itself_is_accepted(r1, monkeypatch):
    sc = load_scenario("cruise_depth_step")
    # a short ceiling, so that running up to it is quick; run() reads it when called
    monkeypatch.setattr(cl, "MAX_DURATION", 5 * sc.dt)
    res = cl.run(r1, sc, Held(), duration=5 * sc.dt)
    assert res.t[-1] == pytest.approx(5 * sc.dt)
    with pytest.raises(InputError, match=r"expected a number in \[0\.1 \(one sample\), 0\.5\] s$"):
        cl.run(r1, sc, Held(), duration=5 * sc.dt * (1 + 1e-12))


def test_a_heading_step_at_the_first_sample_is_measured():
    t = np.linspace(0.0, 20.0, 201)
    psi = 90.0 * np.minimum(t / 5.0, 1.0)  # a 0 -> 90 deg ramp over 5 s from t = 0
    m = cl.heading_step_metrics(t, psi, 0.0, 0.0, 90.0, band=0.02)
    assert m["rise_time_s"] == pytest.approx(4.0)  # 10 % at 0.5 s, 90 % at 4.5 s
    assert m["overshoot_pct"] == 0.0 and m["steady_state_error"] == 0.0
    with pytest.raises(InputError, match=r"t_step = -0\.1 s is outside the samples \[0, 20\] s"):
        cl.heading_step_metrics(t, psi, -0.1, 0.0, 90.0, band=0.02)


def test_the_saturation_times_are_empty_without_saturation_events(r1):
    res = cl.run(r1, load_scenario("cruise_depth_step"), Held(), duration=1.0)
    assert res.metrics["saturation_time_s"] == {}
