"""OSQP MPC (issue 6): against an LQR recursion, a second QP solver, and in closed loop."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.control import mpc
from petrel_ctrl.scenario import load_scenario
from qp_reference import clarabel_qp


@pytest.fixture(scope="module")
def cruise_mpc(r1):
    return autopilots.mpc_autopilot(r1, load_scenario("cruise_depth_step"))


_clarabel = clarabel_qp


def _lqr_first_input(m, w, x0, u_prev):
    """The finite-horizon LQR's first input, written out here from the MPC's documented cost
    (not from its code): the state xi = [x; u_prev] with input du = u - u_prev, stage cost
    |C_y x|^2_{q_y} + q_reg |x|^2 + |u_prev|^2_{r_u} + |du|^2_{r_du} (input weights per
    physical unit^2, so times s_u^2 in the scaled inputs), terminal cost the infinite-horizon
    P (scipy's DARE), and a backward Riccati recursion over the horizon."""
    import scipy.linalg

    nx, nu = m.B.shape
    A = np.block([[m.A, m.B], [np.zeros((nu, nx)), np.eye(nu)]])
    B = np.vstack([m.B, np.eye(nu)])
    Q = scipy.linalg.block_diag(m.C_y.T @ np.diag(w.q_y) @ m.C_y + w.q_reg * np.eye(nx),
                                np.diag(np.asarray(w.r_u) * m.s_u**2) + 1e-9 * np.eye(nu))
    R = np.diag(np.asarray(w.r_du) * m.s_u**2)
    P = scipy.linalg.solve_discrete_are(A, B, Q, R)
    K = None
    for _ in range(w.horizon):
        K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
        P = Q + A.T @ P @ (A - B @ K)
    return u_prev - K @ np.r_[x0, u_prev]


@pytest.mark.parametrize("shortcut", [False, True], ids=["osqp", "unconstrained-optimum"])
def test_unconstrained_first_input_is_the_lqr_law(r1, shortcut):
    """No constraint active: the MPC's first input equals the finite-horizon LQR's, both
    as OSQP solves the QP and as the unconstrained-optimum path computes it."""
    sc = load_scenario("cruise_depth_step")
    w = mpc.MPCWeights(horizon=20)
    model = autopilots.mpc_autopilot(r1, sc, w).mpcs["cruise"].model
    strict = dict(mpc.OSQP_SETTINGS, eps_abs=1e-10, eps_rel=1e-10, max_iter=200000)
    q = mpc.LinearMPC(model, w, strict, shortcut=shortcut)
    rng = np.random.default_rng(3)
    for _ in range(3):
        x0 = 0.05 * rng.standard_normal(q.nx)  # small: no bound is reached
        u_prev = 0.01 * rng.standard_normal(q.nu)
        res = q.solve(x0, u_prev, np.zeros(q.nd), np.zeros(3))
        assert res.status is mpc.SolveStatus.SOLVED and res.solved
        assert res.path == ("unconstrained" if shortcut else "osqp")
        u_lqr = _lqr_first_input(model, w, x0, u_prev)
        np.testing.assert_allclose(res.plan[0], u_lqr, atol=1e-6 if not shortcut else 1e-9)


@pytest.mark.parametrize("active_set", [True, False], ids=["active-set", "osqp-only"])
def test_constrained_steps_match_a_second_solver(r1, active_set):
    """Along a closed loop with saturating steps: OSQP's applied input within 1e-3 of its
    range (2 in the scaled inputs) of Clarabel's high-accuracy solution, the exact paths
    (unconstrained optimum, active set) to Clarabel's own accuracy (~1e-7 here).  The
    heading step is asked at once (the heading governor's leash at 180 deg never binds), so
    the rudder saturates.  Without the active set, OSQP solves the constrained steps."""
    sc = load_scenario("cruise_depth_heading")
    sc = dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, heading_leash_deg=180.0))
    a = autopilots.mpc_autopilot(r1, sc)
    M = a.mpcs["cruise"]
    M.active_set = active_set
    seen = []
    solve = M.solve

    def record(x0, up, d, r, y_shift=None):
        assert y_shift is None  # a level cruise: the depth reference stays at the trim's
        out = solve(x0, up, d, r, y_shift)
        seen.append((x0.copy(), up.copy(), d.copy(), r.copy(), out))
        return out

    M.solve = record
    cl.run(r1, sc, a, duration=90.0)
    checked = active = 0
    paths = {"osqp": 0, "unconstrained": 0, "active set": 0}
    for x0, up, d, r, res in seen[::6]:
        plan = res.plan
        if plan is None:
            continue
        z = _clarabel(*M.qp_matrices(x0, up, d, r))
        u0 = z[M._iu(0)]
        at_bound = np.any(np.abs(np.abs(u0 - up) - M.model.du_max) < 1e-6) or \
            np.any(np.abs(u0 - M.model.u_hi) < 1e-6) or np.any(np.abs(u0 - M.model.u_lo) < 1e-6)
        active += int(at_bound)
        paths[res.path] += 1
        # the unconstrained-optimum and active-set paths are exact; OSQP's within its
        # documented tolerance
        tol = {"unconstrained": 1e-7, "active set": 1e-6, "osqp": 1e-3}[res.path]
        assert np.max(np.abs(plan[0] - u0)) / 2 < tol
        checked += 1
    assert checked > 100 and active > 10  # constrained steps were among them
    assert paths["unconstrained"] > 20
    if active_set:
        assert paths["active set"] > 20
    else:
        assert paths["osqp"] > 20 and paths["active set"] == 0


def test_closed_loop_respects_input_and_rate_limits(r1, cruise_mpc):
    res = cl.run(r1, load_scenario("cruise_depth_step"), cruise_mpc)
    assert res.metrics["max_limit_violation"] == 0.0
    du = np.abs(np.diff(res.u, axis=0))
    rate = np.array(r1.actuators.rate) * 0.1
    assert np.all(du <= rate * (1 + 1e-6) + 1e-9)  # commands change within the rate limits
    # the QP met them to its tolerance: what the controller clipped is solver round-off
    assert 0.0 <= res.events["max_clip_of_range"] < 1e-4
    m = res.metrics["depth_step"]
    assert m["overshoot_pct"] <= 10.0 and m["steady_state_error"] < 0.4
    assert res.events["fallback_hold"] == 0


def test_a_reference_beyond_the_depth_bound_is_held_inside_it(r1):
    """A depth reference of 330 m against the MPC's 300 m bound: the target moves 0.5 m
    inside the bound, counted, and the vehicle holds there without crossing it."""
    sc = load_scenario("cruise_depth_step")
    sc = dataclasses.replace(sc, depth_ref=((0.0, 280.0), (5.0, 330.0)), initial_depth=280.0)
    a = autopilots.mpc_autopilot(r1, sc)
    res = cl.run(r1, sc, a, duration=120.0)
    assert abs(res["z"][-1] - 299.5) < 0.1 and np.max(res["z"]) < 300.0
    assert res.events["reference_clipped"] > 1000 and res.events["not_solved"] == 0


def test_output_constraints_are_softened_not_dropped(r1):
    """The 20 m depth step pitches the vehicle past 15 deg when its bound is far (80 deg);
    with a 15 deg bound the MPC holds the pitch at it, to a small soft violation, and
    every QP solves."""
    base = dataclasses.replace(load_scenario("cruise_depth_step"), duration=60.0)
    pitch = {}
    for bound in (80.0, 15.0):
        sc = dataclasses.replace(base, limits=dataclasses.replace(base.limits, pitch_max_deg=bound))
        res = cl.run(r1, sc, autopilots.mpc_autopilot(r1, sc))
        pitch[bound] = np.degrees(np.max(np.abs(res["theta"])))
        assert res.events["not_solved"] == 0
    assert pitch[80.0] > 20.0  # the bound is what stops it
    assert 14.0 < pitch[15.0] < 15.5


def test_a_failing_solver_falls_back_to_the_end(r1):
    """Every QP stopped after 2 iterations: the run completes through the fallbacks."""
    sc = load_scenario("cruise_depth_step")
    built = autopilots.mpc_autopilot(r1, sc)
    M0 = built.mpcs["cruise"]
    # the same QP with OSQP stopped after 2 iterations, OSQP every step (the unconstrained
    # optimum would need no OSQP)
    M = mpc.LinearMPC(M0.model, M0.weights, dict(M0.settings, max_iter=2, polishing=False, check_termination=1),
                      shortcut=False, slack_unit=M0.slack_unit)
    a = mpc.MPCAutopilot({"cruise": M}, built.noise_meas, "cruise", depth_leash=built.depth_leash)
    res = cl.run(r1, sc, a, duration=30.0)
    e = res.events
    assert e["steps"] == 301 and e["solved"] == 0 and e["not_solved"] == 301
    assert e["fallback_hold"] == 301  # no plan was ever solved: the safe hold every time
    assert e["non_solved_log"][0]["status"] == "maximum iterations"
    assert res.metrics["max_limit_violation"] == 0.0


@pytest.mark.slow
def test_an_infeasible_by_construction_scenario_runs_on_the_fallback(r1):
    """Hard depth bound above the start depth: every QP is primal infeasible (OSQP says so),
    the run goes to the end holding the input, every step counted; with the bound soft
    (the default) the same scenario solves every step."""
    sc = load_scenario("cruise_infeasible_bounds")
    sc = dataclasses.replace(sc, duration=20.0)
    res = cl.run(r1, sc, autopilots.mpc_autopilot(r1, sc))
    e = res.events
    assert e["steps"] == 201 and e["solved"] == 0 and e["not_solved"] == 201 and e["fallback_hold"] == 201
    assert {x["status"] for x in e["non_solved_log"]} == {"primal infeasible"}
    assert res.metrics["max_limit_violation"] == 0.0 and res.t[-1] == pytest.approx(20.0)
    soft = dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, hard_bounds=False))
    a = autopilots.mpc_autopilot(r1, soft)
    res = cl.run(r1, soft, a)
    # feasible: at most a rare inaccurate solve on the recovery, each on the shifted plan
    assert res.events["not_solved"] < 5 and res.events["fallback_hold"] == 0
    assert res["z"][-1] < res["z"][0] - 1.0  # the soft bound pulls it up toward 20 m


def test_a_failing_step_uses_the_shifted_plan(r1):
    """Every third QP reported unsolved: the controller applies the previous plan's next
    input (counted as shifted), never the hold, and never an unsolved result."""
    sc = dataclasses.replace(load_scenario("cruise_depth_step"), duration=30.0)
    a = autopilots.mpc_autopilot(r1, sc)
    M = a.mpcs["cruise"]
    solve, calls, plans, applied = M.solve, [0], [], []

    def flaky(*args):
        calls[0] += 1
        if calls[0] % 3 == 0:  # OSQP's own status string, through the controller's mapping
            return mpc.SolveResult(mpc.status_of("solved inaccurate"), None, 0, 0.0, "osqp", "solved inaccurate")
        out = solve(*args)
        plans.append(out.plan)
        return out

    M.solve = flaky
    step = a.step

    def record(t, meas, refs):
        u = step(t, meas, refs)
        applied.append(a.u_prev.copy())
        return u

    a.step = record
    cl.run(r1, sc, a)
    e = a.events
    assert e["not_solved"] == 100 and e["fallback_shifted"] == 100 and e["fallback_hold"] == 0
    # the third step applies the second step's plan, one sample on (within the clip to the rates)
    np.testing.assert_allclose(applied[2], plans[1][1], atol=1e-9)


def test_scheduling_switches_models_and_carries_the_estimate(r1):
    """Speed step 1.2 -> 2.0 m/s: the MPC moves through the trim speeds' models in order,
    each switch keeping the physical state estimate, and the step settles."""
    sc = load_scenario("cruise_speed_step")
    a = autopilots.mpc_autopilot(r1, sc)
    assert [s for s, _ in a.schedule] == [1.0, 1.25, 1.5, 1.75, 2.0, 2.25]
    res = cl.run(r1, sc, a)
    to = [s["to"] for s in res.events["switches"]]
    assert to[-1] == "cruise@2" and to == sorted(to, key=lambda k: float(k.split("@")[1]))
    assert all(abs(float(s["to"].split("@")[1]) - s["speed"]) < 0.2 for s in res.events["switches"])
    st = res.metrics["speed_step"]
    assert st["settling_time_s"] < 15.0 and abs(res["u"][-1] - 2.0) < 0.02
    assert res.metrics["depth_max_deviation_m"] < 0.5 and res.events["not_solved"] == 0
    # one model at 1.2 m/s instead: its disturbance observer takes the 0.8 m/s of model
    # error, and the same step settles far later
    fixed = dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, schedule=False))
    one = cl.run(r1, fixed, autopilots.mpc_autopilot(r1, fixed)).metrics["speed_step"]["settling_time_s"]
    assert one > 3 * st["settling_time_s"]
    # the estimate carried over: physical state and input the same about the new trim
    rng = np.random.default_rng(0)
    a.phase = "cruise@1.5"
    m_old, m_new = a.mpcs["cruise@1.5"].model, a.mpcs["cruise@1.75"].model
    a.xa = 0.1 * rng.standard_normal(len(a.xa))
    a.u_prev = 0.1 * rng.standard_normal(3)
    nx = m_old.A.shape[0]
    x_before = mpc.model.trim_values(m_old) + m_old.s_x * a.xa[:nx]
    u_before = m_old.trim.u[[4, 5, 3]] + m_old.s_u * a.u_prev
    d_before = a.xa[nx:].copy()
    a.mpcs["cruise@1.75"].last_z = np.ones(a.mpcs["cruise@1.75"].Acon.shape[1])  # its plan from an earlier visit
    a.transfer("cruise@1.75")
    assert a.mpcs["cruise@1.75"].last_z is None  # the new QP starts cold, not from a stale plan
    np.testing.assert_allclose(mpc.model.trim_values(m_new) + m_new.s_x * a.xa[:nx], x_before, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(m_new.trim.u[[4, 5, 3]] + m_new.s_u * a.u_prev, u_before, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(a.xa[nx:], d_before)


def test_offset_free_under_model_mismatch(r1):
    """The plant has 20 % more drag and a lower centre of gravity than the MPC's model:
    the disturbance observer removes the steady depth and speed errors."""
    plant = dataclasses.replace(
        r1, viscous=dataclasses.replace(r1.viscous, X0=1.2 * r1.viscous.X0),
        mass=dataclasses.replace(r1.mass, z_w=1.3 * r1.mass.z_w))
    sc = load_scenario("cruise_depth_step")
    a = autopilots.mpc_autopilot(r1, sc)  # designed on the nominal model
    res = cl.run(plant, sc, a, start=a.mpcs["cruise"].model.trim)
    tail = res.t > res.t[-1] - 30.0
    assert np.max(np.abs(res["z"][tail] - 30.0)) < 0.05
    assert np.max(np.abs(res["u"][tail] - 1.5)) < 0.01
    assert np.max(np.abs(a.xa[a.mpcs["cruise"].nx:])) > 1e-3  # it did estimate a disturbance


def _tail_depth_error(vehicle, sc, autopilot):
    res = cl.run(vehicle, sc, autopilot)
    tail = res.t > res.t[-1] - 30.0
    return np.max(np.abs(res["z"][tail] - 30.0))


@pytest.mark.slow
def test_offset_free_under_a_vertical_current(r1):
    """A constant 5 cm/s downwelling: the MPC holds the depth to the noise level.  The same
    MPC without its depth-rate disturbance (actuator biases only) keeps a steady offset,
    so this is a disturbance that needs removing.  (A horizontal current changes nothing
    but the track in this relative-velocity model.)"""
    sc = load_scenario("cruise_depth_step")
    sc = dataclasses.replace(sc, current=dataclasses.replace(sc.current, down=0.05))
    a = autopilots.mpc_autopilot(r1, sc)
    assert _tail_depth_error(r1, sc, a) < 0.05
    d_z = a.xa[-1]  # the depth-rate disturbance [m/s]
    assert 0.02 < d_z < 0.08
    M = a.mpcs["cruise"]
    ablated = dataclasses.replace(M.model, E=M.model.E[:, :-1])
    b = mpc.MPCAutopilot({"cruise": mpc.LinearMPC(ablated, M.weights, dict(M.settings), slack_unit=M.slack_unit)},
                         a.noise_meas, "cruise")
    assert _tail_depth_error(r1, sc, b) > 0.3


@pytest.mark.slow
def test_glide_mpc_flies_the_sawtooth(r1):
    """Glide mode (lp, gamma_r, m0): dive and climb models switched at the yo band, the
    glide angle held on the steady legs, heading held, within the limits."""
    sc = dataclasses.replace(load_scenario("glide_sawtooth"), duration=1200.0)
    res = cl.run(r1, sc, autopilots.mpc_autopilot(r1, sc))
    m, e = res.metrics, res.events
    assert [s["to"] for s in e["switches"]][:2] == ["climb", "dive"] and m["yos_completed"] >= 1
    assert m["depth_overshoot_bottom_m"] < 3.0 and m["glide_angle_error_deg"] < 1.0
    assert m["heading_final_error_deg"] < 1.0 and m["max_limit_violation"] == 0.0
    assert e["not_solved"] <= 5 and e["solved_unconstrained"] > 0


def test_bad_weights_are_rejected():
    with pytest.raises(ValueError, match="horizon"):
        mpc.MPCWeights(horizon=1)
    with pytest.raises(ValueError, match="q_y"):
        mpc.MPCWeights(q_y=(1.0, -1.0, 1.0))


def test_glide_mpc_flies_a_long_dive_without_fighting_it(r1):
    """The glide MPC's depth deviation is about the trim's moving depth: over 600 s of a
    noise-free dive (the yo band opened) its depth-rate disturbance estimate stays at zero
    and its commands at the trim's.  About a fixed depth, the estimate read the dive's own
    0.23 m/s descent as a disturbance and m0 drifted 0.09 kg in 200 s."""
    import math

    from petrel_ctrl.control.interface import Measurement, References
    from petrel_ctrl.signals import STATE_INDEX
    from petrel_ctrl.simulate import zoh_step
    sc = load_scenario("glide_sawtooth")
    a = autopilots.mpc_autopilot(r1, sc)
    a.depth_band = (-math.inf, math.inf)
    tp = a.mpcs["dive"].model.trim
    F = zoh_step(r1, sc.dt, actuators=True, substeps=20)
    x = np.r_[tp.x, tp.u]

    i = STATE_INDEX

    def meas(x):
        return Measurement(z=x[i["z"]], phi=x[i["phi"]], theta=x[i["theta"]], psi=x[i["psi"]], u=x[i["u"]],
                           q=x[i["q"]], r=x[i["r"]], act=x[len(STATE_INDEX):].copy())

    refs = References(depth=math.nan, heading=float(tp.x[i["psi"]]), speed=math.nan)
    a.start(meas(x), refs, tp.u.copy())
    nx = a.mpcs["dive"].model.A.shape[0]
    worst_d, worst_u = 0.0, 0.0
    for k in range(int(600 / sc.dt)):
        u = a.step(k * sc.dt, meas(x), refs)
        worst_d = max(worst_d, abs(float(a.xa[nx + 3])))
        worst_u = max(worst_u, float(np.max(np.abs(u - tp.u))))
        x = np.array(F(x, u)).ravel()
    assert x[i["z"]] > tp.x[i["z"]] + 100.0  # it dived (0.23 m/s)
    assert worst_d < 1e-3 and worst_u < 1e-4
