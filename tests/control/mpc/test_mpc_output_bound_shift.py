"""The QP's output bounds move with the deviation origin (a glide's trim depth moves with
the dive: ``y_shift``): a vehicle at the model's trim is inside a 40-60 m depth band about
a 50 m trim, and past it once the origin has moved 15 m either way; and the weights' length
check names the counts the model needs."""

from __future__ import annotations

import re

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.control import mpc
from petrel_ctrl.errors import InputError


@pytest.fixture(scope="module")
def qp(r1):
    tp = trim.trim_cruise(r1, 1.5, depth=50.0)
    m = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), {"z": (40.0, 60.0)})
    return mpc.LinearMPC(m, mpc.MPCWeights(horizon=20))


@pytest.mark.parametrize("dz, inside", [(None, True), (0.0, True), (5.0, True), (-5.0, True),
                                        (15.0, False), (-15.0, False)])
def test_the_depth_band_moves_with_the_origin(qp, dz, inside):
    x0, u_prev, d = np.zeros(qp.nx), np.zeros(qp.nu), np.zeros(qp.nd)
    r = np.zeros(3)
    res = qp.solve(x0, u_prev, d, r, None if dz is None else np.array([dz]))
    assert res.solved
    if inside:
        assert res.path == "unconstrained" and res.max_slack == 0.0
    else:
        # 15 m past a band 10 m away: the plan gives up the bound by about 5 m at first
        # (the active set's exact optimum, its rows on their slacks)
        assert res.path == "active set" and 4.0 < res.max_slack <= 5.0 + 1e-3


def test_weights_of_the_wrong_length_are_named_with_the_counts_needed(qp):
    with pytest.raises(InputError, match=re.escape("MPC weights: q_y needs 3 values, r_du and r_u 3")):
        mpc.LinearMPC(qp.model, mpc.MPCWeights(horizon=20, q_y=(1.0, 1.0)))
