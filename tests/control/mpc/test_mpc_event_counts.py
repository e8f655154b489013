"""The MPC's event counts are the steps' own outcomes tallied: a step whose plan gives up a
soft bound by more than 1e-3 counts once under soft_bound_planned_past (at exactly 1e-3,
not), and each solved step counts once under its path.  The QP's results are relabelled
(every step's path, chosen steps' planned slack), so the counts to expect are known."""

from __future__ import annotations

import dataclasses

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.scenario import load_scenario

# step (1-based) -> the path it reports, and the planned slack of some; 1e-3 is not past
PATHS = ("unconstrained", "active set", "active set", "osqp", "unconstrained",
         "active set", "osqp", "osqp", "unconstrained", "osqp")
SLACK = {2: 0.01, 5: 0.5, 7: 1e-3}


def test_each_step_is_counted_once_under_what_it_reported(r1):
    sc = load_scenario("cruise_depth_step")
    a = autopilots.mpc_autopilot(r1, sc)
    M = a.mpcs["cruise"]
    solve, seen = M.solve, []

    def relabelled(*args):
        k = len(seen) + 1
        res = dataclasses.replace(solve(*args), path=PATHS[k - 1], max_slack=SLACK.get(k, 0.0))
        seen.append(res)
        return res

    M.solve = relabelled
    cl.run(r1, sc, a, duration=(len(PATHS) - 1) * sc.dt)
    assert len(seen) == len(PATHS) and all(r.solved for r in seen)
    c = a.counts
    assert c["steps"] == c["solved"] == 10 and c["not_solved"] == 0
    assert c["soft_bound_planned_past"] == 2
    assert c["solved_active_set"] == 3 and c["solved_unconstrained"] == 3
    # nothing else happened in the first second at the trim: those counts are still zero
    assert all(c[k] == 0 for k in ("fallback_shifted", "fallback_hold", "reference_clipped",
                                   "reference_governed", "heading_governed"))
