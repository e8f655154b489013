"""The MPC reports the largest clip of a solved plan's first input, as a fraction of the
input's range (the scaled inputs span 2): a plan 0.4 past its rate bound in one input is
a clip of 0.2 of that input's range, and a plan within its bounds clips nothing."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.control.mpc import SolveResult, SolveStatus
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import STATE_INDEX


@pytest.mark.parametrize("past, clip", [(0.4, 0.2), (0.0, 0.0)])
def test_the_clip_is_the_excess_over_the_scaled_range(r1, past, clip):
    a = autopilots.mpc_autopilot(r1, load_scenario("cruise_depth_step"))
    mpc = a.mpcs["cruise"]
    m, tp = mpc.model, mpc.model.trim
    i = STATE_INDEX
    meas = Measurement(z=float(tp.x[i["z"]]), phi=0.0, theta=float(tp.x[i["theta"]]), psi=0.0,
                       u=float(tp.x[i["u"]]), q=0.0, r=0.0, act=np.array(tp.u))
    refs = References(depth=float(tp.x[i["z"]]), heading=0.0, speed=float(tp.x[i["u"]]))
    a.start(meas, refs, np.array(tp.u))
    # a plan whose first input sits `past` beyond the first input's upper rate bound
    hi = np.minimum(m.u_hi, a.u_prev + m.du_max)
    plan = np.tile(np.minimum(a.u_prev, hi), (mpc.N, 1))
    plan[0, 0] = hi[0] + past
    solved = SolveResult(SolveStatus.SOLVED, plan, 0, 0.0, "unconstrained")
    mpc.solve = lambda *args, **kw: solved  # the supervisor's handling of a given plan
    a.step(0.0, meas, refs)
    assert a.max_clip == pytest.approx(clip, abs=1e-12)
    if past:
        assert a.u_prev[0] == pytest.approx(hi[0], abs=1e-12)  # applied: the bound itself
