"""At a dive/climb switch the glide MPC's new phase starts its rate bounds from the last
command it applied, not from the actuators' measured positions: where the actuators lag the
command (here, set far from it) the first command of the new phase is still one rate-limited
sample from the last one.  test_mpc_envelope's slow sawtooth run checks the same over whole
runs, where the actuators follow the command closely; this is the switch itself, fast."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl.signals import CONTROL_NAMES


@pytest.mark.parametrize("lag", [(-0.3, -0.05), (0.15, 0.04)])  # (m0 [kg], lp [m]) the actuators are off by
def test_the_first_command_after_a_switch_is_one_rate_step_from_the_last(r1, at_trim, lag):
    sc, tp, refs, meas = at_trim("glide_sawtooth")
    a = autopilots.mpc_autopilot(r1, sc)
    a.start(meas, refs, tp.u)
    assert a.phase == "dive"
    last = tp.u
    for k in range(1, 4):
        last = a.step(k * sc.dt, meas, refs)
    act = last.copy()
    act[CONTROL_NAMES.index("m0")] += lag[0]
    act[CONTROL_NAMES.index("lp")] += lag[1]
    at_bottom = dataclasses.replace(meas, z=a.depth_band[1] + 1.0, act=act)
    u = a.step(4 * sc.dt, at_bottom, refs)
    assert a.phase == "climb" and len(a.switches) == 1
    rate = np.array(r1.actuators.rate) * sc.dt
    assert np.all(np.abs(u - last) <= rate * (1 + 1e-6) + 1e-12)
    # the lag is many rate steps: a command within one of the actuators' positions is not
    assert np.all(np.abs(act - last)[[0, 1]] > 4 * rate[[0, 1]])
