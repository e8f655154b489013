"""OSQP MPC (issue 6): against an LQR recursion, a second QP solver, and in closed loop."""

from __future__ import annotations

import dataclasses

import clarabel
import numpy as np
import pytest
import scipy.sparse as sp

from petrel_ctrl import closed_loop as cl
from petrel_ctrl.control import mpc
from petrel_ctrl.scenario import load_scenario


@pytest.fixture(scope="module")
def cruise_mpc(r1):
    return mpc.mpc_autopilot(r1, load_scenario("cruise_depth_step"))


def _clarabel(P, q, A, l, u):
    eq = np.isclose(l, u)
    fu, fl = (~eq) & np.isfinite(u), (~eq) & np.isfinite(l)
    Acl = sp.vstack([A[eq], A[fu], -A[fl]]).tocsc()
    b = np.r_[l[eq], u[fu], -l[fl]]
    cones = [clarabel.ZeroConeT(int(eq.sum())), clarabel.NonnegativeConeT(int(fu.sum() + fl.sum()))]
    s = clarabel.DefaultSettings()
    s.verbose = False
    s.tol_gap_abs = s.tol_gap_rel = s.tol_feas = 1e-10
    sol = clarabel.DefaultSolver(sp.triu(P).tocsc(), q, Acl, b, cones, s).solve()
    assert str(sol.status) == "Solved"
    return np.array(sol.x)


def test_unconstrained_first_input_is_the_lqr_law(r1):
    """No constraint active: the MPC's first input equals the finite-horizon LQR's."""
    sc = load_scenario("cruise_depth_step")
    w = mpc.MPCWeights(horizon=20)
    model = mpc.mpc_autopilot(r1, sc, w).mpcs["cruise"].model
    strict = dict(mpc.OSQP_SETTINGS, eps_abs=1e-10, eps_rel=1e-10, max_iter=200000)
    q = mpc.LinearMPC(model, w, strict)
    rng = np.random.default_rng(3)
    for _ in range(3):
        x0 = 0.05 * rng.standard_normal(q.nx)  # small: no bound is reached
        u_prev = 0.01 * rng.standard_normal(q.nu)
        status, plan, _ = q.solve(x0, u_prev, np.zeros(q.nu), np.zeros(3))
        assert status is mpc.SolveStatus.SOLVED
        u_lqr = mpc.lqr_first_input(model, w, x0, u_prev)
        np.testing.assert_allclose(plan[0], u_lqr, atol=1e-6)


def test_constrained_steps_match_a_second_solver(r1):
    """Along a closed loop with saturating steps: OSQP's applied input within 1e-3 of its
    range (2 in the scaled inputs) of Clarabel's high-accuracy solution."""
    a = mpc.mpc_autopilot(r1, load_scenario("cruise_depth_heading"))
    M = a.mpcs["cruise"]
    seen = []
    solve = M.solve

    def record(x0, up, d, r):
        out = solve(x0, up, d, r)
        seen.append((x0.copy(), up.copy(), d.copy(), r.copy(), out))
        return out

    M.solve = record
    cl.run(r1, load_scenario("cruise_depth_heading"), a, duration=90.0)
    checked = active = 0
    for x0, up, d, r, (status, plan, _) in seen[::6]:
        if plan is None:
            continue
        z = _clarabel(*M.qp_matrices(x0, up, d, r))
        u0 = z[M._iu(0)]
        at_bound = np.any(np.abs(np.abs(u0 - up) - M.model.du_max) < 1e-6) or \
            np.any(np.abs(u0 - M.model.u_hi) < 1e-6) or np.any(np.abs(u0 - M.model.u_lo) < 1e-6)
        active += int(at_bound)
        assert np.max(np.abs(plan[0] - u0)) / 2 < 1e-3
        checked += 1
    assert checked > 100 and active > 10  # constrained steps were among them


def test_closed_loop_respects_input_and_rate_limits(r1, cruise_mpc):
    res = cl.run(r1, load_scenario("cruise_depth_step"), cruise_mpc)
    assert res.metrics["max_limit_violation"] == 0.0
    du = np.abs(np.diff(res.u, axis=0))
    rate = np.array(r1.actuators.rate) * 0.1
    assert np.all(du <= rate * (1 + 1e-6) + 1e-9)  # commands change within the rate limits
    m = res.metrics["depth_step"]
    assert m["overshoot"] <= 0.10 and m["steady_state_error"] < 0.4
    assert res.events["fallback_hold"] == 0


def test_output_constraints_are_softened_not_dropped(r1):
    """A depth reference below the 300 m bound: the MPC stops near the bound (softly)."""
    sc = load_scenario("cruise_depth_step")
    sc = dataclasses.replace(sc, depth_ref=((0.0, 280.0), (5.0, 330.0)), initial_depth=280.0, noise=dataclasses.replace(sc.noise))
    a = mpc.mpc_autopilot(r1, sc)
    res = cl.run(r1, sc, a, duration=200.0)
    z_end = res["z"][-1]
    assert 295.0 < z_end < 305.0  # near the bound, not at the 330 m reference
    assert res.events["not_solved"] < 5  # the soft constraint keeps the QP feasible


def test_a_failing_solver_falls_back_to_the_end(r1):
    """Every QP stopped after 2 iterations: the run completes through the fallbacks."""
    sc = load_scenario("cruise_depth_step")
    a = mpc.mpc_autopilot(r1, sc)
    M = a.mpcs["cruise"]
    M.settings.update(max_iter=2, polishing=False, check_termination=1)
    M.__post_init__()
    a.__post_init__()
    res = cl.run(r1, sc, a, duration=30.0)
    e = res.events
    assert e["steps"] == 301 and e["solved"] == 0 and e["not_solved"] == 301
    assert e["fallback_hold"] == 301  # no plan was ever solved: the safe hold every time
    assert e["non_solved_log"][0]["status"] == "maximum iterations"
    assert res.metrics["max_limit_violation"] == 0.0


def test_offset_free_under_model_mismatch(r1):
    """The plant has 20 % more drag and a lower centre of gravity than the MPC's model:
    the disturbance observer removes the steady depth and speed errors."""
    plant = dataclasses.replace(
        r1, viscous=dataclasses.replace(r1.viscous, X0=1.2 * r1.viscous.X0),
        mass=dataclasses.replace(r1.mass, z_w=1.3 * r1.mass.z_w))
    sc = load_scenario("cruise_depth_step")
    a = mpc.mpc_autopilot(r1, sc)  # designed on the nominal model
    res = cl.run(plant, sc, a, start=a.mpcs["cruise"].model.trim)
    tail = res.t > res.t[-1] - 30.0
    assert np.max(np.abs(res["z"][tail] - 30.0)) < 0.05
    assert np.max(np.abs(res["u"][tail] - 1.5)) < 0.01
    assert np.abs(np.mean(a.xa[-3:])) > 1e-3  # it did estimate a disturbance


def test_bad_weights_are_rejected():
    with pytest.raises(ValueError, match="horizon"):
        mpc.MPCWeights(horizon=1)
    with pytest.raises(ValueError, match="q_y"):
        mpc.MPCWeights(q_y=(1.0, -1.0, 1.0))
