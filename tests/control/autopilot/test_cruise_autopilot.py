"""The cruise PID autopilot: engagement at the measured state, the heading filter's start, loop names and schedule errors, the gain schedule engaged and its speed hysteresis, heading steps at the first sample and after a full turn."""

from __future__ import annotations

import dataclasses
import math
import numpy as np
import pytest
from petrel_ctrl.control import autopilot as ap
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.signals import CONTROL_NAMES
import re
from petrel_ctrl.errors import InputError
from petrel_ctrl import autopilots
from types import SimpleNamespace
from petrel_ctrl.control.mpc.supervisor import MPCAutopilot
from petrel_ctrl import closed_loop as cl


# --- from test_cruise_start_engagement.py: The cruise autopilot's engagement.  Bumpless in depth and pitch: engaged off its trim

@pytest.fixture(scope="module")
def design(r1):
    return ap.design_cruise(r1, 1.5, 0.1)


@pytest.mark.parametrize("dtheta, dz, ddh", [(0.1, 3.0, 0.05), (-0.15, -2.0, -0.1)])
def test_the_first_elevator_command_is_the_current_one(design, dtheta, dz, ddh):
    a = ap.CruiseAutopilot(design.autopilot_gains(), design.trim)
    x = design.trim.x_named
    i = CONTROL_NAMES.index("delta_h")
    u0 = np.array(design.trim.u)
    u0[i] += ddh
    meas = Measurement(z=x["z"] + dz, phi=0.0, theta=x["theta"] + dtheta, psi=x["psi"], u=x["u"],
                       q=0.0, r=0.0, act=u0)
    refs = References(depth=x["z"], heading=x["psi"], speed=x["u"])
    a.start(meas, refs, u0)
    u = a.step(0.0, meas, refs)
    # kp * dtheta (about 0.1 rad of elevator here) if the pitch loop forgot its measurement
    assert u[i] == pytest.approx(u0[i], abs=1e-12)
    assert a.pids["pitch"].y_prev == meas.theta


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_first_rudder_and_propeller_commands_move_at_the_rate_limits(r1, design, sign):
    a = ap.CruiseAutopilot(design.autopilot_gains(), design.trim)
    x = design.trim.x_named
    iv, i_n = CONTROL_NAMES.index("delta_v"), CONTROL_NAMES.index("n")
    u0 = np.array(design.trim.u)
    u0[iv] += 0.05 * sign
    u0[i_n] -= 1.0 * sign
    meas = Measurement(z=x["z"], phi=0.0, theta=x["theta"], psi=x["psi"], u=x["u"],
                       q=0.0, r=0.0, act=u0)
    # references the other way from the commands' offsets: a 60 deg turn, 0.5 m/s faster
    refs = References(depth=x["z"], heading=x["psi"] - sign * math.radians(60.0), speed=x["u"] + 0.5 * sign)
    a.start(meas, refs, u0)
    u = a.step(0.0, meas, refs)
    h, rate = design.h, r1.actuators.rate
    steps = np.array([u[iv] - u0[iv], u[i_n] - u0[i_n]])
    limits = np.array([rate[iv], rate[i_n]]) * h
    np.testing.assert_allclose(np.abs(steps), limits, rtol=1e-9)
    assert np.sign(steps[1]) == sign  # the propeller speeds up for a faster reference


def _with_filters(gains):
    """The design's gains with a measurement filter on the heading loop and a filtered
    derivative on the speed loop (as tuned, the heading's derivative is the gyro's and the
    speed loop a PI: neither reads its last measurement)."""
    g = dict(gains.gains)
    g["heading"] = dataclasses.replace(g["heading"], t_y=0.5)
    g["speed"] = dataclasses.replace(g["speed"], kd=2.0, t_f=0.3)
    return dataclasses.replace(gains, gains=g)


@pytest.mark.parametrize("psi", [1.0, -2.5])
@pytest.mark.parametrize("filtered", [False, True])
def test_engaged_on_its_references_the_first_commands_are_the_trims(design, psi, filtered):
    """On a heading of psi (not 0) at the trim speed, with the references the
    measurements and the commands the trim's: the first rudder and propeller commands are
    the trim's, also with a heading measurement filter and a speed derivative (the loops
    start from the measured heading and speed; a loop that started from 0 would see a jump
    of psi or 1.5 m/s in its filter or derivative)."""
    gains = design.autopilot_gains()
    a = ap.CruiseAutopilot(_with_filters(gains) if filtered else gains, design.trim)
    x = design.trim.x_named
    u0 = np.array(design.trim.u)
    meas = Measurement(z=x["z"], phi=0.0, theta=x["theta"], psi=psi, u=x["u"], q=0.0, r=0.0, act=u0)
    refs = References(depth=x["z"], heading=psi, speed=x["u"])
    a.start(meas, refs, u0)
    u = a.step(0.0, meas, refs)
    for name in ("delta_v", "n"):
        i = CONTROL_NAMES.index(name)
        assert u[i] == pytest.approx(u0[i], abs=1e-9), name


# --- from test_cruise_heading_filter_start.py: A cruise heading loop with a measurement low-pass (a gains file may give one) starts its

@pytest.mark.parametrize("psi0", [1.0, -2.5])
def test_a_filtered_heading_loop_engaged_on_its_reference_holds_the_trim_rudder(r1, psi0):
    d = ap.design_cruise(r1, 1.5, 0.1)
    g = d.autopilot_gains()
    gains = {**g.gains, "heading": dataclasses.replace(g.gains["heading"], t_y=2.0)}
    a = ap.CruiseAutopilot(dataclasses.replace(g, gains=gains), d.trim)
    x = d.trim.x_named
    meas = Measurement(z=x["z"], phi=x["phi"], theta=x["theta"], psi=psi0, u=x["u"], q=0.0, r=0.0,
                       act=np.array(d.trim.u))
    refs = References(depth=x["z"], heading=psi0, speed=x["u"])
    a.start(meas, refs, np.array(d.trim.u))
    u = a.step(0.0, meas, refs)
    i = CONTROL_NAMES.index("delta_v")
    assert u[i] == pytest.approx(d.trim.u[i], abs=1e-12)
    assert math.isfinite(u[i])


# --- from test_cruise_loop_names_and_schedule_errors.py: Each tuned cruise loop is named by its key, the input it drives and the output it feeds

def test_each_loop_is_named_after_the_signals_of_its_plant(r1):
    d = ap.design_cruise(r1, 1.5, 0.1)
    assert set(d.loops) == {"pitch", "depth", "heading", "speed"}
    for key, loop in d.loops.items():
        (u,), (y,) = loop.plant.input_labels, loop.plant.output_labels
        assert loop.name == f"{key} ({u} <- {y})"
    assert d.loops["heading"].plant.input_labels == ["delta_v"]  # not some other rudder


@pytest.mark.parametrize("speeds", [[1.5, 1.0], [1.5], [1.0, 1.0, 2.0]])
def test_a_schedule_that_is_not_increasing_is_named(r1, speeds):
    s = np.array(speeds)
    with pytest.raises(InputError, match="^" + re.escape(f"speeds = {s!r}: expected at least two increasing values")):
        ap.schedule_cruise(r1, s, 0.1)


# --- from test_gain_schedule_engaged.py: A gain-scheduled cruise PID flies its schedule: at a measured speed at either end of the

LOOPS = ("pitch", "depth", "heading", "speed")


def _first_step_at(a, speed, tp, refs, meas):
    """Engage ``a`` at the trim and take its first step at a measured speed [m/s]."""
    a.start(meas, refs, tp.u)
    a.step(0.0, dataclasses.replace(meas, u=speed), refs)


@pytest.mark.parametrize("end", [0, -1])
def test_each_loop_runs_the_schedule_ends_design_at_its_speed(r1, at_trim, end):
    sc, tp, refs, meas = at_trim("cruise_speed_step", 2)
    a = autopilots.pid_autopilot(r1, sc, schedule=True)
    assert a.schedule is not None
    design = a.schedule.designs[end]
    # the end's design is not the 1.2 m/s one the autopilot was built from
    assert any(design.loops[k].gains.kp != a.gains.gains[k].kp for k in LOOPS)
    _first_step_at(a, float(a.schedule.speeds[end]), tp, refs, meas)
    for k in LOOPS:
        g, want = a.pids[k].gains, design.loops[k].gains
        assert (g.kp, g.ki, g.kd, g.t_f) == pytest.approx((want.kp, want.ki, want.kd, want.t_f), rel=1e-12)
    # the thrust feedforward at the commanded speed, between the designs' trim thrusts
    n = [d.trim.u[CONTROL_NAMES.index("n")] for d in a.schedule.designs]
    assert a.pids["speed"].u_ff == pytest.approx(float(np.interp(refs.speed, a.schedule.speeds, n)), rel=1e-12)


def test_without_a_schedule_the_gains_stay_the_designs(r1, at_trim):
    sc, tp, refs, meas = at_trim("cruise_speed_step", 2)
    a = autopilots.pid_autopilot(r1, sc)
    assert a.schedule is None
    before = {k: a.pids[k].gains for k in LOOPS}
    _first_step_at(a, 2.0, tp, refs, meas)
    assert {k: a.pids[k].gains for k in LOOPS} == before


# --- from test_speed_schedule_hysteresis.py: The cruise MPC's speed schedule: the nearest trim speed, with a hysteresis of a fifth of

SCHEDULE = ((1.0, "cruise@1"), (1.5, "cruise@1.5"), (2.0, "cruise@2"), (2.5, "cruise@2.5"))


def _pick(phase: str, speed: float) -> str:
    # _scheduled reads only the schedule and the current phase
    return MPCAutopilot._scheduled(SimpleNamespace(schedule=SCHEDULE, phase=phase), speed)


@pytest.mark.parametrize("phase, speed, expected", [
    ("cruise@2", 2.0, "cruise@2"),
    # from 2.0 down: the switch point is 2.0 - 0.7 * 0.5 = 1.65 m/s
    ("cruise@2", 1.70, "cruise@2"),
    ("cruise@2", 1.60, "cruise@1.5"),
    # a far lower speed still moves one neighbour only
    ("cruise@2", 0.9, "cruise@1.5"),
    # up: 2.0 + 0.35 = 2.35 m/s
    ("cruise@2", 2.30, "cruise@2"),
    ("cruise@2", 2.40, "cruise@2.5"),
    # at the ends there is no neighbour on the outer side
    ("cruise@1", 0.5, "cruise@1"),
    ("cruise@2.5", 3.0, "cruise@2.5"),
    ("cruise@1", 1.40, "cruise@1.5"),
    ("cruise@2.5", 2.10, "cruise@2"),
    # from the second entry down to the first: 1.5 - 0.35 = 1.15 m/s
    ("cruise@1.5", 1.16, "cruise@1.5"),
    ("cruise@1.5", 1.14, "cruise@1"),
    ("cruise@1.5", 1.84, "cruise@1.5"),
    ("cruise@1.5", 1.86, "cruise@2"),
])
def test_the_neighbour_is_taken_past_the_hysteresis_point(phase, speed, expected):
    assert _pick(phase, speed) == expected


# --- from test_heading_step_after_a_full_turn.py: Heading-step metrics of a vehicle that has turned full circles before the step: the step

T = np.arange(0.0, 200.0, 0.01)


T_STEP = 20.0


@pytest.mark.parametrize("turns", [1, 2, -1])
def test_second_order_overshoot_after_full_turns(turns):
    # psi = 360 turns + 10 deg, then a 30 deg step with an underdamped second-order response
    # (zeta 0.5, wn 0.5 rad/s): overshoot exp(-zeta pi / sqrt(1 - zeta^2)) = 16.30 %
    zeta, wn = 0.5, 0.5
    wd = wn * math.sqrt(1 - zeta**2)
    tau = np.clip(T - T_STEP, 0.0, None)
    y = 1 - np.exp(-zeta * wn * tau) * (np.cos(wd * tau) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * tau))
    psi = 360.0 * turns + 10.0 + 30.0 * y
    m = cl.heading_step_metrics(T, psi, T_STEP, 10.0, 40.0, 0.02)
    assert m["overshoot_pct"] == pytest.approx(100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)), abs=0.01)
    assert m["steady_state_error"] < 1e-6


def test_first_order_settling_after_a_full_turn():
    # a 30 deg first-order step (tau 5 s) from 370 deg: inside the 2 % band after tau ln 50
    tau = np.clip(T - T_STEP, 0.0, None)
    psi = 370.0 + 30.0 * (1 - np.exp(-tau / 5.0))
    m = cl.heading_step_metrics(T, psi, T_STEP, 10.0, 40.0, 0.02)
    assert m["settling_time_s"] == pytest.approx(5.0 * math.log(50.0), abs=0.011)
    assert m["rise_time_s"] == pytest.approx(5.0 * math.log(9.0), abs=0.011)
    assert m["overshoot_pct"] == 0.0


# --- from test_heading_step_at_first_sample.py: heading_step_metrics on a step at the first sample itself: the ramp's rise is measured

def test_a_heading_step_at_the_first_sample_is_measured():
    t = np.linspace(0.0, 20.0, 201)
    psi = 90.0 * np.minimum(t / 5.0, 1.0)  # a 0 -> 90 deg ramp over 5 s from t = 0
    m = cl.heading_step_metrics(t, psi, 0.0, 0.0, 90.0, band=0.02)
    assert m["rise_time_s"] == pytest.approx(4.0)  # 10 % at 0.5 s, 90 % at 4.5 s
    assert m["overshoot_pct"] == 0.0 and m["steady_state_error"] == 0.0
    with pytest.raises(InputError, match=r"t_step = -0\.1 s is outside the samples \[0, 20\] s"):
        cl.heading_step_metrics(t, psi, -0.1, 0.0, 90.0, band=0.02)
