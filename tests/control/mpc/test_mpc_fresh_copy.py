"""A design's QP is built once and each autopilot gets a fresh() copy: a new OSQP solver on
the same matrices.  Flown one after the other, the copies and a QP built anew give the same
run to the bit (no solver state, warm start or matrix is carried from one run to the next)."""

from __future__ import annotations

import dataclasses

import numpy as np
from threadpoolctl import threadpool_limits

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.control import mpc
from petrel_ctrl.scenario import load_scenario


def test_copies_fly_as_a_qp_built_anew(r1):
    sc = load_scenario("cruise_depth_heading")
    first, second = autopilots.mpc_autopilot(r1, sc), autopilots.mpc_autopilot(r1, sc)
    q1, q2 = first.mpcs["cruise"], second.mpcs["cruise"]
    assert q1.prob is not q2.prob and q1.H is q2.H  # a solver each, the matrices shared
    H, A = q1.H.copy(), q1.Acon.copy()
    runs = [cl.run(r1, sc, a, duration=60.0) for a in (first, second)]
    # a third autopilot whose QP is built from its model, not copied (with one BLAS thread,
    # as mpc_autopilot builds: a threaded BLAS rounds the matrix products differently)
    third = autopilots.mpc_autopilot(r1, sc)
    with threadpool_limits(limits=1, user_api="blas"):
        third.mpcs["cruise"] = mpc.LinearMPC(q1.model, q1.weights, dict(q1.settings), hard_bounds=q1.hard_bounds,
                                             slack_unit=q1.slack_unit)
    runs.append(cl.run(r1, sc, third, duration=60.0))
    assert runs[0].events["solved"] - runs[0].events["solved_unconstrained"] > 20  # OSQP was used
    for res in runs[1:]:
        np.testing.assert_array_equal(res.x, runs[0].x)
        np.testing.assert_array_equal(res.u, runs[0].u)
    # the shared matrices were not written to
    assert (q1.H != H).nnz == 0 and (q1.Acon != A).nnz == 0


def test_scenarios_that_differ_only_in_what_they_fly_share_the_qp(r1):
    # a campaign's cases: the same design, each with its own references, seed and duration
    sc = load_scenario("cruise_depth_heading")
    other = dataclasses.replace(sc, seed=sc.seed + 1, duration=sc.duration / 2,
                                depth_ref=tuple((t, z + 7.0) for t, z in sc.depth_ref))
    a, b = autopilots.mpc_autopilot(r1, sc), autopilots.mpc_autopilot(r1, other)
    assert a.mpcs["cruise"].H is b.mpcs["cruise"].H and a.mpcs["cruise"].prob is not b.mpcs["cruise"].prob
    # a different output bound is another QP
    bounded = dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, depth_max=sc.mpc.depth_max - 10.0))
    assert autopilots.mpc_autopilot(r1, bounded).mpcs["cruise"].H is not a.mpcs["cruise"].H
