"""The glide PID autopilot (control.autopilot.glide): its supervisor's details, engagement
and loop labels, the heading loop across a switch, the bumpless dive/climb switch, the
steady window after it, and the relaxed pitch target's explanation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import autopilots, trim
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.analysis import siso
from petrel_ctrl.control.autopilot import GlideTargets
from petrel_ctrl.control.autopilot.glide import _tune_with_floor
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.control.pid import PIDGains
from petrel_ctrl.control.tuning import close_loop_on, pid_tf
from petrel_ctrl.linearization import linearize
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import CONTROL_NAMES, STATE_INDEX


# --- test_glide_pid_supervisor_details --------------------------------------------
# The glide PID supervisor's details a closed loop relies on: the heading command leaves
# the engagement position at its rate limit, the pitch loop takes its derivative from the
# gyro, and each dive/climb switch is recorded with its time, depth and new phase.

IG, ILP = CONTROL_NAMES.index("gamma_r"), CONTROL_NAMES.index("lp")


def _pilot(r1):
    return autopilots.pid_autopilot(r1, load_scenario("glide_sawtooth"))


def _meas(tp, z, psi=None, q=0.0):
    x = tp.x_named
    return Measurement(z=z, phi=x["phi"], theta=x["theta"], psi=x["psi"] if psi is None else psi, u=x["u"],
                       q=q, r=0.0, act=np.array(tp.u))


def test_a_heading_error_at_engagement_is_flown_from_the_engagement_position_at_the_rate_limit(r1):
    a = _pilot(r1)
    tp = a.dive
    lim, h = a.pids["heading dive"].limits, a.gains.h
    refs = References(depth=math.nan, heading=tp.x_named["psi"] + 1.0, speed=math.nan)
    u0 = np.array(tp.u)
    a.start(_meas(tp, 50.0), refs, u0)
    u = a.step(0.0, _meas(tp, 50.0), refs)
    # the loop asks for the limit (kp x 1 rad is beyond it): the first command moves one rate step
    assert abs(a.gains.gains["heading dive"].kp) * 1.0 > lim.u_max - u0[IG] > lim.rate_max * h
    assert u[IG] == pytest.approx(u0[IG] + math.copysign(lim.rate_max * h, a.gains.gains["heading dive"].kp),
                                  abs=1e-12)


def test_the_pitch_derivative_is_taken_from_the_gyro(r1):
    g = None
    out = []
    for q in (0.0, 0.002):
        a = _pilot(r1)
        tp = a.dive
        g, h = a.gains.gains["pitch dive"], a.gains.h
        refs = References(depth=math.nan, heading=tp.x_named["psi"], speed=math.nan)
        a.start(_meas(tp, 50.0), refs, np.array(tp.u))
        out.append(a.step(0.0, _meas(tp, 50.0, q=q), refs)[ILP])  # the same pitch, another rate
    assert g.kd != 0.0 and g.t_y == 0.0
    # backward-Euler filtered derivative of the rate: -kd h q / (t_f + h), within the rate limit
    expected = -g.kd * h * 0.002 / (g.t_f + h)
    assert abs(expected) < a.pids["pitch dive"].limits.rate_max * h
    assert out[1] - out[0] == pytest.approx(expected, rel=1e-9)


def test_each_switch_is_recorded(r1):
    a = _pilot(r1)
    tp = a.dive
    refs = References(depth=math.nan, heading=tp.x_named["psi"], speed=math.nan)
    a.start(_meas(tp, 50.0), refs, np.array(tp.u))
    a.step(0.0, _meas(tp, 60.0), refs)
    a.step(0.5, _meas(a.climb, a.depth_bottom + 0.3), refs)
    a.step(1.0, _meas(a.climb, 40.0), refs)
    a.step(1.5, _meas(a.dive, a.depth_top - 0.2), refs)
    assert a.switches == [{"t": 0.5, "depth": pytest.approx(a.depth_bottom + 0.3), "to": "climb"},
                          {"t": 1.5, "depth": pytest.approx(a.depth_top - 0.2), "to": "dive"}]
    assert a.events["switches"] == a.switches and a.phase == "dive"


# --- test_glide_engagement_and_loop_labels ----------------------------------------
# The glide PID engages bumpless (its first pitch command is the battery position it
# finds, not the trim's), and an inner loop closed by close_loop_on keeps the plant's state
# names (python-control prefixes them with the subsystem's name; an outer design and the
# modal labels read them).

def _at_trim(tp, psi):
    """A noise-free measurement of the glide trim ``tp`` at 50 m, heading ``psi`` [rad]."""
    x = tp.x_named
    return Measurement(z=50.0, phi=x["phi"], theta=x["theta"], psi=psi, u=x["u"], q=0.0, r=0.0,
                       act=np.array(tp.u))


def test_the_glide_pid_engages_bumpless_off_its_trim_battery_position(r1):
    sc = load_scenario("glide_sawtooth")
    a = autopilots.pid_autopilot(r1, sc)
    tp = a._trim()
    x = tp.x_named
    meas = _at_trim(tp, x["psi"])
    u0 = np.array(tp.u)
    ilp = CONTROL_NAMES.index("lp")
    u0[ilp] += 0.03  # the battery 3 cm forward of the trim's position
    a.start(meas, References(depth=float("nan"), heading=x["psi"], speed=float("nan")), u0)
    u = a.step(0.0, meas, References(depth=float("nan"), heading=x["psi"], speed=float("nan")))
    assert u[ilp] == u0[ilp]  # on its trim pitch, the loop holds the position it engaged at


def test_an_inner_loop_keeps_the_plants_state_names(r1):
    tp = trim.trim_cruise(r1, 1.5)
    sys = linearize(tp, drop=("x", "y"), actuators=True)
    closed = close_loop_on(sys, "delta_h", "theta", pid_tf(PIDGains(kp=-1.0, ki=-0.1)), "theta_cmd")
    labels = list(closed.state_labels)
    # python-control prefixes each subsystem's states with its name
    assert labels[: sys.nstates] == [f"plant_{s}" for s in sys.state_labels]
    assert labels[sys.nstates:] == ["controller_delta_h_pid0"]  # the PI's one state


def test_the_glide_heading_loop_flies_the_same_from_any_heading(r1):
    """A 0.3 rad heading step engaged at psi = 0 and at psi = 1.2 rad: the roll-mass
    commands are the same (the loop sees only the heading error; its measurement low-pass
    starts at the heading it engages at, not at 0)."""
    sc = load_scenario("glide_sawtooth")
    ig = CONTROL_NAMES.index("gamma_r")
    runs = []
    for psi0 in (0.0, 1.2):
        a = autopilots.pid_autopilot(r1, sc)
        tp = a._trim()
        refs = References(depth=float("nan"), heading=psi0 + 0.3, speed=float("nan"))
        meas = _at_trim(tp, psi0)
        a.start(meas, refs, np.array(tp.u))
        runs.append([a.step(0.5 * k, meas, refs)[ig] for k in range(5)])
    assert runs[0][0] != tp.u[ig]  # the step is being flown
    np.testing.assert_allclose(runs[1], runs[0], rtol=0, atol=1e-12)


# --- test_glide_heading_loop_continuity -------------------------------------------
# The glide PID's heading loop at engagement and across the dive/climb switch: its
# measurement filter starts on the heading it engaged at, and its command stays rate-limited
# from the last applied roll-mass angle when the climb's loop takes over.

IG = CONTROL_NAMES.index("gamma_r")


@pytest.fixture()
def pilot(r1):
    return autopilots.pid_autopilot(r1, load_scenario("glide_sawtooth"))


def _meas_glide_heading_loop_continuity(tp, z, psi):
    x = tp.x_named
    return Measurement(z=z, phi=x["phi"], theta=x["theta"], psi=psi, u=x["u"], q=0.0, r=0.0,
                       act=np.array(tp.u))


def test_the_heading_filter_starts_on_the_engagement_heading(pilot):
    a = pilot
    tp = a.dive
    psi0, dpsi = tp.x_named["psi"], 0.05
    g = a.gains.gains["heading dive"]
    h = a.gains.h
    assert g.t_y > 0 and g.kd == 0.0  # a filtered proportional-integral loop: the closed form below
    refs = References(depth=math.nan, heading=psi0, speed=math.nan)
    a.start(_meas_glide_heading_loop_continuity(tp, 50.0, psi0), refs, np.array(tp.u))
    u = a.step(0.0, _meas_glide_heading_loop_continuity(tp, 50.0, psi0 + dpsi), refs)
    # backward-Euler low-pass from the engagement heading, then kp on (b r - y_f); the
    # integral is empty at engagement and this command is far inside the rate limit
    y_f = (g.t_y * psi0 + h * (psi0 + dpsi)) / (g.t_y + h)
    expected = tp.u_named["gamma_r"] + g.kp * (g.b * psi0 - y_f)
    assert abs(expected - tp.u_named["gamma_r"]) < a.pids["heading dive"].limits.rate_max * h
    assert u[IG] == pytest.approx(expected, abs=1e-12)


def test_the_climbs_first_heading_command_is_rate_limited_from_the_dives_last(pilot):
    a = pilot
    tp = a.dive
    psi0 = tp.x_named["psi"]
    lim = a.pids["heading climb"].limits
    h = a.gains.h
    refs = References(depth=math.nan, heading=psi0 + 1.0, speed=math.nan)
    a.start(_meas_glide_heading_loop_continuity(tp, 50.0, psi0), refs, np.array(tp.u))
    for k in range(8):  # the dive's loop rolls the mass to its limit, at its rate
        last = a.step(k * h, _meas_glide_heading_loop_continuity(tp, 50.0, psi0), refs)[IG]
    assert last == pytest.approx(lim.u_max)
    # the climb's heading gain has the opposite sign: it asks for the other limit at once
    assert a.gains.gains["heading climb"].kp * a.gains.gains["heading dive"].kp < 0
    u = a.step(8 * h, _meas_glide_heading_loop_continuity(a.climb, a.depth_bottom, psi0), refs)
    assert a.phase == "climb"
    assert u[IG] == pytest.approx(last - lim.rate_max * h, abs=1e-12)


# --- test_glide_relaxed_target_explanation ----------------------------------------
# When no glide pitch design meets the asked target, the one taken says how far the target
# was relaxed, what was asked, and why (reading B's climb: its pitch pendulum is damped by
# the slow battery only with a smaller phase margin).

def test_the_relaxed_climb_pitch_loop_says_what_was_asked_and_taken(reading_b):
    tp = trim.trim_glide(reading_b, math.radians(30.0), m0=0.5)
    G = siso(linearize(tp, drop=("x", "y"), actuators=True), "lp", "theta")
    asked = GlideTargets().pitch
    loop = _tune_with_floor(G, asked, 0.5, "pitch, climb (lp <- theta)")
    # the design taken misses the asked margin (so the target was relaxed) by at most a step
    pm = loop.margins.phase_margin
    assert asked.phase_margin_deg - 5.0 - 1e-6 <= pm < asked.phase_margin_deg
    suffix = (f"; target relaxed to PM >= {asked.phase_margin_deg - 5.0:g} deg and damping >= {asked.min_damping:g} "
              f"(asked: {asked.phase_margin_deg:g} deg, {asked.min_damping:g}): no design of this structure met it "
              "on this plant")
    assert loop.explanation.endswith(suffix)


# --- test_glide_switch_bumpless ---------------------------------------------------
# At the bottom of a sawtooth the glide PID switches from its dive loop to its climb loop
# bumpless: the battery starts from where the dive left it and moves towards the climb's trim
# position at the pitch loop's rate limit, not in one jump to the climb's command.

ILP = CONTROL_NAMES.index("lp")


def test_the_dive_to_climb_switch_moves_the_battery_at_its_rate_limit(r1):
    a = autopilots.pid_autopilot(r1, load_scenario("glide_sawtooth"))
    dive = a._trim()
    x = dive.x_named
    ref = References(depth=float("nan"), heading=x["psi"], speed=float("nan"))

    def meas(z, act):
        return Measurement(z=z, phi=x["phi"], theta=x["theta"], psi=x["psi"], u=x["u"], q=0.0, r=0.0,
                           act=np.asarray(act))

    a.start(meas(50.0, dive.u), ref, np.array(dive.u))
    u_dive = a.step(0.0, meas(50.0, dive.u), ref)
    assert a.phase == "dive" and u_dive[ILP] == pytest.approx(dive.u_named["lp"], abs=1e-12)
    u = a.step(a.gains.h, meas(a.depth_bottom + 0.1, u_dive), ref)
    climb = a._trim()
    assert a.phase == "climb" and climb.u_named["lp"] < 0 < dive.u_named["lp"]  # battery aft to climb
    step = a.pids["pitch climb"].limits.rate_max * a.gains.h
    assert u[ILP] == pytest.approx(u_dive[ILP] - step, abs=1e-12)


# --- test_glide_window_after_switch -----------------------------------------------
# The steady glide window after a depth-band switch: the 150 s from a switch are left out,
# up to but not including the sample exactly 150 s after it.  A synthetic history (switch at
# 200 s, sample time 0.5 s) whose path angle is 30 deg on the window and 20 deg only at
# t = 350 s: that one sample is in the window and is the whole error.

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
