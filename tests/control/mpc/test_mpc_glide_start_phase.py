"""The glide MPC starts in the phase its depth calls for: diving above the yo band's
bottom, climbing at or below it (a vehicle engaged deep must not first dive further)."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.scenario import load_scenario


@pytest.fixture(scope="module")
def glide_mpc(r1):
    return autopilots.mpc_autopilot(r1, load_scenario("glide_sawtooth"))


@pytest.mark.parametrize("where, phase", [("top", "dive"), ("middle", "dive"), ("bottom", "climb"),
                                          ("below", "climb")])
def test_the_start_phase_follows_the_depth(glide_mpc, where, phase):
    a = glide_mpc
    top, bottom = a.depth_band
    z = {"top": top, "middle": 0.5 * (top + bottom), "bottom": bottom, "below": bottom + 5.0}[where]
    tp = a.mpcs[phase].model.trim
    x = tp.x_named
    meas = Measurement(z=z, phi=x["phi"], theta=x["theta"], psi=x["psi"], u=x["u"], q=0.0, r=0.0,
                       act=np.array(tp.u))
    a.start(meas, References(depth=float("nan"), heading=x["psi"], speed=float("nan")), np.array(tp.u))
    assert a.phase == phase
