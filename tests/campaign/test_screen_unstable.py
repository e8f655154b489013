"""The linear screen on a plant it finds unstable (z_w < 0: the centre of gravity above the
centre of buoyancy): no margin for either controller, rather than a loop-at-a-time margin
of a closed loop that does not fly."""

from __future__ import annotations

import math

import pytest

from petrel_ctrl import campaign as cp
from petrel_ctrl.campaign import screen

TEXT = """
name = "inverted"
description = "a test campaign"
samples = 1
seed = 3
controllers = ["pid", "mpc"]
duration = 10.0
[[scenario]]
name = "cruise_depth_step"
[scenario.vary]
depth_step = [0.0, 10.0]
[plant.uncertain]
"mass.z_w" = { dist = "uniform_offset", lo = -0.30, hi = -0.28 }
"""


@pytest.mark.parametrize("controller", ["pid", "mpc"])
def test_an_unstable_closed_loop_has_no_margin(controller):
    c = cp.loads_campaign(TEXT, origin="inverted.toml")
    case = next(k for k in cp.campaign_cases(c) if k.controller == controller)
    got = screen.screen_case(c, case)
    assert got["screen.error"] == "" and got["screen.stable"] is False, got
    assert got["screen.disk_margin"] == 0.0 and got["screen.phase_margin_deg"] == 0.0
    assert all(math.isfinite(v) for v in got.values() if isinstance(v, float))
