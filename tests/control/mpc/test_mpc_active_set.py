"""The MPC's active-set step (LinearMPC._active_set): where it answers, its plan is the QP's
optimum, checked against OSQP polished at 1e-9 from a cold start, or Clarabel where OSQP stops short
of that (tests/qp_reference.py; the full variable vector:
states, inputs and slacks) and against the QP's own bounds; whatever guess it starts from,
it answers the optimum or leaves the step to OSQP, never anything else."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from qp_reference import tight_qp

from petrel_ctrl import autopilots, trim
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.control import mpc
from petrel_ctrl.control.mpc import active_set as qp_module
from petrel_ctrl.scenario import load_scenario

_tight = tight_qp


def _within_bounds(A, z, l, u, tol):
    c = A @ z
    return bool(np.all(c >= l - tol) and np.all(c <= u + tol))


@pytest.fixture(scope="module")
def small(r1):
    """A horizon-8 cruise QP with a 45-55 m depth band about a 50 m trim (pitch bounded too)."""
    tp = trim.trim_cruise(r1, 1.5, depth=50.0)
    m = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"),
                      {"z": (45.0, 55.0), "theta": (-0.35, 0.35)})
    return m, mpc.MPCWeights(horizon=8)


def _qp_with_osqp_reference(m, w, x0, u_prev, r, y_shift=None):
    q = mpc.LinearMPC(m, w)
    d = np.zeros(q.nd)
    res = q.solve(x0, u_prev, d, r, y_shift)
    P, qv, A, _, _ = q.qp_matrices(x0, u_prev, d, r)
    l, u = q._bound_vectors(q._data(x0, u_prev, d, r)[1], y_shift)
    return q, res, (P, qv, A, l, u)


@pytest.mark.slow  # ~30 s: each reference is a cold, polished OSQP solve of the horizon-40 QP
def test_active_set_plans_along_a_saturating_closed_loop_are_the_optimum(r1):
    """Along the depth-and-heading run with the heading asked at once (rudder and rates
    saturate): every active-set plan, states, inputs and slacks, equals the tight OSQP
    optimum of the same QP to 1e-7, and meets the QP's bounds to 1e-9."""
    sc = load_scenario("cruise_depth_heading")
    sc = dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, heading_leash_deg=180.0))
    a = autopilots.mpc_autopilot(r1, sc)
    M = a.mpcs["cruise"]
    seen = []
    solve = M.solve

    def record(x0, up, d, r, y_shift=None):
        out = solve(x0, up, d, r, y_shift)
        if out.path == "active set":
            seen.append((M.qp_matrices(x0, up, d, r), M.last_z.copy(), M.last_side.copy()))
        return out

    M.solve = record
    cl.run(r1, sc, a, duration=120.0)
    assert len(seen) > 20
    held = 0
    # every 8th plan (48 of about 385): the badly conditioned ones take OSQP seconds each
    checked = seen[::8]
    for (P, q, A, l, u), z, side in checked:
        np.testing.assert_allclose(z, _tight(P, q, A, l, u), atol=1e-7)
        assert _within_bounds(A, z, l, u, 1e-9)
        held += int(np.count_nonzero(side) > 0)
    assert held == len(checked)  # each held some bound (else the unconstrained optimum)


def test_a_plan_past_a_soft_bound_carries_its_slack(small):
    """From 8 m below a 55 m floor with a short horizon the optimum gives up the floor for
    a while: the active set's plan has the slack OSQP's has, and the same inputs."""
    m, w = small
    x0 = np.zeros(m.A.shape[0])
    iz = m.states.index("z")
    x0[iz] = 13.0 / m.s_x[iz]  # 63 m: 8 m past the floor (the state is scaled)
    q, res, qp = _qp_with_osqp_reference(m, w, x0, np.zeros(3), np.zeros(3))
    assert res.path == "active set" and res.max_slack > 1.0
    z_ref = _tight(*qp)
    np.testing.assert_allclose(q.last_z, z_ref, atol=1e-7)
    assert res.max_slack == pytest.approx(float(np.max(z_ref[q._u_all.stop:])) * q.slack_unit, abs=1e-7)
    assert np.any(np.abs(q.last_side) == 2)  # rows on their slack


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1), scale=st.floats(0.5, 6.0), shift=st.floats(-8.0, 8.0))
def test_from_any_guess_the_answer_is_the_optimum_or_none(small, seed, scale, shift):
    """Random states and depth-origin shifts, each tried from a random guess (any mix of
    held, on-slack and free rows, bounds the row lacks included): the active set answers
    the tight OSQP optimum (1e-7) or None."""
    m, w = small
    rng = np.random.default_rng(seed)
    q = mpc.LinearMPC(m, w)
    x0 = scale * rng.standard_normal(q.nx)
    u_prev = rng.uniform(m.u_lo, m.u_hi)
    d, r = np.zeros(q.nd), np.zeros(3)
    y_shift = np.full(q.nc, 0.0)
    y_shift[list(m.constrained).index("z")] = shift
    p_q, p_b = q._data(x0, u_prev, d, r)
    l, u = q._bound_vectors(p_b, y_shift)
    z_ref = _tight(q.H, q._q0 + q._Mq @ p_q, q.Acon, l, u)
    for guess in (np.zeros(q.maps.n_g, dtype=np.int8), rng.integers(-2, 3, q.maps.n_g).astype(np.int8)):
        found = q._active_set(p_q, p_b, l, u, guess)
        if found is not None:
            z, side = found
            np.testing.assert_allclose(z, z_ref, atol=1e-7)
            assert _within_bounds(q.Acon, z, l, u, 1e-9)
            assert set(np.unique(side)) <= {-2, -1, 0, 1, 2}


def test_steps_it_does_not_settle_go_to_osqp(small, monkeypatch):
    """With no iterations allowed, a constrained step is OSQP's (and solved); the
    unconstrained optimum is still taken without either."""
    m, w = small
    monkeypatch.setattr(qp_module, "ACTIVE_SET_ITERATIONS", 0)
    q = mpc.LinearMPC(m, w)
    d, r = np.zeros(q.nd), np.zeros(3)
    far = q.solve(np.full(q.nx, 3.0), np.zeros(3), d, r)
    assert far.path == "osqp" and far.solved and far.iterations > 0
    assert q.solve(np.zeros(q.nx), np.zeros(3), d, r).path == "unconstrained"


def test_the_guess_is_the_last_plans_bounds_a_stage_on(small):
    """After a constrained plan, the rows held are remembered; the next step's guess has
    each one a stage earlier (the first stage's dropped, the last stage's repeated), and a
    fresh copy of the QP starts with no guess."""
    m, w = small
    q = mpc.LinearMPC(m, w, active_set=False)
    N, nu, nc = q.N, q.nu, q.nc
    side = np.zeros(q.maps.n_g, dtype=np.int8)
    side[0 * nu + 1] = 1           # input 1 at its upper bound at stage 0
    side[3 * nu + 2] = -1          # input 2 at its lower bound at stage 3
    side[N * nu + 5 * nu] = 1      # input 0's rate at stage 5
    out_hi = 2 * N * nu + N * nc   # first upper output row
    side[out_hi + (N - 1) * nc] = 2  # last stage's first output on its slack
    shifted = side[q._side_shift]
    expect = np.zeros_like(side)
    expect[2 * nu + 2] = -1
    expect[N * nu + 4 * nu] = 1
    expect[out_hi + (N - 2) * nc] = 2
    expect[out_hi + (N - 1) * nc] = 2
    np.testing.assert_array_equal(shifted, expect)
    # OSQP's solution sets the guess from the rows it holds at a bound
    d, r = np.zeros(q.nd), np.zeros(3)
    res = q.solve(np.full(q.nx, 3.0), np.zeros(3), d, r)
    assert res.path == "osqp" and res.solved and np.count_nonzero(q.last_side) > 0
    n_eq = q._n_eq
    l, u = q._bound_vectors(q._data(np.full(q.nx, 3.0), np.zeros(3), d, r)[1])
    g = (q.Acon @ q.last_z)[n_eq: n_eq + q.maps.n_g]
    lo, hi = l[n_eq: n_eq + q.maps.n_g], u[n_eq: n_eq + q.maps.n_g]
    held_hi, held_lo = q.last_side > 0, q.last_side < 0
    assert np.all(np.abs(g[held_hi] - hi[held_hi]) < 1e-4) and np.all(np.abs(g[held_lo] - lo[held_lo]) < 1e-4)
    fresh = q.fresh()
    assert not np.any(fresh.last_side) and fresh.last_side is not q.last_side


def test_a_guess_on_the_opposite_bound_is_unlearnt(r1):
    """A depth band left for the opposite one (the origin moved 15 m one way, then the
    other): the guess is every stage's row of the wrong side on its slack; the step still
    ends on the active set, at the plan a fresh QP finds."""
    tp = trim.trim_cruise(r1, 1.5, depth=50.0)
    m = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), {"z": (40.0, 60.0)})
    q = mpc.LinearMPC(m, mpc.MPCWeights(horizon=20))
    x0, u_prev, d, r = np.zeros(q.nx), np.zeros(q.nu), np.zeros(q.nd), np.zeros(3)
    for dz in (15.0, -15.0):
        res = q.solve(x0, u_prev, d, r, np.array([dz]))
        ref = q.fresh().solve(x0, u_prev, d, r, np.array([dz]))
        assert res.path == ref.path == "active set"
        np.testing.assert_allclose(res.plan, ref.plan, atol=1e-9)
        assert np.all(q.last_side[q.N * q.nu * 2:] * np.sign(dz) >= 0)  # the side the origin moved to


@pytest.mark.parametrize("seed, held", [(5, "bound"), (79, "bound"), (45, "rate"), (64, "rate")])
def test_a_guess_on_the_wrong_twin_swaps_to_the_other(small, seed, held):
    """The active-set step's twin rows: u_0's own bound and its rate bound constrain the same
    variable, so at most one of them may be held.  From a guess that holds one of them where
    the optimum needs the other (the propeller command past both), the step swaps them and
    answers the optimum; holding both would make its system singular and leave the step to
    OSQP.  The states are random ones (seeded) that a search over seeds 0 to 89 found to take
    that swap: the propeller row at stage 0 held on the side its unconstrained optimum is
    past, its bound row (seeds 5, 79) or its rate row (seeds 45, 64)."""
    m, w = small
    q = mpc.LinearMPC(m, w)
    rng = np.random.default_rng(seed)
    x0 = rng.uniform(0.5, 6.0) * rng.standard_normal(q.nx)
    u_prev = rng.uniform(m.u_lo, m.u_hi)
    p_q, p_b = q._data(x0, u_prev, np.zeros(q.nd), np.zeros(3))
    l, u = q._bound_vectors(p_b)
    n_eq, n_g = q._n_eq, q.maps.n_g
    hi = u[n_eq: n_eq + n_g]
    i_bound, i_rate = 2, q.N * q.nu + 2  # the propeller's stage-0 bound row and its rate twin
    i = i_bound if held == "bound" else i_rate
    c_u = (q.maps.c0 + q.maps.Cq @ p_q + q.maps.Cb @ p_b)[:n_g]
    assert c_u[i] > hi[i]  # the unconstrained optimum is past the row's upper side
    guess = np.zeros(n_g, dtype=np.int8)
    guess[i] = 1

    found = q._active_set(p_q, p_b, l, u, guess)
    assert found is not None, "the step left a twin swap to OSQP"
    z, side = found
    np.testing.assert_allclose(z, _tight(q.H, q._q0 + q._Mq @ p_q, q.Acon, l, u), atol=1e-7)
    assert side[i_bound] == 0 or side[i_rate] == 0
    assert _within_bounds(q.Acon, z, l, u, 1e-9)


# --- test_mpc_active_set_round_off ------------------------------------------------
# The QP's unconstrained optimum past a bound by round-off only: the strict unconstrained
# check turns it down, and the active set, whose tolerance is 1e-9 in the scaled rows, takes
# it as it is with no row held (the exact optimum to that tolerance), not a crash or OSQP.

@pytest.fixture(scope="module")
def qp(r1):
    tp = trim.trim_cruise(r1, 1.5, depth=50.0)
    m = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"),
                      {"z": (45.0, 55.0), "theta": (-0.35, 0.35)})
    return mpc.LinearMPC(m, mpc.MPCWeights(horizon=8))


def test_an_optimum_a_round_off_past_its_bound_is_taken_with_no_row_held(qp):
    rng = np.random.default_rng(4)
    x0 = 0.3 * rng.standard_normal(qp.nx)
    u_prev, d, r = np.zeros(qp.nu), np.zeros(qp.nd), np.zeros(3)
    p_q, p_b = qp._data(x0, u_prev, d, r)
    l, u = qp._bound_vectors(p_b)
    n_eq, n_g = qp._n_eq, qp.maps.n_g
    # the unconstrained optimum's rows, from its own variable vector (not the affine map)
    z_free = qp._z_unconstrained(p_q, p_b)
    rows = (qp.Acon @ z_free)[n_eq: n_eq + n_g]
    lo, hi = l[n_eq: n_eq + n_g], u[n_eq: n_eq + n_g]
    assert np.all(rows > lo) and np.all(rows < hi)  # feasible: a step of steady cruise
    # move the upper bound of the row nearest its bound to just under the optimum
    k = int(np.argmin(hi - rows))
    u2 = u.copy()
    u2[n_eq + k] = rows[k] - 0.1 * qp_module.ACTIVE_SET_TOL
    assert qp._unconstrained(p_q, p_b, l, u2) is None
    found = qp._active_set(p_q, p_b, l, u2, np.zeros(n_g, dtype=np.int8))
    assert found is not None
    z, side = found
    assert not side.any()
    np.testing.assert_allclose(z, z_free, rtol=0, atol=1e-12)


# --- test_mpc_osqp_guess_on_slack -------------------------------------------------
# After an OSQP solve the MPC keeps, as the next step's active-set guess, the rows OSQP
# holds at a bound, and marks those of a soft bound that sit on their slack (side +-2): from
# 8 m below a 55 m floor (3 m past it) the guess OSQP leaves is the working set the exact
# active-set step finds at the same optimum.

@pytest.fixture(scope="module")
def model(r1):
    tp = trim.trim_cruise(r1, 1.5, depth=50.0)
    return mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"),
                         {"z": (45.0, 55.0), "theta": (-0.35, 0.35)})


def test_the_osqp_guess_is_the_exact_working_set_with_its_slack_rows(model):
    w = mpc.MPCWeights(horizon=8)
    x0 = np.zeros(len(model.states))
    x0[model.states.index("z")] = 1.6  # scaled by 5 m: 8 m below the trim
    nd = mpc.LinearMPC(model, w).nd
    args = (x0, np.zeros(3), np.zeros(nd), np.zeros(3))
    exact = mpc.LinearMPC(model, w)
    assert exact.solve(*args).path == "active set"
    by_osqp = mpc.LinearMPC(model, w, active_set=False)
    res = by_osqp.solve(*args)
    assert res.path == "osqp" and res.solved and res.max_slack > 0
    assert np.any(np.abs(exact.last_side) == 2)  # some held rows are on their slack ...
    np.testing.assert_array_equal(by_osqp.last_side, exact.last_side)  # ... and OSQP's guess says so
