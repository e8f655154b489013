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
from petrel_ctrl.model import N_STATES
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import CONTROL_NAMES, STATE_INDEX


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


# --- test_closed_loop_in_a_current ------------------------------------------------
# A closed loop in a uniform horizontal current: the motion through the water is the same
# as in still water (the model's forces act on the water-relative velocity), and the track
# over the ground is shifted by the current's drift, c t.

def test_a_uniform_current_drifts_the_track_and_leaves_the_motion_through_the_water(r1):
    still = dataclasses.replace(load_scenario("cruise_depth_step"), duration=20.0)
    c, direction = 0.3, 30.0  # m/s, deg (towards, from north)
    flowing = dataclasses.replace(still, current=dataclasses.replace(
        still.current, speed_surface=c, speed_deep=c, direction_surface_deg=direction, direction_deep_deg=direction))
    a = cl.run(r1, still, autopilots.pid_autopilot(r1, still))
    b = cl.run(r1, flowing, autopilots.pid_autopilot(r1, flowing))
    i = STATE_INDEX
    body = [i[n] for n in ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "z")]
    np.testing.assert_allclose(b.x[:, body], a.x[:, body], atol=1e-9)
    drift_n, drift_e = c * math.cos(math.radians(direction)) * a.t, c * math.sin(math.radians(direction)) * a.t
    np.testing.assert_allclose(b.x[:, i["x"]] - a.x[:, i["x"]], drift_n, atol=1e-9)
    np.testing.assert_allclose(b.x[:, i["y"]] - a.x[:, i["y"]], drift_e, atol=1e-9)
    assert abs(drift_e[-1]) > 1.0  # the test sees a drift of metres


# --- test_measurement_noise_stream ------------------------------------------------
# The sensors' noise is the seeded standard-normal stream, seven draws a sample in the order
# depth, pitch, roll, heading, speed, pitch rate, yaw rate: a run's noise is reproducible from
# its seed alone.

def test_two_samples_take_draws_1_to_7_and_8_to_14():
    noise = load_scenario("cruise_depth_step").noise
    x = np.arange(1.0, N_STATES + 7.0) * 0.01
    rng = np.random.default_rng(42)
    first, second = cl.measure(x, noise, rng), cl.measure(x, noise, rng)
    e = np.random.default_rng(42).standard_normal(14)
    d = math.radians
    i = STATE_INDEX
    for m, k in ((first, 0), (second, 7)):
        assert m.z == pytest.approx(x[i["z"]] + noise.depth * e[k], abs=1e-15)
        assert m.theta == pytest.approx(x[i["theta"]] + d(noise.pitch_deg) * e[k + 1], abs=1e-15)
        assert m.phi == pytest.approx(x[i["phi"]] + d(noise.roll_deg) * e[k + 2], abs=1e-15)
        assert m.psi == pytest.approx(x[i["psi"]] + d(noise.heading_deg) * e[k + 3], abs=1e-15)
        assert m.u == pytest.approx(x[i["u"]] + noise.speed * e[k + 4], abs=1e-15)
        assert m.q == pytest.approx(x[i["q"]] + d(noise.rate_degps) * e[k + 5], abs=1e-15)
        assert m.r == pytest.approx(x[i["r"]] + d(noise.rate_degps) * e[k + 6], abs=1e-15)
        np.testing.assert_array_equal(m.act, x[N_STATES:])  # the encoders: exact


# --- test_pump_energy_near_the_surface --------------------------------------------
# The buoyancy pump's work is g z dm against the ambient pressure: it scales with the depth
# from the surface down (0.5 m deep costs half of 1 m), and pumping at or above the surface
# (z <= 0, NED) costs nothing.

def _run(sc, z_of_t, m0_of_t):
    t = np.arange(0.0, 20.0 + sc.dt / 2, sc.dt)
    x = np.zeros((len(t), 18))
    x[:, 0] = 0.5
    x[:, STATE_INDEX["z"]] = z_of_t(t)
    x[:, 12] = m0_of_t(t)
    return cl.ClosedLoopResult(t=t, x=x, u=np.zeros((len(t), 6)), scenario=sc.name, controller="synthetic",
                               refs={"depth": np.full(len(t), np.nan),
                                     "heading": np.full(len(t), math.radians(sc.glide.heading_deg)),
                                     "speed": np.full(len(t), np.nan)}, metrics={})


@pytest.mark.parametrize("depth, expected_per_kg", [(0.5, 0.5), (0.25, 0.25), (0.0, 0.0), (-0.3, 0.0)])
def test_pumping_a_kilogram_out_near_the_surface(r1, depth, expected_per_kg):
    sc = load_scenario("glide_sawtooth")
    res = _run(sc, lambda t: np.full(len(t), depth), lambda t: np.linspace(0.5, -0.5, len(t)))
    e = cl._metrics(r1, sc, res)["energy_buoyancy_J"]
    assert e == pytest.approx(r1.environment.g * expected_per_kg, rel=1e-9, abs=1e-12)


def test_the_work_follows_the_depth_where_each_step_is_pumped(r1):
    # 1 kg out while rising from 0.8 m to 0.2 m at a constant rate: g * mean depth of the steps
    sc = load_scenario("glide_sawtooth")
    res = _run(sc, lambda t: 0.8 - 0.6 * t / 20.0, lambda t: 0.5 - t / 20.0)
    z = res.x[:-1, STATE_INDEX["z"]]
    dm = -np.diff(res.x[:, 12])
    e = cl._metrics(r1, sc, res)["energy_buoyancy_J"]
    assert e == pytest.approx(r1.environment.g * float(np.sum(z * dm)), rel=1e-12)
    assert e == pytest.approx(r1.environment.g * 0.5, rel=0.02)
