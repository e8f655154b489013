"""The MPC supervisor (control.mpc.supervisor): its start and bound shift, its edges, the
glide's first phase and the switch that carries the command, and the reference governor."""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.control import mpc
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.control.mpc.supervisor import MPCAutopilot
from petrel_ctrl.scenario import bundled_scenario_text, load_scenario, loads_scenario
from petrel_ctrl.signals import CONTROL_NAMES, STATE_INDEX


# --- test_supervisor_start_and_shift ----------------------------------------------
# Survivors of the mutation sample, each a behaviour no test had pinned: a heading step
# across north judged as a heading (not a number line), a scheduled MPC starting on the
# model nearest the measured speed, the glide MPC's depth bounds staying at the vehicle's
# absolute range as its deviation origin moves, and the glide PID loops named for the
# report's gains table.

def test_a_heading_step_across_north_is_judged_as_a_20_deg_turn(r1):
    """350 -> 10 deg at t = 20 s, flown as a first-order turn (tau 5 s) to 370 deg as
    integrated: rise (10-90 %) 5 ln 9 = 11.0 s and 2 % settling 5 ln 50 = 19.6 s on the
    0.1 s samples, no overshoot, no steady error."""
    text = bundled_scenario_text("cruise_heading_step").replace(
        "heading_deg = [[0.0, 0.0], [20.0, 90.0]]", "heading_deg = [[0.0, 350.0], [20.0, 10.0]]")
    sc = loads_scenario(text.replace("heading_deg = 0.0", "heading_deg = 350.0", 1))
    t = np.arange(0.0, 200.0 + sc.dt / 2, sc.dt)
    n = len(t)
    psi_deg = np.where(t < 20.0, 350.0, 370.0 - 20.0 * np.exp(-(t - 20.0) / 5.0))
    x = np.zeros((n, 18))
    x[:, 0], x[:, STATE_INDEX["z"]], x[:, STATE_INDEX["psi"]] = 1.5, 20.0, np.radians(psi_deg)
    heading_ref = np.radians(np.where(t < 20.0, 350.0, 10.0))
    res = cl.ClosedLoopResult(t=t, x=x, u=np.zeros((n, 6)), scenario=sc.name, controller="synthetic",
                              refs={"depth": np.full(n, 20.0), "heading": heading_ref, "speed": np.full(n, 1.5)},
                              metrics={}, events={})
    m = cl._metrics(r1, sc, res)["heading_step"]
    assert m["rise_time_s"] == pytest.approx(11.0, abs=1e-6)
    assert m["settling_time_s"] == pytest.approx(19.6, abs=1e-6)
    assert m["overshoot_pct"] == 0.0
    assert m["steady_state_error_deg"] < 1e-9


SCHEDULE = ((1.0, "cruise@1"), (1.5, "cruise@1.5"), (2.0, "cruise@2"), (2.5, "cruise@2.5"))


@pytest.mark.parametrize("speed, expected", [(0.9, "cruise@1"), (1.7, "cruise@1.5"), (1.8, "cruise@2"),
                                             (2.4, "cruise@2.5"), (3.0, "cruise@2.5")])
def test_a_scheduled_mpc_starts_on_the_model_nearest_the_measured_speed(speed, expected):
    started = []
    ap = SimpleNamespace(mode="cruise", schedule=SCHEDULE, phase="cruise@1.5",
                         _init_estimate=lambda meas: started.append(ap.phase))
    MPCAutopilot.start(ap, SimpleNamespace(u=speed, z=20.0), None, None)
    assert ap.phase == expected and started == [expected]  # the estimate starts on that model


def test_the_glide_depth_bounds_stay_at_the_vehicles_absolute_range(r1):
    """The glide MPC measures depth from where it engaged (z_ref), its bounds from its trim
    depth: engaged at 80 m (inside the 10-100 m band: diving), the QP's depth bounds must
    still be the scenario's 0.5..300 m."""
    sc = load_scenario("glide_sawtooth")
    a = autopilots.mpc_autopilot(r1, sc)
    m = a.mpcs["dive"].model
    tp = m.trim
    i = STATE_INDEX
    meas = Measurement(z=80.0, phi=0.0, theta=float(tp.x[i["theta"]]), psi=0.0, u=float(tp.x[i["u"]]),
                       q=0.0, r=0.0, act=np.array(tp.u))
    a.start(meas, None, np.array(tp.u))
    assert a.phase == "dive" and a.z_ref == 80.0
    shift = a._y_shift(m)
    iz, ith = m.constrained.index("z"), m.constrained.index("theta")
    assert shift is not None and shift[ith] == 0.0
    depth = a.z_ref + np.array([m.y_lo[iz], m.y_hi[iz]]) - shift[iz]
    np.testing.assert_allclose(depth, [sc.mpc.depth_min, sc.mpc.depth_max], atol=1e-9)
    # at the trim's own depth nothing moves
    a.z_ref = float(tp.x[i["z"]])
    assert a._y_shift(m) is None


def test_the_glide_pid_loops_are_named_by_their_input_and_output(glide_design_r1):
    d = glide_design_r1
    names = {k: loop.name for k, loop in d.loops.items()}
    assert names == {"pitch dive": "pitch, dive (lp <- theta)", "heading dive": "heading, dive (gamma_r <- psi)",
                     "pitch climb": "pitch, climb (lp <- theta)", "heading climb": "heading, climb (gamma_r <- psi)"}
    assert all(row["loop"] == names[k] for k, row in zip(d.loops, (loop.summary() for loop in d.loops.values())))


# --- test_mpc_supervisor_edges ----------------------------------------------------
# The MPC supervisor at its edges: the glide's switch at both ends of the depth band, and a
# run of unsolved QPs longer than the last plan (shifted plan, then hold).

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


# --- test_mpc_glide_start_phase ---------------------------------------------------
# The glide MPC starts in the phase its depth calls for: diving above the yo band's
# bottom, climbing at or below it (a vehicle engaged deep must not first dive further).

@pytest.fixture(scope="module")
def glide_mpc(r1):
    return autopilots.mpc_autopilot(r1, load_scenario("glide_sawtooth"))


@pytest.mark.parametrize("where, phase", [("top", "dive"), ("middle", "dive"), ("bottom", "climb"),
                                          ("below", "climb")])
def test_the_start_phase_follows_the_depth(glide_mpc, where, phase):
    a = glide_mpc
    top, bottom = a.depth_band
    z = {"top": top, "middle": 0.5 * (top + bottom), "bottom": bottom, "below": bottom + 5.0}[where]
    tp = a.mpcs[phase].model.trim
    x = tp.x_named
    meas = Measurement(z=z, phi=x["phi"], theta=x["theta"], psi=x["psi"], u=x["u"], q=0.0, r=0.0,
                       act=np.array(tp.u))
    a.start(meas, References(depth=float("nan"), heading=x["psi"], speed=float("nan")), np.array(tp.u))
    assert a.phase == phase


# --- test_glide_mpc_switch_carries_the_command ------------------------------------
# At a dive/climb switch the glide MPC's new phase starts its rate bounds from the last
# command it applied, not from the actuators' measured positions: where the actuators lag the
# command (here, set far from it) the first command of the new phase is still one rate-limited
# sample from the last one.  test_mpc_envelope's slow sawtooth run checks the same over whole
# runs, where the actuators follow the command closely; this is the switch itself, fast.

@pytest.mark.parametrize("lag", [(-0.3, -0.05), (0.15, 0.04)])  # (m0 [kg], lp [m]) the actuators are off by
def test_the_first_command_after_a_switch_is_one_rate_step_from_the_last(r1, at_trim, lag):
    sc, tp, refs, meas = at_trim("glide_sawtooth")
    a = autopilots.mpc_autopilot(r1, sc)
    a.start(meas, refs, tp.u)
    assert a.phase == "dive"
    last = tp.u
    for k in range(1, 4):
        last = a.step(k * sc.dt, meas, refs)
    act = last.copy()
    act[CONTROL_NAMES.index("m0")] += lag[0]
    act[CONTROL_NAMES.index("lp")] += lag[1]
    at_bottom = dataclasses.replace(meas, z=a.depth_band[1] + 1.0, act=act)
    u = a.step(4 * sc.dt, at_bottom, refs)
    assert a.phase == "climb" and len(a.switches) == 1
    rate = np.array(r1.actuators.rate) * sc.dt
    assert np.all(np.abs(u - last) <= rate * (1 + 1e-6) + 1e-12)
    # the lag is many rate steps: a command within one of the actuators' positions is not
    assert np.all(np.abs(act - last)[[0, 1]] > 4 * rate[[0, 1]])


# --- test_reference_governor_counts -----------------------------------------------
# The MPC's reference governor: a depth or heading target farther than its leash from the
# estimate is moved to the leash, and every step it does so is counted (the events a user
# reads to see how long a large step was flown as a moving target).

@pytest.fixture(scope="module")
def cruise(r1, at_trim):
    sc, _, _, meas = at_trim("cruise_depth_step")
    a = autopilots.mpc_autopilot(r1, sc)
    return a, meas


def test_each_governed_step_is_counted_and_the_target_sits_on_the_leash(cruise):
    a, meas = cruise
    m = a.mpcs["cruise"]
    model = m.model
    x_hat = np.zeros(len(model.states))  # the estimate at the trim
    z0, psi0 = model.trim.x_named["z"], model.trim.x_named["psi"]
    leash = a.depth_leash
    assert math.isfinite(leash) and leash < 40.0
    before = dict(a.counts)
    far = References(depth=z0 + 40.0, heading=psi0, speed=model.trim.x_named["u"])
    for k in range(3):
        r = a._refs(meas, far, model, x_hat)
        assert r[model.tracked.index("z")] == pytest.approx(leash, abs=1e-9)
    assert a.counts["reference_governed"] - before["reference_governed"] == 3
    # a target within the leash is left alone and not counted
    near = References(depth=z0 + 0.5 * leash, heading=psi0, speed=far.speed)
    r = a._refs(meas, near, model, x_hat)
    assert r[model.tracked.index("z")] == pytest.approx(0.5 * leash, abs=1e-9)
    assert a.counts["reference_governed"] - before["reference_governed"] == 3


def test_a_far_heading_is_governed_and_counted_each_step(cruise):
    a, meas = cruise
    model = a.mpcs["cruise"].model
    x_hat = np.zeros(len(model.states))
    z0, psi0 = model.trim.x_named["z"], model.trim.x_named["psi"]
    before = a.counts["heading_governed"]
    leash = a._heading_leash(model, x_hat)
    refs = References(depth=z0, heading=psi0 + 3.0 * leash, speed=model.trim.x_named["u"])
    for _ in range(2):
        r = a._refs(meas, refs, model, x_hat)
        assert r[model.tracked.index("psi")] == pytest.approx(leash, abs=1e-9)
    assert a.counts["heading_governed"] - before == 2


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_target_back_toward_the_trim_is_leashed_from_the_estimate_toward_it(cruise, side):
    # The second step of a staircase: the vehicle is 2.2 leashes from the trim depth and the
    # target lies between the two, 0.2 leash from the trim (depth deviations, m).  The
    # governed target is one leash from the estimate, toward the target: 1.2 leashes out.
    a, meas = cruise
    model = a.mpcs["cruise"].model
    z0, j = model.trim.x_named["z"], model.states.index("z")
    leash = a.depth_leash
    x_hat = np.zeros(len(model.states))
    x_hat[j] = side * 2.2 * leash / model.s_x[j]  # scaled state: deviation / scale
    refs = References(depth=z0 + side * 0.2 * leash, heading=model.trim.x_named["psi"],
                      speed=model.trim.x_named["u"])
    r = a._refs(meas, refs, model, x_hat)
    assert r[model.tracked.index("z")] == pytest.approx(side * 1.2 * leash, abs=1e-9)
