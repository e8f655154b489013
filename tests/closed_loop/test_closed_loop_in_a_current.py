"""A closed loop in a uniform horizontal current: the motion through the water is the same
as in still water (the model's forces act on the water-relative velocity), and the track
over the ground is shifted by the current's drift, c t."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import STATE_INDEX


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
