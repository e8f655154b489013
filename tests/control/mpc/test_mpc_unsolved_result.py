"""An MPC step OSQP does not solve comes back whole: no plan, the status that says why, OSQP
as the path that ran, its own status string and its iteration count."""

from __future__ import annotations

import numpy as np

from petrel_ctrl import autopilots
from petrel_ctrl.control import mpc
from petrel_ctrl.scenario import load_scenario


def test_osqp_stopped_at_its_iteration_limit_says_so(r1):
    sc = load_scenario("cruise_depth_step")
    M0 = autopilots.mpc_autopilot(r1, sc).mpcs["cruise"]
    # OSQP every step (no unconstrained shortcut), stopped after 2 iterations
    M = mpc.LinearMPC(M0.model, M0.weights, dict(M0.settings, max_iter=2, polishing=False, check_termination=1),
                      shortcut=False, slack_unit=M0.slack_unit)
    d = np.zeros(M.model.E.shape[1])
    r = np.zeros(len(M.model.tracked))
    r[M.model.tracked.index("z")] = 5.0  # a 5 m depth step
    res = M.solve(np.zeros(M.nx), np.zeros(M.nu), d, r)
    assert res.status is mpc.SolveStatus.MAX_ITER and not res.solved and res.plan is None
    assert res.path == "osqp" and res.iterations == 2
    assert res.osqp_status == "maximum iterations reached"
