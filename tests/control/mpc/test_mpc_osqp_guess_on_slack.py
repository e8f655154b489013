"""After an OSQP solve the MPC keeps, as the next step's active-set guess, the rows OSQP
holds at a bound, and marks those of a soft bound that sit on their slack (side +-2): from
8 m below a 55 m floor (3 m past it) the guess OSQP leaves is the working set the exact
active-set step finds at the same optimum."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.control import mpc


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
