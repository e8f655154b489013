"""LinearMPC.solve_full, the design checks' solve (the loop review's hard-bound and
soft-bound exactness checks read its multipliers): polished, so its primal and duals are
the QP's exact KKT point, here against the active set's exact optimum and multipliers, and
it leaves the controller's warm start as it was."""

from __future__ import annotations

import numpy as np

from petrel_ctrl import trim
from petrel_ctrl.control import mpc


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
