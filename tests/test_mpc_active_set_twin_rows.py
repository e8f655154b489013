"""The active-set step's twin rows: u_0's own bound and its rate bound constrain the same
variable, so at most one of them may be held.  From a guess that holds one of them where
the optimum needs the other (the propeller command past both), the step swaps them and
answers the optimum; holding both would make its system singular and leave the step to
OSQP.  The states are random ones (seeded) that a search over seeds 0 to 89 found to take
that swap: the propeller row at stage 0 held on the side its unconstrained optimum is
past, its bound row (seeds 5, 79) or its rate row (seeds 45, 64)."""

from __future__ import annotations

import numpy as np
import osqp
import pytest

from petrel_ctrl import trim
from petrel_ctrl.control import mpc


@pytest.fixture(scope="module")
def cruise_qp(r1):
    """A horizon-8 cruise QP (45-55 m band about a 50 m trim, pitch bounded)."""
    tp = trim.trim_cruise(r1, 1.5, depth=50.0)
    m = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"),
                      {"z": (45.0, 55.0), "theta": (-0.35, 0.35)})
    return m, mpc.LinearMPC(m, mpc.MPCWeights(horizon=8))


def _reference(q, p_q, l, u):
    """The QP's optimum from OSQP, cold, at 1e-9 and polished."""
    s = osqp.OSQP()
    s.setup(q.H, q._q0 + q._Mq @ p_q, q.Acon, l, u, eps_abs=1e-9, eps_rel=1e-9,
            polishing=True, max_iter=400000, verbose=False)
    res = s.solve(raise_error=False)
    assert res.info.status == "solved" and res.info.status_polish == 1
    return np.array(res.x)


@pytest.mark.parametrize("seed, held", [(5, "bound"), (79, "bound"), (45, "rate"), (64, "rate")])
def test_a_guess_on_the_wrong_twin_swaps_to_the_other(cruise_qp, seed, held):
    m, q = cruise_qp
    rng = np.random.default_rng(seed)
    x0 = rng.uniform(0.5, 6.0) * rng.standard_normal(q.nx)
    u_prev = rng.uniform(m.u_lo, m.u_hi)
    p_q, p_b = q._data(x0, u_prev, np.zeros(q.nd), np.zeros(3))
    l, u = q._bound_vectors(p_b)
    n_eq, n_g = q._n_eq, q._n_g
    lo, hi = l[n_eq: n_eq + n_g], u[n_eq: n_eq + n_g]
    i_bound, i_rate = 2, q.N * q.nu + 2  # the propeller's stage-0 bound row and its rate twin
    i = i_bound if held == "bound" else i_rate
    c_u = (q._c0 + q._Cq @ p_q + q._Cb @ p_b)[:n_g]
    assert c_u[i] > hi[i]  # the unconstrained optimum is past the row's upper side
    guess = np.zeros(n_g, dtype=np.int8)
    guess[i] = 1

    found = q._active_set(p_q, p_b, l, u, guess)
    assert found is not None, "the step left a twin swap to OSQP"
    z, side = found
    np.testing.assert_allclose(z, _reference(q, p_q, l, u), atol=1e-7)
    assert side[i_bound] == 0 or side[i_rate] == 0
    g = (q.Acon @ z)[n_eq: n_eq + n_g]
    assert np.all(g >= lo - 1e-9) and np.all(g <= hi + 1e-9)
