"""An MPC with no constrained outputs (no soft bounds, so no slack variables): it builds,
OSQP solves it with no slack reported, and its plan is the unconstrained optimum's when
no input or rate bound binds (before, the empty output map failed inside numpy)."""

from __future__ import annotations

import numpy as np

from petrel_ctrl import trim
from petrel_ctrl.control import mpc


def test_an_mpc_without_output_bounds_solves_as_the_unconstrained_optimum(r1):
    tp = trim.trim_cruise(r1, 1.5)
    m = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), {})
    assert m.C_c.shape == (0, m.A.shape[0]) and m.constrained == ()
    w = mpc.MPCWeights(horizon=10)
    by_osqp, exact = mpc.LinearMPC(m, w, shortcut=False), mpc.LinearMPC(m, w)
    assert by_osqp.nc == 0 and by_osqp.nz == 11 * by_osqp.nx + 10 * by_osqp.nu
    x0, u_prev, d = np.full(by_osqp.nx, 0.1), np.zeros(3), np.zeros(by_osqp.nd)
    r = np.array([1.0, 0.0, 0.0])  # 1 m of depth: no bound binds
    a, b = by_osqp.solve(x0, u_prev, d, r), exact.solve(x0, u_prev, d, r)
    assert a.path == "osqp" and b.path == "unconstrained" and a.solved and b.solved
    assert a.max_slack == 0.0
    np.testing.assert_allclose(a.plan, b.plan, atol=1e-4)
    # a 100 m step saturates the rate bounds: not the unconstrained optimum but the active
    # set's (OSQP's to its tolerance), and still no slack
    r_big = np.array([100.0, 0.0, 0.0])
    big, big_osqp = exact.solve(x0, u_prev, d, r_big), by_osqp.solve(x0, u_prev, d, r_big)
    assert big.path == "active set" and big.solved and big.max_slack == 0.0
    assert big_osqp.path == "osqp" and big_osqp.solved
    assert np.all(np.abs(big.plan[0] - u_prev) <= m.du_max + 1e-9)
    np.testing.assert_allclose(big.plan, big_osqp.plan, atol=2e-3)
