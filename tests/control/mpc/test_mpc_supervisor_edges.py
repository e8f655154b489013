"""The MPC supervisor at its edges: the glide's switch at both ends of the depth band, and a
run of unsolved QPs longer than the last plan (shifted plan, then hold)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.control import mpc
from petrel_ctrl.control.interface import References
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import STATE_INDEX


@pytest.fixture(scope="module")
def glide(r1):
    sc = load_scenario("glide_sawtooth")
    return sc, cl.initial_trim(r1, sc)


def _meas_at(tp, z):
    x = np.r_[tp.x, tp.u].astype(float)
    x[STATE_INDEX["z"]] = z
    return cl.measure(x, dataclasses.replace(load_scenario("glide_sawtooth").noise, depth=0.0, pitch_deg=0.0,
                                             roll_deg=0.0, heading_deg=0.0, speed=0.0, rate_degps=0.0),
                      np.random.default_rng(0))


@pytest.mark.parametrize("phase, z, expected", [
    ("climb", 9.9, "dive"),     # above the top (10 m): dive again
    ("climb", 10.0, "dive"),    # at it
    ("climb", 10.1, "climb"),
    ("dive", 100.0, "climb"),   # at the bottom (100 m)
    ("dive", 99.9, "dive"),
    ("dive", 9.0, "dive"),      # a dive above the top goes on diving
    ("climb", 101.0, "climb"),  # and a climb below the bottom climbing
])
def test_the_glide_switches_at_the_band_ends(r1, glide, phase, z, expected):
    sc, tp = glide
    a = autopilots.mpc_autopilot(r1, sc)
    refs = References(depth=math.nan, heading=math.radians(sc.glide.heading_deg), speed=math.nan)
    a.start(_meas_at(tp, 50.0), refs, np.asarray(tp.u, dtype=float))
    a.phase = phase
    u = a.step(0.0, _meas_at(tp, z), refs)
    assert a.phase == expected
    assert len(a.switches) == (phase != expected)
    if phase != expected:
        assert a.switches[-1] == {"t": 0.0, "depth": pytest.approx(z), "to": expected}
    assert np.all(np.isfinite(u))


def test_unsolved_qps_past_the_plan_shift_it_then_hold(r1):
    sc = load_scenario("cruise_depth_step")
    a = autopilots.mpc_autopilot(r1, sc)
    M = a.mpcs["cruise"]
    N = M.N
    solve, calls, applied = M.solve, [0], []

    def first_only(*args):
        calls[0] += 1
        if calls[0] == 1:
            return solve(*args)
        return mpc.SolveResult(mpc.status_of("maximum iterations reached"), None, 4000, 0.0, "osqp",
                               "maximum iterations reached")

    M.solve = first_only
    step = a.step

    def record(t, meas, refs):
        u = step(t, meas, refs)
        applied.append(u.copy())
        return u

    a.step = record
    # one solved step, then N + 2 unsolved: the plan's N - 1 later inputs, then 3 holds
    res = cl.run(r1, sc, a, duration=(N + 3) * sc.dt - sc.dt / 2)
    e = a.events
    assert calls[0] == N + 3
    assert e["not_solved"] == N + 2 and e["fallback_shifted"] == N - 1 and e["fallback_hold"] == 3
    # a hold repeats the last applied command
    np.testing.assert_array_equal(applied[-1], applied[-2])
    np.testing.assert_array_equal(applied[-2], applied[-3])
    assert np.all(np.isfinite(res.u)) and res.metrics["max_limit_violation"] == 0.0
