"""The QP's unconstrained optimum past a bound by round-off only: the strict unconstrained
check turns it down, and the active set, whose tolerance is 1e-9 in the scaled rows, takes
it as it is with no row held (the exact optimum to that tolerance), not a crash or OSQP."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.control import mpc
from petrel_ctrl.control.mpc import active_set as qp_module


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
