"""The MPC model's physical trim values by name, each against the trim point read directly:
a state from its place in x, an actuator position from u, the depth rate from the NED
kinematics of the body velocity (z_dot = -u sin theta + v cos theta sin phi + w cos theta
cos phi), a named output from the model's outputs."""

from __future__ import annotations

import math

import pytest

from petrel_ctrl import trim
from petrel_ctrl.control.mpc.model import trim_value


@pytest.fixture(scope="module")
def dive(r1):
    return trim.trim_glide(r1, math.radians(-30), speed=0.4, depth=50.0)


def test_the_depth_rate_is_the_kinematic_sink_rate(dive):
    u, v, w, _p, _q, _r, phi, theta = dive.x[:8]
    z_dot = -u * math.sin(theta) + v * math.cos(theta) * math.sin(phi) + w * math.cos(theta) * math.cos(phi)
    assert z_dot > 0.1  # a 30 deg dive at 0.4 m/s sinks at about 0.2 m/s
    assert trim_value(dive, "depth_rate") == pytest.approx(z_dot, rel=1e-9)


def test_states_actuators_and_outputs_by_name(dive):
    assert trim_value(dive, "theta") == dive.x[7]
    assert trim_value(dive, "z") == dive.x[11]
    assert trim_value(dive, "lp_actual") == dive.u[1]
    assert trim_value(dive, "m0_actual") == dive.u[0]
    assert trim_value(dive, "speed") == pytest.approx(math.hypot(*dive.x[:3]), rel=1e-9)
