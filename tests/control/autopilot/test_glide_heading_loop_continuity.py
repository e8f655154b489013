"""The glide PID's heading loop at engagement and across the dive/climb switch: its
measurement filter starts on the heading it engaged at, and its command stays rate-limited
from the last applied roll-mass angle when the climb's loop takes over."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import CONTROL_NAMES

IG = CONTROL_NAMES.index("gamma_r")


@pytest.fixture()
def pilot(r1):
    return autopilots.pid_autopilot(r1, load_scenario("glide_sawtooth"))


def _meas(tp, z, psi):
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
    a.start(_meas(tp, 50.0, psi0), refs, np.array(tp.u))
    u = a.step(0.0, _meas(tp, 50.0, psi0 + dpsi), refs)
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
    a.start(_meas(tp, 50.0, psi0), refs, np.array(tp.u))
    for k in range(8):  # the dive's loop rolls the mass to its limit, at its rate
        last = a.step(k * h, _meas(tp, 50.0, psi0), refs)[IG]
    assert last == pytest.approx(lim.u_max)
    # the climb's heading gain has the opposite sign: it asks for the other limit at once
    assert a.gains.gains["heading climb"].kp * a.gains.gains["heading dive"].kp < 0
    u = a.step(8 * h, _meas(a.climb, a.depth_bottom, psi0), refs)
    assert a.phase == "climb"
    assert u[IG] == pytest.approx(last - lim.rate_max * h, abs=1e-12)
