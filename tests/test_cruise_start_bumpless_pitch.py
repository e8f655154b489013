"""The cruise autopilot engages bumplessly in depth and pitch: engaged off its trim (pitch,
depth and elevator all away from the trim values), its first elevator command is the one
the actuator already had, and the depth loop's pitch command is the pitch it measured."""

from __future__ import annotations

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
