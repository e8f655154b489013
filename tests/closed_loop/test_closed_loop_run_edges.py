"""closed_loop.run at its edges: the duration it accepts (one sample up to MAX_DURATION
inclusive), the RK4 substeps per sample, the divergence report (time, state, commands), a
glide's references, and the empty saturation table of a controller that reports none."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from petrel_ctrl import autopilots, simulate
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.errors import DivergenceError, InputError
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import CONTROL_NAMES


class Held:
    """A stub controller: the trim's commands with fixed offsets."""

    name, mode = "held", "cruise"

    def __init__(self, offset):
        self.offset = np.asarray(offset, dtype=float)
        self.u0 = None

    def start(self, meas, refs, u0):
        self.u0 = np.asarray(u0, dtype=float).copy()

    def step(self, t, meas, refs):
        return self.u0 + self.offset

    @property
    def events(self):
        return {}


@pytest.fixture(scope="module")
def cruise():
    return load_scenario("cruise_depth_step")


@pytest.mark.parametrize("duration", [True, "60", None.__class__, 0.05, 1e6, math.nan])
def test_a_duration_that_is_not_a_number_in_range_is_refused(r1, cruise, duration):
    with pytest.raises(InputError, match=r"^duration = .* s: expected a number in \[0\.1 \(one sample\), 86400\] s$"):
        cl.run(r1, cruise, Held(np.zeros(6)), duration=duration)


@pytest.mark.parametrize("dt, substeps", [(0.1, 4), (0.05, 2), (0.025, 1), (0.11, 5), (0.2, 8)])
def test_each_sample_is_integrated_in_rk4_steps_of_at_most_25_ms(r1, cruise, monkeypatch, dt, substeps):
    seen = []
    zoh = simulate.zoh_step

    def spy(vehicle, h, **kw):
        seen.append((h, kw["substeps"]))
        return zoh(vehicle, h, **kw)

    # the closed loop, the mission runner and measure_response all integrate through
    # simulate.flight_step, which calls zoh_step with the one step limit
    monkeypatch.setattr(simulate, "zoh_step", spy)
    sc = dataclasses.replace(cruise, dt=dt)
    cl.run(r1, sc, Held(np.zeros(6)), duration=4 * dt)
    assert seen == [(dt, substeps)]


def test_a_divergence_reports_when_where_and_what_was_commanded(r1, cruise):
    # hold the trim but with the elevator 0.3 rad off: the vehicle leaves the guard's
    # depth band, 0.5 m either side of the start
    offset = np.zeros(6)
    offset[CONTROL_NAMES.index("delta_h")] = 0.3
    guard = cl.Guard(depth_min=cruise.initial_depth - 0.5, depth_max=cruise.initial_depth + 0.5)
    with pytest.raises(DivergenceError) as err:
        cl.run(r1, cruise, Held(offset), duration=60.0, guard=guard)
    e = err.value
    assert 0.0 < e.t < 60.0 and "depth" in e.why
    msg = str(e)
    assert f"at t = {e.t:.2f} s in {cruise.name} (held)" in msg
    # the commands it held: the trim's, with the elevator offset
    tp = cl.initial_trim(r1, cruise)
    cmds = dict(re.findall(r"(\w+)=(-?[0-9.e+-]+)", msg.split("commands ")[1]))
    assert set(cmds) == set(CONTROL_NAMES)
    assert float(cmds["delta_h"]) == pytest.approx(tp.u_named["delta_h"] + 0.3, abs=1e-3)
    assert float(cmds["n"]) == pytest.approx(tp.u_named["n"], rel=1e-3)
    state = dict(re.findall(r"(\w+)=(-?[0-9.e+-]+)", msg.split("state ")[1].split(" [SI")[0]))
    assert abs(float(state["z"]) - cruise.initial_depth) > 0.5


def test_a_glide_run_holds_the_scenario_heading_and_no_depth_or_speed_reference(r1):
    sc = load_scenario("glide_sawtooth")
    res = cl.run(r1, sc, autopilots.pid_autopilot(r1, sc), duration=5.0)
    np.testing.assert_array_equal(res.refs["heading"], math.radians(sc.glide.heading_deg))
    assert np.all(np.isnan(res.refs["depth"])) and np.all(np.isnan(res.refs["speed"]))


def test_max_duration_itself_is_accepted(r1, monkeypatch):
    sc = load_scenario("cruise_depth_step")
    # a short ceiling, so that running up to it is quick; run() reads it when called
    monkeypatch.setattr(cl, "MAX_DURATION", 5 * sc.dt)
    res = cl.run(r1, sc, Held(0.0), duration=5 * sc.dt)
    assert res.t[-1] == pytest.approx(5 * sc.dt)
    with pytest.raises(InputError, match=r"expected a number in \[0\.1 \(one sample\), 0\.5\] s$"):
        cl.run(r1, sc, Held(0.0), duration=5 * sc.dt * (1 + 1e-12))


def test_the_saturation_times_are_empty_without_saturation_events(r1):
    res = cl.run(r1, load_scenario("cruise_depth_step"), Held(0.0), duration=1.0)
    assert res.metrics["saturation_time_s"] == {}
