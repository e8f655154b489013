"""At the bottom of a sawtooth the glide PID switches from its dive loop to its climb loop
bumpless: the battery starts from where the dive left it and moves towards the climb's trim
position at the pitch loop's rate limit, not in one jump to the climb's command."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import CONTROL_NAMES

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
