"""Each unsolved MPC step is logged with its time, the controller's status and OSQP's own
status string (what a user reads to see why the fallback flew)."""

from __future__ import annotations

import numpy as np

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.control import mpc
from petrel_ctrl.scenario import load_scenario


def test_unsolved_steps_are_logged_with_both_statuses(r1):
    sc = load_scenario("cruise_depth_step")
    a = autopilots.mpc_autopilot(r1, sc)
    M = a.mpcs["cruise"]
    solve, calls = M.solve, [0]

    def second_and_third_fail(*args):
        calls[0] += 1
        if calls[0] in (2, 3):
            return mpc.SolveResult(mpc.status_of("primal infeasible"), None, 25, 0.0, "osqp", "primal infeasible")
        return solve(*args)

    M.solve = second_and_third_fail
    res = cl.run(r1, sc, a, duration=5 * sc.dt - sc.dt / 2)
    assert a.log == [{"t": k * sc.dt, "status": "primal infeasible", "osqp": "primal infeasible"} for k in (1, 2)]
    assert res.events["non_solved_log"] == a.log and res.events["not_solved"] == 2
    assert np.all(np.isfinite(res.u))
