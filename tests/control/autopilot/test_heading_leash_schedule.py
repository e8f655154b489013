"""The cruise MPC's heading leash scheduled on the estimated pitch ([mpc]
heading_leash_level_deg): known answers of the schedule, the option's validation, and the
closed loop it is for (a faster level turn) and against (a turn met in a steep dive)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.control.mpc.model import trim_value
from petrel_ctrl.errors import ScenarioError
from petrel_ctrl.scenario import bundled_scenario_text, load_scenario, loads_scenario

PITCH_BOUND_DEG = 30.0  # the cruise MPC's default soft pitch bound


def _with_level(sc, level_deg, leash_deg=None):
    o = dataclasses.replace(sc.mpc, heading_leash_level_deg=level_deg,
                            **({} if leash_deg is None else {"heading_leash_deg": leash_deg}))
    return dataclasses.replace(sc, mpc=o)


@pytest.fixture(scope="module")
def cruise_ap(r1):
    sc = _with_level(load_scenario("cruise_heading_step"), 20.0)
    return autopilots.mpc_autopilot(r1, sc)


@pytest.mark.parametrize("pitch_deg, leash_deg", [
    (0.0, 20.0), (5.0, 20.0), (-5.0, 20.0), (7.5, 16.25), (10.0, 12.5), (-10.0, 12.5), (15.0, 5.0),
    (25.0, 5.0), (-40.0, 5.0)])
def test_the_leash_follows_the_estimated_pitch(cruise_ap, pitch_deg, leash_deg):
    """20 deg up to |pitch| 5 deg, the 5 deg leash from 15 deg, linear between (the
    estimate is the trim's pitch plus the scaled deviation)."""
    m = cruise_ap.mpcs["cruise"].model
    j = m.states.index("theta")
    x_hat = np.zeros(len(m.states))
    x_hat[j] = (math.radians(pitch_deg) - trim_value(m.trim, "theta")) / m.s_x[j]
    assert math.degrees(cruise_ap._heading_leash(m, x_hat)) == pytest.approx(leash_deg, abs=1e-9)


def test_unset_the_leash_is_the_same_at_every_pitch(r1):
    ap = autopilots.mpc_autopilot(r1, load_scenario("cruise_heading_step"))
    assert ap.heading_leash_level is None
    m = ap.mpcs["cruise"].model
    j = m.states.index("theta")
    for pitch_deg in (0.0, 10.0, 30.0):
        x_hat = np.zeros(len(m.states))
        x_hat[j] = (math.radians(pitch_deg) - trim_value(m.trim, "theta")) / m.s_x[j]
        assert ap._heading_leash(m, x_hat) == pytest.approx(math.radians(5.0))


@pytest.mark.parametrize("value, ok", [(0.5, False), (1.0, True), (180.0, True), (181.0, False)])
def test_the_option_is_range_checked_by_name(value, ok):
    text = bundled_scenario_text("cruise_heading_step") + f"\n[mpc]\nheading_leash_level_deg = {value}\n"
    if ok:
        assert loads_scenario(text).mpc.heading_leash_level_deg == value
    else:
        with pytest.raises(ScenarioError, match=rf"mpc\.heading_leash_level_deg = {value} deg"):
            loads_scenario(text)


def _invariants(res, r1):
    assert np.all(np.isfinite(res.x)) and np.all(np.isfinite(res.u))
    assert res.metrics["max_limit_violation"] == 0.0 and res.events["not_solved"] == 0
    assert np.degrees(np.max(np.abs(res["theta"]))) <= PITCH_BOUND_DEG + 1.0


@pytest.mark.parametrize("plant", ["r1", "reading_b"])
def test_a_level_turn_is_flown_faster_with_the_level_leash(request, r1, plant):
    """cruise_heading_step's 90 deg turn at 1.5 m/s, the MPC designed on R1, flown on R1 and
    on reading B (the turn 2x apart): the 20 deg level leash at least halves the rise time
    of the 5 deg leash, within 10 % overshoot, the governor still binding, the bounds and
    rates held."""
    p = request.getfixturevalue(plant)
    sc = load_scenario("cruise_heading_step")
    slow = cl.run(p, sc, autopilots.mpc_autopilot(r1, sc))
    sc20 = _with_level(sc, 20.0)
    fast = cl.run(p, sc20, autopilots.mpc_autopilot(r1, sc20))
    for res in (slow, fast):
        _invariants(res, r1)
        assert res.events["heading_governed"] > 0
        assert abs(res.metrics["heading_final_error_deg"]) < 1.0
    hs, hf = slow.metrics["heading_step"], fast.metrics["heading_step"]
    assert hf["rise_time_s"] < 0.5 * hs["rise_time_s"]
    assert hf["overshoot_pct"] < 10.0 and hf["settling_time_s"] < hs["settling_time_s"]


@pytest.mark.slow
@pytest.mark.parametrize("case_id", ["0-00419-mpc", "0-00421-mpc", "0-00714-mpc"])
def test_a_turn_met_in_a_steep_dive_still_holds_the_pitch_bound(case_id):
    """The bundled robust_cruise campaign's (900 samples) three cases furthest past the soft
    pitch bound before the heading governor (a 41-47 m depth step, then a 66-90 deg heading
    step met in the 30 deg dive, on perturbed plants): with the 20 deg level leash the
    dive's pitch narrows it to the 5 deg leash, and the pitch stays within the bound plus
    1 deg, as with the 5 deg leash alone."""
    from petrel_ctrl import campaign as cp

    c = dataclasses.replace(cp.load_campaign("robust_cruise"), samples=900)
    case = next(x for x in cp.campaign_cases(c) if x.case_id == case_id)
    design, plant, sc = cp.case_setup(c, case)
    sc = _with_level(dataclasses.replace(sc, duration=150.0), 20.0)
    ap = autopilots.mpc_autopilot(design, sc)
    res = cl.run(plant, sc, ap)
    _invariants(res, design)
    assert res.events["heading_governed"] > 0
    assert abs(res.metrics["heading_final_error_deg"]) < 1.0
    # the leash was narrowed while the vehicle dived
    assert np.degrees(np.max(np.abs(res["theta"]))) > 15.0
