"""What an MPC step reports (control.mpc.status): OSQP statuses, unsolved steps and their log,
the event counts, the clip of range, solve_full, and conditional integration."""

from __future__ import annotations

import dataclasses
import math

import control
import numpy as np
import osqp
import pytest
import scipy.sparse as sp

from petrel_ctrl import autopilots, trim
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.analysis import frequency_response
from petrel_ctrl.control import mpc
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.control.mpc import SolveResult, SolveStatus
from petrel_ctrl.control.pid import PID, PIDGains, PIDLimits
from petrel_ctrl.errors import InputError
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import STATE_INDEX


# --- test_mpc_status_unknown ------------------------------------------------------
# OSQP statuses the controller has no name for come back as OTHER (never applied, never
# None): one a real OSQP solve returns (its run-time limit reached), and strings OSQP does not
# use at all.

def test_a_run_time_limit_from_a_real_solve_is_other():
    rng = np.random.default_rng(3)
    n = 40
    s = osqp.OSQP()
    s.setup(sp.csc_matrix(np.eye(n)), np.ones(n), sp.csc_matrix(rng.random((n, n))), -np.ones(n), np.ones(n),
            verbose=False, time_limit=1e-9, eps_abs=1e-12, eps_rel=1e-12, check_termination=1)
    status = s.solve(raise_error=False).info.status
    assert status == "run time limit reached"
    assert mpc.status_of(status) is mpc.SolveStatus.OTHER


@pytest.mark.parametrize("status", ["", "Solved", "unsolved", "problem non convex", "interrupted by user"])
def test_strings_without_a_mapping_are_other(status):
    assert mpc.status_of(status) is mpc.SolveStatus.OTHER


# --- test_mpc_unsolved_result -----------------------------------------------------
# An MPC step OSQP does not solve comes back whole: no plan, the status that says why, OSQP
# as the path that ran, its own status string and its iteration count.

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


# --- test_mpc_unsolved_step_log ---------------------------------------------------
# Each unsolved MPC step is logged with its time, the controller's status and OSQP's own
# status string (what a user reads to see why the fallback flew).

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


# --- test_mpc_event_counts --------------------------------------------------------
# The MPC's event counts are the steps' own outcomes tallied: a step whose plan gives up a
# soft bound by more than 1e-3 counts once under soft_bound_planned_past (at exactly 1e-3,
# not), and each solved step counts once under its path.  The QP's results are relabelled
# (every step's path, chosen steps' planned slack), so the counts to expect are known.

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


# --- test_mpc_clip_of_range -------------------------------------------------------
# The MPC reports the largest clip of a solved plan's first input, as a fraction of the
# input's range (the scaled inputs span 2): a plan 0.4 past its rate bound in one input is
# a clip of 0.2 of that input's range, and a plan within its bounds clips nothing.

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


# --- test_mpc_solve_full ----------------------------------------------------------
# LinearMPC.solve_full, the design checks' solve (the loop review's hard-bound and
# soft-bound exactness checks read its multipliers): polished, so its primal and duals are
# the QP's exact KKT point, here against the active set's exact optimum and multipliers, and
# it leaves the controller's warm start as it was.

def test_solve_full_is_the_exact_optimum_and_leaves_the_warm_start(r1):
    tp = trim.trim_cruise(r1, 1.5, depth=50.0)
    m = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"),
                      {"z": (45.0, 55.0), "theta": (-0.35, 0.35)})
    q = mpc.LinearMPC(m, mpc.MPCWeights(horizon=8))
    x0 = np.zeros(q.nx)
    x0[m.states.index("z")] = 1.6  # 8 m below the trim, 3 m past the floor (scaled by 5 m)
    u_prev, d, r = np.zeros(q.nu), np.zeros(q.nd), np.zeros(3)
    res = q.solve(x0, u_prev, d, r)
    assert res.path == "active set"
    z_exact, side = q.last_z.copy(), q.last_side.copy()
    st, z, y = q.solve_full(x0, u_prev, d, r)
    assert st is mpc.SolveStatus.SOLVED
    np.testing.assert_allclose(z, z_exact, atol=1e-7)
    # the multipliers: nonzero exactly on the rows the active set holds, with their sign
    n_eq = q._n_eq
    yg = y[n_eq: n_eq + q.maps.n_g]
    held = side != 0
    assert held.any()
    assert np.all(np.sign(yg[held]) == np.sign(side[held]))
    assert np.all(np.abs(yg[~held]) < 1e-7)
    # the controller's own state is untouched
    np.testing.assert_array_equal(q.last_z, z_exact)
    np.testing.assert_array_equal(q.last_side, side)


# --- test_conditional_integration_and_no_solve ------------------------------------
# Three small contracts with written-out answers: the conditional anti-windup integrates
# while saturated when the error drives the command back out of the limit (and only then);
# a QP step on non-finite data does no solve (no iterations, no time, path 'none'); and a
# discrete model's frequency response stops at its Nyquist frequency pi / dt.

@pytest.mark.parametrize("y, integral_after", [
    (0.5, 1.5 + 0.1 * -0.5),  # e = -0.5 pulls v = 1.5 back under u_max = 1: integrate
    (-0.5, 1.5),              # e = +0.5 would push further into the limit: hold
])
def test_conditional_anti_windup_integrates_only_out_of_the_limit(y, integral_after):
    pid = PID(PIDGains(kp=0.0, ki=1.0), PIDLimits(u_min=-1.0, u_max=1.0, anti_windup="conditional"), h=0.1)
    pid.reset(u0=None)
    pid.integral = 1.5  # v = 1.5, past u_max
    assert pid.step(0.0, y) == 1.0 and pid.saturated
    assert pid.integral == pytest.approx(integral_after, abs=1e-15)


def test_a_step_on_non_finite_data_does_no_solve(r1):
    tp = trim.trim_cruise(r1, 1.5, depth=50.0)
    m = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), {"z": (40.0, 60.0)})
    qp = mpc.LinearMPC(m, mpc.MPCWeights(horizon=10))
    x0 = np.zeros(qp.nx)
    x0[0] = np.nan
    res = qp.solve(x0, np.zeros(qp.nu), np.zeros(qp.nd), np.zeros(3))
    assert res.status is mpc.SolveStatus.NON_FINITE_DATA and res.plan is None
    assert (res.iterations, res.solve_time_s, res.path) == (0, 0.0, "none")


def test_a_discrete_response_stops_at_nyquist():
    dt = 0.5
    sys = control.sample_system(control.tf([1.0], [1.0, 1.0]), dt)
    nyq = math.pi / dt
    assert np.isfinite(frequency_response(sys, np.array([0.1, nyq]))).all()
    with pytest.raises(InputError, match="past the Nyquist frequency pi/dt = 6.283 rad/s"):
        frequency_response(sys, np.array([1.5 * nyq]))
