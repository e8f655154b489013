"""The MPC's warm start: the previous solution and its multipliers shifted one stage on.

The expected layouts are written out here from the QP's documented variable and row order
(states x_0..x_N, inputs u_0..u_{N-1}, slacks s_1..s_N; rows: initial state and dynamics,
input bounds, rate bounds, soft lower outputs, soft upper outputs, slacks >= 0), not taken
from the permutations the code builds.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from threadpoolctl import threadpool_limits

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.control import mpc
from petrel_ctrl.scenario import load_scenario


@pytest.fixture(scope="module")
def model(r1):
    return autopilots.mpc_autopilot(r1, load_scenario("cruise_depth_step"), mpc.MPCWeights(horizon=8)).mpcs[
        "cruise"].model


def _blocks(sizes):
    """A vector whose entry encodes (block b, stage k, component i) as 1000 b + 10 k + i,
    and the same vector with every block one stage on, its last stage repeated."""
    v, shifted = [], []
    for b, (n_stages, size) in enumerate(sizes):
        stages = [[1000 * b + 10 * k + i for i in range(size)] for k in range(n_stages)]
        v += sum(stages, [])
        shifted += sum(stages[1:] + stages[-1:], [])
    return np.array(v, float), np.array(shifted, float)


def test_primal_shift_moves_each_block_a_stage(model):
    q = mpc.LinearMPC(model, mpc.MPCWeights(horizon=8))
    N, nx, nu, nc = q.N, q.nx, q.nu, q.nc
    z, expected = _blocks([(N + 1, nx), (N, nu), (N, nc)])
    assert len(z) == q.nz
    np.testing.assert_array_equal(q._shifted(z), expected)


def test_dual_shift_moves_each_row_block_a_stage(model):
    q = mpc.LinearMPC(model, mpc.MPCWeights(horizon=8))
    N, nx, nu, nc = q.N, q.nx, q.nu, q.nc
    y, expected = _blocks([(N + 1, nx), (N, nu), (N, nu), (N, nc), (N, nc), (N, nc)])
    assert len(y) == q.Acon.shape[0]
    np.testing.assert_array_equal(y[q._dual_shift_perm], expected)


def test_osqp_is_warm_started_from_the_shifted_primal_and_dual(model):
    """A run of constrained steps (a state far from the target: the input bounds bind), then
    an unconstrained one, then a constrained one: each OSQP solve after an OSQP solve starts
    from the previous x and y one stage on; after the unconstrained plan, from that plan
    and zero multipliers (no inequality is active at it)."""
    w = mpc.MPCWeights(horizon=8)
    q = mpc.LinearMPC(model, w, active_set=False)  # OSQP on every constrained step
    N, nx, nu, nc = q.N, q.nx, q.nu, q.nc
    seen = []
    warm = q.prob.warm_start

    def spy(x=None, y=None):
        seen.append((None if x is None else np.array(x), None if y is None else np.array(y)))
        return warm(x=x, y=y)

    q.prob.warm_start = spy
    d, r = np.zeros(q.nd), np.zeros(3)
    far = np.full(nx, 3.0)
    prev = None
    for step in range(3):
        res = q.solve(far * (1 - 0.1 * step), np.zeros(nu), d, r)
        assert res.path == "osqp" and res.solved
        if prev is not None:
            x_ws, y_ws = seen[-1]
            zx, zy = prev
            # the expected shift written out: x_{k+1} -> x_k, ..., the last stage repeated
            xs = np.r_[zx[nx:(N + 1) * nx], zx[N * nx:(N + 1) * nx]]
            np.testing.assert_array_equal(x_ws[: (N + 1) * nx], xs)
            rows_eq = (N + 1) * nx
            np.testing.assert_array_equal(y_ws[: rows_eq], np.r_[zy[nx:rows_eq], zy[rows_eq - nx:rows_eq]])
            # the slacks' rows (the last block) shifted too
            ys, zs = y_ws[-N * nc:], zy[-N * nc:]
            np.testing.assert_array_equal(ys, np.r_[zs[nc:], zs[-nc:]])
        assert np.all(np.isfinite(q.last_y)) and q.last_y.shape == (q.Acon.shape[0],)
        prev = (q.last_z.copy(), q.last_y.copy())
    # a state at the target: the unconstrained optimum meets every bound, no OSQP call
    n_calls = len(seen)
    res = q.solve(np.zeros(nx), np.zeros(nu), d, r)
    assert res.path == "unconstrained" and len(seen) == n_calls and q.last_y is None
    plan_z = q.last_z.copy()
    res = q.solve(far, np.zeros(nu), d, r)
    assert res.path == "osqp" and res.solved
    x_ws, y_ws = seen[-1]
    np.testing.assert_array_equal(x_ws[: (N + 1) * nx], np.r_[plan_z[nx:(N + 1) * nx], plan_z[N * nx:(N + 1) * nx]])
    np.testing.assert_array_equal(y_ws, np.zeros(q.Acon.shape[0]))


def test_shifted_duals_solve_the_next_step_in_fewer_iterations(model):
    """What the dual warm start is for: along a closed loop on the prediction model itself
    (each step's first input applied to x+ = A x + B u), from a state the bounds stop from
    being corrected at once, the same QPs take fewer ADMM iterations in all with the
    multipliers shifted than with them left as OSQP had them (both with the primal
    shifted), and both apply the same inputs."""
    w = mpc.MPCWeights(horizon=8)
    r = np.zeros(3)

    def sequence(shift_duals):
        q = mpc.LinearMPC(model, w, active_set=False)
        d = np.zeros(q.nd)
        if not shift_duals:
            warm = q.prob.warm_start
            q.prob.warm_start = lambda x=None, y=None: warm(x=x)
        x, u, iters, applied = np.full(q.nx, 3.0), np.zeros(q.nu), 0, []
        for _ in range(15):
            res = q.solve(x, u, d, r)
            assert res.solved
            iters += res.iterations
            u = res.plan[0]
            applied.append(u)
            x = model.A @ x + model.B @ u
        return iters, np.array(applied)

    it_dual, u_dual = sequence(True)
    it_primal, u_primal = sequence(False)
    assert it_dual < it_primal
    np.testing.assert_allclose(u_dual, u_primal, atol=2e-3)


# --- test_mpc_fresh_copy ----------------------------------------------------------
# A design's QP is built once and each autopilot gets a fresh() copy: a new OSQP solver on
# the same matrices.  Flown one after the other, the copies and a QP built anew give the same
# run to the bit (no solver state, warm start or matrix is carried from one run to the next).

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
