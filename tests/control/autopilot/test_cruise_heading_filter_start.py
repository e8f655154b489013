"""A cruise heading loop with a measurement low-pass (a gains file may give one) starts its
filter on the heading at engagement: engaged on its reference, its first command is the
trim's rudder, whatever the heading is (a filter started at 0 saw a 1 rad error)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from petrel_ctrl.control import autopilot as ap
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.signals import CONTROL_NAMES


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
