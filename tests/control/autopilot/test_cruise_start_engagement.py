"""The cruise autopilot's engagement.  Bumpless in depth and pitch: engaged off its trim
(pitch, depth and elevator all away from the trim values), its first elevator command is
the one the actuator already had, and the depth loop's pitch command is the pitch it
measured.  Heading and speed at the actuators' rates: with the references far from the
measurements and the rudder and propeller commands away from trim, the first rudder and
propeller commands move from the ones the actuators already had by exactly one sample of
their rate limits (an unlimited first step would jump by the loops' proportional terms,
many samples of rate); and engaged on its references at trim, off heading 0, its first
commands are the trim's, the loops starting from the measured heading and speed."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from petrel_ctrl.control import autopilot as ap
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.signals import CONTROL_NAMES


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
