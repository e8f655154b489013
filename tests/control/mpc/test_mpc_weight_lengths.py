"""The MPC's weight-length check refuses each of r_du and r_u alone when it has the wrong
number of entries (one per input), with the counts the model needs."""

from __future__ import annotations

import re

import pytest

from petrel_ctrl import trim
from petrel_ctrl.control import mpc
from petrel_ctrl.errors import InputError


@pytest.fixture(scope="module")
def model(r1):
    tp = trim.trim_cruise(r1, 1.5, depth=50.0)
    return mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), {"z": (40.0, 60.0)})


@pytest.mark.parametrize("field", ["r_du", "r_u"])
def test_one_wrong_input_weight_is_refused(model, field):
    w = mpc.MPCWeights(horizon=20, **{field: (1.0, 1.0)})
    with pytest.raises(InputError, match=re.escape("MPC weights: q_y needs 3 values, r_du and r_u 3")):
        mpc.LinearMPC(model, w)
    assert mpc.LinearMPC(model, mpc.MPCWeights(horizon=20, **{field: (1.0, 1.0, 1.0)})).nu == 3
