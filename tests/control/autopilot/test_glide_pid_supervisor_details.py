"""The glide PID supervisor's details a closed loop relies on: the heading command leaves
the engagement position at its rate limit, the pitch loop takes its derivative from the
gyro, and each dive/climb switch is recorded with its time, depth and new phase."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import CONTROL_NAMES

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
